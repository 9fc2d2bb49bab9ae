#include "inflatable_deployment/core/output/run_recorder.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/output/frame_writer.hpp"
#include "inflatable_deployment/core/output/vtk.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

void makeDirectory(const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) throw Error("cannot create output directory '" + path + "': " + error.message());
}

// Moves a completely written `path`.tmp over `path` (atomic on one file system).
void renameIntoPlace(const std::string& path) {
  const std::string tmp = path + ".tmp";
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error("cannot rename '" + tmp + "' to '" + path + "'");
}

std::ofstream openCsv(const std::string& path, const std::string& header) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw Error("cannot write '" + path + "'");
  out << std::setprecision(10);
  out << header << '\n' << std::flush;
  return out;
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream out;
  out << std::setprecision(10) << v;
  return out.str();
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// Resolves the scenario's tracked_nodes: "tip" (tip-ring nodes' first node of every tube),
// "<member>:<local index>" or a global index.
std::vector<int> resolveTracked(const Model& model) {
  std::vector<int> out;
  const int n = model.numNodes();
  for (const std::string& entry : model.scenario.output.tracked_nodes) {
    if (entry == "tip") {
      for (const auto& m : model.assembly.members)
        if (m.type == MemberType::Tube && !m.rings.empty()) out.insert(out.end(), m.rings.back().begin(), m.rings.back().end());
      continue;
    }
    const auto colon = entry.find(':');
    try {
      if (colon != std::string::npos) {
        const int member = model.assembly.memberIndex(entry.substr(0, colon));
        const int local = std::stoi(entry.substr(colon + 1));
        if (member < 0 || local < 0 || local >= model.assembly.members[static_cast<size_t>(member)].num_nodes) throw std::out_of_range("");
        out.push_back(model.assembly.members[static_cast<size_t>(member)].first_node + local);
      } else {
        const int global = std::stoi(entry);
        if (global < 0 || global >= n) throw std::out_of_range("");
        out.push_back(global);
      }
    } catch (const std::exception&) {
      throw ConfigError("output.tracked_nodes", entry, "tip, <member>:<local node index> or a node index below " + std::to_string(n));
    }
  }
  return out;
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw Error("cannot write '" + tmp + "'");
    out << text;
    out.flush();
    if (!out) throw Error("cannot write '" + tmp + "'");
  }
  renameIntoPlace(path);
}

RunRecorder::RunRecorder(const Model& model, const std::string& directory) : model_(model), directory_(directory) {
  const double duration = model.scenario.integrator.duration_s;
  history_interval_ = model.scenario.output.history_interval_s > 0 ? model.scenario.output.history_interval_s : duration / 1000.0;
  frame_interval_ = model.scenario.output.frame_interval_s > 0 ? model.scenario.output.frame_interval_s : duration / 100.0;
  tracked_nodes_ = resolveTracked(model);
  makeDirectory(directory_ + "/frames");
  makeDirectory(directory_ + "/dxf");
  compartments_ = openCsv(directory_ + "/compartments.csv",
                          "time_s,compartment,pressure_pa,temperature_k,gas_mass_kg,volume_m3,mass_flow_in_kg_s,mass_flow_out_kg_s");
  hinges_ = openCsv(directory_ + "/hinges.csv", "time_s,hinge,included_angle_deg,deflection_deg,moment_nm");
  nodes_ = openCsv(directory_ + "/nodes.txt", "# time_s node x_m y_m z_m vx_m_s vy_m_s vz_m_s");
  tips_ = openCsv(directory_ + "/tips.csv", "time_s,member,x_m,y_m,z_m");
  energy_ = openCsv(directory_ + "/energy.csv",
                    "time_s,kinetic_j,strain_j,contact_j,external_work_j,dissipated_j,gas_internal_j,balance_relative_error,"
                    "numerical_dissipated_j,implicit");
  contact_ = openCsv(directory_ + "/contact.csv", "time_s,active_contacts,min_gap_m,max_penetration_m,crossings_total,fold_overs_total,collisions_total,zone_nodes_total");
  members_ = openCsv(directory_ + "/members.csv", "time_s,member,measure");
  design_ = measureMembers(model_, model_.assembly.unstressed);
  deployed_at_.assign(design_.size(), -1.0);
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::record(const State& state, bool force) {
  const double t = state.time_s;
  const double eps = 1e-12 * std::max(1.0, t);
  if (initial_included_deg_.empty()) {
    for (double a : state.hinge_included_angle_rad) initial_included_deg_.push_back(a * 180.0 / kPi);
  }
  if (force || t + eps >= next_history_) {
    writeHistories(state);
    next_history_ = t + history_interval_ - eps;
  }
  if (force || t + eps >= next_frame_) {
    writeFrame(state);
    next_frame_ = t + frame_interval_ - eps;
  }
  const auto& dxf_times = model_.scenario.output.dxf_times_s;
  while (next_dxf_ < dxf_times.size() && t + eps >= dxf_times[next_dxf_]) {
    writeDxf(state);
    ++next_dxf_;
  }
}

void RunRecorder::trackMeasures(const State& state) {
  last_measures_ = measureMembers(model_, state.node_position);
  for (size_t m = 0; m < last_measures_.size() && m < design_.size(); ++m) {
    const double design = design_[m].measure;
    if (deployed_at_[m] < 0.0 && std::isfinite(last_measures_[m].measure) && design > 0.0 &&
        std::abs(last_measures_[m].measure - design) <= 0.005 * design)
      deployed_at_[m] = state.time_s;
  }
}

namespace {
// Writes one block of complete lines with a single flush, so that a kill between two blocks
// never leaves a partial line (the buffer is empty before each block).
void writeBlock(std::ofstream& out, const std::ostringstream& block) {
  const std::string text = block.str();
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
}
std::ostringstream blockStream() {
  std::ostringstream out;
  out << std::setprecision(10);
  return out;
}
}  // namespace

void RunRecorder::writeHistories(const State& state) {
  const double t = state.time_s;
  const Assembly& a = model_.assembly;
  std::ostringstream compartments = blockStream();
  for (size_t c = 0; c < a.compartments.size() && c < state.compartment_pressure.size(); ++c) {
    compartments << t << ',' << a.compartments[c].name << ',' << state.compartment_pressure[c] << ','
                 << state.compartment_temperature[c] << ',' << state.compartment_gas_mass[c] << ','
                 << state.compartment_volume[c] << ',' << state.compartment_mass_flow_in[c] << ','
                 << state.compartment_mass_flow_out[c] << '\n';
  }
  writeBlock(compartments_, compartments);
  std::ostringstream hinges = blockStream();
  for (size_t h = 0; h < a.hinges.size() && h < state.hinge_included_angle_rad.size(); ++h) {
    hinges << t << ',' << a.hinges[h].name << ',' << state.hinge_included_angle_rad[h] * 180.0 / kPi << ','
           << state.hinge_deflection_rad[h] * 180.0 / kPi << ','
           << (h < state.hinge_moment_nm.size() ? state.hinge_moment_nm[h] : 0.0) << '\n';
  }
  writeBlock(hinges_, hinges);
  std::ostringstream nodes = blockStream();
  for (int n : tracked_nodes_) {
    nodes << t << ' ' << n;
    for (int k = 0; k < 3; ++k) nodes << ' ' << state.node_position(k, n);
    for (int k = 0; k < 3; ++k) nodes << ' ' << state.node_velocity(k, n);
    nodes << '\n';
  }
  writeBlock(nodes_, nodes);
  std::ostringstream tips = blockStream();
  for (const auto& m : a.members) {
    if (m.type != MemberType::Tube || m.rings.empty()) continue;
    const Vec3 tip = ringCentroid(state.node_position, m.rings.back());
    tips << t << ',' << m.name << ',' << tip.x() << ',' << tip.y() << ',' << tip.z() << '\n';
  }
  writeBlock(tips_, tips);
  const EnergyState& e = state.energy;
  std::ostringstream energy = blockStream();
  energy << t << ',' << e.kinetic << ',' << e.strain << ',' << e.contact << ',' << e.external_work << ',' << e.dissipated
         << ',' << e.gas_internal << ',' << e.balance_relative_error << ',' << e.numerical_dissipated << ','
         << (state.integrator.implicit ? 1 : 0) << '\n';
  writeBlock(energy_, energy);
  std::ostringstream contact = blockStream();
  contact << t << ',' << state.contact.active_contacts << ',' << state.contact.min_gap_m << ','
          << state.contact.max_penetration_m << ',' << state.contact.total_crossings << ','
          << state.contact.total_fold_overs << ',' << state.contact.total_collisions << ',' << state.contact.total_zone_nodes << '\n';
  writeBlock(contact_, contact);
  trackMeasures(state);
  std::ostringstream members = blockStream();
  for (const auto& m : last_measures_) members << t << ',' << m.name << ',' << m.measure << '\n';
  writeBlock(members_, members);
}

void RunRecorder::writeFrame(const State& state) {
  char name[64];
  std::snprintf(name, sizeof(name), "frames/frame_%05d.vtp", frame_count_);
  // Written beside and renamed into place: an indexed frame is always complete.
  const std::string frame = directory_ + "/" + name;
  writeStateFrame(model_, state, frame + ".tmp");
  renameIntoPlace(frame);
  frame_times_.push_back(state.time_s);
  ++frame_count_;
  // The series index, rewritten whole and renamed into place so that it is always complete.
  std::vector<output::PvdEntry> entries;
  for (int i = 0; i < frame_count_; ++i) {
    std::snprintf(name, sizeof(name), "frames/frame_%05d.vtp", i);
    entries.push_back({frame_times_[static_cast<size_t>(i)], name});
  }
  const std::string pvd = directory_ + "/deployment.pvd";
  output::writePvd(pvd + ".tmp", entries);
  renameIntoPlace(pvd);
}

void RunRecorder::writeDxf(const State& state) {
  std::ostringstream name;
  name << directory_ << "/dxf/config_t" << std::fixed << std::setprecision(4) << state.time_s << ".dxf";
  writeStateDxf(model_, state, name.str());
}

void RunRecorder::writeSummary(const State& state, const RunInfo& info) {
  const Assembly& a = model_.assembly;
  if (last_measures_.empty()) trackMeasures(state);
  std::ostringstream j;
  j << std::setprecision(10);
  j << "{\n";
  j << "  \"scenario\": " << jsonString(model_.scenario.name) << ",\n";
  j << "  \"status\": " << jsonString(info.status) << ",\n";
  j << "  \"finished\": " << (info.finished ? "true" : "false") << ",\n";
  j << "  \"simulated_time_s\": " << jsonNumber(state.time_s) << ",\n";
  j << "  \"wall_time_s\": " << jsonNumber(info.wall_time_s) << ",\n";
  j << "  \"threads\": " << info.threads << ",\n";
  j << "  \"term_split\": " << (info.term_split ? "true" : "false") << ",\n";
  j << "  \"real_time_factor\": " << jsonNumber(info.wall_time_s > 0 ? state.time_s / info.wall_time_s : 0.0) << ",\n";
  j << "  \"steps\": " << state.steps << ",\n";
  j << "  \"time_step_s\": " << jsonNumber(state.time_step_s) << ",\n";
  j << "  \"nodes\": " << a.numNodes() << ",\n";
  j << "  \"triangles\": " << a.numTriangles() << ",\n";
  j << "  \"energy_balance_relative_error\": " << jsonNumber(state.energy.balance_relative_error) << ",\n";
  j << "  \"energy\": {\"kinetic_j\": " << jsonNumber(state.energy.kinetic) << ", \"strain_j\": " << jsonNumber(state.energy.strain)
    << ", \"contact_j\": " << jsonNumber(state.energy.contact) << ", \"external_work_j\": " << jsonNumber(state.energy.external_work)
    << ", \"dissipated_j\": " << jsonNumber(state.energy.dissipated) << ", \"gas_internal_j\": " << jsonNumber(state.energy.gas_internal)
    << ", \"numerical_dissipated_j\": " << jsonNumber(state.energy.numerical_dissipated) << "},\n";
  const IntegratorDiagnostics& d = state.integrator;
  j << "  \"integrator\": {\"scheme\": " << jsonString(model_.scenario.integrator.scheme) << ", \"explicit_steps\": " << d.explicit_steps
    << ", \"implicit_steps\": " << d.implicit_steps << ", \"implicit_time_s\": " << jsonNumber(d.implicit_time_s)
    << ", \"switches\": " << d.switches << ", \"jacobians\": " << d.jacobians << ", \"unconverged_steps\": " << d.unconverged_steps
    << "},\n";
  j << "  \"max_penetration_m\": " << jsonNumber(state.contact.max_penetration_m) << ",\n";
  j << "  \"min_gap_m\": " << jsonNumber(state.contact.min_gap_m) << ",\n";
  j << "  \"crossings\": " << state.contact.total_crossings << ",\n";
  j << "  \"fold_overs\": " << state.contact.total_fold_overs << ",\n";
  j << "  \"collisions\": " << state.contact.total_collisions << ",\n";
  j << "  \"impact_zone_nodes\": " << state.contact.total_zone_nodes << ",\n";
  j << "  \"contact_list_rebuilds\": " << state.contact.list_rebuilds << ",\n";
  j << "  \"contact_near_list_rebuilds\": " << state.contact.near_list_rebuilds << ",\n";
  j << "  \"paused\": " << (state.pause.paused ? "true" : "false") << ",\n";
  j << "  \"pause_reason\": " << jsonString(state.pause.reason) << ",\n";
  j << "  \"compartments\": {";
  for (size_t c = 0; c < a.compartments.size() && c < state.compartment_pressure.size(); ++c) {
    j << (c ? "," : "") << "\n    " << jsonString(a.compartments[c].name) << ": {\"final_pressure_pa\": "
      << jsonNumber(state.compartment_pressure[c]) << ", \"final_gauge_pressure_pa\": "
      << jsonNumber(state.compartment_pressure[c] - model_.scenario.gas.ambient_pressure_pa)
      << ", \"final_temperature_k\": " << jsonNumber(state.compartment_temperature[c])
      << ", \"final_gas_mass_kg\": " << jsonNumber(state.compartment_gas_mass[c])
      << ", \"final_volume_m3\": " << jsonNumber(state.compartment_volume[c]) << "}";
  }
  j << "\n  },\n  \"passages\": {";
  for (size_t p = 0; p < model_.scenario.passages.size(); ++p) {
    const double opened = p < state.passage_opened_at_s.size() ? state.passage_opened_at_s[p] : -1.0;
    j << (p ? "," : "") << "\n    " << jsonString(model_.scenario.passages[p].name)
      << ": {\"opened_at_s\": " << (opened >= 0.0 ? jsonNumber(opened) : "null") << "}";
  }
  j << "\n  },\n  \"hinges\": {";
  for (size_t h = 0; h < a.hinges.size(); ++h) {
    const double initial = h < initial_included_deg_.size() ? initial_included_deg_[h] : a.hinges[h].initial_included_angle_deg;
    const double final_deg = h < state.hinge_included_angle_rad.size() ? state.hinge_included_angle_rad[h] * 180.0 / kPi : initial;
    j << (h ? "," : "") << "\n    " << jsonString(a.hinges[h].name) << ": {\"initial_included_angle_deg\": " << jsonNumber(initial)
      << ", \"final_included_angle_deg\": " << jsonNumber(final_deg) << "}";
  }
  j << "\n  },\n  \"members\": {";
  for (size_t m = 0; m < last_measures_.size(); ++m) {
    const MemberMeasures& mm = last_measures_[m];
    j << (m ? "," : "") << "\n    " << jsonString(mm.name) << ": {\"type\": " << jsonString(toString(mm.type));
    if (mm.type == MemberType::Tube)
      j << ", \"deployed_length_m\": " << jsonNumber(mm.tube_length_m) << ", \"design_length_m\": " << jsonNumber(design_[m].tube_length_m);
    if (mm.type == MemberType::Torus)
      j << ", \"outer_diameter_m\": " << jsonNumber(mm.torus_outer_diameter_m) << ", \"inner_diameter_m\": "
        << jsonNumber(mm.torus_inner_diameter_m) << ", \"design_outer_diameter_m\": " << jsonNumber(design_[m].torus_outer_diameter_m)
        << ", \"design_inner_diameter_m\": " << jsonNumber(design_[m].torus_inner_diameter_m);
    if (mm.type == MemberType::Lens)
      j << ", \"rms_surface_error_m\": " << jsonNumber(mm.lens_rms_error_m) << ", \"best_fit_focal_length_m\": "
        << jsonNumber(mm.lens_best_fit_focal_length_m) << ", \"design_focal_length_m\": " << jsonNumber(design_[m].lens_best_fit_focal_length_m)
        << ", \"rim_diameter_m\": " << jsonNumber(mm.lens_rim_diameter_m);
    j << ", \"deployed_at_s\": " << (deployed_at_[m] >= 0.0 ? jsonNumber(deployed_at_[m]) : "null") << "}";
  }
  j << "\n  },\n  \"profile_s\": {";
  for (size_t p = 0; p < info.profile.size(); ++p)
    j << (p ? ", " : "") << jsonString(info.profile[p].name) << ": " << jsonNumber(info.profile[p].seconds);
  j << "},\n  \"frames\": " << frame_count_ << "\n}\n";
  writeFileAtomically(directory_ + "/summary.json", j.str());
}

}  // namespace core
}  // namespace inflatable_deployment
