#include "inflatable_deployment/core/forces/damping.hpp"

#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {

StiffnessDampingTerm::StiffnessDampingTerm(const Model& model) { corner_force_.setZero(9, model.numTriangles()); }

double StiffnessDampingTerm::compute(StepContext& ctx, Forces& force) {
  addForces(ctx.model, ctx.state.node_position, ctx.state.node_velocity, force);
  return 0.0;
}

bool StiffnessDampingTerm::implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) {
  addForces(ctx.model, x, v, force);
  energy = 0.0;
  return true;
}

void StiffnessDampingTerm::addForces(const Model& model, const Positions& x, const Velocities& v, Forces& force) {
  addEdgeStiffnessForces(model, x, v, model.scenario.damping.stiffness_proportional_ratio, corner_force_, force);
}

void addEdgeStiffnessForces(const Model& model, const Positions& x, const Eigen::Matrix3Xd& v, double scale,
                            Eigen::Matrix<double, 9, Eigen::Dynamic>& corner_force, Forces& force) {
  const MembraneModel& mem = model.membrane;
  const int num_triangles = model.numTriangles();
  const int* tri = model.assembly.triangles.data();
  const double* xp = x.data();
  const double* vp = v.data();
  if (corner_force.cols() != num_triangles) corner_force.setZero(9, num_triangles);
  double* corners = corner_force.data();

  // Per triangle: tensions scale K_e d(eps)/dt and corner forces
  parallelFor(num_triangles, num_triangles > 256, [&](int t) {
    const int n[3] = {tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]};
    const double* L2 = mem.edge_rest_length_sq.data() + 3 * t;
    double d[3][3], rate[3];
    for (int k = 0; k < 3; ++k) {
      const int a = 3 * n[k], b = 3 * n[(k + 1) % 3];
      double r = 0.0;
      for (int j = 0; j < 3; ++j) {
        d[k][j] = xp[b + j] - xp[a + j];
        r += d[k][j] * (vp[b + j] - vp[a + j]);
      }
      rate[k] = r / L2[k];
    }
    const double* K = mem.edge_stiffness.data() + 9 * t;
    double* f = corners + 9 * t;
    for (int i = 0; i < 9; ++i) f[i] = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double T = scale * (K[k] * rate[0] + K[3 + k] * rate[1] + K[6 + k] * rate[2]);
      const double s = T / L2[k];
      const int a = k, b = (k + 1) % 3;
      for (int j = 0; j < 3; ++j) {
        f[3 * a + j] += s * d[k][j];
        f[3 * b + j] -= s * d[k][j];
      }
    }
  });
  gatherCornerForces(mem, corner_force, force);
}

}  // namespace core
}  // namespace inflatable_deployment
