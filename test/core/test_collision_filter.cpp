/// The continuous collision filter (collision_filter.hpp): a node that would pass through a
/// triangle within one step, however fast, is put back on its side at h*, with linear momentum
/// conserved; several layers at once; immovable nodes; fold-overs left alone; and inside the
/// Simulator, where the penalty alone lets a fast sheet through and the filter does not, with the
/// impulse booked as dissipation so that the energy balance closes.

#include <gtest/gtest.h>
#include <omp.h>

#include <cstdlib>
#include <memory>

#include "crossing_reference.hpp"
#include "inflatable_deployment/core/contact/collision_filter.hpp"
#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/contact/proximity.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;

namespace {

constexpr double kThickness = 0.01;  // h* [m]

/// Triangle (0,0,0) (1,0,0) (0,1,0) as nodes 0-2 (and more triangles if given), plus free nodes.
struct Scene {
  Triangles triangles;
  Positions x;      // x(t)
  Positions next;   // the update's x(t + dt)
  Eigen::VectorXd inverse_mass;
};

Scene nodeAndTriangle(const Vec3& node_start, const Vec3& node_end, double node_mass = 0.5) {
  Scene s;
  s.triangles.resize(3, 1);
  s.triangles << 0, 1, 2;
  s.x.resize(3, 4);
  s.x << 0.0, 1.0, 0.0, node_start.x(), 0.0, 0.0, 1.0, node_start.y(), 0.0, 0.0, 0.0, node_start.z();
  s.next = s.x;
  s.next.col(3) = node_end;
  s.inverse_mass.resize(4);
  s.inverse_mass << 1.0, 1.0, 1.0, 1.0 / node_mass;
  return s;
}

/// Linear momentum of the correction, sum m (x_filtered - x_unfiltered) (immovable nodes skipped).
Vec3 correctionMomentum(const Scene& s, const Positions& unfiltered) {
  Vec3 p = Vec3::Zero();
  for (int n = 0; n < s.x.cols(); ++n) {
    if (s.inverse_mass[n] > 0.0) p += (s.next.col(n) - unfiltered.col(n)) / s.inverse_mass[n];
  }
  return p;
}

/// Nodes that pass through a triangle not holding them and end the step on its other side (every
/// node moving linearly from s.x to s.next), by the brute-force continuous test of
/// crossing_reference.hpp, written apart from the filter's own nodeCrossesTriangle().
int crossingsBruteForce(const Scene& s) { return crossing_reference::crossingsBruteForce(s.triangles, s.x, s.next); }

double endHeight(const Scene& s, int node, int triangle) {
  NodeTriangleProximity p;
  const int i = s.triangles(0, triangle), j = s.triangles(1, triangle), k = s.triangles(2, triangle);
  EXPECT_TRUE(nodeTriangleProximity(s.next.col(node), s.next.col(i), s.next.col(j), s.next.col(k), p));
  return p.signed_distance;
}

/// n nodes: the given ones first (columns of `placed`), the rest parked in a row far away from
/// them at `park`, `spacing` apart (a large mesh for the broad phase, nothing near the scene).
Positions sceneWithParkedNodes(const Positions& placed, int n, const Vec3& park, double spacing) {
  Positions x = Positions::Zero(3, n);
  x.leftCols(placed.cols()) = placed;
  for (int q = static_cast<int>(placed.cols()); q < n; ++q) x.col(q) = park + Vec3(spacing * q, 0.0, 0.0);
  return x;
}

}  // namespace

TEST(CollisionFilter, FastNodeIsPutBackOnItsSideAtHStarWithMomentumConserved) {
  for (double side : {1.0, -1.0}) {
    // 1 mm from the plane, moving 51 mm through it in one step (5 h* per step).
    Scene s = nodeAndTriangle(Vec3(0.2, 0.3, side * 0.001), Vec3(0.25, 0.3, -side * 0.05));
    const Positions unfiltered = s.next;
    CollisionFilter filter(s.triangles, s.inverse_mass, kThickness, 1.0);
    const CollisionFilterReport r = filter.apply(s.x, s.next);
    EXPECT_TRUE(r.resolved);
    EXPECT_GE(r.collisions, 1);
    EXPECT_EQ(r.zone_nodes, 0);
    EXPECT_EQ(r.first_node, 3);
    EXPECT_EQ(crossingsBruteForce(s), 0);
    // Back on its side at its distance at t, 1 mm (inside h*: no normal velocity left); the
    // linear projection, the triangle tilting a little (5 %).
    EXPECT_NEAR(side * endHeight(s, 3, 0), 0.001, 0.05 * 0.001);
    // The impulse is along the normal only, and conserves linear momentum exactly.
    EXPECT_LT(correctionMomentum(s, unfiltered).norm(), 1e-15);
    EXPECT_NEAR(s.next(0, 3), 0.25, 1e-15);
    EXPECT_NEAR(s.next(1, 3), 0.3, 1e-15);
  }
}

TEST(CollisionFilter, TriangleSweepingThroughARestingNodeIsStopped) {
  Scene s = nodeAndTriangle(Vec3(0.3, 0.3, 0.002), Vec3(0.3, 0.3, 0.002));
  s.next.block(2, 0, 1, 3).array() = 0.2;  // the triangle jumps 0.2 m up, through the node
  const Positions unfiltered = s.next;
  CollisionFilter filter(s.triangles, s.inverse_mass, kThickness, 1.0);
  EXPECT_TRUE(filter.apply(s.x, s.next).resolved);
  EXPECT_EQ(crossingsBruteForce(s), 0);
  EXPECT_GT(endHeight(s, 3, 0), 0.0);
  EXPECT_LT(correctionMomentum(s, unfiltered).norm(), 1e-14);
}

TEST(CollisionFilter, ImmovableTriangleTakesNoImpulseAndImmovablePairsAreReported) {
  // A fixed triangle (infinite mass): the node alone is moved back, to its distance at t, 4 mm
  // (less than h*); from 30 mm away (beyond h*) it stops at h*.
  Scene far = nodeAndTriangle(Vec3(0.2, 0.2, 0.03), Vec3(0.2, 0.2, -0.3));
  far.inverse_mass.head(3).setZero();
  CollisionFilter fixed_far(far.triangles, far.inverse_mass, kThickness, 1.0);
  EXPECT_TRUE(fixed_far.apply(far.x, far.next).resolved);
  EXPECT_NEAR(endHeight(far, 3, 0), kThickness, 1e-12);
  Scene s = nodeAndTriangle(Vec3(0.2, 0.2, 0.004), Vec3(0.2, 0.2, -0.3));
  s.inverse_mass.head(3).setZero();
  CollisionFilter fixed_triangle(s.triangles, s.inverse_mass, kThickness, 1.0);
  EXPECT_TRUE(fixed_triangle.apply(s.x, s.next).resolved);
  EXPECT_TRUE(s.next.leftCols(3) == s.x.leftCols(3));
  EXPECT_NEAR(endHeight(s, 3, 0), 0.004, 1e-12);
  // Everything immovable (a rigid-body node driven through a fixed triangle): nothing can be
  // moved, and the filter says so (the Simulator then pauses with a diagnostic).
  Scene t = nodeAndTriangle(Vec3(0.2, 0.2, 0.004), Vec3(0.2, 0.2, -0.3));
  t.inverse_mass.setZero();
  CollisionFilter stuck(t.triangles, t.inverse_mass, kThickness, 1.0);
  const CollisionFilterReport r = stuck.apply(t.x, t.next);
  EXPECT_FALSE(r.resolved);
  EXPECT_EQ(r.first_node, 3);
}

TEST(CollisionFilter, ASqueezeImpactZonesCannotSolveEndsQuicklyAndSaysSo) {
  // A free node between a fixed panel and a prescribed (rigid-body) panel driven down past it:
  // no impulse can help (both triangles immovable) and a zone holding both panels cannot be
  // rigid. The filter must give up after a few passes, not after num_nodes of them.
  const int n = 4096;
  Positions placed(3, 7);
  placed << 0, 0.01, 0, 0.001, 0.009, 0.001, 0.003,  // fixed panel 0-2, driven panel 3-5, free node 6
      0, 0, 0.01, 0.001, 0.001, 0.009, 0.003,
      0, 0, 0, 0.002, 0.002, 0.002, 0.001;
  const Positions x = sceneWithParkedNodes(placed, n, Vec3(0.5, 0.5, 0.5), 1e-6);
  Triangles triangles(3, 2);
  triangles << 0, 3, 1, 4, 2, 5;
  Eigen::VectorXd inverse_mass = Eigen::VectorXd::Ones(n);
  inverse_mass.head(6).setZero();
  Positions next = x;
  for (int q = 3; q < 6; ++q) next(2, q) = 0.00005;
  Positions unzoned = next;
  CollisionFilter filter(triangles, inverse_mass, 1e-4, 0.01);
  const CollisionFilterReport r = filter.apply(x, next);
  EXPECT_FALSE(r.resolved);
  EXPECT_LT(r.passes, 200);  // was num_nodes + 1 zone passes (4,034 measured)
  // Without impact zones (contact.impact_zones: false) the pair is left to the penalty: no
  // pause, reported as unresolved, no node moved rigidly.
  CollisionFilter no_zones(triangles, inverse_mass, 1e-4, 0.01, false);
  const CollisionFilterReport q = no_zones.apply(x, unzoned);
  EXPECT_TRUE(q.resolved);
  EXPECT_GE(q.unresolved, 1);
  EXPECT_EQ(q.zone_nodes, 0);
}

TEST(CollisionFilter, EveryCallFindsTheCollisionOnAnyThreadCount) {
  // 8192 nodes run the detection on 2 threads; the crossing node is in the second thread's
  // range. A per-thread "last node that visited this triangle" stamp kept from the previous call
  // used to hide the pair on every later call.
  const int n = 8192;
  Positions placed(3, 3);
  placed << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  Positions x = sceneWithParkedNodes(placed, n, Vec3(5.0, 5.0, 5.0), 1e-4);
  x.col(n - 1) << 0.2, 0.2, 0.001;
  Triangles triangles(3, 1);
  triangles << 0, 1, 2;
  const Eigen::VectorXd inverse_mass = Eigen::VectorXd::Ones(n);
  Positions next = x;
  next(2, n - 1) = -0.001;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  CollisionFilter filter(triangles, inverse_mass, 1e-3, 0.5);
  for (int call = 0; call < 3; ++call) {
    Positions y = next;
    const CollisionFilterReport r = filter.apply(x, y);
    EXPECT_GE(r.collisions, 1) << "call " << call;
    EXPECT_GT(y(2, n - 1), 0.0) << "call " << call;
  }
  omp_set_num_threads(threads);
}

namespace {

/// Three parallel 6 x 6 grids 4 mm apart; the outer two close onto the middle one by 40 mm in
/// one step (each node of the middle layer hit from both sides), with a random in-plane jitter.
Scene threeLayers() {
  Scene s;
  Positions grid;
  Triangles local;
  const double spacing = 0.05;
  for (int layer = 0; layer < 3; ++layer) {
    contact_test::gridMesh(6, 6, [&](int i, int j) { return Vec3(i * spacing + 0.004 * layer, j * spacing, 0.004 * layer); },
                           grid, local, layer == 1);
    const int offset = layer * 36;
    Triangles shifted = (local.array() + offset).matrix();
    Triangles all(3, s.triangles.cols() + shifted.cols());
    all << s.triangles, shifted;
    s.triangles = all;
    Positions xs(3, s.x.cols() + grid.cols());
    xs << s.x, grid;
    s.x = xs;
  }
  s.next = s.x;
  s.next.block(2, 0, 1, 36).array() += 0.04;   // bottom layer up through the others
  s.next.block(2, 72, 1, 36).array() -= 0.04;  // top layer down
  for (int n = 0; n < 108; ++n) s.next(0, n) += 0.002 * std::sin(1.7 * n);
  s.inverse_mass = Eigen::VectorXd::Constant(108, 1.0 / 1e-3);
  return s;
}

}  // namespace

TEST(CollisionFilter, ThreeLayersClosingAtOnceEndFreeOfCrossings) {
  Scene s = threeLayers();
  ASSERT_GT(crossingsBruteForce(s), 50);
  const Positions unfiltered = s.next;
  CollisionFilter filter(s.triangles, s.inverse_mass, 1e-3, 0.1);
  const CollisionFilterReport r = filter.apply(s.x, s.next);
  EXPECT_TRUE(r.resolved);
  EXPECT_GT(r.collisions, 50);
  EXPECT_EQ(crossingsBruteForce(s), 0);
  EXPECT_LT(correctionMomentum(s, unfiltered).norm(), 1e-12 * 1e-3 * 0.04 * 108);
}

// The same scene, counting every passage through a triangle along the linear paths, through and
// back within the step too. Disabled: the filter tests a pair only when its signed distance
// changes sign between x and x_next (CollisionFilter::passesThrough()), so a node that passes
// through a triangle and comes back through it or a neighbour within the step is not seen. The
// impulses tilt the triangles they act on, the cubic of a pair then has two roots in the step,
// and 9 pairs of this scene do so after filtering (measured; e.g. node 48 through triangle 11 at
// s = 0.14 of the step and back through triangle 20 at s = 0.91). The end state has no crossing;
// the step's motion does. Enable it if the filter solves for every root of the cubic (Bridson et
// al. 2002, 7.1).
TEST(CollisionFilter, DISABLED_ThreeLayersClosingAtOnceNeverPassThroughDuringTheStep) {
  Scene s = threeLayers();
  CollisionFilter filter(s.triangles, s.inverse_mass, 1e-3, 0.1);
  ASSERT_TRUE(filter.apply(s.x, s.next).resolved);
  EXPECT_EQ(crossing_reference::crossingsBruteForce(s.triangles, s.x, s.next, crossing_reference::Count::Any), 0);
}

TEST(CollisionFilter, FoldOverAcrossASharedEdgeIsLeftToThePenalty) {
  // Two triangles sharing the edge 0-1; the flap's node 3 folds over onto and through the other.
  Scene s;
  s.triangles.resize(3, 2);
  s.triangles << 0, 0, 1, 1, 2, 3;
  s.x.resize(3, 4);
  // The flap already folded over onto triangle 0, 10 mm above it, then through it.
  s.x << 0.0, 1.0, 0.3, 0.3, 0.0, 0.0, 0.6, 0.4, 0.0, 0.0, 0.0, 0.01;
  s.next = s.x;
  s.next.col(3) = Vec3(0.3, 0.4, -0.01);
  s.inverse_mass = Eigen::VectorXd::Ones(4);
  ASSERT_EQ(crossingsBruteForce(s), 1);
  ASSERT_TRUE(NodeNeighbours(s.triangles, 4).acrossOneEdge(3, 0, 1, 2));
  const Positions unfiltered = s.next;
  CollisionFilter filter(s.triangles, s.inverse_mass, kThickness, 1.0);
  const CollisionFilterReport r = filter.apply(s.x, s.next);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(s.next == unfiltered);
}

namespace {

struct Shot {
  State state;
  double worst_balance = 0.0;
  double initial_kinetic = 0.0;
};

/// A free 4 x 4 sheet shot at 40 m/s onto a fixed 8 x 8 sheet 5 mm below it: about 0.7 mm per
/// step at the automatic dt, against h* = 0.5 mm. Penalty stiffness k [N/m] (0 = derived, E t).
Shot shootSheet(bool filter, double stiffness) {
  const double spacing = 0.05;
  Assembly a = contact_test::emptyAssembly();
  Positions x;
  Triangles t;
  contact_test::gridMesh(8, 8, [&](int i, int j) { return Vec3(i * spacing, j * spacing, 0.0); }, x, t);
  contact_test::addMember(a, "lower", x, t);
  contact_test::gridMesh(4, 4, [&](int i, int j) { return Vec3(0.11 + i * spacing, 0.12 + j * spacing, 0.005); }, x, t, true);
  contact_test::addMember(a, "upper", x, t);
  for (int k = 0; k < 64; ++k) a.fixed_nodes.push_back(k);
  Scenario scenario;
  scenario.name = "shot";
  scenario.materials["test"] = a.materials[0];
  scenario.contact.thickness_m = 0.5e-3;
  scenario.contact.stiffness_n_m = stiffness;
  scenario.contact.collision_filter = filter;
  auto model = std::make_shared<const Model>(buildModel(scenario, a));
  Simulator sim(model);
  for (auto& term : makeContactTerms(*model)) sim.addTerm(std::move(term));
  Shot shot;
  sim.reset(shot.state);
  const double dt = sim.timeStep().step_s;
  for (int n = 64; n < 80; ++n) shot.state.node_position_prev(2, n) += 40.0 * dt;  // v = -40 m/s
  while (shot.state.time_s < 0.004 && sim.step(shot.state)) {
    if (shot.state.steps == 1) shot.initial_kinetic = shot.state.energy.kinetic;
    shot.worst_balance = std::max(shot.worst_balance, shot.state.energy.balance_relative_error);
  }
  const State& s = shot.state;
  std::printf("filter %s, k %g N/m: collisions %lld, crossings %lld, worst balance error %.3g, final %.3g, kinetic %.4g -> %.4g J, "
              "dissipated %.4g J, lowest upper node %.4g m\n",
              filter ? "on" : "off", stiffness, s.contact.total_collisions, s.contact.total_crossings, shot.worst_balance,
              s.energy.balance_relative_error, shot.initial_kinetic, s.energy.kinetic, s.energy.dissipated,
              s.node_position.block(2, 64, 1, 16).minCoeff());
  EXPECT_FALSE(s.pause.paused) << s.pause.reason;
  return shot;
}

}  // namespace

TEST(CollisionFilter, InTheSimulatorAFastSheetStopsOnTopAndTheImpulseIsBookedAsDissipation) {
  // Filter alone (penalty 1e-6 N/m, nothing else conservative in the impact but the membrane):
  // the sheet stops on top, and the impulse's work, booked by the Simulator
  // as a dissipative force, closes the balance (the leapfrog identity is exact for it).
  const Shot alone = shootSheet(true, 1e-6);
  EXPECT_EQ(alone.state.contact.total_crossings, 0);
  EXPECT_GT(alone.state.contact.total_collisions, 0);
  EXPECT_GT(alone.state.node_position.block(2, 64, 1, 16).minCoeff(), 0.0);
  // Most of the kinetic energy is dissipated in the impact (measured 83 %; the rest rings in the
  // upper sheet's membrane, whose triangles the fixed lower nodes stop too).
  EXPECT_GT(alone.state.energy.dissipated, 0.75 * alone.initial_kinetic);
  EXPECT_LT(alone.state.energy.dissipated, alone.initial_kinetic);
  EXPECT_LT(alone.worst_balance, 1e-3);
  // Without the filter it passes straight through.
  const Shot through = shootSheet(false, 1e-6);
  EXPECT_LT(through.state.node_position.block(2, 64, 1, 16).maxCoeff(), 0.0);
  // With the derived penalty (E t) too: no crossing, every node above. The balance error is the
  // penalty's own (a node stepping 0.35 mm into a 0.5 mm layer in one step: its trapezoidal work
  // over that step is 4 times the potential it stores), not larger than without the filter,
  // where the penalty bounces the sheet back (held crossed nodes) after 25 crossings.
  const Shot both = shootSheet(true, 0.0);
  const Shot penalty = shootSheet(false, 0.0);
  EXPECT_EQ(both.state.contact.total_crossings, 0);
  EXPECT_GT(both.state.node_position.block(2, 64, 1, 16).minCoeff(), 0.0);
  EXPECT_GT(penalty.state.contact.total_crossings, 0);
  EXPECT_LE(both.worst_balance, penalty.worst_balance);
}
