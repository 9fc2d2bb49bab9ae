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

#include "bench_common.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/model.hpp"

#include "inflatable_deployment/core/geometry/build_assembly.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::bench;

namespace {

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

/// The IAE antenna at paper resolution x refinement, folded configuration.
void BM_MembraneAntenna(benchmark::State& st) {
  static std::map<int, std::shared_ptr<Model>> cache;
  const int refinement = static_cast<int>(st.range(0));
  if (!cache.count(refinement)) {
    try {
      const Scenario s = benchAntennaScenario(refinement);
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

}  // namespace

BENCHMARK_MAIN();
