# A valve command (streamed by hardware-in-the-loop controllers on ~valve_commands).
Header header              # stamp: when the controller sent it (echoed in ValveState.last_command_stamp)
string valve               # valve name
uint8 OPEN_FRACTION=0      # value = open fraction [0, 1]
uint8 MASS_FLOW=1          # value = imposed mass flow [kg/s], in [0, the valve's max_mass_flow] (switches to mass_flow mode)
uint8 TARGET_PRESSURE=2    # value = absolute pressure to hold [Pa], in (0, the supply pressure] (switches to regulator mode)
uint8 kind
float64 value
