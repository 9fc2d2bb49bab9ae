#include "inflatable_deployment/core/forces/pressure.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

void addPressureForces(const GasModel& model, const Positions& x, const std::vector<double>& gauge, Forces& force) {
  for (size_t j = 0; j < model.compartments.size(); ++j) {
    if (gauge[j] != 0.0) addVolumeGradient(model.compartments[j], x, gauge[j], force);
  }
}

PressureTerm::PressureTerm(const Model& model, ValveCommandQueue* commands)
    : PressureTerm(buildGasModel(model.scenario, model.assembly), commands) {}

PressureTerm::PressureTerm(GasModel gas_model, ValveCommandQueue* commands)
    : gas_(std::move(gas_model)), commands_(commands) {
  load_gauge_pa_.assign(gas_.compartments.size(), 0.0);
}

bool PressureTerm::gasStateReady(const State& state) const {
  const size_t nc = gas_.compartments.size();
  if (state.compartment_gas_mass.size() != nc || state.compartment_internal_energy.size() != nc ||
      state.compartment_volume.size() != nc || state.compartment_volume_rate.size() != nc ||
      state.compartment_pressure.size() != nc || state.compartment_temperature.size() != nc ||
      state.compartment_mass_flow_in.size() != nc || state.compartment_mass_flow_out.size() != nc ||
      state.valve_open_fraction.size() != gas_.valves.size() || state.valve_mode.size() != gas_.valves.size() ||
      state.valve_mass_flow_setpoint.size() != gas_.valves.size() ||
      state.valve_target_pressure.size() != gas_.valves.size() || state.valve_mass_flow.size() != gas_.valves.size() ||
      state.passage_open_fraction.size() != gas_.passages.size() ||
      state.passage_opened_at_s.size() != gas_.passages.size() ||
      state.passage_mass_flow.size() != gas_.passages.size() ||
      state.passage_latched_open.size() != gas_.passages.size()) {
    return false;
  }
  // Sized but never filled (e.g. zero-initialised by a reset): volumes are still 0.
  for (size_t j = 0; j < nc; ++j) {
    if (!(state.compartment_volume[j] > 0.0)) return false;
  }
  return true;
}

void PressureTerm::prepare(StepContext& ctx) {
  State& state = ctx.state;
  rejections_.clear();
  if (!gasStateReady(state)) initializeGasState(gas_, state.node_position, state);

  // Valve commands: the schedule first, then the run-time queue, in order.
  const long long rejected_before = state.valve_commands_rejected;
  if (!valves_suspended_) {
    applyValveSchedule(gas_, state, ctx.time_s, ctx.dt_s);
    if (state.valve_commands_rejected != rejected_before) rejections_.push_back(state.valve_command_last_error);
    if (commands_ != nullptr) commands_->applyPending(gas_, state, &rejections_);
  }

  // Passages open by pressure difference and fold angle at the start of the step.
  updatePassages(gas_, state.node_position, ctx.time_s, state);

  // Pressure loads of this step are the start-of-step pressures P(t).
  for (size_t j = 0; j < gas_.compartments.size(); ++j) {
    load_gauge_pa_[j] = state.compartment_pressure[j] - gas_.ambient_pressure_pa;
  }
  load_time_s_ = ctx.time_s;
  load_valid_ = true;

  // Gas over [t, t + dt].
  last_step_ = advanceGas(gas_, state, ctx.dt_s, workspace_);
}

double PressureTerm::compute(StepContext& ctx, Forces& force) {
  State& state = ctx.state;
  if (!load_valid_ || load_time_s_ != ctx.time_s) {
    // compute() without prepare() (e.g. an initial force evaluation): the current pressures.
    if (!gasStateReady(state)) initializeGasState(gas_, state.node_position, state);
    for (size_t j = 0; j < gas_.compartments.size(); ++j) {
      load_gauge_pa_[j] = state.compartment_pressure[j] - gas_.ambient_pressure_pa;
    }
  }
  addPressureForces(gas_, state.node_position, load_gauge_pa_, force);
  return 0.0;
}

bool PressureTerm::implicitForce(const StepContext& /*ctx*/, const Positions& x, const Velocities& /*v*/, Forces& force, double& energy) {
  addPressureForces(gas_, x, load_gauge_pa_, force);
  energy = 0.0;
  return true;
}

void PressureTerm::implicitCouplings(std::vector<std::pair<int, int>>& pairs) const {
  for (const GasCompartment& compartment : gas_.compartments) {
    for (const SignedCap& cap : compartment.caps) {
      for (size_t a = 0; a < cap.ring.size(); ++a) {
        for (size_t b = a + 1; b < cap.ring.size(); ++b) pairs.emplace_back(cap.ring[a], cap.ring[b]);
      }
    }
  }
}

void PressureTerm::finish(StepContext& ctx) {
  State& state = ctx.state;
  if (!gasStateReady(state)) return;
  // Volumes at x(t + dt) and the rate over the step, for the next gas step.
  computeVolumes(gas_, state.node_position, new_volume_);
  const double k = gas_.gas.heat_capacity_ratio;
  for (size_t j = 0; j < gas_.compartments.size(); ++j) {
    // The gas step followed V(t) + dV/dt dt with last step's rate; the measured V(t + dt)
    // differs by O(dt^2): close the gap isentropically, so that the gas has done exactly the
    // volume work of the actual path (no drift of T V^(k-1), no drift of the energy balance).
    if (load_valid_) {
      const double predicted = std::max(state.compartment_volume[j] + state.compartment_volume_rate[j] * ctx.dt_s,
                                        gas_.compartments[j].minimum_volume_m3);
      state.compartment_internal_energy[j] *= std::pow(predicted / new_volume_[j], k - 1.0);
    }
    state.compartment_volume_rate[j] =
        ctx.dt_s > 0.0 ? (new_volume_[j] - state.compartment_volume[j]) / ctx.dt_s : 0.0;
    state.compartment_volume[j] = new_volume_[j];
  }
  updateGasDerived(gas_, state);
  load_valid_ = false;
}

}  // namespace core
}  // namespace inflatable_deployment
