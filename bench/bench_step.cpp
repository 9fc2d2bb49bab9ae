// The full Simulator step and each force term, per triangle, against the bare edge-spring loop
// measured in the same run (docs/PERFORMANCE.md):
//   BM_AntennaStep/r/threads   DeploymentSession::step() of config/iae_antenna.yaml with every
//                              member at refinement r (1 = paper resolution, 1152 triangles),
//                              steps 6..25 of the run (6..11 on 2 threads) in every repetition;
//                              counters: ns per triangle of the step and of each term (from the
//                              Simulator profile, prepare + compute + finish), the bare loop,
//                              ratio = step / bare loop, dt, steps_per_s, real-time factor
//                              rtf = simulated seconds per wall second.
//   BM_AntennaTerm_<term>/r    one term alone (prepare + compute + finish) on a state a few steps
//                              into the run, 1 thread (positions frozen; the pressure term's gas
//                              keeps filling through the open valves from call to call).
//   BM_SheetStep/T/threads     a flat sheet of T triangles, membrane + contact (+ the built-ins).
//   BM_EdgeSpringLoop*         the bare loop itself, as a benchmark row.
//   BM_BulletAntenna/r         the same antenna mesh as one Bullet btSoftBody (pressure kPR,
//                              cluster self-collision CL_SELF), stepped at our dt; counter
//                              ours_over_bullet = our steps per second / Bullet's, same moment.
//                              Built only when <BulletSoftBody/btSoftBody.h> is on the include path.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/forces/hinge.hpp"
#include "inflatable_deployment/core/forces/pressure.hpp"
#include "inflatable_deployment/core/gas/valve_commands.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#if __has_include(<BulletSoftBody/btSoftBody.h>)
#include "bench_bullet.hpp"
#define IDP_BENCH_BULLET 1
#endif

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::bench;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kWarmupSteps = 5;        // contact memory and buffers reach their size
constexpr int kAntennaSteps = 20;      // timed steps per repetition (1 thread): steps 6..25 of the run
constexpr int kAntennaSteps2 = 6;      // the same with 2 threads (slow on a loaded machine)

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// config/iae_antenna.yaml with every member at `refinement` and `threads` OpenMP threads, from
/// the folded configuration itself (no initial relaxation: every restart() would repeat it, and
/// the figures stay comparable with the earlier sessions').
Scenario antennaScenario(int refinement, int threads) {
  Scenario s = benchAntennaScenario(refinement);
  s.integrator.threads = threads;
  s.integrator.relaxation_steps = 0;
  return s;
}

/// Per-term counters from the difference of two Simulator profiles over `steps` steps:
/// ns_tri_<term> = seconds of the term per step / triangles.
void profileCounters(benchmark::State& st, const std::vector<TermProfile>& before, const std::vector<TermProfile>& after,
                     double steps, double triangles) {
  for (size_t i = 0; i < after.size() && i < before.size(); ++i) {
    const double seconds = after[i].seconds - before[i].seconds;
    st.counters["ns_tri_" + after[i].name] = 1e9 * seconds / (steps * triangles);
  }
}

/// Wall-clock counters shared by the step benchmarks.
void stepCounters(benchmark::State& st, double wall_s, double steps, double triangles, double dt_s, double bare_s) {
  const double step_s = wall_s / steps;
  st.counters["triangles"] = triangles;
  st.counters["ns_per_triangle"] = nsPerTriangle(triangles);
  st.counters["bare_ns_per_tri"] = 1e9 * bare_s / triangles;
  st.counters["ratio"] = step_s / bare_s;
  st.counters["steps_per_s"] = 1.0 / step_s;
  st.counters["dt_us"] = 1e6 * dt_s;
  st.counters["rtf"] = dt_s / step_s;
}

// ---------------------------------------------------------------------------------------------
// (a) The antenna: full step

DeploymentSession& antennaSession(int refinement, int threads) {
  static std::map<std::pair<int, int>, std::unique_ptr<DeploymentSession>> cache;
  std::unique_ptr<DeploymentSession>& s = cache[{refinement, threads}];
  if (!s) s = std::make_unique<DeploymentSession>(antennaScenario(refinement, threads));
  return *s;
}

/// Back to the folded start, then kWarmupSteps steps: every measurement of the antenna starts at
/// the same step of the run (the gas sub-step count grows as the compartments fill, so the
/// cost of a step depends on how far into the run it is).
void restart(DeploymentSession& session) {
  session.reset();
  for (int i = 0; i < kWarmupSteps; ++i) session.step();
}

/// The benchmark's iterations, one session step each: steps and wall time [s]; `solves` (if
/// given) sums the Newton solves of backward-Euler steps. False (the benchmark skipped) on a pause.
bool timedSteps(benchmark::State& st, DeploymentSession& session, long long& steps, double& wall, long long* solves = nullptr) {
  const auto start = Clock::now();
  for (auto _ : st) {
    if (!session.step()) {
      st.SkipWithError(("paused: " + session.state().pause.reason).c_str());
      return false;
    }
    ++steps;
    if (solves != nullptr) *solves += session.state().integrator.newton_iterations;
  }
  wall = secondsSince(start);
  return true;
}

void BM_AntennaStep(benchmark::State& st) {
  const int refinement = static_cast<int>(st.range(0)), threads = static_cast<int>(st.range(1));
  DeploymentSession* session = nullptr;
  try {
    session = &antennaSession(refinement, threads);
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
    return;
  }
  restart(*session);
  const std::vector<TermProfile> before = session->profile();
  long long steps = 0;
  double wall = 0.0;
  if (!timedSteps(st, *session, steps, wall)) return;
  const double triangles = session->model().numTriangles();
  profileCounters(st, before, session->profile(), static_cast<double>(steps), triangles);
  st.counters["gas_substeps"] = session->state().gas_substeps;
  stepCounters(st, wall, static_cast<double>(steps), triangles, session->timeStep(),
               bareLoopSeconds(session->model(), session->state().node_position));
}
BENCHMARK(BM_AntennaStep)
    ->ArgsProduct({{1, 2, 4, 8}, {1}})
    ->ArgNames({"r", "threads"})
    ->Iterations(kAntennaSteps)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AntennaStep)
    ->ArgsProduct({{1, 2, 4, 8}, {2}})
    ->ArgNames({"r", "threads"})
    ->Iterations(kAntennaSteps2)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------------
// (a) The antenna: each term alone

/// A Simulator with every term of a DeploymentSession (session.cpp), a few steps into the run.
struct AntennaSim {
  std::shared_ptr<const Model> model;
  std::unique_ptr<Simulator> sim;
  State state;
};

AntennaSim& antennaSim(int refinement) {
  static std::map<int, std::unique_ptr<AntennaSim>> cache;
  std::unique_ptr<AntennaSim>& a = cache[refinement];
  if (a) return *a;
  a = std::make_unique<AntennaSim>();
  const Scenario s = antennaScenario(refinement, 1);
  s.validate();
  a->model = std::make_shared<const Model>(buildModel(s, buildAssembly(s)));
  a->sim = std::make_unique<Simulator>(a->model);
  auto pressure = std::make_unique<PressureTerm>(*a->model, nullptr);
  const PressureTerm* p = pressure.get();
  a->sim->addTerm(std::move(pressure));
  if (!a->model->assembly.hinges.empty()) a->sim->addTerm(std::make_unique<HingeTerm>(*a->model));
  for (auto& term : contact::makeContactTerms(*a->model)) a->sim->addTerm(std::move(term));
  a->sim->reset(a->state);
  initializeGasState(p->gasModel(), a->state.node_position, a->state);
  for (int i = 0; i < kWarmupSteps; ++i) {
    applyValveSchedule(p->gasModel(), a->state, a->state.time_s, a->sim->timeStep().step_s);  // as the session does
    a->sim->step(a->state);
  }
  return *a;
}

void BM_AntennaTerm(benchmark::State& st, std::string name) {
  const int refinement = static_cast<int>(st.range(0));
  AntennaSim& a = antennaSim(refinement);
  ForceTerm* term = a.sim->findTerm(name);
  if (!term) {
    st.SkipWithError(("no term " + name).c_str());
    return;
  }
  omp_set_num_threads(1);
  Forces force = Forces::Zero(3, a.model->numNodes());
  StepContext ctx{*a.model, a.state, a.state.time_s, a.sim->timeStep().substep_s};
  for (auto _ : st) {
    term->prepare(ctx);
    force.setZero();
    benchmark::DoNotOptimize(term->compute(ctx, force));
    term->finish(ctx);
    benchmark::ClobberMemory();
  }
  const double triangles = a.model->numTriangles();
  st.counters["triangles"] = triangles;
  st.counters["ns_per_triangle"] = nsPerTriangle(triangles);
  if (name == "pressure") st.counters["gas_substeps"] = a.state.gas_substeps;
  // the bare loop right after, same positions: a ratio that the machine's load affects less
  const double term_s = secondsPerCall(
      [&] {
        term->prepare(ctx);
        force.setZero();
        benchmark::DoNotOptimize(term->compute(ctx, force));
        term->finish(ctx);
      },
      0.01);
  st.counters["ratio"] = term_s / bareLoopSeconds(*a.model, a.state.node_position);
}

void BM_EdgeSpringLoopAntenna(benchmark::State& st) {
  AntennaSim& a = antennaSim(static_cast<int>(st.range(0)));
  const EdgeSprings springs(*a.model);
  Forces f = Forces::Zero(3, a.model->numNodes());
  for (auto _ : st) {
    f.setZero();
    benchmark::DoNotOptimize(springs.compute(a.state.node_position, f));
    benchmark::ClobberMemory();
  }
  st.counters["triangles"] = a.model->numTriangles();
  st.counters["ns_per_triangle"] = nsPerTriangle(a.model->numTriangles());
}
BENCHMARK(BM_EdgeSpringLoopAntenna)->ArgsProduct({{1, 2, 4, 8}})->ArgNames({"r"})->MinTime(0.1)->UseRealTime()->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------------
// (a') The antenna in backward-Euler steps (integrator.scheme implicit, h = 20 x the explicit
// step): the same steps 6-25 of the run, so that rtf compares with BM_AntennaStep's.

DeploymentSession& implicitAntennaSession(int refinement) {
  static std::map<int, std::unique_ptr<DeploymentSession>> cache;
  std::unique_ptr<DeploymentSession>& s = cache[refinement];
  if (!s) {
    Scenario scenario = antennaScenario(refinement, 1);
    scenario.integrator.scheme = "implicit";
    s = std::make_unique<DeploymentSession>(scenario);
  }
  return *s;
}

void BM_AntennaImplicitStep(benchmark::State& st) {
  const int refinement = static_cast<int>(st.range(0));
  DeploymentSession* session = nullptr;
  try {
    session = &implicitAntennaSession(refinement);
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
    return;
  }
  restart(*session);
  const std::vector<TermProfile> before = session->profile();
  const IntegratorDiagnostics start_diagnostics = session->state().integrator;
  long long steps = 0, solves = 0;
  double wall = 0.0;
  if (!timedSteps(st, *session, steps, wall, &solves)) return;
  const double triangles = session->model().numTriangles();
  const IntegratorDiagnostics& d = session->state().integrator;
  profileCounters(st, before, session->profile(), static_cast<double>(steps), triangles);
  st.counters["newton_solves"] = static_cast<double>(solves) / static_cast<double>(steps);
  st.counters["jacobians"] = static_cast<double>(d.jacobians - start_diagnostics.jacobians) / static_cast<double>(steps);
  st.counters["unconverged"] = static_cast<double>(d.unconverged_steps - start_diagnostics.unconverged_steps) / static_cast<double>(steps);
  stepCounters(st, wall, static_cast<double>(steps), triangles, session->state().time_step_s,
               bareLoopSeconds(session->model(), session->state().node_position));
}
BENCHMARK(BM_AntennaImplicitStep)->ArgsProduct({{1, 2}})->ArgNames({"r"})->Iterations(kAntennaSteps)->UseRealTime()->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------------
// (b) Flat sheets, membrane + contact

struct SheetSim {
  Sheet sheet;
  std::unique_ptr<Simulator> sim;
  State state;
};

SheetSim& sheetSim(int triangles, int threads) {
  static std::map<std::pair<int, int>, std::unique_ptr<SheetSim>> cache;
  std::unique_ptr<SheetSim>& c = cache[{triangles, threads}];
  if (c) return *c;
  c = std::make_unique<SheetSim>();
  Scenario s = filmScenario();
  s.integrator.threads = threads;
  s.contact.damping_ratio = 0.1;
  c->sheet = makeSheet(triangles, s);
  c->sim = std::make_unique<Simulator>(c->sheet.model);
  for (auto& term : contact::makeContactTerms(*c->sheet.model)) c->sim->addTerm(std::move(term));
  c->sim->reset(c->state);
  for (int i = 0; i < 3; ++i) c->sim->step(c->state);  // 3: a 10^6-triangle step takes seconds
  return *c;
}

void BM_SheetStep(benchmark::State& st) {
  const int triangles = static_cast<int>(st.range(0)), threads = static_cast<int>(st.range(1));
  SheetSim& c = sheetSim(triangles, threads);
  const std::vector<TermProfile> before = c.sim->profile();
  long long steps = 0;
  const auto start = Clock::now();
  for (auto _ : st) {
    if (!c.sim->step(c.state)) {
      st.SkipWithError(("paused: " + c.state.pause.reason).c_str());
      return;
    }
    ++steps;
  }
  const double wall = secondsSince(start);
  const Model& model = *c.sheet.model;
  profileCounters(st, before, c.sim->profile(), static_cast<double>(steps), model.numTriangles());
  stepCounters(st, wall, static_cast<double>(steps), model.numTriangles(), c.sim->timeStep().step_s,
               bareLoopSeconds(model, c.state.node_position));
}
BENCHMARK(BM_SheetStep)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"triangles", "threads"})
    ->MinTime(0.3)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------------
// (b') A quasi-static problem three ways: the bench sheet (1 m, 512 triangles) pre-stretched by
// 0.5 %, its edges fixed, a 20 N point load at its centre from t = 0, the fundamental mode
// critically damped; 0.2 s simulated (about 20 periods: at rest) explicit (scheme 0), "auto"
// (1) and backward Euler throughout (2), at h = h_over_dt x the explicit step. Counters: rtf, the
// centre deflection w_m at the end (the static solution once at rest), the steps taken.

class CentreLoad : public ForceTerm {
 public:
  CentreLoad(int node, double load_n) : node_(node), load_n_(load_n) {}
  const char* name() const override { return "point_load"; }
  ForceKind kind() const override { return ForceKind::External; }
  double compute(StepContext&, Forces& force) override {
    force(2, node_) += load_n_;
    return 0.0;
  }

 private:
  int node_;
  double load_n_;
};

void BM_LoadedSheetToRest(benchmark::State& st) {
  static const char* kSchemes[] = {"explicit", "auto", "implicit"};
  const int scheme = static_cast<int>(st.range(0));
  Scenario s = filmScenario();
  const MembraneMaterial& film = s.materials.at("film");
  const int n = 16;
  Sheet sheet = makeSheet(2 * n * n, s);
  Assembly a = sheet.model->assembly;
  const double stretch = 1.005;
  a.folded = a.unstressed * stretch;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      if (i == 0 || j == 0 || i == n || j == n) a.fixed_nodes.push_back(j * (n + 1) + i);
  const double tension = film.youngs_modulus_pa * 0.5 * (stretch * stretch - 1) / (1 - film.poisson_ratio) * film.thickness_m;
  s.damping.reference_frequency_hz = std::sqrt(tension / (film.density_kg_m3 * film.thickness_m)) * std::sqrt(2.0) / 2.0;
  s.damping.mass_proportional_ratio = 1.0;
  s.integrator.threads = 1;
  const int factor = static_cast<int>(st.range(1));  // h / dt
  s.integrator.implicit_time_step_s = factor * Simulator(std::make_shared<const Model>(buildModel(s, a))).timeStep().step_s;
  s.integrator.scheme = kSchemes[scheme];
  auto model = std::make_shared<const Model>(buildModel(s, a));
  const int centre = (n / 2) * (n + 1) + n / 2;
  double wall = 0.0, w = 0.0, simulated = 0.0;
  long long steps = 0;
  for (auto _ : st) {
    Simulator sim(model);
    sim.addTerm(std::make_unique<CentreLoad>(centre, 20.0));
    State state;
    sim.reset(state);
    const auto start = Clock::now();
    sim.run(state, 0.2);
    wall += secondsSince(start);
    if (state.pause.paused) {
      st.SkipWithError(("paused: " + state.pause.reason).c_str());
      return;
    }
    w = state.node_position(2, centre);
    simulated += state.time_s;
    steps += state.steps;
  }
  st.counters["rtf"] = simulated / wall;
  st.counters["w_m"] = w;
  st.counters["steps"] = static_cast<double>(steps) / static_cast<double>(st.iterations());
}
BENCHMARK(BM_LoadedSheetToRest)
    ->Args({0, 1})
    ->Args({1, 20})
    ->Args({2, 20})
    ->Args({1, 100})
    ->Args({2, 100})
    ->Args({2, 500})
    ->ArgNames({"scheme", "h_over_dt"})
    ->Iterations(3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// The peer: Bullet soft body on the same antenna mesh

#ifdef IDP_BENCH_BULLET
struct BulletAntenna {
  btSoftBodyRigidBodyCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  btSoftBody* body = nullptr;  // owned below
  std::vector<btScalar> vertices;
  std::vector<int> triangles;
  ~BulletAntenna() {
    if (body) {
      world.removeSoftBody(body);
      delete body;
    }
  }
};

/// One soft body: the folded antenna mesh, total mass of the model, linear stiffness 1,
/// pressure kPR = 100 Pa, cluster self-collision on one convex cluster per triangle.
std::unique_ptr<BulletAntenna> makeBulletAntenna(const Model& model) {
  auto b = std::make_unique<BulletAntenna>();
  b->world.setGravity(btVector3(0, 0, 0));
  btSoftBodyWorldInfo& info = b->world.getWorldInfo();
  info.m_gravity.setZero();
  info.m_broadphase = &b->broadphase;
  info.m_dispatcher = &b->dispatcher;
  info.m_sparsesdf.Initialize();
  const Positions& x = model.assembly.folded;
  for (int i = 0; i < x.cols(); ++i)
    for (int j = 0; j < 3; ++j) b->vertices.push_back(static_cast<btScalar>(x(j, i)));
  const Triangles& t = model.assembly.triangles;
  for (int i = 0; i < t.cols(); ++i)
    for (int j = 0; j < 3; ++j) b->triangles.push_back(t(j, i));
  b->body = btSoftBodyHelpers::CreateFromTriMesh(info, b->vertices.data(), b->triangles.data(), static_cast<int>(t.cols()), false);
  b->body->m_cfg.kPR = 100.0;
  b->body->m_cfg.kDP = 0.01;
  b->body->m_cfg.piterations = 1;
  b->body->m_cfg.collisions = btSoftBody::fCollision::SDF_RS | btSoftBody::fCollision::CL_SS | btSoftBody::fCollision::CL_SELF;
  b->body->m_materials[0]->m_kLST = 1.0;
  b->body->generateClusters(0);
  b->body->setTotalMass(static_cast<btScalar>(model.node_mass.sum()), false);
  b->world.addSoftBody(b->body);
  return b;
}

void BM_BulletAntenna(benchmark::State& st) {
  const int refinement = static_cast<int>(st.range(0));
  DeploymentSession& ours = antennaSession(refinement, 1);
  static std::map<int, std::unique_ptr<BulletAntenna>> cache;
  std::unique_ptr<BulletAntenna>& b = cache[refinement];
  if (!b) b = makeBulletAntenna(ours.model());
  const btScalar dt = static_cast<btScalar>(ours.timeStep());
  long long steps = 0;
  const auto start = Clock::now();
  for (auto _ : st) {
    b->world.stepSimulation(dt, 0);  // maxSubSteps 0: exactly one step of dt
    ++steps;
  }
  const double bullet_step_s = secondsSince(start) / static_cast<double>(steps);
  restart(ours);  // the same steps as BM_AntennaStep
  const auto ours_start = Clock::now();
  for (int i = 0; i < kAntennaSteps; ++i) ours.step();
  const double ours_step_s = secondsSince(ours_start) / kAntennaSteps;
  st.counters["triangles"] = ours.model().numTriangles();
  st.counters["ns_per_triangle"] = nsPerTriangle(ours.model().numTriangles());
  st.counters["dt_us"] = 1e6 * ours.timeStep();
  st.counters["steps_per_s"] = 1.0 / bullet_step_s;
  st.counters["ours_steps_per_s"] = 1.0 / ours_step_s;
  st.counters["ours_over_bullet"] = bullet_step_s / ours_step_s;
  st.counters["clusters"] = b->body->clusterCount();
}
// r = 8 (76,416 clusters) crashes inside Bullet 3.24 (segmentation fault), so up to r = 4.
BENCHMARK(BM_BulletAntenna)->ArgsProduct({{1, 2, 4}})->ArgNames({"r"})->MinTime(0.3)->UseRealTime()->Unit(benchmark::kMicrosecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  // One BM_AntennaTerm_<term> per term of the paper-resolution antenna, at every refinement.
  std::vector<std::string> names;
  try {
    AntennaSim& a = antennaSim(1);
    for (int i = 0; i < a.sim->numTerms(); ++i) names.push_back(a.sim->term(i).name());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_step: antenna not built (%s); term benchmarks skipped\n", e.what());
  }
  for (const std::string& name : names) {
    benchmark::RegisterBenchmark(("BM_AntennaTerm_" + name).c_str(), BM_AntennaTerm, name)
        ->ArgsProduct({{1, 2, 4, 8}})
        ->ArgNames({"r"})
        ->MinTime(0.05)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
