#pragma once
/// @file cable.hpp
/// Two-node bars: tension-only cables (METHOD.md 1.4, E A / L0, zero force in compression) and,
/// with tension_only = false, the bilateral tie springs of tie.hpp.
/// Bar b between a and b: stretch s = l - L0; T = k s (cables: 0 if s <= 0);
/// f_a = T (x_b - x_a) / l = -f_b; energy 1/2 k s^2.

#include <vector>

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

/// Adds the bar forces at x to force; returns the energy [J]. Serial (bars are few).
/// Bar forces at time t [s]: rest length L0 + max(0, 1 - t / closing_time_s) x folded excess
/// (JointParams). Returns the elastic energy [J] (time-dependent while closing: the mechanism
/// drawing the lines in does work that the energy balance does not book).
double computeBarForces(const BarModel& bars, bool tension_only, const Positions& x, Forces& force, double time_s = 1e300);

/// Tension-only cables (METHOD.md 1.4). With BarModel::take_up_slack, a stowed cable longer than
/// its design length L0 starts at its stowed length and takes up its slack as its ends approach:
/// rest length r_b = max(L0, min(r_b, |x_b - x_a|)), updated before the force (so only while
/// slack: the stored energy stays 0 through the change, and the term stays conservative). It
/// never pulls its ends together; once they part again it is taut at the shortest distance so
/// far, and from L0 on it is the plain cable. Measured on the antenna: drawing the cables in over
/// closing_time_s instead (1 s) pulled torus ring 21 towards the lens at 0.67 m/s with the cable's
/// full stiffness (E A = 1.5e5 N) and folded torus hinges 21 and 22 shut. Without take-up the
/// bars close over closing_time_s as the ties do.
class CableTerm : public ForceTerm {
 public:
  const char* name() const override { return "cable"; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
  /// Current rest lengths with take-up [m] (empty until the first compute()).
  const std::vector<double>& restLengths() const { return rest_; }

 private:
  std::vector<double> rest_;
};

}  // namespace core
}  // namespace inflatable_deployment
