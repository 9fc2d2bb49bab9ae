#include "inflatable_deployment/core/forces/rigid_body.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace inflatable_deployment {
namespace core {

namespace {
Eigen::Quaterniond toQuaternion(const Eigen::Vector4d& q) { return Eigen::Quaterniond(q(0), q(1), q(2), q(3)); }
}  // namespace

void resetRigidBody(const RigidBodyModel& body, int index, State& state) {
  state.rigid_body_position.col(index) = body.initial_com;
  state.rigid_body_position_prev.col(index) = body.initial_com;
  state.rigid_body_orientation.col(index) << 1.0, 0.0, 0.0, 0.0;
  state.rigid_body_angular_momentum.col(index).setZero();
}

RigidBodyStepResult stepRigidBody(const Model& model, const RigidBodyModel& body, int index, const State& state,
                                  const Forces& force, double dt, Vec3& com_next, Eigen::Vector4d& orientation_next,
                                  Vec3& momentum_next, Positions& x_next) {
  RigidBodyStepResult out;
  const Vec3 c = state.rigid_body_position.col(index);
  const Vec3 c_prev = state.rigid_body_position_prev.col(index);
  const Eigen::Quaterniond q = toQuaternion(state.rigid_body_orientation.col(index));
  const Mat3 R = q.toRotationMatrix();
  const Vec3 L_prev = state.rigid_body_angular_momentum.col(index);

  // Resultant and torque about the COM
  Vec3 F = Vec3::Zero(), tau = Vec3::Zero();
  for (int node : body.nodes) {
    F += force.col(node);
    tau += (state.node_position.col(node) - c).cross(force.col(node));
  }
  const Vec3 body_com = c + R * body.body_com_offset;
  if (model.scenario.gravity.enabled) {
    const auto& a = model.scenario.gravity.acceleration_m_s2;
    const Vec3 weight = body.body_mass * Vec3(a[0], a[1], a[2]);
    F += weight;
    tau += (R * body.body_com_offset).cross(weight);
    out.gravity_potential = -weight.dot(body_com);
  }

  // Translation (central difference with mass-proportional damping rate g)
  const double g = 2.0 * model.scenario.damping.mass_proportional_ratio * model.damping_reference_omega;
  const double lo = 1.0 - 0.5 * g * dt, hi = 1.0 + 0.5 * g * dt;
  com_next = (dt * dt / body.total_mass * F + 2.0 * c - lo * c_prev) / hi;

  // Rotation: angular momentum leapfrog, exponential map of the orientation
  const Mat3 I_world_inv = R * body.inertia.inverse() * R.transpose();
  momentum_next = (lo * L_prev + dt * tau) / hi;
  const Vec3 omega = I_world_inv * momentum_next;
  const double angle = omega.norm() * dt;
  Eigen::Quaterniond q_next = q;
  if (angle > 0.0) q_next = Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega.normalized())) * q;
  q_next.normalize();
  orientation_next << q_next.w(), q_next.x(), q_next.y(), q_next.z();

  // Attached nodes follow the body
  const Mat3 R_next = q_next.toRotationMatrix();
  for (size_t i = 0; i < body.nodes.size(); ++i) {
    x_next.col(body.nodes[i]) = com_next + R_next * body.node_offset.col(static_cast<int>(i));
  }

  // Energies: leapfrog kinetic, damping work centred at t
  const Vec3 dc_minus = c - c_prev, dc_plus = com_next - c;
  out.kinetic = 0.5 * body.total_mass * dc_minus.dot(dc_plus) / (dt * dt) + 0.5 * L_prev.dot(I_world_inv * momentum_next);
  const Vec3 f_damp = -body.total_mass * g * (dc_minus + dc_plus) / (2.0 * dt);
  const Vec3 tau_damp = -0.5 * g * (L_prev + momentum_next);
  const Vec3 omega_prev = I_world_inv * L_prev;
  out.damping_work = f_damp.dot(dc_minus + dc_plus) / 2.0 + tau_damp.dot(omega_prev + omega) * dt / 2.0;
  out.damping_work_half = f_damp.dot(dc_plus) / 2.0 + tau_damp.dot(omega) * dt / 2.0;
  return out;
}

}  // namespace core
}  // namespace inflatable_deployment
