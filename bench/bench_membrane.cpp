// Membrane force term vs the bare edge-spring loop (the in-run reference: one linear spring per
// unique edge, serial scatter), on plain sheets of 10^3 .. 10^6 triangles and on the IAE antenna
// mesh (when the geometry module and the scenario loader exist), with 1 and 2 threads.
// Counter ns_per_triangle: wall time of one force evaluation / triangles.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <map>
#include <string>
#include <memory>
#include <random>

#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/model.hpp"

#if __has_include("inflatable_deployment/core/geometry/build_assembly.hpp") && \
    __has_include("inflatable_deployment/core/scenario_loader.hpp")
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#define IDP_BENCH_ANTENNA 1
#endif

using namespace inflatable_deployment::core;

namespace {

Scenario filmScenario() {
  Scenario s;
  s.name = "bench_membrane";
  MembraneMaterial film;
  film.name = "film";
  s.materials["film"] = film;
  return s;
}

/// A square sheet of about `triangles` triangles, randomly perturbed (mixed taut/wrinkled/slack).
struct Sheet {
  std::shared_ptr<Model> model;
  Positions x;
};

Sheet makeSheet(int triangles) {
  const int n = std::max(1, static_cast<int>(std::lround(std::sqrt(triangles / 2.0))));
  const Scenario s = filmScenario();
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
  a.folded = a.unstressed;
  a.triangle_member = Eigen::VectorXi::Zero(a.triangles.cols());
  a.materials.push_back(s.materials.at("film"));
  MemberMesh member;
  member.name = "sheet";
  a.members.push_back(member);
  Sheet sheet;
  sheet.model = std::make_shared<Model>(buildModel(s, a));
  sheet.x = a.unstressed * 1.001;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1e-4 / n, 1e-4 / n);
  for (int i = 0; i < sheet.x.cols(); ++i) sheet.x.col(i) += Vec3(u(rng), u(rng), u(rng));
  return sheet;
}

/// The bare edge-spring loop: unique edges, k (l - L) / l, serial scatter.
struct EdgeSprings {
  Eigen::Matrix2Xi edge_node;
  Eigen::VectorXd edge_rest_length, edge_stiffness;
  explicit EdgeSprings(const Model& model) {
    edge_node = uniqueEdges(model.assembly.triangles);
    edge_rest_length.resize(edge_node.cols());
    edge_stiffness.setConstant(edge_node.cols(), 1e5);
    for (int e = 0; e < edge_node.cols(); ++e)
      edge_rest_length(e) = (model.assembly.unstressed.col(edge_node(1, e)) - model.assembly.unstressed.col(edge_node(0, e))).norm();
  }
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

void runMembrane(benchmark::State& st, const Model& model, const Positions& x) {
  omp_set_num_threads(static_cast<int>(st.range(1)));
  MembraneTerm term(model);
  Forces f = Forces::Zero(3, model.numNodes());
  for (auto _ : st) {
    f.setZero();
    benchmark::DoNotOptimize(term.computeForces(model, x, f));
    benchmark::ClobberMemory();
  }
  st.counters["triangles"] = model.numTriangles();
  st.counters["ns_per_triangle"] =
      benchmark::Counter(static_cast<double>(model.numTriangles()) * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void runEdgeSprings(benchmark::State& st, const Model& model, const Positions& x) {
  const EdgeSprings springs(model);
  Forces f = Forces::Zero(3, model.numNodes());
  for (auto _ : st) {
    f.setZero();
    benchmark::DoNotOptimize(springs.compute(x, f));
    benchmark::ClobberMemory();
  }
  st.counters["triangles"] = model.numTriangles();
  st.counters["ns_per_triangle"] =
      benchmark::Counter(static_cast<double>(model.numTriangles()) * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

const Sheet& cachedSheet(int triangles) {
  static std::map<int, Sheet> cache;
  auto it = cache.find(triangles);
  if (it == cache.end()) it = cache.emplace(triangles, makeSheet(triangles)).first;
  return it->second;
}

void BM_MembraneSheet(benchmark::State& st) {
  const Sheet& sheet = cachedSheet(static_cast<int>(st.range(0)));
  runMembrane(st, *sheet.model, sheet.x);
}

void BM_EdgeSpringReferenceSheet(benchmark::State& st) {
  const Sheet& sheet = cachedSheet(static_cast<int>(st.range(0)));
  runEdgeSprings(st, *sheet.model, sheet.x);
}

BENCHMARK(BM_MembraneSheet)->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_EdgeSpringReferenceSheet)->ArgsProduct({{1000, 10000, 100000, 1000000}, {1}})->Unit(benchmark::kMicrosecond)->UseRealTime();

#ifdef IDP_BENCH_ANTENNA
/// The package root, from this file's path (.../bench/bench_membrane.cpp).
std::string sourceDir() {
  const std::string file = __FILE__;
  const size_t cut = file.rfind("/bench/");
  return cut == std::string::npos ? std::string(".") : file.substr(0, cut);
}

/// The IAE antenna at paper resolution x refinement, folded configuration.
void BM_MembraneAntenna(benchmark::State& st) {
  static std::map<int, std::shared_ptr<Model>> cache;
  const int refinement = static_cast<int>(st.range(0));
  if (!cache.count(refinement)) {
    try {
      Scenario s = loadScenarioFile(sourceDir() + "/config/iae_antenna.yaml");
      for (MemberParams& m : s.members) m.refinement = refinement;
      cache[refinement] = std::make_shared<Model>(buildModel(s, buildAssembly(s)));
    } catch (const std::exception& e) {
      st.SkipWithError(e.what());
      return;
    }
  }
  const Model& model = *cache[refinement];
  runMembrane(st, model, model.assembly.folded);
}
BENCHMARK(BM_MembraneAntenna)->ArgsProduct({{1, 4}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
#endif

}  // namespace

BENCHMARK_MAIN();
