#pragma once
/// @file node_params.hpp
/// The node's parameters, read once at start-up by readParameters(). Every one is tabled in the
/// README with its type, unit and default.

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "inflatable_deployment/core/scenario_loader.hpp"

namespace inflatable_deployment {
namespace ros_interface {

enum class ColorBy { Member, Pressure, Strain };

struct NodeParams {
  std::string scenario_path;                ///< ~scenario (required): scenario YAML file
  std::vector<core::ScenarioOverride> overrides;  ///< ~overrides (nested map) and ~set (list of "key=value")
  double real_time_factor = 1.0;            ///< ~real_time_factor: sim time per wall time; <= 0 as fast as possible
  double marker_rate_hz = 30.0;             ///< ~marker_rate_hz: MarkerArray publishing rate [Hz, wall]
  double state_rate_hz = 50.0;              ///< ~state_rate_hz: compartments, tf and status rate [Hz, wall]
  double clock_period_s = 1e-3;             ///< ~clock_period_s: /clock published every this much sim time [s]
  ColorBy color_by = ColorBy::Member;       ///< ~color_by: member | pressure | strain
  std::string world_frame = "world";        ///< ~world_frame: parent of the static base transform
  std::string base_frame = "deployment_base";  ///< ~base_frame: frame of every marker and joint
  bool autostart = true;                    ///< ~autostart: start stepping at once (else wait for ~resume)
  bool publish_clock = true;                ///< ~publish_clock: publish /clock (sim time)
  bool stop_at_end = true;                  ///< ~stop_at_end: pause at integrator.duration_s
  int threads = -1;                         ///< ~threads: overrides integrator.threads if >= 0
};

/// Reads every parameter from the private handle; throws core::ConfigError naming the parameter.
NodeParams readParameters(const ros::NodeHandle& private_nh);

const char* toString(ColorBy color_by);

}  // namespace ros_interface
}  // namespace inflatable_deployment
