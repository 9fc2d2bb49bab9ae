#pragma once
/// @file deployment_node.hpp
/// The thin node: a simulation thread steps the DeploymentSession at a real-time factor and
/// publishes /clock; wall timers publish markers, compartments, joint frames and status from a
/// snapshot; services and the command topic queue valve requests applied between steps.
/// The session is never touched by a ROS callback while it steps (no blocking of callbacks: they
/// only read the snapshot or queue requests).

#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "inflatable_deployment/ListValves.h"
#include "inflatable_deployment/SetValve.h"
#include "inflatable_deployment/ValveCommand.h"
#include "inflatable_deployment/core/session.hpp"
#include "inflatable_deployment/ros/node_params.hpp"

namespace inflatable_deployment {
namespace ros_interface {

class DeploymentNode {
 public:
  /// Builds the session from the scenario (throws core::ConfigError / core::NumericalError) and
  /// advertises every topic and service. Stepping starts with start().
  DeploymentNode(ros::NodeHandle nh, ros::NodeHandle private_nh, const NodeParams& params);
  ~DeploymentNode();
  DeploymentNode(const DeploymentNode&) = delete;
  DeploymentNode& operator=(const DeploymentNode&) = delete;

  void start();
  void stop();

 private:
  struct Snapshot {
    core::State state;
    double real_time_factor = 0.0;
    bool user_paused = false;
    std::string pause_reason;
  };

  void simulationLoop();
  void takeSnapshot(double real_time_factor);
  void publishMarkers(const ros::WallTimerEvent&);
  void publishState(const ros::WallTimerEvent&);

  bool onSetValve(SetValve::Request& req, SetValve::Response& res);
  bool onListValves(ListValves::Request& req, ListValves::Response& res);
  bool onPause(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onResume(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onReset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onStep(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void onValveCommand(const ValveCommand::ConstPtr& msg);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  NodeParams params_;
  std::unique_ptr<core::DeploymentSession> session_;

  ros::Publisher markers_pub_, compartments_pub_, status_pub_, clock_pub_, valves_pub_;
  std::vector<ros::Publisher> pressure_pubs_;
  ros::Subscriber valve_command_sub_;
  std::vector<ros::ServiceServer> services_;
  ros::WallTimer marker_timer_, state_timer_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;

  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> user_paused_{false};
  std::atomic<bool> reset_requested_{false};
  std::atomic<int> step_requests_{0};
  std::string end_reason_;              // simulation thread only

  mutable std::mutex snapshot_mutex_;
  Snapshot snapshot_;
  bool snapshot_valid_ = false;
};

}  // namespace ros_interface
}  // namespace inflatable_deployment
