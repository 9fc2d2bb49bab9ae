/// @file simulator_implicit.cpp
/// The Simulator's backward-Euler steps and the "auto" switch (simulator.hpp; the algebra in
/// implicit.hpp). The explicit step and the books both share are in simulator.cpp, the term
/// bookkeeping in simulator_terms.cpp.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "step_clock.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

/// "auto" leaves backward Euler when the motion carried on over a step (x + h v, v) leaves this
/// fraction of the forces in balance unbalanced (a load struck: backward Euler's damping keeps
/// the kinetic energy of the response too small to tell) [-], on two steps running. Not on the
/// first backward-Euler step after a switch, whose v is the explicit steps' (residual vibration
/// carried over h).
constexpr double kUnbalancedFraction = 0.1;

}  // namespace

void Simulator::setMode(State& state, bool implicit) {
  const double dt = implicit ? implicit_step_s_ : choice_.substep_s;
  if (implicit_mode_ && !implicit && state.node_velocity.cols() == state.node_position.cols()) {
    // Back to central differences: x(t - dt) that gives the velocity reached.
    state.node_position_prev = state.node_position - dt * state.node_velocity;
  }
  implicit_mode_ = implicit;
  implicit_run_ = 0;
  unbalanced_run_ = 0;
  jacobian_valid_ = false;
  for (Slot& slot : slots_) slot.term->timeStepChanged(dt, implicit);
}

void Simulator::chooseMode(State& state) {
  if (scheme_ == Scheme::Explicit) return;
  if (state.steps == 0) {  // a new run
    quiet_steps_ = 0;
    implicit_mode_ = false;
    setMode(state, scheme_ == Scheme::Implicit && !explicit_only_);
    return;
  }
  const IntegratorParams& p = model_->scenario.integrator;
  if (explicit_only_ || scheme_ == Scheme::Implicit) {
    const bool want = !explicit_only_;
    if (want != implicit_mode_) setMode(state, want);
    return;
  }
  const double strain = std::max(state.energy.strain, 0.0);
  const double kinetic = state.energy.kinetic;
  if (!implicit_mode_) {
    const bool quiet = state.time_s >= p.implicit_after_s && kinetic < p.implicit_below_kinetic_ratio * strain;
    quiet_steps_ = quiet ? quiet_steps_ + 1 : 0;
    if (quiet_steps_ >= p.implicit_dwell_steps) {
      setMode(state, true);
      ++state.integrator.switches;
    }
  } else if (kinetic > 4.0 * p.implicit_below_kinetic_ratio * strain || !state.integrator.newton_converged ||
             unbalanced_run_ >= 2) {
    setMode(state, false);
    quiet_steps_ = 0;
    ++state.integrator.switches;
  }
}

void Simulator::evaluateImplicit(const StepContext& ctx, const Positions& x, const Velocities& v, bool slots, Forces* sum) {
  for (Slot& slot : slots_) {
    if (slot.implicit != 1) continue;
    double energy = 0.0;
    if (slots) {
      slot.force.setZero();
      slot.term->implicitForce(ctx, x, v, slot.force, energy);
      slot.energy = energy;
    } else if (!slot.stiffness) {
      slot.term->implicitForce(ctx, x, v, *sum, energy);
    }
  }
}

bool Simulator::advanceImplicit(State& state, double h) {
  const Model& m = *model_;
  const int n = m.numNodes();
  const double t = state.time_s;
  const IntegratorParams& params = m.scenario.integrator;
  StepContext ctx{m, state, t, h};
  computeTerms(ctx);
  for (const Slot& slot : slots_) {
    if (!slot.force.allFinite() || !std::isfinite(slot.energy)) {
      pause(state, nonFiniteTermReason(t));
      return false;
    }
  }
  const auto update_start = Clock::now();
  double newton_seconds = 0.0, jacobian_seconds = 0.0, factor_seconds = 0.0;  // jacobian_seconds includes factor_seconds
  const auto no_block = [](int, int, const Mat3&) {};
  if (!system_) {
    // Which terms take part, and how; then the couplings (differenced: triangles and the
    // differenced terms' own; all: those, bars and the analytic terms' own).
    for (Positions* buffer : {&v_start_, &v_iter_, &dv_, &ddv_, &x_iter_, &f_explicit_, &f_iter_, &residual_}) buffer->setZero(3, n);
    for (Slot& slot : slots_) {
      double energy = 0.0;
      slot.implicit = slot.term->implicitForce(ctx, state.node_position, state.node_velocity, f_iter_, energy) ? 1 : 0;
      slot.stiffness = slot.implicit == 1 && slot.term->implicitStiffness(ctx, state.node_position, no_block);
    }
    std::vector<std::pair<int, int>> differenced, pairs;
    const Triangles& tri = m.assembly.triangles;
    for (int k = 0; k < tri.cols(); ++k) {
      differenced.emplace_back(tri(0, k), tri(1, k));
      differenced.emplace_back(tri(1, k), tri(2, k));
      differenced.emplace_back(tri(2, k), tri(0, k));
    }
    for (const BarModel* bars : {&m.cables, &m.restraints, &m.ties}) {
      for (int b = 0; b < bars->numBars(); ++b) pairs.emplace_back(bars->bar_node(0, b), bars->bar_node(1, b));
    }
    for (const Slot& slot : slots_) {
      if (slot.implicit == 1) slot.term->implicitCouplings(slot.stiffness ? pairs : differenced);
    }
    system_ = std::make_unique<ImplicitSystem>(m.node_mass, m.node_damping, m.node_fixed, pairs, differenced);
  }
  f_explicit_.setZero();
  for (Slot& slot : slots_) {
    if (slot.implicit == 0) f_explicit_ += slot.force;
    slot.energy_start = slot.energy;
  }
  const Positions& x0 = state.node_position;
  const double* mass = m.node_mass.data();
  const double* damping = m.node_damping.data();
  const char* fixed = m.node_fixed.data();
  v_start_ = state.node_velocity;
  for (int i = 0; i < n; ++i) {
    if (fixed[i]) v_start_.col(i).setZero();
  }
  dv_.setZero();
  double length = 0.0;
  if (m.numTriangles() > 0) length = m.membrane.edge_rest_length_sq.cwiseSqrt().mean();
  const double perturbation = 1e-7 * (length > 0.0 ? length : 1.0);

  // Newton
  const auto newton_start = Clock::now();
  bool converged = false;
  int solves = 0, halvings = 0, formed = 0;
  double relative = 0.0, accepted = 0.0;  // the residual of the iterate solved from
  for (int it = 0;; ++it) {
    v_iter_ = v_start_ + dv_;
    x_iter_ = x0 + h * v_iter_;
    evaluateImplicit(ctx, x_iter_, v_iter_, true, nullptr);
    f_iter_ = f_explicit_;
    for (const Slot& slot : slots_) {
      if (slot.implicit == 1) f_iter_ += slot.force;
    }
    // |R| in the mass norm, relative to the forces in balance (h sum over terms of |f|, and M dv)
    double r2 = 0.0, s2 = 0.0;
    for (int i = 0; i < n; ++i) {
      if (fixed[i] || !(mass[i] > 0.0)) {
        residual_.col(i).setZero();
        continue;
      }
      for (int b = 0; b < 3; ++b) {
        const double hf = h * (f_iter_(b, i) - damping[i] * v_iter_(b, i));
        const double r = mass[i] * dv_(b, i) - hf;
        residual_(b, i) = -r;
        double magnitude = std::abs(mass[i] * dv_(b, i)) + h * std::abs(damping[i] * v_iter_(b, i));
        for (const Slot& slot : slots_) magnitude += h * std::abs(slot.force(b, i));
        r2 += r * r / mass[i];
        s2 += magnitude * magnitude / mass[i];
      }
    }
    relative = std::sqrt(r2 / std::max(s2, 1e-300));
    if (it == 0) state.integrator.predictor_residual = relative;
    if (!std::isfinite(relative)) break;
    if (relative <= params.implicit_tolerance || s2 == 0.0) {
      converged = true;
      break;
    }
    if (it == params.implicit_newton_iterations) break;
    // Backtracking: an increment that raised the residual is halved (up to 4 times).
    if (it > 0 && relative > accepted && halvings < 4) {
      ddv_ *= 0.5;
      dv_ -= ddv_;
      ++halvings;
      continue;
    }
    // A Jacobian afresh at the first iterate when none is valid or it is old, and once more where
    // one from an earlier step contracted the residual by less than 4 (chord Newton, as the gas's).
    const bool slow = it > 0 && relative > 0.25 * accepted && formed < 3;
    accepted = relative;
    halvings = 0;
    if ((it == 0 && (!jacobian_valid_ || jacobian_age_ >= params.implicit_jacobian_reuse)) || slow) {
      const auto start = Clock::now();
      const double factor_before = system_->factorSeconds();
      ddv_.setZero();
      for (const Slot& slot : slots_) {
        if (slot.implicit == 1 && !slot.stiffness) ddv_ += slot.force;  // the differenced terms at the iterate
      }
      jacobian_valid_ = system_->formAndFactor(
          x_iter_, v_iter_, ddv_, h, perturbation,
          [&](const Positions& x, const Velocities& v, Forces& f) { evaluateImplicit(ctx, x, v, false, &f); },
          [&](const ImplicitSystem::BlockAdder& add) {
            for (Slot& slot : slots_) {
              if (slot.stiffness) slot.term->implicitStiffness(ctx, x_iter_, add);
            }
          });
      jacobian_age_ = 0;
      ++formed;
      ++state.integrator.jacobians;
      const double factor = system_->factorSeconds() - factor_before;
      jacobian_seconds += secondsSince(start);
      factor_seconds += factor;
      if (!jacobian_valid_) {
        pause(state, "backward Euler: the step matrix M + h C - h J is singular at t = " + toText(t) + " s (step " + toText(h) + " s)");
        return false;
      }
    }
    system_->solve(residual_, ddv_);
    dv_ += ddv_;
    ++solves;
  }
  ++jacobian_age_;
  if (!converged) jacobian_valid_ = false;  // a fresh Jacobian next step
  newton_seconds = secondsSince(newton_start) - jacobian_seconds;
  if (!converged) ++state.integrator.unconverged_steps;

  // Guard: positions
  if (!x_iter_.allFinite()) {
    std::ostringstream why;
    why.precision(9);
    for (int i = 0; i < n; ++i) {
      if (!x_iter_.col(i).allFinite()) {
        why << "backward Euler: non-finite position of node " << i << " at t = " << t << " s (Newton residual " << relative << ")";
        break;
      }
    }
    pause(state, why.str());
    return false;
  }

  // Books at the unfiltered end of the step (positions x_iter_, velocities v_iter_)
  EnergyState e = state.energy;
  const int num = 3 * n;
  const double* xu = x_iter_.data();
  const double* xs = x0.data();
  auto work = [&](const Forces& f) {
    const double* fp = f.data();
    return sum_(num, [&](int k) { return fp[k] * (xu[k] - xs[k]); });
  };
  auto kineticOf = [&](const Velocities& v) {  // of the free nodes [J]
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!fixed[i]) sum += 0.5 * mass[i] * v.col(i).squaredNorm();
    }
    return sum;
  };
  auto implicitPotential = [&] {  // of the implicit conservative terms, as last evaluated [J]
    double sum = 0.0;
    for (const Slot& slot : slots_) {
      if (slot.implicit == 1 && slot.term->kind() == ForceKind::Conservative) sum += slot.energy;
    }
    return sum;
  };
  double kinetic = kineticOf(v_iter_), dv_m_dv = 0.0, mass_damping = 0.0;
  for (int i = 0; i < n; ++i) {
    if (fixed[i]) continue;
    dv_m_dv += mass[i] * dv_.col(i).squaredNorm();
    mass_damping -= damping[i] * v_iter_.col(i).dot(x_iter_.col(i) - x0.col(i));
  }
  double u_start = 0.0, f_dx = 0.0;
  for (const Slot& slot : slots_) {
    const ForceKind kind = slot.term->kind();
    if (kind == ForceKind::Conservative) {
      e.external_work_sum += slot.term->drivenWork();
      if (slot.implicit == 1) {
        u_start += slot.energy_start;
        f_dx += work(slot.force);
      }
      continue;
    }
    (kind == ForceKind::External ? e.external_work_sum : e.damping_work_sum) += work(slot.force);
  }
  const double u_end = implicitPotential();
  const double numerical = 0.5 * dv_m_dv - (u_end - u_start + f_dx);
  e.damping_work_sum += mass_damping - numerical;
  e.numerical_dissipated += numerical;

  // Collision filter, booked as the change of kinetic and implicit potential energy it made
  x_next_ = x_iter_;
  double filter_seconds = 0.0, u_now = u_end;
  for (Slot& slot : slots_) {
    if (!slot.term->filtersUpdate()) continue;
    const auto start = Clock::now();
    const bool changed = slot.term->filterUpdate(ctx, x_next_);
    filter_seconds += secondsSince(start);
    if (!changed) continue;
    // The implicit terms at the filtered positions (their potentials booked below)
    v_iter_ = (x_next_ - x0) / h;
    const double kinetic_filtered = kineticOf(v_iter_);
    evaluateImplicit(ctx, x_next_, v_iter_, true, nullptr);
    const double u_filtered = implicitPotential();
    e.damping_work_sum += (kinetic_filtered + u_filtered) - (kinetic + u_now);
    kinetic = kinetic_filtered;
    u_now = u_filtered;
  }
  if (x_unfiltered_.size() > 0) {
    filter_profile_.seconds += filter_seconds;
    ++filter_profile_.calls;
  }

  // Potentials: the implicit terms' at the end of the step, the others' at x(t)
  double strain = 0.0, contact = 0.0, other = 0.0;
  for (const Slot& slot : slots_) {
    if (slot.term->kind() == ForceKind::Conservative) (slot.book == 0 ? strain : slot.book == 1 ? contact : other) += slot.energy;
  }
  e.kinetic = kinetic;
  e.strain = strain;
  e.contact = contact;
  e.potential_other = other;
  e.external_work = e.external_work_sum;
  e.dissipated = -e.damping_work_sum;
  e.time_s = t + h;
  if (state.steps == 0) {  // the initial energy: the start of the step
    const double start_kinetic = kineticOf(v_start_);
    double start_potential = 0.0;
    for (const Slot& slot : slots_) {
      if (slot.term->kind() == ForceKind::Conservative) start_potential += slot.energy_start;
    }
    e.initial = start_kinetic + start_potential;
  }
  setBalanceError(e);
  if (!runawayGuard(state, x_next_, t, h)) return false;
  if (!kineticGuard(state, e, x_next_, t)) return false;

  // Commit x(t + h)
  commitStep(state, e, f_iter_, t, h);
  IntegratorDiagnostics& d = state.integrator;
  d.implicit = true;
  ++d.implicit_steps;
  ++implicit_run_;
  unbalanced_run_ = implicit_run_ >= 2 && d.predictor_residual > kUnbalancedFraction ? unbalanced_run_ + 1 : 0;
  d.newton_iterations = solves;
  d.newton_residual = relative;
  d.newton_converged = converged;
  d.implicit_time_s += h;
  jacobian_profile_.seconds += jacobian_seconds - factor_seconds;
  ++jacobian_profile_.calls;
  factor_profile_.seconds += factor_seconds;
  ++factor_profile_.calls;
  solve_profile_.seconds += newton_seconds;
  ++solve_profile_.calls;
  update_profile_.seconds += secondsSince(update_start) - filter_seconds - newton_seconds - jacobian_seconds;
  ++update_profile_.calls;

  finishTerms(state, t, h);
  return true;
}

}  // namespace core
}  // namespace inflatable_deployment
