#include "inflatable_deployment/core/integrator.hpp"

#include <cmath>
#include <limits>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMembraneCourant = 0.866;  ///< the 0.866 of METHOD.md 7 [-]

/// Adds 2 k to both ends of every bar (Gershgorin row sums of K).
void addBarRows(const BarModel& bars, Eigen::VectorXd& row) {
  for (int b = 0; b < bars.numBars(); ++b) {
    row(bars.bar_node(0, b)) += 2.0 * bars.bar_axial_stiffness(b);
    row(bars.bar_node(1, b)) += 2.0 * bars.bar_axial_stiffness(b);
  }
}
}  // namespace

StableStepEstimate estimateStableTimeStep(const Model& model) {
  StableStepEstimate out;
  // Membrane: 0.866 h_min / c
  out.membrane_s = kInf;
  const MembraneModel& mem = model.membrane;
  for (int t = 0; t < mem.triangle_rest_area.size(); ++t) {
    out.membrane_s = std::min(out.membrane_s, kMembraneCourant * mem.triangle_min_altitude(t) / mem.triangle_wave_speed(t));
  }
  // Bars: Gershgorin over the free nodes a bar ends at, their membrane edges' rows included (a
  // tie is as stiff as the membrane around its node: without that row a tied tube-tip node of the
  // antenna oscillated beyond the limit and grew over 200 steps).
  Eigen::VectorXd row = Eigen::VectorXd::Zero(model.numNodes());
  addBarRows(model.cables, row);
  addBarRows(model.restraints, row);
  addBarRows(model.ties, row);
  double omega_b2 = 0.0;
  for (int i = 0; i < model.numNodes(); ++i) {
    if (model.node_fixed[i] || row(i) <= 0) continue;
    const double membrane_row = mem.node_edge_stiffness.size() > i ? 2.0 * mem.node_edge_stiffness(i) : 0.0;
    omega_b2 = std::max(omega_b2, (row(i) + membrane_row) / model.node_mass(i));
  }
  out.bars_s = omega_b2 > 0 ? 2.0 / std::sqrt(omega_b2) : kInf;
  // Together, then damping
  const double omega_m = std::isfinite(out.membrane_s) ? 2.0 / out.membrane_s : 0.0;
  const double omega_max = std::sqrt(omega_m * omega_m + omega_b2);
  if (!(omega_max > 0)) {
    out.undamped_s = out.limit_s = kInf;
    return out;
  }
  out.undamped_s = 2.0 / omega_max;
  const DampingParams& damping = model.scenario.damping;
  out.damping_ratio = damping.mass_proportional_ratio * model.damping_reference_omega / omega_max +
                      0.5 * damping.stiffness_proportional_ratio * omega_max;
  const double xi = out.damping_ratio;
  out.limit_s = out.undamped_s * (std::sqrt(1.0 + xi * xi) - xi);
  return out;
}

TimeStepChoice chooseTimeStep(const IntegratorParams& params, const StableStepEstimate& estimate) {
  if (!(params.safety_factor > 0 && params.safety_factor <= 1)) {
    throw ConfigError("integrator.safety_factor", toText(params.safety_factor), "a number in (0, 1]");
  }
  if (!(params.time_step_s >= 0) || !std::isfinite(params.time_step_s)) {
    throw ConfigError("integrator.time_step_s", toText(params.time_step_s), "0 (automatic) or a positive step [s]");
  }
  TimeStepChoice out;
  const double limit = estimate.limit_s;
  if (params.time_step_s == 0) {
    if (!std::isfinite(limit)) {
      throw ConfigError("integrator.time_step_s", "0", "an explicit step: the model has no stiffness to derive a limit from");
    }
    out.step_s = out.substep_s = params.safety_factor * limit;
    return out;
  }
  out.step_s = out.substep_s = params.time_step_s;
  if (params.time_step_s <= limit) return out;
  if (!params.substep_if_unstable) {
    throw NumericalError("integrator.time_step_s = " + toText(params.time_step_s) + " s is above the stable limit " + toText(limit) +
                         " s (membrane " + toText(estimate.membrane_s) + " s, bars " + toText(estimate.bars_s) +
                         " s, damping ratio " + toText(estimate.damping_ratio) +
                         "); use a smaller step, 0 (automatic) or substep_if_unstable");
  }
  out.substeps = static_cast<int>(std::ceil(params.time_step_s / (params.safety_factor * limit)));
  out.substep_s = params.time_step_s / out.substeps;
  return out;
}

}  // namespace core
}  // namespace inflatable_deployment
