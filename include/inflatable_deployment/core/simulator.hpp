#pragma once
/// @file simulator.hpp
/// The run loop (METHOD.md 8): per step, prepare() of every term (gas first), compute() of every
/// term into its own buffer, the sum, the central-difference update (Eqs 20-24, mass-
/// proportional damping inside it), boundary conditions (fixed nodes, rigid bodies), finish() of
/// every term (volumes for the next gas step). Energy books by ForceKind (force_term.hpp).
///
/// @code
///   auto model = std::make_shared<const Model>(buildModel(scenario, assembly));
///   Simulator sim(model);                       // adds membrane, cable, tie, damping, gravity
///   sim.addTerm(std::make_unique<PressureTerm>(*model));   // other engineers' terms
///   State state;
///   sim.reset(state);                           // folded positions, at rest, arrays sized
///   sim.run(state, 0.5);                        // or: while (sim.step(state)) {...}
///   if (state.pause.paused) std::cerr << state.pause.reason;
/// @endcode
///
/// Built-in terms (always in this order after any gas/pressure/hinge terms and before contact):
/// "membrane" (if triangles), "cable" (if cables), "tie" (if ties), "damping" (stiffness-
/// proportional, if beta > 0), "gravity" (if enabled). Added terms are ordered by name: pressure
/// and gas first, hinges next, then unknown names, then the built-ins, contact last; equal ranks
/// keep their order of addition.
///
/// Energies (state.energy) refer to time t of the last step's forces (energy.time_s), where
/// the leapfrog kinetic energy 1/2 m v(t-dt/2).v(t+dt/2) makes the balance exact for linear
/// springs. Works are trapezoidal through t.
///
/// Numerical guard: a NaN/Inf in a term's buffer or in the new positions, or a kinetic energy
/// above energy_blowup_factor x (|initial| + |work| + 1 J), pauses the run (state.pause) and
/// keeps the last finite configuration. No allocation inside step() (except the pause message).
/// OpenMP threads: IntegratorParams::threads (0 = all cores), set at each step; results are
/// bit-identical for a given thread count (the built-in terms: for any thread count).

#include <memory>
#include <string>
#include <vector>

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// Accumulated wall time of one term (prepare + compute + finish) or of the update.
struct TermProfile {
  std::string name;
  double seconds = 0.0;     ///< [s]
  long long calls = 0;      ///< steps
};

class Simulator {
 public:
  /// Chooses dt (integrator.hpp); throws NumericalError if the requested step is above the
  /// stable limit and substep_if_unstable is off, ConfigError on bad integrator params.
  explicit Simulator(std::shared_ptr<const Model> model);

  /// Adds a force term (see the ordering rule above); call before reset()/step().
  void addTerm(std::unique_ptr<ForceTerm> term);

  /// Sizes every array of `state` (nodes, compartments, valves, passages, hinges, bodies) and
  /// sets the initial condition: folded positions, zero velocity, t = 0, energies zero.
  void reset(State& state) const;

  /// One step of timeStep().step_s (in timeStep().substeps sub-steps). Returns false (and
  /// leaves state.pause set) if the run is or becomes paused.
  bool step(State& state);

  /// Steps until state.time_s >= until_s or a pause.
  void run(State& state, double until_s);

  const Model& model() const { return *model_; }
  const StableStepEstimate& stableStep() const { return stable_; }
  const TimeStepChoice& timeStep() const { return choice_; }
  int threads() const { return threads_; }

  int numTerms() const { return static_cast<int>(slots_.size()); }
  const ForceTerm& term(int i) const { return *slots_[i].term; }
  /// The term of that name, or nullptr.
  ForceTerm* findTerm(const std::string& name);
  const Forces& termForce(int i) const { return slots_[i].force; }   ///< last buffer [N] 3 x num_nodes
  double termEnergy(int i) const { return slots_[i].energy; }        ///< last potential [J] (Conservative)
  /// Accumulated seconds per term in call order, then "collision_filter" (if a term filters the
  /// update, e.g. the contact), then "update" (sum, integration, books).
  std::vector<TermProfile> profile() const;
  void resetProfile();

 private:
  struct Slot {
    std::unique_ptr<ForceTerm> term;
    int rank = 0;
    int book = 0;            ///< Conservative potential booked as 0 strain, 1 contact, 2 other
    Forces force;            ///< [N] 3 x num_nodes
    double energy = 0.0;     ///< [J]
    TermProfile profile;
  };

  void addSlot(std::unique_ptr<ForceTerm> term);
  bool advance(State& state, double dt);
  void pause(State& state, const std::string& reason) const;

  std::shared_ptr<const Model> model_;
  StableStepEstimate stable_;
  TimeStepChoice choice_;
  int threads_ = 1;
  std::vector<Slot> slots_;
  Forces force_total_;                  ///< [N] 3 x num_nodes
  Positions x_next_;                    ///< x(t+dt) [m] 3 x num_nodes
  Positions x_unfiltered_;              ///< x(t+dt) before the collision filter [m] (sized if a term filters)
  Eigen::Matrix3Xd body_com_next_;      ///< [m] 3 x num_bodies
  Eigen::Matrix4Xd body_orientation_next_;
  Eigen::Matrix3Xd body_momentum_next_; ///< [N m s]
  ChunkedSum sum_;
  TermProfile update_profile_;
  TermProfile filter_profile_;          ///< "collision_filter": filterUpdate() of the terms that filter
};

}  // namespace core
}  // namespace inflatable_deployment
