#include "inflatable_deployment/core/gas/gas_network.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace inflatable_deployment {
namespace core {

namespace {

double temperatureOf(const GasModel& model, double mass, double energy) {
  return mass > 0.0 && energy > 0.0 ? energy / (mass * model.cv) : model.initial_temperature_k;
}

double pressureOf(const GasModel& model, double energy, double volume) {
  return energy > 0.0 ? (model.gas.heat_capacity_ratio - 1.0) * energy / volume : 0.0;
}

// Smoothstep x^2 (3 - 2 x) on [0, 1], clamped.
double smoothStep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * (3.0 - 2.0 * x);
}

// Flow of valve v into its compartment at compartment pressure pc [kg/s] (>= 0).
double valveFlow(const GasModel& model, const State& state, size_t v, double pc) {
  const GasValve& valve = model.valves[v];
  const double fraction = state.valve_open_fraction[v];
  if (!(fraction > 0.0)) return 0.0;
  const double cda = valve.discharge_coefficient * valve.area_m2 * fraction;
  switch (static_cast<ValveMode>(state.valve_mode[v])) {
    case ValveMode::MassFlow:
      return fraction * std::max(state.valve_mass_flow_setpoint[v], 0.0);
    case ValveMode::Regulator: {
      const double target = state.valve_target_pressure[v];
      if (!(target > 0.0) || pc >= target) return 0.0;
      const double band = model.regulator_band_fraction * target;
      const double throttle = smoothStep((target - pc) / band);
      return throttle * orificeMassFlow(cda, valve.supply_pressure_pa, valve.supply_temperature_k, pc, model.gas);
    }
    case ValveMode::Supply:
    default:
      return orificeMassFlow(cda, valve.supply_pressure_pa, valve.supply_temperature_k, pc, model.gas);
  }
}

// |d mdot / d p| of a flow function by central differences with a relative step.
template <typename Flow>
double slope(const Flow& flow, double p) {
  const double h = 1e-7 * std::max(std::abs(p), 1.0);
  return std::abs(flow(p + h) - flow(std::max(p - h, 0.0))) / (p + h - std::max(p - h, 0.0));
}

}  // namespace

void GasFlows::resize(size_t compartments, size_t valves, size_t passages, size_t vents) {
  valve.resize(valves);
  passage.resize(passages);
  vent.resize(vents);
  compartment_in.resize(compartments);
  compartment_out.resize(compartments);
}

void gasRates(const GasModel& model, const State& state, const double* mass, const double* energy,
              const double* volume, const double* volume_rate, double* dmass, double* denergy, GasFlows* flows) {
  const size_t nc = model.compartments.size();
  const double cp = model.cp;
  // Volume work -P dV/dt.
  for (size_t j = 0; j < nc; ++j) {
    dmass[j] = 0.0;
    denergy[j] = -pressureOf(model, energy[j], volume[j]) * volume_rate[j];
  }
  if (flows != nullptr) {
    std::fill(flows->compartment_in.begin(), flows->compartment_in.end(), 0.0);
    std::fill(flows->compartment_out.begin(), flows->compartment_out.end(), 0.0);
  }
  // Inflation valves: into the compartment at the supply temperature.
  for (size_t v = 0; v < model.valves.size(); ++v) {
    const size_t j = static_cast<size_t>(model.valves[v].compartment);
    const double flow = valveFlow(model, state, v, pressureOf(model, energy[j], volume[j]));
    dmass[j] += flow;
    denergy[j] += cp * model.valves[v].supply_temperature_k * flow;
    if (flows != nullptr) {
      flows->valve[v] = flow;
      flows->compartment_in[j] += flow;
    }
  }
  // Passages: the same number leaves one compartment and enters the other (conservation).
  for (size_t p = 0; p < model.passages.size(); ++p) {
    const GasPassage& passage = model.passages[p];
    const double fraction = state.passage_open_fraction[p];
    double flow = 0.0;
    if (fraction > 0.0) {
      const size_t a = static_cast<size_t>(passage.from);
      const size_t b = static_cast<size_t>(passage.to);
      const double ta = temperatureOf(model, mass[a], energy[a]);
      const double tb = temperatureOf(model, mass[b], energy[b]);
      flow = signedOrificeMassFlow(passage.discharge_coefficient * passage.area_m2 * fraction,
                                   pressureOf(model, energy[a], volume[a]), ta,
                                   pressureOf(model, energy[b], volume[b]), tb, model.gas);
      const double enthalpy = cp * (flow >= 0.0 ? ta : tb) * flow;
      dmass[a] -= flow;
      dmass[b] += flow;
      denergy[a] -= enthalpy;
      denergy[b] += enthalpy;
      if (flows != nullptr) {
        flows->compartment_out[flow >= 0.0 ? a : b] += std::abs(flow);
        flows->compartment_in[flow >= 0.0 ? b : a] += std::abs(flow);
      }
    }
    if (flows != nullptr) flows->passage[p] = flow;
  }
  // Vents: to (or from) the ambient.
  for (size_t e = 0; e < model.vents.size(); ++e) {
    const GasVent& vent = model.vents[e];
    const size_t j = static_cast<size_t>(vent.compartment);
    const double tj = temperatureOf(model, mass[j], energy[j]);
    const double flow = signedOrificeMassFlow(vent.discharge_coefficient * vent.area_m2,
                                              pressureOf(model, energy[j], volume[j]), tj,
                                              model.ambient_pressure_pa, model.ambient_temperature_k, model.gas);
    dmass[j] -= flow;
    denergy[j] -= cp * (flow >= 0.0 ? tj : model.ambient_temperature_k) * flow;
    if (flows != nullptr) {
      flows->vent[e] = flow;
      if (flow >= 0.0) flows->compartment_out[j] += flow;
      else flows->compartment_in[j] -= flow;
    }
  }
}

namespace {

// Fastest relaxation rate of the network at (m, U, V) [1/s] (see the header).
double fastestRate(const GasModel& model, const State& state, const double* mass, const double* energy,
                   const double* volume, const double* volume_rate) {
  const double k = model.gas.heat_capacity_ratio;
  const double rs = model.gas.gas_constant_j_kgk;
  double lambda = 0.0;
  for (size_t j = 0; j < model.compartments.size(); ++j) {
    lambda = std::max(lambda, (k - 1.0) * std::abs(volume_rate[j]) / volume[j]);
  }
  for (size_t v = 0; v < model.valves.size(); ++v) {
    const size_t j = static_cast<size_t>(model.valves[v].compartment);
    const double pc = pressureOf(model, energy[j], volume[j]);
    const double d = slope([&](double p) { return valveFlow(model, state, v, p); }, pc);
    lambda = std::max(lambda, k * rs * d * temperatureOf(model, mass[j], energy[j]) / volume[j]);
  }
  for (size_t p = 0; p < model.passages.size(); ++p) {
    const GasPassage& passage = model.passages[p];
    const double fraction = state.passage_open_fraction[p];
    if (!(fraction > 0.0)) continue;
    const size_t a = static_cast<size_t>(passage.from);
    const size_t b = static_cast<size_t>(passage.to);
    const double cda = passage.discharge_coefficient * passage.area_m2 * fraction;
    const double pa = pressureOf(model, energy[a], volume[a]);
    const double pb = pressureOf(model, energy[b], volume[b]);
    const double ta = temperatureOf(model, mass[a], energy[a]);
    const double tb = temperatureOf(model, mass[b], energy[b]);
    const double da = slope([&](double x) { return signedOrificeMassFlow(cda, x, ta, pb, tb, model.gas); }, pa);
    const double db = slope([&](double x) { return signedOrificeMassFlow(cda, pa, ta, x, tb, model.gas); }, pb);
    lambda = std::max(lambda, k * rs * (da * ta / volume[a] + db * tb / volume[b]));
  }
  for (const GasVent& vent : model.vents) {
    const size_t j = static_cast<size_t>(vent.compartment);
    const double cda = vent.discharge_coefficient * vent.area_m2;
    const double tj = temperatureOf(model, mass[j], energy[j]);
    const double d = slope([&](double x) {
      return signedOrificeMassFlow(cda, x, tj, model.ambient_pressure_pa, model.ambient_temperature_k, model.gas);
    }, pressureOf(model, energy[j], volume[j]));
    lambda = std::max(lambda, k * rs * d * tj / volume[j]);
  }
  return lambda;
}

void resizeWorkspace(GasWorkspace& w, size_t nc, size_t nv, size_t np, size_t ne) {
  for (auto* buffer : {&w.mass, &w.energy, &w.stage_mass, &w.stage_energy, &w.volume, &w.volume_rate}) {
    buffer->resize(nc);
  }
  for (int s = 0; s < 4; ++s) {
    w.dmass[s].resize(nc);
    w.denergy[s].resize(nc);
    w.stage_flows[s].resize(nc, nv, np, ne);
  }
  w.step_flows.resize(nc, nv, np, ne);
}

// sum += weight * flows, element by element.
void accumulate(GasFlows& sum, const GasFlows& flows, double weight) {
  auto add = [weight](std::vector<double>& a, const std::vector<double>& b) {
    for (size_t i = 0; i < a.size(); ++i) a[i] += weight * b[i];
  };
  add(sum.valve, flows.valve);
  add(sum.passage, flows.passage);
  add(sum.vent, flows.vent);
  add(sum.compartment_in, flows.compartment_in);
  add(sum.compartment_out, flows.compartment_out);
}

/// Greedy distance-2 colouring of the compartments, passages as edges (gas rates of a
/// compartment depend on its own state and its passage neighbours' only).
void colourCompartments(const GasModel& model, GasWorkspace& w) {
  const size_t nc = model.compartments.size();
  w.neighbours.assign(nc, {});
  for (const GasPassage& passage : model.passages) {
    const int a = passage.from, b = passage.to;
    if (a == b) continue;
    auto add = [&](int from, int to) {
      std::vector<int>& list = w.neighbours[static_cast<size_t>(from)];
      if (std::find(list.begin(), list.end(), to) == list.end()) list.push_back(to);
    };
    add(a, b);
    add(b, a);
  }
  w.color.assign(nc, -1);
  w.num_colors = 0;
  std::vector<char> taken;
  for (size_t j = 0; j < nc; ++j) {
    taken.assign(static_cast<size_t>(w.num_colors) + 1, 0);
    for (int i : w.neighbours[j]) {
      if (w.color[static_cast<size_t>(i)] >= 0) taken[static_cast<size_t>(w.color[static_cast<size_t>(i)])] = 1;
      for (int k : w.neighbours[static_cast<size_t>(i)]) {
        if (k != static_cast<int>(j) && w.color[static_cast<size_t>(k)] >= 0) taken[static_cast<size_t>(w.color[static_cast<size_t>(k)])] = 1;
      }
    }
    int c = 0;
    while (taken[static_cast<size_t>(c)]) ++c;
    w.color[j] = c;
    w.num_colors = std::max(w.num_colors, c + 1);
  }
}

/// Backward Euler over [0, dt] in 1, 2, 4, .. kMaxImplicitSplits sub-steps (gas_network.hpp);
/// on success writes m, U into w.mass / w.energy and the step-averaged flows into w.step_flows
/// and returns true; on failure leaves them as they were and returns false.
template <typename SetVolumes>
bool backwardEulerStep(const GasModel& model, const State& state, double dt_s, GasWorkspace& w, SetVolumes& setVolumes,
                       GasStepReport& report) {
  constexpr int kMaxImplicitSplits = 16;
  constexpr int kMaxNewton = 40;
  constexpr double kTolerance = 1e-10;
  constexpr double kChordContraction = 0.25;
  const size_t nc = model.compartments.size();
  const int n = static_cast<int>(2 * nc);
  if (w.y0.size() != n) {
    for (Eigen::VectorXd* v : {&w.y0, &w.y, &w.f, &w.f_perturbed, &w.residual, &w.delta}) v->resize(n);
    w.jacobian.resize(n, n);
    w.lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
    w.jacobian_h = 0.0;
    colourCompartments(model, w);
  }
  // y = (m_0 .. m_nc-1, U_0 .. U_nc-1); rates f(y) at the sub-step's end volumes.
  auto rates = [&](const Eigen::VectorXd& y, Eigen::VectorXd& out, GasFlows* flows) {
    gasRates(model, state, y.data(), y.data() + nc, w.volume.data(), w.volume_rate.data(), out.data(), out.data() + nc, flows);
  };
  double mass_scale = 0.0, energy_scale = 0.0;
  for (size_t j = 0; j < nc; ++j) {
    mass_scale = std::max(mass_scale, w.mass[j]);
    energy_scale = std::max(energy_scale, w.energy[j]);
  }
  mass_scale = std::max(mass_scale * 1e-6, 1e-30);
  energy_scale = std::max(energy_scale * 1e-6, 1e-30);
  auto scaleOf = [&](int i) { return i < static_cast<int>(nc) ? mass_scale : energy_scale; };
  auto scaledNorm = [&](const Eigen::VectorXd& r) {
    double worst = 0.0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(r[i]) / (std::abs(w.y0[i]) + scaleOf(i)));
    return worst;
  };

  // I - h df/dy at w.y into w.jacobian and its LU, by forward differences over the distance-2
  // colouring: the compartments of one colour share no neighbour, so one perturbed evaluation per
  // colour and variable gives each of their columns (rows: the compartment and its neighbours).
  auto formJacobian = [&](double h) {
    w.jacobian.setZero();
    for (int color = 0; color < w.num_colors; ++color) {
      for (int variable = 0; variable < 2; ++variable) {
        w.delta = w.y;
        for (size_t j = 0; j < nc; ++j) {
          if (w.color[j] != color) continue;
          const int c = variable * static_cast<int>(nc) + static_cast<int>(j);
          w.delta[c] += 1e-7 * (std::abs(w.y[c]) + scaleOf(c));
        }
        rates(w.delta, w.f_perturbed, nullptr);
        for (size_t j = 0; j < nc; ++j) {
          if (w.color[j] != color) continue;
          const int c = variable * static_cast<int>(nc) + static_cast<int>(j);
          const double step = w.delta[c] - w.y[c];
          auto fill = [&](size_t i) {
            for (int row : {static_cast<int>(i), static_cast<int>(nc + i)}) {
              w.jacobian(row, c) = -h * (w.f_perturbed[row] - w.f[row]) / step;
            }
          };
          fill(j);
          for (int i : w.neighbours[j]) fill(static_cast<size_t>(i));
        }
      }
    }
    w.jacobian.diagonal().array() += 1.0;
    w.lu.compute(w.jacobian);
    w.jacobian_h = h;
  };
  // The last step's Jacobian serves while it contracts (same sub-step h): volumes and passage
  // openings change little from one structural step to the next.
  bool refresh = false;

  // At least as many sub-steps as gas.max_substep_s asks for (a cap on the sub-step, as for RK4).
  int first_split = 1;
  if (model.max_substep_s > 0.0) {
    while (first_split < kMaxImplicitSplits && dt_s / first_split > model.max_substep_s) first_split *= 2;
  }
  for (int splits = first_split; splits <= kMaxImplicitSplits; splits *= 2) {
    const double h = dt_s / splits;
    for (size_t j = 0; j < nc; ++j) {
      w.y0[static_cast<int>(j)] = w.mass[j];
      w.y0[static_cast<int>(nc + j)] = w.energy[j];
    }
    GasFlows& sum = w.step_flows;
    for (auto* buffer : {&sum.valve, &sum.passage, &sum.vent, &sum.compartment_in, &sum.compartment_out}) {
      std::fill(buffer->begin(), buffer->end(), 0.0);
    }
    bool ok = true;
    int iterations = 0;
    for (int sub = 0; sub < splits && ok; ++sub) {
      setVolumes((sub + 1) * h);
      w.y = w.y0;
      bool converged = false;
      for (int it = 0; it <= kMaxNewton; ++it) {
        ++iterations;
        rates(w.y, w.f, nullptr);
        w.residual = w.y - w.y0 - h * w.f;
        double worst = 0.0;
        for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(w.residual[i]) / (std::abs(w.y0[i]) + std::abs(w.y[i]) + scaleOf(i)));
        if (!std::isfinite(worst)) break;
        if (worst < kTolerance) {
          converged = true;
          break;
        }
        if (it == kMaxNewton) break;  // the last iterate was checked above
        // Jacobian I - h df/dy by forward differences, one rate evaluation per colour and
        // variable (file doc); kept while Newton converges fast with it (a chord method).
        if (refresh || w.jacobian_h != h) {
          formJacobian(h);
          refresh = false;
        }
        w.delta = w.lu.solve(-w.residual);
        // Damped so that no mass or energy falls below a tenth of its value.
        // (An empty compartment, y = 0, is left to the clamp below.)
        double alpha = 1.0;
        for (int i = 0; i < n; ++i) {
          if (w.y[i] > 0.0 && w.y[i] + w.delta[i] < 0.1 * w.y[i]) alpha = std::min(alpha, 0.9 * w.y[i] / std::max(-w.delta[i], 1e-300));
        }
        // Backtracking on the residual (the orifice law's slope is unbounded as the pressures
        // equalise, where a full Newton step overshoots): halve until the scaled residual drops.
        const double before = scaledNorm(w.residual);
        w.f_perturbed = w.y;
        double after = before;
        for (int halving = 0; halving < 30; ++halving, alpha *= 0.5) {
          w.y = (w.f_perturbed + alpha * w.delta).cwiseMax(0.0);
          rates(w.y, w.f, nullptr);
          w.residual = w.y - w.y0 - h * w.f;
          after = scaledNorm(w.residual);
          if (after < before) break;
        }
        // A Jacobian that no longer quarters the residual per iteration is formed afresh.
        if (!(after < kChordContraction * before)) refresh = true;
      }
      if (!converged || (w.y.array() < 0.0).any()) {
        ok = false;
        break;
      }
      // Flows at the converged state, and the state they give exactly (y0 + h f, not the Newton
      // iterate): sum of flow x h = change of mass, also with valves and vents.
      rates(w.y, w.f, &w.stage_flows[0]);
      w.y = w.y0 + h * w.f;
      if ((w.y.array() < 0.0).any()) {
        ok = false;
        break;
      }
      accumulate(sum, w.stage_flows[0], h / dt_s);
      w.y0 = w.y;
    }
    report.newton_iterations += iterations;
    if (!ok) continue;
    for (size_t j = 0; j < nc; ++j) {
      w.mass[j] = w.y0[static_cast<int>(j)];
      w.energy[j] = w.y0[static_cast<int>(nc + j)];
    }
    report.substeps += splits;
    report.implicit_substeps += splits;
    report.smallest_substep_s = h;
    return true;
  }
  return false;
}

}  // namespace

GasStepReport advanceGas(const GasModel& model, State& state, double dt_s, GasWorkspace& w) {
  GasStepReport report;
  const size_t nc = model.compartments.size();
  const size_t nv = model.valves.size();
  const size_t np = model.passages.size();
  resizeWorkspace(w, nc, nv, np, model.vents.size());
  std::vector<double>& m = w.mass;
  std::vector<double>& u = w.energy;
  std::copy(state.compartment_gas_mass.begin(), state.compartment_gas_mass.end(), m.begin());
  std::copy(state.compartment_internal_energy.begin(), state.compartment_internal_energy.end(), u.begin());
  GasFlows& sum = w.step_flows;
  for (auto* buffer : {&sum.valve, &sum.passage, &sum.vent, &sum.compartment_in, &sum.compartment_out}) {
    std::fill(buffer->begin(), buffer->end(), 0.0);
  }
  if (!(dt_s > 0.0) || nc == 0) return report;

  // Volume and its rate at time s into the step (clamped: no volume work below the minimum).
  std::vector<double>& volume = w.volume;
  std::vector<double>& rate = w.volume_rate;
  auto setVolumes = [&](double s) {
    for (size_t j = 0; j < nc; ++j) {
      const double v = state.compartment_volume[j] + state.compartment_volume_rate[j] * s;
      const double vmin = model.compartments[j].minimum_volume_m3;
      volume[j] = std::max(v, vmin);
      rate[j] = v > vmin ? state.compartment_volume_rate[j] : 0.0;
    }
  };
  // One RK4 stage: rates and flows at (m, U) = (ms, us) at time s into the step.
  auto stage = [&](int index, const double* ms, const double* us, double s) {
    setVolumes(s);
    gasRates(model, state, ms, us, volume.data(), rate.data(), w.dmass[index].data(), w.denergy[index].data(),
             &w.stage_flows[index]);
  };

  // Stiff step: backward Euler over the whole step (file doc), else RK4 below.
  // The rate at the start of the step decides, and is the first RK4 sub-step's too (a failed
  // backward Euler leaves m, U as they were).
  bool done = false;
  double start_rate = -1.0;
  if (model.implicit_above_substeps > 0) {
    setVolumes(0.0);
    start_rate = fastestRate(model, state, m.data(), u.data(), volume.data(), rate.data());
    report.fastest_rate_1_s = start_rate;
    if (dt_s * start_rate / model.substep_stiffness_factor > static_cast<double>(model.implicit_above_substeps)) {
      done = backwardEulerStep(model, state, dt_s, w, setVolumes, report);
    }
  }

  if (!done) {
    for (auto* buffer : {&sum.valve, &sum.passage, &sum.vent, &sum.compartment_in, &sum.compartment_out}) {
      std::fill(buffer->begin(), buffer->end(), 0.0);
    }
  }
  double s = done ? dt_s : 0.0;
  while (s < dt_s) {
    // Sub-step size from the stiffness estimate at the start of the sub-step.
    setVolumes(s);
    const double lambda = s == 0.0 && start_rate >= 0.0 ? start_rate
                                                        : fastestRate(model, state, m.data(), u.data(), volume.data(), rate.data());
    report.fastest_rate_1_s = std::max(report.fastest_rate_1_s, lambda);
    double h = dt_s - s;
    if (lambda > 0.0) h = std::min(h, model.substep_stiffness_factor / lambda);
    if (model.max_substep_s > 0.0) h = std::min(h, model.max_substep_s);
    h = std::max(h, dt_s / model.max_substeps);
    if (s + h > dt_s || dt_s - (s + h) < 1e-9 * dt_s) h = dt_s - s;

    // Classic RK4; retried at half the size if a mass or an energy would turn negative.
    for (int attempt = 0;; ++attempt) {
      stage(0, m.data(), u.data(), s);
      for (size_t j = 0; j < nc; ++j) {
        w.stage_mass[j] = m[j] + 0.5 * h * w.dmass[0][j];
        w.stage_energy[j] = u[j] + 0.5 * h * w.denergy[0][j];
      }
      stage(1, w.stage_mass.data(), w.stage_energy.data(), s + 0.5 * h);
      for (size_t j = 0; j < nc; ++j) {
        w.stage_mass[j] = m[j] + 0.5 * h * w.dmass[1][j];
        w.stage_energy[j] = u[j] + 0.5 * h * w.denergy[1][j];
      }
      stage(2, w.stage_mass.data(), w.stage_energy.data(), s + 0.5 * h);
      for (size_t j = 0; j < nc; ++j) {
        w.stage_mass[j] = m[j] + h * w.dmass[2][j];
        w.stage_energy[j] = u[j] + h * w.denergy[2][j];
      }
      stage(3, w.stage_mass.data(), w.stage_energy.data(), s + h);
      bool positive = true;
      for (size_t j = 0; j < nc; ++j) {
        w.stage_mass[j] = m[j] + h / 6.0 * (w.dmass[0][j] + 2.0 * w.dmass[1][j] + 2.0 * w.dmass[2][j] + w.dmass[3][j]);
        w.stage_energy[j] =
            u[j] + h / 6.0 * (w.denergy[0][j] + 2.0 * w.denergy[1][j] + 2.0 * w.denergy[2][j] + w.denergy[3][j]);
        if (w.stage_mass[j] < 0.0 || w.stage_energy[j] < 0.0) positive = false;
      }
      if (positive || attempt >= 30) {
        for (size_t j = 0; j < nc; ++j) {
          m[j] = std::max(w.stage_mass[j], 0.0);
          u[j] = std::max(w.stage_energy[j], 0.0);
        }
        // Step-averaged flows with the RK4 weights (so that sum of flow x dt = change of mass).
        const double weight = h / dt_s;
        accumulate(sum, w.stage_flows[0], weight / 6.0);
        accumulate(sum, w.stage_flows[1], weight / 3.0);
        accumulate(sum, w.stage_flows[2], weight / 3.0);
        accumulate(sum, w.stage_flows[3], weight / 6.0);
        break;
      }
      h *= 0.5;
      ++report.halvings;
    }
    report.smallest_substep_s = report.substeps == 0 ? h : std::min(report.smallest_substep_s, h);
    ++report.substeps;
    s += h;
  }

  // Guard: a non-finite gas state pauses the run and leaves the gas as it was.
  for (size_t j = 0; j < nc; ++j) {
    if (!std::isfinite(m[j]) || !std::isfinite(u[j])) {
      std::ostringstream reason;
      reason << "gas: non-finite state in compartment '" << model.compartments[j].name << "' at t = " << state.time_s
             << " s (m = " << m[j] << " kg, U = " << u[j] << " J)";
      state.pause.paused = true;
      state.pause.reason = reason.str();
      return report;
    }
  }

  // Commit: state, step-averaged flows, P and T at the end of the step (extrapolated volume).
  setVolumes(dt_s);
  const double k = model.gas.heat_capacity_ratio;
  double total_energy = 0.0;
  for (size_t j = 0; j < nc; ++j) {
    state.compartment_gas_mass[j] = m[j];
    state.compartment_internal_energy[j] = u[j];
    state.compartment_pressure[j] = (k - 1.0) * u[j] / volume[j];
    state.compartment_temperature[j] = temperatureOf(model, m[j], u[j]);
    state.compartment_mass_flow_in[j] = sum.compartment_in[j];
    state.compartment_mass_flow_out[j] = sum.compartment_out[j];
    total_energy += u[j];
  }
  for (size_t v = 0; v < nv; ++v) state.valve_mass_flow[v] = sum.valve[v];
  for (size_t p = 0; p < np; ++p) state.passage_mass_flow[p] = sum.passage[p];
  state.energy.gas_internal = total_energy;
  state.gas_substeps = report.substeps;
  return report;
}

double passageHingeDeflection(const GasPassage& passage, const Positions& x) {
  const Vec3 axis_a = ringCentroid(x, passage.hinge_ring) - ringCentroid(x, passage.hinge_ring_a);
  const Vec3 axis_b = ringCentroid(x, passage.hinge_ring_b) - ringCentroid(x, passage.hinge_ring);
  return std::atan2(axis_a.cross(axis_b).norm(), axis_a.dot(axis_b));
}

void updatePassages(const GasModel& model, const Positions& x, double time_s, State& state) {
  for (size_t p = 0; p < model.passages.size(); ++p) {
    const GasPassage& passage = model.passages[p];
    // Pressure latch: once opened, stays open.
    if (passage.open_pressure_difference_pa >= 0.0 && !state.passage_latched_open[p]) {
      const double difference = std::abs(state.compartment_pressure[static_cast<size_t>(passage.from)] -
                                         state.compartment_pressure[static_cast<size_t>(passage.to)]);
      if (difference > passage.open_pressure_difference_pa) state.passage_latched_open[p] = 1;
    }
    // Fold pinch: linear in the deflection between the open and closed angles.
    double hinge_fraction = 0.0;
    if (passage.hinge >= 0) {
      const double deflection = passageHingeDeflection(passage, x);
      hinge_fraction = std::min(1.0, std::max(0.0, (passage.closed_deflection_rad - deflection) /
                                                       (passage.closed_deflection_rad - passage.open_deflection_rad)));
    }
    const double fraction = state.passage_latched_open[p] ? 1.0 : hinge_fraction;
    state.passage_open_fraction[p] = fraction;
    if (fraction > 0.0 && state.passage_opened_at_s[p] < 0.0) state.passage_opened_at_s[p] = time_s;
  }
}

}  // namespace core
}  // namespace inflatable_deployment
