#include "inflatable_deployment/core/scenario_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

// Reads one YAML map, remembers which keys were used and rejects the others (typos).
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (!node_.IsDefined() || node_.IsNull()) {
      node_ = YAML::Node(YAML::NodeType::Map);
    } else if (!node_.IsMap()) {
      throw ConfigError(path_.empty() ? "<root>" : path_, describe(node_), "a map of key: value");
    }
  }

  std::string key(const std::string& name) const { return path_.empty() ? name : path_ + "." + name; }

  bool has(const std::string& name) const { return node_[name].IsDefined() && !node_[name].IsNull(); }

  YAML::Node child(const std::string& name) {
    used_.insert(name);
    return node_[name];
  }

  template <typename T>
  void get(const std::string& name, T& out) {
    used_.insert(name);
    const YAML::Node value = node_[name];
    if (!value.IsDefined() || value.IsNull()) return;
    convert(value, key(name), out);
  }

  template <typename T>
  void require(const std::string& name, T& out) {
    if (!has(name)) throw ConfigError(key(name), "missing", "a value (required key)");
    get(name, out);
  }

  template <typename Enum>
  void getEnum(const std::string& name, Enum& out, const std::vector<std::pair<std::string, Enum>>& options) {
    std::string text;
    get(name, text);
    if (text.empty()) return;
    std::string expected = "one of";
    for (const auto& option : options) {
      if (option.first == text) {
        out = option.second;
        return;
      }
      expected += " " + option.first;
    }
    throw ConfigError(key(name), text, expected);
  }

  void finish() const {
    for (const auto& entry : node_) {
      const std::string name = entry.first.as<std::string>();
      if (!used_.count(name)) throw ConfigError(key(name), describe(entry.second), "a known key (unknown key, typo?)");
    }
  }

 private:
  static void convert(const YAML::Node& value, const std::string& key, double& out) {
    if (!value.IsScalar()) throw ConfigError(key, describe(value), "a number");
    try {
      out = value.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, describe(value), "a number");
    }
  }
  static void convert(const YAML::Node& value, const std::string& key, int& out) {
    double number = 0.0;
    convert(value, key, number);
    if (number != static_cast<double>(static_cast<int>(number))) throw ConfigError(key, describe(value), "an integer");
    out = static_cast<int>(number);
  }
  static void convert(const YAML::Node& value, const std::string& key, bool& out) {
    try {
      out = value.as<bool>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, describe(value), "true or false");
    }
  }
  static void convert(const YAML::Node& value, const std::string& key, std::string& out) {
    if (!value.IsScalar()) throw ConfigError(key, describe(value), "a string");
    out = value.Scalar();
  }
  static void convert(const YAML::Node& value, const std::string& key, std::array<double, 3>& out) {
    if (!value.IsSequence() || value.size() != 3) throw ConfigError(key, describe(value), "a list of 3 numbers");
    for (int i = 0; i < 3; ++i) convert(value[i], key + "[" + std::to_string(i) + "]", out[static_cast<size_t>(i)]);
  }
  static void convert(const YAML::Node& value, const std::string& key, std::vector<double>& out) {
    if (!value.IsSequence()) throw ConfigError(key, describe(value), "a list of numbers");
    out.clear();
    for (size_t i = 0; i < value.size(); ++i) {
      double number = 0.0;
      convert(value[i], key + "[" + std::to_string(i) + "]", number);
      out.push_back(number);
    }
  }
  static void convert(const YAML::Node& value, const std::string& key, std::vector<std::string>& out) {
    if (!value.IsSequence()) throw ConfigError(key, describe(value), "a list of strings");
    out.clear();
    for (size_t i = 0; i < value.size(); ++i) {
      std::string text;
      convert(value[i], key + "[" + std::to_string(i) + "]", text);
      out.push_back(text);
    }
  }

  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

// Iterates a YAML list, each item a map, with its indexed key.
template <typename Function>
void forEachItem(MapReader& parent, const std::string& name, Function function) {
  const YAML::Node list = parent.child(name);
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) throw ConfigError(parent.key(name), describe(list), "a list");
  for (size_t i = 0; i < list.size(); ++i) {
    MapReader item(list[i], parent.key(name) + "[" + std::to_string(i) + "]");
    function(item);
    item.finish();
  }
}

void readMaterial(MapReader& r, MembraneMaterial& m) {
  r.require("youngs_modulus_pa", m.youngs_modulus_pa);
  r.require("poisson_ratio", m.poisson_ratio);
  r.require("thickness_m", m.thickness_m);
  r.require("density_kg_m3", m.density_kg_m3);
}

void readFold(MapReader& r, FoldParams& f) {
  r.getEnum("pattern", f.pattern,
            {{"none", FoldPattern::None}, {"z_fold", FoldPattern::ZFold}, {"fold_in_half", FoldPattern::FoldInHalf},
             {"zigzag", FoldPattern::Zigzag}, {"lens_fold", FoldPattern::LensFold}, {"lens_pleat", FoldPattern::LensPleat}});
  r.get("segments", f.segments);
  r.get("included_angle_deg", f.included_angle_deg);
  r.get("zfold_tilt_deg", f.zfold_tilt_deg);
  r.get("flattened_arc_radius_m", f.flattened_arc_radius_m);
  r.get("crease_gap_ratio", f.crease_gap_ratio);
  r.get("sides", f.sides);
  r.get("folded_axis_radius_m", f.folded_axis_radius_m);
  r.get("fold_ratio", f.fold_ratio);
  r.get("canopy_offset_m", f.canopy_offset_m);
  r.get("max_height_m", f.max_height_m);
  r.get("layer_clearance_m", f.layer_clearance_m);
}

void readMember(MapReader& r, MemberParams& m) {
  r.require("name", m.name);
  r.getEnum("type", m.type, {{"tube", MemberType::Tube}, {"torus", MemberType::Torus}, {"lens", MemberType::Lens}});
  if (!r.has("type")) throw ConfigError(r.key("type"), "missing", "tube, torus or lens (required key)");
  r.require("material", m.material);
  r.get("length_m", m.length_m);
  r.get("section_radius_m", m.section_radius_m);
  r.get("axis_radius_m", m.axis_radius_m);
  r.get("aperture_m", m.aperture_m);
  r.get("focal_length_m", m.focal_length_m);
  r.get("rings", m.rings);
  r.get("nodes_per_ring", m.nodes_per_ring);
  r.get("refinement", m.refinement);
  r.get("base_position_m", m.base_position_m);
  r.get("axis", m.axis);
  r.get("fix_base", m.fix_base);
  MapReader fold(r.child("fold"), r.key("fold"));
  readFold(fold, m.fold);
  fold.finish();
}

Scenario convert(const YAML::Node& root) {
  Scenario s;
  MapReader r(root, "");
  r.require("name", s.name);
  r.get("description", s.description);
  r.getEnum("assembly", s.assembly,
            {{"standalone", AssemblyLayout::Standalone}, {"iae_antenna", AssemblyLayout::IaeAntenna}});

  // materials: a map name -> material
  const YAML::Node materials = r.child("materials");
  if (!materials.IsDefined() || materials.IsNull()) throw ConfigError("materials", "missing", "a map of membrane materials (required key)");
  if (!materials.IsMap()) throw ConfigError("materials", describe(materials), "a map of membrane materials");
  for (const auto& entry : materials) {
    MembraneMaterial m;
    m.name = entry.first.as<std::string>();
    MapReader mr(entry.second, "materials." + m.name);
    readMaterial(mr, m);
    mr.finish();
    s.materials[m.name] = m;
  }
  {
    MapReader c(r.child("cable_material"), "cable_material");
    c.get("youngs_modulus_pa", s.cable_material.youngs_modulus_pa);
    c.get("diameter_m", s.cable_material.diameter_m);
    c.get("density_kg_m3", s.cable_material.density_kg_m3);
    c.finish();
  }
  if (!r.has("members")) throw ConfigError("members", "missing", "a list of members (required key)");
  forEachItem(r, "members", [&](MapReader& item) {
    MemberParams m;
    readMember(item, m);
    s.members.push_back(m);
  });
  forEachItem(r, "rigid_bodies", [&](MapReader& item) {
    RigidBodyParams b;
    item.require("name", b.name);
    item.require("member", b.member);
    item.get("attach", b.attach);
    item.require("mass_kg", b.mass_kg);
    item.get("radius_m", b.radius_m);
    item.get("height_m", b.height_m);
    s.rigid_bodies.push_back(b);
  });
  {
    MapReader g(r.child("gas"), "gas");
    g.get("specific_gas_constant_j_kgk", s.gas.specific_gas_constant_j_kgk);
    g.get("heat_capacity_ratio", s.gas.heat_capacity_ratio);
    g.get("ambient_pressure_pa", s.gas.ambient_pressure_pa);
    g.get("initial_pressure_pa", s.gas.initial_pressure_pa);
    g.get("initial_temperature_k", s.gas.initial_temperature_k);
    g.get("minimum_volume_m3", s.gas.minimum_volume_m3);
    g.get("max_substep_s", s.gas.max_substep_s);
    g.get("implicit_above_substeps", s.gas.implicit_above_substeps);
    g.finish();
  }
  forEachItem(r, "passages", [&](MapReader& item) {
    PassageParams p;
    item.require("name", p.name);
    item.require("from", p.from);
    item.require("to", p.to);
    item.get("area_m2", p.area_m2);
    item.get("discharge_coefficient", p.discharge_coefficient);
    item.get("open_pressure_difference_pa", p.open_pressure_difference_pa);
    item.get("hinge", p.hinge);
    item.get("closed_deflection_deg", p.closed_deflection_deg);
    item.get("open_deflection_deg", p.open_deflection_deg);
    item.get("initially_open", p.initially_open);
    s.passages.push_back(p);
  });
  forEachItem(r, "valves", [&](MapReader& item) {
    ValveParams v;
    item.require("name", v.name);
    item.require("compartment", v.compartment);
    item.getEnum("mode", v.mode,
                 {{"supply", ValveMode::Supply}, {"mass_flow", ValveMode::MassFlow}, {"regulator", ValveMode::Regulator}});
    item.get("supply_pressure_pa", v.supply_pressure_pa);
    item.get("supply_temperature_k", v.supply_temperature_k);
    item.get("area_m2", v.area_m2);
    item.get("discharge_coefficient", v.discharge_coefficient);
    item.get("mass_flow_kg_s", v.mass_flow_kg_s);
    item.get("target_pressure_pa", v.target_pressure_pa);
    item.get("initial_open_fraction", v.initial_open_fraction);
    item.get("max_mass_flow_kg_s", v.max_mass_flow_kg_s);
    s.valves.push_back(v);
  });
  forEachItem(r, "valve_schedule", [&](MapReader& item) {
    ValveCommandParams c;
    item.require("time_s", c.time_s);
    item.require("valve", c.valve);
    item.getEnum("action", c.action,
                 {{"open", ValveAction::Open}, {"close", ValveAction::Close}, {"set_fraction", ValveAction::SetFraction},
                  {"set_mass_flow", ValveAction::SetMassFlow}, {"set_target_pressure", ValveAction::SetTargetPressure}});
    item.get("value", c.value);
    s.valve_schedule.push_back(c);
  });
  {
    MapReader m(r.child("membrane"), "membrane");
    m.get("wrinkling", s.membrane.wrinkling);
    m.get("slack_residual_factor", s.membrane.slack_residual_factor);
    m.finish();
  }
  {
    MapReader h(r.child("hinges"), "hinges");
    h.get("enabled", s.hinges.enabled);
    h.get("exponent_coefficient", s.hinges.exponent_coefficient);
    h.get("torque_distribution", s.hinges.torque_distribution);
    h.finish();
  }
  {
    MapReader d(r.child("damping"), "damping");
    d.get("mass_proportional_ratio", s.damping.mass_proportional_ratio);
    d.get("reference_frequency_hz", s.damping.reference_frequency_hz);
    d.get("stiffness_proportional_ratio", s.damping.stiffness_proportional_ratio);
    d.finish();
  }
  {
    MapReader c(r.child("contact"), "contact");
    c.get("enabled", s.contact.enabled);
    c.get("thickness_m", s.contact.thickness_m);
    c.get("stiffness_n_m", s.contact.stiffness_n_m);
    c.get("damping_ratio", s.contact.damping_ratio);
    c.get("edge_edge", s.contact.edge_edge);
    c.get("collision_filter", s.contact.collision_filter);
    c.get("impact_zones", s.contact.impact_zones);
    c.get("memory_budget_mb", s.contact.memory_budget_mb);
    c.finish();
  }
  {
    MapReader j(r.child("joints"), "joints");
    j.get("closing_time_s", s.joints.closing_time_s);
    j.get("cables_take_up_slack", s.joints.cables_take_up_slack);
    j.get("cables_reel_in_at_s", s.joints.cables_reel_in_at_s);
    j.get("cables_reel_tension_n", s.joints.cables_reel_tension_n);
    j.get("cables_reel_tension_until_s", s.joints.cables_reel_tension_until_s);
    j.get("cables_reel_tension_lift_length_m", s.joints.cables_reel_tension_lift_length_m);
    j.get("lens_restraint_release_s", s.joints.lens_restraint_release_s);
    j.finish();
  }
  {
    MapReader g(r.child("gravity"), "gravity");
    g.get("enabled", s.gravity.enabled);
    g.get("acceleration_m_s2", s.gravity.acceleration_m_s2);
    g.finish();
  }
  {
    MapReader i(r.child("integrator"), "integrator");
    i.get("time_step_s", s.integrator.time_step_s);
    i.get("safety_factor", s.integrator.safety_factor);
    i.get("substep_if_unstable", s.integrator.substep_if_unstable);
    i.get("duration_s", s.integrator.duration_s);
    i.get("threads", s.integrator.threads);
    i.get("energy_blowup_factor", s.integrator.energy_blowup_factor);
    i.get("max_node_speed_m_s", s.integrator.max_node_speed_m_s);
    i.get("max_extent_m", s.integrator.max_extent_m);
    i.get("relaxation_steps", s.integrator.relaxation_steps);
    i.get("relaxation_tolerance", s.integrator.relaxation_tolerance);
    i.get("relaxation_scope", s.integrator.relaxation_scope);
    i.get("scheme", s.integrator.scheme);
    i.get("implicit_time_step_s", s.integrator.implicit_time_step_s);
    i.get("implicit_below_kinetic_ratio", s.integrator.implicit_below_kinetic_ratio);
    i.get("implicit_dwell_steps", s.integrator.implicit_dwell_steps);
    i.get("implicit_after_s", s.integrator.implicit_after_s);
    i.get("implicit_newton_iterations", s.integrator.implicit_newton_iterations);
    i.get("implicit_tolerance", s.integrator.implicit_tolerance);
    i.get("implicit_jacobian_reuse", s.integrator.implicit_jacobian_reuse);
    i.get("stable_step", s.integrator.stable_step);
    i.finish();
  }
  {
    MapReader o(r.child("output"), "output");
    o.get("frame_interval_s", s.output.frame_interval_s);
    o.get("history_interval_s", s.output.history_interval_s);
    o.get("tracked_nodes", s.output.tracked_nodes);
    o.get("dxf_times_s", s.output.dxf_times_s);
    o.finish();
  }
  r.finish();
  return s;
}

// Splits "a.b[2].c" into {"a", "b", "2", "c"}.
std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string current;
  for (char ch : key) {
    if (ch == '.' || ch == '[' || ch == ']') {
      if (!current.empty()) parts.push_back(current);
      current.clear();
    } else {
      current += ch;
    }
  }
  if (!current.empty()) parts.push_back(current);
  return parts;
}

bool isIndex(const std::string& text) {
  return !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
}

Scenario loadFromNode(const YAML::Node& root, const std::vector<ScenarioOverride>& overrides) {
  YAML::Node tree = YAML::Clone(root);
  for (const auto& o : overrides) applyOverride(tree, o);
  Scenario scenario = convert(tree);
  scenario.validate();
  return scenario;
}

}  // namespace

ScenarioOverride parseOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set", text, "key=value (e.g. integrator.duration_s=0.2)");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void applyOverride(YAML::Node& root, const ScenarioOverride& o) {
  const std::vector<std::string> parts = splitKey(o.key);
  if (parts.empty()) throw ConfigError(o.key, o.value, "a dotted scenario key");
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception&) {
    throw ConfigError(o.key, o.value, "a YAML scalar or flow list");
  }
  // Walk down with fresh handles (yaml-cpp nodes are references; reassigning would alias).
  std::vector<YAML::Node> chain{root};
  std::string walked;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& part = parts[i];
    walked += (walked.empty() ? "" : ".") + part;
    YAML::Node current = chain.back();
    if (current.IsSequence()) {
      if (isIndex(part)) {
        const size_t index = std::stoul(part);
        if (index >= current.size()) throw ConfigError(o.key, o.value, "an existing list index at '" + walked + "'");
        chain.push_back(current[index]);
      } else {
        bool found = false;
        for (size_t k = 0; k < current.size() && !found; ++k) {
          if (current[k].IsMap() && current[k]["name"].IsDefined() && current[k]["name"].Scalar() == part) {
            chain.push_back(current[k]);
            found = true;
          }
        }
        if (!found) throw ConfigError(o.key, o.value, "a list item named '" + part + "' at '" + walked + "'");
      }
    } else if (current.IsMap()) {
      if (!current[part].IsDefined()) current[part] = YAML::Node(YAML::NodeType::Map);
      chain.push_back(current[part]);
    } else {
      throw ConfigError(o.key, o.value, "a map or list at '" + walked + "'");
    }
  }
  YAML::Node parent = chain.back();
  if (!parent.IsMap() && !parent.IsNull()) throw ConfigError(o.key, o.value, "a key inside a map");
  parent[parts.back()] = value;
}

Scenario loadScenarioText(const std::string& yaml_text, const std::vector<ScenarioOverride>& overrides,
                          const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, e.mark.line >= 0 ? "line " + std::to_string(e.mark.line + 1) : "?",
                      "valid YAML (" + e.msg + ")");
  }
  if (!root.IsMap()) throw ConfigError(source, root.IsScalar() ? root.Scalar() : "not a map", "a YAML map of scenario keys");
  return loadFromNode(root, overrides);
}

Scenario loadScenarioFile(const std::string& path, const std::vector<ScenarioOverride>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError("scenario", path, "a readable scenario file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return loadScenarioText(buffer.str(), overrides, path);
}

}  // namespace core
}  // namespace inflatable_deployment
