#pragma once
/// @file damping.hpp
/// Viscous damping (METHOD.md 2 and Eq 19).
/// - Mass-proportional, per node: c_i = 2 zeta omega_ref m_i (Model::node_damping), zeta =
///   damping.mass_proportional_ratio, omega_ref = 2 pi reference_frequency_hz or, if that is 0,
///   pi c_min / L_max (the lowest longitudinal estimate of the unstressed mesh). So zeta is the
///   damping ratio at omega_ref (a mode at omega gets zeta omega_ref / omega). It is applied
///   inside the central-difference update, Eqs 21-23 (implicit in x(t+dt), no stability cost);
///   the Simulator books its work -c_i |x(t+dt) - x(t-dt)|^2 / (4 dt) as dissipated.
/// - Stiffness-proportional, on edge strain rates (this term, Dissipative, when beta > 0):
///   T_d = beta K_e d(eps)/dt with d(eps_k)/dt = d_k . (v_{k+1} - v_k) / L_k^2, v the last
///   half-step velocity (x(t) - x(t-dt)) / dt; the full K_e is used whatever the wrinkling state.

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

/// Adds -scale K_e(x) v to `force`: every triangle's material edge stiffness K_e (Model's
/// membrane.edge_stiffness, the full matrix whatever the wrinkling state) at positions x, applied
/// to v (3 x num_nodes), T = scale K_e d_k . (v_{k+1} - v_k) / L_k^2 per edge. With scale = beta
/// and v the velocities it is the stiffness-proportional damping force; with scale = 1 at the
/// unstressed positions it is -K v, the membrane's linear stiffness (the stable-step estimate).
/// `corner_force` is scratch, 9 x num_triangles.
void addEdgeStiffnessForces(const Model& model, const Positions& x, const Eigen::Matrix3Xd& v, double scale,
                            Eigen::Matrix<double, 9, Eigen::Dynamic>& corner_force, Forces& force);

class StiffnessDampingTerm : public ForceTerm {
 public:
  explicit StiffnessDampingTerm(const Model& model);
  const char* name() const override { return "damping"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Dissipative; }
  double compute(StepContext& ctx, Forces& force) override;
  bool implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) override;
  /// Adds the damping forces at positions x and velocities v (3 x num_nodes) to `force`.
  void addForces(const Model& model, const Positions& x, const Velocities& v, Forces& force);

 private:
  Eigen::Matrix<double, 9, Eigen::Dynamic> corner_force_;  ///< [N] 9 x num_triangles
};

}  // namespace core
}  // namespace inflatable_deployment
