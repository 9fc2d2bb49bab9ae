#include "inflatable_deployment/ros/node_params.hpp"

#include <xmlrpcpp/XmlRpcValue.h>

#include <sstream>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace ros_interface {

namespace {

std::string scalarText(XmlRpc::XmlRpcValue& value) {
  std::ostringstream out;
  out.precision(17);
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: out << (static_cast<bool>(value) ? "true" : "false"); break;
    case XmlRpc::XmlRpcValue::TypeInt: out << static_cast<int>(value); break;
    case XmlRpc::XmlRpcValue::TypeDouble: out << static_cast<double>(value); break;
    case XmlRpc::XmlRpcValue::TypeString: out << static_cast<std::string>(value); break;
    case XmlRpc::XmlRpcValue::TypeArray: {
      out << "[";
      for (int i = 0; i < value.size(); ++i) out << (i ? ", " : "") << scalarText(value[i]);
      out << "]";
      break;
    }
    default: throw core::ConfigError("~overrides", value.toXml(), "scalars or lists of scalars");
  }
  return out.str();
}

// ~overrides/integrator/duration_s: 2.0  ->  integrator.duration_s=2.0
void flatten(XmlRpc::XmlRpcValue& value, const std::string& prefix, std::vector<core::ScenarioOverride>& out) {
  if (value.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    for (auto it = value.begin(); it != value.end(); ++it)
      flatten(it->second, prefix.empty() ? it->first : prefix + "." + it->first, out);
    return;
  }
  out.push_back({prefix, scalarText(value)});
}

}  // namespace

NodeParams readParameters(const ros::NodeHandle& nh) {
  NodeParams p;
  if (!nh.getParam("scenario", p.scenario_path) || p.scenario_path.empty())
    throw core::ConfigError(nh.resolveName("scenario"), "unset", "the path of a scenario YAML file");
  XmlRpc::XmlRpcValue overrides;
  if (nh.getParam("overrides", overrides)) {
    if (overrides.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      throw core::ConfigError(nh.resolveName("overrides"), overrides.toXml(), "a map of scenario keys");
    flatten(overrides, "", p.overrides);
  }
  std::vector<std::string> sets;
  if (nh.getParam("set", sets)) {
    for (const auto& s : sets) p.overrides.push_back(core::parseOverride(s));
  }
  nh.param("real_time_factor", p.real_time_factor, p.real_time_factor);
  nh.param("marker_rate_hz", p.marker_rate_hz, p.marker_rate_hz);
  nh.param("state_rate_hz", p.state_rate_hz, p.state_rate_hz);
  nh.param("clock_period_s", p.clock_period_s, p.clock_period_s);
  nh.param("world_frame", p.world_frame, p.world_frame);
  nh.param("base_frame", p.base_frame, p.base_frame);
  nh.param("autostart", p.autostart, p.autostart);
  nh.param("publish_clock", p.publish_clock, p.publish_clock);
  nh.param("stop_at_end", p.stop_at_end, p.stop_at_end);
  nh.param("threads", p.threads, p.threads);
  std::string color = "member";
  nh.param("color_by", color, color);
  if (color == "member") p.color_by = ColorBy::Member;
  else if (color == "pressure") p.color_by = ColorBy::Pressure;
  else if (color == "strain") p.color_by = ColorBy::Strain;
  else throw core::ConfigError(nh.resolveName("color_by"), color, "member, pressure or strain");
  if (!(p.marker_rate_hz > 0.0 && p.marker_rate_hz <= 1000.0))
    throw core::ConfigError(nh.resolveName("marker_rate_hz"), core::toText(p.marker_rate_hz), "a rate in (0, 1000] Hz");
  if (!(p.state_rate_hz > 0.0 && p.state_rate_hz <= 1000.0))
    throw core::ConfigError(nh.resolveName("state_rate_hz"), core::toText(p.state_rate_hz), "a rate in (0, 1000] Hz");
  if (!(p.clock_period_s > 0.0))
    throw core::ConfigError(nh.resolveName("clock_period_s"), core::toText(p.clock_period_s), "a positive period [s]");
  if (p.base_frame.empty() || p.world_frame.empty() || p.base_frame == p.world_frame)
    throw core::ConfigError(nh.resolveName("base_frame"), p.base_frame, "a non-empty frame other than world_frame");
  return p;
}

const char* toString(ColorBy color_by) {
  switch (color_by) {
    case ColorBy::Member: return "member";
    case ColorBy::Pressure: return "pressure";
    case ColorBy::Strain: return "strain";
  }
  return "?";
}

}  // namespace ros_interface
}  // namespace inflatable_deployment
