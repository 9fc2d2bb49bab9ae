// DeploymentSession: both shipped scenarios compile into a runnable session, steps advance the
// run with finite state, valve requests are validated and applied between steps in order.
#include <gtest/gtest.h>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"

using namespace inflatable_deployment::core;

namespace {
Scenario shipped(const std::string& name, const std::vector<ScenarioOverride>& overrides = {}) {
  return loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/" + name + ".yaml", overrides);
}
}  // namespace

TEST(Session, TubeValidationStepsWithFiniteState) {
  DeploymentSession session(shipped("tube_validation", {parseOverride("integrator.threads=1")}));
  const Model& model = session.model();
  EXPECT_EQ(model.assembly.compartments.size(), 2u);
  EXPECT_EQ(model.assembly.hinges.size(), 1u);
  EXPECT_GT(session.timeStep(), 0.0);
  EXPECT_LE(session.timeStep(), session.stableTimeStep());
  const Positions start = session.state().node_position;
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(session.step()) << session.state().pause.reason;
  EXPECT_NEAR(session.state().time_s, 200 * session.timeStep(), 1e-12);
  EXPECT_TRUE(session.state().node_position.allFinite());
  // The inlet regulator opened at t = 0: gas flows into the bottom compartment.
  EXPECT_GT(session.state().compartment_mass_flow_in[0], 0.0);
  EXPECT_GT(session.state().compartment_gas_mass[0], 0.0);
  // Fixed base ring did not move.
  for (int n : model.assembly.fixed_nodes) EXPECT_EQ((session.state().node_position.col(n) - start.col(n)).norm(), 0.0);
}

// The validation tube (480 triangles) on two threads, the term split, gives the one-thread run
// bit for bit: every term computes on one thread in the same order, the
// proximity list's shared loops merge in node order. 2,500 steps: past two assignments of the
// split (kBalanceSteps), with contact, the collision filter, the gas and the hinge at work.
TEST(Session, TermSplitGivesTheOneThreadRunBitForBit) {
  DeploymentSession one(shipped("tube_validation", {parseOverride("integrator.threads=1")}));
  DeploymentSession split(shipped("tube_validation", {parseOverride("integrator.threads=2")}));
  EXPECT_FALSE(one.termSplit());
  ASSERT_TRUE(split.termSplit());
  EXPECT_EQ(split.threads(), 2);
  for (int i = 0; i < 2500; ++i) {
    ASSERT_TRUE(one.step()) << one.state().pause.reason;
    ASSERT_TRUE(split.step()) << split.state().pause.reason;
  }
  const State& a = one.state();
  const State& b = split.state();
  EXPECT_TRUE((a.node_position.array() == b.node_position.array()).all());
  EXPECT_TRUE((a.node_position_prev.array() == b.node_position_prev.array()).all());
  EXPECT_EQ(a.compartment_pressure, b.compartment_pressure);
  EXPECT_EQ(a.energy.kinetic, b.energy.kinetic);
  EXPECT_EQ(a.energy.balance_relative_error, b.energy.balance_relative_error);
  EXPECT_EQ(a.contact.total_collisions, b.contact.total_collisions);
  EXPECT_EQ(a.contact.list_rebuilds, b.contact.list_rebuilds);
  EXPECT_GT(a.contact.active_contacts + a.contact.total_collisions, 0);  // contact was at work
  // Both threads carry terms (early in the tube: membrane and damping on the second, contact
  // beside the gas on the caller).
  int second = 0, terms = 0;
  for (const TermProfile& p : split.profile()) {
    second += p.second_thread ? 1 : 0;
    terms += p.calls > 0 ? 1 : 0;
  }
  EXPECT_GE(second, 1);
  EXPECT_LT(second, terms);
}

TEST(Session, ValveRequestsAreValidatedAndAppliedInOrder) {
  DeploymentSession session(shipped("tube_validation", {parseOverride("integrator.threads=1")}));
  std::string error;
  EXPECT_FALSE(session.queueValveRequest({"no_such_valve", ValveRequest::Kind::OpenFraction, 0.5}, &error));
  EXPECT_NE(error.find("no_such_valve"), std::string::npos) << error;
  EXPECT_FALSE(session.queueValveRequest({"inlet", ValveRequest::Kind::OpenFraction, 1.5}, &error));
  EXPECT_FALSE(session.queueValveRequest({"inlet", ValveRequest::Kind::MassFlow, -1.0}, &error));
  EXPECT_FALSE(session.queueValveRequest({"inlet", ValveRequest::Kind::TargetPressure, 0.0}, &error));
  EXPECT_EQ(session.valveRequestsRejected(), 4u);
  EXPECT_EQ(session.pendingValveRequests(), 0u);
  for (int i = 100; i >= 1; --i) ASSERT_TRUE(session.queueValveRequest({"inlet", ValveRequest::Kind::OpenFraction, i / 100.0}, &error));
  EXPECT_EQ(session.pendingValveRequests(), 100u);
  ASSERT_TRUE(session.step());
  EXPECT_EQ(session.pendingValveRequests(), 0u);
  EXPECT_EQ(session.valveRequestsApplied(), 100u);
  EXPECT_DOUBLE_EQ(session.state().valve_open_fraction[0], 0.01);  // the last one received wins
  // An imposed mass flow shows up as the compartment inflow.
  ASSERT_TRUE(session.queueValveRequest({"inlet", ValveRequest::Kind::MassFlow, 3e-5}, &error));
  ASSERT_TRUE(session.step());
  ASSERT_TRUE(session.step());
  EXPECT_NEAR(session.state().compartment_mass_flow_in[0], 3e-5, 1e-12);
}

TEST(Session, AntennaBuildsAndSteps) {
  DeploymentSession session(shipped("iae_antenna", {parseOverride("integrator.threads=1")}));
  EXPECT_EQ(session.model().numNodes(), 596);
  EXPECT_EQ(session.model().numTriangles(), 1152);
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(session.step()) << session.state().pause.reason;
  EXPECT_TRUE(session.state().node_position.allFinite());
}

TEST(Session, StepAboveTheLimitIsRefused) {
  Scenario s = shipped("tube_validation");
  DeploymentSession probe(s);
  s.integrator.time_step_s = 1.5 * probe.stableTimeStep();
  EXPECT_THROW(DeploymentSession refused(s), NumericalError);
  s.integrator.substep_if_unstable = true;
  DeploymentSession substepped(s);
  EXPECT_NEAR(substepped.timeStep(), s.integrator.time_step_s, 1e-15);
  ASSERT_TRUE(substepped.step());
}

// integrator.relaxation_scope: "member" stops each member's nodes at that member's own kinetic-
// energy peaks, so one member's relaxation does not depend on another's. The validation tube
// (with its tip column) relaxed beside a second tube 1 m away (the same fold, no column, so it
// vibrates at other frequencies; the same mesh, so the time step and the contact thickness are
// the same) ends where it ends alone under "member" (to round-off: measured 7e-14 m), and
// 0.24 mm away under "global" (of 1.5 mm moved).
// A fixed 3,000 steps (tolerance 1e-12: no early end), one thread.
TEST(Session, MemberRelaxationDoesNotDependOnTheOtherMembers) {
  auto scenario = [](bool with_second, const std::string& scope) {
    Scenario s = shipped("tube_validation", {parseOverride("integrator.threads=1"), parseOverride("integrator.relaxation_steps=3000"),
                                             parseOverride("integrator.relaxation_tolerance=1e-12"),
                                             parseOverride("integrator.relaxation_scope=" + scope)});
    if (with_second) {
      MemberParams b = s.members.front();
      b.name = "tube_b";
      b.base_position_m[0] += 1.0;
      s.members.push_back(b);
    }
    return s;
  };
  for (const std::string scope : {"member", "global"}) {
    DeploymentSession alone(scenario(false, scope)), beside(scenario(true, scope));
    ASSERT_EQ(alone.relaxation().steps, 3000);
    ASSERT_EQ(beside.relaxation().steps, 3000);
    EXPECT_DOUBLE_EQ(alone.timeStep(), beside.timeStep());
    const int n = alone.model().numNodes();
    ASSERT_EQ(beside.model().numNodes(), 2 * n);
    const Positions& xa = alone.state().node_position;
    const Positions xb = beside.state().node_position.leftCols(n);
    const Positions& folded = alone.model().assembly.folded;
    const double moved = (xa - folded).colwise().norm().maxCoeff();
    EXPECT_GT(moved, 1e-4) << scope;  // the relaxation did move the tube
    const double difference = (xa - xb).colwise().norm().maxCoeff();
    std::printf("relaxation_scope %s: %d peaks alone, %d beside; tube moved up to %.3g m, alone vs beside %.3g m\n", scope.c_str(),
                alone.relaxation().peaks, beside.relaxation().peaks, moved, difference);
    if (scope == "member") {
      EXPECT_LT(difference, 1e-12);  // round-off: the force loops' chunks are sized by the node count
    } else {
      EXPECT_GT(difference, 1e-6);
    }
  }
  EXPECT_THROW(DeploymentSession(shipped("tube_validation", {parseOverride("integrator.relaxation_scope=node")})), ConfigError);
}
