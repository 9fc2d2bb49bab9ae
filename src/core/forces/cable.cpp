#include "inflatable_deployment/core/forces/cable.hpp"

#include <algorithm>
#include <cmath>

namespace inflatable_deployment {
namespace core {

namespace {

/// Force of one bar a-b of rest length `rest` [m] and stiffness k [N/m] added to `force` (if not
/// null); its elastic energy [J]. A tension-only bar (or one of zero length) shorter than `rest`
/// does nothing.
double addBarForce(int na, int nb, double rest, double k, bool tension_only, const Positions& x, Forces* force) {
  const Vec3 d = x.col(nb) - x.col(na);
  const double l = d.norm();
  const double stretch = l - rest;
  if ((tension_only && stretch <= 0.0) || !(l > 0.0)) return 0.0;
  if (force != nullptr) {
    const Vec3 f = (k * stretch / l) * d;
    force->col(na) += f;
    force->col(nb) -= f;
  }
  return 0.5 * k * stretch * stretch;
}

/// Forces (if `force` is not null) and energy of all bars with the rest lengths of time t.
double barForces(const BarModel& bars, bool tension_only, const Positions& x, Forces* force, double time_s) {
  // Stowed bars longer than their design length are drawn in over closing_time_s.
  const double excess_factor =
      bars.closing_time_s > 0.0 ? std::max(0.0, 1.0 - time_s / bars.closing_time_s) : 0.0;
  const bool closing = excess_factor > 0.0 && bars.bar_folded_excess.size() == bars.numBars();
  double energy = 0.0;
  for (int b = 0; b < bars.numBars(); ++b) {
    const double rest = bars.bar_rest_length(b) + (closing ? excess_factor * bars.bar_folded_excess(b) : 0.0);
    energy += addBarForce(bars.bar_node(0, b), bars.bar_node(1, b), rest, bars.bar_axial_stiffness(b), tension_only, x, force);
  }
  return energy;
}

/// The work a mechanism does by changing a bar's rest length by dr [m] (booked as driven work):
/// -(F_prev + F) / 2 dr [J], against the mean of the bar force [N] applied at the previous step and
/// at this one, the trapezoid the energy books use for the motion. (U(x, r) - U(x, r_prev) is first
/// order, and wrong when the rest length follows the load within a step, as a slipping reel's does:
/// U(x, r_prev) then holds the stretch k dl of the step's motion dl, a spurious k dl^2 / 2.)
double restChangeWork(double force_prev_n, double force_n, double dr_m) { return -0.5 * (force_prev_n + force_n) * dr_m; }

/// The stowed rest lengths: design + folded excess (design alone without an excess vector) [m].
std::vector<double> stowedRestLengths(const BarModel& bars) {
  const int num = bars.numBars();
  std::vector<double> rest(static_cast<std::size_t>(num));
  for (int b = 0; b < num; ++b) {
    rest[static_cast<std::size_t>(b)] = bars.bar_rest_length(b) + (bars.bar_folded_excess.size() == num ? bars.bar_folded_excess(b) : 0.0);
  }
  return rest;
}

}  // namespace

double computeBarForces(const BarModel& bars, bool tension_only, const Positions& x, Forces& force, double time_s) {
  return barForces(bars, tension_only, x, &force, time_s);
}

double barEnergy(const BarModel& bars, bool tension_only, const Positions& x, double time_s) {
  return barForces(bars, tension_only, x, nullptr, time_s);
}

void addBarStiffness(const BarModel& bars, bool tension_only, const Positions& x, const std::vector<double>* rest, double time_s,
                     const std::function<void(int, int, const Mat3&)>& add) {
  const double excess_factor =
      bars.closing_time_s > 0.0 ? std::max(0.0, 1.0 - time_s / bars.closing_time_s) : 0.0;
  const bool closing = excess_factor > 0.0 && bars.bar_folded_excess.size() == bars.numBars();
  for (int b = 0; b < bars.numBars(); ++b) {
    const double r = rest != nullptr ? (*rest)[static_cast<std::size_t>(b)]
                                     : bars.bar_rest_length(b) + (closing ? excess_factor * bars.bar_folded_excess(b) : 0.0);
    const int na = bars.bar_node(0, b), nb = bars.bar_node(1, b);
    const Vec3 d = x.col(nb) - x.col(na);
    const double l = d.norm();
    if ((tension_only && l <= r) || !(l > 0.0)) continue;
    const Vec3 u = d / l;
    const Mat3 uu = u * u.transpose();
    const Mat3 k = bars.bar_axial_stiffness(b) * (uu + (1.0 - r / l) * (Mat3::Identity() - uu));
    add(na, na, k);
    add(nb, nb, k);
    add(na, nb, -k);
    add(nb, na, -k);
  }
}

void BarClosingWork::update(const BarModel& bars, bool tension_only, const Positions& x, double time_s, long long steps) {
  const int num = bars.numBars();
  const bool closing = bars.closing_time_s > 0.0 && bars.bar_folded_excess.size() == num;
  if (steps == 0 || static_cast<int>(force_.size()) != num) {  // a new run
    force_.assign(static_cast<std::size_t>(num), 0.0);
    previous_time_s_ = time_s;
  }
  const bool moving = closing && steps > 0 && previous_time_s_ < bars.closing_time_s && time_s > previous_time_s_;
  auto factor = [&](double t) { return closing ? std::max(0.0, 1.0 - t / bars.closing_time_s) : 0.0; };
  const double f_now = factor(time_s), f_before = factor(previous_time_s_);
  work_ = 0.0;
  for (int b = 0; b < num; ++b) {
    const auto q = static_cast<std::size_t>(b);
    const double excess = closing ? bars.bar_folded_excess(b) : 0.0;
    const double rest = bars.bar_rest_length(b) + f_now * excess;
    double tension = bars.bar_axial_stiffness(b) * ((x.col(bars.bar_node(1, b)) - x.col(bars.bar_node(0, b))).norm() - rest);
    if (tension_only) tension = std::max(0.0, tension);
    if (moving) work_ += restChangeWork(force_[q], tension, (f_now - f_before) * excess);
    force_[q] = tension;
  }
  previous_time_s_ = time_s;
}

double CableTerm::compute(StepContext& ctx, Forces& force) {
  const BarModel& bars = ctx.model.cables;
  if (!bars.take_up_slack && bars.reel_in_at_s > 0.0) return payOutThenReelIn(ctx, force);
  if (!bars.take_up_slack) {
    const double energy = computeBarForces(bars, true, ctx.state.node_position, force, ctx.time_s);
    closing_.update(bars, true, ctx.state.node_position, ctx.time_s, ctx.state.steps);
    driven_ = closing_.lastWork();
    return energy;
  }
  const Positions& x = ctx.state.node_position;
  const int num = bars.numBars();
  driven_ = 0.0;  // taking up slack changes the rest length only at zero tension
  if (ctx.state.steps == 0 || static_cast<int>(rest_.size()) != num) rest_ = stowedRestLengths(bars);  // a new run
  double energy = 0.0;
  for (int b = 0; b < num; ++b) {
    const int na = bars.bar_node(0, b), nb = bars.bar_node(1, b);
    const double l = (x.col(nb) - x.col(na)).norm();
    double& rest = rest_[static_cast<std::size_t>(b)];
    if (l < rest) rest = std::max(bars.bar_rest_length(b), l);  // slack: take it up
    energy += addBarForce(na, nb, rest, bars.bar_axial_stiffness(b), true, x, &force);
  }
  return energy;
}

double CableTerm::payOutThenReelIn(StepContext& ctx, Forces& force) {
  const BarModel& bars = ctx.model.cables;
  const Positions& x = ctx.state.node_position;
  const int num = bars.numBars();
  if (ctx.state.steps == 0 || static_cast<int>(rest_.size()) != num) {  // a new run: the stowed lengths
    rest_ = stowedRestLengths(bars);
    tension_.assign(static_cast<std::size_t>(num), 0.0);
    reeling_ = false;
    clutch_released_ = false;
  }
  const double t = ctx.time_s;
  if (t >= bars.reel_in_at_s && !reeling_) {
    // The reel takes up the slack first: it starts from the paid-out length or the present
    // distance, whichever is shorter, so every cable is taut from the start. (From the paid-out
    // lengths, the cables whose ends had come closer since stayed slack while the others hauled,
    // and the hoisted lens was pulled sideways into a tube.)
    reel_from_ = rest_;
    for (int b = 0; b < num; ++b) {
      const auto q = static_cast<std::size_t>(b);
      const double l = (x.col(bars.bar_node(1, b)) - x.col(bars.bar_node(0, b))).norm();
      reel_from_[q] = std::max(bars.bar_rest_length(b), std::min(rest_[q], l));
    }
    schedule_from_s_ = bars.reel_in_at_s;
    schedule_to_s_ = bars.reel_in_at_s + bars.closing_time_s;
    reeling_ = true;
  }
  bool slip = bars.reel_tension_n > 0.0;
  if (slip && reeling_ && !clutch_released_) {
    bool lift = bars.reel_tension_until_s > 0.0 && t >= bars.reel_tension_until_s;
    if (!lift && bars.reel_tension_lift_length_m > 0.0 && num > 0) {  // the load has come close
      double excess = 0.0;
      for (int b = 0; b < num; ++b) excess += (x.col(bars.bar_node(1, b)) - x.col(bars.bar_node(0, b))).norm() - bars.bar_rest_length(b);
      lift = excess / num <= bars.reel_tension_lift_length_m;
    }
    if (lift) {
      // The clutch's limit is lifted: the reel goes on from the lengths it has reached, on a new
      // linear schedule to the design length at the end of the reel time, or half a reel time
      // from now if later (continuous: the slipped cables do not jump to the old schedule).
      reel_from_ = rest_;
      schedule_to_s_ = std::max(schedule_to_s_, t + 0.5 * bars.closing_time_s);
      schedule_from_s_ = t;
      clutch_released_ = true;
    }
  }
  if (clutch_released_) slip = false;
  // The share of the way from reel_from_ to the design length still to go.
  const double left = schedule_to_s_ > schedule_from_s_
                          ? std::max(0.0, 1.0 - (t - schedule_from_s_) / (schedule_to_s_ - schedule_from_s_))
                          : 0.0;
  double energy = 0.0, driven = 0.0;
  for (int b = 0; b < num; ++b) {
    const auto q = static_cast<std::size_t>(b);
    const int na = bars.bar_node(0, b), nb = bars.bar_node(1, b);
    const double k = bars.bar_axial_stiffness(b);
    const double l = (x.col(nb) - x.col(na)).norm();
    const double rest_before = rest_[q];
    if (reeling_) {
      const double design = bars.bar_rest_length(b);
      if (rest_[q] > design) {  // still reeling in; locked at the design length once there
        double r = design + left * (reel_from_[q] - design);
        // A slip clutch: pulled harder than the limit, the reel gives line out.
        if (slip && k > 0.0) r = std::max(r, l - bars.reel_tension_n / k);
        rest_[q] = std::max(design, r);
      }
    } else {
      rest_[q] = std::max(rest_[q], l);  // paid out: never taut
    }
    const double e = addBarForce(na, nb, rest_[q], k, true, x, &force);
    const double tension = k * std::max(0.0, l - rest_[q]);
    // Only the reel does work: paying out happens at zero tension (booking U(x, r_old) there, the
    // stretch of one step's motion at k = E A / L0, came to -300 J over a second of the antenna).
    // The reel's work is restChangeWork (the slipping clutch's r follows the load within a step:
    // U(x, r) - U(x, r_prev) booked some 500 J/s of spurious k dl^2 / 2 in the antenna's hoist).
    if (reeling_) driven += restChangeWork(tension_[q], tension, rest_[q] - rest_before);
    tension_[q] = tension;
    energy += e;
  }
  driven_ = ctx.state.steps > 0 ? driven : 0.0;
  return energy;
}

bool CableTerm::implicitForce(const StepContext& ctx, const Positions& x, const Velocities& /*v*/, Forces& force, double& energy) {
  const BarModel& bars = ctx.model.cables;
  const bool own_rest = bars.take_up_slack || bars.reel_in_at_s > 0.0;
  if (!own_rest || static_cast<int>(rest_.size()) != bars.numBars()) {
    energy = computeBarForces(bars, true, x, force, ctx.time_s);
    return true;
  }
  energy = 0.0;
  for (int b = 0; b < bars.numBars(); ++b) {
    energy += addBarForce(bars.bar_node(0, b), bars.bar_node(1, b), rest_[static_cast<std::size_t>(b)],
                          bars.bar_axial_stiffness(b), true, x, &force);
  }
  return true;
}

bool CableTerm::implicitStiffness(const StepContext& ctx, const Positions& x, const std::function<void(int, int, const Mat3&)>& add) {
  const BarModel& bars = ctx.model.cables;
  const bool own_rest = (bars.take_up_slack || bars.reel_in_at_s > 0.0) && static_cast<int>(rest_.size()) == bars.numBars();
  addBarStiffness(bars, true, x, own_rest ? &rest_ : nullptr, ctx.time_s, add);
  return true;
}

bool RestraintTerm::implicitStiffness(const StepContext& ctx, const Positions& x, const std::function<void(int, int, const Mat3&)>& add) {
  if (!released_) addBarStiffness(ctx.model.restraints, true, x, nullptr, ctx.time_s, add);
  return true;
}

bool RestraintTerm::implicitForce(const StepContext& ctx, const Positions& x, const Velocities& /*v*/, Forces& force, double& energy) {
  energy = released_ ? 0.0 : computeBarForces(ctx.model.restraints, true, x, force, ctx.time_s);
  return true;
}

double RestraintTerm::compute(StepContext& ctx, Forces& force) {
  const BarModel& bars = ctx.model.restraints;
  if (ctx.state.steps == 0) released_ = false;  // a new run
  driven_ = 0.0;
  if (ctx.time_s < bars.release_at_s) return computeBarForces(bars, true, ctx.state.node_position, force, ctx.time_s);
  if (!released_) {  // cut this step: U(x, t) - U(x, t_prev) = 0 - U(x, t_prev)
    released_ = true;
    if (ctx.state.steps > 0) driven_ = -barEnergy(bars, true, ctx.state.node_position, ctx.time_s);
  }
  return 0.0;
}

}  // namespace core
}  // namespace inflatable_deployment
