// The Simulator: array sizing, NaN guard, static point load against a Newton solve of the same
// discrete energy, rigid bodies, gravity, profile. The term split: test_term_split.cpp; cables,
// reels, restraints and ties: test_cables_and_ties.cpp.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/cable.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#include "config_error_fixtures.hpp"
#include "membrane_fixtures.hpp"
#include "simulator_fixtures.hpp"

using namespace inflatable_deployment::core;

namespace {

using namespace test_fixtures;


/// Writes a NaN at one node from a given step on.
class NanInjector : public ForceTerm {
 public:
  NanInjector(int node, long long at_step) : node_(node), at_step_(at_step) {}
  const char* name() const override { return "nan_injector"; }
  ForceKind kind() const override { return ForceKind::External; }
  double compute(StepContext& ctx, Forces& force) override {
    if (ctx.state.steps >= at_step_) force(1, node_) = std::numeric_limits<double>::quiet_NaN();
    return 0.0;
  }

 private:
  int node_;
  long long at_step_;
};

}  // namespace

TEST(Simulator, ResetSizesEveryArray) {
  Scenario s = filmScenario();
  s.valves.resize(2);
  s.valves[1].initial_open_fraction = 0.5;
  s.passages.resize(1);
  s.passages[0].initially_open = true;
  s.gas.initial_pressure_pa = 1000;
  s.gas.initial_temperature_k = 300;
  Assembly a = sheetAssembly(3, 3, 0.1, 0.1, s);
  a.compartments.resize(3);
  for (auto& c : a.compartments) c.design_volume_m3 = 1e-3;
  a.hinges.resize(1);
  a.hinges[0].initial_included_angle_deg = 40;
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  State state;
  sim.reset(state);
  EXPECT_EQ(state.node_position.cols(), 16);
  EXPECT_EQ(state.node_velocity.cols(), 16);
  EXPECT_EQ(state.compartment_pressure.size(), 3u);
  EXPECT_EQ(state.compartment_gas_mass.size(), 3u);
  EXPECT_NEAR(state.compartment_gas_mass[0], 1000 * 1e-3 / (296.798 * 300), 1e-15);
  EXPECT_EQ(state.valve_open_fraction.size(), 2u);
  EXPECT_EQ(state.valve_open_fraction[1], 0.5);
  EXPECT_EQ(state.passage_open_fraction.size(), 1u);
  EXPECT_EQ(state.passage_open_fraction[0], 1.0);
  EXPECT_EQ(state.hinge_deflection_rad.size(), 1u);
  EXPECT_NEAR(state.hinge_deflection_rad[0], degToRad(140), 1e-12);
  EXPECT_TRUE(state.node_velocity.isZero());
  EXPECT_TRUE(state.node_position == a.folded);
}

TEST(Simulator, NanPausesTheRunNamingTheTerm) {
  const Scenario s = filmScenario();
  const Assembly a = prestretchedSheet(s, 6, 1.01);
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  sim.addTerm(std::make_unique<PointLoad>(24, Vec3(0, 0, 1.0)));
  sim.addTerm(std::make_unique<NanInjector>(17, 5));
  State state;
  sim.reset(state);
  sim.run(state, 100 * sim.timeStep().step_s);
  ASSERT_TRUE(state.pause.paused);
  EXPECT_EQ(state.steps, 5);
  EXPECT_NE(state.pause.reason.find("nan_injector"), std::string::npos) << state.pause.reason;
  EXPECT_NE(state.pause.reason.find("node 17"), std::string::npos) << state.pause.reason;
  EXPECT_NE(state.pause.reason.find("t = "), std::string::npos) << state.pause.reason;
  EXPECT_TRUE(state.node_position.allFinite());
  EXPECT_TRUE(state.node_position_prev.allFinite());
  EXPECT_FALSE(sim.step(state));
  std::printf("pause reason: %s\n", state.pause.reason.c_str());
}

TEST(Simulator, PointLoadOnPrestressedMembraneConvergesToTheNewtonSolution) {
  Scenario s = filmScenario();
  const int n = 8, centre = (n / 2) * (n + 1) + n / 2;
  const double stretch = 1.005, load = 20.0;
  const Assembly a = prestretchedSheet(s, n, stretch);
  dampFundamentalMode(s, stretch);  // critically damped fundamental mode
  auto model = std::make_shared<const Model>(buildModel(s, a));

  // Reference: Newton on the same discrete energy, Jacobian by central differences of the forces
  double rnorm = 0.0;
  const Positions x = newtonSolution(*model, centre, load, &rnorm);
  ASSERT_LT(rnorm, 1e-9 * load);
  const double w_newton = x(2, centre);

  // Dynamic relaxation with the Simulator
  Simulator sim(model);
  sim.addTerm(std::make_unique<PointLoad>(centre, Vec3(0, 0, load)));
  State state;
  sim.reset(state);
  sim.run(state, 20000 * sim.timeStep().step_s);
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  const double w_dyn = state.node_position(2, centre);
  const double max_diff = (state.node_position - x).cwiseAbs().maxCoeff();
  std::printf("point load %.0f N: centre deflection Newton %.6g m, dynamic %.6g m (rel %.2e), max node difference %.2e m, balance %.2e\n",
              load, w_newton, w_dyn, std::abs(w_dyn / w_newton - 1), max_diff, state.energy.balance_relative_error);
  EXPECT_NEAR(w_dyn, w_newton, 1e-3 * std::abs(w_newton));
  EXPECT_LT(max_diff, 1e-3 * std::abs(w_newton));
  EXPECT_LT(state.energy.balance_relative_error, 5e-3);
  // the work of the load is booked: at rest, work = strain change + dissipated
  EXPECT_GT(state.energy.external_work, 0.0);
}

TEST(Simulator, RigidBodyClusterConservesMomentumAndStaysRigid) {
  Scenario s = filmScenario();

  Assembly a = sheetAssembly(4, 4, 0.1, 0.1, s);
  // body on the corner cell (nodes 18, 19, 24, 23 in CCW order)
  const RigidBodyAttachment body = columnBody("tip_column", {18, 19, 24, 23}, 0.0757 * 1e-3);  // a light column for this small sheet
  a.rigid_bodies.push_back(body);
  // stretched and bent initial configuration, free flight
  for (int i = 0; i < a.folded.cols(); ++i) {
    const Vec3 X = a.unstressed.col(i);
    a.folded.col(i) = 1.003 * X + Vec3(0.0, 0.0, 0.02 * X.x() * X.x() + 0.01 * X.x() * X.y());
  }
  s.integrator.safety_factor = 0.25;  // see CableAndTieMassesStiffnessAndStableStep
  auto model = std::make_shared<const Model>(buildModel(s, a));
  Simulator sim(model);
  State state;
  sim.reset(state);
  const Positions start = state.node_position;
  double worst_balance = 0.0;
  for (int k = 0; k < 4000; ++k) {
    ASSERT_TRUE(sim.step(state)) << state.pause.reason;
    worst_balance = std::max(worst_balance, state.energy.balance_relative_error);
  }
  // linear momentum: free nodes + cluster
  const RigidBodyModel& rb = model->rigid_bodies[0];
  Vec3 p = rb.total_mass * (state.rigid_body_position.col(0) - state.rigid_body_position_prev.col(0)) / state.time_step_s;
  double p_scale = 0.0;
  for (int i = 0; i < model->numNodes(); ++i) {
    if (model->node_rigid_body[i] >= 0) continue;
    p += model->node_mass(i) * state.node_velocity.col(i);
    p_scale += model->node_mass(i) * state.node_velocity.col(i).norm();
  }
  std::printf("rigid body: |p| = %.3g of %.3g, max balance error %.3g\n", p.norm(), p_scale, worst_balance);
  EXPECT_LT(p.norm(), 1e-9 * p_scale);
  // attached nodes keep their mutual distances
  for (int i : body.nodes)
    for (int j : body.nodes)
      EXPECT_NEAR((state.node_position.col(i) - state.node_position.col(j)).norm(), (start.col(i) - start.col(j)).norm(), 1e-12);
  EXPECT_LT(worst_balance, 5e-3);
}

TEST(Simulator, GravityAcceleratesTheWholeModelIncludingTheBody) {
  Scenario s = filmScenario();
  s.gravity.enabled = true;
  Assembly a = sheetAssembly(3, 3, 0.1, 0.1, s);
  a.rigid_bodies.push_back(columnBody("column", {0, 1, 5, 4}, 1e-3));
  auto model = std::make_shared<const Model>(buildModel(s, a));
  Simulator sim(model);
  State state;
  sim.reset(state);
  const int steps = 500;
  for (int k = 0; k < steps; ++k) ASSERT_TRUE(sim.step(state));
  // discrete free fall from rest with x(-dt) = x(0): z_n = -g dt^2 n (n + 1) / 2
  const double dt = sim.timeStep().step_s, g = 9.81;
  const double expected = -g * dt * dt * steps * (steps + 1) / 2.0;
  for (int i = 0; i < model->numNodes(); ++i) EXPECT_NEAR(state.node_position(2, i), expected, 1e-9 * std::abs(expected));
  EXPECT_NEAR(state.rigid_body_position(2, 0) - model->rigid_bodies[0].initial_com.z(), expected, 1e-9 * std::abs(expected));
  EXPECT_LT(state.energy.balance_relative_error, 1e-3);
}

TEST(Simulator, ProfileNamesEveryTerm) {
  Scenario s = filmScenario();
  s.damping.stiffness_proportional_ratio = 1e-8;
  const Assembly a = prestretchedSheet(s, 4, 1.01);
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  sim.addTerm(std::make_unique<PointLoad>(12, Vec3(0, 0, 1.0)));
  State state;
  sim.reset(state);
  for (int k = 0; k < 10; ++k) sim.step(state);
  const std::vector<TermProfile> profile = sim.profile();
  ASSERT_EQ(profile.size(), 4u);
  EXPECT_EQ(profile[0].name, "point_load");
  EXPECT_EQ(profile[1].name, "membrane");
  EXPECT_EQ(profile[2].name, "damping");
  EXPECT_EQ(profile[3].name, "update");
  for (const TermProfile& p : profile) EXPECT_EQ(p.calls, 10);
}
