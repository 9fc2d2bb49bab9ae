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
/// Numerical guard: a NaN/Inf in a term's buffer or in the new positions, a kinetic energy
/// above energy_blowup_factor x (|initial| + |work| + 1 J), or a runaway (a node faster than
/// integrator.max_node_speed_m_s, or the nodes' bounding box wider than integrator.max_extent_m,
/// checked on x(t+dt) before the collision filter or the next step's contact sizes anything by
/// it) pauses the run (state.pause) and keeps the last committed configuration. No allocation inside an explicit step() (except the pause
/// message); a backward-Euler step allocates in the sparse LU's factorisation (Eigen).
/// Threads: IntegratorParams::threads (0 = automatic: 2 above 256 triangles, one per 20,000
/// triangles beyond 40,000, at most all cores). Below 40,000 triangles any count of 2 or more
/// gives the term split, which uses two threads (threads() reports the count asked for): the
/// prepare() and compute() of the standalone() terms assigned to the second thread (a
/// HelperThread, parallel.hpp) run beside those of the others, each term whole on one thread,
/// assigned by their measured cost every kBalanceSteps steps (a term that reads another's
/// output, ForceTerm::computesAfter(), runs after it on the same thread; the caller takes the
/// assigned terms the helper has not started). The rest of the step stays on the caller, except
/// that the helper also takes half of the proximity list's rebuilds when the collision filter
/// triggers them (parallelRanges(), merged in node order). So the arithmetic is the one-thread
/// step's, bit for bit. The split is kept only while it pays: every kBalanceSteps steps the
/// time the window spent in step() is measured, and now and then a window runs in the other mode
/// (updateSplit()); on a loaded machine, where the helper waits for a core, the step then runs
/// on one thread. If a term throws, the first in slot order is rethrown (the run pauses); the
/// terms after it may have run on the other thread (their diagnostics, e.g. state.contact, are
/// then of this step). From 40,000 triangles the loops of the step are shared by an OpenMP team
/// of that many threads instead; results are then bit-identical for a given thread count (the
/// built-in terms: for any thread count). The model build does not depend on the thread count
/// (Eigen's own OpenMP is off: EIGEN_DONT_PARALLELIZE).
///
/// Sources: simulator.cpp (the explicit step, the books both steps share), simulator_terms.cpp
/// (the terms' registration, profile and running, the term split) and simulator_implicit.cpp
/// (the backward-Euler step and the "auto" switch).
///
/// Backward Euler (integrator.scheme "implicit", or "auto" while the motion is quasi-static; the
/// algebra in implicit.hpp): a step of h = implicit_time_step_s (default 20 x the explicit step).
/// prepare() and compute() of every term run once at x(t) as in an explicit step (the gas over
/// [t, t + h], schedules, rest lengths); then Newton on R(dv) = M dv - h (f(x+, v+) - C v+) with
/// the terms that implement ForceTerm::implicitForce() (membrane, pressure at the step's gauge
/// pressures, cables, restraints, ties, stiffness damping) evaluated at the iterate and the others
/// (hinges, gravity, contact, contact damping) at their compute() force of x(t). The contact
/// penalty is capped at the step's stable stiffness while implicit (ContactTerm::timeStepChanged);
/// the collision filter runs on the result as after an explicit step. Jacobians are reused
/// (chord Newton) for up to implicit_jacobian_reuse steps while Newton converges in 3
/// iterations or fewer. Energy books of a backward-Euler step refer to its end t + h: works are
/// the applied forces times the step's displacement, and the scheme's numerical damping,
///   D = 1/2 dv^T M dv - (U(x+) - U(x) + f_c(x+) . (x+ - x))
/// over the implicit conservative terms (exact for a converged step: E(t + h) = E(t) + W - D), is
/// booked as dissipated (energy.numerical_dissipated). What stays in the balance error is the
/// Newton residual and the explicitly treated conservative terms (contact), so it is a check.
/// "auto" switches to implicit after implicit_dwell_steps explicit steps with
/// E_kin < implicit_below_kinetic_ratio x E_strain, and back to explicit (x(t - dt) = x - dt v)
/// as soon as E_kin > 4 x that ratio x E_strain, a Newton iteration fails, or the step's
/// predictor (x + h v, v) leaves 10 % of the forces unbalanced on two steps running (a load
/// struck: under backward Euler's damping its kinetic energy stays small; from the second
/// backward-Euler step on). Not with rigid bodies (ConfigError).

#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/implicit.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

class HelperThread;

/// Accumulated wall time of one term (prepare + compute + finish) or of the update.
struct TermProfile {
  std::string name;
  double seconds = 0.0;     ///< [s]
  long long calls = 0;      ///< steps
  bool second_thread = false;  ///< the term split runs it on its second thread (the last assignment)
};

class Simulator {
 public:
  /// Chooses dt (integrator.hpp); throws NumericalError if the requested step is above the
  /// stable limit and substep_if_unstable is off, ConfigError on bad integrator params.
  explicit Simulator(std::shared_ptr<const Model> model);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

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
  /// Threads of the step (see above): 1, or 2 or more.
  int threads() const { return threads_; }
  /// True if the terms' compute() runs on two threads (the term split; threads() >= 2 below
  /// 40,000 triangles).
  bool termSplit() const { return worker_ != nullptr; }
  /// True if the last step ran split: the mode the measurements chose (or a probe of the other).
  bool termSplitActive() const { return split_active_; }
  /// Times the split was switched on or off by the measurements (updateSplit()).
  long long termSplitSwitches() const { return split_switches_; }
  /// Steps between the term split's assignments.
  static constexpr long long kBalanceSteps = 1000;
  /// The backward-Euler step h [s] (scheme "implicit" or "auto"; 0 for "explicit").
  double implicitTimeStep() const { return implicit_step_s_; }
  /// Holds the run explicit whatever the scheme (the session's initial relaxation).
  void setExplicitOnly(bool on) { explicit_only_ = on; }
  /// Colours of the Jacobian (0 until the first backward-Euler step).
  int jacobianColours() const { return system_ ? system_->numColours() : 0; }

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
    int implicit = -1;       ///< implements implicitForce(): -1 not yet known, 0 no, 1 yes
    bool stiffness = false;  ///< implements implicitStiffness() (not differenced)
    double energy_start = 0.0;  ///< compute()'s potential at x(t) of a backward-Euler step [J]
    double window_seconds = 0.0;  ///< prepare() + compute() time since the term split's last assignment [s]
    bool on_worker = false;       ///< the term split runs this term's compute() on the worker
  };

  enum class Scheme { Explicit, Implicit, Auto };

  void addSlot(std::unique_ptr<ForceTerm> term);
  bool advance(State& state, double dt);
  bool advanceImplicit(State& state, double h);
  /// The mode of this step ("auto": switches, with the terms told); called before each step.
  void chooseMode(State& state);
  void setMode(State& state, bool implicit);
  /// prepare() and compute() of every term at x(t), each into its slot (profiled).
  void computeTerms(StepContext& ctx);
  /// prepare() of one slot (profiled).
  void prepareSlot(Slot& slot, StepContext& ctx);
  /// compute() of one slot into its buffer (profiled).
  void computeSlot(Slot& slot, StepContext& ctx);
  /// The term split's mode for this step (every kBalanceSteps steps: measure, probe, assign).
  void updateSplit();
  /// prepareSlot() or computeSlot() of slot s, an exception kept for computeTerms() to rethrow
  /// (the one of the lowest slot) after both threads are done (the term split).
  void runSlot(std::size_t s, bool prepare, StepContext& ctx);
  /// The term split's assignment: the groups (a term with those that compute after it) that are
  /// standalone, by their prepare() + compute() time since the last assignment, longest first,
  /// each to the less loaded thread; the others stay on the caller.
  void balanceTerms();
  /// The pause diagnostic for the first slot with a non-finite force or energy ("" if none).
  std::string nonFiniteTermReason(double t) const;
  /// energy.balance_relative_error from the other fields (the balance of state.hpp).
  static void setBalanceError(EnergyState& e);
  /// Commits x(t + dt) from x_next_ (swapped in), its energies, the total force, t + dt, the step.
  void commitStep(State& state, const EnergyState& e, const Forces& force, double t, double dt);
  /// finish() of every term after a committed step from t over dt (profiled).
  void finishTerms(State& state, double t, double dt);
  /// The implicit terms at (x, v): each into its slot (slots = true) or the differenced ones (those
  /// without implicitStiffness()) summed into `sum`.
  void evaluateImplicit(const StepContext& ctx, const Positions& x, const Velocities& v, bool slots, Forces* sum);
  /// Pauses with a diagnostic if the kinetic energy is above the blow-up limit.
  bool kineticGuard(State& state, const EnergyState& e, const Positions& next, double t);
  /// Pauses with a diagnostic if x(t+dt) = `next` runs away: a node faster than max_speed_m_s_
  /// over the step h, or a bounding box wider than max_extent_m_ (O(nodes), no allocation).
  bool runawayGuard(State& state, const Positions& next, double t, double h);
  void pause(State& state, const std::string& reason) const;

  std::shared_ptr<const Model> model_;
  double max_speed_m_s_ = 0.0;          ///< runaway guard: node speed limit [m/s] (infinity: none)
  double max_extent_m_ = 0.0;           ///< runaway guard: bounding-box side limit [m] (infinity: none)
  StableStepEstimate stable_;
  TimeStepChoice choice_;
  int threads_ = 1;
  int loop_threads_ = 1;                ///< OpenMP threads of the loops (1 with the term split)
  std::unique_ptr<HelperThread> worker_;  ///< the term split's second thread (null without)
  StepContext* split_ctx_ = nullptr;    ///< the context of the computeTerms() in progress
  long long split_steps_ = 0;           ///< steps since the start (the split's windows)
  bool split_on_ = false;               ///< the split's mode (updateSplit())
  bool split_active_ = false;           ///< this step runs split (its mode, or a probe of the other)
  bool probing_ = false;                ///< this window runs in the other mode
  int probe_interval_ = 8;              ///< windows between probes
  int windows_since_probe_ = 0;
  long long split_switches_ = 0;        ///< mode changes so far
  double last_window_s_ = 0.0;          ///< time in step() of the last window in the current mode [s]
  double window_busy_s_ = 0.0;          ///< time in step() of the window in progress [s]
  std::vector<int> balance_group_;      ///< each slot's group (its first slot), by addSlot()
  std::vector<char> balance_movable_;   ///< whether the group may run on the worker (all standalone), by addSlot()
  std::vector<double> balance_load_;    ///< balanceTerms()' scratch: each group's prepare() + compute() time [s]
  std::vector<int> balance_order_;      ///< ... the movable groups, longest first
  std::vector<int> worker_groups_;      ///< the groups assigned to the worker (its jobs), longest first
  std::size_t split_error_slot_ = 0;    ///< the lowest slot whose prepare()/compute() threw in this step
  std::exception_ptr split_error_;      ///< its exception
  std::mutex split_error_mutex_;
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

  // Backward Euler
  Scheme scheme_ = Scheme::Explicit;
  double implicit_step_s_ = 0.0;        ///< h [s]
  bool implicit_mode_ = false;
  bool explicit_only_ = false;
  int quiet_steps_ = 0;                 ///< consecutive explicit steps below the kinetic ratio
  int implicit_run_ = 0;                ///< backward-Euler steps since the last switch
  int unbalanced_run_ = 0;              ///< consecutive backward-Euler steps with an unbalanced predictor
  int jacobian_age_ = 0;                ///< steps since the Jacobian in use was formed
  bool jacobian_valid_ = false;
  std::unique_ptr<ImplicitSystem> system_;
  Velocities v_start_, v_iter_, dv_, ddv_;
  Positions x_iter_;
  Forces f_explicit_, f_iter_, residual_;
  TermProfile jacobian_profile_;        ///< "implicit_jacobian": forming the matrix (the differenced columns)
  TermProfile factor_profile_;          ///< "implicit_lu": its sparse LU factorisations
  TermProfile solve_profile_;           ///< "implicit_newton": the Newton iterations' evaluations and solves
};

}  // namespace core
}  // namespace inflatable_deployment
