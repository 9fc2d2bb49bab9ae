// The one scenario loader: shipped files load, overrides apply, and every kind of bad input
// throws a ConfigError naming the key.
#include <gtest/gtest.h>

#include <string>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"

using namespace inflatable_deployment::core;

namespace {

const std::string kMinimal = R"(
name: mini
materials:
  film: {youngs_modulus_pa: 1.0e8, poisson_ratio: 0.3, thickness_m: 1.0e-4, density_kg_m3: 900}
members:
  - {name: tube, type: tube, material: film, length_m: 0.2, section_radius_m: 0.01, rings: 5, nodes_per_ring: 8,
     fold: {pattern: fold_in_half, included_angle_deg: 40}}
valves:
  - {name: inlet, compartment: tube_0, mode: mass_flow, mass_flow_kg_s: 1.0e-5}
)";

// Returns the key of the ConfigError thrown by loading `text`, or "" if none was thrown.
std::string errorKey(const std::string& text, const std::vector<ScenarioOverride>& overrides = {}) {
  try {
    loadScenarioText(text, overrides);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}

}  // namespace

TEST(ScenarioLoader, ShippedScenariosLoad) {
  const Scenario tube = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml");
  EXPECT_EQ(tube.name, "tube_validation");
  ASSERT_EQ(tube.members.size(), 1u);
  EXPECT_EQ(tube.members[0].fold.pattern, FoldPattern::FoldInHalf);
  EXPECT_DOUBLE_EQ(tube.members[0].fold.included_angle_deg, 40.0);
  EXPECT_DOUBLE_EQ(tube.members[0].section_radius_m, 0.012);
  EXPECT_DOUBLE_EQ(tube.gas.ambient_pressure_pa, 1030.0);
  ASSERT_EQ(tube.rigid_bodies.size(), 1u);
  EXPECT_DOUBLE_EQ(tube.rigid_bodies[0].mass_kg, 0.0757);

  const Scenario antenna = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml");
  EXPECT_EQ(antenna.assembly, AssemblyLayout::IaeAntenna);
  EXPECT_EQ(antenna.members.size(), 5u);
  EXPECT_EQ(antenna.passages.size(), 9u + 24u);
  EXPECT_DOUBLE_EQ(antenna.cable_material.youngs_modulus_pa, 131e9);
}

TEST(ScenarioLoader, DefaultsFillOmittedKeys) {
  const Scenario s = loadScenarioText(kMinimal);
  EXPECT_TRUE(s.membrane.wrinkling);
  EXPECT_DOUBLE_EQ(s.membrane.slack_residual_factor, 1e-3);
  EXPECT_FALSE(s.gravity.enabled);
  EXPECT_DOUBLE_EQ(s.hinges.exponent_coefficient, 3.12);
  EXPECT_EQ(s.valves[0].mode, ValveMode::MassFlow);
}

TEST(ScenarioLoader, OverridesByIndexAndByName) {
  const Scenario s = loadScenarioText(kMinimal, {parseOverride("integrator.duration_s=0.25"),
                                                 parseOverride("members.tube.refinement=2"),
                                                 parseOverride("members[0].fold.included_angle_deg=60"),
                                                 parseOverride("gravity.acceleration_m_s2=[0, -1, 0]")});
  EXPECT_DOUBLE_EQ(s.integrator.duration_s, 0.25);
  EXPECT_EQ(s.members[0].refinement, 2);
  EXPECT_DOUBLE_EQ(s.members[0].fold.included_angle_deg, 60.0);
  EXPECT_DOUBLE_EQ(s.gravity.acceleration_m_s2[1], -1.0);
}

TEST(ScenarioLoader, BadInputNamesTheKey) {
  // not YAML at all
  EXPECT_EQ(errorKey("name: [unclosed"), "<text>");
  EXPECT_EQ(errorKey("just a sentence"), "<text>");
  // missing required key
  EXPECT_EQ(errorKey("materials: {}\nmembers: []\n"), "name");
  // negative radius
  EXPECT_EQ(errorKey(kMinimal, {parseOverride("members[0].section_radius_m=-0.01")}), "members[0].section_radius_m");
  // unknown fold pattern
  EXPECT_EQ(errorKey(kMinimal, {parseOverride("members[0].fold.pattern=origami")}), "members[0].fold.pattern");
  // typo in a key
  EXPECT_EQ(errorKey(kMinimal + "integrator: {duraton_s: 1}\n"), "integrator.duraton_s");
  // wrong type
  EXPECT_EQ(errorKey(kMinimal, {parseOverride("members[0].rings=many")}), "members[0].rings");
  // unknown cross-reference
  EXPECT_EQ(errorKey(kMinimal, {parseOverride("valves[0].compartment=tube_7")}), "valves[0].compartment");
  // unknown stable-step rule
  EXPECT_EQ(errorKey(kMinimal, {parseOverride("integrator.stable_step=guess")}), "integrator.stable_step");
  // an override of a list item that does not exist
  EXPECT_EQ(errorKey(kMinimal, {parseOverride("members.mast.refinement=2")}), "members.mast.refinement");
  EXPECT_THROW(parseOverride("no_equals_sign"), ConfigError);
}

TEST(ScenarioLoader, MessageIsOneLineWithKeyValueAndExpectation) {
  try {
    loadScenarioText(kMinimal, {parseOverride("members[0].section_radius_m=-0.01")});
    FAIL() << "no error thrown";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos);
    EXPECT_NE(what.find("members[0].section_radius_m"), std::string::npos);
    EXPECT_NE(what.find("-0.01"), std::string::npos);
    EXPECT_NE(what.find("positive"), std::string::npos);
  }
}
