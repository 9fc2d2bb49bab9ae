#include "inflatable_deployment/core/forces/membrane.hpp"

#include <cmath>

#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {

MembraneTerm::MembraneTerm(const Model& model) {
  const int num_triangles = model.numTriangles();
  corner_force_.setZero(9, num_triangles);
  triangle_stress_.setZero(3, num_triangles);
  triangle_energy_.setZero(num_triangles);
  triangle_state_.assign(num_triangles, TriangleState::Taut);
  sum_.reserve(num_triangles);
}

double MembraneTerm::compute(StepContext& ctx, Forces& force) { return computeForces(ctx.model, ctx.state.node_position, force); }

bool MembraneTerm::implicitForce(const StepContext& ctx, const Positions& x, const Velocities& /*v*/, Forces& force, double& energy) {
  energy = computeForces(ctx.model, x, force);
  return true;
}

double MembraneTerm::computeForces(const Model& model, const Positions& x, Forces& force) {
  const MembraneModel& mem = model.membrane;
  const int num_triangles = model.numTriangles();
  const int* tri = model.assembly.triangles.data();
  const double* xp = x.data();
  const bool wrinkling = mem.wrinkling;
  const double residual = mem.slack_residual_factor;

  // Pass 1: per-triangle tensions and corner forces
  parallelFor(num_triangles, num_triangles > 256, [&](int t) {
    const int n[3] = {tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]};
    double d[3][3];  // edge vectors d_k = x_{k+1} - x_k
    double eps[3];   // Green edge strains
    const double* L2 = mem.edge_rest_length_sq.data() + 3 * t;
    for (int k = 0; k < 3; ++k) {
      const double* a = xp + 3 * n[k];
      const double* b = xp + 3 * n[(k + 1) % 3];
      d[k][0] = b[0] - a[0];
      d[k][1] = b[1] - a[1];
      d[k][2] = b[2] - a[2];
      const double l2 = d[k][0] * d[k][0] + d[k][1] * d[k][1] + d[k][2] * d[k][2];
      eps[k] = (l2 - L2[k]) / (2.0 * L2[k]);
    }
    // Green strain (exx, eyy, gxy) and SVK stress S = D e
    const double* Bi = mem.strain_from_edge_strain.data() + 9 * t;  // column-major
    const double e[3] = {Bi[0] * eps[0] + Bi[3] * eps[1] + Bi[6] * eps[2], Bi[1] * eps[0] + Bi[4] * eps[1] + Bi[7] * eps[2],
                         Bi[2] * eps[0] + Bi[5] * eps[1] + Bi[8] * eps[2]};
    const double* D = mem.elasticity.data() + 9 * t;
    double S[3] = {D[0] * e[0] + D[3] * e[1] + D[6] * e[2], D[1] * e[0] + D[4] * e[1] + D[7] * e[2],
                   D[2] * e[0] + D[5] * e[1] + D[8] * e[2]};
    const double volume = mem.triangle_rest_area(t) * mem.triangle_thickness(t);
    double energy = 0.5 * volume * (e[0] * S[0] + e[1] * S[1] + e[2] * S[2]);
    TriangleState state = TriangleState::Taut;

    // Tension field: taut (s2 > 0), slack (e1 <= 0), wrinkled (otherwise)
    if (wrinkling) {
      const double s_mean = 0.5 * (S[0] + S[1]);
      const double s_radius = std::sqrt(0.25 * (S[0] - S[1]) * (S[0] - S[1]) + S[2] * S[2]);
      if (s_mean - s_radius <= 0.0) {
        const double e_half_diff = 0.5 * (e[0] - e[1]);
        const double e_radius = std::sqrt(e_half_diff * e_half_diff + 0.25 * e[2] * e[2]);
        const double e1 = 0.5 * (e[0] + e[1]) + e_radius;
        if (e1 <= 0.0 || e_radius <= 0.0) {
          state = TriangleState::Slack;
          S[0] *= residual;
          S[1] *= residual;
          S[2] *= residual;
          energy *= residual;
        } else {
          state = TriangleState::Wrinkled;
          const double cos2 = e_half_diff / e_radius;  // cos 2 phi
          const double sin2 = 0.5 * e[2] / e_radius;   // sin 2 phi
          const double E = mem.triangle_youngs_modulus(t);
          // S = S_w + r (S_svk - S_w): uniaxial E e1 along the major strain, plus the residual
          const double Sw[3] = {E * e1 * 0.5 * (1.0 + cos2), E * e1 * 0.5 * (1.0 - cos2), E * e1 * 0.5 * sin2};
          const double energy_w = 0.5 * volume * E * e1 * e1;
          for (int j = 0; j < 3; ++j) S[j] = Sw[j] + residual * (S[j] - Sw[j]);
          energy = energy_w + residual * (energy - energy_w);
        }
      }
    }
    // Edge tensions T = A0 t B^-T S
    const double* G = mem.tension_from_stress.data() + 9 * t;
    const double T[3] = {G[0] * S[0] + G[3] * S[1] + G[6] * S[2], G[1] * S[0] + G[4] * S[1] + G[7] * S[2],
                         G[2] * S[0] + G[5] * S[1] + G[8] * S[2]};
    // Corner forces
    double* f = corner_force_.data() + 9 * t;
    for (int i = 0; i < 9; ++i) f[i] = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double s = T[k] / L2[k];
      const int a = k, b = (k + 1) % 3;
      for (int j = 0; j < 3; ++j) {
        f[3 * a + j] += s * d[k][j];
        f[3 * b + j] -= s * d[k][j];
      }
    }
    triangle_stress_(0, t) = S[0];
    triangle_stress_(1, t) = S[1];
    triangle_stress_(2, t) = S[2];
    triangle_energy_(t) = energy;
    triangle_state_[t] = state;
  });

  // Pass 2: per-node gather, fixed order
  gatherCornerForces(mem, corner_force_, force);
  const double* te = triangle_energy_.data();
  return sum_(num_triangles, [te](int t) { return te[t]; });
}

void gatherCornerForces(const MembraneModel& membrane, const Eigen::Matrix<double, 9, Eigen::Dynamic>& corner_force, Forces& force) {
  const int num_nodes = static_cast<int>(membrane.node_corner_offset.size()) - 1;
  const int* offset = membrane.node_corner_offset.data();
  const int* corner = membrane.node_corner.data();
  const double* cf = corner_force.data();
  double* out = force.data();
  parallelFor(num_nodes, num_nodes > 256, [&](int i) {
    double fx = 0.0, fy = 0.0, fz = 0.0;
    for (int c = offset[i]; c < offset[i + 1]; ++c) {
      const double* f = cf + 3 * corner[c];  // corner index 3 t + k -> rows 3k of column t
      fx += f[0];
      fy += f[1];
      fz += f[2];
    }
    out[3 * i] += fx;
    out[3 * i + 1] += fy;
    out[3 * i + 2] += fz;
  });
}

}  // namespace core
}  // namespace inflatable_deployment
