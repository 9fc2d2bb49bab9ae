#include "inflatable_deployment/ros/conversions.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace inflatable_deployment {
namespace ros_interface {

namespace {

using core::Vec3;

std_msgs::ColorRGBA rgba(float r, float g, float b, float a = 1.0f) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

// A small qualitative palette, one colour per member.
std_msgs::ColorRGBA memberColor(int member) {
  static const float palette[][3] = {{0.90f, 0.62f, 0.10f}, {0.20f, 0.55f, 0.85f}, {0.35f, 0.75f, 0.35f},
                                     {0.85f, 0.30f, 0.30f}, {0.60f, 0.45f, 0.80f}, {0.55f, 0.55f, 0.55f}};
  const auto& c = palette[member % 6];
  return rgba(c[0], c[1], c[2], 0.9f);
}

// Blue -> cyan -> green -> yellow -> red for s in [0, 1].
std_msgs::ColorRGBA heat(double s) {
  s = std::min(1.0, std::max(0.0, s));
  const double r = std::min(1.0, std::max(0.0, 1.5 - std::abs(4.0 * s - 3.0)));
  const double g = std::min(1.0, std::max(0.0, 1.5 - std::abs(4.0 * s - 2.0)));
  const double b = std::min(1.0, std::max(0.0, 1.5 - std::abs(4.0 * s - 1.0)));
  return rgba(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b), 0.9f);
}

geometry_msgs::Point point(const Vec3& v) {
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

void identity(visualization_msgs::Marker& m) {
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
}

// Builds a right-handed frame with z along `axis` and x as close as possible to `hint`.
Eigen::Quaterniond frameFrom(const Vec3& axis, const Vec3& hint) {
  Vec3 z = axis.norm() > 1e-12 ? axis.normalized() : Vec3::UnitZ();
  Vec3 x = hint - hint.dot(z) * z;
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Vec3 y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Eigen::Quaterniond(r).normalized();
}

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child, const ros::Time& stamp,
                                          const Vec3& origin, const Eigen::Quaterniond& q) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.header.stamp = stamp;
  t.child_frame_id = child;
  t.transform.translation.x = origin.x();
  t.transform.translation.y = origin.y();
  t.transform.translation.z = origin.z();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

/// An empty LINE_LIST marker (action ADD, id 0) of line width `width_m` [m].
visualization_msgs::Marker lineList(const std::string& ns, double width_m, const std_msgs::ColorRGBA& color,
                                    const std::string& frame_id, const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = 0;
  m.type = visualization_msgs::Marker::LINE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = width_m;
  m.color = color;
  return m;
}

}  // namespace

std::string frameName(const std::string& name) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return out;
}

visualization_msgs::MarkerArray toMarkerArray(const core::Model& model, const core::State& state,
                                              const MarkerOptions& options, const ros::Time& stamp) {
  const core::Assembly& a = model.assembly;
  const core::Positions& x = state.node_position;
  double pressure_scale = options.pressure_scale_pa;
  if (pressure_scale <= 0.0) {
    for (const auto& v : model.scenario.valves)
      pressure_scale = std::max(pressure_scale, v.target_pressure_pa - model.scenario.gas.ambient_pressure_pa);
    if (pressure_scale <= 0.0) pressure_scale = 1e4;
  }
  visualization_msgs::MarkerArray array;
  for (size_t m = 0; m < a.members.size(); ++m) {
    const core::MemberMesh& member = a.members[m];
    visualization_msgs::Marker marker;
    marker.header.frame_id = options.frame_id;
    marker.header.stamp = stamp;
    marker.ns = "membrane";
    marker.id = static_cast<int>(m);
    marker.type = visualization_msgs::Marker::TRIANGLE_LIST;
    marker.action = visualization_msgs::Marker::ADD;
    identity(marker);
    marker.color = memberColor(static_cast<int>(m));
    marker.points.reserve(static_cast<size_t>(member.num_triangles) * 3);
    marker.colors.reserve(static_cast<size_t>(member.num_triangles) * 3);
    for (int t = member.first_triangle; t < member.first_triangle + member.num_triangles; ++t) {
      std_msgs::ColorRGBA color = marker.color;
      if (options.color_by == ColorBy::Pressure) {
        const int c = a.triangle_compartment(t);
        const double gauge = (c >= 0 && c < static_cast<int>(state.compartment_pressure.size()))
                                 ? state.compartment_pressure[static_cast<size_t>(c)] - model.scenario.gas.ambient_pressure_pa
                                 : 0.0;
        color = heat(gauge / pressure_scale);
      } else if (options.color_by == ColorBy::Strain) {
        color = heat(core::maxEdgeGreenStrain(a, x, t) / options.strain_scale);
      }
      for (int k = 0; k < 3; ++k) {
        marker.points.push_back(point(x.col(a.triangles(k, t))));
        marker.colors.push_back(color);
      }
    }
    array.markers.push_back(std::move(marker));
  }
  if (!a.cables.empty()) {
    visualization_msgs::Marker cables = lineList("cables", 0.01, rgba(0.95f, 0.95f, 0.95f, 1.0f), options.frame_id, stamp);
    for (const auto& c : a.cables) {
      cables.points.push_back(point(x.col(c.node_a)));
      cables.points.push_back(point(x.col(c.node_b)));
    }
    array.markers.push_back(std::move(cables));
  }
  if (!a.restraints.empty()) {  // the lens restraint cords, deleted once cut
    visualization_msgs::Marker cords = lineList("restraints", 0.005, rgba(1.0f, 0.85f, 0.2f, 1.0f), options.frame_id, stamp);
    if (state.time_s < model.restraints.release_at_s) {
      for (const auto& c : a.restraints) {
        cords.points.push_back(point(x.col(c.node_a)));
        cords.points.push_back(point(x.col(c.node_b)));
      }
    } else {
      cords.action = visualization_msgs::Marker::DELETE;
    }
    array.markers.push_back(std::move(cords));
  }
  return array;
}

CompartmentStateArray toCompartmentStates(const core::Model& model, const core::State& state,
                                          const std::string& frame_id, const ros::Time& stamp) {
  CompartmentStateArray out;
  out.header.frame_id = frame_id;
  out.header.stamp = stamp;
  const auto& comps = model.assembly.compartments;
  auto at = [](const std::vector<double>& v, size_t i) { return i < v.size() ? v[i] : 0.0; };
  for (size_t i = 0; i < comps.size(); ++i) {
    CompartmentState c;
    c.name = comps[i].name;
    c.pressure = at(state.compartment_pressure, i);
    c.gauge_pressure = c.pressure - model.scenario.gas.ambient_pressure_pa;
    c.temperature = at(state.compartment_temperature, i);
    c.gas_mass = at(state.compartment_gas_mass, i);
    c.volume = at(state.compartment_volume, i);
    c.mass_flow_in = at(state.compartment_mass_flow_in, i);
    c.mass_flow_out = at(state.compartment_mass_flow_out, i);
    out.compartments.push_back(c);
  }
  return out;
}

std::vector<ValveState> toValveStates(const core::Model& model, const core::State& state, const ros::Time& stamp) {
  std::vector<ValveState> out;
  auto at = [](const auto& v, size_t i, double fallback) { return i < v.size() ? static_cast<double>(v[i]) : fallback; };
  for (size_t i = 0; i < model.scenario.valves.size(); ++i) {
    const core::ValveParams& p = model.scenario.valves[i];
    ValveState v;
    v.name = p.name;
    v.compartment = p.compartment;
    const int mode = static_cast<int>(at(state.valve_mode, i, static_cast<double>(static_cast<int>(p.mode))));
    v.mode = core::toString(static_cast<core::ValveMode>(mode));
    v.open_fraction = at(state.valve_open_fraction, i, p.initial_open_fraction);
    v.mass_flow_setpoint = at(state.valve_mass_flow_setpoint, i, p.mass_flow_kg_s);
    v.target_pressure = at(state.valve_target_pressure, i, p.target_pressure_pa);
    v.mass_flow = at(state.valve_mass_flow, i, 0.0);
    v.header.stamp = stamp;
    v.max_mass_flow = p.massFlowLimit(model.scenario.gas);
    v.last_command_applied_at = at(state.valve_command_applied_s, i, -1.0);
    const double command_stamp = at(state.valve_command_stamp_s, i, 0.0);
    if (command_stamp > 0.0 && std::isfinite(command_stamp)) v.last_command_stamp = ros::Time(command_stamp);
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> jointFrameNames(const core::Model& model) {
  std::vector<std::string> names;
  for (const auto& h : model.assembly.hinges) names.push_back(frameName(h.name));
  for (const auto& j : model.assembly.joints) names.push_back(frameName(j.name));
  return names;
}

std::vector<geometry_msgs::TransformStamped> toJointTransforms(const core::Model& model, const core::State& state,
                                                               const std::string& base_frame, const ros::Time& stamp) {
  const core::Positions& x = state.node_position;
  std::vector<geometry_msgs::TransformStamped> out;
  for (const auto& h : model.assembly.hinges) {
    const Vec3 c = core::ringCentroid(x, h.ring);
    const Vec3 da = core::ringCentroid(x, h.ring_a) - c;   // along segment a, away from the crease
    const Vec3 db = core::ringCentroid(x, h.ring_b) - c;   // along segment b
    const Vec3 fold_line = da.cross(db);          // the fold axis (zero when straight)
    Vec3 hint = fold_line;
    if (hint.norm() < 1e-9 * (da.norm() * db.norm() + 1e-30) && !h.ring.empty()) hint = x.col(h.ring.front()) - c;
    out.push_back(transform(base_frame, frameName(h.name), stamp, c, frameFrom(-da, hint)));
  }
  for (const auto& j : model.assembly.joints) {
    const Vec3 c = core::ringCentroid(x, j.ring);
    const Vec3 axis = c - core::ringCentroid(x, j.axis_ring);
    const Vec3 hint = j.ring.empty() ? Vec3::UnitX() : Vec3(x.col(j.ring.front()) - c);
    out.push_back(transform(base_frame, frameName(j.name), stamp, c, frameFrom(axis, hint)));
  }
  return out;
}

bool toValveRequest(const std::string& valve, int kind, double value, core::ValveRequest* request, std::string* error) {
  if (kind < 0 || kind > 2) {
    *error = "kind: got " + std::to_string(kind) + ", expected 0 (OPEN_FRACTION), 1 (MASS_FLOW) or 2 (TARGET_PRESSURE)";
    return false;
  }
  request->valve = valve;
  request->kind = static_cast<core::ValveRequest::Kind>(kind);
  request->value = value;
  return true;
}

}  // namespace ros_interface
}  // namespace inflatable_deployment
