#include "inflatable_deployment/core/simulator.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/cable.hpp"
#include "inflatable_deployment/core/forces/damping.hpp"
#include "inflatable_deployment/core/forces/gravity.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/forces/rigid_body.hpp"
#include "inflatable_deployment/core/forces/tie.hpp"
#include "inflatable_deployment/core/parallel.hpp"
#include "step_clock.hpp"

namespace inflatable_deployment {
namespace core {

Simulator::Simulator(std::shared_ptr<const Model> model) : model_(std::move(model)) {
  if (!model_) throw Error("Simulator: null model");
  const Model& m = *model_;
  const IntegratorParams& params = m.scenario.integrator;
  if (params.threads < 0) {
    throw ConfigError("integrator.threads", toText(params.threads),
                      "0 (automatic: 2 above 256 triangles, one per 20,000 triangles beyond 40,000, at most all cores) or a positive count");
  }
  // Loops shared by an OpenMP team pay from kTrianglesPerThread triangles per thread: below that
  // their fork/join cost exceeds the work they share (measured: the 480-triangle validation tube
  // steps 14x slower on 2 threads of a loaded 2-core machine than on 1, the antenna's first
  // second 36.1 s against 23.4 s). Below 2 x that, a second thread takes whole terms instead
  // (the term split: one hand-off per step); it pays above kTrianglesForSplit (docs/PERFORMANCE.md).
  constexpr int kTrianglesPerThread = 20000;
  constexpr int kTrianglesForSplit = 256;
  const int triangles = m.numTriangles();
  const int automatic = std::max(triangles / kTrianglesPerThread, triangles > kTrianglesForSplit ? 2 : 1);
  threads_ = params.threads > 0 ? params.threads : std::max(1, std::min(omp_get_num_procs(), automatic));
  if (threads_ >= 2 && triangles < 2 * kTrianglesPerThread) {
    loop_threads_ = 1;
    worker_ = std::make_unique<HelperThread>();
    split_on_ = true;
  } else {
    loop_threads_ = threads_;
  }
  stable_ = estimateStableTimeStep(m);
  choice_ = chooseTimeStep(params, stable_);
  // Runaway guard limits: the fastest elastic wave of the membranes, and 10 x the model's size.
  max_speed_m_s_ = params.max_node_speed_m_s;
  if (!(max_speed_m_s_ > 0.0)) {
    max_speed_m_s_ = std::numeric_limits<double>::infinity();
    double fastest = 0.0;
    for (const auto& entry : m.scenario.materials) {
      const MembraneMaterial& mat = entry.second;
      fastest = std::max(fastest, std::sqrt(mat.youngs_modulus_pa / (mat.density_kg_m3 * (1.0 - mat.poisson_ratio * mat.poisson_ratio))));
    }
    if (fastest > 0.0 && std::isfinite(fastest)) max_speed_m_s_ = fastest;
  }
  max_extent_m_ = params.max_extent_m;
  if (!(max_extent_m_ > 0.0)) {
    double size = 0.0;
    for (const Positions* x : {&m.assembly.unstressed, &m.assembly.folded}) {
      if (x->cols() > 0 && x->allFinite()) size = std::max(size, (x->rowwise().maxCoeff() - x->rowwise().minCoeff()).maxCoeff());
    }
    max_extent_m_ = size > 0.0 ? 10.0 * size : std::numeric_limits<double>::infinity();
  }
  if (params.scheme != "explicit") {
    if (!m.rigid_bodies.empty()) {
      throw ConfigError("integrator.scheme", params.scheme,
                        "explicit: the model has a rigid body ('" + m.rigid_bodies.front().name + "'), which the backward-Euler step does not integrate");
    }
    scheme_ = params.scheme == "implicit" ? Scheme::Implicit : Scheme::Auto;
    implicit_step_s_ = params.implicit_time_step_s > 0.0 ? params.implicit_time_step_s : 20.0 * choice_.step_s;
  }
  jacobian_profile_.name = "implicit_jacobian";
  solve_profile_.name = "implicit_newton";
  factor_profile_.name = "implicit_lu";

  const int n = m.numNodes();
  force_total_.setZero(3, n);
  x_next_.setZero(3, n);
  const int nb = static_cast<int>(m.rigid_bodies.size());
  body_com_next_.setZero(3, nb);
  body_orientation_next_.setZero(4, nb);
  body_momentum_next_.setZero(3, nb);
  sum_.reserve(3 * n);
  update_profile_.name = "update";
  filter_profile_.name = "collision_filter";

  // Built-in terms
  if (m.numTriangles() > 0) addSlot(std::make_unique<MembraneTerm>(m));
  if (m.cables.numBars() > 0) addSlot(std::make_unique<CableTerm>());
  if (m.restraints.numBars() > 0) addSlot(std::make_unique<RestraintTerm>());
  if (m.ties.numBars() > 0) addSlot(std::make_unique<TieTerm>());
  if (m.scenario.damping.stiffness_proportional_ratio > 0 && m.numTriangles() > 0) addSlot(std::make_unique<StiffnessDampingTerm>(m));
  if (m.scenario.gravity.enabled) addSlot(std::make_unique<GravityTerm>(m));
}

Simulator::~Simulator() = default;

void Simulator::reset(State& state) const {
  const Model& m = *model_;
  const int n = m.numNodes();
  state = State();
  state.time_step_s = choice_.substep_s;
  state.node_position = m.assembly.folded;
  state.node_position_prev = m.assembly.folded;
  state.node_velocity.setZero(3, n);
  state.node_force.setZero(3, n);

  // Gas: residual gas at the initial pressure and temperature in the design volume
  const GasParams& gas = m.scenario.gas;
  const size_t nc = m.assembly.compartments.size();
  const double cv = gas.specific_gas_constant_j_kgk / std::max(gas.heat_capacity_ratio - 1.0, 1e-12);
  state.compartment_volume.assign(nc, 0.0);
  state.compartment_gas_mass.assign(nc, 0.0);
  state.compartment_internal_energy.assign(nc, 0.0);
  state.compartment_volume_rate.assign(nc, 0.0);
  state.compartment_pressure.assign(nc, gas.initial_pressure_pa);
  state.compartment_temperature.assign(nc, gas.initial_temperature_k);
  state.compartment_mass_flow_in.assign(nc, 0.0);
  state.compartment_mass_flow_out.assign(nc, 0.0);
  for (size_t j = 0; j < nc; ++j) {
    const double volume = m.assembly.compartments[j].design_volume_m3;
    state.compartment_volume[j] = volume;
    if (gas.initial_temperature_k > 0 && gas.specific_gas_constant_j_kgk > 0) {
      state.compartment_gas_mass[j] = gas.initial_pressure_pa * volume / (gas.specific_gas_constant_j_kgk * gas.initial_temperature_k);
    }
    state.compartment_internal_energy[j] = state.compartment_gas_mass[j] * cv * gas.initial_temperature_k;
  }

  // Valves and passages
  const size_t nv = m.scenario.valves.size();
  state.valve_open_fraction.assign(nv, 0.0);
  state.valve_mode.assign(nv, 0);
  state.valve_mass_flow_setpoint.assign(nv, 0.0);
  state.valve_target_pressure.assign(nv, 0.0);
  state.valve_mass_flow.assign(nv, 0.0);
  for (size_t v = 0; v < nv; ++v) {
    const ValveParams& valve = m.scenario.valves[v];
    state.valve_open_fraction[v] = valve.initial_open_fraction;
    state.valve_mode[v] = static_cast<int>(valve.mode);
    state.valve_mass_flow_setpoint[v] = valve.mass_flow_kg_s;
    state.valve_target_pressure[v] = valve.target_pressure_pa;
  }
  const size_t np = m.scenario.passages.size();
  state.passage_open_fraction.assign(np, 0.0);
  state.passage_opened_at_s.assign(np, -1.0);
  state.passage_mass_flow.assign(np, 0.0);
  for (size_t p = 0; p < np; ++p) {
    if (m.scenario.passages[p].initially_open) {
      state.passage_open_fraction[p] = 1.0;
      state.passage_opened_at_s[p] = 0.0;
    }
  }

  // Hinges
  const size_t nh = m.assembly.hinges.size();
  state.hinge_included_angle_rad.assign(nh, 0.0);
  state.hinge_deflection_rad.assign(nh, 0.0);
  state.hinge_moment_nm.assign(nh, 0.0);
  for (size_t h = 0; h < nh; ++h) {
    state.hinge_included_angle_rad[h] = degToRad(m.assembly.hinges[h].initial_included_angle_deg);
    state.hinge_deflection_rad[h] = kPi - state.hinge_included_angle_rad[h];
  }

  // Rigid bodies
  const int nb = static_cast<int>(m.rigid_bodies.size());
  state.rigid_body_position.setZero(3, nb);
  state.rigid_body_position_prev.setZero(3, nb);
  state.rigid_body_orientation.setZero(4, nb);
  state.rigid_body_angular_momentum.setZero(3, nb);
  for (int b = 0; b < nb; ++b) resetRigidBody(m.rigid_bodies[b], b, state);
}

bool Simulator::step(State& state) {
  if (state.pause.paused) return false;
  if (state.node_position.cols() != model_->numNodes() || state.rigid_body_position.cols() != static_cast<int>(model_->rigid_bodies.size())) {
    throw Error("Simulator::step: state not sized for this model (call reset())");
  }
  omp_set_num_threads(loop_threads_);
  // The split's windows count the time inside step() only (not a pause, a paced caller's sleep
  // or its outputs between steps).
  struct BusyTime {
    double* total;
    Clock::time_point start;
    ~BusyTime() {
      if (total) *total += secondsSince(start);
    }
  } busy{worker_ ? &window_busy_s_ : nullptr, Clock::now()};
  if (worker_) updateSplit();
  HelperScope helper(split_active_ ? worker_.get() : nullptr);  // the split's thread also takes the step's range loops
  try {
    chooseMode(state);
    if (implicit_mode_) {
      if (!advanceImplicit(state, implicit_step_s_)) return false;
      return true;
    }
    for (int s = 0; s < choice_.substeps; ++s) {
      if (!advance(state, choice_.substep_s)) return false;
    }
    ++state.integrator.explicit_steps;
    state.integrator.implicit = false;
  } catch (const NumericalError& e) {
    // A term refused the configuration (e.g. contact on an exploded mesh): pause, never hang.
    pause(state, std::string(e.what()) + " at t = " + toText(state.time_s) + " s");
    return false;
  }
  return true;
}

void Simulator::run(State& state, double until_s) {
  while (state.time_s < until_s - 1e-9 * choice_.step_s) {
    if (!step(state)) return;
  }
}

void Simulator::pause(State& state, const std::string& reason) const {
  state.pause.paused = true;
  state.pause.reason = reason;
}

bool Simulator::advance(State& state, double dt) {
  const Model& m = *model_;
  const int n = m.numNodes();
  const double t = state.time_s;
  StepContext ctx{m, state, t, dt};
  computeTerms(ctx);
  const auto update_start = Clock::now();

  // Sum, in fixed term order: per coordinate 0 + f_0 + f_1 + ..., term by term over a chunk of
  // coordinates (the same additions in the same order as a per-coordinate loop over the terms,
  // without its chain of dependent additions and its reload of each term's buffer), and the
  // guard's count of non-finite totals (an integer, so deterministic).
  const int num_slots = static_cast<int>(slots_.size());
  const int coordinates = 3 * n;
  constexpr int kSumChunk = 768;  // coordinates per chunk (256 nodes: 6 KB of the total)
  double* summed = force_total_.data();
  const long long bad_forces = parallelCount((coordinates + kSumChunk - 1) / kSumChunk, n > 256, [&](int c) {
    const int begin = c * kSumChunk, end = std::min(coordinates, begin + kSumChunk);
    for (int i = begin; i < end; ++i) summed[i] = 0.0;
    for (int s = 0; s < num_slots; ++s) {
      const double* f = slots_[s].force.data();
      for (int i = begin; i < end; ++i) summed[i] += f[i];
    }
    int bad = 0;
    for (int i = begin; i < end; ++i) bad += std::isfinite(summed[i]) ? 0 : 1;
    return bad;
  });

  // Guard: NaN / Inf in a buffer
  const double* total = force_total_.data();
  bool energy_bad = false;
  for (const Slot& slot : slots_) energy_bad = energy_bad || !std::isfinite(slot.energy);
  if (bad_forces > 0 || energy_bad) {
    pause(state, nonFiniteTermReason(t));
    return false;
  }

  // Central-difference update, Eqs 21-23: (m/dt^2 + c/2dt) x+ = F + 2m/dt^2 x - (m/dt^2 - c/2dt) x-
  const double* x = state.node_position.data();
  const double* xp = state.node_position_prev.data();
  double* xn = x_next_.data();
  const double* mass = m.node_mass.data();
  const double* damping = m.node_damping.data();
  const char* fixed = m.node_fixed.data();
  const int* body_of = m.node_rigid_body.data();
  const double dt2 = dt * dt;
  // non-finite free-node positions (counted here, guarded below)
  const long long bad_updates = parallelCount(n, n > 256, [&](int i) {
    if (fixed[i]) {
      for (int j = 0; j < 3; ++j) xn[3 * i + j] = x[3 * i + j];
      return 0;
    }
    const double a = mass[i] / dt2, b = damping[i] / (2.0 * dt);
    int bad = 0;
    for (int j = 0; j < 3; ++j) {
      const int k = 3 * i + j;
      xn[k] = (total[k] + 2.0 * a * x[k] - (a - b) * xp[k]) / (a + b);
      if (!std::isfinite(xn[k])) ++bad;
    }
    return bad;
  });

  // Rigid bodies set their attached nodes
  double body_kinetic = 0.0, body_damping_work = 0.0, body_damping_half = 0.0, body_potential = 0.0;
  for (int b = 0; b < static_cast<int>(m.rigid_bodies.size()); ++b) {
    Vec3 com, momentum;
    Eigen::Vector4d orientation;
    const RigidBodyStepResult r = stepRigidBody(m, m.rigid_bodies[b], b, state, force_total_, dt, com, orientation, momentum, x_next_);
    body_com_next_.col(b) = com;
    body_orientation_next_.col(b) = orientation;
    body_momentum_next_.col(b) = momentum;
    body_kinetic += r.kinetic;
    body_damping_work += r.damping_work;
    body_damping_half += r.damping_work_half;
    body_potential += r.gravity_potential;
  }

  // Guard: positions (the update counted its own; rigid bodies may have set their nodes since)
  const double bad_positions = m.rigid_bodies.empty()
                                   ? static_cast<double>(bad_updates)
                                   : sum_(3 * n, [xn](int i) { return std::isfinite(xn[i]) ? 0.0 : 1.0; });
  if (bad_positions > 0) {
    std::ostringstream why;
    why.precision(9);
    for (int i = 0; i < n; ++i) {
      if (!x_next_.col(i).allFinite()) {
        why << "non-finite position of node " << i << " after the update at t = " << t << " s (mass " << m.node_mass(i) << " kg)";
        break;
      }
    }
    pause(state, why.str());
    return false;
  }

  // Guard: runaway, before the filter sizes anything by x(t+dt)
  if (!runawayGuard(state, x_next_, t, dt)) return false;

  // Collision filter (contact): corrections dx of x(t+dt), booked as the impulse force
  // (m/dt^2 + c/2dt) dx that the update turns into dx (Dissipative: trapezoidal work through t,
  // as the other dissipative terms).
  double filter_work = 0.0, filter_work_half = 0.0, filter_seconds = 0.0;
  for (Slot& slot : slots_) {
    if (!slot.term->filtersUpdate()) continue;
    const auto start = Clock::now();
    x_unfiltered_ = x_next_;
    if (slot.term->filterUpdate(ctx, x_next_)) {
      double* f = force_total_.data();
      const double* raw = x_unfiltered_.data();
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < 3; ++j) {
          const int k = 3 * i + j;
          if (xn[k] == raw[k]) continue;
          // The force that moves x(t+dt) by dx through the damped update (m/dt^2 + c/2dt) x+ = ...
          const double impulse_force = (mass[i] / dt2 + damping[i] / (2.0 * dt)) * (xn[k] - raw[k]);
          f[k] += impulse_force;
          filter_work += 0.5 * impulse_force * (xn[k] - xp[k]);
          filter_work_half += 0.5 * impulse_force * (xn[k] - x[k]);
        }
      }
    }
    filter_seconds += secondsSince(start);
  }
  if (x_unfiltered_.size() > 0) {
    filter_profile_.seconds += filter_seconds;
    ++filter_profile_.calls;
  }

  // Energies at t: leapfrog kinetic energy of the free nodes, mass damping work
  const double kinetic_nodes = sum_(n, [&](int i) {
    if (fixed[i] || body_of[i] >= 0) return 0.0;
    double s = 0.0;
    for (int j = 0; j < 3; ++j) s += (x[3 * i + j] - xp[3 * i + j]) * (xn[3 * i + j] - x[3 * i + j]);
    return 0.5 * mass[i] * s / dt2;
  });
  double mass_damping_work = 0.0, mass_damping_half = 0.0;
  if (m.scenario.damping.mass_proportional_ratio != 0.0) {
    const std::pair<double, double> works = sum_.pair(n, [&](int i, double& whole, double& half) {
      if (fixed[i] || body_of[i] >= 0) return;
      double s = 0.0, h = 0.0;
      for (int j = 0; j < 3; ++j) {
        s += (xn[3 * i + j] - xp[3 * i + j]) * (xn[3 * i + j] - xp[3 * i + j]);
        h += (xn[3 * i + j] - xp[3 * i + j]) * (xn[3 * i + j] - x[3 * i + j]);
      }
      whole = -damping[i] * s / (4.0 * dt);
      half = -damping[i] * h / (4.0 * dt);
    });
    mass_damping_work = works.first;
    mass_damping_half = works.second;
  }

  // Books by kind
  EnergyState e = state.energy;
  double strain = 0.0, contact = 0.0, other = body_potential;
  double external_half = 0.0, damping_half = mass_damping_half + body_damping_half + filter_work_half;
  e.damping_work_sum += mass_damping_work + body_damping_work + filter_work;
  for (const Slot& slot : slots_) {
    const ForceKind kind = slot.term->kind();
    if (kind == ForceKind::Conservative) {
      e.external_work_sum += slot.term->drivenWork();  // complete through t: no half-step share
      if (slot.book == 0) {
        strain += slot.energy;
      } else if (slot.book == 1) {
        contact += slot.energy;
      } else {
        other += slot.energy;
      }
      continue;
    }
    const double* f = slot.force.data();
    const std::pair<double, double> works = sum_.pair(3 * n, [&](int k, double& whole, double& last_half) {
      whole = 0.5 * f[k] * (xn[k] - xp[k]);
      last_half = 0.5 * f[k] * (xn[k] - x[k]);
    });
    const double centred = works.first, half = works.second;
    if (kind == ForceKind::External) {
      e.external_work_sum += centred;
      external_half += half;
    } else {
      e.damping_work_sum += centred;
      damping_half += half;
    }
  }
  e.kinetic = kinetic_nodes + body_kinetic;
  e.strain = strain;
  e.contact = contact;
  e.potential_other = other;
  e.external_work = e.external_work_sum - external_half;
  e.dissipated = -(e.damping_work_sum - damping_half);
  e.time_s = t;
  if (state.steps == 0) e.initial = e.kinetic + e.strain + e.contact + e.potential_other;
  setBalanceError(e);

  // Guard: blow-up
  if (!kineticGuard(state, e, x_next_, t)) return false;

  // Commit x(t+dt)
  commitStep(state, e, force_total_, t, dt);
  for (int b = 0; b < static_cast<int>(m.rigid_bodies.size()); ++b) {
    state.rigid_body_position_prev.col(b) = state.rigid_body_position.col(b);
    state.rigid_body_position.col(b) = body_com_next_.col(b);
    state.rigid_body_orientation.col(b) = body_orientation_next_.col(b);
    state.rigid_body_angular_momentum.col(b) = body_momentum_next_.col(b);
  }
  update_profile_.seconds += secondsSince(update_start) - filter_seconds;  // the filter has its own entry
  ++update_profile_.calls;
  finishTerms(state, t, dt);
  return true;
}

void Simulator::setBalanceError(EnergyState& e) {
  const double lhs = e.kinetic + e.strain + e.contact + e.potential_other + e.dissipated;
  const double rhs = e.initial + e.external_work;
  const double scale = std::max({std::abs(e.initial) + std::abs(e.external_work),
                                 std::abs(e.kinetic) + std::abs(e.strain) + std::abs(e.contact) + std::abs(e.potential_other) +
                                     std::abs(e.dissipated),
                                 1e-30});
  e.balance_relative_error = std::abs(lhs - rhs) / scale;
}

void Simulator::commitStep(State& state, const EnergyState& e, const Forces& force, double t, double dt) {
  state.energy = e;
  state.node_position_prev.swap(state.node_position);  // prev <- x(t)
  state.node_position.swap(x_next_);                   // x <- x(t+dt); x_next_ now holds x(t-dt), overwritten next step
  state.node_velocity = (state.node_position - state.node_position_prev) / dt;
  state.node_force = force;
  state.time_s = t + dt;
  state.time_step_s = dt;
  ++state.steps;
}

bool Simulator::runawayGuard(State& state, const Positions& next, double t, double h) {
  const int n = static_cast<int>(next.cols());
  if (n == 0) return true;
  const double* xn = next.data();
  const double* x = state.node_position.data();
  const double limit2 = (max_speed_m_s_ * h) * (max_speed_m_s_ * h);
  Vec3 lower = next.col(0), upper = next.col(0);
  int fastest = -1;
  double fastest2 = limit2;
  for (int i = 0; i < n; ++i) {
    double d2 = 0.0;
    for (int j = 0; j < 3; ++j) {
      const double p = xn[3 * i + j], d = p - x[3 * i + j];
      d2 += d * d;
      lower[j] = std::min(lower[j], p);
      upper[j] = std::max(upper[j], p);
    }
    if (d2 > fastest2) fastest2 = d2, fastest = i;
  }
  const double extent = (upper - lower).maxCoeff();
  if (fastest < 0 && extent <= max_extent_m_) return true;
  std::ostringstream why;
  why.precision(6);
  if (fastest >= 0) {
    why << "runaway: node " << fastest << " moves at " << std::sqrt(fastest2) / h << " m/s, above integrator.max_node_speed_m_s = "
        << max_speed_m_s_ << " m/s";
  } else {
    why << "runaway: the model spans " << extent << " m, above integrator.max_extent_m = " << max_extent_m_ << " m";
  }
  why << " at t = " << t << " s (the mesh is blowing up; a valve command or load beyond what the structure holds?)";
  pause(state, why.str());
  return false;
}

bool Simulator::kineticGuard(State& state, const EnergyState& e, const Positions& next, double t) {
  const double blowup = model_->scenario.integrator.energy_blowup_factor;
  if (!(blowup > 0) || !(e.kinetic > blowup * (std::abs(e.initial) + std::abs(e.external_work) + 1.0))) return true;
  int worst = 0;
  double worst_speed = -1.0;
  for (int i = 0; i < next.cols(); ++i) {
    const double speed = (next.col(i) - state.node_position.col(i)).norm();
    if (speed > worst_speed) worst_speed = speed, worst = i;
  }
  const char* worst_term = "none";
  double worst_force = -1.0;
  for (const Slot& slot : slots_) {
    if (slot.force.col(worst).norm() > worst_force) worst_force = slot.force.col(worst).norm(), worst_term = slot.term->name();
  }
  std::ostringstream why;
  why.precision(9);
  why << "kinetic energy " << e.kinetic << " J exceeds " << blowup << " x (initial + work + 1 J) at t = " << t
      << " s; fastest node " << worst << ", largest force there from term '" << worst_term << "' (" << worst_force << " N)";
  pause(state, why.str());
  return false;
}

}  // namespace core
}  // namespace inflatable_deployment
