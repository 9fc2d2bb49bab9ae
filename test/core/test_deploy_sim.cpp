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

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

namespace {

const std::string kScenario = std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml";

std::string tempDir(const std::string& name) {
  std::string dir = "/tmp/idp_test_deploy_sim_" + name + "_" + std::to_string(::getpid());
  std::string cmd = "rm -rf '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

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
pid_t start(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    FILE* out = std::freopen(log.c_str(), "w", stdout);
    (void)out;
    ::dup2(::fileno(stdout), 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(IDP_DEPLOY_SIM));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(IDP_DEPLOY_SIM, argv.data());
    std::_Exit(127);
  }
  return pid;
}

int waitExit(pid_t pid, bool* signalled = nullptr) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (signalled) *signalled = WIFSIGNALED(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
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

void expectValidOutputs(const std::string& dir) {
  // summary.json is JSON (YAML is a superset): parse it and check its keys.
  YAML::Node summary;
  ASSERT_NO_THROW(summary = YAML::LoadFile(dir + "/summary.json")) << slurp(dir + "/summary.json");
  for (const char* key : {"scenario", "simulated_time_s", "wall_time_s", "steps", "nodes", "triangles",
                          "energy_balance_relative_error", "max_penetration_m", "crossings", "compartments", "passages",
                          "hinges", "members"})
    EXPECT_TRUE(summary[key].IsDefined()) << key;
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
  EXPECT_GE(expectValidSeries(dir, 252, 480), 1);
}

}  // namespace

TEST(DeploySim, ShortRunLeavesEveryOutput) {
  const std::string dir = tempDir("short");
  const pid_t pid = start({"--scenario", kScenario, "--out", dir, "--duration", "0.004", "--set",
                           "output.frame_interval_s=0.001", "--set", "output.dxf_times_s=[0.0, 0.002]", "--quiet"},
                          dir + ".log");
  ASSERT_EQ(waitExit(pid), 0) << slurp(dir + ".log");
  expectValidOutputs(dir);
  // 0.004 s in frames every 0.001 s: t = 0, 0.001, ..., 0.004 (+ the final forced frame).
  const int frames = expectValidSeries(dir, 252, 480);
  EXPECT_GE(frames, 5);
  EXPECT_LE(frames, 7);
  size_t rows = 0;
  expectCompleteCsv(dir + "/compartments.csv", &rows);
  EXPECT_GT(rows, 4u);
  EXPECT_TRUE(exists(dir + "/dxf/config_t0.0000.dxf"));
  EXPECT_EQ(dxfFaces(slurp(dir + "/dxf/config_t0.0000.dxf")), 480u);
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["status"].as<std::string>(), "finished");
  EXPECT_NEAR(summary["simulated_time_s"].as<double>(), 0.004, 2e-5);
  // The contact lists' rebuilds: the first step builds both; every rebuild of the list rebuilds
  // its near list; at most two of each per step (the penalty's and the filter's ensure()).
  const long long steps = summary["steps"].as<long long>();
  const long long rebuilds = summary["contact_list_rebuilds"].as<long long>();
  const long long near_rebuilds = summary["contact_near_list_rebuilds"].as<long long>();
  EXPECT_GE(rebuilds, 1);
  EXPECT_GE(near_rebuilds, rebuilds);
  EXPECT_LE(near_rebuilds, 2 * steps);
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
  ASSERT_TRUE(exists(dir + "/frames/frame_00003.vtp")) << slurp(dir + ".log");
  ASSERT_EQ(::kill(pid, sig), 0);
  bool signalled = false;
  const int code = waitExit(pid, &signalled);
  if (sig == SIGINT) {
    EXPECT_EQ(code, 130) << slurp(dir + ".log");
    EXPECT_EQ(YAML::LoadFile(dir + "/summary.json")["status"].as<std::string>(), "interrupted");
  } else {
    EXPECT_TRUE(signalled);
  }
  expectValidOutputs(dir);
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
  EXPECT_GE(integrator["implicit_steps"].as<int>(), 5);  // 0.002 s in steps of 20 x 16.7 us
  EXPECT_EQ(integrator["explicit_steps"].as<int>(), 0);
  EXPECT_GE(integrator["jacobians"].as<int>(), 1);
  EXPECT_GE(summary["energy"]["numerical_dissipated_j"].as<double>(), 0.0);
  size_t rows = 0;
  expectCompleteCsv(dir + "/energy.csv", &rows);
  const std::string energy = slurp(dir + "/energy.csv");
  EXPECT_NE(energy.find("numerical_dissipated_j,implicit"), std::string::npos);
  EXPECT_NE(energy.find(",1\n"), std::string::npos) << "a row of a backward-Euler step";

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
