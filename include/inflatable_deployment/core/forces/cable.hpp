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
/// (JointParams). Returns the elastic energy [J]; it depends on time while closing.
double computeBarForces(const BarModel& bars, bool tension_only, const Positions& x, Forces& force, double time_s = 1e300);
/// The elastic energy [J] of the bars at x with the rest lengths of time t [s] (no forces).
double barEnergy(const BarModel& bars, bool tension_only, const Positions& x, double time_s);
/// The stiffness -df/dx of the bars at x [N/m], with the rest lengths `rest` (one per bar) or, if
/// null, those of time t: per bar in tension (or any bilateral bar), K = k (u u^T + (1 - L / l)
/// (I - u u^T)), u = (x_b - x_a) / l, added as K to (a, a) and (b, b) and -K to (a, b) and (b, a).
void addBarStiffness(const BarModel& bars, bool tension_only, const Positions& x, const std::vector<double>* rest, double time_s,
                     const std::function<void(int, int, const Mat3&)>& add);

/// The closing mechanism's work on bars drawn in over closing_time_s: per compute at time t,
/// -(F_prev + F) / 2 x (r(t) - r(t_prev)) per bar [J], the rest-length change against the mean of
/// the bar force applied at the previous and at this step (the trapezoid the energy books use for
/// the motion; U(x_t, t) - U(x_t, t_prev) was first order: 9 % off at step 100 of the closing-tie
/// test); 0 once closed.
class BarClosingWork {
 public:
  /// Call after the forces of time t at x.
  void update(const BarModel& bars, bool tension_only, const Positions& x, double time_s, long long steps);
  double lastWork() const { return work_; }

 private:
  double previous_time_s_ = 0.0;
  double work_ = 0.0;
  std::vector<double> force_;  ///< each bar's force at the last update [N]
};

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
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
  /// Current rest lengths with take-up [m] (empty until the first compute()).
  const std::vector<double>& restLengths() const { return rest_; }
  double drivenWork() const override { return driven_; }
  /// At the rest lengths of the step's compute() (taken up, paid out, reeled or closing).
  bool implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) override;
  bool implicitStiffness(const StepContext& ctx, const Positions& x, const std::function<void(int, int, const Mat3&)>& add) override;

 private:
  /// BarModel::reel_in_at_s > 0: paid out (rest length max(rest, distance)) before that time,
  /// then reeled in linearly to the design length over closing_time_s; the reel's work
  /// -(T_old + T_new) / 2 (r_new - r_old) is booked as driven work.
  double payOutThenReelIn(StepContext& ctx, Forces& force);
  std::vector<double> rest_;
  std::vector<double> reel_from_;
  std::vector<double> tension_;  ///< reel mode: each cable's tension at the last compute() [N]
  bool reeling_ = false;
  bool clutch_released_ = false;  ///< the slip limit lifted (reel_tension_until_s / _lift_length_m): no slip, re-based schedule
  double schedule_from_s_ = 0.0;  ///< the linear reel schedule runs from this time ...
  double schedule_to_s_ = 0.0;    ///< ... to this one [s] (re-based when the slip limit is lifted)
  double driven_ = 0.0;      ///< the last compute()'s driven work, whatever the mode [J]
  BarClosingWork closing_;
};

/// Restraint cords (Model::restraints): tension-only bars at their stowed length that hold a
/// folded member together until BarModel::release_at_s, then exert nothing. Cutting them removes
/// their elastic energy from the system: that step's drivenWork() is -U (booked as external work).
class RestraintTerm : public ForceTerm {
 public:
  const char* name() const override { return "restraint"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
  double drivenWork() const override { return driven_; }
  bool implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) override;
  bool implicitStiffness(const StepContext& ctx, const Positions& x, const std::function<void(int, int, const Mat3&)>& add) override;
  /// true once the cords have been cut.
  bool released() const { return released_; }

 private:
  bool released_ = false;
  double driven_ = 0.0;
};

}  // namespace core
}  // namespace inflatable_deployment
