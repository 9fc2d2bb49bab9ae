# State of one inflation valve.
Header header              # stamp: the simulated time of the state it reports
string name                # valve name
string compartment         # compartment it feeds
string mode                # supply | mass_flow | regulator
float64 open_fraction      # [0, 1]
float64 mass_flow_setpoint # mass_flow mode: imposed rate when fully open [kg/s]
float64 target_pressure    # regulator: absolute pressure held [Pa]
float64 mass_flow          # current flow into the compartment [kg/s]
float64 max_mass_flow      # largest mass flow a MASS_FLOW command may set [kg/s] (the supply's choked flow or the declared limit)
float64 last_command_applied_at  # simulated time of the step that applied the valve's last run-time command, -1 if none [s]
time last_command_stamp    # that command's header stamp (zero for a service call)
