// DeploymentSession: both shipped scenarios compile into a runnable session whose steps are the
// directly built Simulator's bit for bit, valve requests are validated and applied between steps
// in order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <utility>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/hinge.hpp"
#include "inflatable_deployment/core/forces/pressure.hpp"
#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/gas/valve_commands.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"

using namespace inflatable_deployment::core;

namespace {
Scenario shipped(const std::string& name, const std::vector<ScenarioOverride>& overrides = {}) {
  return loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/" + name + ".yaml", overrides);
}
}  // namespace

namespace {
/// The session's run rebuilt from the core pieces, as session.hpp documents it: the model of the
/// scenario, a Simulator with the pressure, hinge and contact terms, the folded start with the
/// residual gas, and before each step the valve schedule due. No relaxation (the scenarios below
/// set integrator.relaxation_steps = 0).
struct DirectRun {
  std::shared_ptr<const Model> model;
  std::unique_ptr<Simulator> sim;
  PressureTerm* pressure = nullptr;
  State state;
  explicit DirectRun(const Scenario& scenario) : DirectRun((scenario.validate(), std::make_shared<const Model>(buildModel(scenario, buildAssembly(scenario))))) {}
  /// From a model already built (the antenna's build takes seconds).
  explicit DirectRun(std::shared_ptr<const Model> built) : model(std::move(built)) {
    const Scenario& scenario = model->scenario;
    sim = std::make_unique<Simulator>(model);
    auto term = std::make_unique<PressureTerm>(*model, nullptr);
    pressure = term.get();
    sim->addTerm(std::move(term));
    if (!model->assembly.hinges.empty()) {
      sim->addTerm(std::make_unique<HingeTerm>(*model, scenario.hinges.torque_distribution == "hinge_ring"
                                                            ? HingeTorqueDistribution::HingeRing
                                                            : HingeTorqueDistribution::SegmentCentreOfMass));
    }
    for (auto& contact : contact::makeContactTerms(*model)) sim->addTerm(std::move(contact));
    sim->reset(state);
    initializeGasState(pressure->gasModel(), state.node_position, state);
  }
  bool step() {
    applyValveSchedule(pressure->gasModel(), state, state.time_s, sim->timeStep().step_s);
    return sim->step(state);
  }
};
}  // namespace

TEST(Session, TubeValidationStepsAsTheSimulatorBuiltDirectly) {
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
  // The same 200 steps of a Simulator built directly (DirectRun below), bit for bit.
  DirectRun direct(shipped("tube_validation", {parseOverride("integrator.threads=1")}));
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(direct.step()) << direct.state.pause.reason;
  EXPECT_TRUE((session.state().node_position.array() == direct.state.node_position.array()).all());
  EXPECT_EQ(session.state().compartment_gas_mass, direct.state.compartment_gas_mass);
  EXPECT_EQ(session.state().energy.external_work, direct.state.energy.external_work);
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
  // Which terms the measured assignments put on the second thread depends on timings and is not
  // asserted (test_simulator.cpp checks the deterministic first assignment).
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


// The antenna (596 nodes, 1,152 triangles, every kind of term) through the session gives, bit for
// bit, the same 50 steps as a Simulator built directly from the same scenario (the session adds
// nothing to the physics: session.hpp); the time is 50 dt, the fixed nodes stay where they were,
// the balance error is the books'.
TEST(Session, AntennaStepsAsTheSimulatorBuiltDirectly) {
  const Scenario scenario =
      shipped("iae_antenna", {parseOverride("integrator.threads=1"), parseOverride("integrator.relaxation_steps=0")});
  DeploymentSession session(scenario);
  DirectRun direct(std::make_shared<const Model>(session.model()));  // the same model (a copy); the tube test builds its own
  EXPECT_EQ(session.model().numNodes(), 596);
  EXPECT_EQ(session.model().numTriangles(), 1152);
  ASSERT_EQ(direct.model->numNodes(), 596);
  EXPECT_EQ(session.timeStep(), direct.sim->timeStep().step_s);
  const Positions start = session.state().node_position;
  EXPECT_TRUE((start.array() == direct.state.node_position.array()).all());
  const int steps = 50;
  for (int i = 0; i < steps; ++i) {
    ASSERT_TRUE(session.step()) << session.state().pause.reason;
    ASSERT_TRUE(direct.step()) << direct.state.pause.reason;
  }
  const State& a = session.state();
  const State& b = direct.state;
  EXPECT_EQ(a.steps, steps);
  EXPECT_TRUE((a.node_position.array() == b.node_position.array()).all());
  EXPECT_TRUE((a.node_position_prev.array() == b.node_position_prev.array()).all());
  EXPECT_EQ(a.compartment_pressure, b.compartment_pressure);
  EXPECT_EQ(a.compartment_gas_mass, b.compartment_gas_mass);
  EXPECT_EQ(a.valve_open_fraction, b.valve_open_fraction);
  EXPECT_EQ(a.energy.kinetic, b.energy.kinetic);
  EXPECT_EQ(a.energy.external_work, b.energy.external_work);
  // 50 steps of dt: the time accumulates 50 additions of dt (round-off 50 ulp of 1e-3 s, far
  // below 1e-15 s).
  EXPECT_NEAR(a.time_s, steps * session.timeStep(), 1e-15);
  // The motion is real (the start is not at rest) and the fixed nodes did not move at all.
  EXPECT_GT((a.node_position - start).cwiseAbs().maxCoeff(), 0.0);
  for (int n : session.model().assembly.fixed_nodes) EXPECT_EQ((a.node_position.col(n) - start.col(n)).norm(), 0.0) << n;
  // The energy balance error (state.hpp) recomputed from the books: |K + U + D - E0 - W| / scale.
  // Its size is not bounded here: from the unrelaxed folded start, the contact and the collision
  // filter leave a few % (measured 2.2 % after these 50 steps; README: 4-7 % over whole runs).
  const EnergyState& e = a.energy;
  const double lhs = e.kinetic + e.strain + e.contact + e.potential_other + e.dissipated, rhs = e.initial + e.external_work;
  const double scale = std::max(std::abs(e.initial) + std::abs(e.external_work),
                                std::abs(e.kinetic) + std::abs(e.strain) + std::abs(e.contact) + std::abs(e.potential_other) +
                                    std::abs(e.dissipated));
  ASSERT_GT(scale, 0.0);
  std::printf("antenna after %d steps: balance %.3e (recomputed %.3e)\n", steps, e.balance_relative_error, std::abs(lhs - rhs) / scale);
  EXPECT_NEAR(std::abs(lhs - rhs) / scale, e.balance_relative_error, 1e-12);  // the same sums, reordered: round-off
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
    // Member scope: each tube settles on its own, so alone and beside take the same steps (all
    // 3000 at this tolerance). Global: the peaks are the whole model's, so the runs may stop at
    // different steps (alone converges after 2520).
    if (scope == "member") {
      ASSERT_EQ(alone.relaxation().steps, 3000);
      ASSERT_EQ(beside.relaxation().steps, 3000);
    }
    ASSERT_GT(alone.relaxation().steps, 0);
    ASSERT_GT(beside.relaxation().steps, 0);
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
