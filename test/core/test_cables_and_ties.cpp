// Cables, reels, lens restraints and ties in the Simulator: tension only, slack take-up, paying out
// and reeling in, the slip clutch, the restraint's cut, masses and stiffness, and their energy books.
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

TEST(Simulator, CablesAreTensionOnly) {
  BarModel bars;
  bars.bar_node.resize(2, 1);
  bars.bar_node << 0, 1;
  bars.bar_rest_length.setConstant(1, 1.0);
  bars.bar_axial_stiffness.setConstant(1, 1000.0);
  Positions x(3, 2);
  x.col(0) = Vec3::Zero();
  x.col(1) = Vec3(0.6, 0.8, 0.0) * 1.01;
  Forces f = Forces::Zero(3, 2);
  const double e = computeBarForces(bars, true, x, f);
  EXPECT_NEAR(e, 0.5 * 1000 * 0.01 * 0.01, 1e-12);
  EXPECT_NEAR(f.col(0).norm(), 10.0, 1e-9);
  EXPECT_NEAR(f.col(0).dot(Vec3(0.6, 0.8, 0)), 10.0, 1e-9);  // pulls a toward b
  EXPECT_TRUE((f.col(0) + f.col(1)).isZero(1e-12));
  x.col(1) = Vec3(0.6, 0.8, 0.0) * 0.9;
  f.setZero();
  EXPECT_EQ(computeBarForces(bars, true, x, f), 0.0);
  EXPECT_TRUE(f.isZero(0.0));
  EXPECT_GT(computeBarForces(bars, false, x, f), 0.0);  // a tie pushes back
}

// One cable between nodes 0 and 1: design length 1 m, k = 1000 N/m, stowed at 3 m.
namespace {
// The film sheet's scenario for energy-book checks: SVK (wrinkling off: no kinks in the force
// law) at a quarter of the stable step.
Scenario smoothSheetScenario() {
  Scenario s = filmScenario();
  s.membrane.wrinkling = false;
  s.integrator.safety_factor = 0.25;
  return s;
}

Model oneStowedCable() {
  Model model;
  model.cables.bar_node.resize(2, 1);
  model.cables.bar_node << 0, 1;
  model.cables.bar_rest_length.setConstant(1, 1.0);
  model.cables.bar_axial_stiffness.setConstant(1, 1000.0);
  model.cables.bar_folded_excess.setConstant(1, 2.0);
  return model;
}

// That cable on a reel: paid out until reel_in_at_s, reeled in over 1 s, slipping above
// tension_n (0: no limit).
Model oneReeledCable(double reel_in_at_s, double tension_n = 0.0) {
  Model model = oneStowedCable();
  model.cables.reel_in_at_s = reel_in_at_s;
  model.cables.closing_time_s = 1.0;
  model.cables.reel_tension_n = tension_n;
  return model;
}

// Steps `sim` from a reset `state` `steps` times; the largest energy-balance error on the way
// (stops at a pause, which the caller asserts against).
double worstBalanceOver(Simulator& sim, State& state, int steps) {
  sim.reset(state);
  double worst = 0.0;
  for (int k = 0; k < steps && sim.step(state); ++k) worst = std::max(worst, state.energy.balance_relative_error);
  return worst;
}

// A two-node bar term (cable, restraint) evaluated at time t with node 0 at the origin and node
// 1 at (l, 0, 0): (energy [J], force on node 0 along +x, towards node 1 [N]).
std::pair<double, double> cableAt(ForceTerm& term, const Model& model, State& state, double l, double t, long long steps) {
  state.node_position = Positions::Zero(3, 2);
  state.node_position.col(1) = Vec3(l, 0.0, 0.0);
  state.steps = steps;
  StepContext ctx{model, state, t, 1e-3};
  Forces f = Forces::Zero(3, 2);
  const double e = term.compute(ctx, f);
  return std::make_pair(e, f(0, 0));
}
}  // namespace

// joints.cables_take_up_slack: a cable stowed at 3 m with a 1 m design length never pulls while
// its ends approach (0 force, 0 energy: the rest length follows them down), is taut at the
// shortest distance reached once they part again (T = k (l - l_min)), stops at its design length,
// and starts again from the stowed length on a new run (steps = 0).
TEST(Simulator, CableTakesUpItsSlackWithoutPulling) {
  Model model = oneStowedCable();
  model.cables.take_up_slack = true;
  State state;
  CableTerm term;
  auto at = [&](double l, long long steps) { return cableAt(term, model, state, l, 0.0, steps); };
  EXPECT_EQ(at(3.0, 0).first, 0.0);
  for (double l : {2.8, 2.2, 1.7}) {
    const auto r = at(l, 1);
    EXPECT_EQ(r.first, 0.0) << l;
    EXPECT_EQ(r.second, 0.0) << l;
    EXPECT_NEAR(term.restLengths()[0], l, 1e-15);
  }
  const auto taut = at(1.71, 1);  // parting again: taut at the shortest distance, 1.7 m
  EXPECT_NEAR(taut.second, 1000.0 * 0.01, 1e-9);
  EXPECT_NEAR(taut.first, 0.5 * 1000.0 * 0.01 * 0.01, 1e-12);
  at(0.8, 1);  // closer than the design length: the rest length stops at 1 m
  EXPECT_DOUBLE_EQ(term.restLengths()[0], 1.0);
  EXPECT_NEAR(at(1.02, 1).second, 1000.0 * 0.02, 1e-9);
  EXPECT_EQ(at(2.5, 0).first, 0.0);  // a new run: stowed length again, slack at 2.5 m
  EXPECT_DOUBLE_EQ(term.restLengths()[0], 2.5);
}

// joints.cables_reel_in_at_s: a cable stowed at 3 m (design 1 m) is paid out freely before the
// reel starts (no force while its ends part to 5 m, its rest length follows them), then is reeled
// in linearly from the 5 m reached to the design length over closing_time_s: taut against ends
// held at 5 m with T = k (5 - r(t)), and the reel's work -(T_old + T_new) / 2 (r_new - r_old) is reported
// as driven work (over the reel-in, the energy it stored in the held cable).
TEST(Simulator, CablePaidOutThenReeledIn) {
  Model model = oneReeledCable(2.0);
  State state;
  CableTerm term;
  double driven = 0.0;
  auto at = [&](double l, double t, long long steps) {
    const auto ef = cableAt(term, model, state, l, t, steps);
    driven += term.drivenWork();
    return ef;
  };
  EXPECT_EQ(at(3.0, 0.0, 0).first, 0.0);
  for (int k = 1; k <= 20; ++k) {  // the ends part to 5 m before the reel starts: paid out
    const auto ef = at(3.0 + 0.1 * k, 0.1 * k * 1.9 / 2.0, k);
    EXPECT_EQ(ef.first, 0.0);
    EXPECT_EQ(ef.second, 0.0);
  }
  EXPECT_NEAR(term.restLengths()[0], 5.0, 1e-12);
  EXPECT_EQ(driven, 0.0);  // paying out (at zero tension) does no work
  const auto half = at(5.0, 2.5, 21);  // half-way: rest 5 - 0.5 x 4 = 3 m
  EXPECT_NEAR(term.restLengths()[0], 3.0, 1e-12);
  EXPECT_NEAR(half.second, 1000.0 * 2.0, 1e-9);
  EXPECT_NEAR(half.first, 0.5 * 1000.0 * 2.0 * 2.0, 1e-9);
  const auto done = at(5.0, 3.5, 22);  // reeled in: the design length
  EXPECT_DOUBLE_EQ(term.restLengths()[0], 1.0);
  EXPECT_NEAR(done.first, 0.5 * 1000.0 * 4.0 * 4.0, 1e-9);
  EXPECT_NEAR(driven, done.first, 1e-9);  // all of the stored energy came from the reel
}

// The reel takes up the slack first: paid out to 5 m, with the ends back at 4 m when it starts,
// it reels in from 4 m (taut at once), not from 5 m (slack for the first quarter of the reel time).
TEST(Simulator, ReelTakesUpTheSlackWhenItStarts) {
  Model model = oneReeledCable(2.0);
  State state;
  CableTerm term;
  auto at = [&](double l, double t, long long steps) { return cableAt(term, model, state, l, t, steps); };
  at(3.0, 0.0, 0);
  at(5.0, 1.0, 1);  // paid out to 5 m
  EXPECT_EQ(at(4.0, 1.5, 2).second, 0.0);
  EXPECT_NEAR(term.restLengths()[0], 5.0, 1e-12);
  at(4.0, 2.0, 3);  // the reel starts: from 4 m
  EXPECT_NEAR(term.restLengths()[0], 4.0, 1e-12);
  EXPECT_NEAR(at(4.0, 2.5, 4).second, 1000.0 * 1.5, 1e-9);  // half-way: rest 4 - 0.5 x 3 = 2.5 m
}

// joints.cables_reel_tension_n: reeling in against ends held at 5 m, the reel slips at its limit
// (100 N here: T = 100 N, not 2000 N, half-way and after the reel time); once the ends come within
// the design length the cable locks there and is a plain cable again (no slip at 1000 N).
TEST(Simulator, ReelSlipsAtItsTensionLimitThenLocks) {
  Model model = oneReeledCable(2.0, 100.0);
  State state;
  CableTerm term;
  auto at = [&](double l, double t, long long steps) { return cableAt(term, model, state, l, t, steps).second; };
  at(3.0, 0.0, 0);
  at(5.0, 1.0, 1);                                 // paid out to 5 m
  EXPECT_NEAR(at(5.0, 2.5, 2), 100.0, 1e-9);       // half-way: slipping at the limit
  EXPECT_NEAR(term.restLengths()[0], 4.9, 1e-12);
  EXPECT_NEAR(at(5.0, 3.5, 3), 100.0, 1e-9);       // the reel time is over: still at the limit
  EXPECT_NEAR(at(3.0, 3.6, 4), 100.0, 1e-9);       // the load comes up: reeled in behind it
  at(1.05, 3.7, 5);                                // within the design length + T / k: locked
  EXPECT_DOUBLE_EQ(term.restLengths()[0], 1.0);
  EXPECT_NEAR(at(2.0, 3.8, 6), 1000.0, 1e-9);      // a plain cable again: T = k (2 - 1)
}

// A restraint cord (Model::restraints): tension-only at its stowed length until release_at_s
// (T = k (l - L) = 1000 x 0.2 = 200 N at 1.2 m, nothing at 0.8 m), then cut: no force, and the
// step that cuts it books its energy -U = -20 J as driven work, once; a new run holds again.
TEST(Simulator, RestraintHoldsUntilCutAndBooksItsEnergy) {
  Model model;
  model.restraints.bar_node.resize(2, 1);
  model.restraints.bar_node << 0, 1;
  model.restraints.bar_rest_length.setConstant(1, 1.0);
  model.restraints.bar_axial_stiffness.setConstant(1, 1000.0);
  model.restraints.bar_folded_excess.setZero(1);
  model.restraints.release_at_s = 2.0;
  RestraintTerm term;
  State state;
  auto at = [&](double l, double t, long long steps) { return cableAt(term, model, state, l, t, steps); };
  EXPECT_NEAR(at(1.2, 0.0, 0).second, 200.0, 1e-9);
  EXPECT_NEAR(at(1.2, 1.0, 1).first, 20.0, 1e-9);
  EXPECT_EQ(at(0.8, 1.5, 2).second, 0.0);  // tension only
  EXPECT_EQ(term.drivenWork(), 0.0);
  const auto cut = at(1.2, 2.0, 3);
  EXPECT_EQ(cut.first, 0.0);
  EXPECT_EQ(cut.second, 0.0);
  EXPECT_NEAR(term.drivenWork(), -20.0, 1e-9);
  EXPECT_TRUE(term.released());
  EXPECT_EQ(at(1.5, 2.1, 4).second, 0.0);
  EXPECT_EQ(term.drivenWork(), 0.0);  // booked once
  EXPECT_NEAR(at(1.2, 0.0, 0).second, 200.0, 1e-9);  // a new run
  EXPECT_FALSE(term.released());
}

// Cut in the middle of a run, a stretched cord across a sheet leaves the books balanced: its
// stored energy leaves as driven work (unbooked, the whole of it would be missing at the cut).
TEST(Simulator, CutRestraintKeepsTheEnergyBalance) {
  Scenario s = smoothSheetScenario();
  Assembly a = sheetAssembly(4, 4, 0.1, 0.1, s);
  CableElement cord;
  cord.node_a = 0;
  cord.node_b = 24;
  cord.rest_length_m = 0.9 * (a.unstressed.col(24) - a.unstressed.col(0)).norm();  // stretched by 11 %
  cord.area_m2 = 1.1e-8;
  cord.youngs_modulus_pa = 131e9;
  cord.density_kg_m3 = 1440;
  a.restraints.push_back(cord);
  const double dt = 0.25 * estimateStableTimeStep(buildModel(s, a)).limit_s;
  s.joints.lens_restraint_release_s = 1500 * dt;
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  State state;
  const double worst_before = worstBalanceOver(sim, state, 1499);
  const double held = state.energy.potential_other;  // the cord's energy just before the cut
  double worst = 0.0;
  for (int k = 0; k < 1500 && sim.step(state); ++k) worst = std::max(worst, state.energy.balance_relative_error);
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  const EnergyState& e = state.energy;
  std::printf("cut restraint: cord held %.4g J, external work %.4g J, cord after %.3g J, kinetic %.4g J, strain %.4g J, "
              "max balance error %.3g before, %.3g after the cut\n",
              held, e.external_work, e.potential_other, e.kinetic, e.strain, worst_before, worst);
  EXPECT_GT(held, 0.1);
  EXPECT_EQ(e.potential_other, 0.0);
  EXPECT_NEAR(e.external_work, -held, 0.02 * held);  // one step's motion apart
  EXPECT_LT(worst_before, 1e-2);
  EXPECT_LT(worst, 1e-2);
}

// joints.cables_reel_tension_until_s: the clutch slips at 100 N until 2.5 s, then its limit is
// lifted and the reel goes on from the 4.9 m it had reached, on a new schedule to the design
// length at the end of the reel time (3 s): continuous at the lift (still 100 N), 2050 N half-way
// (rest 2.95 m against ends held at 5 m), the design length at 3 s.
TEST(Simulator, ReelTensionLimitLiftedGoesOnFromTheLengthsReached) {
  Model model = oneReeledCable(2.0, 100.0);
  model.cables.reel_tension_until_s = 2.5;
  State state;
  CableTerm term;
  auto at = [&](double l, double t, long long steps) { return cableAt(term, model, state, l, t, steps).second; };
  at(3.0, 0.0, 0);
  at(5.0, 1.0, 1);                               // paid out
  EXPECT_NEAR(at(5.0, 2.25, 2), 100.0, 1e-9);    // slipping
  EXPECT_NEAR(term.restLengths()[0], 4.9, 1e-12);
  EXPECT_NEAR(at(5.0, 2.5, 3), 100.0, 1e-9);     // the limit is lifted: no jump
  EXPECT_NEAR(at(5.0, 2.75, 4), 2050.0, 1e-6);   // no slip any more
  EXPECT_NEAR(term.restLengths()[0], 2.95, 1e-12);
  at(5.0, 3.0, 5);
  EXPECT_DOUBLE_EQ(term.restLengths()[0], 1.0);
  Scenario s = filmScenario();
  s.joints.cables_reel_in_at_s = 2.0;
  s.joints.closing_time_s = 1.0;
  s.joints.cables_reel_tension_until_s = 3.5;  // after the reel time
  EXPECT_EQ(config_error_fixtures::configErrorKey([&] { s.joints.validate("joints"); }), "joints.cables_reel_tension_until_s");
}

// joints.cables_reel_tension_lift_length_m: the limit (100 N) holds while the load is far (5 m
// against a 1 m design length) and is lifted once it has come within 0.5 m; from then on the reel
// does not slip (400 N at the end of the re-based schedule, ends at 1.4 m), and 0.6 m away it was
// still limited.
TEST(Simulator, ReelTensionLimitLiftedOnceTheLoadIsClose) {
  Model model = oneReeledCable(2.0, 100.0);
  model.cables.reel_tension_lift_length_m = 0.5;
  State state;
  CableTerm term;
  auto at = [&](double l, double t, long long steps) { return cableAt(term, model, state, l, t, steps).second; };
  at(3.0, 0.0, 0);
  at(5.0, 1.0, 1);                                // paid out
  EXPECT_NEAR(at(5.0, 2.2, 2), 100.0, 1e-9);      // far: slipping at the limit
  EXPECT_NEAR(at(1.6, 2.3, 3), 0.0, 1e-9);        // 0.6 m away: still limited (slack now)
  EXPECT_EQ(at(1.4, 2.4, 4), 0.0);                // 0.4 m: lifted, re-based on the 3.8 m reached
  EXPECT_NEAR(term.restLengths()[0], 3.8, 1e-12); // (the schedule at 2.3 s: 1 + 0.7 x 4)
  EXPECT_NEAR(at(1.4, 3.0, 5), 400.0, 1e-9);      // the schedule's end (3 s): no slip
  EXPECT_DOUBLE_EQ(term.restLengths()[0], 1.0);
}

// A load pulled away from a slipping reel (T = 100 N, 1 cm per step): the clutch gives 1 cm of
// line per step at 100 N, so it takes T dl = 1 J per step out of the system (driven work -1 J)
// and the cable's energy stays T^2 / 2k = 5 J. (U(x, r_new) - U(x, r_old) would book
// -(T dl + k dl^2 / 2) = -1.05 J: the stretch of one step's motion, which the applied force never had.)
TEST(Simulator, SlippingReelBooksTensionTimesSlip) {
  Model model = oneReeledCable(1.0, 100.0);
  State state;
  CableTerm term;
  cableAt(term, model, state, 3.0, 0.0, 0);
  cableAt(term, model, state, 5.0, 0.5, 1);  // paid out
  cableAt(term, model, state, 5.0, 2.0, 2);  // reeled in against the held load: slipping at T
  for (int k = 1; k <= 10; ++k) {
    const auto ef = cableAt(term, model, state, 5.0 + 0.01 * k, 2.0 + 1e-3 * k, 2 + k);
    EXPECT_NEAR(ef.second, 100.0, 1e-9);
    EXPECT_NEAR(ef.first, 5.0, 1e-9);
    EXPECT_NEAR(term.drivenWork(), -1.0, 1e-9) << "step " << k;
  }
}

TEST(Simulator, CableAndTieMassesStiffnessAndStableStep) {
  Scenario s = filmScenario();
  Assembly a = sheetAssembly(4, 4, 0.1, 0.1, s);
  CableElement cable;
  cable.node_a = 0;
  cable.node_b = 24;
  cable.rest_length_m = (a.unstressed.col(24) - a.unstressed.col(0)).norm();  // stays taut: the run starts stretched
  cable.area_m2 = 1.1e-6;
  cable.youngs_modulus_pa = 131e9;
  cable.density_kg_m3 = 1440;
  a.cables.push_back(cable);
  Tie tie;
  tie.node_a = 4;
  tie.node_b = 20;
  tie.rest_length_m = (a.unstressed.col(20) - a.unstressed.col(4)).norm();
  a.ties.push_back(tie);
  const Model plain = buildModel(s, sheetAssembly(4, 4, 0.1, 0.1, s));
  const Model model = buildModel(s, a);
  EXPECT_NEAR(model.node_mass.sum() - plain.node_mass.sum(), 1440 * 1.1e-6 * cable.rest_length_m, 1e-15);
  EXPECT_NEAR(model.cables.bar_axial_stiffness(0), 131e9 * 1.1e-6 / cable.rest_length_m, 1e-6);
  EXPECT_NEAR(model.ties.bar_axial_stiffness(0),
              std::min(model.membrane.node_edge_stiffness(4), model.membrane.node_edge_stiffness(20)), 1e-9);
  const StableStepEstimate est = estimateStableTimeStep(model);
  std::printf("with a cable and a tie: membrane %.3g s, bars %.3g s, limit %.3g s\n", est.membrane_s, est.bars_s, est.limit_s);
  EXPECT_TRUE(std::isfinite(est.bars_s));
  EXPECT_LT(est.limit_s, est.membrane_s);
  // the run with them stays bounded and balanced: cable pre-tensioned (rest 0.99 x diagonal, so
  // it stays taut), sheet bent out of plane, SVK (wrinkling off: no kinks in the force law)
  Assembly b = a;
  b.cables[0].rest_length_m *= 0.99;
  for (int i = 0; i < b.folded.cols(); ++i) b.folded(2, i) = 0.2 * b.unstressed(0, i) * b.unstressed(1, i);
  s.membrane.wrinkling = false;
  // a free, bent membrane sheds energy into mesh-scale modes (no bending stiffness), where the
  // trapezoidal work at omega dt ~ 1.3 is poor (3 % here at 0.9): a quarter of the limit, < 1 %
  s.integrator.safety_factor = 0.25;
  Simulator sim(std::make_shared<const Model>(buildModel(s, b)));
  State state;
  const double worst = worstBalanceOver(sim, state, 3000);
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  std::printf("cable + tie run: max balance error %.3g\n", worst);
  EXPECT_LT(worst, 1e-2);
}

TEST(Simulator, ClosingTieWorkIsBookedAsExternalWork) {
  // A tie stowed 25 % longer than its design length, drawn in over joints.closing_time_s (1500
  // steps), pulls two corners of a sheet together: the mechanism does work -(F_prev + F) / 2 dr at
  // each step. Booked, the energy it put in (28.6 J) is found as strain and motion and the balance
  // closes to 1e-3 at every step (measured 2e-5; the first-order split U(x, t) - U(x, t_prev) it
  // replaced was 37 % off in the first steps, 9 % at step 100, 0.9 % at the end); unbooked, the
  // whole work would be missing.
  Scenario s = smoothSheetScenario();
  Assembly a = sheetAssembly(4, 4, 0.1, 0.1, s);
  Tie tie;
  tie.node_a = 0;
  tie.node_b = 24;
  tie.rest_length_m = 0.8 * (a.unstressed.col(24) - a.unstressed.col(0)).norm();
  a.ties.push_back(tie);
  const double dt = 0.25 * estimateStableTimeStep(buildModel(s, a)).limit_s;
  s.joints.closing_time_s = 1500 * dt;
  Simulator sim(std::make_shared<const Model>(buildModel(s, a)));
  State state;
  const double worst = worstBalanceOver(sim, state, 3000);
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  const EnergyState& e = state.energy;
  std::printf("closing tie: external work %.4g J, kinetic %.4g J, strain %.4g J, dissipated %.4g J, max balance error %.3g\n",
              e.external_work, e.kinetic, e.strain, e.dissipated, worst);
  EXPECT_GT(e.external_work, 10.0);
  EXPECT_NEAR(e.kinetic + e.strain + e.dissipated, e.external_work, 1e-3 * e.external_work);
  EXPECT_LT(e.balance_relative_error, 1e-2);
  EXPECT_LT(worst, 1e-3);
}

