/// Self-contact time per step against mesh size (METHOD.md section 6): a sheet Z-folded into
/// four stacked layers, from 10^3 to 10^6 triangles, on 1 and 2 threads. BM_ContactStep
/// compresses the stack so that the layers are 0.9 h* apart (every node in contact, the worst
/// case); BM_ContactStepFolded evaluates the folded configuration itself (layers 2 h* apart,
/// no contact, every node a candidate of the side memory). The counter ns_per_triangle is the time of
/// one ContactTerm::evaluate() per triangle: a flat counter over the sizes means a log-log slope
/// of 1. The configuration does not move, so the proximity list (proximity_list.hpp) is reused
/// and these time the narrow phase and accumulation; BM_ContactStepRebuild invalidates the list
/// before every evaluation (compressed stack), the cost of a step that rebuilds it (with the
/// smallest skin, 3 h*).

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <map>
#include <memory>

#include "../test/core/test_contact_helpers.hpp"
#include "inflatable_deployment/core/contact/contact_term.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;

namespace {

struct Case {
  Model model;
  std::unique_ptr<ContactTerm> term;
  Positions compressed;  ///< layers 0.9 h* apart [m]
};

/// A Z-folded sheet of about `triangles` triangles (4 layers, 1 cm cells), built once per size.
Case& folded(int triangles) {
  static std::map<int, std::unique_ptr<Case>> cases;
  std::unique_ptr<Case>& c = cases[triangles];
  if (c) return *c;
  c = std::make_unique<Case>();
  const int layers = 4;
  const int nv = static_cast<int>(std::lround(std::sqrt(triangles / (2.0 * layers)))) + 1;
  const int nu = layers * (nv - 1) + 1;
  const double spacing = 0.01, gap = spacing;
  Assembly a = contact_test::emptyAssembly();
  Positions x;
  Triangles t;
  contact_test::zFoldedSheet(nu, nv, spacing, gap, layers, x, t);
  contact_test::addMember(a, "sheet", x, t);
  c->model = contact_test::makeModel(a, 1e-5);
  c->term = std::make_unique<ContactTerm>(c->model);  // derived h* and k, start-up check
  c->compressed = a.folded;
  c->compressed.row(2) *= 0.9 * c->term->parameters().thickness_m / gap;
  return *c;
}

void runSteps(benchmark::State& state, bool compressed, bool rebuild = false) {
  const int triangles = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Case& c = folded(triangles);
  const Positions& x = compressed ? c.compressed : c.model.assembly.folded;
  const int previous_threads = omp_get_max_threads();
  omp_set_num_threads(threads);
  Forces force = Forces::Zero(3, c.model.numNodes());
  ContactDiagnostics diagnostics;
  c.term->evaluate(x, force, diagnostics);  // warm-up: buffers reach their size
  // The list as a run at rest would have it (the cases share a term: not the skin of the jump
  // from the other configuration).
  c.term->invalidateProximityList();
  force.setZero();
  c.term->evaluate(x, force, diagnostics);
  for (auto _ : state) {
    force.setZero();
    if (rebuild) c.term->invalidateProximityList();
    benchmark::DoNotOptimize(c.term->evaluate(x, force, diagnostics));
  }
  omp_set_num_threads(previous_threads);
  const double num_triangles = c.model.assembly.numTriangles();
  state.counters["triangles"] = num_triangles;
  state.counters["active_contacts"] = diagnostics.active_contacts;
  state.counters["candidate_pairs"] = diagnostics.candidate_pairs;
  state.counters["ns_per_triangle"] =
      benchmark::Counter(num_triangles * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_ContactStep(benchmark::State& state) { runSteps(state, true); }
void BM_ContactStepFolded(benchmark::State& state) { runSteps(state, false); }
void BM_ContactStepRebuild(benchmark::State& state) { runSteps(state, true, true); }

}  // namespace

BENCHMARK(BM_ContactStep)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"triangles", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ContactStepFolded)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"triangles", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_ContactStepRebuild)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"triangles", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
