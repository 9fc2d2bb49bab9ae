#include "inflatable_deployment/core/session.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/hinge.hpp"
#include "inflatable_deployment/core/forces/pressure.hpp"
#include "inflatable_deployment/core/gas/valve_commands.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

ValveCommand toCommand(const ValveRequest& request) {
  ValveCommand c;
  c.valve = request.valve;
  c.value = request.value;
  c.stamp_s = request.stamp_s;
  switch (request.kind) {
    case ValveRequest::Kind::OpenFraction: c.action = ValveAction::SetFraction; break;
    case ValveRequest::Kind::MassFlow: c.action = ValveAction::SetMassFlow; break;
    case ValveRequest::Kind::TargetPressure: c.action = ValveAction::SetTargetPressure; break;
  }
  return c;
}

std::shared_ptr<const Model> compile(const Scenario& scenario) {
  scenario.validate();
  const Assembly assembly = buildAssembly(scenario);
  return std::make_shared<const Model>(buildModel(scenario, assembly));
}

}  // namespace

struct DeploymentSession::Impl {
  std::unique_ptr<Simulator> simulator;
  PressureTerm* pressure = nullptr;            // owned by the simulator
  ValveCommandQueue queue;                     // requests from any thread
  std::atomic<unsigned long long> applied{0};
  std::atomic<unsigned long long> rejected{0};
};

DeploymentSession::DeploymentSession(const Scenario& scenario) : model_(compile(scenario)), impl_(std::make_unique<Impl>()) {
  impl_->simulator = std::make_unique<Simulator>(model_);
  // Gas and pressure first, hinges next, contact last (the Simulator orders them that way too).
  auto pressure = std::make_unique<PressureTerm>(*model_, nullptr);
  impl_->pressure = pressure.get();
  impl_->simulator->addTerm(std::move(pressure));
  if (!model_->assembly.hinges.empty()) {
    const HingeTorqueDistribution distribution = model_->scenario.hinges.torque_distribution == "hinge_ring"
                                                     ? HingeTorqueDistribution::HingeRing
                                                     : HingeTorqueDistribution::SegmentCentreOfMass;
    impl_->simulator->addTerm(std::make_unique<HingeTerm>(*model_, distribution));
  }
  for (auto& term : contact::makeContactTerms(*model_)) impl_->simulator->addTerm(std::move(term));
  reset();
}

DeploymentSession::~DeploymentSession() = default;

void DeploymentSession::reset() {
  impl_->queue.clear();
  impl_->applied = 0;
  impl_->rejected = 0;
  state_ = State();
  impl_->simulator->reset(state_);
  initializeGasState(impl_->pressure->gasModel(), state_.node_position, state_);
  if (model_->scenario.integrator.relaxation_steps > 0) relax();
}

void DeploymentSession::relax() {
  // Kinetic damping (Cundall; Barnes, "Form finding and analysis of tension structures by dynamic
  // relaxation", 1999): explicit steps with the valves shut; whenever the kinetic energy passes a
  // peak every node is stopped, so the stored strain energy leaves by steps instead of as motion.
  const IntegratorParams& p = model_->scenario.integrator;
  impl_->pressure->suspendValves(true);
  impl_->simulator->setExplicitOnly(true);  // the kinetic-damping peaks are those of central differences
  relaxation_ = Relaxation();
  int steps = 0, peaks = 0;
  bool converged = false;
  // The nodes each kinetic-energy sum runs over: the whole model, or one member each.
  std::vector<std::pair<int, int>> groups;
  const bool per_member = p.relaxation_scope == "member";
  if (per_member) {
    for (const MemberMesh& m : model_->assembly.members) groups.emplace_back(m.first_node, m.num_nodes);
  } else {
    groups.emplace_back(0, static_cast<int>(state_.node_position.cols()));
  }
  std::vector<double> previous(groups.size(), 0.0);
  std::vector<char> settled(groups.size(), 0), moved(groups.size(), 0);
  while (steps < p.relaxation_steps && impl_->simulator->step(state_)) {
    ++steps;
    const double tolerance = p.relaxation_tolerance * std::max(std::abs(state_.energy.strain), 1e-12);
    bool all_settled = true;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const int first = groups[g].first, count = groups[g].second;
      // The global sum is the simulator's own (rigid bodies included); a member's is its nodes'.
      double kinetic = 0.0;
      if (!per_member) {
        kinetic = state_.energy.kinetic;
      } else {
        for (int i = first; i < first + count; ++i) kinetic += 0.5 * model_->node_mass[i] * state_.node_velocity.col(i).squaredNorm();
      }
      // A group is settled once a peak of its kinetic energy falls below the tolerance, until it
      // moves faster again; a group that has never moved (every node fixed) is settled.
      if (kinetic < previous[g]) {
        ++peaks;
        // Global: back one step, nearer the peak (a peak reset at the later step pumped a tied
        // node's near-limit mode). Per member: stopped where it is, since taking one member back
        // a step against the others stretches the ties and contacts between them.
        if (per_member) {
          state_.node_position_prev.middleCols(first, count) = state_.node_position.middleCols(first, count);
        } else {
          state_.node_position.middleCols(first, count) = state_.node_position_prev.middleCols(first, count);
        }
        state_.node_velocity.middleCols(first, count).setZero();
        // A rigid body keeps its own state (centre of mass, orientation, angular momentum): stopped
        // with the group its nodes belong to, taken back a step like them under the global scope.
        for (std::size_t b = 0; b < model_->rigid_bodies.size(); ++b) {
          const IndexList& nodes = model_->rigid_bodies[b].nodes;
          if (nodes.empty() || nodes.front() < first || nodes.front() >= first + count) continue;
          const int i = static_cast<int>(b);
          if (!per_member) state_.rigid_body_position.col(i) = state_.rigid_body_position_prev.col(i);
          state_.rigid_body_position_prev.col(i) = state_.rigid_body_position.col(i);
          state_.rigid_body_angular_momentum.col(i).setZero();
        }
        settled[g] = previous[g] < tolerance;
        previous[g] = 0.0;
      } else {
        previous[g] = kinetic;
        if (kinetic > 0.0) moved[g] = 1;
        if (kinetic > tolerance) settled[g] = 0;
      }
      all_settled = all_settled && (settled[g] || !moved[g]);
    }
    if (all_settled && peaks > 0) {
      converged = true;
      break;
    }
  }
  impl_->pressure->suspendValves(false);
  impl_->simulator->setExplicitOnly(false);
  relaxation_.steps = steps;
  relaxation_.peaks = peaks;
  relaxation_.converged = converged;
  relaxation_.strain_after_j = state_.energy.strain;
  if (state_.pause.paused) {
    relaxation_.reason = state_.pause.reason;
    return;  // the run stays paused with the relaxation's diagnostic
  }
  // The run starts at rest from the relaxed positions (t = 0, fresh books, residual gas).
  const Positions relaxed = state_.node_position;
  const Eigen::Matrix3Xd body_position = state_.rigid_body_position;
  const Eigen::Matrix4Xd body_orientation = state_.rigid_body_orientation;
  state_ = State();
  impl_->simulator->reset(state_);
  state_.node_position = relaxed;
  state_.node_position_prev = relaxed;
  // The rigid bodies where they settled, at rest (reset() put them back at their folded pose).
  state_.rigid_body_position = body_position;
  state_.rigid_body_position_prev = body_position;
  state_.rigid_body_orientation = body_orientation;
  initializeGasState(impl_->pressure->gasModel(), state_.node_position, state_);
}

bool DeploymentSession::step() {
  if (state_.pause.paused) return false;
  // Between steps: the schedule due now, then the queued requests in the order received (so a
  // request always wins over a schedule entry of the same step).
  const GasModel& gas = impl_->pressure->gasModel();
  applyValveSchedule(gas, state_, state_.time_s, timeStep());
  if (impl_->queue.size() > 0) {
    const long long rejected_before = state_.valve_commands_rejected;
    impl_->applied += static_cast<unsigned long long>(impl_->queue.applyPending(gas, state_));
    impl_->rejected += static_cast<unsigned long long>(state_.valve_commands_rejected - rejected_before);
  }
  return impl_->simulator->step(state_);
}

void DeploymentSession::clearPause() {
  state_.pause.paused = false;
  state_.pause.reason.clear();
}

double DeploymentSession::timeStep() const { return impl_->simulator->timeStep().step_s; }
double DeploymentSession::stableTimeStep() const { return impl_->simulator->stableStep().limit_s; }

bool DeploymentSession::finished() const {
  return state_.time_s >= model_->scenario.integrator.duration_s - 0.5 * timeStep();
}

std::string DeploymentSession::validateValveRequest(const ValveRequest& request) const {
  return validateValveCommand(impl_->pressure->gasModel(), toCommand(request));
}

bool DeploymentSession::queueValveRequest(const ValveRequest& request, std::string* error) {
  const std::string message = validateValveRequest(request);
  if (!message.empty()) {
    ++impl_->rejected;
    if (error) *error = message;
    return false;
  }
  impl_->queue.push(toCommand(request));
  return true;
}

void DeploymentSession::countRejectedRequest() { ++impl_->rejected; }

size_t DeploymentSession::pendingValveRequests() const { return impl_->queue.size(); }
unsigned long long DeploymentSession::valveRequestsApplied() const { return impl_->applied; }
unsigned long long DeploymentSession::valveRequestsRejected() const { return impl_->rejected; }

std::vector<TermProfile> DeploymentSession::profile() const { return impl_->simulator->profile(); }
int DeploymentSession::threads() const { return impl_->simulator->threads(); }
bool DeploymentSession::termSplit() const { return impl_->simulator->termSplit(); }
long long DeploymentSession::termSplitSwitches() const { return impl_->simulator->termSplitSwitches(); }

}  // namespace core
}  // namespace inflatable_deployment
