#pragma once
/// @file membrane.hpp
/// Constant-strain triangles as edge springs (METHOD.md 2, Eq 8) with the tension-field
/// wrinkling model. Per triangle t, edge k (corner k -> k + 1):
///   eps_k = (l_k^2 - L_k^2) / (2 L_k^2)              Green edge strain
///   taut:     T = K_e eps                             (K_e = A0 t B^-T D B^-1)
///   slack:    T = r K_e eps          (e1 <= 0, r = slack_residual_factor)
///   wrinkled: T = A0 t B^-T S,  S = S_w + r (S_svk - S_w),  S_w = E e1 [c^2, s^2, c s] along the
///             major strain (taut iff the SVK minor principal stress s2 > 0)
///   force on corner k: +T_k d_k / L_k^2, on corner k + 1: -T_k d_k / L_k^2 (d_k = x_{k+1} - x_k)
/// Energy: the Saint-Venant-Kirchhoff energy W_svk = 1/2 eps^T K_e eps (taut), r W_svk (slack),
/// W_w + r (W_svk - W_w) with W_w = 1/2 A0 t E e1^2 (wrinkled); the forces are exactly minus its
/// gradient. Applying the residual r in the wrinkled state too keeps the energy continuous across
/// the wrinkled/slack boundary (e1 = 0), where r W_svk of a strongly compressed triangle would
/// otherwise jump (measured: a 20 % energy-balance error in a crumpling free sheet, now 0.3 %).
/// With r = 0 the wrinkled stress is exactly uniaxial and the slack stress exactly zero.
/// Parallel (OpenMP) in two passes, bit-identical for any thread count: per-triangle corner
/// forces into a buffer, then a per-node gather over the model's node -> corner list.

#include <vector>

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

enum class TriangleState : signed char { Taut = 0, Wrinkled = 1, Slack = 2 };

class MembraneTerm : public ForceTerm {
 public:
  explicit MembraneTerm(const Model& model);
  const char* name() const override { return "membrane"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
  bool implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) override;

  /// Adds the membrane forces at positions x (3 x num_nodes) to `force`; returns the energy [J].
  double computeForces(const Model& model, const Positions& x, Forces& force);

  const Eigen::Matrix3Xd& triangleStress() const { return triangle_stress_; }   ///< 2nd Piola-Kirchhoff stress (S_xx, S_yy, S_xy) in the rest frame [Pa] 3 x T
  const std::vector<TriangleState>& triangleState() const { return triangle_state_; }  ///< (num_triangles)
  const Eigen::VectorXd& triangleEnergy() const { return triangle_energy_; }   ///< [J] (num_triangles)

 private:
  Eigen::Matrix<double, 9, Eigen::Dynamic> corner_force_;  ///< [N] 9 x T: corner k force in rows 3k..3k+2
  Eigen::Matrix3Xd triangle_stress_;                        ///< [Pa] 3 x T
  Eigen::VectorXd triangle_energy_;                         ///< [J] (T)
  std::vector<TriangleState> triangle_state_;               ///< (T)
  ChunkedSum sum_;
};

/// Adds per-node sums of per-triangle corner forces (9 x T buffer) into force, in the model's
/// fixed node -> corner order, in parallel over nodes.
void gatherCornerForces(const MembraneModel& membrane, const Eigen::Matrix<double, 9, Eigen::Dynamic>& corner_force, Forces& force);

}  // namespace core
}  // namespace inflatable_deployment
