// Explicit central-difference integration (METHOD.md 7): stable step estimate, refusal and
// sub-stepping, boundedness just below the limit, energy conservation and the damped balance.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/damping.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#include "membrane_fixtures.hpp"
#include "simulator_fixtures.hpp"

using namespace inflatable_deployment::core;

namespace {

using namespace test_fixtures;


double flatEnergy(const Scenario& s, const Assembly& a, double stretch) {
  const Model model = buildModel(s, a);
  MembraneTerm term(model);
  Forces f = Forces::Zero(3, model.numNodes());
  return term.computeForces(model, a.unstressed * stretch, f);
}

/// 20,000 steps of dt (or until the guard pauses), the stable-step estimate bypassed by a fake
/// slow wave speed (it feeds only the estimate and the automatic damping reference, unused here).
State runBeyondTheEstimate(const Scenario& s, const Assembly& a, double dt) {
  Model fast = buildModel(s, a);
  fast.membrane.triangle_wave_speed *= 0.25;
  fast.scenario.integrator.time_step_s = dt;
  Simulator unstable(std::make_shared<const Model>(fast));
  State blow;
  unstable.reset(blow);
  unstable.run(blow, 20000 * dt);
  return blow;
}

}  // namespace

TEST(Integrator, StableStepFollowsTheMeshRule) {
  const Scenario s = filmScenario();
  const Model model = buildModel(s, sheetAssembly(8, 8, 0.1, 0.1, s));
  const StableStepEstimate est = estimateStableTimeStep(model);
  const double h = 0.0125 / std::sqrt(2.0);  // hypotenuse altitude of the right triangles
  const double c = std::sqrt(kE / (kRho * (1 - kNu * kNu)));
  EXPECT_NEAR(est.membrane_s, 0.866 * h / c, 1e-12 * est.membrane_s);
  EXPECT_TRUE(std::isinf(est.bars_s));
  EXPECT_DOUBLE_EQ(est.limit_s, est.membrane_s);
  std::printf("sheet 8x8: stable limit %.4g s\n", est.limit_s);
  // damping lowers it
  Scenario damped = s;
  damped.damping.stiffness_proportional_ratio = 1e-7;
  EXPECT_LT(estimateStableTimeStep(buildModel(damped, sheetAssembly(8, 8, 0.1, 0.1, s))).limit_s, est.limit_s);
}

TEST(Integrator, RefusesAStepAboveTheLimitAndSubstepsOnRequest) {
  Scenario s = filmScenario();
  const Assembly a = sheetAssembly(8, 8, 0.1, 0.1, s);
  const double limit = estimateStableTimeStep(buildModel(s, a)).limit_s;
  s.integrator.time_step_s = 1.01 * limit;
  auto model = std::make_shared<const Model>(buildModel(s, a));
  try {
    Simulator sim(model);
    FAIL() << "a step above the limit was accepted";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("stable limit " + toText(limit)), std::string::npos) << e.what();
  }
  s.integrator.substep_if_unstable = true;
  Simulator sub(std::make_shared<const Model>(buildModel(s, a)));
  EXPECT_EQ(sub.timeStep().substeps, 2);
  EXPECT_NEAR(sub.timeStep().substep_s, 0.505 * limit, 1e-12 * limit);
  s.integrator.substep_if_unstable = false;
  s.integrator.time_step_s = 0.0;
  Simulator automatic(std::make_shared<const Model>(buildModel(s, a)));
  EXPECT_DOUBLE_EQ(automatic.timeStep().step_s, 0.9 * limit);
}

TEST(Integrator, BoundedJustBelowTheLimitAndTheTrueLimitIsAboveTheEstimate) {
  Scenario s = filmScenario();
  s.membrane.wrinkling = false;  // linear SVK about the rest state: the power iteration is exact
  const Assembly a0 = sheetAssembly(8, 8, 0.1, 0.1, s);
  const double limit = estimateStableTimeStep(buildModel(s, a0)).limit_s;
  // small random in-plane perturbation: excites the highest modes
  Assembly a = a0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1e-6, 1e-6);
  for (int i = 0; i < a.folded.cols(); ++i) a.folded.col(i) += Vec3(u(rng), u(rng), 0.0);

  // True limit 2 / omega_max by power iteration on M^-1 K (linear at rest)
  const Model lin = buildModel(s, a0);
  MembraneTerm term(lin);
  const int n = lin.numNodes();
  Eigen::Matrix3Xd v = Eigen::Matrix3Xd::Random(3, n);
  v.row(2).setZero();
  double lambda = 0.0;
  for (int it = 0; it < 3000; ++it) {
    const double h = 1e-9 / v.norm();
    Forces fp = Forces::Zero(3, n), fm = fp;
    term.computeForces(lin, a0.unstressed + h * v, fp);
    term.computeForces(lin, a0.unstressed - h * v, fm);
    Eigen::Matrix3Xd w = -(fp - fm) / (2 * h);
    for (int i = 0; i < n; ++i) w.col(i) /= lin.node_mass(i);
    lambda = w.norm() / v.norm();
    v = w / w.norm();
  }
  const double true_limit = 2.0 / std::sqrt(lambda);
  std::printf("estimated limit %.4g s, true limit (power iteration) %.4g s, ratio %.3f\n", limit, true_limit, true_limit / limit);
  EXPECT_GT(true_limit, limit);

  // 0.99 x limit: bounded over 5000 steps
  s.integrator.time_step_s = 0.99 * limit;
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  State state;
  sim.reset(state);
  double e0 = 0.0, max_kinetic = 0.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    if (k == 0) e0 = state.energy.initial;
    max_kinetic = std::max(max_kinetic, state.energy.kinetic);
  }
  EXPECT_LT(max_kinetic, 1.5 * e0);
  EXPECT_LT(state.energy.balance_relative_error, 1e-3);

  // with wrinkling (non-smooth stress at omega dt ~ 2) it stays bounded too
  Scenario sw = s;
  sw.membrane.wrinkling = true;
  Simulator simw(std::make_shared<const Model>(buildModel(sw, a)));
  State statew;
  simw.reset(statew);
  double max_kinetic_w = 0.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(simw.step(statew)) << statew.pause.reason;
    max_kinetic_w = std::max(max_kinetic_w, statew.energy.kinetic);
  }
  std::printf("0.99 x limit, 5000 steps: max kinetic / initial energy %.3g (SVK), %.3g (wrinkling); balance error %.3g (SVK), %.3g (wrinkling)\n",
              max_kinetic / e0, max_kinetic_w / statew.energy.initial, state.energy.balance_relative_error,
              statew.energy.balance_relative_error);
  EXPECT_LT(max_kinetic_w, 1.5 * statew.energy.initial);

  // Above the true limit (estimate bypassed by a fake slow wave speed) the guard pauses the run
  const State blow = runBeyondTheEstimate(s, a, 1.05 * true_limit);
  EXPECT_TRUE(blow.pause.paused);
  EXPECT_TRUE(blow.node_position.allFinite());
  std::printf("above the true limit: paused after %lld steps: %s\n", blow.steps, blow.pause.reason.c_str());
}

TEST(Integrator, UndampedVibrationConservesEnergy) {
  const Scenario s = filmScenario();
  const double stretch = 1.01;
  const Assembly a = prestretchedSheet(s, 8, stretch, 1e-3);
  const double flat = flatEnergy(s, a, stretch);
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  State state;
  sim.reset(state);
  double worst = 0.0, worst_vibration = 0.0, e0 = 0.0;
  for (int k = 0; k < 10000; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    const EnergyState& e = state.energy;
    if (k == 0) e0 = e.initial;
    const double drift = std::abs(e.kinetic + e.strain - e0);
    worst = std::max(worst, drift / e0);
    worst_vibration = std::max(worst_vibration, drift / (e0 - flat));
    EXPECT_EQ(e.dissipated, 0.0);
  }
  std::printf("undamped, 10^4 steps of %.3g s: max |E - E0| / E0 = %.3g, / vibration energy = %.3g\n", sim.timeStep().step_s, worst,
              worst_vibration);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_vibration, 1e-2);
}

TEST(Integrator, DampedVibrationDecaysAndTheBalanceCloses) {
  Scenario s = filmScenario();
  s.damping.mass_proportional_ratio = 0.05;
  s.damping.stiffness_proportional_ratio = 5e-8;
  const double stretch = 1.01;
  const Assembly a = prestretchedSheet(s, 8, stretch, 1e-3);
  const double flat = flatEnergy(s, a, stretch);
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  State state;
  sim.reset(state);
  double worst = 0.0, worst_vibration = 0.0;
  for (int k = 0; k < 10000; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    const EnergyState& e = state.energy;
    const double residual = std::abs(e.kinetic + e.strain + e.dissipated - e.initial - e.external_work);
    worst = std::max(worst, e.balance_relative_error);
    worst_vibration = std::max(worst_vibration, residual / (e.initial - flat));
  }
  const EnergyState& e = state.energy;
  const double remaining = (e.kinetic + e.strain - flat) / (e.initial - flat);
  std::printf("damped: vibration energy left %.3g, dissipated %.4g J, max balance error %.3g (of total), %.3g (of vibration)\n",
              remaining, e.dissipated, worst, worst_vibration);
  EXPECT_LT(remaining, 0.5);
  EXPECT_GT(e.dissipated, 0.0);
  EXPECT_LT(worst, 5e-3);
  EXPECT_LT(worst_vibration, 5e-3);
}

// integrator.stable_step = spectral: the Lanczos estimate against a dense eigen-solve of the same
// K (whose columns are checked against central differences of the membrane forces), then the
// explicit run bounded just below it and blowing up just above it: it is the true limit, where
// the closed-form rule is conservative.
TEST(Integrator, SpectralStepIsTheTrueLimit) {
  Scenario s = filmScenario();
  s.membrane.wrinkling = false;  // linear SVK about the rest state
  const Assembly a0 = sheetAssembly(8, 8, 0.1, 0.1, s);
  const Model model = buildModel(s, a0);
  const int n = model.numNodes();

  // Dense K from the edge-stiffness product, column by column, and the same columns by central
  // differences of the membrane forces at rest (K = -df/dx there: zero stress, no geometric part).
  MembraneTerm term(model);
  Eigen::Matrix<double, 9, Eigen::Dynamic> scratch;
  Eigen::MatrixXd K(3 * n, 3 * n), FD(3 * n, 3 * n);
  for (int c = 0; c < 3 * n; ++c) {
    Eigen::Matrix3Xd e = Eigen::Matrix3Xd::Zero(3, n), kv = Eigen::Matrix3Xd::Zero(3, n);
    e.data()[c] = 1.0;
    addEdgeStiffnessForces(model, a0.unstressed, e, -1.0, scratch, kv);  // adds +K e
    K.col(c) = Eigen::Map<const Eigen::VectorXd>(kv.data(), 3 * n);
    const double h = 1e-7;
    Forces fp = Forces::Zero(3, n), fm = fp;
    term.computeForces(model, a0.unstressed + h * e, fp);
    term.computeForces(model, a0.unstressed - h * e, fm);
    const Eigen::Matrix3Xd fd = -(fp - fm) / (2 * h);
    FD.col(c) = Eigen::Map<const Eigen::VectorXd>(fd.data(), 3 * n);
  }
  // (relative to the largest column: the flat sheet's out-of-plane columns are zero in K and
  // O(h^2) in the differences)
  const double worst_fd = (FD - K).colwise().norm().maxCoeff() / K.colwise().norm().maxCoeff();
  std::printf("K columns against central differences of the membrane forces: worst relative error %.3g\n", worst_fd);
  EXPECT_LT(worst_fd, 1e-6);  // central differences of a quartic energy: O(h^2), round-off ~1e-9
  EXPECT_LT((K - K.transpose()).norm(), 1e-9 * K.norm());
  // M^-1/2 K M^-1/2 over the free nodes (the sheet's edges are fixed)
  Eigen::VectorXd inv_sqrt_m = Eigen::VectorXd::Zero(3 * n);
  for (int i = 0; i < n; ++i) {
    if (!model.node_fixed[static_cast<size_t>(i)]) inv_sqrt_m.segment<3>(3 * i).setConstant(1.0 / std::sqrt(model.node_mass(i)));
  }
  const Eigen::MatrixXd A = inv_sqrt_m.asDiagonal() * K * inv_sqrt_m.asDiagonal();
  const double lambda_dense = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  int iterations = 0;
  const double lambda = largestFrequencySquared(model, 150, 1e-3, &iterations);
  std::printf("lambda_max: Lanczos %.8g (%d steps), dense %.8g; ratio %.6f\n", lambda, iterations, lambda_dense, lambda / lambda_dense);
  EXPECT_GE(lambda, lambda_dense * (1.0 - 1e-9));  // the residual bound lifts the Ritz value over it
  EXPECT_LE(lambda, lambda_dense * (1.0 + 2e-3));  // within twice the stopping tolerance

  // The rule: stable_step = spectral uses it (2 / omega_max), above the closed-form limit.
  Scenario sp = s;
  sp.integrator.stable_step = "spectral";
  const StableStepEstimate closed = estimateStableTimeStep(model);
  const StableStepEstimate spectral = estimateStableTimeStep(buildModel(sp, a0));
  EXPECT_NEAR(spectral.spectral_s, 2.0 / std::sqrt(lambda), 1e-12 * spectral.spectral_s);
  EXPECT_DOUBLE_EQ(spectral.limit_s, spectral.spectral_s);  // undamped
  EXPECT_GT(spectral.limit_s, closed.limit_s);
  std::printf("sheet 8x8: limit %.4g s spectral, %.4g s closed-form (ratio %.3f)\n", spectral.limit_s, closed.limit_s,
              spectral.limit_s / closed.limit_s);

  // Below it: 0.98 x the spectral limit (which the closed-form rule refuses) stays bounded over
  // 5000 steps from a random in-plane perturbation (which excites the highest modes). At
  // omega dt = 1.96 the leapfrog kinetic energy m v- . v+ of the top mode is negative and the
  // strain energy swings above the initial energy: bounded means no growth from the first 1000
  // steps to the rest.
  Assembly a = a0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1e-6, 1e-6);
  for (int i = 0; i < a.folded.cols(); ++i) a.folded.col(i) += Vec3(u(rng), u(rng), 0.0);
  Scenario below = sp;
  below.integrator.time_step_s = 0.98 * spectral.limit_s;
  Scenario refused = s;
  refused.integrator.time_step_s = below.integrator.time_step_s;
  EXPECT_THROW(Simulator{std::make_shared<const Model>(buildModel(refused, a))}, NumericalError);
  Simulator sim(std::make_shared<const Model>(buildModel(below, a)));
  State state;
  sim.reset(state);
  double first = 0.0, rest = 0.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    double& largest = k < 1000 ? first : rest;
    largest = std::max(largest, state.energy.strain);
  }
  EXPECT_GT(first, 0.0);
  EXPECT_LT(rest, 1.5 * first);
  // Above it: 1.03 x, the top mode grows until the guard pauses the run (the estimate bypassed
  // by a fake slow wave speed, as in the test above).
  const State blow = runBeyondTheEstimate(s, a, 1.03 * spectral.limit_s);
  EXPECT_TRUE(blow.pause.paused);
  std::printf("0.98 x spectral limit: largest strain energy %.3g J in steps 1-1000, %.3g J in 1001-5000; 1.03 x: paused after %lld steps\n",
              first, rest, blow.steps);
}
