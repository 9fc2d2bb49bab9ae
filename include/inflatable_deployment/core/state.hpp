#pragma once
/// @file state.hpp
/// The mutable half of the MuJoCo-style split: everything that changes during a run. The
/// immutable half is Model (model.hpp). Arrays are structure-of-arrays, named entity_property,
/// with unit and shape in a comment; all are sized once by Simulator::reset() and never
/// reallocated inside step().

#include <string>
#include <vector>

#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

/// Energy bookkeeping [J]. Balance: kinetic + potential + dissipated = initial + external_work.
struct EnergyState {
  double kinetic = 0.0;          ///< sum 1/2 m v^2 [J]
  double strain = 0.0;           ///< membrane + cable + tie strain energy [J]
  double contact = 0.0;          ///< penalty energy of active contacts [J]
  double external_work = 0.0;    ///< cumulative work of pressure, hinges, gravity, valves' loads [J]
  double dissipated = 0.0;       ///< cumulative energy removed by damping (>= 0) [J]
  double initial = 0.0;          ///< kinetic + potential at t = 0 [J]
  double gas_internal = 0.0;     ///< sum of U_j of the gas [J] (reported, outside the balance)
  /// |kinetic + strain + contact + dissipated - initial - external_work| / max(scale, 1e-30)
  double balance_relative_error = 0.0;
};

/// Self-contact diagnostics of the last step.
struct ContactDiagnostics {
  int active_contacts = 0;        ///< node-triangle pairs within h*
  double min_gap_m = 0.0;         ///< smallest |h| among candidate pairs [m] (inf if none)
  double max_penetration_m = 0.0; ///< deepest h* - |h| among active pairs [m]
  int crossings = 0;              ///< nodes that changed side of a nearby triangle this step (should stay 0)
  long long total_crossings = 0;  ///< cumulative over the run
};

/// Why the run is paused (numerical guard), empty if running.
struct PauseState {
  bool paused = false;
  std::string reason;             ///< diagnostic: which node, which term, at what time
};

struct State {
  double time_s = 0.0;            ///< simulated time [s]
  long long steps = 0;            ///< steps taken
  double time_step_s = 0.0;       ///< dt in use [s]

  Positions node_position;        ///< x(t) [m] 3 x num_nodes
  Positions node_position_prev;   ///< x(t - dt) [m] 3 x num_nodes (central difference)
  Velocities node_velocity;       ///< (x(t) - x(t - dt)) / dt ... central estimate [m/s] 3 x num_nodes
  Forces node_force;              ///< total force of the last step [N] 3 x num_nodes

  // gas, one entry per compartment (gas.hpp)
  std::vector<double> compartment_gas_mass;        ///< m_j [kg]
  std::vector<double> compartment_internal_energy; ///< U_j [J]
  std::vector<double> compartment_volume;          ///< V_j [m^3] (clamped)
  std::vector<double> compartment_volume_rate;     ///< dV_j/dt [m^3/s]
  std::vector<double> compartment_pressure;        ///< P_j absolute [Pa]
  std::vector<double> compartment_temperature;     ///< T_j [K]
  std::vector<double> compartment_mass_flow_in;    ///< [kg/s]
  std::vector<double> compartment_mass_flow_out;   ///< [kg/s]

  // valves (gas.hpp): live settings, changed by commands between steps
  std::vector<double> valve_open_fraction;         ///< [0, 1]
  std::vector<int> valve_mode;                     ///< ValveMode as int
  std::vector<double> valve_mass_flow_setpoint;    ///< [kg/s]
  std::vector<double> valve_target_pressure;       ///< [Pa]
  std::vector<double> valve_mass_flow;             ///< current flow into the compartment [kg/s]
  std::vector<double> passage_open_fraction;       ///< [0, 1]
  std::vector<double> passage_opened_at_s;         ///< first time open, < 0 if never [s]
  std::vector<double> passage_mass_flow;           ///< from -> to [kg/s]
  std::vector<char> passage_latched_open;          ///< 1 once the pressure threshold (or initially_open) latched it open
  int valve_schedule_next = 0;                     ///< next entry of the time-sorted valve schedule to apply
  long long valve_commands_rejected = 0;           ///< run-time valve commands rejected so far
  std::string valve_command_last_error;            ///< message of the last rejected valve command
  int gas_substeps = 0;                            ///< RK4 sub-steps used by the last gas step

  // hinges
  std::vector<double> hinge_included_angle_rad;    ///< angle between the two segment axes [rad]
  std::vector<double> hinge_deflection_rad;        ///< pi - included [rad]
  std::vector<double> hinge_moment_nm;             ///< Eq 11 moment applied [N m]

  EnergyState energy;
  ContactDiagnostics contact;
  PauseState pause;
};

}  // namespace core
}  // namespace inflatable_deployment
