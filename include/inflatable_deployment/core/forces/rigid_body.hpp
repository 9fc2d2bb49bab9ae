#pragma once
/// @file rigid_body.hpp
/// Rigid bodies carried kinematically by their attached nodes (the validation tube's tip
/// column). Scheme (exact rigid attachment): the body and its attached nodes form one cluster
/// of mass M (body + the nodes' lumped mass) and inertia I (solid cylinder about its own COM,
/// shifted, plus the nodes' point masses), integrated with the same central difference as the
/// nodes:
///   translation: (1 + g dt/2) c(t+dt) = dt^2 F / M + 2 c(t) - (1 - g dt/2) c(t-dt)
///   rotation:    (1 + g dt/2) L(t+dt/2) = (1 - g dt/2) L(t-dt/2) + dt tau
///                q(t+dt) = exp(dt I_w^-1 L(t+dt/2)) q(t),  I_w = R I R^T
/// with F, tau the resultant and torque about c of all forces on the attached nodes (plus the
/// body's weight at its own COM when gravity is on), g = 2 zeta omega_ref the mass-proportional
/// damping rate. The attached nodes are then placed at c + R r_i. Kinetic energy (leapfrog
/// form) 1/2 M v(t-dt/2).v(t+dt/2) + 1/2 L(t-dt/2).I_w^-1 L(t+dt/2).

#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// What one body step produced, for the energy books [J].
struct RigidBodyStepResult {
  double kinetic = 0.0;           ///< leapfrog kinetic energy at t
  double damping_work = 0.0;      ///< work of the damping force and torque over the step (<= 0), centred at t
  double damping_work_half = 0.0; ///< its half from t to t + dt/2 (for energies reported at t)
  double gravity_potential = 0.0; ///< -m_body g . x_body_com at t
};

/// Sets the body's pose in `state` from the model (identity orientation, zero momentum).
void resetRigidBody(const RigidBodyModel& body, int index, State& state);

/// Advances body `index` by dt from the total nodal forces `force`; writes c(t+dt), q(t+dt),
/// L(t+dt/2) into the out-parameters and the attached nodes' positions into x_next.
RigidBodyStepResult stepRigidBody(const Model& model, const RigidBodyModel& body, int index, const State& state,
                                  const Forces& force, double dt, Vec3& com_next, Eigen::Vector4d& orientation_next,
                                  Vec3& momentum_next, Positions& x_next);

}  // namespace core
}  // namespace inflatable_deployment
