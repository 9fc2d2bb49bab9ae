#pragma once
/// @file run_recorder.hpp
/// Writes a run's outputs into one directory, incrementally and flushed, so that an interrupted
/// run (SIGINT, SIGKILL) leaves valid files: every CSV line is flushed when written; the VTK
/// series index (deployment.pvd) and summary.json are rewritten whole through a temporary file
/// and rename(), so they are always complete documents.
///
/// Files (METHOD.md section 9):
/// - compartments.csv  time_s,compartment,pressure_pa,temperature_k,gas_mass_kg,volume_m3,mass_flow_in_kg_s,mass_flow_out_kg_s
/// - hinges.csv        time_s,hinge,included_angle_deg,deflection_deg,moment_nm
/// - nodes.txt         time_s node x y z vx vy vz   (the tracked nodes, "the dynamic parameters of each node")
/// - tips.csv          time_s,member,x,y,z          (tip-ring centroid of every tube)
/// - energy.csv        time_s,kinetic_j,strain_j,contact_j,external_work_j,dissipated_j,gas_internal_j,balance_relative_error
/// - contact.csv       time_s,active_contacts,min_gap_m,max_penetration_m,crossings_total,fold_overs_total,collisions_total,zone_nodes_total
/// - members.csv       time_s,member,measure (tube length, torus outer diameter, lens best-fit focal length)
/// - frames/frame_NNNNN.vtp + deployment.pvd (fields: pressure, strain, velocity); dxf/config_<t>.dxf
/// - summary.json

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/session.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// Run facts the recorder does not see in the State.
struct RunInfo {
  double wall_time_s = 0.0;     ///< wall time of the run so far [s]
  bool finished = false;        ///< reached the end (else interrupted or in progress)
  std::string status = "running";  ///< running | finished | interrupted | paused: <reason>
  std::vector<TermProfile> profile;
  int threads = 1;              ///< threads of the step (DeploymentSession::threads())
  bool term_split = false;      ///< its terms split over two threads (DeploymentSession::termSplit())
};

class RunRecorder {
 public:
  /// Creates `directory` (and frames/, dxf/) and opens the histories. Throws Error if it cannot.
  RunRecorder(const Model& model, const std::string& directory);
  ~RunRecorder();

  /// Called after every step: writes history rows every history interval, frames every frame
  /// interval, .dxf at the requested times, and tracks deployment times. `force` writes now.
  void record(const State& state, bool force = false);
  /// Rewrites summary.json (atomically).
  void writeSummary(const State& state, const RunInfo& info);

  const std::string& directory() const { return directory_; }
  int framesWritten() const { return frame_count_; }

 private:
  void writeHistories(const State& state);
  void writeFrame(const State& state);
  void writeDxf(const State& state);
  void trackMeasures(const State& state);

  const Model& model_;
  std::string directory_;
  double history_interval_ = 0.0;
  double frame_interval_ = 0.0;
  double next_history_ = 0.0;
  double next_frame_ = 0.0;
  size_t next_dxf_ = 0;
  int frame_count_ = 0;
  std::vector<double> frame_times_;
  std::vector<int> tracked_nodes_;
  std::ofstream compartments_, hinges_, nodes_, tips_, energy_, contact_, members_;
  // deployment measures: design value, first time within 0.5 % (or < 0), initial and last
  std::vector<MemberMeasures> design_;
  std::vector<double> deployed_at_;
  std::vector<MemberMeasures> last_measures_;
  std::vector<double> initial_included_deg_;
};

/// Writes `text` to `path` atomically (temporary file, then rename).
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace core
}  // namespace inflatable_deployment
