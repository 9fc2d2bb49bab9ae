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
  double external_work = 0.0;    ///< cumulative work of pressure, hinges, gravity, valves' loads and the joints' closing mechanism [J]
  double dissipated = 0.0;       ///< cumulative energy removed by damping (>= 0) [J]
  double initial = 0.0;          ///< kinetic + potential at t = 0 [J]
  double gas_internal = 0.0;     ///< sum of U_j of the gas [J] (reported, outside the balance)
  /// |kinetic + strain + contact + dissipated - initial - external_work| / max(scale, 1e-30)
  double balance_relative_error = 0.0;
  double potential_other = 0.0;  ///< potential of other Conservative terms (gravity, added terms) [J], in the balance
  double external_work_sum = 0.0;  ///< running sum of f.(x(t+dt) - x(t-dt))/2 of External terms (through t + dt/2) [J]
  double damping_work_sum = 0.0;   ///< same for Dissipative terms and the update's mass damping (<= 0) [J]
  double time_s = 0.0;           ///< time the energies refer to: t of the last step's forces (state.time_s - dt) [s]; the end of a backward-Euler step (state.time_s)
  double numerical_dissipated = 0.0;  ///< part of `dissipated` that backward-Euler steps removed (their numerical damping) [J]
};

/// What the integrator did (integrator.scheme, simulator.hpp).
struct IntegratorDiagnostics {
  bool implicit = false;            ///< the last step was a backward-Euler step
  long long implicit_steps = 0;     ///< backward-Euler steps so far
  long long explicit_steps = 0;     ///< central-difference steps so far
  long long switches = 0;           ///< switches between the two ("auto")
  int newton_iterations = 0;        ///< linear solves of the last backward-Euler step
  double newton_residual = 0.0;     ///< its final |R| / |h f| [-]
  double predictor_residual = 0.0;  ///< its |R| at dv = 0 (x + h v, v: the motion carried on), relative as above [-]
  bool newton_converged = true;     ///< its Newton iteration reached the tolerance
  long long unconverged_steps = 0;  ///< backward-Euler steps that ended above the tolerance
  long long jacobians = 0;          ///< Jacobians formed so far
  double implicit_time_s = 0.0;     ///< simulated time covered by backward-Euler steps [s]
};

/// Self-contact diagnostics of the last step.
struct ContactDiagnostics {
  int active_contacts = 0;        ///< node-triangle pairs within h*
  double min_gap_m = 0.0;         ///< smallest |h| among candidate pairs [m] (inf if none)
  double max_penetration_m = 0.0; ///< deepest h* - |h| among active pairs inside their triangle [m]
  int crossings = 0;              ///< nodes that passed through a nearby triangle this step (should stay 0; fold-overs apart)
  int fold_overs = 0;             ///< nodes that passed through a triangle across one edge of their own (the membrane folding over that edge) this step
  long long total_fold_overs = 0; ///< cumulative over the run
  long long total_crossings = 0;  ///< cumulative over the run
  int candidate_pairs = 0;        ///< node-triangle pairs within the memory band 1.5 h*, projection inside
  int edge_edge_contacts = 0;     ///< edge-edge pairs within h* (included in active_contacts)
  int first_crossing_node = -1;   ///< lowest node that crossed this step, -1 if none
  double thickness_m = 0.0;       ///< h* in use [m]
  double energy_j = 0.0;          ///< penalty energy of the active pairs [J]
  int collisions = 0;             ///< node-triangle pairs the collision filter stopped this step (collision_filter.hpp)
  long long total_collisions = 0; ///< cumulative over the run
  int zone_nodes = 0;             ///< nodes moved rigidly in impact zones this step (the filter's fallback)
  long long total_zone_nodes = 0; ///< cumulative over the run
  long long list_rebuilds = 0;      ///< rebuilds of the shared proximity list so far (its skin: proximity_list.hpp)
  long long near_list_rebuilds = 0; ///< rebuilds of its near list so far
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
  std::vector<double> valve_command_applied_s;     ///< time of the step that applied the valve's last run-time command, < 0 if none [s] (ValveCommandQueue::applyPending)
  std::vector<double> valve_command_stamp_s;       ///< that command's stamp (ValveCommand::stamp_s) [s]
  std::vector<double> passage_open_fraction;       ///< [0, 1]
  std::vector<double> passage_opened_at_s;         ///< first time open, < 0 if never [s]
  std::vector<double> passage_mass_flow;           ///< from -> to [kg/s]
  std::vector<char> passage_latched_open;          ///< 1 once the pressure threshold (or initially_open) latched it open
  int valve_schedule_next = 0;                     ///< next entry of the time-sorted valve schedule to apply
  long long valve_commands_rejected = 0;           ///< run-time valve commands rejected so far
  std::string valve_command_last_error;            ///< message of the last rejected valve command
  int gas_substeps = 0;                            ///< sub-steps used by the last gas step (RK4, or backward Euler when stiff)

  // hinges
  std::vector<double> hinge_included_angle_rad;    ///< angle between the two segment axes [rad]
  std::vector<double> hinge_deflection_rad;        ///< pi - included [rad]
  std::vector<double> hinge_moment_nm;             ///< Eq 11 moment applied [N m]

  // rigid bodies (model.rigid_bodies), integrated as clusters with their attached nodes
  Eigen::Matrix3Xd rigid_body_position;             ///< cluster COM c(t) [m] 3 x num_bodies
  Eigen::Matrix3Xd rigid_body_position_prev;        ///< c(t - dt) [m] 3 x num_bodies
  Eigen::Matrix4Xd rigid_body_orientation;          ///< body -> world quaternion (w, x, y, z) [-] 4 x num_bodies
  Eigen::Matrix3Xd rigid_body_angular_momentum;     ///< L(t - dt/2) about the COM, world frame [N m s] 3 x num_bodies

  EnergyState energy;
  IntegratorDiagnostics integrator;
  ContactDiagnostics contact;
  PauseState pause;
};

}  // namespace core
}  // namespace inflatable_deployment
