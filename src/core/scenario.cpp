#include "inflatable_deployment/core/scenario.hpp"

#include <cmath>
#include <set>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/gas/orifice.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

void requirePositive(const std::string& key, double value, const std::string& unit) {
  if (!(value > 0.0) || !std::isfinite(value)) throw ConfigError(key, toText(value), "a positive number " + unit);
}
void requireNonNegative(const std::string& key, double value, const std::string& unit) {
  if (!(value >= 0.0) || !std::isfinite(value)) throw ConfigError(key, toText(value), "a number >= 0 " + unit);
}
void requireRange(const std::string& key, double value, double lo, double hi, const std::string& what) {
  if (!(value >= lo && value <= hi)) throw ConfigError(key, toText(value), what);
}
void requireName(const std::string& key, const std::string& name) {
  if (name.empty()) throw ConfigError(key, name, "a non-empty name");
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'))
      throw ConfigError(key, name, "a snake_case name ([a-z0-9_])");
  }
}

// Compartment and hinge names implied by a member (naming rules of assembly.hpp).
void memberNames(const MemberParams& m, std::set<std::string>& compartments, std::set<std::string>& hinges) {
  int count = 1;
  if (m.type == MemberType::Tube) count = m.fold.pattern == FoldPattern::FoldInHalf ? 2 : std::max(1, m.fold.segments);
  if (m.type == MemberType::Torus) count = m.fold.pattern == FoldPattern::None ? 1 : m.fold.sides;
  if (m.type == MemberType::Lens) {
    compartments.insert(m.name);
    return;
  }
  for (int i = 0; i < count; ++i) compartments.insert(m.name + "_" + std::to_string(i));
  const int num_hinges = m.type == MemberType::Tube ? count - 1 : (count > 1 ? count : 0);
  for (int i = 0; i < num_hinges; ++i) hinges.insert(m.name + "_hinge_" + std::to_string(i));
}

std::string join(const std::set<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "(none)" : out;
}

}  // namespace

void MembraneMaterial::validate(const std::string& key) const {
  requirePositive(key + ".youngs_modulus_pa", youngs_modulus_pa, "[Pa]");
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
    throw ConfigError(key + ".poisson_ratio", toText(poisson_ratio), "a number in (-1, 0.5)");
  requirePositive(key + ".thickness_m", thickness_m, "[m]");
  requirePositive(key + ".density_kg_m3", density_kg_m3, "[kg/m^3]");
}

void CableMaterial::validate(const std::string& key) const {
  requirePositive(key + ".youngs_modulus_pa", youngs_modulus_pa, "[Pa]");
  requirePositive(key + ".diameter_m", diameter_m, "[m]");
  requirePositive(key + ".density_kg_m3", density_kg_m3, "[kg/m^3]");
}

void FoldParams::validate(const std::string& key, MemberType type) const {
  const std::string pattern_key = key + ".pattern";
  switch (type) {
    case MemberType::Tube:
      if (pattern != FoldPattern::None && pattern != FoldPattern::ZFold && pattern != FoldPattern::FoldInHalf)
        throw ConfigError(pattern_key, toString(pattern), "none, z_fold or fold_in_half for a tube");
      if (pattern == FoldPattern::ZFold && segments < 2)
        throw ConfigError(key + ".segments", toText(segments), "an integer >= 2 for a z_fold");
      if (pattern == FoldPattern::FoldInHalf)
        requireRange(key + ".included_angle_deg", included_angle_deg, 0.0, 180.0, "an angle in [0, 180] deg");
      requireRange(key + ".zfold_tilt_deg", zfold_tilt_deg, 0.0, 89.0, "an angle in [0, 89] deg");
      break;
    case MemberType::Torus:
      if (pattern != FoldPattern::None && pattern != FoldPattern::Zigzag)
        throw ConfigError(pattern_key, toString(pattern), "none or zigzag for a torus");
      if (pattern == FoldPattern::Zigzag) {
        if (sides < 4 || sides % 2 != 0) throw ConfigError(key + ".sides", toText(sides), "an even integer >= 4");
        requirePositive(key + ".folded_axis_radius_m", folded_axis_radius_m, "[m]");
      }
      break;
    case MemberType::Lens:
      if (pattern != FoldPattern::None && pattern != FoldPattern::LensFold && pattern != FoldPattern::LensPleat)
        throw ConfigError(pattern_key, toString(pattern), "none, lens_fold or lens_pleat for a lens");
      if (pattern == FoldPattern::LensFold || pattern == FoldPattern::LensPleat) {
        if (!(fold_ratio > 0.0 && fold_ratio <= 1.0))
          throw ConfigError(key + ".fold_ratio", toText(fold_ratio), "a ratio in (0, 1]");
        if (sides < 4 || sides % 2 != 0) throw ConfigError(key + ".sides", toText(sides), "an even integer >= 4");
        requirePositive(key + ".canopy_offset_m", canopy_offset_m, "[m]");
        requireNonNegative(key + ".max_height_m", max_height_m, "[m]");
      }
      if (pattern == FoldPattern::LensPleat) requirePositive(key + ".layer_clearance_m", layer_clearance_m, "[m]");
      break;
  }
  requireNonNegative(key + ".flattened_arc_radius_m", flattened_arc_radius_m, "[m]");
  requireNonNegative(key + ".crease_gap_ratio", crease_gap_ratio, "[-]");
}

void MemberParams::validate(const std::string& key) const {
  requireName(key + ".name", name);
  if (rings < 2) throw ConfigError(key + ".rings", toText(rings), "an integer >= 2");
  if (nodes_per_ring < 3) throw ConfigError(key + ".nodes_per_ring", toText(nodes_per_ring), "an integer >= 3");
  if (refinement < 1 || refinement > 64) throw ConfigError(key + ".refinement", toText(refinement), "an integer in [1, 64]");
  switch (type) {
    case MemberType::Tube:
      requirePositive(key + ".length_m", length_m, "[m]");
      requirePositive(key + ".section_radius_m", section_radius_m, "[m]");
      break;
    case MemberType::Torus:
      requirePositive(key + ".axis_radius_m", axis_radius_m, "[m]");
      requirePositive(key + ".section_radius_m", section_radius_m, "[m]");
      if (section_radius_m >= axis_radius_m)
        throw ConfigError(key + ".section_radius_m", toText(section_radius_m), "less than axis_radius_m");
      if (fold.pattern == FoldPattern::Zigzag && fold.folded_axis_radius_m >= axis_radius_m)
        throw ConfigError(key + ".fold.folded_axis_radius_m", toText(fold.folded_axis_radius_m), "less than axis_radius_m");
      break;
    case MemberType::Lens:
      requirePositive(key + ".aperture_m", aperture_m, "[m]");
      requirePositive(key + ".focal_length_m", focal_length_m, "[m]");
      break;
  }
  const double axis_norm = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  if (!(axis_norm > 0.0)) throw ConfigError(key + ".axis", "[0, 0, 0]", "a non-zero direction");
  fold.validate(key + ".fold", type);
}

void RigidBodyParams::validate(const std::string& key) const {
  requireName(key + ".name", name);
  if (attach != "tip_ring" && attach != "base_ring") throw ConfigError(key + ".attach", attach, "tip_ring or base_ring");
  requirePositive(key + ".mass_kg", mass_kg, "[kg]");
  requireNonNegative(key + ".radius_m", radius_m, "[m]");
  requireNonNegative(key + ".height_m", height_m, "[m]");
}

void GasParams::validate(const std::string& key) const {
  requirePositive(key + ".specific_gas_constant_j_kgk", specific_gas_constant_j_kgk, "[J/(kg K)]");
  if (!(heat_capacity_ratio > 1.0 && heat_capacity_ratio < 2.0))
    throw ConfigError(key + ".heat_capacity_ratio", toText(heat_capacity_ratio), "a ratio in (1, 2)");
  requireNonNegative(key + ".ambient_pressure_pa", ambient_pressure_pa, "[Pa]");
  requireNonNegative(key + ".initial_pressure_pa", initial_pressure_pa, "[Pa]");
  requirePositive(key + ".initial_temperature_k", initial_temperature_k, "[K]");
  requireNonNegative(key + ".minimum_volume_m3", minimum_volume_m3, "[m^3]");
  requireNonNegative(key + ".max_substep_s", max_substep_s, "[s]");
  if (implicit_above_substeps < 0) {
    throw ConfigError(key + ".implicit_above_substeps", toText(implicit_above_substeps), "a count >= 0 (0 = always RK4)");
  }
}

void PassageParams::validate(const std::string& key) const {
  requireName(key + ".name", name);
  requireNonNegative(key + ".area_m2", area_m2, "[m^2]");
  requireRange(key + ".discharge_coefficient", discharge_coefficient, 1e-6, 1.0, "a coefficient in (0, 1]");
  requireRange(key + ".closed_deflection_deg", closed_deflection_deg, 0.0, 180.0, "an angle in [0, 180] deg");
  requireRange(key + ".open_deflection_deg", open_deflection_deg, 0.0, 180.0, "an angle in [0, 180] deg");
  if (!hinge.empty() && open_deflection_deg >= closed_deflection_deg)
    throw ConfigError(key + ".open_deflection_deg", toText(open_deflection_deg), "less than closed_deflection_deg");
  if (from == to) throw ConfigError(key + ".to", to, "a compartment other than 'from'");
}

void ValveParams::validate(const std::string& key) const {
  requireName(key + ".name", name);
  requireRange(key + ".initial_open_fraction", initial_open_fraction, 0.0, 1.0, "a fraction in [0, 1]");
  requireRange(key + ".discharge_coefficient", discharge_coefficient, 1e-6, 1.0, "a coefficient in (0, 1]");
  requirePositive(key + ".supply_temperature_k", supply_temperature_k, "[K]");
  requireNonNegative(key + ".mass_flow_kg_s", mass_flow_kg_s, "[kg/s]");
  requireNonNegative(key + ".target_pressure_pa", target_pressure_pa, "[Pa]");
  if (mode == ValveMode::Supply || mode == ValveMode::Regulator) {
    requirePositive(key + ".supply_pressure_pa", supply_pressure_pa, "[Pa] (supply and regulator modes)");
    requirePositive(key + ".area_m2", area_m2, "[m^2] (supply and regulator modes)");
  }
  if (mode == ValveMode::Regulator) {
    requirePositive(key + ".target_pressure_pa", target_pressure_pa, "[Pa] (regulator mode)");
    if (target_pressure_pa > supply_pressure_pa)
      throw ConfigError(key + ".target_pressure_pa", toText(target_pressure_pa), "at most supply_pressure_pa");
  }
  requireNonNegative(key + ".max_mass_flow_kg_s", max_mass_flow_kg_s, "[kg/s] (0 = automatic)");
  if (mode == ValveMode::MassFlow && max_mass_flow_kg_s > 0.0 && mass_flow_kg_s > max_mass_flow_kg_s)
    throw ConfigError(key + ".mass_flow_kg_s", toText(mass_flow_kg_s), "at most max_mass_flow_kg_s = " + toText(max_mass_flow_kg_s) + " kg/s");
}

double ValveParams::chokedSupplyFlow(const GasParams& gas) const {
  if (!(supply_pressure_pa > 0.0) || !(area_m2 > 0.0) || !(supply_temperature_k > 0.0)) return 0.0;
  return discharge_coefficient * area_m2 * supply_pressure_pa / std::sqrt(gas.specific_gas_constant_j_kgk * supply_temperature_k) *
         chokedFlowFunction(gas.heat_capacity_ratio);
}

double ValveParams::massFlowLimit(const GasParams& gas) const {
  if (max_mass_flow_kg_s > 0.0) return max_mass_flow_kg_s;
  const double choked = chokedSupplyFlow(gas);
  return choked > 0.0 ? choked : mass_flow_kg_s;
}

void ValveCommandParams::validate(const std::string& key) const {
  requireNonNegative(key + ".time_s", time_s, "[s]");
  switch (action) {
    case ValveAction::SetFraction:
      requireRange(key + ".value", value, 0.0, 1.0, "an open fraction in [0, 1]");
      break;
    case ValveAction::SetMassFlow:
      requireNonNegative(key + ".value", value, "[kg/s]");
      break;
    case ValveAction::SetTargetPressure:
      requirePositive(key + ".value", value, "[Pa]");
      break;
    default:
      break;
  }
}

void MembraneParams::validate(const std::string& key) const {
  requireRange(key + ".slack_residual_factor", slack_residual_factor, 0.0, 1.0, "a factor in [0, 1]");
}

void HingeParams::validate(const std::string& key) const {
  requirePositive(key + ".exponent_coefficient", exponent_coefficient, "[-]");
  if (torque_distribution != "segment_com" && torque_distribution != "hinge_ring")
    throw ConfigError(key + ".torque_distribution", torque_distribution, "segment_com or hinge_ring");
}

void DampingParams::validate(const std::string& key) const {
  requireNonNegative(key + ".mass_proportional_ratio", mass_proportional_ratio, "[-]");
  requireNonNegative(key + ".reference_frequency_hz", reference_frequency_hz, "[Hz]");
  requireNonNegative(key + ".stiffness_proportional_ratio", stiffness_proportional_ratio, "[s]");
}

void ContactParams::validate(const std::string& key) const {
  requireNonNegative(key + ".thickness_m", thickness_m, "[m] (0 = derived)");
  requireNonNegative(key + ".stiffness_n_m", stiffness_n_m, "[N/m] (0 = derived)");
  requireNonNegative(key + ".damping_ratio", damping_ratio, "[-]");
  requireRange(key + ".memory_budget_mb", memory_budget_mb, 1.0, 1.0e6, "a budget in [1, 1e6] MB");
}

void JointParams::validate(const std::string& key) const {
  requireNonNegative(key + ".closing_time_s", closing_time_s, "[s]");
  requireNonNegative(key + ".cables_reel_in_at_s", cables_reel_in_at_s, "[s]");
  requireNonNegative(key + ".cables_reel_tension_n", cables_reel_tension_n, "[N]");
  requireNonNegative(key + ".cables_reel_tension_until_s", cables_reel_tension_until_s, "[s]");
  requireNonNegative(key + ".cables_reel_tension_lift_length_m", cables_reel_tension_lift_length_m, "[m]");
  if (cables_reel_tension_until_s > 0.0 && cables_reel_in_at_s > 0.0 &&
      !(cables_reel_tension_until_s > cables_reel_in_at_s && cables_reel_tension_until_s < cables_reel_in_at_s + closing_time_s)) {
    throw ConfigError(key + ".cables_reel_tension_until_s", toText(cables_reel_tension_until_s),
                      "a time within the reel time (" + toText(cables_reel_in_at_s) + ", " +
                          toText(cables_reel_in_at_s + closing_time_s) + ") s, or 0");
  }
  requireNonNegative(key + ".lens_restraint_release_s", lens_restraint_release_s, "[s]");
}

void GravityParams::validate(const std::string& key) const {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(acceleration_m_s2[static_cast<size_t>(i)]))
      throw ConfigError(key + ".acceleration_m_s2", toText(acceleration_m_s2[static_cast<size_t>(i)]), "finite numbers [m/s^2]");
  }
}

void IntegratorParams::validate(const std::string& key) const {
  requireNonNegative(key + ".time_step_s", time_step_s, "[s] (0 = automatic)");
  requireRange(key + ".safety_factor", safety_factor, 1e-3, 1.0, "a factor in (0, 1]");
  requirePositive(key + ".duration_s", duration_s, "[s]");
  if (threads < 0 || threads > 256) throw ConfigError(key + ".threads", toText(threads), "an integer in [0, 256] (0 = automatic: 2 above 256 triangles, one per 20,000 triangles beyond 40,000, at most all cores)");
  requirePositive(key + ".energy_blowup_factor", energy_blowup_factor, "[-]");
  requireNonNegative(key + ".max_node_speed_m_s", max_node_speed_m_s, "[m/s] (0 = automatic)");
  requireNonNegative(key + ".max_extent_m", max_extent_m, "[m] (0 = automatic)");
  if (relaxation_steps < 0) throw ConfigError(key + ".relaxation_steps", toText(relaxation_steps), "an integer >= 0 (0 = no relaxation)");
  requirePositive(key + ".relaxation_tolerance", relaxation_tolerance, "[-]");
  if (relaxation_scope != "global" && relaxation_scope != "member") {
    throw ConfigError(key + ".relaxation_scope", relaxation_scope, "global or member");
  }
  if (scheme != "explicit" && scheme != "implicit" && scheme != "auto") {
    throw ConfigError(key + ".scheme", scheme, "explicit, implicit or auto");
  }
  requireNonNegative(key + ".implicit_time_step_s", implicit_time_step_s, "[s] (0 = 20 x the explicit step)");
  requirePositive(key + ".implicit_below_kinetic_ratio", implicit_below_kinetic_ratio, "[-]");
  if (implicit_dwell_steps < 1) throw ConfigError(key + ".implicit_dwell_steps", toText(implicit_dwell_steps), "an integer >= 1");
  requireNonNegative(key + ".implicit_after_s", implicit_after_s, "[s] (0 = from the start)");
  if (implicit_newton_iterations < 1 || implicit_newton_iterations > 100) {
    throw ConfigError(key + ".implicit_newton_iterations", toText(implicit_newton_iterations), "an integer in [1, 100]");
  }
  requireRange(key + ".implicit_tolerance", implicit_tolerance, 1e-14, 0.5, "a relative residual in [1e-14, 0.5]");
  if (implicit_jacobian_reuse < 1) throw ConfigError(key + ".implicit_jacobian_reuse", toText(implicit_jacobian_reuse), "an integer >= 1");
  if (stable_step != "conservative" && stable_step != "spectral") {
    throw ConfigError(key + ".stable_step", stable_step, "conservative or spectral");
  }
}

void OutputParams::validate(const std::string& key) const {
  requireNonNegative(key + ".frame_interval_s", frame_interval_s, "[s]");
  requireNonNegative(key + ".history_interval_s", history_interval_s, "[s]");
  for (size_t i = 0; i < dxf_times_s.size(); ++i)
    requireNonNegative(key + ".dxf_times_s[" + std::to_string(i) + "]", dxf_times_s[i], "[s]");
}

void Scenario::validate() const {
  requireName("name", name);
  if (materials.empty()) throw ConfigError("materials", "{}", "at least one membrane material");
  for (const auto& entry : materials) entry.second.validate("materials." + entry.first);
  cable_material.validate("cable_material");
  if (members.empty()) throw ConfigError("members", "[]", "at least one member");

  std::set<std::string> member_names, compartments, hinge_names;
  int tubes = 0, tori = 0, lenses = 0;
  for (size_t i = 0; i < members.size(); ++i) {
    const std::string key = "members[" + std::to_string(i) + "]";
    const MemberParams& m = members[i];
    m.validate(key);
    if (!member_names.insert(m.name).second) throw ConfigError(key + ".name", m.name, "a unique member name");
    if (!materials.count(m.material)) throw ConfigError(key + ".material", m.material, "a key of materials");
    memberNames(m, compartments, hinge_names);
    tubes += m.type == MemberType::Tube;
    tori += m.type == MemberType::Torus;
    lenses += m.type == MemberType::Lens;
  }
  if (assembly == AssemblyLayout::IaeAntenna && (tubes != 3 || tori != 1 || lenses != 1))
    throw ConfigError("members", std::to_string(tubes) + " tubes, " + std::to_string(tori) + " tori, " +
                                     std::to_string(lenses) + " lenses",
                      "3 tubes, 1 torus and 1 lens for assembly iae_antenna");

  for (size_t i = 0; i < rigid_bodies.size(); ++i) {
    const std::string key = "rigid_bodies[" + std::to_string(i) + "]";
    rigid_bodies[i].validate(key);
    if (!member_names.count(rigid_bodies[i].member)) throw ConfigError(key + ".member", rigid_bodies[i].member, "a member name");
  }
  gas.validate("gas");

  std::set<std::string> passage_names;
  for (size_t i = 0; i < passages.size(); ++i) {
    const std::string key = "passages[" + std::to_string(i) + "]";
    const PassageParams& p = passages[i];
    p.validate(key);
    if (!passage_names.insert(p.name).second) throw ConfigError(key + ".name", p.name, "a unique passage name");
    if (!compartments.count(p.from)) throw ConfigError(key + ".from", p.from, "a compartment: " + join(compartments));
    if (!compartments.count(p.to)) throw ConfigError(key + ".to", p.to, "a compartment: " + join(compartments));
    if (!p.hinge.empty() && !hinge_names.count(p.hinge)) throw ConfigError(key + ".hinge", p.hinge, "a hinge: " + join(hinge_names));
  }
  std::set<std::string> valve_names;
  for (size_t i = 0; i < valves.size(); ++i) {
    const std::string key = "valves[" + std::to_string(i) + "]";
    valves[i].validate(key);
    if (!valve_names.insert(valves[i].name).second) throw ConfigError(key + ".name", valves[i].name, "a unique valve name");
    if (!compartments.count(valves[i].compartment))
      throw ConfigError(key + ".compartment", valves[i].compartment, "a compartment: " + join(compartments));
  }
  for (size_t i = 0; i < valve_schedule.size(); ++i) {
    const std::string key = "valve_schedule[" + std::to_string(i) + "]";
    valve_schedule[i].validate(key);
    if (!valve_names.count(valve_schedule[i].valve)) throw ConfigError(key + ".valve", valve_schedule[i].valve, "a valve: " + join(valve_names));
    const ValveCommandParams& c = valve_schedule[i];
    for (const ValveParams& v : valves) {
      if (v.name != c.valve) continue;
      if (c.action == ValveAction::SetMassFlow && c.value > v.massFlowLimit(gas))
        throw ConfigError(key + ".value", toText(c.value), "a mass flow at most the limit of valve '" + v.name + "', " +
                                                                toText(v.massFlowLimit(gas)) + " kg/s (its max_mass_flow_kg_s)");
      if (c.action == ValveAction::SetTargetPressure && !(v.supply_pressure_pa > 0.0 && c.value <= v.supply_pressure_pa))
        throw ConfigError(key + ".value", toText(c.value), "a target pressure at most the supply pressure of valve '" + v.name + "', " +
                                                                toText(v.supply_pressure_pa) + " Pa");
    }
  }
  membrane.validate("membrane");
  hinges.validate("hinges");
  damping.validate("damping");
  contact.validate("contact");
  joints.validate("joints");
  gravity.validate("gravity");
  integrator.validate("integrator");
  output.validate("output");
}

const char* toString(MemberType type) {
  switch (type) {
    case MemberType::Tube: return "tube";
    case MemberType::Torus: return "torus";
    case MemberType::Lens: return "lens";
  }
  return "?";
}

const char* toString(FoldPattern pattern) {
  switch (pattern) {
    case FoldPattern::None: return "none";
    case FoldPattern::ZFold: return "z_fold";
    case FoldPattern::FoldInHalf: return "fold_in_half";
    case FoldPattern::Zigzag: return "zigzag";
    case FoldPattern::LensFold: return "lens_fold";
    case FoldPattern::LensPleat: return "lens_pleat";
  }
  return "?";
}

const char* toString(ValveMode mode) {
  switch (mode) {
    case ValveMode::Supply: return "supply";
    case ValveMode::MassFlow: return "mass_flow";
    case ValveMode::Regulator: return "regulator";
  }
  return "?";
}

const char* toString(ValveAction action) {
  switch (action) {
    case ValveAction::Open: return "open";
    case ValveAction::Close: return "close";
    case ValveAction::SetFraction: return "set_fraction";
    case ValveAction::SetMassFlow: return "set_mass_flow";
    case ValveAction::SetTargetPressure: return "set_target_pressure";
  }
  return "?";
}

}  // namespace core
}  // namespace inflatable_deployment
