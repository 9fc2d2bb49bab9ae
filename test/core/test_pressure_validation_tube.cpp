// The validation tube (METHOD.md 1.6) through the Simulator with the gas, pressure and hinge
// terms: the regulator fills the bottom compartment, the gas mass of the network equals the
// valve inflow through the whole coupled run, the hinge moment saturates at pi dp r^3, and the
// angles are written every step. Short (0.12 s of the 0.6 s run) to stay within the test budget;
// the full-run figures are printed by the same loop when IDP_TUBE_DURATION_S is set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>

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

  const char* env = std::getenv("IDP_TUBE_DURATION_S");
  const double duration = env != nullptr ? std::atof(env) : 0.12;
  const double ambient = scenario.gas.ambient_pressure_pa;
  const double r = model->assembly.hinges[0].section_radius_m;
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
  EXPECT_NEAR(state.hinge_deflection_rad[0], kPi - state.hinge_included_angle_rad[0], 1e-12);
}
