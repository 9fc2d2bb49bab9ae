#include "inflatable_deployment/core/forces/tie.hpp"

namespace inflatable_deployment {
namespace core {

double TieTerm::compute(StepContext& ctx, Forces& force) {
  return computeBarForces(ctx.model.ties, false, ctx.state.node_position, force, ctx.time_s);
}

}  // namespace core
}  // namespace inflatable_deployment
