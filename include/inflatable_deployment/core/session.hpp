#pragma once
/// @file session.hpp
/// One deployment run, ready to step: built from one Scenario into its Assembly (fold models),
/// Model, Simulator with every force term (membrane, cables, ties, damping, gravity, gas and
/// pressure, hinges, contact) and State. Shared by deployment_node and deploy_sim so that both
/// run exactly the same physics from the same schema.
///
/// Threading: step(), reset() and state() belong to one thread (the simulation thread). Valve
/// requests may be queued from any thread (queueValveRequest is thread-safe); they are applied
/// between steps, in the order received.

#include <memory>
#include <string>
#include <vector>

#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/scenario.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// A run-time valve command (from a service, a topic or the schedule).
struct ValveRequest {
  enum class Kind { OpenFraction = 0, MassFlow = 1, TargetPressure = 2 };
  std::string valve;                 ///< valve name
  Kind kind = Kind::OpenFraction;
  double value = 0.0;                ///< fraction [0, 1], mass flow [kg/s] (>= 0) or absolute pressure [Pa] (> 0)
  double stamp_s = 0.0;              ///< the sender's stamp (a ValveCommand's header) [s]; kept in State::valve_command_stamp_s
};

class DeploymentSession {
 public:
  /// Builds everything; throws ConfigError (bad scenario) or NumericalError (e.g. a requested
  /// step above the stability limit, an interpenetrating folded start).
  explicit DeploymentSession(const Scenario& scenario);
  ~DeploymentSession();
  DeploymentSession(const DeploymentSession&) = delete;
  DeploymentSession& operator=(const DeploymentSession&) = delete;

  const Model& model() const { return *model_; }
  const Scenario& scenario() const { return model_->scenario; }
  const State& state() const { return state_; }

  /// One structural step (applies queued valve requests first). False if the run is paused.
  bool step();
  /// Back to the folded start at t = 0, relaxed first if integrator.relaxation_steps > 0
  /// (relaxation()). Requests still queued are dropped and the request counters restart at 0: a
  /// reset run follows its schedule, never commands sent to the run before it.
  void reset();
  /// What the initial relaxation did (integrator.relaxation_steps).
  struct Relaxation {
    int steps = 0;            ///< relaxation steps taken
    int peaks = 0;            ///< kinetic-energy peaks (global: every node stopped at each; member: summed over the members)
    bool converged = false;   ///< the last peak fell below relaxation_tolerance x strain energy
    double strain_after_j = 0.0;  ///< strain energy of the relaxed configuration [J]
    std::string reason;       ///< pause reason if the relaxation paused
  };
  const Relaxation& relaxation() const { return relaxation_; }
  /// Clears a numerical-guard pause so that stepping may be retried (user's decision).
  void clearPause();
  /// dt in use [s] and the estimated stability limit [s].
  double timeStep() const;
  double stableTimeStep() const;
  /// True once state().time_s reached the scenario's integrator.duration_s.
  bool finished() const;

  /// Checks a request against the model (name, range); "" if valid, else the message.
  std::string validateValveRequest(const ValveRequest& request) const;
  /// Validates and queues a request (thread-safe). False with *error set if refused.
  bool queueValveRequest(const ValveRequest& request, std::string* error);
  /// Counts a request refused by the caller before queueing (e.g. after the end of the run).
  void countRejectedRequest();
  /// Number of requests queued and not yet applied (thread-safe).
  size_t pendingValveRequests() const;
  /// Requests applied / refused (at queueing or when applied) since the last reset (thread-safe).
  unsigned long long valveRequestsApplied() const;
  unsigned long long valveRequestsRejected() const;

  /// Wall time spent in each force term and in the update so far.
  std::vector<TermProfile> profile() const;
  /// Threads of the step (Simulator::threads()) and whether its terms are split over two.
  int threads() const;
  bool termSplit() const;
  /// Times the split's measurements switched it off or on (Simulator::termSplitSwitches()).
  long long termSplitSwitches() const;

 private:
  struct Impl;
  std::shared_ptr<const Model> model_;
  void relax();

  std::unique_ptr<Impl> impl_;
  State state_;
  Relaxation relaxation_;
};

/// Per-member deployment measures of a configuration (METHOD.md section 9).
struct MemberMeasures {
  std::string name;
  MemberType type = MemberType::Tube;
  double tube_length_m = 0.0;            ///< tube: distance base-ring centroid -> tip-ring centroid [m]
  double torus_outer_diameter_m = 0.0;   ///< torus: 2 x max distance of section nodes from the axis [m]
  double torus_inner_diameter_m = 0.0;   ///< torus: 2 x min distance [m]
  double lens_rms_error_m = 0.0;         ///< lens: RMS deviation of the reflector from its design paraboloid [m]
  double lens_best_fit_focal_length_m = 0.0;  ///< lens: focal length of the best-fit paraboloid [m]
  double lens_rim_diameter_m = 0.0;      ///< lens: 2 x mean distance of the rim nodes from their centroid, in the rim's plane [m]
  /// The member's main measure, whose design value defines deployed_at_s: tube length, torus outer
  /// diameter, lens rim diameter (the best-fit focal length of a folded lens crosses the design
  /// value by chance: 3.6 s into the antenna run, still folded).
  double measure = 0.0;
};

/// Measures of every member at positions x (3 x num_nodes).
std::vector<MemberMeasures> measureMembers(const Model& model, const Positions& x);

}  // namespace core
}  // namespace inflatable_deployment
