#include "inflatable_deployment/ros/deployment_node.hpp"

#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>

#include <chrono>
#include <deque>

#include "inflatable_deployment/DeploymentStatus.h"
#include "inflatable_deployment/ros/conversions.hpp"

namespace inflatable_deployment {
namespace ros_interface {

namespace {
using WallClock = std::chrono::steady_clock;

double seconds(WallClock::duration d) { return std::chrono::duration<double>(d).count(); }

core::Scenario loadForNode(const NodeParams& params) {
  core::Scenario scenario = core::loadScenarioFile(params.scenario_path, params.overrides);
  if (params.threads >= 0) {
    scenario.integrator.threads = params.threads;
    scenario.validate();
  }
  return scenario;
}
}  // namespace

DeploymentNode::DeploymentNode(ros::NodeHandle nh, ros::NodeHandle private_nh, const NodeParams& params)
    : nh_(nh), pnh_(private_nh), params_(params) {
  session_ = std::make_unique<core::DeploymentSession>(loadForNode(params_));
  const core::Model& model = session_->model();

  // Topics (private namespace, so two nodes can run side by side).
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 2);
  compartments_pub_ = pnh_.advertise<CompartmentStateArray>("compartments", 20);
  valves_pub_ = pnh_.advertise<ValveState>("valve_states", 20);
  status_pub_ = pnh_.advertise<DeploymentStatus>("status", 10);
  if (params_.publish_clock) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 100);
  for (const auto& c : model.assembly.compartments)
    pressure_pubs_.push_back(pnh_.advertise<std_msgs::Float64>("pressure/" + frameName(c.name), 20));
  valve_command_sub_ = pnh_.subscribe("valve_commands", 2000, &DeploymentNode::onValveCommand, this);

  services_.push_back(pnh_.advertiseService("set_valve", &DeploymentNode::onSetValve, this));
  services_.push_back(pnh_.advertiseService("list_valves", &DeploymentNode::onListValves, this));
  services_.push_back(pnh_.advertiseService("pause", &DeploymentNode::onPause, this));
  services_.push_back(pnh_.advertiseService("resume", &DeploymentNode::onResume, this));
  services_.push_back(pnh_.advertiseService("reset", &DeploymentNode::onReset, this));
  services_.push_back(pnh_.advertiseService("step", &DeploymentNode::onStep, this));

  // The fixed base frame under the world frame.
  geometry_msgs::TransformStamped base;
  base.header.stamp = ros::Time(0.0);
  base.header.frame_id = params_.world_frame;
  base.child_frame_id = params_.base_frame;
  base.transform.rotation.w = 1.0;
  static_broadcaster_.sendTransform(base);

  user_paused_ = !params_.autostart;
  takeSnapshot(0.0);
  marker_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.marker_rate_hz), &DeploymentNode::publishMarkers, this);
  state_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.state_rate_hz), &DeploymentNode::publishState, this);
  ROS_INFO("deployment_node: scenario '%s', %d nodes, %d triangles, %zu compartments, dt %.3g s (limit %.3g s)",
           model.scenario.name.c_str(), model.numNodes(), model.assembly.numTriangles(), model.assembly.compartments.size(),
           session_->timeStep(), session_->stableTimeStep());
}

DeploymentNode::~DeploymentNode() { stop(); }

void DeploymentNode::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread(&DeploymentNode::simulationLoop, this);
}

void DeploymentNode::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void DeploymentNode::takeSnapshot(double real_time_factor) {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_.state = session_->state();
  snapshot_.real_time_factor = real_time_factor;
  snapshot_.user_paused = user_paused_;
  snapshot_.pause_reason = session_->state().pause.paused ? session_->state().pause.reason : end_reason_;
  snapshot_valid_ = true;
}

void DeploymentNode::simulationLoop() {
  const double dt = session_->timeStep();
  const double rtf = params_.real_time_factor;
  const double snapshot_period = 0.5 / std::max(params_.marker_rate_hz, params_.state_rate_hz);
  double next_clock = 0.0;
  // Pace: sim time advances as rtf x wall time measured from an anchor reset whenever paused.
  auto anchor_wall = WallClock::now();
  double anchor_sim = session_->state().time_s;
  auto last_snapshot = WallClock::now();
  std::deque<std::pair<WallClock::time_point, double>> history;  // (wall, sim) over the last second
  double achieved_rtf = 0.0;

  auto publishClock = [&](double t) {
    if (!params_.publish_clock) return;
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(t);
    clock_pub_.publish(clock);
  };
  publishClock(session_->state().time_s);

  while (running_ && ros::ok()) {
    if (reset_requested_.exchange(false)) {
      session_->reset();
      end_reason_.clear();
      next_clock = 0.0;
      anchor_wall = WallClock::now();
      anchor_sim = 0.0;
      history.clear();
      publishClock(0.0);
      takeSnapshot(0.0);
    }
    const bool paused = user_paused_ || session_->state().pause.paused || !end_reason_.empty();
    if (paused) {
      if (step_requests_ > 0) {
        --step_requests_;
        if (!session_->state().pause.paused) session_->step();
        publishClock(session_->state().time_s);
        takeSnapshot(0.0);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      anchor_wall = WallClock::now();
      anchor_sim = session_->state().time_s;
      history.clear();
      continue;
    }
    // Advance in chunks of at most 4 ms wall so that snapshots and /clock stay fresh.
    const auto chunk_start = WallClock::now();
    const double target = rtf > 0.0 ? anchor_sim + rtf * seconds(chunk_start - anchor_wall) : 1e300;
    int steps = 0;
    while (session_->state().time_s + 0.5 * dt <= target && seconds(WallClock::now() - chunk_start) < 0.004) {
      if (!session_->step()) {
        ROS_ERROR("deployment_node: run paused by the numerical guard: %s", session_->state().pause.reason.c_str());
        break;
      }
      ++steps;
      const double t = session_->state().time_s;
      if (t >= next_clock) {
        publishClock(t);
        next_clock = t + params_.clock_period_s;
      }
      if (params_.stop_at_end && session_->finished()) {
        end_reason_ = "reached the scenario duration";
        ROS_INFO("deployment_node: reached the scenario duration %.4g s", session_->state().time_s);
        break;
      }
      if (session_->pendingValveRequests() > 0) break;  // apply them promptly, between steps
    }
    const auto now = WallClock::now();
    history.emplace_back(now, session_->state().time_s);
    while (history.size() > 2 && seconds(now - history.front().first) > 1.0) history.pop_front();
    if (history.size() >= 2 && seconds(history.back().first - history.front().first) > 1e-3)
      achieved_rtf = (history.back().second - history.front().second) / seconds(history.back().first - history.front().first);
    if (seconds(now - last_snapshot) >= snapshot_period || !end_reason_.empty() || session_->state().pause.paused) {
      takeSnapshot(achieved_rtf);
      last_snapshot = now;
    }
    if (steps == 0 && rtf > 0.0) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  takeSnapshot(achieved_rtf);
}

void DeploymentNode::publishMarkers(const ros::WallTimerEvent&) {
  if (markers_pub_.getNumSubscribers() == 0) return;
  MarkerOptions options;
  options.frame_id = params_.base_frame;
  options.color_by = params_.color_by;
  visualization_msgs::MarkerArray markers;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    if (!snapshot_valid_) return;
    markers = toMarkerArray(session_->model(), snapshot_.state, options, ros::Time(snapshot_.state.time_s));
  }
  markers_pub_.publish(markers);
}

void DeploymentNode::publishState(const ros::WallTimerEvent&) {
  const core::Model& model = session_->model();
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  if (!snapshot_valid_) return;
  const core::State& s = snapshot_.state;
  const ros::Time stamp(s.time_s);
  const CompartmentStateArray compartments = toCompartmentStates(model, s, params_.base_frame, stamp);
  compartments_pub_.publish(compartments);
  for (size_t i = 0; i < pressure_pubs_.size() && i < compartments.compartments.size(); ++i) {
    std_msgs::Float64 p;
    p.data = compartments.compartments[i].pressure;
    pressure_pubs_[i].publish(p);
  }
  for (const auto& v : toValveStates(model, s)) valves_pub_.publish(v);
  const auto transforms = toJointTransforms(model, s, params_.base_frame, stamp);
  if (!transforms.empty()) tf_broadcaster_.sendTransform(transforms);  // one batched call

  DeploymentStatus status;
  status.header.stamp = stamp;
  status.header.frame_id = params_.base_frame;
  status.scenario = model.scenario.name;
  status.sim_time = s.time_s;
  status.duration = model.scenario.integrator.duration_s;
  status.progress = std::min(1.0, s.time_s / model.scenario.integrator.duration_s);
  status.real_time_factor = snapshot_.real_time_factor;
  status.steps = static_cast<uint64_t>(s.steps);
  status.time_step = s.time_step_s;
  status.implicit_step = s.integrator.implicit;
  status.paused = snapshot_.user_paused || s.pause.paused || !snapshot_.pause_reason.empty();
  status.pause_reason = snapshot_.user_paused && snapshot_.pause_reason.empty() ? "paused by request" : snapshot_.pause_reason;
  status.kinetic_energy = s.energy.kinetic;
  status.strain_energy = s.energy.strain;
  status.external_work = s.energy.external_work;
  status.dissipated_energy = s.energy.dissipated;
  status.numerical_dissipated_energy = s.energy.numerical_dissipated;
  status.energy_balance_error = s.energy.balance_relative_error;
  status.active_contacts = static_cast<uint32_t>(s.contact.active_contacts);
  status.min_gap = s.contact.min_gap_m;
  status.max_penetration = s.contact.max_penetration_m;
  status.crossings = static_cast<uint32_t>(s.contact.total_crossings);
  status.valve_requests_applied = session_->valveRequestsApplied();
  status.valve_requests_rejected = session_->valveRequestsRejected();
  for (size_t h = 0; h < model.assembly.hinges.size(); ++h) {
    status.hinge_names.push_back(model.assembly.hinges[h].name);
    status.hinge_included_angles.push_back(
        h < s.hinge_included_angle_rad.size() ? s.hinge_included_angle_rad[h] * 180.0 / core::kPi : 0.0);
  }
  status_pub_.publish(status);
}

bool DeploymentNode::onSetValve(SetValve::Request& req, SetValve::Response& res) {
  core::ValveRequest request;
  std::string error;
  res.success = toValveRequest(req.valve, req.kind, req.value, &request, &error) &&
                session_->queueValveRequest(request, &error);
  res.message = res.success ? "queued: applied before the next step" : error;
  if (!res.success) ROS_WARN("set_valve refused: %s", error.c_str());
  return true;
}

bool DeploymentNode::onListValves(ListValves::Request&, ListValves::Response& res) {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  res.valves = toValveStates(session_->model(), snapshot_.state);
  return true;
}

bool DeploymentNode::onPause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  user_paused_ = true;
  res.success = true;
  res.message = "paused";
  return true;
}

bool DeploymentNode::onResume(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  if (snapshot_.state.pause.paused) {
    res.success = false;
    res.message = "paused by the numerical guard (" + snapshot_.state.pause.reason + "); call ~reset";
    return true;
  }
  if (!snapshot_.pause_reason.empty()) {
    res.success = false;
    res.message = snapshot_.pause_reason + "; call ~reset to run again";
    return true;
  }
  user_paused_ = false;
  res.success = true;
  res.message = "running";
  return true;
}

bool DeploymentNode::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  reset_requested_ = true;
  res.success = true;
  res.message = "reset to the folded start at t = 0";
  return true;
}

bool DeploymentNode::onStep(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!user_paused_) {
    res.success = false;
    res.message = "the run is not paused: call ~pause first";
    return true;
  }
  ++step_requests_;
  res.success = true;
  res.message = "one step queued";
  return true;
}

void DeploymentNode::onValveCommand(const ValveCommand::ConstPtr& msg) {
  core::ValveRequest request;
  std::string error;
  if (!toValveRequest(msg->valve, msg->kind, msg->value, &request, &error) || !session_->queueValveRequest(request, &error))
    ROS_WARN_THROTTLE(1.0, "valve command refused: %s", error.c_str());
}

}  // namespace ros_interface
}  // namespace inflatable_deployment
