# Run status, stamped with simulated time.
Header header
string scenario
float64 sim_time           # [s]
float64 duration           # configured run length [s]
float64 progress           # sim_time / duration [0, 1]
float64 real_time_factor   # achieved sim time per wall time over the last second [-]
uint64 steps
float64 time_step          # [s] (the backward-Euler step while implicit_step)
bool implicit_step         # the last step was a backward-Euler step (integrator.scheme implicit or auto)
bool paused                # stepping has stopped: by request, at the end, by the numerical guard, or waiting to start
string pause_reason        # why, whenever paused ("paused by request", "reached the scenario duration ...", the guard's diagnostic)
bool finished              # the run reached integrator.duration_s: the final state is held and /clock keeps advancing
bool guard_paused          # paused by the numerical guard (NaN, blow-up, runaway, contact memory budget): only ~reset continues
string warning             # "" or why the run is not what was asked (e.g. slower than the requested real-time factor)
float64 requested_real_time_factor  # ~real_time_factor (<= 0: as fast as possible) [-]
float64 kinetic_energy     # [J]
float64 strain_energy      # [J]
float64 external_work      # work of pressure and other loads [J]
float64 dissipated_energy  # [J]
float64 numerical_dissipated_energy  # the part of dissipated_energy backward-Euler steps removed [J]
float64 energy_balance_error  # relative [-]
uint32 active_contacts
float64 min_gap            # smallest node-triangle gap among the active contacts [m]; +inf when no contact is active (0 before the first step)
float64 max_penetration    # [m]
uint32 crossings
uint64 valve_requests_applied   # valve requests (services, topic) applied so far
uint64 valve_requests_rejected  # refused at the service/topic or when applied
string[] hinge_names
float64[] hinge_included_angles  # [deg]
