#include "inflatable_deployment/ros/deployment_node.hpp"

#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>

#include <chrono>
#include <deque>

#include "inflatable_deployment/DeploymentStatus.h"
#include "inflatable_deployment/core/errors.hpp"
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
  takeSnapshot(0.0);  // before the timers: they publish only from a snapshot
  marker_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.marker_rate_hz), &DeploymentNode::publishMarkers, this);
  state_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.state_rate_hz), &DeploymentNode::publishState, this);
  ROS_INFO("deployment_node: scenario '%s', %d nodes, %d triangles, %zu compartments, dt %.3g s (limit %.3g s)",
           model.scenario.name.c_str(), model.numNodes(), model.assembly.numTriangles(), model.assembly.compartments.size(),
           session_->timeStep(), session_->stableTimeStep());
}

DeploymentNode::~DeploymentNode() { stop(); }

void DeploymentNode::start() {
  if (running_.exchange(true)) return;
  std::packaged_task<void()> loop([this] { simulationLoop(); });
  thread_done_ = loop.get_future();
  thread_ = std::thread(std::move(loop));
}

void DeploymentNode::stop() {
  running_ = false;
  if (!thread_.joinable()) return;
  // Every phase of the loop returns to its check of running_ within one chunk (4 ms of stepping)
  // or one 5 ms sleep; a step itself is bounded by the numerical guards.
  if (thread_done_.valid() && thread_done_.wait_for(std::chrono::seconds(2)) != std::future_status::ready) {
    ROS_FATAL("deployment_node: the simulation thread did not stop within 2 s; exiting");
    std::_Exit(1);
  }
  thread_.join();
}

std::string DeploymentNode::pauseReason() const {
  switch (static_cast<Phase>(phase_.load())) {
    case Phase::GuardPaused: return "paused by the numerical guard: " + session_->state().pause.reason;
    case Phase::Finished: return "reached the scenario duration " + core::toText(final_time_s_.load()) + " s (integrator.duration_s); call ~reset to run again";
    case Phase::Running: break;
  }
  if (user_paused_) return session_->state().steps == 0 && !params_.autostart ? "waiting for ~resume (autostart false)" : "paused by request";
  return "";
}

void DeploymentNode::takeSnapshot(double real_time_factor) {
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    snapshot_.state = session_->state();
    snapshot_.real_time_factor = real_time_factor;
    snapshot_.user_paused = user_paused_;
    snapshot_.phase = static_cast<Phase>(phase_.load());
    snapshot_.pause_reason = pauseReason();
    snapshot_.warning = warning_;
    snapshot_.requests_applied = session_->valveRequestsApplied();
    snapshot_.requests_rejected = session_->valveRequestsRejected();
    ++snapshot_.sequence;
    snapshot_valid_ = true;
  }
  snapshot_cv_.notify_all();
}

bool DeploymentNode::waitForSnapshot(const std::function<bool(const Snapshot&)>& done, double timeout_s) {
  std::unique_lock<std::mutex> lock(snapshot_mutex_);
  return snapshot_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return done(snapshot_); });
}

ros::Time DeploymentNode::stampOf(const Snapshot& snapshot) const {
  return ros::Time(snapshot.phase == Phase::Finished ? std::max(hold_clock_s_.load(), snapshot.state.time_s) : snapshot.state.time_s);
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
  bool snapshot_paused = false;  // the last snapshot was taken with stepping stopped

  auto publishClock = [&](double t) {
    if (!params_.publish_clock) return;
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(t);
    clock_pub_.publish(clock);
  };
  auto reanchor = [&] {
    anchor_wall = WallClock::now();
    anchor_sim = session_->state().time_s;
    history.clear();
  };
  publishClock(session_->state().time_s);

  while (running_ && ros::ok()) {
    if (reset_requested_.exchange(false)) {
      session_->reset();
      phase_ = static_cast<int>(Phase::Running);
      warning_.clear();
      step_requests_ = 0;
      next_clock = 0.0;
      reanchor();
      publishClock(session_->state().time_s);
      {
        std::lock_guard<std::mutex> lock(snapshot_mutex_);
        ++snapshot_.resets;
      }
      takeSnapshot(0.0);
      snapshot_paused = false;
      continue;
    }
    const Phase phase = static_cast<Phase>(phase_.load());
    if (phase == Phase::Finished) {
      // Hold the final state; /clock goes on at the pacing rate (1 when unpaced).
      const double rate = rtf > 0.0 ? rtf : 1.0;
      const double hold = final_time_s_ + rate * seconds(WallClock::now() - anchor_wall);
      hold_clock_s_ = hold;
      if (hold >= next_clock) {
        publishClock(hold);
        next_clock = hold + params_.clock_period_s;
      }
      if (seconds(WallClock::now() - last_snapshot) >= snapshot_period) {  // the request counters go on
        takeSnapshot(0.0);
        last_snapshot = WallClock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    if (user_paused_ || phase == Phase::GuardPaused) {
      if (phase == Phase::Running && step_requests_ > 0) {
        --step_requests_;
        if (!session_->step()) {
          phase_ = static_cast<int>(Phase::GuardPaused);
          ROS_ERROR("deployment_node: run paused by the numerical guard: %s", session_->state().pause.reason.c_str());
        }
        publishClock(session_->state().time_s);
        takeSnapshot(0.0);
        snapshot_paused = true;
      } else {
        if (!snapshot_paused || seconds(WallClock::now() - last_snapshot) >= snapshot_period) {
          takeSnapshot(0.0);  // the state stepping stopped at, and the request counters
          last_snapshot = WallClock::now();
          snapshot_paused = true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      reanchor();
      continue;
    }
    if (snapshot_paused) {  // running again: /clock from the time stepping resumes at (a recorder started meanwhile sees it)
      publishClock(session_->state().time_s);
      takeSnapshot(achieved_rtf);
      snapshot_paused = false;
    }
    // Advance in chunks of at most 4 ms wall so that snapshots and /clock stay fresh.
    const auto chunk_start = WallClock::now();
    const double target = rtf > 0.0 ? anchor_sim + rtf * seconds(chunk_start - anchor_wall) : 1e300;
    bool stopped = false;
    while (session_->state().time_s + 0.5 * dt <= target && seconds(WallClock::now() - chunk_start) < 0.004 && !user_paused_ &&
           !reset_requested_) {
      if (!session_->step()) {
        phase_ = static_cast<int>(Phase::GuardPaused);
        ROS_ERROR("deployment_node: run paused by the numerical guard: %s", session_->state().pause.reason.c_str());
        stopped = true;
        break;
      }
      const double t = session_->state().time_s;
      if (t >= next_clock) {
        publishClock(t);
        next_clock = t + params_.clock_period_s;
      }
      if (params_.stop_at_end && session_->finished()) {
        final_time_s_ = t;
        hold_clock_s_ = t;
        phase_ = static_cast<int>(Phase::Finished);
        warning_.clear();  // the warning is about pacing a running simulation
        ROS_INFO("deployment_node: reached the scenario duration %.4g s; holding the final state (/clock goes on)", t);
        anchor_wall = WallClock::now();
        next_clock = t + params_.clock_period_s;
        stopped = true;
        break;
      }
      if (session_->pendingValveRequests() > 0) break;  // apply them promptly, between steps
    }
    const auto now = WallClock::now();
    history.emplace_back(now, session_->state().time_s);
    while (history.size() > 2 && seconds(now - history.front().first) > 1.0) history.pop_front();
    const double window = seconds(history.back().first - history.front().first);
    if (history.size() >= 2 && window > 1e-3)
      achieved_rtf = (history.back().second - history.front().second) / window;
    // Slower than asked: said in the status and, throttled, in the log (over a full second).
    if (rtf > 0.0 && window >= 0.99 && achieved_rtf < 0.9 * rtf) {
      warning_ = "running at " + core::toText(achieved_rtf) + " x real time, below 90 % of the requested " + core::toText(rtf) +
                 " (the step costs more wall time than the pacing allows)";
      ROS_WARN_THROTTLE(10.0, "deployment_node: %s", warning_.c_str());
    } else if (window >= 0.99 || phase_ != static_cast<int>(Phase::Running)) {
      warning_.clear();
    }
    if (stopped || seconds(now - last_snapshot) >= snapshot_period) {
      takeSnapshot(achieved_rtf);
      last_snapshot = now;
    }
    if (stopped) snapshot_paused = true;
    if (!stopped && rtf > 0.0 && session_->state().time_s + 0.5 * dt > target) std::this_thread::sleep_for(std::chrono::microseconds(500));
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
    markers = toMarkerArray(session_->model(), snapshot_.state, options, stampOf(snapshot_));
  }
  markers_pub_.publish(markers);
}

void DeploymentNode::publishState(const ros::WallTimerEvent&) {
  const core::Model& model = session_->model();
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  if (!snapshot_valid_) return;
  const core::State& s = snapshot_.state;
  const ros::Time stamp = stampOf(snapshot_);
  const CompartmentStateArray compartments = toCompartmentStates(model, s, params_.base_frame, stamp);
  compartments_pub_.publish(compartments);
  for (size_t i = 0; i < pressure_pubs_.size() && i < compartments.compartments.size(); ++i) {
    std_msgs::Float64 p;
    p.data = compartments.compartments[i].pressure;
    pressure_pubs_[i].publish(p);
  }
  for (const auto& v : toValveStates(model, s, stamp)) valves_pub_.publish(v);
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
  status.paused = !snapshot_.pause_reason.empty();
  status.pause_reason = snapshot_.pause_reason;
  status.finished = snapshot_.phase == Phase::Finished;
  status.guard_paused = snapshot_.phase == Phase::GuardPaused;
  status.warning = snapshot_.warning;
  status.requested_real_time_factor = params_.real_time_factor;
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
  status.valve_requests_applied = snapshot_.requests_applied;
  status.valve_requests_rejected = snapshot_.requests_rejected;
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
  const std::string closed = closedForRequests();
  if (!closed.empty()) {
    session_->countRejectedRequest();
    res.success = false;
    res.message = closed;
    ROS_WARN_THROTTLE(1.0, "set_valve %s", closed.c_str());
    return true;
  }
  res.success = toValveRequest(req.valve, req.kind, req.value, &request, &error) &&
                session_->queueValveRequest(request, &error);
  res.message = res.success ? "queued: applied before the next step" : error;
  if (!res.success) ROS_WARN("set_valve refused: %s", error.c_str());
  return true;
}

std::string DeploymentNode::closedForRequests() const {
  if (static_cast<Phase>(phase_.load()) == Phase::Running) return "";  // the common case: no lock
  return "refused: " + pauseReasonForServices();
}

std::string DeploymentNode::pauseReasonForServices() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_.pause_reason;
}

bool DeploymentNode::onListValves(ListValves::Request&, ListValves::Response& res) {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  res.valves = toValveStates(session_->model(), snapshot_.state, stampOf(snapshot_));
  return true;
}

bool DeploymentNode::onPause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  user_paused_ = true;
  // The loop stops within one chunk and snapshots the state it stopped at.
  const bool stopped = waitForSnapshot([](const Snapshot& s) { return !s.pause_reason.empty(); }, 1.0);
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  res.success = true;
  res.message = stopped ? "paused at t = " + core::toText(snapshot_.state.time_s) + " s, step " + std::to_string(snapshot_.state.steps)
                        : "pause requested (the simulation thread is busy: it stops after its current operation)";
  return true;
}

bool DeploymentNode::onResume(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const Phase phase = static_cast<Phase>(phase_.load());
  if (phase != Phase::Running) {
    res.success = false;
    res.message = pauseReasonForServices();
    if (res.message.empty()) res.message = phase == Phase::Finished ? "the run has finished; call ~reset" : "paused by the numerical guard; call ~reset";
    return true;
  }
  user_paused_ = false;
  res.success = true;
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  res.message = "running from t = " + core::toText(snapshot_.state.time_s) + " s";
  return true;
}

bool DeploymentNode::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  unsigned long long resets = 0;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    resets = snapshot_.resets;
  }
  reset_requested_ = true;
  const bool done = waitForSnapshot([resets](const Snapshot& s) { return s.resets > resets; }, 1.0);
  res.success = true;
  res.message = done ? "reset to the folded start at t = 0 (queued requests dropped, counters at 0)"
                     : "reset requested (the simulation thread is busy, e.g. relaxing the folded start)";
  return true;
}

bool DeploymentNode::onStep(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const Phase phase = static_cast<Phase>(phase_.load());
  if (phase != Phase::Running) {
    res.success = false;
    res.message = pauseReasonForServices();
    return true;
  }
  if (!user_paused_) {
    res.success = false;
    res.message = "the run is not paused: call ~pause first";
    return true;
  }
  unsigned long long sequence = 0;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    sequence = snapshot_.sequence;
  }
  ++step_requests_;
  const bool done = waitForSnapshot([sequence](const Snapshot& s) { return s.sequence > sequence; }, 1.0);
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  res.success = true;
  res.message = done ? "stepped to t = " + core::toText(snapshot_.state.time_s) + " s, step " + std::to_string(snapshot_.state.steps)
                     : "one step queued";
  return true;
}

void DeploymentNode::onValveCommand(const ValveCommand::ConstPtr& msg) {
  core::ValveRequest request;
  std::string error;
  const std::string closed = closedForRequests();
  if (!closed.empty()) {
    session_->countRejectedRequest();
    ROS_WARN_THROTTLE(1.0, "valve command %s", closed.c_str());
    return;
  }
  if (!toValveRequest(msg->valve, msg->kind, msg->value, &request, &error)) {
    session_->countRejectedRequest();
    ROS_WARN_THROTTLE(1.0, "valve command refused: %s", error.c_str());
    return;
  }
  request.stamp_s = msg->header.stamp.toSec();
  if (!session_->queueValveRequest(request, &error)) ROS_WARN_THROTTLE(1.0, "valve command refused: %s", error.c_str());
}

}  // namespace ros_interface
}  // namespace inflatable_deployment
