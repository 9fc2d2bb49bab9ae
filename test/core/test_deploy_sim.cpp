// deploy_sim end to end: a short validation-tube run leaves summary.json, the CSV histories and
// a parsable VTK series with the right counts; a run interrupted by SIGINT or killed by SIGKILL
// leaves valid files; a bad scenario exits non-zero with one line naming the key; --export-only
// writes both configurations and prints the fold table.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"

namespace {

const std::string kScenario = std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml";

// One directory per test process (mkdtemp), removed at exit; each test's outputs and logs in it.
const std::string& tempRoot() {
  static const struct Root {
    std::string path;
    Root() {
      std::string pattern = "/tmp/idp_test_deploy_sim_XXXXXX";
      if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
      path = pattern;
    }
    ~Root() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } root;
  return root.path;
}

std::string tempDir(const std::string& name) { return tempRoot() + "/" + name; }

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts deploy_sim with `args`; stdout/stderr to `log`. Returns the child pid.
pid_t start(const std::vector<std::string>& args, const std::string& log) { return idp_test::startChild(IDP_DEPLOY_SIM, args, log); }

// Waits for the child's exit: its code, or -signal if a signal ended it. A hang guard of
// `timeout_s` (far above any run here, loaded machine included) kills the child and fails the test
// instead of hanging it (returns -1000).
int waitExit(pid_t pid, bool* signalled = nullptr, double timeout_s = 600.0) {
  const int code = idp_test::waitChild(pid, timeout_s, signalled);
  if (code == idp_test::kChildTimedOut) ADD_FAILURE() << "deploy_sim (pid " << pid << ") did not exit within " << timeout_s << " s; killed";
  return code;
}

/// A CSV's header fields and data rows (fields as text).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  double at(size_t row, const std::string& name) const { return std::stod(rows[row][static_cast<size_t>(column(name))]); }
};

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Csv readCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line)) csv.header = splitFields(line);
  while (std::getline(in, line)) csv.rows.push_back(splitFields(line));
  return csv;
}

/// The times a recorder writes at (run_recorder.cpp: record()): the first at t = 0 (forced),
/// then at each step whose time reaches the last written one + interval (within eps =
/// 1e-12 max(1, t)), then the final state again (forced): replayed on step times n dt.
std::vector<double> scheduledTimes(long long steps, double dt, double interval) {
  std::vector<double> times{0.0};
  double next = interval - 1e-12;
  for (long long n = 1; n <= steps; ++n) {
    const double t = static_cast<double>(n) * dt, eps = 1e-12 * std::max(1.0, t);
    if (t + eps >= next) {
      times.push_back(t);
      next = t + interval - eps;
    }
  }
  times.push_back(static_cast<double>(steps) * dt);
  return times;
}

// Every data line of a CSV has as many fields as its header.
void expectCompleteCsv(const std::string& path, size_t* rows = nullptr) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header)) << path;
  const auto fields = std::count(header.begin(), header.end(), ',');
  size_t n = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << path << ": '" << line << "'";
    ++n;
  }
  if (rows) *rows = n;
}

// A VTK PolyData text with the mesh's counts; `what` names it in a failure.
void expectVtpCounts(const std::string& vtp, int nodes, int triangles, const std::string& what) {
  EXPECT_NE(vtp.find("NumberOfPoints=\"" + std::to_string(nodes) + "\""), std::string::npos) << what;
  EXPECT_NE(vtp.find("NumberOfPolys=\"" + std::to_string(triangles) + "\""), std::string::npos) << what;
}

// The 3DFACE entities of a DXF text.
size_t dxfFaces(const std::string& dxf) {
  size_t faces = 0;
  for (size_t p = dxf.find("3DFACE"); p != std::string::npos; p = dxf.find("3DFACE", p + 1)) ++faces;
  return faces;
}

// The .pvd lists frames; each exists and is a complete VTK PolyData with the mesh's counts.
int expectValidSeries(const std::string& dir, int nodes, int triangles) {
  const std::string pvd = slurp(dir + "/deployment.pvd");
  EXPECT_NE(pvd.find("</VTKFile>"), std::string::npos);
  const std::regex entry("file=\"([^\"]+)\"");
  int frames = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it) {
    const std::string vtp = slurp(dir + "/" + (*it)[1].str());
    expectVtpCounts(vtp, nodes, triangles, (*it)[1].str());
    EXPECT_NE(vtp.find("Name=\"pressure\""), std::string::npos);
    EXPECT_NE(vtp.find("Name=\"velocity\""), std::string::npos);
    EXPECT_NE(vtp.find("</VTKFile>"), std::string::npos) << (*it)[1] << " is truncated";
    ++frames;
  }
  return frames;
}

// Every output is there and complete; `final_summary`: summary.json was written from the last
// recorded state (a finished run, or one ended by SIGINT; after SIGKILL it may be up to 2 s of
// wall time older), so its figures equal the last CSV rows' (both print 10 significant digits of
// the same doubles: equal text, equal values) and its frame count the series'.
void expectValidOutputs(const std::string& dir, bool final_summary) {
  // summary.json is JSON (YAML is a superset): parse it and check its keys.
  YAML::Node summary;
  ASSERT_NO_THROW(summary = YAML::LoadFile(dir + "/summary.json")) << slurp(dir + "/summary.json");
  for (const char* key : {"scenario", "simulated_time_s", "wall_time_s", "steps", "nodes", "triangles",
                          "energy_balance_relative_error", "max_penetration_m", "crossings", "compartments", "passages",
                          "hinges", "members", "frames"})
    ASSERT_TRUE(summary[key].IsDefined()) << key;
  EXPECT_EQ(summary["scenario"].as<std::string>(), "tube_validation");
  EXPECT_EQ(summary["nodes"].as<int>(), 252);
  EXPECT_EQ(summary["triangles"].as<int>(), 480);
  for (const char* c : {"tube_0", "tube_1"})
    for (const char* key : {"final_pressure_pa", "final_temperature_k", "final_gas_mass_kg", "final_volume_m3"})
      EXPECT_TRUE(summary["compartments"][c][key].IsDefined()) << c << "." << key;
  EXPECT_TRUE(summary["passages"]["fold_passage"]["opened_at_s"].IsDefined());
  EXPECT_TRUE(summary["hinges"]["tube_hinge_0"]["initial_included_angle_deg"].IsDefined());
  EXPECT_TRUE(summary["members"]["tube"]["deployed_length_m"].IsDefined());
  EXPECT_TRUE(summary["members"]["tube"]["deployed_at_s"].IsDefined());
  for (const char* csv : {"compartments.csv", "hinges.csv", "energy.csv", "tips.csv", "contact.csv", "members.csv"})
    expectCompleteCsv(dir + "/" + csv);
  const int frames = expectValidSeries(dir, 252, 480);
  EXPECT_GE(frames, 1);
  // The simulated time is the steps' (state.time_s accumulates time_step_s): to the 10 printed
  // digits of each figure (5e-10 relative) plus the sum's round-off (steps ulp): 2e-9 relative.
  const double t = summary["simulated_time_s"].as<double>(), dt = summary["time_step_s"].as<double>();
  const long long steps = summary["steps"].as<long long>();
  EXPECT_NEAR(t, static_cast<double>(steps) * dt, 2e-9 * std::max(t, dt));
  if (!final_summary) return;
  EXPECT_EQ(summary["frames"].as<int>(), frames);
  const Csv energy = readCsv(dir + "/energy.csv");
  ASSERT_FALSE(energy.rows.empty());
  const size_t last = energy.rows.size() - 1;
  EXPECT_EQ(energy.at(last, "time_s"), t);
  EXPECT_EQ(energy.at(last, "balance_relative_error"), summary["energy_balance_relative_error"].as<double>());
  for (const char* column : {"kinetic_j", "strain_j", "contact_j", "external_work_j", "dissipated_j", "gas_internal_j"})
    EXPECT_EQ(energy.at(last, column), summary["energy"][column].as<double>()) << column;
  const Csv compartments = readCsv(dir + "/compartments.csv");
  ASSERT_GE(compartments.rows.size(), 2u);
  for (size_t r = compartments.rows.size() - 2; r < compartments.rows.size(); ++r) {
    const std::string name = compartments.rows[r][static_cast<size_t>(compartments.column("compartment"))];
    const YAML::Node c = summary["compartments"][name];
    ASSERT_TRUE(c.IsDefined()) << name;
    EXPECT_EQ(compartments.at(r, "time_s"), t);
    EXPECT_EQ(compartments.at(r, "pressure_pa"), c["final_pressure_pa"].as<double>()) << name;
    EXPECT_EQ(compartments.at(r, "gas_mass_kg"), c["final_gas_mass_kg"].as<double>()) << name;
    EXPECT_EQ(compartments.at(r, "volume_m3"), c["final_volume_m3"].as<double>()) << name;
  }
}

}  // namespace

// A 0.004 s run: every output, with the counts the recording rule gives (scheduledTimes():
// replayed from the summary's step count and time step, not read from the outputs), the run's
// length by session.finished()'s rule, and the DXF at the requested times.
TEST(DeploySim, ShortRunLeavesEveryOutput) {
  const std::string dir = tempDir("short");
  const double duration = 0.004, frame_interval = 0.001, history_interval = 0.0003;
  const pid_t pid = start({"--scenario", kScenario, "--out", dir, "--duration", "0.004", "--set", "output.frame_interval_s=0.001",
                           "--set", "output.history_interval_s=0.0003", "--set", "output.dxf_times_s=[0.0, 0.002]", "--quiet"},
                          dir + ".log");
  ASSERT_EQ(waitExit(pid), 0) << slurp(dir + ".log");
  expectValidOutputs(dir, true);
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["status"].as<std::string>(), "finished");
  const long long steps = summary["steps"].as<long long>();
  const double dt = summary["time_step_s"].as<double>(), t = summary["simulated_time_s"].as<double>();
  ASSERT_GT(dt, 0.0);
  // The run stops at the first step with t >= duration - dt / 2: |t - duration| <= dt / 2 (plus
  // the printed digits, 1e-9 dt).
  EXPECT_LE(std::abs(t - duration), 0.5 * dt * (1 + 1e-9));
  EXPECT_EQ(steps, std::llround(duration / dt));
  // Histories: one row per scheduled time in each CSV, one per compartment (2), hinge (1) or
  // member (1, a tube: one tip) in the per-item ones. The rows' times: the replay's n dt to the
  // printed digits (dt's 10 digits times n <= 3,000: below 2e-12 s; tolerance 1e-10 s).
  const std::vector<double> history = scheduledTimes(steps, dt, history_interval);
  const Csv energy = readCsv(dir + "/energy.csv");
  ASSERT_EQ(energy.rows.size(), history.size());
  for (size_t r = 0; r < history.size(); ++r) EXPECT_NEAR(energy.at(r, "time_s"), history[r], 1e-10) << "row " << r;
  EXPECT_EQ(readCsv(dir + "/contact.csv").rows.size(), history.size());
  EXPECT_EQ(readCsv(dir + "/compartments.csv").rows.size(), 2 * history.size());
  EXPECT_EQ(readCsv(dir + "/hinges.csv").rows.size(), history.size());
  EXPECT_EQ(readCsv(dir + "/members.csv").rows.size(), history.size());
  EXPECT_EQ(readCsv(dir + "/tips.csv").rows.size(), history.size());
  // Frames: the same rule with frame_interval; the .pvd's times are the replay's to its 6 printed
  // digits (5e-7 relative: below 3e-9 s here; tolerance dt / 100).
  const std::vector<double> frame_times = scheduledTimes(steps, dt, frame_interval);
  const std::string pvd = slurp(dir + "/deployment.pvd");
  const std::regex timestep("timestep=\"([^\"]+)\"");
  std::vector<double> listed;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), timestep); it != std::sregex_iterator(); ++it)
    listed.push_back(std::stod((*it)[1].str()));
  ASSERT_EQ(listed.size(), frame_times.size());
  for (size_t f = 0; f < listed.size(); ++f) EXPECT_NEAR(listed[f], frame_times[f], dt / 100) << "frame " << f;
  EXPECT_EQ(expectValidSeries(dir, 252, 480), static_cast<int>(frame_times.size()));
  // DXF: one file per requested time, at the first step reaching it, named with 4 decimals.
  size_t dxf_files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/dxf")) dxf_files += entry.path().extension() == ".dxf" ? 1 : 0;
  EXPECT_EQ(dxf_files, 2u);
  for (double requested : {0.0, 0.002}) {
    const double at = static_cast<double>(std::max(0LL, std::llround(std::ceil((requested - 1e-12) / dt)))) * dt;
    char name[64];
    std::snprintf(name, sizeof(name), "/dxf/config_t%.4f.dxf", at);
    ASSERT_TRUE(exists(dir + name)) << name;
    EXPECT_EQ(dxfFaces(slurp(dir + name)), 480u) << name;
  }
  // The contact lists' rebuilds: the first step builds both; every rebuild of the list rebuilds
  // its near list; at most two of each per step (the penalty's and the filter's ensure()).
  const long long rebuilds = summary["contact_list_rebuilds"].as<long long>();
  const long long near_rebuilds = summary["contact_near_list_rebuilds"].as<long long>();
  EXPECT_GE(rebuilds, 1);
  EXPECT_GE(near_rebuilds, rebuilds);
  EXPECT_LE(near_rebuilds, 2 * steps);
}

// The books close from the histories alone, with a row at every step (history_interval_s below
// dt): energy.csv's balance error is the balance of its own columns (state.hpp: E0 + W = K +
// U_strain + U_contact + D, the tube having no gravity or other potential), with E0 read from the
// first step's row (the energies at t = 0: at rest, no work yet); and each compartment's gas mass
// changes by the sum of its step-averaged net inflow x dt (gas_network.cpp: the RK4-weighted
// averages make that exact to round-off).
TEST(DeploySim, HistoriesCloseTheEnergyAndGasBooks) {
  const std::string dir = tempDir("books");
  const pid_t pid = start({"--scenario", kScenario, "--out", dir, "--duration", "0.002", "--set", "output.history_interval_s=1e-9",
                           "--set", "output.frame_interval_s=1", "--quiet"},
                          dir + ".log");
  ASSERT_EQ(waitExit(pid), 0) << slurp(dir + ".log");
  expectValidOutputs(dir, true);
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  const long long steps = summary["steps"].as<long long>();
  const double dt = summary["time_step_s"].as<double>();
  const Csv energy = readCsv(dir + "/energy.csv");
  ASSERT_EQ(energy.rows.size(), static_cast<size_t>(steps + 2));  // t = 0, every step, the final state again
  // Row 1: the first step's books, of t = 0: the start at rest (leapfrog K = 1/2 m v(-dt/2).v(dt/2)
  // = 0 exactly), no work or dissipation yet.
  EXPECT_EQ(energy.at(1, "kinetic_j"), 0.0);
  EXPECT_EQ(energy.at(1, "external_work_j"), 0.0);
  EXPECT_EQ(energy.at(1, "dissipated_j"), 0.0);
  const double e0 = energy.at(1, "strain_j") + energy.at(1, "contact_j");
  ASSERT_GT(e0, 0.0);  // the folded tube is strained
  // Each value has 10 printed digits (5e-11 relative, at most the scale each): the recomputed
  // relative error is within 7 x 5e-11 of the column's; tolerance 1e-9.
  double worst = 0.0, recomputed_last = 0.0;
  for (size_t r = 1; r < energy.rows.size(); ++r) {
    const double k = energy.at(r, "kinetic_j"), u = energy.at(r, "strain_j"), c = energy.at(r, "contact_j");
    const double w = energy.at(r, "external_work_j"), d = energy.at(r, "dissipated_j");
    const double scale = std::max({std::abs(e0) + std::abs(w), std::abs(k) + std::abs(u) + std::abs(c) + std::abs(d), 1e-30});
    const double recomputed = std::abs(k + u + c + d - e0 - w) / scale;
    EXPECT_NEAR(recomputed, energy.at(r, "balance_relative_error"), 1e-9) << "row " << r;
    worst = std::max(worst, recomputed);
    recomputed_last = recomputed;
  }
  EXPECT_NEAR(recomputed_last, summary["energy_balance_relative_error"].as<double>(), 1e-9);
  EXPECT_GT(energy.at(energy.rows.size() - 1, "external_work_j"), 0.0);  // the gas did work: the balance is not trivially 0
  std::printf("energy balance over %lld steps: worst relative error %.3e, final %.3e\n", steps, worst, recomputed_last);
  // Gas: per compartment, m(T) - m(0) against sum over the steps of dt (in - out). Round-off: each
  // printed value 5e-11 relative (dt: 5e-10), so a tolerance of 1e-9 x (the mass plus the summed
  // |flow| dt) covers it; a step's flow left out or counted twice, a flow in the wrong unit or
  // sign would miss by at least a step's change (1/200 of the total here). The inlet's flow is
  // nearly constant over these 0.002 s (choked), so this does not test the step averaging
  // (a flow shifted by one step passes too).
  const Csv compartments = readCsv(dir + "/compartments.csv");
  const int name_column = compartments.column("compartment");
  for (const std::string name : {"tube_0", "tube_1"}) {
    std::vector<size_t> rows;
    for (size_t r = 0; r < compartments.rows.size(); ++r)
      if (compartments.rows[r][static_cast<size_t>(name_column)] == name) rows.push_back(r);
    ASSERT_EQ(rows.size(), static_cast<size_t>(steps + 2)) << name;
    double inflow = 0.0, gross = 0.0;
    for (size_t i = 1; i + 1 < rows.size(); ++i) {  // every step's row (the last repeats the final state)
      const double net = compartments.at(rows[i], "mass_flow_in_kg_s") - compartments.at(rows[i], "mass_flow_out_kg_s");
      inflow += dt * net;
      gross += dt * (std::abs(compartments.at(rows[i], "mass_flow_in_kg_s")) + std::abs(compartments.at(rows[i], "mass_flow_out_kg_s")));
    }
    const double m0 = compartments.at(rows.front(), "gas_mass_kg"), m1 = compartments.at(rows.back(), "gas_mass_kg");
    std::printf("%s: gas mass %.6e -> %.6e kg, change %.6e kg, summed inflow %.6e kg\n", name.c_str(), m0, m1, m1 - m0, inflow);
    EXPECT_NEAR(m1 - m0, inflow, 1e-9 * (m1 + gross)) << name;
  }
}

class Interrupted : public ::testing::TestWithParam<int> {};

TEST_P(Interrupted, LeavesValidFiles) {
  const int sig = GetParam();
  const std::string dir = tempDir(sig == SIGINT ? "sigint" : "sigkill");
  const pid_t pid = start({"--scenario", kScenario, "--out", dir, "--duration", "5", "--set", "output.frame_interval_s=0.0005",
                           "--quiet"},
                          dir + ".log");
  // Wait until the run is well under way (a few frames written), then interrupt it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && !exists(dir + "/frames/frame_00003.vtp"))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (!exists(dir + "/frames/frame_00003.vtp")) {
    ::kill(pid, SIGKILL);
    waitExit(pid);
    FAIL() << "no fourth frame within 60 s\n" << slurp(dir + ".log");
  }
  ASSERT_EQ(::kill(pid, sig), 0);
  bool signalled = false;
  const int code = waitExit(pid, &signalled);
  if (sig == SIGINT) {
    EXPECT_EQ(code, 130) << slurp(dir + ".log");
    EXPECT_EQ(YAML::LoadFile(dir + "/summary.json")["status"].as<std::string>(), "interrupted");
  } else {
    EXPECT_TRUE(signalled);
  }
  expectValidOutputs(dir, sig == SIGINT);
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupted, ::testing::Values(SIGINT, SIGKILL));

TEST(DeploySim, BadScenarioExitsNonZeroNamingTheKey) {
  const std::string dir = tempDir("bad");
  const std::string bad = dir + "_bad.yaml";
  std::ofstream(bad) << slurp(kScenario) << "\nnot_a_key: 1\n";
  const pid_t pid = start({"--scenario", bad, "--out", dir}, dir + ".log");
  EXPECT_EQ(waitExit(pid), 2);
  const std::string log = slurp(dir + ".log");
  EXPECT_NE(log.find("not_a_key"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  const pid_t pid2 = start({"--scenario", kScenario, "--set", "members[0].section_radius_m=-1"}, dir + "2.log");
  EXPECT_EQ(waitExit(pid2), 2);
  EXPECT_NE(slurp(dir + "2.log").find("members[0].section_radius_m"), std::string::npos);
  const std::string garbage = dir + "_garbage.yaml";
  std::ofstream(garbage) << "{{{ this is : not yaml [";
  const pid_t pid3 = start({"--scenario", garbage}, dir + "3.log");
  EXPECT_EQ(waitExit(pid3), 2);
  EXPECT_NE(slurp(dir + "3.log").find(garbage), std::string::npos);
}

TEST(DeploySim, BackwardEulerEndToEnd) {
  // The antenna in backward-Euler steps from the command line: the summary's integrator block
  // and energy.csv's columns report them; the validation tube (a rigid tip body) refuses the
  // scheme with one line naming the key.
  const std::string dir = tempDir("implicit");
  const std::string antenna = std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml";
  const pid_t pid = start({"--scenario", antenna, "--out", dir, "--duration", "0.002", "--set", "integrator.scheme=implicit", "--quiet"},
                          dir + ".log");
  ASSERT_EQ(waitExit(pid), 0) << slurp(dir + ".log");
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["status"].as<std::string>(), "finished");
  const YAML::Node integrator = summary["integrator"];
  EXPECT_EQ(integrator["scheme"].as<std::string>(), "implicit");
  // Every step backward Euler, of h = time_step_s: the steps are the duration in steps of h (the
  // run ends within h / 2 of it), their time the simulated time (10 printed digits: 2e-9).
  const double h = summary["time_step_s"].as<double>(), t = summary["simulated_time_s"].as<double>();
  const int implicit_steps = integrator["implicit_steps"].as<int>();
  ASSERT_GT(h, 0.0);
  EXPECT_EQ(implicit_steps, std::lround(0.002 / h));
  EXPECT_EQ(summary["steps"].as<int>(), implicit_steps);
  EXPECT_LE(std::abs(t - 0.002), 0.5 * h * (1 + 1e-9));
  EXPECT_NEAR(integrator["implicit_time_s"].as<double>(), t, 2e-9 * t);
  EXPECT_EQ(integrator["explicit_steps"].as<int>(), 0);
  EXPECT_GE(integrator["jacobians"].as<int>(), 1);
  EXPECT_GE(summary["energy"]["numerical_dissipated_j"].as<double>(), 0.0);
  expectCompleteCsv(dir + "/energy.csv");
  // energy.csv: the t = 0 row (no step yet: implicit 0), then only backward-Euler rows, whose
  // numerical damping is a running total (never decreasing, never negative) ending at the
  // summary's figure.
  const Csv energy = readCsv(dir + "/energy.csv");
  ASSERT_GE(energy.rows.size(), 2u);
  ASSERT_GE(energy.column("numerical_dissipated_j"), 0);
  ASSERT_GE(energy.column("implicit"), 0);
  EXPECT_EQ(energy.at(0, "time_s"), 0.0);
  double previous = 0.0;
  for (size_t r = 1; r < energy.rows.size(); ++r) {
    EXPECT_EQ(energy.at(r, "implicit"), 1.0) << "row " << r;
    EXPECT_GE(energy.at(r, "numerical_dissipated_j"), previous) << "row " << r;
    previous = energy.at(r, "numerical_dissipated_j");
  }
  EXPECT_EQ(previous, summary["energy"]["numerical_dissipated_j"].as<double>());

  const pid_t tube = start({"--scenario", kScenario, "--set", "integrator.scheme=auto"}, dir + "_tube.log");
  EXPECT_EQ(waitExit(tube), 2);
  const std::string log = slurp(dir + "_tube.log");
  EXPECT_NE(log.find("integrator.scheme"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
}

// Issue 3: `deploy_sim --export-only` writes both configurations (VTK .vtp, DXF 3DFACE) and prints
// the fold table, then exits 0 without integrating (no summary.json).
TEST(DeploySim, ExportOnlyWritesBothConfigurationsAndTheFoldTable) {
  const std::string dir = tempDir("export");
  const pid_t pid = start({"--scenario", kScenario, "--out", dir, "--export-only"}, dir + ".log");
  ASSERT_EQ(waitExit(pid), 0) << slurp(dir + ".log");
  const std::string log = slurp(dir + ".log");
  for (const char* header : {"member", "nodes", "tris", "max|eps|", "rms eps", "max tens", "max prin", "min d [m]", "V_unstr"})
    EXPECT_NE(log.find(header), std::string::npos) << header << "\n" << log;
  // The tube's row: its name, 252 nodes, 480 triangles.
  EXPECT_TRUE(std::regex_search(log, std::regex("\\ntube +252 +480 "))) << log;
  for (const char* config : {"unstressed", "folded"}) {
    expectVtpCounts(slurp(dir + "/" + config + ".vtp"), 252, 480, config);
    EXPECT_EQ(dxfFaces(slurp(dir + "/" + config + ".dxf")), 480u) << config;
  }
  EXPECT_FALSE(exists(dir + "/summary.json"));
}
