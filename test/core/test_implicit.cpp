// Backward-Euler steps (implicit.hpp, Simulator): the colouring, the coloured Jacobian against
// dense differences, a static load against the Newton solution of the same discrete energy, the
// books of the numerical damping, the "auto" switch, bad keys.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <set>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/cable.hpp"
#include "inflatable_deployment/core/forces/damping.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/implicit.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#include "config_error_fixtures.hpp"
#include "membrane_fixtures.hpp"
#include "simulator_fixtures.hpp"

using namespace inflatable_deployment::core;

namespace {

using namespace test_fixtures;

/// The explicit step [s] the Simulator chooses for scenario s on assembly a.
double explicitStep(const Scenario& s, const Assembly& a) {
  return Simulator(std::make_shared<const Model>(buildModel(s, a))).timeStep().step_s;
}

struct LoadedSheet {
  std::shared_ptr<const Model> model;
  int centre = 0;
  double load = 20.0;
};

/// The 8 x 8 sheet of test_simulator's point-load test: 0.5 % pre-stretch, critical mass damping
/// of the fundamental mode, a little stiffness damping.
LoadedSheet loadedSheet(const std::string& scheme, double implicit_step_factor = 0.0) {
  Scenario s = filmScenario();
  const int n = 8;
  const double stretch = 1.005;
  const Assembly a = prestretchedSheet(s, n, stretch);
  dampFundamentalMode(s, stretch);
  s.integrator.scheme = scheme;
  LoadedSheet out;
  out.centre = (n / 2) * (n + 1) + n / 2;
  if (implicit_step_factor > 0.0) s.integrator.implicit_time_step_s = implicit_step_factor * explicitStep(s, a);
  out.model = std::make_shared<const Model>(buildModel(s, a));
  return out;
}

}  // namespace

TEST(Implicit, StaticPointLoadMatchesTheNewtonSolution) {
  // Backward Euler at 50 x the explicit step reaches the static solution of the same discrete
  // energy (Newton, dense Jacobian) to round-off, with exact books: converged steps satisfy
  // E(t + h) = E(t) + W - D, so the balance error is the Newton residual's (bound 1e-6).
  const LoadedSheet sheet = loadedSheet("implicit", 50.0);
  const Positions x = newtonSolution(*sheet.model, sheet.centre, sheet.load);
  const double w_newton = x(2, sheet.centre);
  Simulator sim(sheet.model);
  sim.addTerm(std::make_unique<PointLoad>(sheet.centre, Vec3(0, 0, sheet.load)));
  State state;
  sim.reset(state);
  const int steps = 400;
  double worst_balance = 0.0;
  for (int k = 0; k < steps; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    worst_balance = std::max(worst_balance, state.energy.balance_relative_error);
  }
  const double w = state.node_position(2, sheet.centre);
  std::printf("h = %.3e s = 50 x explicit, %d colours: deflection %.9g m against Newton %.9g m (rel %.2e); %lld Jacobians in %d steps, "
              "%lld unconverged; numerical damping %.3e J of %.3e J work, worst balance %.2e\n",
              sim.implicitTimeStep(), sim.jacobianColours(), w, w_newton, std::abs(w / w_newton - 1), state.integrator.jacobians, steps,
              state.integrator.unconverged_steps, state.energy.numerical_dissipated, state.energy.external_work, worst_balance);
  EXPECT_NEAR(w, w_newton, 1e-9 * std::abs(w_newton));
  EXPECT_LT((state.node_position - x).cwiseAbs().maxCoeff(), 1e-9 * std::abs(w_newton));
  EXPECT_EQ(state.integrator.implicit_steps, steps);
  EXPECT_EQ(state.integrator.explicit_steps, 0);
  EXPECT_EQ(state.integrator.unconverged_steps, 0);
  EXPECT_LT(state.integrator.jacobians, steps / 4);  // reused (chord Newton)
  EXPECT_NEAR(state.time_s, steps * sim.implicitTimeStep(), 1e-12);
  EXPECT_GT(state.energy.numerical_dissipated, 0.0);
  EXPECT_LT(worst_balance, 1e-6);
}

TEST(Implicit, ColouredJacobianMatchesDenseDifferences) {
  // A wrinkling sheet in a random state with membrane and stiffness damping: every column of the
  // coloured matrix against one forward difference per column (the same step).
  const LoadedSheet sheet = loadedSheet("implicit", 50.0);
  const Model& model = *sheet.model;
  const int n = model.numNodes();
  MembraneTerm membrane(model);
  StiffnessDampingTerm damping(model);
  std::vector<std::pair<int, int>> pairs;
  const Triangles& tri = model.assembly.triangles;
  for (int k = 0; k < tri.cols(); ++k) {
    pairs.emplace_back(tri(0, k), tri(1, k));
    pairs.emplace_back(tri(1, k), tri(2, k));
    pairs.emplace_back(tri(2, k), tri(0, k));
  }
  ImplicitSystem system(model.node_mass, model.node_damping, model.node_fixed, {}, pairs);
  std::srand(7);
  Positions x = model.assembly.folded + 2e-4 * Positions::Random(3, n);
  Velocities v = 0.1 * Velocities::Random(3, n);
  auto f = [&](const Positions& y, const Velocities& w, Forces& out) {
    membrane.computeForces(model, y, out);
    damping.addForces(model, y, w, out);
  };
  Forces f0 = Forces::Zero(3, n);
  f(x, v, f0);
  const double h = 1e-4, dx = 1e-9;
  ASSERT_TRUE(system.formAndFactor(x, v, f0, h, dx, f));
  const Eigen::MatrixXd coloured = Eigen::MatrixXd(system.matrix());
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int j = 0; j < n; ++j) {
    for (int a = 0; a < 3; ++a) {
      const int c = 3 * j + a;
      if (model.node_fixed[j]) {
        dense(c, c) = 1.0;
        continue;
      }
      Positions y = x;
      Velocities w = v;
      y(a, j) += dx;
      w(a, j) += dx / h;
      Forces fp = Forces::Zero(3, n);
      f(y, w, fp);
      for (int i = 0; i < n; ++i) {
        if (model.node_fixed[i]) continue;
        for (int b = 0; b < 3; ++b) dense(3 * i + b, c) = -h * (fp(b, i) - f0(b, i)) / (dx / h);
      }
      dense(c, c) += model.node_mass[j] + h * model.node_damping[j];
    }
  }
  const double error = (coloured - dense).cwiseAbs().maxCoeff();
  double scale = 0.0;  // the largest entry of a free node's column
  for (int j = 0; j < n; ++j)
    if (!model.node_fixed[j]) scale = std::max(scale, dense.middleCols(3 * j, 3).cwiseAbs().maxCoeff());
  std::printf("%d nodes, %d colours (%lld evaluations instead of %d): max |coloured - dense| %.3e of max entry %.3e\n", n,
              system.numColours(), system.evaluations(), 3 * n, error, scale);
  EXPECT_LT(error, 1e-12 * scale);
  // the colouring: no two nodes within two edges share a colour
  const std::vector<int>& colour = system.colours();
  std::vector<std::set<int>> adjacent(static_cast<size_t>(n));
  for (const auto& p : pairs) adjacent[p.first].insert(p.second), adjacent[p.second].insert(p.first);
  for (int i = 0; i < n; ++i) {
    for (int k : adjacent[i]) {
      EXPECT_NE(colour[i], colour[k]);
      for (int j : adjacent[k]) {
        if (j != i) {
          EXPECT_NE(colour[i], colour[j]) << i << " and " << j << " share neighbour " << k;
        }
      }
    }
  }
}

TEST(Implicit, BarStiffnessIsTheDerivativeOfTheBarForce) {
  // addBarStiffness against central differences of computeBarForces: a taut cable, a slack
  // cable (no stiffness) and a compressed tie (bilateral).
  BarModel bars;
  bars.bar_node.resize(2, 3);
  bars.bar_node << 0, 1, 2, 1, 2, 3;
  bars.bar_rest_length = Eigen::Vector3d(1.0, 2.0, 1.5);
  bars.bar_axial_stiffness = Eigen::Vector3d(1000.0, 500.0, 2000.0);
  Positions x(3, 4);
  x << 0.0, 0.7, 1.1, 2.0,  //
      0.0, 0.8, 0.2, 0.9,   //
      0.0, 0.1, -0.3, 0.4;
  for (bool tension_only : {true, false}) {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(12, 12);
    addBarStiffness(bars, tension_only, x, nullptr, 0.0, [&](int i, int j, const Mat3& k) { K.block<3, 3>(3 * i, 3 * j) += k; });
    Eigen::MatrixXd reference(12, 12);
    const double d = 1e-6;
    for (int c = 0; c < 12; ++c) {
      Positions xp = x, xm = x;
      xp(c % 3, c / 3) += d;
      xm(c % 3, c / 3) -= d;
      Forces fp = Forces::Zero(3, 4), fm = Forces::Zero(3, 4);
      computeBarForces(bars, tension_only, xp, fp);
      computeBarForces(bars, tension_only, xm, fm);
      const Forces df = fp - fm;
      reference.col(c) = -Eigen::Map<const Eigen::VectorXd>(df.data(), 12) / (2 * d);
    }
    const double error = (K - reference).cwiseAbs().maxCoeff();
    std::printf("%s: max |K - differences| %.2e of %.2e\n", tension_only ? "cables" : "ties", error, reference.cwiseAbs().maxCoeff());
    EXPECT_LT(error, 1e-6 * reference.cwiseAbs().maxCoeff());
    // the slack cable (bar 1: 2 -> 3 is 1.3 m against 2 m) adds nothing: node 3 has no stiffness
    if (tension_only) {
      EXPECT_TRUE((K.block<3, 3>(9, 9).isZero(0.0)));
    }
  }
}

TEST(Implicit, NumericalDampingIsBookedExactlyAndMatchesTheLinearModes) {
  // An undamped pre-stressed sheet released from rest from a small bump: backward Euler damps its
  // vibration, and the books name the loss: strain + kinetic + numerical damping stays the initial
  // energy to the Newton tolerance (1e-6 relative residuals: bound 1e-6). The loss itself against
  // an independent estimate: for the linear system M u'' + K u = 0 (K the dense stiffness of the
  // out-of-plane motion about the flat pre-stressed sheet, by central differences of the
  // membrane forces), backward Euler maps each mode's (omega q, q') by a rotation over
  // sqrt(1 + (omega h)^2), so its energy falls by 1 / (1 + (omega h)^2) per step and after k steps
  // the dissipation is sum_i E_i (1 - (1 + omega_i^2 h^2)^-k), E_i = omega_i^2 q_i^2 / 2.
  Scenario s = filmScenario();
  s.membrane.wrinkling = false;  // a smooth force law
  const int n = 8;
  // A 10 um bump (slope 3e-4): the extra strain it adds, ~ slope^2 / 4 = 2.5e-8, is 5e-6 of the
  // 0.5 % pre-strain, so the motion is linear to that order.
  const double bump = 1e-5;
  const Assembly a = prestretchedSheet(s, n, 1.005, bump);
  s.integrator.scheme = "implicit";
  s.integrator.implicit_tolerance = 1e-9;
  s.integrator.implicit_time_step_s = 10.0 * explicitStep(s, a);
  auto model = std::make_shared<const Model>(buildModel(s, a));

  // Dense out-of-plane stiffness of the free nodes about the flat sheet, mass-scaled.
  std::vector<int> free_nodes;
  for (int k = 0; k < model->numNodes(); ++k)
    if (!model->node_fixed[static_cast<size_t>(k)]) free_nodes.push_back(k);
  const int m = static_cast<int>(free_nodes.size());
  Positions flat = a.folded;
  flat.row(2).setZero();
  MembraneTerm membrane(*model);
  Eigen::MatrixXd scaled(m, m);
  const double dz = 1e-7;
  for (int c = 0; c < m; ++c) {
    Positions xp = flat, xm = flat;
    xp(2, free_nodes[static_cast<size_t>(c)]) += dz;
    xm(2, free_nodes[static_cast<size_t>(c)]) -= dz;
    Forces fp = Forces::Zero(3, model->numNodes()), fm = Forces::Zero(3, model->numNodes());
    membrane.computeForces(*model, xp, fp);
    membrane.computeForces(*model, xm, fm);
    for (int r = 0; r < m; ++r) {
      const int i = free_nodes[static_cast<size_t>(r)], j = free_nodes[static_cast<size_t>(c)];
      scaled(r, c) = -(fp(2, i) - fm(2, i)) / (2.0 * dz) / std::sqrt(model->node_mass(i) * model->node_mass(j));
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> modes(0.5 * (scaled + scaled.transpose()));
  Eigen::VectorXd u(m);
  for (int r = 0; r < m; ++r) u(r) = std::sqrt(model->node_mass(free_nodes[static_cast<size_t>(r)])) * a.folded(2, free_nodes[static_cast<size_t>(r)]);
  const Eigen::VectorXd q = modes.eigenvectors().transpose() * u;
  const Eigen::VectorXd omega2 = modes.eigenvalues();
  ASSERT_GT(omega2.minCoeff(), 0.0);

  Simulator sim(model);
  const double h = sim.implicitTimeStep();
  State state;
  sim.reset(state);
  double worst = 0.0, first_total = 0.0, worst_modes = 0.0, vibration = 0.0;
  for (int i = 0; i < m; ++i) vibration += 0.5 * omega2(i) * q(i) * q(i);
  for (int k = 1; k <= 300; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    const EnergyState& e = state.energy;
    if (k == 1) first_total = e.initial;
    worst = std::max(worst, e.balance_relative_error);
    double predicted = 0.0;
    for (int i = 0; i < m; ++i) predicted += 0.5 * omega2(i) * q(i) * q(i) * (1.0 - std::pow(1.0 + omega2(i) * h * h, -k));
    worst_modes = std::max(worst_modes, std::abs(e.numerical_dissipated - predicted) / vibration);
  }
  const EnergyState& e = state.energy;
  std::printf("initial %.6e J (vibration %.4e J, fundamental omega h = %.3f): now kinetic %.3e + strain %.6e, numerical damping %.4e J, "
              "worst balance %.2e, worst |D - modal D| %.2e of the vibration\n",
              first_total, vibration, std::sqrt(omega2.minCoeff()) * h, e.kinetic, e.strain, e.numerical_dissipated, worst, worst_modes);
  EXPECT_EQ(e.dissipated, e.numerical_dissipated);  // no other damping in this model
  // Against the modal estimate, step by step: the linearisation (5e-6), the difference
  // stiffness (round-off of 1e-7 m differences, ~1e-8 relative) and the Newton tolerance (1e-9)
  // leave the loss within 1e-4 of the vibration energy (measured 2.4e-6); predicting one step
  // more (an extra factor 1 / (1 + (omega h)^2), omega h = 0.25 for the fundamental) is 5.5e-2 off.
  EXPECT_LT(worst_modes, 1e-4);
  EXPECT_LT(e.kinetic + e.strain, first_total);
  EXPECT_NEAR(e.kinetic + e.strain + e.numerical_dissipated, first_total, 1e-6 * first_total);
  EXPECT_LT(worst, 1e-6);
}

TEST(Implicit, AutoSwitchesWhileQuasiStaticAndBackWhenLoaded) {
  // "auto": explicit while the suddenly loaded sheet rings, implicit once the kinetic energy is
  // below 1 % of the strain energy for the dwell, explicit again when a second load strikes,
  // implicit again once it has settled; the end state is the static solution of both loads.
  LoadedSheet sheet = loadedSheet("auto", 50.0);
  Scenario s = sheet.model->scenario;
  s.integrator.implicit_dwell_steps = 100;
  s.damping.mass_proportional_ratio = 0.1;  // rings when struck, so that the second load is seen
  sheet.model = std::make_shared<const Model>(buildModel(s, sheet.model->assembly));
  const Positions x = newtonSolution(*sheet.model, sheet.centre, 2 * sheet.load);
  Simulator sim(sheet.model);
  const double t_second = 0.03;
  sim.addTerm(std::make_unique<PointLoad>(sheet.centre, Vec3(0, 0, sheet.load)));
  sim.addTerm(std::make_unique<PointLoad>(sheet.centre, Vec3(0, 0, sheet.load), t_second));
  State state;
  sim.reset(state);
  long long switches_before_second = -1;
  bool explicit_after_second = false;
  long long last_switches = 0;
  while (state.time_s < 0.08) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    if (state.time_s < t_second) switches_before_second = state.integrator.switches;
    if (state.time_s > t_second && !state.integrator.implicit) explicit_after_second = true;
    if (state.integrator.switches != last_switches) {
      std::printf("  switch at t = %.5f s to %s: kinetic %.3e J, strain %.3e J, predictor residual %.2e\n", state.time_s,
                  state.integrator.implicit ? "implicit" : "explicit", state.energy.kinetic, state.energy.strain,
                  state.integrator.predictor_residual);
      last_switches = state.integrator.switches;
    }
  }
  const IntegratorDiagnostics& d = state.integrator;
  std::printf("explicit %lld steps, implicit %lld steps (%.4f of %.4f s), %lld switches (%lld before the second load); deflection %.9g "
              "against Newton %.9g\n",
              d.explicit_steps, d.implicit_steps, d.implicit_time_s, state.time_s, d.switches, switches_before_second,
              state.node_position(2, sheet.centre), x(2, sheet.centre));
  EXPECT_EQ(switches_before_second, 1);  // settled, then implicit until the second load
  EXPECT_TRUE(explicit_after_second);
  EXPECT_EQ(d.switches, 3);
  EXPECT_TRUE(d.implicit);
  EXPECT_GT(d.implicit_time_s, 0.5 * state.time_s);
  EXPECT_NEAR(state.node_position(2, sheet.centre), x(2, sheet.centre), 1e-6 * std::abs(x(2, sheet.centre)));
}

TEST(Implicit, AutoWaitsForItsStartTime) {
  // integrator.implicit_after_s: the loaded sheet is quiet after about 0.02 s, but "auto" counts
  // its quiet steps only from 0.05 s, so it switches one dwell later, and still ends at the
  // static solution.
  LoadedSheet sheet = loadedSheet("auto", 50.0);
  Scenario s = sheet.model->scenario;
  s.integrator.implicit_dwell_steps = 100;
  const double after = 0.05;
  s.integrator.implicit_after_s = after;
  sheet.model = std::make_shared<const Model>(buildModel(s, sheet.model->assembly));
  const Positions x = newtonSolution(*sheet.model, sheet.centre, sheet.load);
  Simulator sim(sheet.model);
  sim.addTerm(std::make_unique<PointLoad>(sheet.centre, Vec3(0, 0, sheet.load)));
  State state;
  sim.reset(state);
  double first_implicit = -1.0;
  long long explicit_steps_after = 0;
  while (state.time_s < 0.1) {
    const bool before = state.time_s < after;
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    if (before) {
      ASSERT_FALSE(state.integrator.implicit) << "switched at t = " << state.time_s;
    } else if (!state.integrator.implicit) {
      ++explicit_steps_after;
    }
    if (state.integrator.implicit && first_implicit < 0.0) first_implicit = state.time_s;
  }
  std::printf("first backward-Euler step at t = %.5f s, %lld explicit steps after %.2f s; deflection %.9g against Newton %.9g\n",
              first_implicit, explicit_steps_after, after, state.node_position(2, sheet.centre), x(2, sheet.centre));
  EXPECT_GE(first_implicit, after);
  // The dwell counted from 0.05 s: the 100th quiet step is already a backward-Euler one.
  EXPECT_EQ(explicit_steps_after, s.integrator.implicit_dwell_steps - 1);
  EXPECT_EQ(state.integrator.switches, 1);
  EXPECT_NEAR(state.node_position(2, sheet.centre), x(2, sheet.centre), 1e-6 * std::abs(x(2, sheet.centre)));
  s.integrator.implicit_after_s = -1.0;
  EXPECT_EQ(config_error_fixtures::configErrorKey([&] { s.integrator.validate("integrator"); }), "integrator.implicit_after_s");
}

TEST(Implicit, BadKeysAndRigidBodiesAreRefused) {
  using config_error_fixtures::configErrorKey;
  Scenario s = filmScenario();
  s.integrator.scheme = "backward";
  EXPECT_EQ(configErrorKey([&] { s.integrator.validate("integrator"); }), "integrator.scheme");
  s.integrator.scheme = "auto";
  s.integrator.implicit_newton_iterations = 0;
  EXPECT_EQ(configErrorKey([&] { s.integrator.validate("integrator"); }), "integrator.implicit_newton_iterations");
  s.integrator.implicit_newton_iterations = 8;
  s.integrator.implicit_tolerance = 0.0;
  EXPECT_EQ(configErrorKey([&] { s.integrator.validate("integrator"); }), "integrator.implicit_tolerance");
  s.integrator.implicit_tolerance = 1e-6;
  s.integrator.implicit_time_step_s = -1.0;
  EXPECT_EQ(configErrorKey([&] { s.integrator.validate("integrator"); }), "integrator.implicit_time_step_s");
  s.integrator.implicit_time_step_s = 0.0;
  EXPECT_NO_THROW(s.integrator.validate("integrator"));
  // a rigid body: backward Euler does not integrate it
  Assembly a = sheetAssembly(4, 4, 0.1, 0.1, s);
  a.rigid_bodies.push_back(columnBody("tip_column", {18, 19, 24, 23}, 1e-4));
  auto model = std::make_shared<const Model>(buildModel(s, a));
  EXPECT_EQ(configErrorKey([&] { Simulator sim(model); }), "integrator.scheme");
}
