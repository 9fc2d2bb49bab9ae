#pragma once
/// @file valve_commands.hpp
/// Run-time valve commands: validation, application, the scheduled list and a thread-safe queue.
///
/// Semantics of one command on valve v (State valve_* arrays):
/// - Open:              open fraction 1 (value ignored)
/// - Close:             open fraction 0 (value ignored)
/// - SetFraction:       open fraction = value, in [0, 1]
/// - SetMassFlow:       mode MassFlow, setpoint = value >= 0 [kg/s], open fraction 1 (the
///                      imposed flow is exactly `value`; 0 stops it)
/// - SetTargetPressure: mode Regulator, target = value > 0 [Pa], open fraction 1; needs the
///                      valve's supply (supply_pressure_pa > 0, area_m2 > 0)
/// A rejected command changes nothing. The ROS layer maps ValveCommand.msg / SetValve.srv kinds
/// OPEN_FRACTION, MASS_FLOW, TARGET_PRESSURE to SetFraction, SetMassFlow, SetTargetPressure.
///
/// @code
///   ValveCommandQueue queue;                       // shared with the service thread
///   PressureTerm pressure(model, &queue);          // drains it in prepare(), between steps
///   // service thread:
///   ValveCommand command{"inlet", ValveAction::SetTargetPressure, 31e3};
///   std::string error = validateValveCommand(pressure.gasModel(), command);
///   if (error.empty()) queue.push(command);        // else answer success=false, message=error
/// @endcode

#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/scenario.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// One run-time valve command.
struct ValveCommand {
  std::string valve;                             ///< valve name
  ValveAction action = ValveAction::SetFraction;
  double value = 0.0;                            ///< fraction [-], mass flow [kg/s] or pressure [Pa]
  double stamp_s = 0.0;                          ///< the sender's stamp [s] (kept in State::valve_command_stamp_s)
};

/// "" if the command is valid for this model, otherwise a one-line message saying why not
/// (unknown valve, negative or non-finite flow, fraction outside [0, 1], non-positive pressure,
/// regulator without a supply), or one beyond the valve's physical limits: a mass flow above
/// GasValve::max_mass_flow_kg_s (the supply's choked flow, or the declared limit), a target
/// pressure above the supply pressure.
std::string validateValveCommand(const GasModel& model, const ValveCommand& command);

/// Validates and applies the command to the valve settings of `state`. Returns false (and the
/// message in *error if non-null) when rejected; nothing changes then.
bool applyValveCommand(const GasModel& model, State& state, const ValveCommand& command, std::string* error = nullptr);

/// Applies every scheduled command (model.schedule, time-sorted) due by the step starting at
/// time_s, i.e. with time <= time_s + dt_s / 2 (each command lands on the nearest step), in
/// order, advancing state.valve_schedule_next. Returns the number applied.
int applyValveSchedule(const GasModel& model, State& state, double time_s, double dt_s);

/// Mutex-protected FIFO of valve commands: push from any thread, drain between steps.
class ValveCommandQueue {
 public:
  /// Appends a command (thread-safe, never blocks for long).
  void push(const ValveCommand& command);
  /// Removes and returns every queued command, in the order received (thread-safe).
  std::vector<ValveCommand> drain();
  /// Drains and applies in order; each applied command's valve records state.time_s and the
  /// command's stamp (State::valve_command_applied_s / valve_command_stamp_s); rejected commands
  /// are counted in state.valve_commands_rejected, their message kept in
  /// state.valve_command_last_error and appended to *errors if non-null. Returns the number applied.
  int applyPending(const GasModel& model, State& state, std::vector<std::string>* errors = nullptr);
  /// Drops every queued command (thread-safe).
  void clear();
  size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::deque<ValveCommand> queue_;
  std::vector<ValveCommand> drained_;  // reused by applyPending (no allocation in the steady state)
};

}  // namespace core
}  // namespace inflatable_deployment
