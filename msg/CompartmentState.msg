# State of one gas compartment.
string name                # compartment name, e.g. tube_0
float64 pressure           # absolute pressure [Pa]
float64 gauge_pressure     # pressure minus ambient [Pa]
float64 temperature        # [K]
float64 gas_mass           # [kg]
float64 volume             # [m^3]
float64 mass_flow_in       # sum of inflows (valves, passages) [kg/s]
float64 mass_flow_out      # sum of outflows (passages, vents) [kg/s]
