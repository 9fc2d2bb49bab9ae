// The validation tube (METHOD.md 1.6) through the Simulator with the gas, pressure and hinge
// terms: the regulator fills the bottom compartment, the gas mass of the network equals the
// valve inflow through the whole coupled run, the hinge moment saturates at pi dp r^3, the
// hinge's deflection is the angle between the halves' axes measured from the nodes, and the
// fold's passage follows its pinch rule. Short (0.12 s of the 0.6 s run) to stay within the test budget;
// the full-run figures are printed by the same loop when IDP_TUBE_DURATION_S is set (the
// deployment time is printed, not asserted: docs/VALIDATION.md gives the experiment's sequence but
// no time for it).
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "inflatable_deployment/core/forces/hinge.hpp"
#include "inflatable_deployment/core/forces/pressure.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/simulator.hpp"

using namespace inflatable_deployment::core;

TEST(ValidationTube, InflatesWithGasConservedThroughTheCoupledRun) {
  const Scenario scenario = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml");
  auto model = std::make_shared<const Model>(buildModel(scenario, buildAssembly(scenario)));
  Simulator simulator(model);
  simulator.addTerm(std::make_unique<PressureTerm>(*model));
  simulator.addTerm(std::make_unique<HingeTerm>(*model));
  State state;
  simulator.reset(state);
  ASSERT_EQ(state.hinge_included_angle_rad.size(), 1u);
  ASSERT_EQ(state.compartment_pressure.size(), 2u);

  const double duration = 0.12;  // [s] past the passage's opening (0.062 s without contact)
  const double ambient = scenario.gas.ambient_pressure_pa;
  const double r = model->assembly.hinges[0].section_radius_m;
  // The deflection measured here from the node positions: each half's axis the chord from its
  // end ring's centroid to the crease ring's (the tube's member rings: base ring 0, crease ring
  // 10, tip ring 20), the deflection the angle between them by acos of the unit chords' dot
  // product (HingeTerm uses atan2 of their cross and dot products). And the passage at the fold
  // against the config's pinch rule: open fraction (closed - deflection) / (closed - open)
  // clamped to [0, 1] (closed 120 deg, open 60 deg).
  const Hinge& hinge = model->assembly.hinges[0];
  const std::vector<IndexList>& rings = model->assembly.members[0].rings;
  ASSERT_EQ(rings.size(), 21u);
  ASSERT_EQ(rings[10], hinge.ring);
  ASSERT_EQ(rings.front(), hinge.ring_a);
  ASSERT_EQ(rings.back(), hinge.ring_b);
  auto centroid = [&](const Positions& x, const IndexList& ring) {
    Vec3 c = Vec3::Zero();
    for (int id : ring) c += x.col(id);
    return Vec3(c / static_cast<double>(ring.size()));
  };
  // The hinge's figures of a step are those of its force evaluation, at the positions the step
  // started from (State::node_position_prev once it has run).
  auto measuredDeflection = [&](const Positions& x) {
    const Vec3 bottom = (centroid(x, rings[10]) - centroid(x, rings.front())).normalized();
    const Vec3 top = (centroid(x, rings.back()) - centroid(x, rings[10])).normalized();
    return std::acos(std::max(-1.0, std::min(1.0, bottom.dot(top))));
  };
  ASSERT_EQ(scenario.passages.size(), 1u);
  const double closed = degToRad(scenario.passages[0].closed_deflection_deg), open = degToRad(scenario.passages[0].open_deflection_deg);
  ASSERT_NEAR(radToDeg(closed), 120.0, 1e-12);
  ASSERT_NEAR(radToDeg(open), 60.0, 1e-12);
  double worst_deflection = 0.0, worst_passage = 0.0, smallest_deflection = kPi;
  int partly_open_steps = 0;
  double mass0 = -1.0, inflow = 0.0, next_print = 0.0, deployed_at = -1.0;
  std::printf("[ figures  ] dt = %.3e s\n", simulator.timeStep().step_s);
  std::printf("[ figures  ]  t [s]  included [deg]  P0, P1 gauge [kPa]  passage  M [N m]\n");
  while (state.time_s < duration) {
    const double dt = simulator.timeStep().step_s;
    if (!simulator.step(state)) break;
    if (mass0 < 0.0) {
      // Residual gas as initialised in the first prepare(), plus this step's inflow.
      mass0 = state.compartment_gas_mass[0] + state.compartment_gas_mass[1] - state.valve_mass_flow[0] * dt;
    }
    inflow += state.valve_mass_flow[0] * dt;
    {
      const double measured = measuredDeflection(state.node_position_prev);
      // acos of a unit dot product: round-off ~1e-16 / sin(deflection), and ~sqrt(2 eps) = 2e-8 rad
      // near straight; 1e-7 rad covers both.
      worst_deflection = std::max(worst_deflection, std::abs(state.hinge_deflection_rad[0] - measured));
      ASSERT_NEAR(state.hinge_deflection_rad[0], measured, 1e-7) << "t = " << state.time_s;
      // The passage is set from the same positions as the hinge: the rule's value to round-off.
      if (!state.passage_latched_open[0]) {
        const double expected = std::min(1.0, std::max(0.0, (closed - measured) / (closed - open)));
        worst_passage = std::max(worst_passage, std::abs(state.passage_open_fraction[0] - expected));
        ASSERT_NEAR(state.passage_open_fraction[0], expected, 1e-9) << "t = " << state.time_s;
        if (expected > 0.0 && expected < 1.0) ++partly_open_steps;
      }
      smallest_deflection = std::min(smallest_deflection, measured);
    }
    const double included = radToDeg(state.hinge_included_angle_rad[0]);
    if (deployed_at < 0.0 && included > 175.0) deployed_at = state.time_s;
    if (state.time_s >= next_print) {
      std::printf("[ figures  ]  %.3f  %7.2f  %7.3f %7.3f  %.2f  %.4f\n", state.time_s, included,
                  (state.compartment_pressure[0] - ambient) / 1e3, (state.compartment_pressure[1] - ambient) / 1e3,
                  state.passage_open_fraction[0], state.hinge_moment_nm[0]);
      next_print += 0.02;
    }
  }
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  std::printf("[ figures  ] passage first open at %.4f s, included > 175 deg at %.4f s, final %.2f deg\n",
              state.passage_opened_at_s[0], deployed_at, radToDeg(state.hinge_included_angle_rad[0]));

  // The regulator brought the bottom compartment to the design pressure (31 kPa gauge).
  EXPECT_GT(state.compartment_pressure[0] - ambient, 0.9 * 31e3);
  // Network mass = residual + valve inflow, to round-off, through the coupled run.
  const double mass = state.compartment_gas_mass[0] + state.compartment_gas_mass[1];
  EXPECT_NEAR(mass, mass0 + inflow, 1e-10 * mass);
  // Hinge moment in saturation: pi dp r^3 with dp the mean gauge pressure of the two halves.
  const double dp = 0.5 * (state.compartment_pressure[0] + state.compartment_pressure[1]) - ambient;
  const double saturation = kPi * dp * r * r * r;
  EXPECT_NEAR(state.hinge_moment_nm[0], saturation, 0.02 * saturation);  // pressures of t vs t + dt
  std::printf("[ figures  ] deflection: worst |hinge - measured| %.2e rad; passage: worst |fraction - rule| %.2e, "
              "%d steps partly open; smallest deflection %.1f deg\n",
              worst_deflection, worst_passage, partly_open_steps, radToDeg(smallest_deflection));
  // The comparisons followed a moving hinge through the pinch band: the fold opened past the
  // rule's closed angle (deflection below 120 deg) and the passage was partly open for many steps.
  EXPECT_LT(smallest_deflection, closed);
  EXPECT_GT(partly_open_steps, 100);
}
