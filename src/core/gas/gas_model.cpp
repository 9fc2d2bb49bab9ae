#include "inflatable_deployment/core/gas/gas_model.hpp"

#include <algorithm>
#include <cmath>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

std::string indexedKey(const std::string& list, size_t i, const std::string& field) {
  return list + "[" + std::to_string(i) + "]." + field;
}

int requireCompartment(const Assembly& assembly, const std::string& name, const std::string& key) {
  const int index = assembly.compartmentIndex(name);
  if (index < 0) throw ConfigError(key, name, "the name of a compartment of the assembly");
  return index;
}

}  // namespace

int GasModel::valveIndex(const std::string& name) const { return indexByName(valves, name); }
int GasModel::compartmentIndex(const std::string& name) const { return indexByName(compartments, name); }

double compartmentVolume(const GasCompartment& compartment, const Positions& x) {
  double six_volume = 0.0;
  // Membrane triangles.
  for (int t = 0; t < compartment.triangles.cols(); ++t) {
    const Vec3 a = x.col(compartment.triangles(0, t));
    const Vec3 b = x.col(compartment.triangles(1, t));
    const Vec3 c = x.col(compartment.triangles(2, t));
    six_volume += a.dot(b.cross(c));
  }
  // Virtual caps: fans to the ring centroid, signed.
  for (const SignedCap& cap : compartment.caps) {
    const Vec3 centre = ringCentroid(x, cap.ring);
    const size_t n = cap.ring.size();
    double fan = 0.0;
    for (size_t i = 0; i < n; ++i) {
      fan += centre.dot(Vec3(x.col(cap.ring[i])).cross(Vec3(x.col(cap.ring[(i + 1) % n]))));
    }
    six_volume += cap.sign * fan;
  }
  return six_volume / 6.0;
}

void computeVolumes(const GasModel& model, const Positions& x, std::vector<double>& volumes) {
  volumes.resize(model.compartments.size());
  for (size_t j = 0; j < model.compartments.size(); ++j) {
    volumes[j] = std::max(compartmentVolume(model.compartments[j], x), model.compartments[j].minimum_volume_m3);
  }
}

void addVolumeGradient(const GasCompartment& compartment, const Positions& x, double scale, Forces& out) {
  // Triangles: dV/dx of each corner is A n / 3 on a closed surface (the remainder telescopes).
  const double third = scale / 6.0;  // (1/2 cross product) / 3
  for (int t = 0; t < compartment.triangles.cols(); ++t) {
    const int ia = compartment.triangles(0, t);
    const int ib = compartment.triangles(1, t);
    const int ic = compartment.triangles(2, t);
    const Vec3 area_normal_x2 = (x.col(ib) - x.col(ia)).cross(x.col(ic) - x.col(ia));
    const Vec3 share = third * area_normal_x2;
    out.col(ia) += share;
    out.col(ib) += share;
    out.col(ic) += share;
  }
  // Caps: fan triangle (c, r_i, r_i+1) likewise; the centroid's share goes 1/n to each ring node.
  for (const SignedCap& cap : compartment.caps) {
    const Vec3 centre = ringCentroid(x, cap.ring);
    const size_t n = cap.ring.size();
    Vec3 centre_share = Vec3::Zero();
    for (size_t i = 0; i < n; ++i) {
      const int i0 = cap.ring[i];
      const int i1 = cap.ring[(i + 1) % n];
      const Vec3 share = (third * cap.sign) * (x.col(i0) - centre).cross(x.col(i1) - centre);
      out.col(i0) += share;
      out.col(i1) += share;
      centre_share += share;
    }
    centre_share /= static_cast<double>(n);
    for (int node : cap.ring) out.col(node) += centre_share;
  }
}

GasModel buildGasModel(const Scenario& scenario, const Assembly& assembly) {
  const GasParams& params = scenario.gas;
  GasModel model;

  // Ideal gas constants.
  if (!(params.specific_gas_constant_j_kgk > 0.0)) {
    throw ConfigError("gas.specific_gas_constant_j_kgk", toText(params.specific_gas_constant_j_kgk), "> 0");
  }
  if (!(params.heat_capacity_ratio > 1.0)) {
    throw ConfigError("gas.heat_capacity_ratio", toText(params.heat_capacity_ratio), "> 1");
  }
  if (!(params.initial_temperature_k > 0.0)) {
    throw ConfigError("gas.initial_temperature_k", toText(params.initial_temperature_k), "> 0");
  }
  model.gas.gas_constant_j_kgk = params.specific_gas_constant_j_kgk;
  model.gas.heat_capacity_ratio = params.heat_capacity_ratio;
  model.cv = model.gas.cv();
  model.cp = model.gas.cp();
  model.ambient_pressure_pa = params.ambient_pressure_pa;
  model.ambient_temperature_k = params.initial_temperature_k;
  model.initial_pressure_pa = params.initial_pressure_pa;
  model.initial_temperature_k = params.initial_temperature_k;
  model.max_substep_s = params.max_substep_s;
  model.implicit_above_substeps = params.implicit_above_substeps;

  // Compartments: copy the closed surfaces, derive the minimum volumes.
  for (size_t j = 0; j < assembly.compartments.size(); ++j) {
    const Compartment& source = assembly.compartments[j];
    GasCompartment compartment;
    compartment.name = source.name;
    compartment.triangles.resize(3, static_cast<int>(source.triangles.size()));
    for (size_t t = 0; t < source.triangles.size(); ++t) {
      compartment.triangles.col(static_cast<int>(t)) = assembly.triangles.col(source.triangles[t]);
    }
    for (const auto& entry : source.caps) {
      SignedCap cap;
      cap.cap = entry.first;
      cap.sign = entry.second;
      cap.ring = assembly.caps.at(static_cast<size_t>(entry.first)).ring;
      compartment.caps.push_back(cap);
    }
    compartment.design_volume_m3 = source.design_volume_m3;
    if (!(compartment.design_volume_m3 > 0.0) && assembly.unstressed.cols() > 0) {
      compartment.design_volume_m3 = std::abs(compartmentVolume(compartment, assembly.unstressed));
    }
    compartment.minimum_volume_m3 =
        params.minimum_volume_m3 > 0.0 ? params.minimum_volume_m3 : 1e-4 * compartment.design_volume_m3;
    if (!(compartment.minimum_volume_m3 > 0.0)) compartment.minimum_volume_m3 = 1e-12;
    model.compartments.push_back(compartment);
  }

  // Passages.
  for (size_t p = 0; p < scenario.passages.size(); ++p) {
    const PassageParams& source = scenario.passages[p];
    GasPassage passage;
    passage.name = source.name;
    passage.from = requireCompartment(assembly, source.from, indexedKey("passages", p, "from"));
    passage.to = requireCompartment(assembly, source.to, indexedKey("passages", p, "to"));
    if (passage.from == passage.to) {
      throw ConfigError(indexedKey("passages", p, "to"), source.to, "a compartment other than `from`");
    }
    passage.area_m2 = source.area_m2 > 0.0 ? source.area_m2
                                           : assembly.compartments[static_cast<size_t>(passage.from)].section_area_m2 / 10.0;
    if (!(passage.area_m2 > 0.0)) {
      throw ConfigError(indexedKey("passages", p, "area_m2"), toText(source.area_m2),
                        "> 0 (the compartment has no section area to derive it from)");
    }
    passage.discharge_coefficient = source.discharge_coefficient;
    passage.open_pressure_difference_pa = source.open_pressure_difference_pa;
    passage.initially_open = source.initially_open;
    if (!source.hinge.empty()) {
      passage.hinge = assembly.hingeIndex(source.hinge);
      if (passage.hinge < 0) {
        throw ConfigError(indexedKey("passages", p, "hinge"), source.hinge, "the name of a hinge of the assembly");
      }
      const Hinge& hinge = assembly.hinges[static_cast<size_t>(passage.hinge)];
      passage.hinge_ring = hinge.ring;
      passage.hinge_ring_a = hinge.ring_a;
      passage.hinge_ring_b = hinge.ring_b;
      passage.closed_deflection_rad = degToRad(source.closed_deflection_deg);
      passage.open_deflection_rad = degToRad(source.open_deflection_deg);
      if (!(passage.closed_deflection_rad > passage.open_deflection_rad)) {
        throw ConfigError(indexedKey("passages", p, "closed_deflection_deg"), toText(source.closed_deflection_deg),
                          "> open_deflection_deg (" + toText(source.open_deflection_deg) + ")");
      }
    }
    model.passages.push_back(passage);
  }

  // Valves.
  for (size_t v = 0; v < scenario.valves.size(); ++v) {
    const ValveParams& source = scenario.valves[v];
    GasValve valve;
    valve.name = source.name;
    valve.compartment = requireCompartment(assembly, source.compartment, indexedKey("valves", v, "compartment"));
    valve.mode = source.mode;
    valve.supply_pressure_pa = source.supply_pressure_pa;
    valve.supply_temperature_k = source.supply_temperature_k;
    valve.area_m2 = source.area_m2;
    valve.discharge_coefficient = source.discharge_coefficient;
    valve.mass_flow_kg_s = source.mass_flow_kg_s;
    valve.target_pressure_pa = source.target_pressure_pa;
    valve.initial_open_fraction = source.initial_open_fraction;
    valve.max_mass_flow_kg_s = source.massFlowLimit(scenario.gas);
    if (!(valve.supply_temperature_k > 0.0)) {
      throw ConfigError(indexedKey("valves", v, "supply_temperature_k"), toText(valve.supply_temperature_k), "> 0");
    }
    if (valve.mode != ValveMode::MassFlow && !(valve.area_m2 > 0.0)) {
      throw ConfigError(indexedKey("valves", v, "area_m2"), toText(valve.area_m2), "> 0 for supply and regulator valves");
    }
    if (valve.mode == ValveMode::Regulator && !(valve.target_pressure_pa > 0.0)) {
      throw ConfigError(indexedKey("valves", v, "target_pressure_pa"), toText(valve.target_pressure_pa),
                        "> 0 for a regulator valve");
    }
    if (!(valve.initial_open_fraction >= 0.0 && valve.initial_open_fraction <= 1.0)) {
      throw ConfigError(indexedKey("valves", v, "initial_open_fraction"), toText(valve.initial_open_fraction), "in [0, 1]");
    }
    if (!(valve.mass_flow_kg_s >= 0.0)) {
      throw ConfigError(indexedKey("valves", v, "mass_flow_kg_s"), toText(valve.mass_flow_kg_s), ">= 0");
    }
    model.valves.push_back(valve);
  }

  // Schedule: valve names resolved, values checked, stable-sorted by time.
  for (size_t i = 0; i < scenario.valve_schedule.size(); ++i) {
    const ValveCommandParams& command = scenario.valve_schedule[i];
    if (model.valveIndex(command.valve) < 0) {
      throw ConfigError(indexedKey("valve_schedule", i, "valve"), command.valve, "the name of a valve");
    }
    const double value = command.value;
    if (command.action == ValveAction::SetFraction && !(value >= 0.0 && value <= 1.0)) {
      throw ConfigError(indexedKey("valve_schedule", i, "value"), toText(value), "an open fraction in [0, 1]");
    }
    if (command.action == ValveAction::SetMassFlow && !(value >= 0.0 && std::isfinite(value))) {
      throw ConfigError(indexedKey("valve_schedule", i, "value"), toText(value), "a mass flow >= 0 [kg/s]");
    }
    if (command.action == ValveAction::SetTargetPressure && !(value > 0.0 && std::isfinite(value))) {
      throw ConfigError(indexedKey("valve_schedule", i, "value"), toText(value), "a pressure > 0 [Pa]");
    }
    if (!std::isfinite(command.time_s)) {
      throw ConfigError(indexedKey("valve_schedule", i, "time_s"), toText(command.time_s), "a finite time [s]");
    }
    model.schedule.push_back(command);
  }
  std::stable_sort(model.schedule.begin(), model.schedule.end(),
                   [](const ValveCommandParams& a, const ValveCommandParams& b) { return a.time_s < b.time_s; });
  return model;
}

void updateGasDerived(const GasModel& model, State& state) {
  const double k = model.gas.heat_capacity_ratio;
  double total_energy = 0.0;
  for (size_t j = 0; j < model.compartments.size(); ++j) {
    const double m = state.compartment_gas_mass[j];
    const double u = state.compartment_internal_energy[j];
    state.compartment_pressure[j] = (k - 1.0) * u / state.compartment_volume[j];
    state.compartment_temperature[j] = m > 0.0 ? u / (m * model.cv) : model.initial_temperature_k;
    total_energy += u;
  }
  state.energy.gas_internal = total_energy;
}

void initializeGasState(const GasModel& model, const Positions& x, State& state) {
  const size_t nc = model.compartments.size();
  const size_t np = model.passages.size();
  const size_t nv = model.valves.size();
  const double k = model.gas.heat_capacity_ratio;

  // Compartments: residual gas in the folded volumes.
  computeVolumes(model, x, state.compartment_volume);
  state.compartment_volume_rate.assign(nc, 0.0);
  state.compartment_gas_mass.resize(nc);
  state.compartment_internal_energy.resize(nc);
  state.compartment_pressure.assign(nc, 0.0);
  state.compartment_temperature.assign(nc, model.initial_temperature_k);
  state.compartment_mass_flow_in.assign(nc, 0.0);
  state.compartment_mass_flow_out.assign(nc, 0.0);
  for (size_t j = 0; j < nc; ++j) {
    const double v = state.compartment_volume[j];
    state.compartment_gas_mass[j] =
        model.initial_pressure_pa * v / (model.gas.gas_constant_j_kgk * model.initial_temperature_k);
    state.compartment_internal_energy[j] = model.initial_pressure_pa * v / (k - 1.0);
  }

  // Valves: settings from their parameters.
  state.valve_open_fraction.resize(nv);
  state.valve_mode.resize(nv);
  state.valve_mass_flow_setpoint.resize(nv);
  state.valve_target_pressure.resize(nv);
  state.valve_mass_flow.assign(nv, 0.0);
  for (size_t v = 0; v < nv; ++v) {
    state.valve_open_fraction[v] = model.valves[v].initial_open_fraction;
    state.valve_mode[v] = static_cast<int>(model.valves[v].mode);
    state.valve_mass_flow_setpoint[v] = model.valves[v].mass_flow_kg_s;
    state.valve_target_pressure[v] = model.valves[v].target_pressure_pa;
  }

  // Passages: latched open from the start if initially open; the law is applied at each step.
  state.passage_open_fraction.assign(np, 0.0);
  state.passage_opened_at_s.assign(np, -1.0);
  state.passage_mass_flow.assign(np, 0.0);
  state.passage_latched_open.assign(np, 0);
  for (size_t p = 0; p < np; ++p) {
    const GasPassage& passage = model.passages[p];
    const bool rule_free = !passage.initially_open && passage.open_pressure_difference_pa < 0.0 && passage.hinge < 0;
    if (passage.initially_open || rule_free) {
      state.passage_latched_open[p] = 1;
      state.passage_open_fraction[p] = 1.0;
      state.passage_opened_at_s[p] = state.time_s;
    }
  }
  state.valve_schedule_next = 0;
  state.gas_substeps = 0;
  updateGasDerived(model, state);
}

}  // namespace core
}  // namespace inflatable_deployment
