#pragma once
/// @file integrator.hpp
/// Explicit central-difference integration (METHOD.md 7, Eqs 20-24): the stable time step
/// estimate, the choice of dt, and deterministic parallel sums.
///
/// Stable step rule:
/// - membrane: dt_m = 0.866 min_k (h_k / c_k), h_k the smallest rest altitude of triangle k,
///   c_k = sqrt(E / (rho (1 - nu^2))); omega_m = 2 / dt_m.
/// - bars (cables, ties): Gershgorin bound on M^-1 K, omega_b^2 = max_i 2 sum_{bars at i} k / m_i
///   over the free nodes.
/// - together (Weyl): omega_max^2 = omega_m^2 + omega_b^2, dt_0 = 2 / omega_max.
/// - integrator.stable_step = spectral instead: omega_max^2 = the largest eigenvalue of M^-1 K of
///   the unstressed model (free nodes; membrane SVK K_e, bars as isotropic springs k I, an upper
///   bound of k u u^T), by Lanczos iteration with full reorthogonalisation, raised by the Ritz
///   pair's residual norm; dt_0 = 2 / omega_max. The closed-form rule above bounds the same
///   eigenvalue from above, loosely (the antenna, undamped: 20.5 us against 40.1 us; 13 Lanczos steps).
/// - damping: xi = zeta omega_ref / omega_max + beta omega_max / 2 (mass- and stiffness-
///   proportional damping ratios at omega_max), dt_limit = dt_0 (sqrt(1 + xi^2) - xi).
/// The estimate is on the rest geometry; a large stretch raises the wave speed (Green strain
/// stiffening), which the safety factor (0.9 by default) covers.

#include <algorithm>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {

struct StableStepEstimate {
  double membrane_s = 0.0;          ///< 0.866 h_min / c [s] (inf without triangles)
  double bars_s = 0.0;              ///< 2 / omega_b [s] (inf without cables and ties)
  double spectral_s = 0.0;          ///< 2 / sqrt(lambda_max(M^-1 K)) [s] (stable_step = spectral; else 0)
  double undamped_s = 0.0;          ///< 2 / omega_max [s]
  double damping_ratio = 0.0;       ///< xi at omega_max [-]
  double limit_s = 0.0;             ///< the stable limit [s]
};

/// The stability limit of the model (rule above, the scenario's integrator.stable_step).
StableStepEstimate estimateStableTimeStep(const Model& model);

/// Largest eigenvalue [1/s^2] of M^-1 K of the unstressed model over its free nodes (not fixed,
/// not on a rigid body), K the membrane's SVK stiffness plus the bars as isotropic springs: the
/// top Ritz value of at most max_iterations Lanczos steps (full reorthogonalisation, a
/// deterministic start vector) plus its residual norm, stopping once that residual is below
/// tolerance x the Ritz value. 0 if the model has no free node or no stiffness.
double largestFrequencySquared(const Model& model, int max_iterations = 150, double tolerance = 1e-3,
                               int* iterations = nullptr);

struct TimeStepChoice {
  double step_s = 0.0;              ///< dt of one Simulator::step() [s]
  int substeps = 1;                 ///< sub-steps per step (substep_if_unstable), else 1
  double substep_s = 0.0;           ///< step_s / substeps [s]
};

/// dt from IntegratorParams: time_step_s = 0 gives safety_factor x limit; a requested step above
/// the limit throws NumericalError (giving the limit) unless substep_if_unstable, in which case
/// it is split into ceil(dt / (safety_factor x limit)) sub-steps. Bad params throw ConfigError.
TimeStepChoice chooseTimeStep(const IntegratorParams& params, const StableStepEstimate& estimate);

/// Sum of f(i), i in [0, n), in fixed chunks of kChunk summed in parallel, then the chunk sums in
/// order: the result is bit-identical for any thread count. `partial` is scratch, resized only
/// if too small (size it once with reserve(n) to keep step() allocation-free).
class ChunkedSum {
 public:
  static constexpr int kChunk = 1024;
  void reserve(int n) { partial_.resize(static_cast<size_t>(2 * (n / kChunk + 1))); }
  template <typename F>
  double operator()(int n, F f) {
    const int chunks = (n + kChunk - 1) / kChunk;
    if (static_cast<int>(partial_.size()) < chunks) partial_.resize(static_cast<size_t>(chunks));
    double* partial = partial_.data();
    parallelFor(chunks, chunks > 1, [&](int c) {
      const int end = std::min(n, (c + 1) * kChunk);
      double s = 0.0;
      for (int i = c * kChunk; i < end; ++i) s += f(i);
      partial[c] = s;
    });
    double total = 0.0;
    for (int c = 0; c < chunks; ++c) total += partial[c];
    return total;
  }
  /// Two sums in one pass: f(i, a, b) sets a and b for item i; returns (sum a, sum b), each
  /// bit-identical to its own operator() (same chunks, same order).
  template <typename F>
  std::pair<double, double> pair(int n, F f) {
    const int chunks = (n + kChunk - 1) / kChunk;
    if (static_cast<int>(partial_.size()) < 2 * chunks) partial_.resize(static_cast<size_t>(2 * chunks));
    double* partial = partial_.data();
    parallelFor(chunks, chunks > 1, [&](int c) {
      const int end = std::min(n, (c + 1) * kChunk);
      double s0 = 0.0, s1 = 0.0;
      for (int i = c * kChunk; i < end; ++i) {
        double a = 0.0, b = 0.0;
        f(i, a, b);
        s0 += a;
        s1 += b;
      }
      partial[2 * c] = s0;
      partial[2 * c + 1] = s1;
    });
    std::pair<double, double> total(0.0, 0.0);
    for (int c = 0; c < chunks; ++c) {
      total.first += partial[2 * c];
      total.second += partial[2 * c + 1];
    }
    return total;
  }

 private:
  std::vector<double> partial_;
};

}  // namespace core
}  // namespace inflatable_deployment
