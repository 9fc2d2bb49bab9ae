// rostest of deployment_node on the validation tube: markers pass rviz's checks and match the
// simulator state, hinge frames are on tf and move, valve services change the gas inflow, bad
// requests are refused while the run goes on, and 1,000 streamed commands arrive in order.
// The tests share one node (launched paused at t = 0) but not its history: each starts from the
// folded start, paused, by ~pause and ~reset (which answer once done), so any order passes, and
// every wait is for a condition with a timeout, never a fixed sleep.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <boost/shared_ptr.hpp>
#include <functional>

#include "inflatable_deployment/CompartmentStateArray.h"
#include "inflatable_deployment/DeploymentStatus.h"
#include "inflatable_deployment/ListValves.h"
#include "inflatable_deployment/SetValve.h"
#include "inflatable_deployment/ValveCommand.h"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"
#include "inflatable_deployment/ros/conversions.hpp"
#include <visualization_msgs/MarkerArray.h>

using namespace inflatable_deployment;

namespace {

// Waits up to `timeout` wall seconds for a message on `topic` satisfying `accept`.
template <typename M>
boost::shared_ptr<const M> waitFor(const std::string& topic, double timeout,
                                   std::function<bool(const M&)> accept = [](const M&) { return true; }) {
  ros::NodeHandle nh;
  boost::shared_ptr<const M> result;
  ros::Subscriber sub = nh.subscribe<M>(topic, 10, [&](const boost::shared_ptr<const M>& msg) {
    if (!result && accept(*msg)) result = msg;
  });
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (!result && ros::WallTime::now() < end && ros::ok()) ros::WallDuration(0.01).sleep();
  return result;
}

bool trigger(const std::string& name) {
  std_srvs::Trigger srv;
  return ros::service::waitForService(name, ros::Duration(30.0)) && ros::service::call(name, srv) && srv.response.success;
}

SetValve::Response setValve(const std::string& valve, int kind, double value) {
  SetValve srv;
  srv.request.valve = valve;
  srv.request.kind = static_cast<uint8_t>(kind);
  srv.request.value = value;
  EXPECT_TRUE(ros::service::waitForService("/deployment/set_valve", ros::Duration(30.0)));
  EXPECT_TRUE(ros::service::call("/deployment/set_valve", srv));
  return srv.response;
}

// The node paused at the folded start, t = 0 (every test starts here).
void pausedAtStart() {
  ASSERT_TRUE(trigger("/deployment/pause"));
  ASSERT_TRUE(trigger("/deployment/reset"));
  auto s = waitFor<DeploymentStatus>("/deployment/status", 60.0, [](const DeploymentStatus& m) { return m.paused && m.steps == 0; });
  ASSERT_TRUE(s) << "no paused status at t = 0 after ~pause and ~reset";
}

core::Scenario testScenario() {
  return core::loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml",
                                {core::parseOverride("integrator.duration_s=0.05"), core::parseOverride("integrator.threads=1")});
}

}  // namespace

TEST(NodeInterface, MarkersPassRvizChecksAndMatchTheFoldedState) {
  // Paused at t = 0: the markers must be the folded mesh of the same scenario.
  pausedAtStart();
  core::DeploymentSession session(testScenario());
  const core::Model& model = session.model();
  auto markers = waitFor<visualization_msgs::MarkerArray>("/deployment/markers", 60.0, [](const visualization_msgs::MarkerArray& a) {
    return !a.markers.empty() && a.markers.front().header.stamp.toSec() == 0.0;
  });
  ASSERT_TRUE(markers) << "no MarkerArray on /deployment/markers";
  int meshes = 0;
  for (const auto& m : markers->markers) {
    EXPECT_DOUBLE_EQ(m.pose.orientation.w, 1.0);
    EXPECT_DOUBLE_EQ(m.pose.orientation.x, 0.0);
    EXPECT_DOUBLE_EQ(m.pose.orientation.y, 0.0);
    EXPECT_DOUBLE_EQ(m.pose.orientation.z, 0.0);
    EXPECT_EQ(m.header.frame_id, "deployment_base");
    if (m.type != visualization_msgs::Marker::TRIANGLE_LIST) continue;
    ++meshes;
    EXPECT_DOUBLE_EQ(m.scale.x, 1.0);
    EXPECT_DOUBLE_EQ(m.scale.y, 1.0);
    EXPECT_DOUBLE_EQ(m.scale.z, 1.0);
    ASSERT_EQ(m.points.size() % 3, 0u);
    EXPECT_TRUE(m.colors.empty() || m.colors.size() == m.points.size() || m.colors.size() * 3 == m.points.size());
    const core::MemberMesh& member = model.assembly.members.at(static_cast<size_t>(m.id));
    ASSERT_EQ(m.points.size(), static_cast<size_t>(member.num_triangles) * 3);
    for (int t = 0; t < member.num_triangles; ++t) {
      for (int k = 0; k < 3; ++k) {
        const int node = model.assembly.triangles(k, member.first_triangle + t);
        const auto& p = m.points[static_cast<size_t>(3 * t + k)];
        EXPECT_NEAR(p.x, session.state().node_position(0, node), 1e-12);
        EXPECT_NEAR(p.y, session.state().node_position(1, node), 1e-12);
        EXPECT_NEAR(p.z, session.state().node_position(2, node), 1e-12);
      }
    }
  }
  EXPECT_EQ(meshes, static_cast<int>(model.assembly.members.size()));
}

TEST(NodeInterface, BadValveRequestsAreRefusedWithAMessage) {
  for (const auto& bad : std::vector<std::tuple<std::string, int, double>>{
           {"no_such_valve", 0, 0.5}, {"inlet", 0, 1.5}, {"inlet", 0, -0.1}, {"inlet", 1, -1e-5}, {"inlet", 2, -5.0}, {"inlet", 7, 1.0}}) {
    const auto res = setValve(std::get<0>(bad), std::get<1>(bad), std::get<2>(bad));
    EXPECT_FALSE(res.success) << std::get<0>(bad) << " kind " << std::get<1>(bad) << " value " << std::get<2>(bad);
    EXPECT_FALSE(res.message.empty());
  }
  ListValves list;
  ASSERT_TRUE(ros::service::call("/deployment/list_valves", list));
  ASSERT_EQ(list.response.valves.size(), 1u);
  EXPECT_EQ(list.response.valves[0].name, "inlet");
}

TEST(NodeInterface, StepWhilePausedAdvancesTime) {
  pausedAtStart();
  auto before = waitFor<DeploymentStatus>("/deployment/status", 30.0);
  ASSERT_TRUE(before);
  EXPECT_TRUE(before->paused);
  ASSERT_TRUE(trigger("/deployment/step"));
  auto after = waitFor<DeploymentStatus>("/deployment/status", 30.0,
                                         [&](const DeploymentStatus& s) { return s.steps > before->steps; });
  ASSERT_TRUE(after) << "a ~step call did not advance the run";
  EXPECT_EQ(after->steps, before->steps + 1);
}

TEST(NodeInterface, ValveServiceChangesTheInflowAndHingeFramesMove) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  // An imposed mass flow into the bottom compartment.
  const double flow = 2.0e-5;  // [kg/s]
  pausedAtStart();
  const auto ok = setValve("inlet", 1, flow);
  EXPECT_TRUE(ok.success) << ok.message;
  ASSERT_TRUE(trigger("/deployment/resume"));
  auto compartments = waitFor<CompartmentStateArray>("/deployment/compartments", 60.0, [&](const CompartmentStateArray& a) {
    return !a.compartments.empty() && std::abs(a.compartments[0].mass_flow_in - flow) < 1e-9;
  });
  ASSERT_TRUE(compartments) << "the pressure topic never showed the commanded inflow";
  EXPECT_EQ(compartments->compartments[0].name, "tube_0");
  auto first = waitFor<DeploymentStatus>("/deployment/status", 30.0);
  ASSERT_TRUE(first);
  // Every hinge frame resolves at a published time.
  for (const auto& name : first->hinge_names) {
    std::string error;
    EXPECT_TRUE(buffer.canTransform("deployment_base", name, ros::Time(0), ros::Duration(5.0), &error)) << name << ": " << error;
  }
  const auto t0 = buffer.lookupTransform("deployment_base", "tube_hinge_0", ros::Time(0));
  // The bad requests above did not stop the run: time goes on and the hinge moves.
  auto later = waitFor<DeploymentStatus>("/deployment/status", 120.0,
                                         [&](const DeploymentStatus& s) { return s.sim_time > first->sim_time + 0.01 || s.paused; });
  ASSERT_TRUE(later);
  EXPECT_GT(later->sim_time, first->sim_time);
  // The listener has a later transform than t0 (wait for it, bounded).
  geometry_msgs::TransformStamped t1 = t0;
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60.0);
  while (t1.header.stamp <= t0.header.stamp && ros::WallTime::now() < until) {
    ros::WallDuration(0.01).sleep();
    t1 = buffer.lookupTransform("deployment_base", "tube_hinge_0", ros::Time(0));
  }
  EXPECT_GT(t1.header.stamp.toSec(), t0.header.stamp.toSec());
  const double moved = std::hypot(std::hypot(t1.transform.translation.x - t0.transform.translation.x,
                                             t1.transform.translation.y - t0.transform.translation.y),
                                  t1.transform.translation.z - t0.transform.translation.z);
  EXPECT_GT(moved, 1e-6) << "the hinge frame did not move while the tube inflates";
}

TEST(NodeInterface, ThousandStreamedCommandsAreAppliedInOrder) {
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<ValveCommand>("/deployment/valve_commands", 2000);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < end) ros::WallDuration(0.01).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u);
  // A live run (not at its end) from t = 0, with the counters at 0 after the reset.
  pausedAtStart();
  ASSERT_TRUE(trigger("/deployment/resume"));
  for (int i = 1000; i >= 1; --i) {  // decreasing: only in-order application ends at 0.001
    ValveCommand c;
    c.valve = "inlet";
    c.kind = ValveCommand::OPEN_FRACTION;
    c.value = i / 1000.0;
    pub.publish(c);
  }
  auto after = waitFor<DeploymentStatus>("/deployment/status", 60.0, [&](const DeploymentStatus& s) {
    return s.valve_requests_applied >= 1000;
  });
  ASSERT_TRUE(after) << "not every streamed command was applied";
  EXPECT_EQ(after->valve_requests_applied, 1000u);
  EXPECT_EQ(after->valve_requests_rejected, 0u);
  ListValves list;
  ASSERT_TRUE(ros::service::call("/deployment/list_valves", list));
  ASSERT_EQ(list.response.valves.size(), 1u);
  // In order: the last one received (fraction 0.001) is the one in force.
  EXPECT_DOUBLE_EQ(list.response.valves[0].open_fraction, 0.001);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_interface_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  ros::shutdown();
  return result;
}
