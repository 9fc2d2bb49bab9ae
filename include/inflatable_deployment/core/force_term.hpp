#pragma once
/// @file force_term.hpp
/// The plug-in interface of one force source (MuJoCo style: each source writes its own buffer,
/// the Simulator sums them). The Simulator calls, per step, in the order of METHOD.md section 8:
/// gas/pressure -> hinges -> membrane/cables/ties -> contact -> damping, then the update.
/// Energy accounting is by kind:
/// - Conservative: the term reports its potential energy; it enters the balance as potential.
/// - External: the Simulator integrates its work sum f . (x(t+dt) - x(t-dt)) / 2.
/// - Dissipative: same work integral, booked (negated) as dissipated energy.
/// A Conservative term whose potential depends on time (a mechanism drawing lines in) reports the
/// work that change did at fixed positions through drivenWork(); it is booked as external work.

#include <functional>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/state.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

struct Model;

enum class ForceKind { Conservative, External, Dissipative };

/// What a term sees of the step.
struct StepContext {
  const Model& model;
  State& state;          ///< x(t) in state.node_position, v in state.node_velocity
  double time_s;         ///< t [s]
  double dt_s;           ///< dt [s]
};

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  /// Short snake_case name used in diagnostics and profiles ("membrane", "pressure", ...).
  virtual const char* name() const = 0;
  virtual ForceKind kind() const = 0;
  /// Before the forces of the step (e.g. the gas update). Default: nothing.
  virtual void prepare(StepContext& /*ctx*/) {}
  /// Writes this term's nodal forces [N] into `force` (3 x num_nodes, zeroed by the caller).
  /// Returns the term's potential energy [J] (Conservative terms; others return 0).
  virtual double compute(StepContext& ctx, Forces& force) = 0;
  /// Conservative terms with a time-dependent potential U(x, t): U(x_t, t) - U(x_t, t_prev) of the
  /// last compute() [J], the work the driving mechanism did on the structure since the previous
  /// compute (0 on the first). The Simulator books it as external work. Default: 0.
  virtual double drivenWork() const { return 0.0; }
  /// The term whose last compute() this term's compute() reads (e.g. contact damping reads the
  /// contact's active pairs), or nullptr. compute() may otherwise read only the state, what
  /// prepare() of the terms wrote and its own members: the Simulator may run the terms' compute()
  /// on two threads side by side, with a term after the one it names on the same thread.
  virtual const ForceTerm* computesAfter() const { return nullptr; }
  /// True if prepare() and compute() read of the state only positions, velocities, time, the
  /// step count and the fields only this term writes (the contact: state.contact), and the
  /// computesAfter() term's output, and write nothing another term reads: the
  /// Simulator may then run them beside the other terms' prepare() (the gas step) and compute().
  /// Default false: such a term runs after every prepare() (as the hinges, which read the
  /// compartment pressures the gas step wrote).
  virtual bool standalone() const { return false; }
  /// After positions were updated to x(t+dt) (e.g. volumes for the next gas step). Default: nothing.
  virtual void finish(StepContext& /*ctx*/) {}
  /// True if filterUpdate() may change the update (the Simulator then keeps a copy to book it).
  virtual bool filtersUpdate() const { return false; }
  /// After the central-difference update and the rigid bodies, before the energy books: may
  /// correct x(t+dt) in `next` (the contact's collision filter; ctx.state.node_position is x(t)).
  /// The Simulator books the change dx as the impulse force (m/dt^2 + c/2dt) dx of kind Dissipative.
  /// Throws NumericalError to pause the run. Returns true if it changed `next`. Default: nothing.
  virtual bool filterUpdate(StepContext& /*ctx*/, Positions& /*next*/) { return false; }

  // Backward-Euler steps (implicit.hpp). A term that implements implicitForce() enters the
  // step's Newton solve and its Jacobian; one that does not enters with its compute() force at
  // x(t), unchanged over the step (explicit within the implicit step).

  /// Adds the term's force [N] at positions x and velocities v to `force` and sets `energy` to
  /// its potential [J] (Conservative terms; others 0), with everything else (rest lengths,
  /// schedules, pressures) as the step's compute() left it. Changes no state but the term's own
  /// diagnostics (which then describe x). The force on node i may depend only on the nodes the
  /// triangles, bars and implicitCouplings() join to i. Returns false (default): no such evaluation.
  virtual bool implicitForce(const StepContext& /*ctx*/, const Positions& /*x*/, const Velocities& /*v*/, Forces& /*force*/,
                             double& /*energy*/) {
    return false;
  }
  /// Adds -d(implicitForce())/dx at x as 3 x 3 blocks K_ij [N/m] through add(i, j, K_ij), for
  /// terms whose Jacobian is cheaper written out than differenced (bars). Returns false (default):
  /// the Jacobian takes the term by coloured differences. A term that returns true must not
  /// depend on velocities.
  virtual bool implicitStiffness(const StepContext& /*ctx*/, const Positions& /*x*/,
                                 const std::function<void(int, int, const Mat3&)>& /*add*/) {
    return false;
  }
  /// Node pairs coupled in implicitForce() other than corners of one triangle and ends of one
  /// bar (cable, restraint, tie): appended to `pairs`. Default: none.
  virtual void implicitCouplings(std::vector<std::pair<int, int>>& /*pairs*/) const {}
  /// The Simulator changed its step: dt [s], and whether it is a backward-Euler step (above the
  /// explicit limit). Default: nothing.
  virtual void timeStepChanged(double /*dt_s*/, bool /*implicit*/) {}
};

}  // namespace core
}  // namespace inflatable_deployment
