#include "inflatable_deployment/core/forces/tie.hpp"

namespace inflatable_deployment {
namespace core {

double TieTerm::compute(StepContext& ctx, Forces& force) {
  const double energy = computeBarForces(ctx.model.ties, false, ctx.state.node_position, force, ctx.time_s);
  closing_.update(ctx.model.ties, false, ctx.state.node_position, ctx.time_s, ctx.state.steps);
  return energy;
}

bool TieTerm::implicitForce(const StepContext& ctx, const Positions& x, const Velocities& /*v*/, Forces& force, double& energy) {
  energy = computeBarForces(ctx.model.ties, false, x, force, ctx.time_s);
  return true;
}

bool TieTerm::implicitStiffness(const StepContext& ctx, const Positions& x, const std::function<void(int, int, const Mat3&)>& add) {
  addBarStiffness(ctx.model.ties, false, x, nullptr, ctx.time_s, add);
  return true;
}

}  // namespace core
}  // namespace inflatable_deployment
