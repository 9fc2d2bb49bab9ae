// deploy_sim: batch runs of a scenario without a ROS master (see README).
#include <iostream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"

int main(int argc, char** argv) {
  using namespace inflatable_deployment::core;
  std::string scenario_path;
  std::vector<ScenarioOverride> overrides;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--scenario" && i + 1 < argc) scenario_path = argv[++i];
      else if (arg == "--set" && i + 1 < argc) overrides.push_back(parseOverride(argv[++i]));
      else throw ConfigError("argument", arg, "--scenario FILE [--set key=value ...]");
    }
    if (scenario_path.empty()) throw ConfigError("--scenario", "", "a scenario file");
    const Scenario scenario = loadScenarioFile(scenario_path, overrides);
    std::cout << "scenario " << scenario.name << ": " << scenario.members.size() << " members\n";
  } catch (const ConfigError& e) {
    std::cerr << "deploy_sim: configuration error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
