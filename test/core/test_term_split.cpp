// The Simulator's term split: the one-thread step bit for bit whatever the assignment, the first
// assignment by its rule, an error on the second thread as on one, and the order of dependent terms.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/forces/cable.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"

#include "config_error_fixtures.hpp"
#include "membrane_fixtures.hpp"
#include "simulator_fixtures.hpp"

using namespace inflatable_deployment::core;

namespace {
using namespace test_fixtures;
}  // namespace

namespace {
/// A standalone point load of a given name. A name containing "contact" makes the term split's
/// first assignment (before any measurement) count it as the costliest term (simulator_terms.cpp,
/// balanceTerms()); the name also orders it last in the step.
class NamedLoad : public ForceTerm {
 public:
  NamedLoad(std::string name, int node, Vec3 load) : name_(std::move(name)), node_(node), load_(load) {}
  const char* name() const override { return name_.c_str(); }
  ForceKind kind() const override { return ForceKind::External; }
  bool standalone() const override { return true; }
  double compute(StepContext&, Forces& force) override {
    force.col(node_) += load_;
    return 0.0;
  }

 private:
  std::string name_;
  int node_;
  Vec3 load_;
};

/// A standalone load that depends on the position it acts on, and keeps it for Reader.
class Source : public ForceTerm {
 public:
  explicit Source(int node) : node_(node) {}
  const char* name() const override { return "source"; }
  ForceKind kind() const override { return ForceKind::External; }
  bool standalone() const override { return true; }
  double compute(StepContext& ctx, Forces& force) override {
    value_ = 2.0 - 100.0 * ctx.state.node_position(2, node_);
    force(2, node_) += value_;
    return 0.0;
  }
  double value() const { return value_; }

 private:
  int node_;
  double value_ = 0.0;
};

/// Reads Source's value of this step (computesAfter()): run before it, or beside it on the other
/// thread, it would read the last step's and the run would leave the one-thread run.
class Reader : public ForceTerm {
 public:
  Reader(const Source* source, int node) : source_(source), node_(node) {}
  const char* name() const override { return "reader"; }
  ForceKind kind() const override { return ForceKind::External; }
  bool standalone() const override { return true; }
  const ForceTerm* computesAfter() const override { return source_; }
  double compute(StepContext&, Forces& force) override {
    force(2, node_) -= 0.5 * source_->value();
    return 0.0;
  }

 private:
  const Source* source_;
  int node_;
};

/// A standalone point load (may run on the term split's second thread) that throws
/// NumericalError from step `throw_at` on.
class ThrowingLoad : public ForceTerm {
 public:
  ThrowingLoad(int node, long long throw_at) : node_(node), throw_at_(throw_at) {}
  const char* name() const override { return "throwing_load"; }
  ForceKind kind() const override { return ForceKind::External; }
  bool standalone() const override { return true; }
  double compute(StepContext& ctx, Forces& force) override {
    if (ctx.state.steps >= throw_at_) throw NumericalError("throwing_load refused the configuration");
    force.col(node_) += Vec3(0, 0, 1.0);
    return 0.0;
  }

 private:
  int node_;
  long long throw_at_;
};

/// Reads another term's last compute() (computesAfter()).
class After : public ForceTerm {
 public:
  explicit After(const ForceTerm* before) : before_(before) {}
  const char* name() const override { return "after"; }
  ForceKind kind() const override { return ForceKind::External; }
  const ForceTerm* computesAfter() const override { return before_; }
  double compute(StepContext&, Forces&) override { return 0.0; }

 private:
  const ForceTerm* before_;
};

/// The terms of the split runs below, beside the built-in membrane and stiffness damping.
enum class SplitTerms { PointLoad, ContactNamed, SourceAndReader, Throwing };

constexpr int kSheetCells = 20;
constexpr int kSheetCentre = 10 * (kSheetCells + 1) + 10;

struct SplitRun {
  State state;
  std::vector<TermProfile> first_assignment;  ///< profile() after the first step
  bool split_active_first = false;            ///< termSplitActive() after the first step
  bool split = false;                         ///< termSplit()
  long long stepped = 0;                      ///< steps that returned true
};

/// The pre-stretched 20 x 20 sheet (800 triangles) with `terms`, on `threads` threads, stepped up to
/// `steps` times (or to a pause).
SplitRun runSheet(SplitTerms terms, int threads, long long steps, long long throw_at = 0) {
  Scenario s = filmScenario();
  s.damping.mass_proportional_ratio = 0.02;
  s.damping.stiffness_proportional_ratio = 1e-8;
  s.integrator.threads = threads;
  const Assembly a = prestretchedSheet(s, kSheetCells, 1.01);
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  switch (terms) {
    case SplitTerms::PointLoad:
      sim.addTerm(std::make_unique<PointLoad>(kSheetCentre, Vec3(0, 0, 5.0)));
      break;
    case SplitTerms::ContactNamed:
      sim.addTerm(std::make_unique<NamedLoad>("contact_like_load", kSheetCentre, Vec3(0, 0, 5.0)));
      break;
    case SplitTerms::SourceAndReader: {
      auto source = std::make_unique<Source>(kSheetCentre);
      const Source* raw = source.get();
      sim.addTerm(std::move(source));
      sim.addTerm(std::make_unique<Reader>(raw, kSheetCentre + 3));
      break;
    }
    case SplitTerms::Throwing:
      sim.addTerm(std::make_unique<ThrowingLoad>(kSheetCentre, throw_at));
      sim.addTerm(std::make_unique<NamedLoad>("contact_like_load", kSheetCentre + 3, Vec3(0, 0, 1.0)));
      break;
  }
  SplitRun run;
  run.split = sim.termSplit();
  sim.reset(run.state);
  for (long long k = 0; k < steps; ++k) {
    if (!sim.step(run.state)) break;
    ++run.stepped;
    if (k == 0) {
      run.first_assignment = sim.profile();
      run.split_active_first = sim.termSplitActive();
    }
  }
  return run;
}

/// Whether each named term is assigned to the second thread in `profile`.
std::map<std::string, bool> secondThreadOf(const std::vector<TermProfile>& profile) {
  std::map<std::string, bool> out;
  for (const TermProfile& p : profile)
    if (p.name != "update" && p.name != "collision_filter") out[p.name] = p.second_thread;
  return out;
}

void expectSameState(const State& a, const State& b, const std::string& what) {
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.time_s, b.time_s) << what;
  EXPECT_TRUE((a.node_position.array() == b.node_position.array()).all()) << what;
  EXPECT_TRUE((a.node_position_prev.array() == b.node_position_prev.array()).all()) << what;
  EXPECT_EQ(a.energy.kinetic, b.energy.kinetic) << what;
  EXPECT_EQ(a.energy.strain, b.energy.strain) << what;
  EXPECT_EQ(a.energy.external_work, b.energy.external_work) << what;
  EXPECT_EQ(a.energy.dissipated, b.energy.dissipated) << what;
}
}  // namespace

// The term split promises the one-thread step bit for bit, whatever the assignment of the terms
// to the two threads and whichever thread runs an assigned term. Three term sets give three
// different first assignments (below); each run goes on past two measured assignments
// (2 x kBalanceSteps + 100 steps), whose outcome depends on timings and is not asserted: the
// positions, the previous positions and the energy books must equal the one-thread run's exactly.
TEST(Simulator, TermSplitGivesTheOneThreadStepBitForBitWhateverTheAssignment) {
  const long long steps = 2 * Simulator::kBalanceSteps + 100;
  for (SplitTerms terms : {SplitTerms::PointLoad, SplitTerms::ContactNamed, SplitTerms::SourceAndReader}) {
    const std::string what = "term set " + std::to_string(static_cast<int>(terms));
    const SplitRun one = runSheet(terms, 1, steps);
    const SplitRun two = runSheet(terms, 2, steps);
    EXPECT_FALSE(one.split) << what;
    ASSERT_TRUE(two.split) << what;
    EXPECT_TRUE(two.split_active_first) << what;  // the split starts on (simulator.cpp) and runs the first window
    ASSERT_EQ(one.stepped, steps) << one.state.pause.reason;
    ASSERT_EQ(two.stepped, steps) << two.state.pause.reason;
    EXPECT_GT(one.state.energy.external_work, 0.0) << what;  // the loads did work: the runs are not trivial
    expectSameState(one.state, two.state, what);
  }
}

// The first assignment, before any measurement, is a deterministic function of the terms
// (balanceTerms(): the contact terms count 1, the others 0.5 / number of terms; a term that is not
// standalone stays on the caller, with its load; a group (a term with those that compute after
// it) moves whole; the movable groups longest first, each to the less loaded thread, the caller
// on a tie). Expected, by that rule worked by hand (3 or 4 terms, loads 1/6 or 1/8):
//   point load (not standalone) 1/6 on the caller; membrane to the worker (0 < 1/6); damping to
//     the caller (1/6 = 1/6, a tie);
//   contact-named load 1 to the caller (0 = 0, a tie); membrane and damping to the worker
//     (1/6, 2/6 < 1);
//   source + reader, one group of 1/4, to the caller (tie); membrane and damping to the worker.
TEST(Simulator, TermSplitFirstAssignmentFollowsTheRule) {
  using Expected = std::map<std::string, bool>;
  const std::vector<std::pair<SplitTerms, Expected>> cases = {
      {SplitTerms::PointLoad, Expected{{"point_load", false}, {"membrane", true}, {"damping", false}}},
      {SplitTerms::ContactNamed, Expected{{"membrane", true}, {"damping", true}, {"contact_like_load", false}}},
      {SplitTerms::SourceAndReader, Expected{{"source", false}, {"reader", false}, {"membrane", true}, {"damping", true}}},
  };
  for (const auto& c : cases) {
    const SplitRun two = runSheet(c.first, 2, 1);
    ASSERT_TRUE(two.split);
    EXPECT_EQ(secondThreadOf(two.first_assignment), c.second) << "term set " << static_cast<int>(c.first);
    // One thread: nothing is assigned to a second thread.
    for (const auto& entry : secondThreadOf(runSheet(c.first, 1, 1).first_assignment)) EXPECT_FALSE(entry.second) << entry.first;
  }
}

// An exception of a term assigned to the second thread (the throwing load, first assignment:
// beside the membrane and the damping, the contact-named load on the caller) pauses the run as on
// one thread: at the same step, with the term's message, the last configuration kept and equal
// to the one-thread run's bit for bit.
TEST(Simulator, TermSplitPausesOnAnErrorOfATermOnTheSecondThreadAsOneThreadDoes) {
  const long long throw_at = Simulator::kBalanceSteps / 2;  // inside the first (deterministic) assignment
  const SplitRun one = runSheet(SplitTerms::Throwing, 1, 2 * throw_at, throw_at);
  const SplitRun two = runSheet(SplitTerms::Throwing, 2, 2 * throw_at, throw_at);
  ASSERT_TRUE(two.split);
  const std::map<std::string, bool> assigned = secondThreadOf(two.first_assignment);
  ASSERT_EQ(assigned.count("throwing_load"), 1u);
  EXPECT_TRUE(assigned.at("throwing_load"));
  EXPECT_FALSE(assigned.at("contact_like_load"));
  for (const SplitRun* run : {&one, &two}) {
    const State& state = run->state;
    EXPECT_EQ(run->stepped, throw_at);
    EXPECT_TRUE(state.pause.paused);
    EXPECT_NE(state.pause.reason.find("throwing_load refused the configuration"), std::string::npos) << state.pause.reason;
    EXPECT_EQ(state.steps, throw_at);
    EXPECT_TRUE(state.node_position.allFinite());
  }
  EXPECT_EQ(one.state.pause.reason, two.state.pause.reason);
  expectSameState(one.state, two.state, "at the pause");
}

// A term that computes after another must be registered after it and ordered after it in the
// step (addTerm refuses it otherwise, with or without the split).
TEST(Simulator, RefusesATermOrderedBeforeTheOneItReads) {
  Scenario s = filmScenario();
  s.integrator.threads = 2;
  auto model = std::make_shared<const Model>(buildModel(s, prestretchedSheet(s, 30, 1.01)));
  Simulator sim(model);
  PointLoad unregistered(0, Vec3::Zero());
  EXPECT_THROW(sim.addTerm(std::make_unique<After>(&unregistered)), Error);
  // The membrane (a built-in, rank after the unknown names such as "after") is registered but
  // runs after it.
  const ForceTerm* membrane = sim.findTerm("membrane");
  ASSERT_NE(membrane, nullptr);
  EXPECT_THROW(sim.addTerm(std::make_unique<After>(membrane)), Error);
  // Registered and ordered before: accepted, and the step runs.
  auto load = std::make_unique<PointLoad>(0, Vec3::Zero());
  const ForceTerm* first = load.get();
  sim.addTerm(std::move(load));
  sim.addTerm(std::make_unique<After>(first));
  State state;
  sim.reset(state);
  EXPECT_TRUE(sim.step(state)) << state.pause.reason;
}

