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
double computeBarForces(const BarModel& bars, bool tension_only, const Positions& x, Forces& force);

class CableTerm : public ForceTerm {
 public:
  const char* name() const override { return "cable"; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
};

}  // namespace core
}  // namespace inflatable_deployment
