# State of one inflation valve.
string name                # valve name
string compartment         # compartment it feeds
string mode                # supply | mass_flow | regulator
float64 open_fraction      # [0, 1]
float64 mass_flow_setpoint # mass_flow mode: imposed rate when fully open [kg/s]
float64 target_pressure    # regulator: absolute pressure held [Pa]
float64 mass_flow          # current flow into the compartment [kg/s]
