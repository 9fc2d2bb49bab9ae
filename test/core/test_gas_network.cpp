// Compartment network (METHOD.md section 3): analytic discharge, adiabatic compression,
// equalisation with conservation, passage laws, valves and the model builder.
#include <gtest/gtest.h>

#include <cmath>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/gas/gas_network.hpp"
#include "inflatable_deployment/core/gas/valve_commands.hpp"

using namespace inflatable_deployment::core;

namespace {

// Rigid compartments (no surface): volumes are set by hand in the State.
GasModel rigidNetwork(int compartments) {
  GasModel model;
  model.gas.gas_constant_j_kgk = 296.798;
  model.gas.heat_capacity_ratio = 1.4;
  model.cv = model.gas.cv();
  model.cp = model.gas.cp();
  model.initial_temperature_k = 300.0;
  model.ambient_temperature_k = 300.0;
  for (int j = 0; j < compartments; ++j) {
    GasCompartment compartment;
    compartment.name = "c" + std::to_string(j);
    compartment.minimum_volume_m3 = 1e-12;
    model.compartments.push_back(compartment);
  }
  return model;
}

// Initialises the State and fills compartment j with gas at (P, T) in volume V.
State initialState(const GasModel& model) {
  State state;
  initializeGasState(model, Positions(3, 0), state);
  return state;
}

void fill(const GasModel& model, State& state, size_t j, double volume, double pressure, double temperature) {
  state.compartment_volume[j] = volume;
  state.compartment_gas_mass[j] = pressure * volume / (model.gas.gas_constant_j_kgk * temperature);
  state.compartment_internal_energy[j] = pressure * volume / (model.gas.heat_capacity_ratio - 1.0);
  updateGasDerived(model, state);
}

double sum(const std::vector<double>& values) {
  double total = 0.0;
  for (double v : values) total += v;
  return total;
}

/// A passage from compartment 0 to 1 of area [m^2], open from the start or not.
GasPassage link(double area_m2, bool initially_open) {
  GasPassage passage;
  passage.name = "link";
  passage.from = 0;
  passage.to = 1;
  passage.area_m2 = area_m2;
  passage.initially_open = initially_open;
  return passage;
}

/// What runStiffSteps() saw.
struct StiffRun {
  int most_substeps = 0;         ///< largest sub-step count of one step
  int implicit_substeps = 0;     ///< backward-Euler sub-steps, summed
  int newton_iterations = 0;     ///< summed
  std::vector<double> history;   ///< pressure of the watched compartment after each step [Pa]
  double energy0 = 0.0;          ///< total internal energy at the start [J]
  int num_colors = 0;            ///< colours of the backward-Euler Jacobian (0 if never used)
};

/// `steps` gas steps of dt on rigid tanks (passages updated before each), checking that no gas
/// mass turns non-positive and that total mass and energy stay within `conservation` (relative)
/// of the start; `state` ends at the last step.
StiffRun runStiffSteps(const GasModel& model, State& state, int steps, double dt, size_t watched, double conservation) {
  StiffRun run;
  const double mass0 = sum(state.compartment_gas_mass);
  run.energy0 = sum(state.compartment_internal_energy);
  GasWorkspace workspace;
  for (int step = 0; step < steps; ++step) {
    updatePassages(model, Positions(3, 0), step * dt, state);
    const GasStepReport report = advanceGas(model, state, dt, workspace);
    run.most_substeps = std::max(run.most_substeps, report.substeps);
    run.implicit_substeps += report.implicit_substeps;
    run.newton_iterations += report.newton_iterations;
    run.history.push_back(state.compartment_pressure[watched]);
    for (double m : state.compartment_gas_mass) EXPECT_GT(m, 0.0) << "step " << step;
  }
  EXPECT_NEAR(sum(state.compartment_gas_mass), mass0, conservation * mass0);
  EXPECT_NEAR(sum(state.compartment_internal_energy), run.energy0, conservation * run.energy0);
  run.num_colors = workspace.num_colors;
  return run;
}

/// Largest |a[i] / b[i] - 1| over i >= first (the histories of two integrators).
double worstRelativeDifference(const std::vector<double>& a, const std::vector<double>& b, size_t first) {
  double worst = 0.0;
  for (size_t i = first; i < b.size() && i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]) / b[i]);
  return worst;
}

}  // namespace

TEST(GasNetwork, RigidTankDischargesChokedIntoVacuumLikeTheClosedForm) {
  GasModel model = rigidNetwork(1);
  model.ambient_pressure_pa = 0.0;
  model.vents.push_back(GasVent{"leak", 0, 1e-6, 1.0});
  State state = initialState(model);
  const double v = 1e-3, p0 = 1e5, t0 = 300.0, k = 1.4, rs = model.gas.gas_constant_j_kgk;
  fill(model, state, 0, v, p0, t0);
  // Isentropic blow-down: P/P0 = (1 + (k-1)/2 a t)^(-2k/(k-1)), a = Cd A Gamma sqrt(R T0) / V.
  const double a = 1e-6 * chokedFlowFunction(k) * std::sqrt(rs * t0) / v;
  GasWorkspace workspace;
  const double dt = 1e-3;
  double worst = 0.0;
  for (int step = 1; step <= 3000; ++step) {
    advanceGas(model, state, dt, workspace);
    const double t = step * dt;
    const double exact = p0 * std::pow(1.0 + 0.5 * (k - 1.0) * a * t, -2.0 * k / (k - 1.0));
    worst = std::max(worst, std::abs(state.compartment_pressure[0] / exact - 1.0));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(state.compartment_pressure[0], 0.5 * p0);  // a real blow-down happened
  std::printf("[ figures  ] tank blow-down: worst rel. error %.3e over %d s (P_end/P0 = %.4f)\n", worst, 3,
              state.compartment_pressure[0] / p0);
}

TEST(GasNetwork, AdiabaticCompressionKeepsTVtoKMinusOneConstant) {
  GasModel model = rigidNetwork(1);
  State state = initialState(model);
  const double v0 = 1e-3, k = 1.4;
  fill(model, state, 0, v0, 1e5, 300.0);
  const double invariant0 = state.compartment_temperature[0] * std::pow(v0, k - 1.0);
  GasWorkspace workspace;
  const double dt = 1e-4;
  double worst = 0.0;
  for (int step = 0; step < 2000; ++step) {
    // Compress to 40 % and back partly, with a varying rate.
    const double s0 = step * dt, s1 = (step + 1) * dt;
    const double v_now = v0 * (1.0 - 0.6 * std::sin(0.5 * kPi * s0 / 0.15));
    const double v_next = v0 * (1.0 - 0.6 * std::sin(0.5 * kPi * s1 / 0.15));
    state.compartment_volume[0] = v_now;
    state.compartment_volume_rate[0] = (v_next - v_now) / dt;
    advanceGas(model, state, dt, workspace);
    state.compartment_volume[0] = v_next;
    updateGasDerived(model, state);
    const double invariant = state.compartment_temperature[0] * std::pow(v_next, k - 1.0);
    worst = std::max(worst, std::abs(invariant / invariant0 - 1.0));
  }
  EXPECT_LT(worst, 1e-10);
  std::printf("[ figures  ] adiabatic compression: max |T V^(k-1) / initial - 1| = %.3e\n", worst);
}

TEST(GasNetwork, TwoRigidCompartmentsEqualiseConservingMassAndEnergy) {
  GasModel model = rigidNetwork(2);
  model.passages.push_back(link(1e-5, true));
  State state = initialState(model);
  const double v1 = 1e-3, v2 = 2e-3;
  fill(model, state, 0, v1, 2e5, 300.0);
  fill(model, state, 1, v2, 1e5, 350.0);
  const double mass0 = sum(state.compartment_gas_mass);
  const double energy0 = sum(state.compartment_internal_energy);
  GasWorkspace workspace;
  int substeps = 0;
  for (int step = 0; step < 2000; ++step) {
    updatePassages(model, Positions(3, 0), step * 1e-2, state);
    substeps += advanceGas(model, state, 1e-2, workspace).substeps;
  }
  const double k = 1.4;
  const double expected = (k - 1.0) * energy0 / (v1 + v2);
  EXPECT_NEAR(state.compartment_pressure[0], expected, 1e-9 * expected);
  EXPECT_NEAR(state.compartment_pressure[1], expected, 1e-9 * expected);
  EXPECT_NEAR(sum(state.compartment_gas_mass), mass0, 1e-14 * mass0);
  EXPECT_NEAR(sum(state.compartment_internal_energy), energy0, 1e-14 * energy0);
  EXPECT_GT(substeps, 2000);  // sub-stepped near equalisation
  std::printf("[ figures  ] equalisation: P = %.6f Pa (expected %.6f), mass drift %.2e, energy drift %.2e, "
              "%d RK4 sub-steps for 2000 steps\n",
              state.compartment_pressure[0], expected, sum(state.compartment_gas_mass) / mass0 - 1.0,
              sum(state.compartment_internal_energy) / energy0 - 1.0, substeps);
}

TEST(GasNetwork, StiffSmallTanksNeedFewSubStepsAndStayConservative) {
  // Antenna-like: two 5e-5 m^3 compartments (a folded torus section) joined by a wide passage
  // (5e-4 m^2), a structural step of 1.7e-5 s, a 1 : 100 start. The
  // sub-step rule (h <= 1 / lambda) keeps RK4 (stable to h lambda = 2.78) within a few sub-steps
  // per step, and the answer matches the closed-form equilibrium with conservation to round-off.
  GasModel model = rigidNetwork(2);
  model.passages.push_back(link(5e-4, true));
  State state = initialState(model);
  const double v = 5e-5;
  fill(model, state, 0, v, 2e4, 300.0);
  fill(model, state, 1, v, 2e2, 300.0);
  const double mass0 = sum(state.compartment_gas_mass);
  const double energy0 = sum(state.compartment_internal_energy);
  GasWorkspace workspace;
  int most = 0, total = 0;
  const int steps = 2000;
  for (int step = 0; step < steps; ++step) {
    updatePassages(model, Positions(3, 0), step * 1.7e-5, state);
    const GasStepReport report = advanceGas(model, state, 1.7e-5, workspace);
    most = std::max(most, report.substeps);
    total += report.substeps;
    ASSERT_GT(state.compartment_gas_mass[1], 0.0);
  }
  const double expected = (1.4 - 1.0) * energy0 / (2.0 * v);
  EXPECT_NEAR(state.compartment_pressure[0], expected, 1e-6 * expected);
  EXPECT_NEAR(state.compartment_pressure[1], expected, 1e-6 * expected);
  EXPECT_NEAR(sum(state.compartment_gas_mass), mass0, 1e-13 * mass0);
  EXPECT_NEAR(sum(state.compartment_internal_energy), energy0, 1e-13 * energy0);
  EXPECT_LE(most, 10);
  std::printf("[ figures  ] stiff two-tank: at most %d, mean %.2f RK4 sub-steps per 1.7e-5 s step; P %.6g Pa "
              "(expected %.6g)\n",
              most, static_cast<double>(total) / steps, state.compartment_pressure[0], expected);
}

TEST(GasNetwork, VeryStiffStepsTakeBackwardEulerConservativelyAndMatchRK4) {
  // Folded-compartment-like: two 5e-8 m^3 tanks (1e-3 of the case above) joined by 5e-4 m^2, a
  // 1.7e-5 s structural step, 1 : 100 start. RK4 alone needs hundreds of sub-steps per step; with
  // the default switch (implicit_above_substeps = 16) each step is one backward-Euler step. Both
  // reach the closed-form equilibrium, conserve mass and energy to round-off and agree once the
  // first-order transient (a few steps of 1.7e-5 s) has passed.
  auto run = [](int implicit_above) {
    GasModel model = rigidNetwork(2);
    model.passages.push_back(link(5e-4, true));
    model.implicit_above_substeps = implicit_above;
    State state = initialState(model);
    fill(model, state, 0, 5e-8, 2e4, 300.0);
    fill(model, state, 1, 5e-8, 2e2, 300.0);
    const StiffRun r = runStiffSteps(model, state, 200, 1.7e-5, 1, 1e-13);
    const double expected = (1.4 - 1.0) * r.energy0 / 1e-7;
    EXPECT_NEAR(state.compartment_pressure[0], expected, 1e-6 * expected);
    EXPECT_NEAR(state.compartment_pressure[1], expected, 1e-6 * expected);
    return r;
  };
  const StiffRun rk4 = run(0), be = run(16);
  EXPECT_GT(rk4.most_substeps, 100);
  EXPECT_EQ(rk4.implicit_substeps, 0);
  EXPECT_LE(be.most_substeps, 16);
  EXPECT_GT(be.implicit_substeps, 0);
  const double worst_late = worstRelativeDifference(be.history, rk4.history, 10);
  EXPECT_LT(worst_late, 1e-6);
  std::printf("[ figures  ] very stiff two-tank: RK4 at most %d sub-steps per step; backward Euler at most %d "
              "(%d implicit in 200 steps); after 10 steps |P_BE / P_RK4 - 1| <= %.2e; at step 1 %.3g vs %.3g Pa\n",
              rk4.most_substeps, be.most_substeps, be.implicit_substeps, worst_late, be.history[0], rk4.history[0]);
}

// A ring of 24 stiff tanks, like the folded torus's compartments: the backward-Euler Jacobian
// comes from one perturbed evaluation per colour and variable (a distance-2 colouring: 3 colours
// on a ring of 24, so 6 evaluations instead of 48) and is reused while Newton contracts with it.
// Against RK4 on the same steps: mass and energy conserved to round-off, the same pressures to
// 1e-6 once the first-order transient has passed, and the closed-form equilibrium (passages of
// 1e-4 m^2 between 5e-8 m^3 tanks, 1.7e-5 s steps: RK4 needs tens of sub-steps per step).
TEST(GasNetwork, ColouredJacobianOnARingMatchesRK4) {
  constexpr int kTanks = 24;
  auto run = [](int implicit_above) {
    GasModel model = rigidNetwork(kTanks);
    for (int j = 0; j < kTanks; ++j) {
      GasPassage passage = link(1e-4, true);
      passage.from = j;
      passage.to = (j + 1) % kTanks;
      model.passages.push_back(passage);
    }
    model.implicit_above_substeps = implicit_above;
    State state = initialState(model);
    for (int j = 0; j < kTanks; ++j) fill(model, state, j, 5e-8, j == 0 ? 2e4 : 2e2 + 10.0 * j, 300.0);
    // Watched: tank 12, across the ring from the full tank. Round-off of 400 steps of 24 tanks'
    // flows (RK4: up to ~100 sub-steps each): 1e-11.
    const StiffRun r = runStiffSteps(model, state, 400, 1.7e-5, 12, 1e-11);
    if (implicit_above > 0) {
      EXPECT_EQ(r.num_colors, 3);
    }
    const double expected = (1.4 - 1.0) * r.energy0 / (kTanks * 5e-8);
    for (int j = 0; j < kTanks; ++j) EXPECT_NEAR(state.compartment_pressure[j], expected, 1e-5 * expected) << "tank " << j;
    return r;
  };
  const StiffRun rk4 = run(0), be = run(16);
  EXPECT_EQ(rk4.implicit_substeps, 0);
  EXPECT_GT(be.implicit_substeps, 0);
  const double worst_late = worstRelativeDifference(be.history, rk4.history, 40);
  EXPECT_LT(worst_late, 1e-6);
  std::printf("[ figures  ] ring of 24 stiff tanks: %d backward-Euler steps, %d Newton iterations; after 40 steps "
              "|P_BE / P_RK4 - 1| <= %.2e\n", be.implicit_substeps, be.newton_iterations, worst_late);
}

TEST(GasNetwork, StepAveragedFlowsAccountForTheMassChange) {
  GasModel model = rigidNetwork(2);
  model.passages.push_back(link(1e-5, true));
  State state = initialState(model);
  fill(model, state, 0, 1e-3, 3e5, 300.0);
  fill(model, state, 1, 1e-3, 1e5, 300.0);
  GasWorkspace workspace;
  const double before = state.compartment_gas_mass[1];
  advanceGas(model, state, 1e-3, workspace);
  EXPECT_NEAR(state.compartment_gas_mass[1] - before, state.passage_mass_flow[0] * 1e-3, 1e-15);
  EXPECT_NEAR(state.compartment_mass_flow_in[1], state.passage_mass_flow[0], 1e-15);
  EXPECT_NEAR(state.compartment_mass_flow_out[0], state.passage_mass_flow[0], 1e-15);
}

TEST(GasNetwork, PassageLatchesOnPressureDifferenceAndStaysOpen) {
  GasModel model = rigidNetwork(2);
  GasPassage passage = link(1e-6, false);
  passage.open_pressure_difference_pa = 5e4;
  model.passages.push_back(passage);
  State state = initialState(model);
  fill(model, state, 0, 1e-3, 1.4e5, 300.0);
  fill(model, state, 1, 1e-3, 1e5, 300.0);
  updatePassages(model, Positions(3, 0), 0.0, state);
  EXPECT_EQ(state.passage_open_fraction[0], 0.0);
  EXPECT_LT(state.passage_opened_at_s[0], 0.0);
  fill(model, state, 0, 1e-3, 1.6e5, 300.0);
  updatePassages(model, Positions(3, 0), 0.25, state);
  EXPECT_EQ(state.passage_open_fraction[0], 1.0);
  EXPECT_EQ(state.passage_opened_at_s[0], 0.25);
  // Equal pressures again: stays open, opening time kept.
  fill(model, state, 0, 1e-3, 1e5, 300.0);
  updatePassages(model, Positions(3, 0), 0.5, state);
  EXPECT_EQ(state.passage_open_fraction[0], 1.0);
  EXPECT_EQ(state.passage_opened_at_s[0], 0.25);
}

TEST(GasNetwork, PassageAreaFollowsTheFoldAngle) {
  GasModel model = rigidNetwork(2);
  GasPassage passage = link(1e-6, false);
  passage.hinge = 0;
  passage.hinge_ring_a = {0};
  passage.hinge_ring = {1};
  passage.hinge_ring_b = {2};
  passage.closed_deflection_rad = degToRad(120.0);
  passage.open_deflection_rad = degToRad(30.0);
  model.passages.push_back(passage);
  State state = initialState(model);
  fill(model, state, 0, 1e-3, 1e5, 300.0);
  fill(model, state, 1, 1e-3, 1e5, 300.0);
  auto positions = [](double deflection_deg) {
    Positions x(3, 3);
    x.col(0) = Vec3(0, 0, 0);
    x.col(1) = Vec3(1, 0, 0);
    x.col(2) = Vec3(1 + std::cos(degToRad(deflection_deg)), std::sin(degToRad(deflection_deg)), 0);
    return x;
  };
  EXPECT_NEAR(passageHingeDeflection(model.passages[0], positions(140.0)), degToRad(140.0), 1e-12);
  updatePassages(model, positions(140.0), 0.0, state);
  EXPECT_EQ(state.passage_open_fraction[0], 0.0);
  updatePassages(model, positions(120.0), 0.1, state);
  EXPECT_NEAR(state.passage_open_fraction[0], 0.0, 1e-12);
  updatePassages(model, positions(75.0), 0.2, state);
  EXPECT_NEAR(state.passage_open_fraction[0], 0.5, 1e-12);
  EXPECT_EQ(state.passage_opened_at_s[0], 0.2);
  updatePassages(model, positions(10.0), 0.3, state);
  EXPECT_NEAR(state.passage_open_fraction[0], 1.0, 1e-12);
  // The fold law is not a latch: folding back pinches it again.
  updatePassages(model, positions(130.0), 0.4, state);
  EXPECT_EQ(state.passage_open_fraction[0], 0.0);
  EXPECT_EQ(state.passage_opened_at_s[0], 0.2);
}

TEST(GasNetwork, RegulatorHoldsTargetAndNeverOvershoots) {
  GasModel model = rigidNetwork(1);
  GasValve valve;
  valve.name = "inlet";
  valve.compartment = 0;
  valve.mode = ValveMode::Regulator;
  valve.supply_pressure_pa = 1e5;
  valve.supply_temperature_k = 300.0;
  valve.area_m2 = 1e-6;
  valve.target_pressure_pa = 3e4;
  valve.initial_open_fraction = 1.0;
  model.valves.push_back(valve);
  State state = initialState(model);
  fill(model, state, 0, 1e-4, 1e3, 300.0);
  GasWorkspace workspace;
  double highest = 0.0;
  for (int step = 0; step < 2000; ++step) {
    advanceGas(model, state, 1e-3, workspace);
    highest = std::max(highest, state.compartment_pressure[0]);
  }
  EXPECT_LE(highest, 3e4 * (1.0 + 1e-12));
  EXPECT_GT(state.compartment_pressure[0], 3e4 * (1.0 - model.regulator_band_fraction));
  // Target above the supply: limited by the supply.
  state.valve_target_pressure[0] = 2e5;
  for (int step = 0; step < 4000; ++step) advanceGas(model, state, 1e-3, workspace);
  EXPECT_LE(state.compartment_pressure[0], 1e5 * (1.0 + 1e-12));
  EXPECT_GT(state.compartment_pressure[0], 0.99e5);
  std::printf("[ figures  ] regulator: max P %.3f Pa for target 30000 Pa\n", highest);
}

TEST(GasNetwork, ImposedMassFlowAddsExactlyThatMassAndEnthalpy) {
  GasModel model = rigidNetwork(1);
  GasValve valve;
  valve.name = "pump";
  valve.compartment = 0;
  valve.mode = ValveMode::MassFlow;
  valve.supply_temperature_k = 320.0;
  valve.mass_flow_kg_s = 2e-4;
  valve.initial_open_fraction = 0.5;
  model.valves.push_back(valve);
  State state = initialState(model);
  fill(model, state, 0, 1e-3, 1e4, 300.0);
  const double m0 = state.compartment_gas_mass[0], u0 = state.compartment_internal_energy[0];
  GasWorkspace workspace;
  for (int step = 0; step < 100; ++step) advanceGas(model, state, 1e-2, workspace);
  EXPECT_NEAR(state.compartment_gas_mass[0] - m0, 1e-4, 1e-16);
  EXPECT_NEAR(state.compartment_internal_energy[0] - u0, model.cp * 320.0 * 1e-4, 1e-10);
  EXPECT_NEAR(state.valve_mass_flow[0], 1e-4, 1e-16);
}

TEST(GasNetwork, ScheduleAppliesCommandsAtTheNearestStep) {
  GasModel model = rigidNetwork(1);
  GasValve valve;
  valve.name = "inlet";
  valve.compartment = 0;
  valve.mode = ValveMode::Supply;
  valve.supply_pressure_pa = 1e5;
  valve.area_m2 = 1e-6;
  model.valves.push_back(valve);
  model.schedule.push_back(ValveCommandParams{0.0105, "inlet", ValveAction::SetFraction, 0.5});
  model.schedule.push_back(ValveCommandParams{0.02, "inlet", ValveAction::Close, 0.0});
  State state = initialState(model);
  const double dt = 1e-3;
  int opened_step = -1, closed_step = -1;
  for (int step = 0; step < 30; ++step) {
    applyValveSchedule(model, state, step * dt, dt);
    if (opened_step < 0 && state.valve_open_fraction[0] == 0.5) opened_step = step;
    if (opened_step >= 0 && closed_step < 0 && state.valve_open_fraction[0] == 0.0) closed_step = step;
  }
  EXPECT_EQ(opened_step, 10);  // 0.0105 is nearest to the step starting at 0.010 (within dt/2)
  EXPECT_EQ(closed_step, 20);
  EXPECT_EQ(state.valve_schedule_next, 2);
}

TEST(GasModelBuilder, ResolvesNamesAndRejectsUnknownOnesByKey) {
  // A unit cube compartment "box_0" and an empty one "box_1", built by hand.
  Assembly assembly;
  assembly.unstressed.resize(3, 8);
  for (int i = 0; i < 8; ++i) assembly.unstressed.col(i) = Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  assembly.folded = assembly.unstressed;
  const int faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                            {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  assembly.triangles.resize(3, 12);
  for (int t = 0; t < 12; ++t) assembly.triangles.col(t) = Eigen::Vector3i(faces[t][0], faces[t][1], faces[t][2]);
  Compartment box;
  box.name = "box_0";
  for (int t = 0; t < 12; ++t) box.triangles.push_back(t);
  box.section_area_m2 = 1.0;
  assembly.compartments.push_back(box);
  Compartment other;
  other.name = "box_1";
  other.design_volume_m3 = 2.0;
  assembly.compartments.push_back(other);

  Scenario scenario;
  scenario.gas.initial_pressure_pa = 1000.0;
  scenario.gas.initial_temperature_k = 300.0;
  PassageParams passage;
  passage.name = "p";
  passage.from = "box_0";
  passage.to = "box_1";
  scenario.passages.push_back(passage);
  ValveParams valve;
  valve.name = "inlet";
  valve.compartment = "box_0";
  valve.supply_pressure_pa = 1e5;
  valve.area_m2 = 1e-6;
  scenario.valves.push_back(valve);
  scenario.valve_schedule.push_back(ValveCommandParams{0.5, "inlet", ValveAction::Open, 1.0});
  scenario.valve_schedule.push_back(ValveCommandParams{0.1, "inlet", ValveAction::SetFraction, 0.3});

  const GasModel model = buildGasModel(scenario, assembly);
  EXPECT_NEAR(model.cv, 296.798 / 0.4, 1e-9);
  EXPECT_NEAR(model.cp, 1.4 * 296.798 / 0.4, 1e-9);
  EXPECT_EQ(model.passages[0].from, 0);
  EXPECT_EQ(model.passages[0].to, 1);
  EXPECT_NEAR(model.passages[0].area_m2, 0.1, 1e-15);  // section area / 10
  EXPECT_NEAR(model.compartments[0].design_volume_m3, 1.0, 1e-12);  // from the unstressed mesh
  EXPECT_NEAR(model.compartments[0].minimum_volume_m3, 1e-4, 1e-16);
  EXPECT_NEAR(model.compartments[1].minimum_volume_m3, 2e-4, 1e-16);
  EXPECT_EQ(model.schedule[0].time_s, 0.1);  // sorted by time
  EXPECT_NEAR(compartmentVolume(model.compartments[0], assembly.folded), 1.0, 1e-14);

  // Residual gas at the initial pressure in the folded volume.
  State state;
  initializeGasState(model, assembly.folded, state);
  EXPECT_NEAR(state.compartment_pressure[0], 1000.0, 1e-9);
  EXPECT_NEAR(state.compartment_temperature[0], 300.0, 1e-9);
  EXPECT_NEAR(state.compartment_gas_mass[0], 1000.0 / (296.798 * 300.0), 1e-15);

  auto expectKey = [&](Scenario bad, const std::string& key) {
    try {
      buildGasModel(bad, assembly);
      ADD_FAILURE() << "no ConfigError for " << key;
    } catch (const ConfigError& error) {
      EXPECT_EQ(error.key(), key) << error.what();
    }
  };
  Scenario bad = scenario;
  bad.passages[0].to = "nowhere";
  expectKey(bad, "passages[0].to");
  bad = scenario;
  bad.passages[0].hinge = "no_hinge";
  expectKey(bad, "passages[0].hinge");
  bad = scenario;
  bad.valves[0].compartment = "nowhere";
  expectKey(bad, "valves[0].compartment");
  bad = scenario;
  bad.valve_schedule[1].valve = "ghost";
  expectKey(bad, "valve_schedule[1].valve");
  bad = scenario;
  bad.valve_schedule[0].action = ValveAction::SetFraction;
  bad.valve_schedule[0].value = 1.5;
  expectKey(bad, "valve_schedule[0].value");
}
