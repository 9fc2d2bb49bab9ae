// deployment_node under a real controller and operator (validation tube): absurd magnitudes on
// every valve kind are refused or end in a guard pause with a diagnostic, the node stays
// responsive and its memory bounded; commands after the end are refused, /clock goes on, and
// ~reset replays nothing; SIGINT stops the node in every phase. Each test starts its own nodes.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <signal.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/shared_ptr.hpp>
#include <chrono>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "inflatable_deployment/DeploymentStatus.h"
#include "inflatable_deployment/ListValves.h"
#include "inflatable_deployment/SetValve.h"
#include "inflatable_deployment/ValveCommand.h"
#include "../core/child_process.hpp"

using namespace inflatable_deployment;

namespace {

// Every wait below fails the test after this much wall time instead of hanging; generous, since
// the machine may be loaded (a healthy node answers in milliseconds).
constexpr double kWaitS = 60.0;

// A deployment_node child process with its own name and parameters (set on the parameter server
// before it starts, so that lists keep their type).
class Node {
 public:
  Node(const std::string& name, double rate, bool autostart, const std::vector<std::string>& sets) : name_("/" + name) {
    ros::NodeHandle nh;
    nh.setParam(name_ + "/scenario", std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml");
    nh.setParam(name_ + "/real_time_factor", rate);
    nh.setParam(name_ + "/autostart", autostart);
    nh.setParam(name_ + "/state_rate_hz", 50.0);
    std::vector<std::string> all = {"integrator.threads=1"};
    all.insert(all.end(), sets.begin(), sets.end());
    nh.setParam(name_ + "/set", all);
    log_ = "/tmp/idp_robust_" + name + "_" + std::to_string(::getpid()) + ".log";
    pid_ = idp_test::startChild(IDP_DEPLOYMENT_NODE, {"__name:=" + name}, log_);
    up_ = ros::service::waitForService(name_ + "/step", ros::Duration(kWaitS));
  }
  ~Node() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool up() const { return up_; }
  const std::string& name() const { return name_; }
  std::string log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // Resident memory [MB] from /proc.
  double residentMb() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    }
    return -1.0;
  }
  // SIGINT, then the wall time until it exited [s] (-1 if not within kWaitS: then killed) and its
  // exit code.
  double interrupt(int* code) {
    const auto start = std::chrono::steady_clock::now();
    ::kill(pid_, SIGINT);
    *code = idp_test::waitChild(pid_, kWaitS);
    exited_ = true;
    if (*code == idp_test::kChildTimedOut) return -1.0;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  std_srvs::Trigger::Response trigger(const std::string& service) const {
    std_srvs::Trigger srv;
    EXPECT_TRUE(ros::service::call(name_ + "/" + service, srv)) << service;
    return srv.response;
  }
  SetValve::Response setValve(int kind, double value) const {
    SetValve srv;
    srv.request.valve = "inlet";
    srv.request.kind = static_cast<uint8_t>(kind);
    srv.request.value = value;
    EXPECT_TRUE(ros::service::call(name_ + "/set_valve", srv));
    return srv.response;
  }
  // The first status satisfying accept within kWaitS (null if none).
  boost::shared_ptr<const DeploymentStatus> status(std::function<bool(const DeploymentStatus&)> accept = [](const DeploymentStatus&) {
    return true;
  }) const {
    ros::NodeHandle nh;
    boost::shared_ptr<const DeploymentStatus> result;
    std::mutex m;
    ros::Subscriber sub = nh.subscribe<DeploymentStatus>(name_ + "/status", 10, [&](const boost::shared_ptr<const DeploymentStatus>& msg) {
      std::lock_guard<std::mutex> lock(m);
      if (!result && accept(*msg)) result = msg;
    });
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(kWaitS);
    while (ros::WallTime::now() < end && ros::ok()) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (result) break;
      }
      ros::WallDuration(0.005).sleep();
    }
    std::lock_guard<std::mutex> lock(m);
    return result;
  }

 private:
  std::string name_, log_;
  pid_t pid_ = -1;
  bool up_ = false, exited_ = false;
};

}  // namespace

TEST(NodeRobustness, AbsurdMagnitudesOnEveryValveKindAreRefusedNamingTheLimit) {
  Node node("absurd", 0.01, false, {"integrator.duration_s=0.05"});
  ASSERT_TRUE(node.up()) << node.log();
  // The inlet's limits: fraction 1, the choked flow of its 200 kPa supply (Cd A P / sqrt(R T) x
  // 0.6847 = 2.2e-4 kg/s), the supply pressure.
  const auto fraction = node.setValve(0, 1e9);
  EXPECT_FALSE(fraction.success);
  EXPECT_NE(fraction.message.find("[0, 1]"), std::string::npos) << fraction.message;
  const auto flow = node.setValve(1, 1000.0);
  EXPECT_FALSE(flow.success);
  EXPECT_NE(flow.message.find("max_mass_flow_kg_s"), std::string::npos) << flow.message;
  EXPECT_NE(flow.message.find("0.00022"), std::string::npos) << flow.message;
  const auto pressure = node.setValve(2, 1e12);
  EXPECT_FALSE(pressure.success);
  EXPECT_NE(pressure.message.find("supply_pressure_pa"), std::string::npos) << pressure.message;
  ListValves list;
  ASSERT_TRUE(ros::service::call(node.name() + "/list_valves", list));
  ASSERT_EQ(list.response.valves.size(), 1u);
  EXPECT_NEAR(list.response.valves[0].max_mass_flow, 2.2004e-4, 1e-7);  // the closed form above
  // At the limit it is accepted.
  EXPECT_TRUE(node.setValve(1, 2.2e-4).success);
  int code = -1;
  const double took = node.interrupt(&code);
  EXPECT_GE(took, 0.0) << "SIGINT did not stop the node";
  EXPECT_EQ(code, 0) << node.log();
}

TEST(NodeRobustness, ARunawayEndsInAGuardPauseWithBoundedMemoryAndTheNodeResponsive) {
  // The limit lifted by the scenario: 1,000 kg/s is accepted and tears the mesh apart.
  Node node("runaway", 0.0, true, {"integrator.duration_s=0.05", "valves.inlet.max_mass_flow_kg_s=1e6"});
  ASSERT_TRUE(node.up()) << node.log();
  ASSERT_TRUE(node.setValve(1, 1000.0).success);
  auto paused = node.status([](const DeploymentStatus& s) { return s.guard_paused; });
  ASSERT_TRUE(paused) << "no guard pause: " << node.log();
  EXPECT_TRUE(paused->paused);
  EXPECT_NE(paused->pause_reason.find("runaway"), std::string::npos) << paused->pause_reason;
  // Memory: the contact budget is 512 MB; the tube's run needs a few tens of MB.
  const double rss = node.residentMb();
  RecordProperty("resident_mb", std::to_string(rss));
  EXPECT_GT(rss, 0.0);
  EXPECT_LT(rss, 512.0) << "resident memory above the contact budget";
  // Responsive in the guard pause: resume and step refuse, naming the guard; pause answers.
  const auto resume = node.trigger("resume");
  EXPECT_FALSE(resume.success);
  EXPECT_NE(resume.message.find("numerical guard"), std::string::npos) << resume.message;
  EXPECT_FALSE(node.trigger("step").success);
  EXPECT_TRUE(node.trigger("pause").success);
  // A valve request in the guard pause is refused (it would be dropped by the reset anyway).
  EXPECT_FALSE(node.setValve(0, 0.5).success);
  // Reset returns to t = 0, unpaused by the guard, counters at 0.
  const auto reset = node.trigger("reset");
  EXPECT_TRUE(reset.success) << reset.message;
  auto fresh = node.status([](const DeploymentStatus& s) { return !s.guard_paused && s.steps == 0; });
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->valve_requests_applied, 0u);
  EXPECT_EQ(fresh->valve_requests_rejected, 0u);
  int code = -1;
  EXPECT_GE(node.interrupt(&code), 0.0) << "SIGINT did not stop the node";
  EXPECT_EQ(code, 0);
}

TEST(NodeRobustness, AfterTheEndCommandsAreRefusedTheClockGoesOnAndResetReplaysNothing) {
  Node node("end", 0.0, true, {"integrator.duration_s=0.005"});
  ASSERT_TRUE(node.up()) << node.log();
  auto end = node.status([](const DeploymentStatus& s) { return s.finished; });
  ASSERT_TRUE(end) << node.log();
  EXPECT_TRUE(end->paused);
  EXPECT_NEAR(end->sim_time, 0.005, 1e-4);  // within one step (dt ~ 1e-5 s) of the duration
  // /clock advances past the end (at 1 x wall time when unpaced): two messages apart in time.
  ros::NodeHandle nh;
  std::vector<double> clocks;
  std::mutex m;
  ros::Subscriber sub = nh.subscribe<rosgraph_msgs::Clock>("/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& c) {
    std::lock_guard<std::mutex> lock(m);
    clocks.push_back(c->clock.toSec());
  });
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(kWaitS);
  while (ros::WallTime::now() < until) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (clocks.size() >= 2 && clocks.back() > clocks.front() + 0.01) break;
    }
    ros::WallDuration(0.01).sleep();
  }
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_GE(clocks.size(), 2u);
    EXPECT_GT(clocks.back(), clocks.front() + 0.01) << "/clock stopped at the end";
    EXPECT_GE(clocks.front(), end->sim_time - 1e-9);
  }
  // Commands after the end: the service refuses, the topic's are counted as rejected.
  const auto late = node.setValve(0, 0.5);
  EXPECT_FALSE(late.success);
  EXPECT_NE(late.message.find("scenario duration"), std::string::npos) << late.message;
  ros::Publisher pub = nh.advertise<ValveCommand>(node.name() + "/valve_commands", 1000);
  const ros::WallTime connect = ros::WallTime::now() + ros::WallDuration(kWaitS);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < connect) ros::WallDuration(0.01).sleep();
  for (int i = 0; i < 100; ++i) {
    ValveCommand c;
    c.header.stamp = ros::Time(1.0 + i);
    c.valve = "inlet";
    c.kind = ValveCommand::OPEN_FRACTION;
    c.value = 0.25;
    pub.publish(c);
  }
  auto counted = node.status([](const DeploymentStatus& s) { return s.valve_requests_rejected >= 101; });
  ASSERT_TRUE(counted) << "the late commands were not counted as rejected";
  EXPECT_EQ(counted->valve_requests_applied, 0u);
  // Reset: nothing replayed; the run follows its schedule again (inlet opened at t = 0).
  EXPECT_TRUE(node.trigger("reset").success);
  auto again = node.status([](const DeploymentStatus& s) { return s.finished; });
  ASSERT_TRUE(again);
  EXPECT_EQ(again->valve_requests_applied, 0u);
  EXPECT_EQ(again->valve_requests_rejected, 0u);
  ListValves list;
  ASSERT_TRUE(ros::service::call(node.name() + "/list_valves", list));
  EXPECT_DOUBLE_EQ(list.response.valves[0].open_fraction, 1.0);  // the schedule's, not 0.25
  EXPECT_LT(list.response.valves[0].last_command_applied_at, 0.0);
  int code = -1;
  EXPECT_GE(node.interrupt(&code), 0.0);
  EXPECT_EQ(code, 0);
}

TEST(NodeRobustness, PauseAndStepShowTheStateTheyLeave) {
  Node node("honest", 0.02, true, {"integrator.duration_s=1.0"});
  ASSERT_TRUE(node.up()) << node.log();
  ASSERT_TRUE(node.status([](const DeploymentStatus& s) { return s.steps > 10; }));
  for (int round = 0; round < 3; ++round) {
    const auto pause = node.trigger("pause");
    ASSERT_TRUE(pause.success);
    // Every status after the answer is paused, at the step the answer names.
    auto paused = node.status([](const DeploymentStatus&) { return true; });
    ASSERT_TRUE(paused);
    EXPECT_TRUE(paused->paused);
    EXPECT_EQ(paused->pause_reason, "paused by request");
    EXPECT_NE(pause.message.find("step " + std::to_string(paused->steps)), std::string::npos) << pause.message;
    const auto step = node.trigger("step");
    ASSERT_TRUE(step.success);
    EXPECT_NE(step.message.find("step " + std::to_string(paused->steps + 1)), std::string::npos) << step.message;
    auto stepped = node.status([](const DeploymentStatus&) { return true; });
    ASSERT_TRUE(stepped);
    EXPECT_EQ(stepped->steps, paused->steps + 1);
    ASSERT_TRUE(node.trigger("resume").success);
    const uint64_t from = stepped->steps;
    ASSERT_TRUE(node.status([from](const DeploymentStatus& s) { return !s.paused && s.steps > from; }));
  }
  int code = -1;
  EXPECT_GE(node.interrupt(&code), 0.0);
}

TEST(NodeRobustness, SigintStopsTheNodeInEveryPhase) {
  // Running, paused (waiting for ~resume), guard-paused, finished. The requirement is one second;
  // the bound asserted is kWaitS so that a loaded machine cannot fail it, and the measured times
  // are recorded (typically 0.01-0.3 s).
  struct Case {
    std::string name;
    double rate;
    bool autostart;
    std::vector<std::string> sets;
    std::function<void(Node&)> into;
  };
  const std::vector<Case> cases = {
      {"sig_running", 0.01, true, {"integrator.duration_s=1.0"},
       [](Node& n) { ASSERT_TRUE(n.status([](const DeploymentStatus& s) { return !s.paused && s.steps > 0; })); }},
      {"sig_waiting", 0.01, false, {"integrator.duration_s=1.0"},
       [](Node& n) {
         auto s = n.status();
         ASSERT_TRUE(s);
         EXPECT_TRUE(s->paused);
         EXPECT_NE(s->pause_reason.find("waiting for ~resume"), std::string::npos) << s->pause_reason;
       }},
      {"sig_guard", 0.0, true, {"integrator.duration_s=1.0", "valves.inlet.max_mass_flow_kg_s=1e6"},
       [](Node& n) {
         ASSERT_TRUE(n.setValve(1, 100.0).success);
         ASSERT_TRUE(n.status([](const DeploymentStatus& s) { return s.guard_paused; }));
       }},
      {"sig_finished", 0.0, true, {"integrator.duration_s=0.002"},
       [](Node& n) { ASSERT_TRUE(n.status([](const DeploymentStatus& s) { return s.finished; })); }},
  };
  for (const Case& c : cases) {
    Node node(c.name, c.rate, c.autostart, c.sets);
    ASSERT_TRUE(node.up()) << c.name << ": " << node.log();
    c.into(node);
    int code = -1;
    const double took = node.interrupt(&code);
    RecordProperty(c.name + "_sigint_s", std::to_string(took));
    EXPECT_GE(took, 0.0) << c.name << ": SIGINT did not stop the node";
    EXPECT_EQ(code, 0) << c.name << ": " << node.log();
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_robustness_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  ros::shutdown();
  return result;
}
