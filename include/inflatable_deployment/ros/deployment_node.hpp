#pragma once
/// @file deployment_node.hpp
/// The thin node: a simulation thread steps the DeploymentSession at a real-time factor and
/// publishes /clock; wall timers publish markers, compartments, joint frames and status from a
/// snapshot; services and the command topic queue valve requests applied between steps.
/// The session is never touched by a ROS callback while it steps: callbacks read the snapshot or
/// queue requests. ~pause, ~step and ~reset wait (at most 1 s) for the simulation thread to act on
/// them, so that their answer and every later message show the state it left.
///
/// Phases of the simulation thread: running; paused (by ~pause, or waiting for ~resume with
/// autostart false), where ~step advances one step; guard-paused (a numerical-guard diagnostic:
/// only ~reset continues); finished (integrator.duration_s reached, with stop_at_end): the final
/// state is held and /clock keeps advancing at the pacing rate, so sim-time clients never block;
/// valve requests are refused until ~reset. ~reset drops queued requests and restarts the counters.

#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <condition_variable>
#include <future>
#include <memory>
#include <mutex>
#include <functional>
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
  enum class Phase { Running = 0, GuardPaused = 1, Finished = 2 };
  struct Snapshot {
    core::State state;
    double real_time_factor = 0.0;   ///< achieved over the last second of wall time [-]
    bool user_paused = false;
    Phase phase = Phase::Running;
    std::string pause_reason;        ///< "" while running
    std::string warning;             ///< e.g. slower than the requested rate
    unsigned long long requests_applied = 0, requests_rejected = 0;
    unsigned long long sequence = 0; ///< counts snapshots (services wait for a newer one)
    unsigned long long resets = 0;   ///< resets completed
  };

  void simulationLoop();
  /// Copies the session's state and the thread's phase into the snapshot (simulation thread only).
  void takeSnapshot(double real_time_factor);
  /// The pause reason of the present phase ("" while running; simulation thread).
  std::string pauseReason() const;
  /// The snapshot's pause reason (any thread).
  std::string pauseReasonForServices() const;
  /// "" while valve requests are taken, else why not ("refused: " and the end or guard reason).
  std::string closedForRequests() const;
  /// Waits up to `timeout_s` of wall time until `done(snapshot)` holds; true if it did.
  bool waitForSnapshot(const std::function<bool(const Snapshot&)>& done, double timeout_s);
  /// The stamp of published state: the state's time, or the advancing hold clock once finished.
  ros::Time stampOf(const Snapshot& snapshot) const;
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
  std::future<void> thread_done_;         ///< ready when simulationLoop() returns
  std::atomic<bool> running_{false};
  std::atomic<bool> user_paused_{false};
  std::atomic<bool> reset_requested_{false};
  std::atomic<int> step_requests_{0};
  std::atomic<int> phase_{static_cast<int>(Phase::Running)};  ///< Phase, written by the simulation thread
  std::atomic<double> hold_clock_s_{0.0}; ///< /clock while finished [s]
  std::atomic<double> final_time_s_{0.0}; ///< sim time at the end [s]
  std::string warning_;                   ///< simulation thread only (copied into the snapshot)

  mutable std::mutex snapshot_mutex_;
  std::condition_variable snapshot_cv_;
  Snapshot snapshot_;
  bool snapshot_valid_ = false;
};

}  // namespace ros_interface
}  // namespace inflatable_deployment
