#include "inflatable_deployment/core/gas/valve_commands.hpp"

#include <cmath>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {

std::string validateValveCommand(const GasModel& model, const ValveCommand& command) {
  const int v = model.valveIndex(command.valve);
  if (v < 0) return "unknown valve '" + command.valve + "'";
  const GasValve& valve = model.valves[static_cast<size_t>(v)];
  const double value = command.value;
  switch (command.action) {
    case ValveAction::Open:
    case ValveAction::Close:
      return "";
    case ValveAction::SetFraction:
      if (!(value >= 0.0 && value <= 1.0)) {
        return "valve '" + command.valve + "': open fraction " + toText(value) + " outside [0, 1]";
      }
      return "";
    case ValveAction::SetMassFlow:
      if (!(value >= 0.0) || !std::isfinite(value)) {
        return "valve '" + command.valve + "': mass flow " + toText(value) + " kg/s must be finite and >= 0";
      }
      if (value > valve.max_mass_flow_kg_s) {
        return "valve '" + command.valve + "': mass flow " + toText(value) + " kg/s above its limit " +
               toText(valve.max_mass_flow_kg_s) + " kg/s (" +
               (valve.supply_pressure_pa > 0.0 && valve.area_m2 > 0.0 ? "the choked flow of its supply; " : "") +
               "valves." + valve.name + ".max_mass_flow_kg_s)";
      }
      return "";
    case ValveAction::SetTargetPressure:
      if (!(value > 0.0) || !std::isfinite(value)) {
        return "valve '" + command.valve + "': target pressure " + toText(value) + " Pa must be finite and > 0";
      }
      if (!(valve.supply_pressure_pa > 0.0) || !(valve.area_m2 > 0.0)) {
        return "valve '" + command.valve + "': regulator mode needs a supply (supply_pressure_pa and area_m2 > 0)";
      }
      if (value > valve.supply_pressure_pa) {
        return "valve '" + command.valve + "': target pressure " + toText(value) + " Pa above its supply pressure " +
               toText(valve.supply_pressure_pa) + " Pa (valves." + valve.name + ".supply_pressure_pa)";
      }
      return "";
  }
  return "valve '" + command.valve + "': unknown action";
}

bool applyValveCommand(const GasModel& model, State& state, const ValveCommand& command, std::string* error) {
  const std::string message = validateValveCommand(model, command);
  if (!message.empty()) {
    if (error != nullptr) *error = message;
    return false;
  }
  const size_t v = static_cast<size_t>(model.valveIndex(command.valve));
  if (v >= state.valve_open_fraction.size()) {
    if (error != nullptr) *error = "valve '" + command.valve + "': gas state not initialised";
    return false;
  }
  switch (command.action) {
    case ValveAction::Open:
      state.valve_open_fraction[v] = 1.0;
      break;
    case ValveAction::Close:
      state.valve_open_fraction[v] = 0.0;
      break;
    case ValveAction::SetFraction:
      state.valve_open_fraction[v] = command.value;
      break;
    case ValveAction::SetMassFlow:
      state.valve_mode[v] = static_cast<int>(ValveMode::MassFlow);
      state.valve_mass_flow_setpoint[v] = command.value;
      state.valve_open_fraction[v] = 1.0;
      break;
    case ValveAction::SetTargetPressure:
      state.valve_mode[v] = static_cast<int>(ValveMode::Regulator);
      state.valve_target_pressure[v] = command.value;
      state.valve_open_fraction[v] = 1.0;
      break;
  }
  return true;
}

int applyValveSchedule(const GasModel& model, State& state, double time_s, double dt_s) {
  int applied = 0;
  const double due = time_s + 0.5 * dt_s;
  while (state.valve_schedule_next >= 0 && static_cast<size_t>(state.valve_schedule_next) < model.schedule.size()) {
    const ValveCommandParams& entry = model.schedule[static_cast<size_t>(state.valve_schedule_next)];
    if (entry.time_s > due) break;
    std::string error;
    if (applyValveCommand(model, state, ValveCommand{entry.valve, entry.action, entry.value}, &error)) {
      ++applied;
    } else {
      ++state.valve_commands_rejected;
      state.valve_command_last_error = "valve_schedule: " + error;
    }
    ++state.valve_schedule_next;
  }
  return applied;
}

void ValveCommandQueue::push(const ValveCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(command);
}

std::vector<ValveCommand> ValveCommandQueue::drain() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ValveCommand> out(queue_.begin(), queue_.end());
  queue_.clear();
  return out;
}

int ValveCommandQueue::applyPending(const GasModel& model, State& state, std::vector<std::string>* errors) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) return 0;
    drained_.assign(queue_.begin(), queue_.end());
    queue_.clear();
  }
  int applied = 0;
  const size_t nv = model.valves.size();
  state.valve_command_applied_s.resize(nv, -1.0);
  state.valve_command_stamp_s.resize(nv, 0.0);
  for (const ValveCommand& command : drained_) {
    std::string error;
    if (applyValveCommand(model, state, command, &error)) {
      ++applied;
      const size_t v = static_cast<size_t>(model.valveIndex(command.valve));
      state.valve_command_applied_s[v] = state.time_s;
      state.valve_command_stamp_s[v] = command.stamp_s;
    } else {
      ++state.valve_commands_rejected;
      state.valve_command_last_error = error;
      if (errors != nullptr) errors->push_back(error);
    }
  }
  drained_.clear();
  return applied;
}

void ValveCommandQueue::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.clear();
}

size_t ValveCommandQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

}  // namespace core
}  // namespace inflatable_deployment
