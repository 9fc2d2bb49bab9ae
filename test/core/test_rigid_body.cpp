// A rigid body in free flight (rigid_body.hpp, model.hpp): a column carried by a ring of six
// nodes (their triangles on the ring too, so the cluster is rigid and the membrane unstrained),
// spinning about a non-principal axis and drifting, with no force. Its world angular momentum
// L = R I R^T omega, computed in the test from the body's orientations and an inertia tensor
// built here (Eq 7 node masses, the solid cylinder, parallel axes), stays L(0); its kinetic
// energy stays 1/2 omega . I_w omega; its centre of mass moves uniformly; its orientation follows
// an independent RK4 integration of the free rigid body.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <memory>

#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#include "membrane_fixtures.hpp"
#include "simulator_fixtures.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::test_fixtures;

namespace {

constexpr int kRing = 6;
constexpr double kBodyMass = 2e-4, kBodyRadius = 0.005, kBodyHeight = 0.08;  // [kg, m, m]

// An irregular planar hexagon (CCW seen from +z) fanned from node 0: the fan gives node 0 more
// mass than the others and the radii differ, so the cluster's three principal moments differ.
Assembly ringAssembly(const Scenario& s) {
  Positions x(3, kRing);
  for (int j = 0; j < kRing; ++j) {
    const double phi = 2.0 * kPi * j / kRing;
    const double r = 0.02 * (1.0 + 0.25 * std::sin(1.3 * j + 0.4));
    x.col(j) = Vec3(r * std::cos(phi), r * std::sin(phi), 0.0);
  }
  Triangles t(3, kRing - 2);
  for (int k = 0; k < kRing - 2; ++k) t.col(k) << 0, k + 1, k + 2;
  Assembly a = meshAssembly(x, t, s);
  RigidBodyAttachment body = columnBody("column", {0, 1, 2, 3, 4, 5}, kBodyMass);
  body.radius_m = kBodyRadius;
  body.height_m = kBodyHeight;
  a.rigid_bodies.push_back(body);
  return a;
}

// The cluster's mass [kg], centre of mass [m] and inertia about it [kg m^2], from the definitions:
// Eq 7 node masses (interior angle / pi x rho t A), the solid cylinder on the ring's axis (+z,
// COM height / 2 above the ring's centroid), the parallel-axis shift, the nodes as point masses.
struct Cluster {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};

Cluster referenceCluster(const Assembly& a) {
  Eigen::VectorXd node_mass = Eigen::VectorXd::Zero(kRing);
  for (int k = 0; k < a.triangles.cols(); ++k) {
    const Vec3 p[3] = {a.folded.col(a.triangles(0, k)), a.folded.col(a.triangles(1, k)), a.folded.col(a.triangles(2, k))};
    const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    for (int c = 0; c < 3; ++c) {
      const Vec3 u = p[(c + 1) % 3] - p[c], v = p[(c + 2) % 3] - p[c];
      const double angle = std::acos(u.dot(v) / (u.norm() * v.norm()));
      node_mass(a.triangles(c, k)) += angle / kPi * kRho * kT * area;
    }
  }
  Vec3 centroid = Vec3::Zero();
  for (int j = 0; j < kRing; ++j) centroid += a.folded.col(j);
  centroid /= kRing;
  const Vec3 body_com = centroid + 0.5 * kBodyHeight * Vec3::UnitZ();
  Cluster c;
  c.mass = node_mass.sum() + kBodyMass;
  c.com = kBodyMass * body_com;
  for (int j = 0; j < kRing; ++j) c.com += node_mass(j) * a.folded.col(j);
  c.com /= c.mass;
  const double i_axial = 0.5 * kBodyMass * kBodyRadius * kBodyRadius;
  const double i_transverse = kBodyMass * (3.0 * kBodyRadius * kBodyRadius + kBodyHeight * kBodyHeight) / 12.0;
  c.inertia = Vec3(i_transverse, i_transverse, i_axial).asDiagonal();
  auto point = [&](double m, const Vec3& r) { c.inertia += m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose()); };
  point(kBodyMass, body_com - c.com);
  for (int j = 0; j < kRing; ++j) point(node_mass(j), a.folded.col(j) - c.com);
  return c;
}

Eigen::Quaterniond quaternionOf(const State& s) {
  const Eigen::Vector4d q = s.rigid_body_orientation.col(0);
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3));
}

// The free rigid body by RK4 in the world frame: dq/dt = 1/2 (0, omega) q, omega = R I^-1 R^T L,
// L constant, over `steps` steps of h from orientation q.
Eigen::Quaterniond referenceOrientation(const Mat3& inertia, const Vec3& L, Eigen::Quaterniond q, double h, long long steps) {
  const Mat3 inverse = inertia.inverse();
  auto rate = [&](const Eigen::Quaterniond& p) {
    const Mat3 R = p.normalized().toRotationMatrix();
    const Vec3 w = R * inverse * R.transpose() * L;
    Eigen::Quaterniond d = Eigen::Quaterniond(0.0, w.x(), w.y(), w.z()) * p;
    d.coeffs() *= 0.5;
    return d;
  };
  auto plus = [](const Eigen::Quaterniond& p, const Eigen::Quaterniond& d, double s) {
    Eigen::Quaterniond out;
    out.coeffs() = p.coeffs() + s * d.coeffs();
    return out;
  };
  for (long long n = 0; n < steps; ++n) {
    const Eigen::Quaterniond k1 = rate(q);
    const Eigen::Quaterniond k2 = rate(plus(q, k1, 0.5 * h));
    const Eigen::Quaterniond k3 = rate(plus(q, k2, 0.5 * h));
    const Eigen::Quaterniond k4 = rate(plus(q, k3, h));
    q.coeffs() += h / 6.0 * (k1.coeffs() + 2.0 * k2.coeffs() + 2.0 * k3.coeffs() + k4.coeffs());
    q.normalize();
  }
  return q;
}

struct FreeFlight {
  double worst_momentum = 0.0;   ///< max |L_test - L(0)| / |L(0)|
  double worst_energy = 0.0;     ///< max |T_test / T(0) - 1|
  double worst_books = 0.0;      ///< max |state kinetic energy / (1/2 L . I_w^-1 L + 1/2 M v^2) - 1|
  double worst_com = 0.0;        ///< max |c - (c0 + v0 t)| [m]
  double worst_rigidity = 0.0;   ///< max change of a node-to-node distance [m]
  double orientation_error = 0.0;  ///< angle between the final orientation and the RK4 one [rad]
  double omega_dt = 0.0;         ///< |omega| dt of the run
  double anisotropy = 0.0;       ///< (I_max - I_min) / I_min of the reference inertia
  double turned = 0.0;           ///< |omega| t at the end [rad]
};

/// The run: omega0 [rad/s] about the cluster COM, v0 [m/s], for `duration` [s] at dt = the stable
/// step x step_fraction.
FreeFlight fly(const Vec3& omega0, const Vec3& v0, double duration, double step_fraction) {
  Scenario s = filmScenario();
  s.integrator.threads = 1;
  const Assembly a = ringAssembly(s);
  {
    auto probe = std::make_shared<const Model>(buildModel(s, a));
    s.integrator.time_step_s = step_fraction * Simulator(probe).stableStep().limit_s;
  }
  auto model = std::make_shared<const Model>(buildModel(s, a));
  const Cluster ref = referenceCluster(a);
  const double dt = s.integrator.time_step_s;
  Simulator sim(model);
  State state;
  sim.reset(state);
  // The cluster as the model built it: COM and mass (the inertia is checked through the motion).
  EXPECT_LT((Vec3(state.rigid_body_position.col(0)) - ref.com).norm(), 1e-15);
  EXPECT_NEAR(model->rigid_bodies[0].total_mass, ref.mass, 1e-15 * ref.mass);
  // Initial motion: L(-dt/2) = I omega0 (orientation identity), c(-dt) = c0 - v0 dt, the attached
  // nodes' previous positions along.
  const Vec3 L0 = ref.inertia * omega0;
  const Vec3 c0 = state.rigid_body_position.col(0);
  state.rigid_body_angular_momentum.col(0) = L0;
  state.rigid_body_position_prev.col(0) = c0 - v0 * dt;
  for (int j = 0; j < kRing; ++j) state.node_position_prev.col(j) = state.node_position.col(j) - v0 * dt;
  const double t0_energy = 0.5 * omega0.dot(ref.inertia * omega0);
  const Mat3 inverse = ref.inertia.inverse();
  Mat3 distance0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) distance0(i, j) = (state.node_position.col(i) - state.node_position.col(3 + j)).norm();

  FreeFlight out;
  out.omega_dt = omega0.norm() * dt;
  const Eigen::SelfAdjointEigenSolver<Mat3> principal(ref.inertia);
  out.anisotropy = (principal.eigenvalues()(2) - principal.eigenvalues()(0)) / principal.eigenvalues()(0);
  const long long steps = static_cast<long long>(std::llround(duration / dt));
  Eigen::Quaterniond q_prev = quaternionOf(state);
  for (long long n = 0; n < steps; ++n) {
    const Mat3 R_before = quaternionOf(state).toRotationMatrix();
    EXPECT_TRUE(sim.step(state)) << state.pause.reason;
    if (state.pause.paused) break;
    const Eigen::Quaterniond q = quaternionOf(state);
    // omega over the step from the two orientations (its axis-angle), L and T at the step's
    // midpoint orientation (slerp): scheme-agnostic, second-order estimates of L(t) and T(t).
    const Eigen::AngleAxisd turn(q * q_prev.inverse());
    const Vec3 omega = turn.angle() / dt * turn.axis();
    const Mat3 R_mid = q_prev.slerp(0.5, q).toRotationMatrix();
    const Mat3 I_world = R_mid * ref.inertia * R_mid.transpose();
    const Vec3 L = I_world * omega;
    out.worst_momentum = std::max(out.worst_momentum, (L - L0).norm() / L0.norm());
    out.worst_energy = std::max(out.worst_energy, std::abs(0.5 * omega.dot(L) / t0_energy - 1.0));
    // The books: kinetic energy at t (the step's start) in leapfrog form, with L held.
    const double books = 0.5 * L0.dot(R_before * inverse * R_before.transpose() * L0) + 0.5 * ref.mass * v0.squaredNorm();
    out.worst_books = std::max(out.worst_books, std::abs(state.energy.kinetic / books - 1.0));
    out.worst_com = std::max(out.worst_com, (Vec3(state.rigid_body_position.col(0)) - (c0 + v0 * (n + 1) * dt)).norm());
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out.worst_rigidity = std::max(out.worst_rigidity, std::abs((state.node_position.col(i) - state.node_position.col(3 + j)).norm() - distance0(i, j)));
    q_prev = q;
  }
  out.turned = omega0.norm() * steps * dt;
  // The reference: RK4 at a tenth of the step from the identity at t = 0 with L0, over the same time.
  const Eigen::Quaterniond q_ref = referenceOrientation(ref.inertia, L0, Eigen::Quaterniond::Identity(), dt / 10.0, 10 * steps);
  out.orientation_error = Eigen::AngleAxisd(quaternionOf(state) * q_ref.inverse()).angle();
  return out;
}

}  // namespace

// omega0 = (4, -3, 6) rad/s, off every principal axis; 0.1 m/s drift; 0.3 s (about 2.3 rad).
// With a = (I_max - I_min) / I_min of the reference inertia:
// - L: the scheme keeps its L(t + dt/2) exactly and turns by exp(dt I_w(t)^-1 L); the midpoint
//   inertia of the estimate above is that of t turned by |omega| dt / 2, which changes I_w omega
//   by at most |omega| dt (I_max - I_min) |omega|: tolerance |omega| dt a relative (a wrong
//   inertia, e.g. without the nodes' masses, moves L by percent).
// - T: that share again, plus the first-order drift of the step's energy over the angle turned:
//   |omega| dt a (1 + |omega| t).
// - the books: the Simulator's kinetic energy is exactly 1/2 L . I_w(t)^-1 L + 1/2 M v^2:
//   1e-12 (round-off).
// - c(t) = c0 + v0 t: zero force, the central difference is exact but for round-off, steps x
//   eps x |c| = 1.2e5 x 1e-16 x 0.03 m: 1e-12 m.
// - rigidity: node distances to 1e-15 m (they are set as c + R r_i).
// - orientation against RK4: the exponential-map step with the start-of-step inertia is first
//   order (exact for an isotropic body, whose omega is constant), error ~ |omega| dt a |omega| t:
//   tolerance that, and halving dt must halve the error (1.6 to 2.4 x smaller), which pins the order.
TEST(RigidBody, FreeSpinConservesAngularMomentumAndEnergy) {
  const Vec3 omega0(4.0, -3.0, 6.0), v0(0.1, -0.05, 0.02);
  const FreeFlight run = fly(omega0, v0, 0.3, 0.9);
  const FreeFlight fine = fly(omega0, v0, 0.3, 0.45);
  const double a = run.anisotropy;
  ASSERT_GT(a, 0.1);  // a rigid body that is far from isotropic
  EXPECT_LT(run.worst_momentum, run.omega_dt * a);
  EXPECT_LT(run.worst_energy, run.omega_dt * a * (1.0 + run.turned));
  EXPECT_LT(run.worst_books, 1e-12);
  EXPECT_LT(run.worst_com, 1e-12);
  EXPECT_LT(run.worst_rigidity, 1e-15);
  EXPECT_LT(run.orientation_error, run.omega_dt * a * run.turned);
  const double ratio = run.orientation_error / fine.orientation_error;
  EXPECT_GT(ratio, 1.6);
  EXPECT_LT(ratio, 2.4);
  std::printf("[ figures  ] free spin: anisotropy %.3f, |omega| dt %.2e, turned %.2f rad; max |dL|/|L| %.2e, max |dT/T| %.2e, "
              "books %.1e, COM %.1e m, rigidity %.1e m; orientation vs RK4 %.2e rad (%.2e at dt/2, ratio %.2f)\n",
              a, run.omega_dt, run.turned, run.worst_momentum, run.worst_energy, run.worst_books, run.worst_com,
              run.worst_rigidity, run.orientation_error, fine.orientation_error, ratio);
}
