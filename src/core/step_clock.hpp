#pragma once
/// @file step_clock.hpp
/// The wall clock of the Simulator's per-term profile (simulator.cpp, simulator_implicit.cpp).
#include <chrono>

namespace inflatable_deployment {
namespace core {

using Clock = std::chrono::steady_clock;

/// Seconds of wall time since `start`.
inline double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace core
}  // namespace inflatable_deployment
