#pragma once
/// @file cable.hpp
/// Two-node bars: tension-only cables (METHOD.md 1.4, E A / L0, zero force in compression) and,
/// with tension_only = false, the bilateral tie springs of tie.hpp.
/// Bar b between a and b: stretch s = l - L0; T = k s (cables: 0 if s <= 0);
/// f_a = T (x_b - x_a) / l = -f_b; energy 1/2 k s^2.

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

/// Adds the bar forces at x to force; returns the energy [J]. Serial (bars are few).
/// Bar forces at time t [s]: rest length L0 + max(0, 1 - t / closing_time_s) x folded excess
/// (JointParams). Returns the elastic energy [J] (time-dependent while closing: the mechanism
/// drawing the lines in does work that the energy balance does not book).
double computeBarForces(const BarModel& bars, bool tension_only, const Positions& x, Forces& force, double time_s = 1e300);

class CableTerm : public ForceTerm {
 public:
  const char* name() const override { return "cable"; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
};

}  // namespace core
}  // namespace inflatable_deployment
