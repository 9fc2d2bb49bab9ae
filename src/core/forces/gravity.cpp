#include "inflatable_deployment/core/forces/gravity.hpp"

#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {

double GravityTerm::compute(StepContext& ctx, Forces& force) {
  const Model& model = ctx.model;
  const auto& a = model.scenario.gravity.acceleration_m_s2;
  const double g[3] = {a[0], a[1], a[2]};
  const double* m = model.node_mass.data();
  const double* mp = model.node_point_mass.data();
  const char* fixed = model.node_fixed.data();
  const double* x = ctx.state.node_position.data();
  double* f = force.data();
  const int n = model.numNodes();
  // forces
  parallelFor(n, n > 256, [&](int i) {
    const double mi = fixed[i] ? 0.0 : m[i] - mp[i];
    f[3 * i] += mi * g[0];
    f[3 * i + 1] += mi * g[1];
    f[3 * i + 2] += mi * g[2];
  });
  // potential
  return sum_(n, [&](int i) {
    const double mi = fixed[i] ? 0.0 : m[i] - mp[i];
    return -mi * (g[0] * x[3 * i] + g[1] * x[3 * i + 1] + g[2] * x[3 * i + 2]);
  });
}

}  // namespace core
}  // namespace inflatable_deployment
