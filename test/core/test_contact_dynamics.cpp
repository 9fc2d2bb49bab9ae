/// Self-contact in motion (METHOD.md section 6): a square membrane dropped under gravity onto a
/// folded copy of itself, and two flattened layers pressed together. The membrane is a set of
/// edge springs and the integrator a small explicit central-difference loop (velocity form),
/// so that the test depends on the contact term alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/contact/proximity.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;
using contact_test::addMember;
using contact_test::emptyAssembly;
using contact_test::gridMesh;
using contact_test::makeModel;
using contact_test::Springs;

namespace {

/// Side (+1/-1) of every node against every non-incident triangle whose footprint holds the
/// node's projection, 0 if none; num_nodes x num_triangles.
std::vector<signed char> sidesOf(const Positions& x, const Triangles& triangles) {
  std::vector<signed char> side(static_cast<std::size_t>(x.cols() * triangles.cols()), 0);
  for (int n = 0; n < x.cols(); ++n)
    for (int t = 0; t < triangles.cols(); ++t) {
      if ((triangles.col(t).array() == n).any()) continue;
      NodeTriangleProximity p;
      if (!nodeTriangleProximity(x.col(n), x.col(triangles(0, t)), x.col(triangles(1, t)), x.col(triangles(2, t)), p))
        continue;
      if (p.insideFootprint()) side[static_cast<std::size_t>(n * triangles.cols() + t)] = p.signed_distance >= 0 ? 1 : -1;
    }
  return side;
}

/// One explicit step: v(t+dt/2) = v(t-dt/2) + dt (f/m - alpha v(t-dt/2)), x += dt v; fixed
/// nodes stay. Returns the contact energy at x(t).
struct Integrator {
  double dt = 1e-4;
  double mass = 1e-3;
  double alpha = 0.0;                    ///< mass-proportional damping [1/s]
  Vec3 gravity = Vec3::Zero();
  std::vector<char> fixed;
};

}  // namespace

TEST(ContactDynamics, MembraneDroppedOntoAFoldedCopyOfItselfSettlesWithoutCrossing) {
  const double spacing = 0.05, gap = 0.03, thickness = 0.01;
  Assembly a = emptyAssembly();
  Positions x;
  Triangles t;
  // A fixed floor, the folded copy (a 9 x 9 square folded in half) above it, the square above.
  gridMesh(14, 14, [&](int i, int j) { return Vec3(-0.17 + i * spacing, -0.16 + j * spacing, 0.0); }, x, t);
  const int floor_member = addMember(a, "floor", x, t);
  contact_test::zFoldedSheet(9, 9, spacing, gap, 2, x, t);
  x.row(2).array() += gap;
  addMember(a, "folded_copy", x, t);
  gridMesh(9, 9, [&](int i, int j) { return Vec3(-0.113 + i * spacing, 0.012 + j * spacing, 0.12); }, x, t, true);
  addMember(a, "dropped", x, t);
  const int num_nodes = a.numNodes();

  Model model = makeModel(a, 1e-3);
  model.scenario.contact.thickness_m = thickness;
  model.scenario.contact.stiffness_n_m = 100.0;
  ContactTerm contact(model);  // the start-up check passes
  const Springs springs(a.triangles, a.folded, 50.0);

  Integrator in;
  in.dt = 2e-4;
  in.alpha = 6.0;
  in.gravity = Vec3(0, 0, -9.81);
  in.fixed.assign(static_cast<std::size_t>(num_nodes), 0);
  for (int n = 0; n < a.members[static_cast<std::size_t>(floor_member)].num_nodes; ++n) in.fixed[static_cast<std::size_t>(n)] = 1;

  const std::vector<signed char> initial_side = sidesOf(a.folded, a.triangles);
  Positions pos = a.folded;
  Velocities vel = Velocities::Zero(3, num_nodes);
  Forces f(3, num_nodes);
  ContactDiagnostics d;
  double min_gap = 1e9, max_penetration = 0.0;
  int max_active = 0;
  const int steps = static_cast<int>(1.6 / in.dt);
  for (int step = 0; step < steps; ++step) {
    f.setZero();
    springs.addForces(pos, f);
    contact.evaluate(pos, f, d);
    for (int n = 0; n < num_nodes; ++n) {
      if (in.fixed[static_cast<std::size_t>(n)]) continue;
      vel.col(n) += in.dt * (f.col(n) / in.mass + in.gravity - in.alpha * vel.col(n));
      pos.col(n) += in.dt * vel.col(n);
    }
    if (d.candidate_pairs > 0) min_gap = std::min(min_gap, d.min_gap_m);
    max_penetration = std::max(max_penetration, d.max_penetration_m);
    max_active = std::max(max_active, d.active_contacts);
    ASSERT_EQ(d.crossings, 0) << "node " << d.first_crossing_node << " crossed at step " << step;
  }
  EXPECT_EQ(d.total_crossings, 0);
  EXPECT_GT(max_active, 100);
  EXPECT_GT(min_gap, 0.0);
  EXPECT_LT(max_penetration, 0.8 * thickness);

  // Settled: slow, and resting on the stack (floor, two folded layers, the square: each about h* apart).
  // (The flaps hanging over the stack's edges still swing a little.)
  const int centre = a.members[2].first_node + 4 * 9 + 4;
  const int fold_top = a.members[1].first_node + 4 * 9 + 6, fold_bottom = a.members[1].first_node + 4 * 9 + 2;
  EXPECT_LT(vel.colwise().norm().mean(), 0.01);
  // (Frictionless: it may still slide in-plane. Measured 7.2 mm/s vertical at 1.6 s with the
  // footprint ramp, whose lateral forces keep the overhanging flaps moving; under 5 before.)
  EXPECT_LT(std::abs(vel(2, centre)), 0.01);
  // Measured: floor 0, folded layers 0.0099 and 0.0198, square 0.0298 [m].
  EXPECT_NEAR(pos(2, fold_bottom), thickness, 0.1 * thickness);
  EXPECT_NEAR(pos(2, fold_top) - pos(2, fold_bottom), thickness, 0.1 * thickness);
  EXPECT_NEAR(pos(2, centre) - pos(2, fold_top), thickness, 0.1 * thickness);

  // No node is on the other side of a triangle whose footprint holds it now and held it then.
  const std::vector<signed char> final_side = sidesOf(pos, a.triangles);
  int changed = 0, compared = 0;
  for (std::size_t k = 0; k < final_side.size(); ++k) {
    if (initial_side[k] == 0 || final_side[k] == 0) continue;
    const int n = static_cast<int>(k / static_cast<std::size_t>(a.numTriangles()));
    const int tri = static_cast<int>(k % static_cast<std::size_t>(a.numTriangles()));
    NodeTriangleProximity p;
    nodeTriangleProximity(pos.col(n), pos.col(a.triangles(0, tri)), pos.col(a.triangles(1, tri)), pos.col(a.triangles(2, tri)), p);
    if (std::abs(p.signed_distance) > 4.0 * thickness) continue;
    ++compared;
    if (initial_side[k] != final_side[k]) ++changed;
  }
  EXPECT_GT(compared, 100);
  EXPECT_EQ(changed, 0);
}

TEST(ContactDynamics, TwoFlattenedLayersPressedTogetherStayApart) {
  // Two aligned layers (a flattened tube's walls), the upper pushed down and the lower up by F
  // per node. Each node's own contact plus the reaction of its partner's: 2 k (h* - gap) = F.
  const double spacing = 0.05, thickness = 0.01, stiffness = 100.0, load = stiffness * thickness;
  const int n = 10;
  Assembly a = emptyAssembly();
  Positions x;
  Triangles t;
  gridMesh(n, n, [&](int i, int j) { return Vec3(i * spacing, j * spacing, 0.0); }, x, t);
  addMember(a, "lower_wall", x, t);
  gridMesh(n, n, [&](int i, int j) { return Vec3(i * spacing, j * spacing, 2.0 * thickness); }, x, t, true);
  addMember(a, "upper_wall", x, t);
  Model model = makeModel(a, 1e-3);
  model.scenario.contact.thickness_m = thickness;
  model.scenario.contact.stiffness_n_m = stiffness;
  ContactTerm contact(model);
  const Springs springs(a.triangles, a.folded, 50.0);

  const double dt = 2e-4, mass = 1e-3, alpha = 20.0;
  Positions pos = a.folded;
  Velocities vel = Velocities::Zero(3, a.numNodes());
  Forces f(3, a.numNodes());
  ContactDiagnostics d;
  double min_gap = 1e9;
  for (int step = 0; step < 4000; ++step) {
    f.setZero();
    springs.addForces(pos, f);
    contact.evaluate(pos, f, d);
    // The load ramps up over the first 0.4 s (a pressure rising), then holds.
    const double ramp = std::min(1.0, step * dt / 0.4);
    f.block(2, 0, 1, n * n).array() += ramp * load;
    f.block(2, n * n, 1, n * n).array() -= ramp * load;
    vel += dt * (f / mass - alpha * vel);
    pos += dt * vel;
    if (d.candidate_pairs > 0) min_gap = std::min(min_gap, d.min_gap_m);
    ASSERT_EQ(d.crossings, 0) << "step " << step;
  }
  EXPECT_EQ(d.total_crossings, 0);
  EXPECT_GT(min_gap, 0.4 * thickness);
  EXPECT_EQ(d.active_contacts, 2 * n * n);
  const double expected_gap = thickness - load / (2.0 * stiffness);
  double worst = 0.0;
  for (int k = 0; k < n * n; ++k) worst = std::max(worst, std::abs(pos(2, n * n + k) - pos(2, k) - expected_gap));
  EXPECT_LT(worst, 0.01 * expected_gap);
  // Zero net load: the total momentum stays zero.
  EXPECT_LT((mass * vel.rowwise().sum()).norm(), 1e-12);
}
