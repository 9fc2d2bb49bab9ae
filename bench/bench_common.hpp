#pragma once
/// @file bench_common.hpp
/// Helpers shared by the benchmarks (bench_membrane, bench_step): the plain flat sheet, the bare
/// edge-spring loop (the in-run reference every force term and the full step are compared
/// with), the package root, a wall-clock timer of a callable, and the ns-per-triangle counter.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"

namespace inflatable_deployment {
namespace core {
namespace bench {

/// The package root, from this file's path (.../bench/bench_common.hpp).
inline std::string sourceDir() {
  const std::string file = __FILE__;
  const size_t cut = file.rfind("bench/bench_common.hpp");
  if (cut == std::string::npos || cut == 0) return ".";
  return file.substr(0, cut - 1);
}

/// config/iae_antenna.yaml with every member at `refinement` and the lens folded as session 12
/// (lens_fold, canopy 1 mm under the reflector): the shipped lens_pleat is refused above
/// refinement 2, and the figures stay comparable with the earlier sessions' (docs/PERFORMANCE.md,
/// session 13).
inline Scenario benchAntennaScenario(int refinement) {
  Scenario s = loadScenarioFile(sourceDir() + "/config/iae_antenna.yaml");
  for (MemberParams& m : s.members) {
    m.refinement = refinement;
    if (m.type != MemberType::Lens) continue;
    m.fold.pattern = FoldPattern::LensFold;
    m.fold.canopy_offset_m = 0.001;
  }
  return s;
}

/// One Kapton-like film material "film" (defaults of MembraneMaterial).
inline Scenario filmScenario() {
  Scenario s;
  s.name = "bench_sheet";
  MembraneMaterial film;
  film.name = "film";
  s.materials["film"] = film;
  return s;
}

/// A unit square sheet of about `triangles` triangles. Its folded (initial) configuration is
/// `x`: stretched by 0.1 % and randomly perturbed (mixed taut / wrinkled / slack triangles).
struct Sheet {
  std::shared_ptr<const Model> model;
  Positions x;  ///< [m] 3 x num_nodes
};

inline Sheet makeSheet(int triangles, const Scenario& scenario = filmScenario()) {
  const int n = std::max(1, static_cast<int>(std::lround(std::sqrt(triangles / 2.0))));
  Assembly a;
  a.unstressed.resize(3, (n + 1) * (n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) a.unstressed.col(j * (n + 1) + i) = Vec3(1.0 * i / n, 1.0 * j / n, 0.0);
  a.triangles.resize(3, 2 * n * n);
  int k = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int p = j * (n + 1) + i;
      a.triangles.col(k++) << p, p + 1, p + n + 2;
      a.triangles.col(k++) << p, p + n + 2, p + n + 1;
    }
  Sheet sheet;
  sheet.x = a.unstressed * 1.001;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1e-4 / n, 1e-4 / n);
  for (int i = 0; i < sheet.x.cols(); ++i) sheet.x.col(i) += Vec3(u(rng), u(rng), u(rng));
  a.folded = sheet.x;
  a.triangle_member = Eigen::VectorXi::Zero(a.triangles.cols());
  a.materials.push_back(scenario.materials.at("film"));
  MemberMesh member;
  member.name = "sheet";
  a.members.push_back(member);
  sheet.model = std::make_shared<const Model>(buildModel(scenario, a));
  return sheet;
}

/// The bare edge-spring loop: unique edges of the mesh, f = k (l - L) / l d, serial scatter,
/// no CST, no wrinkling: the cheapest force loop over the same edges and nodes.
struct EdgeSprings {
  Eigen::Matrix2Xi edge_node;                         ///< 2 x num_edges
  Eigen::VectorXd edge_rest_length, edge_stiffness;   ///< [m], [N/m] (num_edges)
  explicit EdgeSprings(const Model& model) {
    edge_node = uniqueEdges(model.assembly.triangles);
    edge_rest_length.resize(edge_node.cols());
    edge_stiffness.setConstant(edge_node.cols(), 1e5);
    for (int e = 0; e < edge_node.cols(); ++e)
      edge_rest_length(e) = (model.assembly.unstressed.col(edge_node(1, e)) - model.assembly.unstressed.col(edge_node(0, e))).norm();
  }
  /// Adds the spring forces at x to f; returns the energy [J].
  double compute(const Positions& x, Forces& f) const {
    double energy = 0.0;
    for (int e = 0; e < edge_node.cols(); ++e) {
      const int a = edge_node(0, e), b = edge_node(1, e);
      const Vec3 d = x.col(b) - x.col(a);
      const double l = d.norm(), s = l - edge_rest_length(e);
      const Vec3 fa = (edge_stiffness(e) * s / l) * d;
      f.col(a) += fa;
      f.col(b) -= fa;
      energy += 0.5 * edge_stiffness(e) * s * s;
    }
    return energy;
  }
};

/// Median over `batches` of the wall seconds per call of f(), each batch at least `min_seconds`.
template <class F>
double secondsPerCall(F&& f, double min_seconds = 0.02, int batches = 3) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    long long calls = 0;
    const auto start = Clock::now();
    double elapsed = 0.0;
    do {
      f();
      ++calls;
      elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    } while (elapsed < min_seconds);
    per_call.push_back(elapsed / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[per_call.size() / 2];
}

/// Seconds per call of the bare edge-spring loop over the model's edges at positions x.
inline double bareLoopSeconds(const Model& model, const Positions& x) {
  const EdgeSprings springs(model);
  Forces f = Forces::Zero(3, model.numNodes());
  return secondsPerCall([&] {
    f.setZero();
    benchmark::DoNotOptimize(springs.compute(x, f));
    benchmark::ClobberMemory();
  });
}

/// Counter: wall time per iteration / triangles [ns] (benchmarks using UseRealTime()).
inline benchmark::Counter nsPerTriangle(double triangles) {
  return benchmark::Counter(triangles * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace bench
}  // namespace core
}  // namespace inflatable_deployment
