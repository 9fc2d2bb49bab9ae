// deployment_node with a bad scenario (missing key, negative radius, unknown fold pattern, not
// YAML at all, bad node parameter) exits non-zero before it starts, with a message naming the key.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "../core/child_process.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string shipped() { return slurp(std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml"); }

// Runs the node with `scenario_text` (written to a file) and extra args; returns the exit code
// and the node's output in *log.
int runNode(const std::string& name, const std::string& scenario_text, std::string* log,
            const std::vector<std::string>& extra = {}) {
  const std::string file = "/tmp/idp_bad_" + name + "_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(file) << scenario_text;
  const std::string out = file + ".log";
  std::vector<std::string> args = {"__name:=bad_" + name, "_scenario:=" + file};
  args.insert(args.end(), extra.begin(), extra.end());
  // A node that starts instead of refusing is killed after the wait (and fails the test).
  const int code = idp_test::waitChild(idp_test::startChild(IDP_DEPLOYMENT_NODE, args, out), 60.0);
  *log = slurp(out);
  return code;
}

void expectRefused(const std::string& name, const std::string& text, const std::string& key,
                   const std::vector<std::string>& extra = {}) {
  std::string log;
  const int code = runNode(name, text, &log, extra);
  EXPECT_NE(code, 0) << name << ": " << log;
  EXPECT_EQ(code, 2) << name << ": " << log;
  EXPECT_NE(log.find(key), std::string::npos) << name << " should name '" << key << "': " << log;
  // One line: the FATAL message (rosconsole may add nothing else for a failed start).
  size_t fatal_lines = 0;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) fatal_lines += line.find("configuration error") != std::string::npos;
  EXPECT_EQ(fatal_lines, 1u) << log;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

}  // namespace

TEST(NodeBadConfig, MissingKey) {
  expectRefused("missing", replaced(shipped(), "name: tube_validation\n", ""), "name");
}

TEST(NodeBadConfig, NegativeRadius) {
  expectRefused("radius", replaced(shipped(), "section_radius_m: 0.012", "section_radius_m: -0.012"),
                "members[0].section_radius_m");
}

TEST(NodeBadConfig, UnknownFoldPattern) {
  expectRefused("pattern", replaced(shipped(), "pattern: fold_in_half", "pattern: origami"), "members[0].fold.pattern");
}

TEST(NodeBadConfig, NotYamlAtAll) {
  expectRefused("garbage", "{{{ [[ this is : not yaml", "idp_bad_garbage");
}

TEST(NodeBadConfig, BadNodeParameter) {
  expectRefused("color", shipped(), "color_by", {"_color_by:=rainbow"});
}

// Wrong types (what roslaunch passes for rate:=abc, a bool for a number, a string for ~set):
// refused with the parameter's name, never silently replaced by the default.
TEST(NodeBadConfig, WrongTypeParameters) {
  expectRefused("rate_text", shipped(), "real_time_factor", {"_real_time_factor:=abc"});
  expectRefused("rate_bool", shipped(), "real_time_factor", {"_real_time_factor:=true"});
  expectRefused("autostart_int", shipped(), "autostart", {"_autostart:=3"});
  expectRefused("threads_double", shipped(), "threads", {"_threads:=1.5"});
  expectRefused("marker_text", shipped(), "marker_rate_hz", {"_marker_rate_hz:=fast"});
  expectRefused("set_string", shipped(), "set", {"_set:=integrator.duration_s=0.1"});
  expectRefused("clock_text", shipped(), "clock_period_s", {"_clock_period_s:=1ms"});
}

// A valve schedule above a valve's physical limit is a configuration error, naming the limit.
TEST(NodeBadConfig, ScheduleAboveTheValveLimit) {
  expectRefused("flow_limit",
                replaced(shipped(), "{time_s: 0.0, valve: inlet, action: open, value: 1.0}",
                         "{time_s: 0.0, valve: inlet, action: set_mass_flow, value: 1000.0}"),
                "valve_schedule[0].value");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_bad_config_test");
  return RUN_ALL_TESTS();
}
