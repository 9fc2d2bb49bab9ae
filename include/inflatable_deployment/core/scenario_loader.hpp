#pragma once
/// @file scenario_loader.hpp
/// The one scenario loader, shared by deployment_node and deploy_sim.
///
/// A scenario is a YAML file (layout in scenario.hpp). Keys are checked strictly: an unknown key,
/// a missing required key, a value of the wrong type or out of range throws ConfigError with the
/// full dotted key (`members[1].section_radius_m`), the value and what was expected.
///
/// Overrides ("key=value", key dotted, list items by index or by their `name`) are applied to the
/// YAML tree before conversion, so they pass the same checks:
/// @code
///   integrator.duration_s=0.2
///   members.tube.refinement=2        # the member named "tube"
///   members[0].fold.included_angle_deg=60
///   contact.enabled=false
/// @endcode

#include <string>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/scenario.hpp"

namespace YAML {
class Node;
}

namespace inflatable_deployment {
namespace core {

/// One "key=value" override.
struct ScenarioOverride {
  std::string key;    ///< dotted key, e.g. integrator.duration_s
  std::string value;  ///< YAML scalar or flow sequence text, e.g. 0.2, true, [0, 0, 1]
};

/// Parses "key=value"; throws ConfigError if there is no '=' or the key is empty.
ScenarioOverride parseOverride(const std::string& text);

/// Loads, overrides, converts and validates a scenario file. Throws ConfigError.
Scenario loadScenarioFile(const std::string& path, const std::vector<ScenarioOverride>& overrides = {});

/// Same, from YAML text (tests, rosparam strings). `source` names the origin in messages.
Scenario loadScenarioText(const std::string& yaml_text, const std::vector<ScenarioOverride>& overrides = {},
                          const std::string& source = "<text>");

/// Applies one override to a YAML tree in place. Throws ConfigError if the path does not exist
/// (a new key may only be created under an existing map).
void applyOverride(YAML::Node& root, const ScenarioOverride& override_entry);

}  // namespace core
}  // namespace inflatable_deployment
