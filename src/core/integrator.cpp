#include "inflatable_deployment/core/integrator.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <limits>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/damping.hpp"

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
  double omega_max = std::sqrt(omega_m * omega_m + omega_b2);
  if (model.scenario.integrator.stable_step == "spectral") {
    const double lambda = largestFrequencySquared(model);
    omega_max = std::sqrt(lambda);
    out.spectral_s = lambda > 0.0 ? 2.0 / omega_max : kInf;
  }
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

namespace {
/// y = K x for the bars as isotropic springs k I between their two ends (an upper bound, in the
/// Loewner order, of the bar's k u u^T for any direction u).
void addBarProduct(const BarModel& bars, const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& y) {
  for (int b = 0; b < bars.numBars(); ++b) {
    const int i = bars.bar_node(0, b), j = bars.bar_node(1, b);
    const Vec3 d = bars.bar_axial_stiffness(b) * (x.col(i) - x.col(j));
    y.col(i) += d;
    y.col(j) -= d;
  }
}
}  // namespace

double largestFrequencySquared(const Model& model, int max_iterations, double tolerance, int* iterations) {
  if (iterations != nullptr) *iterations = 0;
  const int n = model.numNodes();
  const long long dim = 3LL * n;
  // M^-1/2 on the free coordinates, 0 on the fixed ones and those of rigid-body nodes (set by
  // their body, whose inertia puts them far below the membrane's frequencies).
  Eigen::VectorXd inv_sqrt_mass = Eigen::VectorXd::Zero(dim);
  int free_nodes = 0;
  for (int i = 0; i < n; ++i) {
    const bool on_body = model.node_rigid_body.size() == static_cast<std::size_t>(n) && model.node_rigid_body[static_cast<std::size_t>(i)] >= 0;
    if (model.node_fixed[static_cast<std::size_t>(i)] || on_body || !(model.node_mass(i) > 0.0)) continue;
    inv_sqrt_mass.segment<3>(3 * i).setConstant(1.0 / std::sqrt(model.node_mass(i)));
    ++free_nodes;
  }
  if (free_nodes == 0 || max_iterations < 1) return 0.0;
  // At most ~200 MB of Lanczos vectors.
  const int steps = static_cast<int>(std::max<long long>(2, std::min<long long>(max_iterations, 25000000LL / dim)));
  const Positions& x0 = model.assembly.unstressed;
  Eigen::Matrix<double, 9, Eigen::Dynamic> corners;
  Eigen::Matrix3Xd w(3, n), kw(3, n);
  auto apply = [&](const Eigen::VectorXd& q, Eigen::VectorXd& out) {  // out = M^-1/2 K M^-1/2 q
    Eigen::Map<Eigen::VectorXd>(w.data(), dim) = inv_sqrt_mass.cwiseProduct(q);
    kw.setZero();
    addEdgeStiffnessForces(model, x0, w, -1.0, corners, kw);  // adds -(-1) K_e w
    addBarProduct(model.cables, w, kw);
    addBarProduct(model.restraints, w, kw);
    addBarProduct(model.ties, w, kw);
    out = inv_sqrt_mass.cwiseProduct(Eigen::Map<const Eigen::VectorXd>(kw.data(), dim));
  };
  // Deterministic start vector on the free coordinates (a 64-bit LCG in [-0.5, 0.5)).
  Eigen::MatrixXd Q(dim, steps + 1);
  std::uint64_t state = 0x9E3779B97F4A7C15ULL;
  for (long long k = 0; k < dim; ++k) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    Q(k, 0) = inv_sqrt_mass[k] > 0.0 ? static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5 : 0.0;
  }
  Q.col(0).normalize();
  Eigen::VectorXd alpha(steps), beta(steps), z(dim);
  double estimate = 0.0;
  for (int j = 0; j < steps; ++j) {
    apply(Q.col(j), z);
    alpha[j] = Q.col(j).dot(z);
    // Full reorthogonalisation, twice (the three-term recurrence alone loses orthogonality as
    // soon as the top Ritz value converges, and then repeats it).
    for (int pass = 0; pass < 2; ++pass) z -= Q.leftCols(j + 1) * (Q.leftCols(j + 1).transpose() * z);
    beta[j] = z.norm();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tri;
    tri.computeFromTridiagonal(alpha.head(j + 1), beta.head(j), Eigen::ComputeEigenvectors);
    const double theta = tri.eigenvalues()[j];
    const double residual = beta[j] * std::abs(tri.eigenvectors()(j, j));
    estimate = theta + residual;
    if (iterations != nullptr) *iterations = j + 1;
    if (!(theta > 0.0)) return 0.0;
    if (residual <= tolerance * theta || !(beta[j] > 1e-12 * theta)) break;
    Q.col(j + 1) = z / beta[j];
  }
  return estimate;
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
