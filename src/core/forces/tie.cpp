#include "inflatable_deployment/core/forces/tie.hpp"

namespace inflatable_deployment {
namespace core {

double TieTerm::compute(StepContext& ctx, Forces& force) {
  const double energy = computeBarForces(ctx.model.ties, false, ctx.state.node_position, force, ctx.time_s);
  closing_.update(ctx.model.ties, false, ctx.state.node_position, ctx.time_s, ctx.state.steps);
  return energy;
}

}  // namespace core
}  // namespace inflatable_deployment
