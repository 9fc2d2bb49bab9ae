#include "inflatable_deployment/ros/node_params.hpp"

#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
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

const char* typeName(XmlRpc::XmlRpcValue::Type type) {
  switch (type) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a bool";
    case XmlRpc::XmlRpcValue::TypeInt: return "an int";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a double";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a map";
    default: return "another type";
  }
}

// The parameter server's value as text for an error line ("'abc' (a string)").
std::string shown(XmlRpc::XmlRpcValue& value) {
  std::string text;
  try {
    text = scalarText(value);
  } catch (const core::ConfigError&) {
    text = value.toXml();
  }
  return "'" + text + "' (" + typeName(value.getType()) + ")";
}

// Typed reads: an absent parameter keeps the default; a present one of the wrong type throws
// ConfigError naming it. A number accepts an int (roslaunch writes "1" as an int).
void readDouble(const ros::NodeHandle& nh, const std::string& name, double& out, const std::string& unit) {
  XmlRpc::XmlRpcValue value;
  if (!nh.getParam(name, value)) return;
  if (value.getType() == XmlRpc::XmlRpcValue::TypeDouble) out = static_cast<double>(value);
  else if (value.getType() == XmlRpc::XmlRpcValue::TypeInt) out = static_cast<int>(value);
  else throw core::ConfigError(nh.resolveName(name), shown(value), "a number " + unit);
}
void readInt(const ros::NodeHandle& nh, const std::string& name, int& out, const std::string& what) {
  XmlRpc::XmlRpcValue value;
  if (!nh.getParam(name, value)) return;
  if (value.getType() != XmlRpc::XmlRpcValue::TypeInt) throw core::ConfigError(nh.resolveName(name), shown(value), "an integer " + what);
  out = static_cast<int>(value);
}
void readBool(const ros::NodeHandle& nh, const std::string& name, bool& out) {
  XmlRpc::XmlRpcValue value;
  if (!nh.getParam(name, value)) return;
  if (value.getType() != XmlRpc::XmlRpcValue::TypeBoolean) throw core::ConfigError(nh.resolveName(name), shown(value), "true or false");
  out = static_cast<bool>(value);
}
void readString(const ros::NodeHandle& nh, const std::string& name, std::string& out) {
  XmlRpc::XmlRpcValue value;
  if (!nh.getParam(name, value)) return;
  if (value.getType() != XmlRpc::XmlRpcValue::TypeString) throw core::ConfigError(nh.resolveName(name), shown(value), "a string");
  out = static_cast<std::string>(value);
}

}  // namespace

NodeParams readParameters(const ros::NodeHandle& nh) {
  NodeParams p;
  readString(nh, "scenario", p.scenario_path);
  if (p.scenario_path.empty())
    throw core::ConfigError(nh.resolveName("scenario"), "unset", "the path of a scenario YAML file");
  XmlRpc::XmlRpcValue overrides;
  if (nh.getParam("overrides", overrides)) {
    if (overrides.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      throw core::ConfigError(nh.resolveName("overrides"), shown(overrides), "a map of scenario keys");
    flatten(overrides, "", p.overrides);
  }
  XmlRpc::XmlRpcValue sets;
  if (nh.getParam("set", sets)) {
    if (sets.getType() != XmlRpc::XmlRpcValue::TypeArray)
      throw core::ConfigError(nh.resolveName("set"), shown(sets), "a list of 'key=value' strings, e.g. ['integrator.duration_s=0.1']");
    for (int i = 0; i < sets.size(); ++i) {
      if (sets[i].getType() != XmlRpc::XmlRpcValue::TypeString)
        throw core::ConfigError(nh.resolveName("set") + "[" + std::to_string(i) + "]", shown(sets[i]), "a 'key=value' string");
      p.overrides.push_back(core::parseOverride(static_cast<std::string>(sets[i])));
    }
  }
  readDouble(nh, "real_time_factor", p.real_time_factor, "[-] (<= 0: as fast as possible)");
  readDouble(nh, "marker_rate_hz", p.marker_rate_hz, "[Hz]");
  readDouble(nh, "state_rate_hz", p.state_rate_hz, "[Hz]");
  readDouble(nh, "clock_period_s", p.clock_period_s, "[s]");
  readString(nh, "world_frame", p.world_frame);
  readString(nh, "base_frame", p.base_frame);
  readBool(nh, "autostart", p.autostart);
  readBool(nh, "publish_clock", p.publish_clock);
  readBool(nh, "stop_at_end", p.stop_at_end);
  readInt(nh, "threads", p.threads, "(-1: the scenario's integrator.threads; 0 automatic; N threads)");
  std::string color = "member";
  readString(nh, "color_by", color);
  if (color == "member") p.color_by = ColorBy::Member;
  else if (color == "pressure") p.color_by = ColorBy::Pressure;
  else if (color == "strain") p.color_by = ColorBy::Strain;
  else throw core::ConfigError(nh.resolveName("color_by"), color, "member, pressure or strain");
  if (!std::isfinite(p.real_time_factor))
    throw core::ConfigError(nh.resolveName("real_time_factor"), core::toText(p.real_time_factor), "a finite number [-]");
  if (!(p.marker_rate_hz > 0.0 && p.marker_rate_hz <= 1000.0))
    throw core::ConfigError(nh.resolveName("marker_rate_hz"), core::toText(p.marker_rate_hz), "a rate in (0, 1000] Hz");
  if (!(p.state_rate_hz > 0.0 && p.state_rate_hz <= 1000.0))
    throw core::ConfigError(nh.resolveName("state_rate_hz"), core::toText(p.state_rate_hz), "a rate in (0, 1000] Hz");
  if (!(p.clock_period_s > 0.0) || !std::isfinite(p.clock_period_s))
    throw core::ConfigError(nh.resolveName("clock_period_s"), core::toText(p.clock_period_s), "a positive period [s]");
  if (p.threads < -1 || p.threads > 256)
    throw core::ConfigError(nh.resolveName("threads"), core::toText(p.threads), "an integer in [-1, 256]");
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
