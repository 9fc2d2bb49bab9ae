// Valve commands: validation with messages, nothing changes on rejection, ordered thread-safe queue.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "inflatable_deployment/core/gas/valve_commands.hpp"

using namespace inflatable_deployment::core;

namespace {
GasModel twoValves() {
  GasModel model;
  model.cv = model.gas.cv();
  model.cp = model.gas.cp();
  GasCompartment compartment;
  compartment.name = "tube_0";
  compartment.minimum_volume_m3 = 1e-6;
  model.compartments.push_back(compartment);
  GasValve supply;
  supply.name = "inlet";
  supply.compartment = 0;
  supply.supply_pressure_pa = 1e5;
  supply.area_m2 = 1e-6;
  model.valves.push_back(supply);
  GasValve pump;
  pump.name = "pump";
  pump.compartment = 0;
  pump.mode = ValveMode::MassFlow;
  pump.mass_flow_kg_s = 1e-5;
  model.valves.push_back(pump);
  return model;
}

struct ValveSnapshot {
  std::vector<double> fraction, setpoint, target;
  std::vector<int> mode;
  explicit ValveSnapshot(const State& s)
      : fraction(s.valve_open_fraction), setpoint(s.valve_mass_flow_setpoint), target(s.valve_target_pressure),
        mode(s.valve_mode) {}
  bool operator==(const ValveSnapshot& o) const {
    return fraction == o.fraction && setpoint == o.setpoint && target == o.target && mode == o.mode;
  }
};
}  // namespace

TEST(ValveCommands, BadCommandsAreRejectedWithAMessageAndChangeNothing) {
  const GasModel model = twoValves();
  State state;
  initializeGasState(model, Positions(3, 0), state);
  const ValveSnapshot before(state);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<ValveCommand, std::string>> bad = {
      {{"ghost", ValveAction::SetFraction, 0.5}, "unknown valve 'ghost'"},
      {{"inlet", ValveAction::SetFraction, 1.5}, "outside [0, 1]"},
      {{"inlet", ValveAction::SetFraction, -0.1}, "outside [0, 1]"},
      {{"inlet", ValveAction::SetFraction, nan}, "outside [0, 1]"},
      {{"pump", ValveAction::SetMassFlow, -1e-3}, ">= 0"},
      {{"pump", ValveAction::SetMassFlow, std::numeric_limits<double>::infinity()}, ">= 0"},
      {{"inlet", ValveAction::SetTargetPressure, 0.0}, "> 0"},
      {{"inlet", ValveAction::SetTargetPressure, -3e4}, "> 0"},
      {{"pump", ValveAction::SetTargetPressure, 3e4}, "needs a supply"},
  };
  for (const auto& entry : bad) {
    const std::string validation = validateValveCommand(model, entry.first);
    EXPECT_NE(validation.find(entry.second), std::string::npos) << validation;
    std::string error;
    EXPECT_FALSE(applyValveCommand(model, state, entry.first, &error));
    EXPECT_EQ(error, validation);
    EXPECT_TRUE(ValveSnapshot(state) == before) << error;
  }
  // Good ones.
  std::string error;
  EXPECT_TRUE(applyValveCommand(model, state, {"inlet", ValveAction::SetTargetPressure, 3e4}, &error)) << error;
  EXPECT_EQ(state.valve_mode[0], static_cast<int>(ValveMode::Regulator));
  EXPECT_EQ(state.valve_target_pressure[0], 3e4);
  EXPECT_EQ(state.valve_open_fraction[0], 1.0);
  EXPECT_TRUE(applyValveCommand(model, state, {"pump", ValveAction::SetMassFlow, 2e-5}));
  EXPECT_EQ(state.valve_mode[1], static_cast<int>(ValveMode::MassFlow));
  EXPECT_EQ(state.valve_mass_flow_setpoint[1], 2e-5);
  EXPECT_TRUE(applyValveCommand(model, state, {"inlet", ValveAction::Close, 0.0}));
  EXPECT_EQ(state.valve_open_fraction[0], 0.0);
  EXPECT_TRUE(applyValveCommand(model, state, {"inlet", ValveAction::Open, 0.0}));
  EXPECT_EQ(state.valve_open_fraction[0], 1.0);
}

TEST(ValveCommands, ThousandQueuedCommandsAreAppliedInOrder) {
  const GasModel model = twoValves();
  State state;
  initializeGasState(model, Positions(3, 0), state);
  ValveCommandQueue queue;
  for (int i = 0; i < 1000; ++i) queue.push({"inlet", ValveAction::SetFraction, i / 999.0});
  // Drained in order received.
  ValveCommandQueue copy;
  for (int i = 0; i < 1000; ++i) copy.push({"inlet", ValveAction::SetFraction, i / 999.0});
  const std::vector<ValveCommand> drained = copy.drain();
  ASSERT_EQ(drained.size(), 1000u);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(drained[static_cast<size_t>(i)].value, i / 999.0);
  EXPECT_EQ(copy.size(), 0u);
  // Applied in order: the last one wins; a bad one in the middle is rejected and counted.
  queue.push({"inlet", ValveAction::SetFraction, 2.0});
  queue.push({"inlet", ValveAction::SetFraction, 0.25});
  std::vector<std::string> errors;
  EXPECT_EQ(queue.applyPending(model, state, &errors), 1001);
  EXPECT_EQ(state.valve_open_fraction[0], 0.25);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(state.valve_commands_rejected, 1);
  EXPECT_EQ(state.valve_command_last_error, errors[0]);
  EXPECT_EQ(queue.size(), 0u);
}

// Four threads push 250 commands each while this thread drains: every command arrives once, each
// pusher's in its own order. The drain loop ends when every pusher is done and the queue is empty
// (no count to wait for: a lost command fails the count check instead of hanging the test), or
// after a hang guard of 60 s that fails the test.
TEST(ValveCommands, ConcurrentPushersKeepTheirOwnOrder) {
  ValveCommandQueue queue;
  std::atomic<int> done{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&queue, &done, t] {
      for (int i = 0; i < 250; ++i) queue.push({"v" + std::to_string(t), ValveAction::SetFraction, i / 250.0});
      done.fetch_add(1);
    });
  }
  std::vector<ValveCommand> received;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool timed_out = false;
  for (;;) {
    const bool all_pushed = done.load() == 4;  // read before the drain: nothing is pushed after it
    for (const ValveCommand& c : queue.drain()) received.push_back(c);
    if (all_pushed) break;
    if (std::chrono::steady_clock::now() > deadline) {
      timed_out = true;
      break;
    }
    std::this_thread::yield();
  }
  for (auto& thread : threads) thread.join();
  EXPECT_FALSE(timed_out) << "the pushers did not finish within 60 s";
  EXPECT_EQ(queue.size(), 0u);
  std::vector<double> last(4, -1.0);
  std::vector<int> count(4, 0);
  for (const ValveCommand& c : received) {
    ASSERT_EQ(c.valve.size(), 2u) << c.valve;
    const int t = c.valve[1] - '0';
    ASSERT_GE(t, 0);
    ASSERT_LT(t, 4);
    EXPECT_GT(c.value, last[static_cast<size_t>(t)]);
    last[static_cast<size_t>(t)] = c.value;
    ++count[static_cast<size_t>(t)];
  }
  EXPECT_EQ(received.size(), 1000u);
  EXPECT_EQ(count, std::vector<int>(4, 250));
}
