// Damping (METHOD.md 2 and Eq 19, damping.hpp) against the modal closed form: one free node of a
// Kapton triangle, its other two corners fixed, ringing in one in-plane mode. With
// mass-proportional damping c = 2 zeta_ref omega_ref m the mode's amplitude decays as
// exp(-zeta omega t), zeta = zeta_ref omega_ref / omega; with stiffness-proportional damping
// (C = beta K) zeta = beta omega / 2. The rate is measured from successive peaks of the
// Simulator's run, the mode's omega and m computed in the test (central differences of the
// membrane force, Eq 7 by hand).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#include "membrane_fixtures.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::test_fixtures;

namespace {

constexpr int kFree = 2;          // the free corner
constexpr double kSide = 0.01;    // [m]
constexpr double kOmegaDt = 0.02; // omega dt of the runs [-]
constexpr double kZeta = 0.02;    // the mode's damping ratio in both runs [-]

Assembly triangle(const Scenario& s) {
  Positions x(3, 3);
  x.col(0) = Vec3(0.0, 0.0, 0.0);
  x.col(1) = Vec3(kSide, 0.0, 0.0);
  x.col(2) = Vec3(0.3 * kSide, 0.8 * kSide, 0.0);
  Triangles t(3, 1);
  t.col(0) << 0, 1, 2;
  Assembly a = meshAssembly(x, t, s);
  a.fixed_nodes = {0, 1};
  return a;
}

/// The free node's stiffer in-plane mode: omega [rad/s], unit direction, and its mass by Eq 7
/// (interior angle / pi x rho t A).
struct Mode {
  double omega = 0.0;
  Vec3 direction = Vec3::Zero();
  double mass = 0.0;
};

Mode stifferInPlaneMode(const Model& model) {
  const Positions& x0 = model.assembly.folded;
  MembraneTerm membrane(model);
  // K = -df/dx of the free node by central differences; the force is a cubic polynomial of x
  // (Green strain), so h = 1e-9 m leaves an error of order h^2 / L^2 ~ 1e-14 plus round-off.
  Eigen::Matrix2d k;
  const double h = 1e-9;
  for (int d = 0; d < 2; ++d) {
    Positions xp = x0, xm = x0;
    xp(d, kFree) += h;
    xm(d, kFree) -= h;
    Forces fp = Forces::Zero(3, 3), fm = Forces::Zero(3, 3);
    membrane.computeForces(model, xp, fp);
    membrane.computeForces(model, xm, fm);
    for (int r = 0; r < 2; ++r) k(r, d) = -(fp(r, kFree) - fm(r, kFree)) / (2.0 * h);
  }
  const Vec3 a = x0.col(0) - x0.col(kFree), b = x0.col(1) - x0.col(kFree);
  const double angle = std::acos(a.dot(b) / (a.norm() * b.norm()));
  const double area = 0.5 * a.cross(b).norm();
  Mode mode;
  mode.mass = angle / kPi * kRho * kT * area;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(0.5 * (k + k.transpose()));
  mode.omega = std::sqrt(eigen.eigenvalues()(1) / mode.mass);
  mode.direction = Vec3(eigen.eigenvectors()(0, 1), eigen.eigenvectors()(1, 1), 0.0);
  return mode;
}

/// The peaks of a free decay: (time [s], amplitude [m]) of each local maximum of q, refined by
/// the parabola through the three samples around it.
struct Peaks {
  std::vector<double> time, amplitude;
};

Peaks findPeaks(const std::vector<double>& q, double dt) {
  Peaks p;
  for (size_t n = 1; n + 1 < q.size(); ++n) {
    if (q[n] > 0.0 && q[n] > q[n - 1] && q[n] >= q[n + 1]) {
      const double curvature = q[n - 1] - 2.0 * q[n] + q[n + 1];
      const double shift = 0.5 * (q[n - 1] - q[n + 1]) / curvature;  // in steps, |shift| <= 1/2
      p.time.push_back((static_cast<double>(n) + shift) * dt);
      p.amplitude.push_back(q[n] - 0.25 * (q[n - 1] - q[n + 1]) * shift);
    }
  }
  return p;
}

/// Least-squares slope of ln(amplitude) against time: -(decay rate) [1/s].
double logSlope(const Peaks& p) {
  const double n = static_cast<double>(p.time.size());
  double st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0;
  for (size_t i = 0; i < p.time.size(); ++i) {
    const double y = std::log(p.amplitude[i]);
    st += p.time[i];
    sy += y;
    stt += p.time[i] * p.time[i];
    sty += p.time[i] * y;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

struct Decay {
  double rate = 0.0;        ///< measured decay rate [1/s]
  double period = 0.0;      ///< mean peak spacing [s]
  double omega = 0.0;       ///< the mode's undamped omega [rad/s]
  int peaks = 0;
};

/// Rings the mode with the scenario's damping, mass_ratio at omega_ref = ref_over_omega x omega,
/// or beta = beta_omega / omega, for `periods` periods from rest at amplitude 1e-8 m (strain
/// 1e-6: the geometric nonlinearity shifts the stiffness by that fraction).
Decay ring(double mass_ratio, double ref_over_omega, double beta_omega, int periods) {
  Scenario s = filmScenario();
  s.membrane.wrinkling = false;  // linear elasticity through the compressive half-cycles
  s.integrator.threads = 1;
  // The mode first (no damping needed for it), then the damping set from its omega.
  const Mode mode = stifferInPlaneMode(buildModel(s, triangle(s)));
  s.damping.mass_proportional_ratio = mass_ratio;
  s.damping.reference_frequency_hz = ref_over_omega * mode.omega / (2.0 * kPi);
  s.damping.stiffness_proportional_ratio = beta_omega / mode.omega;
  const double dt = kOmegaDt / mode.omega;
  s.integrator.time_step_s = dt;
  auto model = std::make_shared<const Model>(buildModel(s, triangle(s)));
  EXPECT_NEAR(model->node_mass(kFree), mode.mass, 1e-12 * mode.mass);  // Eq 7 by hand
  Simulator sim(model);
  State state;
  sim.reset(state);
  const Vec3 rest = state.node_position.col(kFree);
  state.node_position.col(kFree) = rest + 1e-8 * mode.direction;
  state.node_position_prev = state.node_position;  // at rest
  const int steps = static_cast<int>(periods * 2.0 * kPi / kOmegaDt);
  std::vector<double> q;
  q.reserve(static_cast<size_t>(steps) + 1);
  q.push_back(1e-8);
  for (int n = 0; n < steps; ++n) {
    EXPECT_TRUE(sim.step(state)) << state.pause.reason;
    q.push_back((Vec3(state.node_position.col(kFree)) - rest).dot(mode.direction));
  }
  const Peaks peaks = findPeaks(q, dt);
  Decay out;
  out.omega = mode.omega;
  out.peaks = static_cast<int>(peaks.time.size());
  if (out.peaks < 2) return out;
  out.rate = -logSlope(peaks);
  out.period = (peaks.time.back() - peaks.time.front()) / (out.peaks - 1);
  return out;
}

}  // namespace

// Mass-proportional: zeta_ref = 0.01 at omega_ref = 2 omega gives the mode zeta = 0.02, a decay
// rate zeta_ref omega_ref = 0.02 omega. The central difference with the damping inside the
// update (Eqs 21-23) decays per step by sqrt((1 - g dt/2) / (1 + g dt/2)), g = 2 zeta omega, a
// rate (g/2)(1 + (g dt)^2/12): 5e-8 off at omega dt = 0.02. Its period is 2 pi / (omega
// sqrt(1 - zeta^2)) to (omega dt)^2 / 24 = 2e-5. The peak refinement is good to (omega dt)^4
// ~ 2e-7 of the amplitude. Tolerance 1e-3 on the rate and the period: the discretisation's
// effects above are at most 2 % of it, the rest is the margin for the nonlinearity (1e-6) and
// for the fit over about 25 peaks. Against the discrete scheme's own rate the match is closer: 1e-5 (the
// nonlinearity and the peak refinement; measured 1e-7), which resolves a 0.1 % error of zeta.
TEST(DampingDecay, MassProportionalMatchesTheModalClosedForm) {
  const Decay d = ring(0.5 * kZeta, 2.0, 0.0, 25);
  ASSERT_GE(d.peaks, 20);
  const double expected_rate = 0.5 * kZeta * 2.0 * d.omega;  // zeta_ref omega_ref
  EXPECT_NEAR(d.rate / expected_rate, 1.0, 1e-3);
  const double g_dt = 2.0 * expected_rate * kOmegaDt / d.omega;  // g dt, g = c / m
  const double discrete_rate = std::log((1.0 + 0.5 * g_dt) / (1.0 - 0.5 * g_dt)) / (2.0 * kOmegaDt / d.omega);
  EXPECT_NEAR(d.rate / discrete_rate, 1.0, 1e-5);
  const double expected_period = 2.0 * kPi / (d.omega * std::sqrt(1.0 - kZeta * kZeta));
  EXPECT_NEAR(d.period / expected_period, 1.0, 1e-3);
  std::printf("[ figures  ] mass damping: decay rate %.6e 1/s vs zeta_ref omega_ref %.6e (rel. %.2e), period rel. %.2e, %d peaks\n",
              d.rate, expected_rate, d.rate / expected_rate - 1.0, d.period / expected_period - 1.0, d.peaks);
}

// Stiffness-proportional: beta = 2 zeta / omega, zeta = beta omega / 2 = 0.02, rate
// beta omega^2 / 2. The damping force uses the last half-step velocity (x(t) - x(t-dt)) / dt
// (damping.hpp), so the discrete mode decays per step by sqrt(1 - b), b = beta omega^2 dt = 2 zeta
// omega dt: a rate zeta omega (1 + b/2 + ...), 4e-4 above the closed form at omega dt = 0.02.
// Tolerance 2e-3 on the rate (that 4e-4 and the margins of the mass case) and 1e-3 on the period;
// against the discrete rate -ln(1 - b) / (2 dt), 1e-5 as in the mass case.
TEST(DampingDecay, StiffnessProportionalMatchesTheModalClosedForm) {
  const Decay d = ring(0.0, 1.0, 2.0 * kZeta, 25);
  ASSERT_GE(d.peaks, 20);
  const double beta = 2.0 * kZeta / d.omega;
  const double expected_rate = 0.5 * beta * d.omega * d.omega;
  EXPECT_NEAR(d.rate / expected_rate, 1.0, 2e-3);
  const double dt = kOmegaDt / d.omega;
  const double discrete_rate = -std::log(1.0 - beta * d.omega * d.omega * dt) / (2.0 * dt);
  EXPECT_NEAR(d.rate / discrete_rate, 1.0, 1e-5);
  const double expected_period = 2.0 * kPi / (d.omega * std::sqrt(1.0 - kZeta * kZeta));
  EXPECT_NEAR(d.period / expected_period, 1.0, 1e-3);
  // Undamped, the same run keeps its amplitude (the reference for "no numerical damping").
  const Decay free = ring(0.0, 1.0, 0.0, 10);
  EXPECT_LT(std::abs(free.rate), 1e-4 * expected_rate);
  std::printf("[ figures  ] stiffness damping: decay rate %.6e 1/s vs beta omega^2 / 2 %.6e (rel. %.2e), period rel. %.2e; "
              "undamped rate %.2e 1/s\n",
              d.rate, expected_rate, d.rate / expected_rate - 1.0, d.period / expected_period - 1.0, free.rate);
}
