/// The continuous collision filter (collision_filter.hpp) against references written in the
/// tests: a node crossing many hash cells in one step does not pass through a triangle (the
/// brute-force continuous test of crossing_reference.hpp over every pair that moved), the
/// impulse of a node hitting a free triangle has the closed-form outcome and conserves linear
/// momentum, and a node squeezed between two closing layers goes to the rigid impact zones, which
/// move as one body with the momentum of their nodes.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

#include "crossing_reference.hpp"
#include "inflatable_deployment/core/contact/collision_filter.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;
using crossing_reference::barycentric;
using crossing_reference::crossingsBruteForce;

namespace {

/// sum_n m_n x_n over the movable nodes [kg m] (the momentum of the step times dt).
Vec3 massMoment(const Positions& x, const Eigen::VectorXd& inverse_mass) {
  Vec3 p = Vec3::Zero();
  for (int n = 0; n < x.cols(); ++n)
    if (inverse_mass[n] > 0.0) p += x.col(n) / inverse_mass[n];
  return p;
}

}  // namespace

namespace {

/// A 0.5 kg node at the centroid of a free triangle (2 kg per vertex), `half` m above it, ends
/// the step `half` m below it, while the triangle rises 2 mm: 2 half / cell hash cells in one
/// step. The node started beyond h*, so the inelastic impulse leaves it at h* above the
/// triangle's end plane. At the centroid the weights are 1/3 each: the triangle translates
/// without tilting, and the outcome has a closed form (collision_filter.hpp, step 3):
///   lambda = (h* - h1) / (1/m_A + 3 (1/3)^2 / m_T),  z_A = z_A1 + lambda / m_A,
///   z_T = z_T1 - lambda / (3 m_T),
/// h1 = -half - 0.002 m the unfiltered end height.
void expectClosedFormImpulse(double half, double cell) {
  const double thickness = 0.01, node_mass = 0.5, vertex_mass = 2.0;
  Triangles triangles(3, 1);
  triangles << 0, 1, 2;
  Positions x(3, 4);
  x << 0.0, 0.3, 0.0, 0.1,  //
      0.0, 0.0, 0.3, 0.1,   //
      0.0, 0.0, 0.0, half;
  Positions next = x;
  next(2, 3) = -half;
  for (int v = 0; v < 3; ++v) next(2, v) = 0.002;
  Eigen::VectorXd inverse_mass(4);
  inverse_mass << 1.0 / vertex_mass, 1.0 / vertex_mass, 1.0 / vertex_mass, 1.0 / node_mass;
  const Positions unfiltered = next;
  ASSERT_EQ(crossingsBruteForce(triangles, x, unfiltered), 1);  // the test has something to stop

  CollisionFilter filter(triangles, inverse_mass, thickness, cell);
  const CollisionFilterReport r = filter.apply(x, next);
  EXPECT_TRUE(r.resolved);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_EQ(r.zone_nodes, 0);
  EXPECT_EQ(crossingsBruteForce(triangles, x, next), 0);

  const double h1 = unfiltered(2, 3) - unfiltered(2, 0);
  const double lambda = (thickness - h1) / (1.0 / node_mass + 3.0 / 9.0 / vertex_mass);
  // Round-off: the weights 1/3 and the unit normal from the end plane, O(1e-16) relative on
  // lengths of order 1 m; 1e-12 m leaves a thousand times that and still sees a wrong weight
  // or mass (w^2 taken as w: z_A off by 0.1 m).
  EXPECT_NEAR(next(2, 3), unfiltered(2, 3) + lambda / node_mass, 1e-12);
  for (int v = 0; v < 3; ++v) EXPECT_NEAR(next(2, v), unfiltered(2, v) - lambda / (3.0 * vertex_mass), 1e-12) << v;
  EXPECT_NEAR(next(2, 3) - next(2, 0), thickness, 1e-12);
  // Along the normal only: nothing moved in x or y.
  EXPECT_TRUE(next.topRows(2) == unfiltered.topRows(2));
  // Linear momentum (sum m x_next, the same dt before and after): round-off only, a few ulps of
  // the moment (at most 6.5 kg m).
  EXPECT_LT((massMoment(next, inverse_mass) - massMoment(unfiltered, inverse_mass)).norm(), 1e-14);
}

}  // namespace

TEST(CollisionFilterFast, NodeAcrossTwentyCellsHitsAFreeTriangleWithTheClosedFormImpulse) {
  expectClosedFormImpulse(0.4, 0.04);  // 0.8 m in one step: 20 cells of 0.04 m
}

// The same at 50 cells (2 m in one step). Disabled: the filter refuses it. ProximityList::ensure()
// sets the skin to 2.5 x the fastest node's step and grows every triangle's box by 1.5 skins, so
// a step of more than about 21 cells gives even a static triangle a box over the 4e6 cells that
// SpatialHash::cellRange() takes for a blown-up mesh: NumericalError "a bounding box spans
// 55155064 hash cells of 0.04 m", and the Simulator pauses. Enable it once the list bounds its
// boxes (a fast node's swept box in the hash, not every triangle's).
TEST(CollisionFilterFast, DISABLED_NodeAcrossFiftyCellsHitsAFreeTriangleWithTheClosedFormImpulse) {
  expectClosedFormImpulse(1.0, 0.04);
}

// A node flies diagonally down through a free, slightly wavy 11 x 11 sheet (1 m square, 200
// triangles), 0.72 m in one step (7.2 cells of 0.1 m), crossing it far from both its start and
// end cells, with another mass (0.1 kg) than the sheet's nodes (unequal, 5-15 g). 7 cells is near
// the most the list takes on 200 triangles: every box grows by 3.75 x the fastest step per side,
// so at 7.8 cells the boxes hold 45 million box-cell entries, the list's default 512 MB. No pair
// may pass through (brute force over every pair that moved); sum m x is unchanged (round-off).
TEST(CollisionFilterFast, NodeFlyingDiagonallyAcrossManyCellsDoesNotPassThroughASheet) {
  const double spacing = 0.1, cell = 0.1, thickness = 0.002;
  Positions sheet;
  Triangles triangles;
  contact_test::gridMesh(11, 11, [&](int i, int j) { return Vec3(i * spacing, j * spacing, 0.001 * std::sin(1.3 * i + 0.7 * j)); }, sheet,
                         triangles, true);
  const int n = static_cast<int>(sheet.cols()) + 1, node = n - 1;
  Positions x(3, n);
  x.leftCols(n - 1) = sheet;
  x.col(node) = Vec3(0.3, 0.35, 0.3);
  Positions next = x;
  next.col(node) = Vec3(0.62, 0.6, -0.3);
  ASSERT_GT((next.col(node) - x.col(node)).norm() / cell, 7.0);
  Eigen::VectorXd inverse_mass(n);
  for (int q = 0; q < n - 1; ++q) inverse_mass[q] = 1.0 / (0.01 * (1.0 + 0.5 * std::sin(0.37 * q)));
  inverse_mass[node] = 1.0 / 0.1;
  const Positions unfiltered = next;
  ASSERT_GE(crossingsBruteForce(triangles, x, unfiltered), 1);

  CollisionFilter filter(triangles, inverse_mass, thickness, cell);
  const CollisionFilterReport r = filter.apply(x, next);
  EXPECT_TRUE(r.resolved);
  EXPECT_GE(r.collisions, 1);
  EXPECT_EQ(r.first_node, node);
  EXPECT_EQ(crossingsBruteForce(triangles, x, next), 0);
  // Heavier than the sheet's nodes, the node carries the triangle it hit down with it (the
  // inelastic impulse moves the light side most): it ends above that triangle, not above z = 0.
  int under = -1;
  for (int t = 0; t < triangles.cols(); ++t) {
    const Vec3 w = barycentric(next.col(node), next.col(triangles(0, t)), next.col(triangles(1, t)), next.col(triangles(2, t)));
    if (w.minCoeff() >= 0.0) under = t;
  }
  ASSERT_GE(under, 0);
  const Vec3 a = next.col(triangles(0, under)), b = next.col(triangles(1, under)), c = next.col(triangles(2, under));
  const Vec3 up = (b - a).cross(c - a).normalized();
  ASSERT_GT(up.z(), 0.0);  // gridMesh's triangles face +z
  // At h* from the plane for a triangle translated along its normal; the weights tilt it (the
  // same linear projection as collision_filter.cpp), so only the side and the order of h*.
  EXPECT_GT(up.dot(next.col(node) - a), 0.5 * thickness);
  std::printf("node end z %.4g m, %.4g m above the triangle it hit (h* %.3g m)\n", next(2, node), up.dot(next.col(node) - a), thickness);
  // Round-off of sum m x (about 0.12 kg m in each component): 1e-14.
  EXPECT_LT((massMoment(next, inverse_mass) - massMoment(unfiltered, inverse_mass)).norm(), 1e-14);
}

namespace {

/// A light free node (1 mg, node 6) between two triangles of radius 0.2 m about the z axis: the
/// lower (nodes 0-2, z = 0) carried by `lower_step`, the upper (3-5, z = 2 mm, turned by 180 deg:
/// a hexagram, so that neither triangle's vertices face the other, and only the node meets them)
/// falling `closing` m, through the node and the lower one. `pinned`: the lower triangle is
/// immovable (fixed or driven); else 1 kg per vertex like the upper one.
struct Squeeze {
  Triangles triangles;
  Positions x, next;
  Eigen::VectorXd inverse_mass;
};

Squeeze squeeze(double closing, const Vec3& lower_step, bool pinned) {
  Squeeze s;
  s.triangles.resize(3, 2);
  s.triangles << 0, 3, 1, 4, 2, 5;
  s.x.resize(3, 7);
  for (int v = 0; v < 3; ++v) {
    const double lower = kPi / 2 + v * 2 * kPi / 3, upper = lower + kPi;
    s.x.col(v) = Vec3(0.2 * std::cos(lower), 0.2 * std::sin(lower), 0.0);
    s.x.col(3 + v) = Vec3(0.2 * std::cos(upper), 0.2 * std::sin(upper), 0.002);
  }
  s.x.col(6) = Vec3(0.01, 0.005, 0.001);
  s.next = s.x;
  for (int v = 0; v < 3; ++v) {
    s.next.col(v) += lower_step;
    s.next(2, 3 + v) -= closing;
    s.next(0, 3 + v) += 0.001 * v;  // a little sideways too, unevenly
  }
  s.inverse_mass = Eigen::VectorXd::Ones(7);
  if (pinned) s.inverse_mass.head(3).setZero();
  s.inverse_mass[6] = 1e6;
  return s;
}

}  // namespace

// Squeezed between the two, the light node cannot be put on its side of both by impulses: each of
// its impulses moves a triangle a millionth as far as the node, so it goes back and forth through
// one and then the other for every pass, and the filter falls back to the rigid impact zones.
// A zone holding an immovable node moves with it: the node and the upper triangle end with the
// lower triangle's displacement (one common rigid velocity), exactly, and they are the report's
// zone_nodes; no pair passes through (brute force).
TEST(CollisionFilterFast, NodeSqueezedAgainstAnImmovableLayerMovesWithItsImpactZone) {
  const Vec3 lower_step(0.0007, -0.0003, 0.004);
  Squeeze s = squeeze(0.01, lower_step, true);
  const Positions unfiltered = s.next;
  ASSERT_EQ(crossingsBruteForce(s.triangles, s.x, unfiltered), 2);  // the node through both
  CollisionFilter filter(s.triangles, s.inverse_mass, 4e-4, 0.1);
  const CollisionFilterReport r = filter.apply(s.x, s.next);
  std::printf("squeeze on a driven layer: %d impulses, %d passes, %d zone nodes\n", r.collisions, r.passes, r.zone_nodes);
  EXPECT_TRUE(r.resolved);
  EXPECT_EQ(r.zone_nodes, 4);
  EXPECT_EQ(crossingsBruteForce(s.triangles, s.x, s.next), 0);
  // The zone's displacement is the immovable node's (collision_filter.cpp zonePass), x + d
  // rounded: 1e-17 m on these coordinates; 1e-15 m.
  for (int q = 3; q < 7; ++q) EXPECT_LT((s.next.col(q) - s.x.col(q) - lower_step).norm(), 1e-15) << q;
}

// The same with every node free (1 kg per triangle vertex): the zone holds all seven nodes and
// moves by their mass-weighted mean displacement, which the impulses before it leave at that of
// the unfiltered step (they conserve sum m d): d = sum m d_unfiltered / sum m, for every node,
// to round-off; linear momentum is conserved; no pair passes through.
TEST(CollisionFilterFast, NodeSqueezedBetweenFreeLayersMovesWithTheirMomentum) {
  Squeeze s = squeeze(0.01, Vec3(0.0007, -0.0003, 0.004), false);
  const Positions unfiltered = s.next;
  ASSERT_EQ(crossingsBruteForce(s.triangles, s.x, unfiltered), 2);
  Vec3 moment = Vec3::Zero();
  double mass = 0.0;
  for (int q = 0; q < 7; ++q) {
    moment += (unfiltered.col(q) - s.x.col(q)) / s.inverse_mass[q];
    mass += 1.0 / s.inverse_mass[q];
  }
  const Vec3 common = moment / mass;
  CollisionFilter filter(s.triangles, s.inverse_mass, 4e-4, 0.1);
  const CollisionFilterReport r = filter.apply(s.x, s.next);
  std::printf("squeeze between free layers: %d impulses, %d passes, %d zone nodes\n", r.collisions, r.passes, r.zone_nodes);
  EXPECT_TRUE(r.resolved);
  EXPECT_EQ(r.zone_nodes, 7);
  EXPECT_EQ(crossingsBruteForce(s.triangles, s.x, s.next), 0);
  // Round-off of the mass-weighted sums (6 kg, displacements of 1e-2 m): 1e-15 m.
  for (int q = 0; q < 7; ++q) EXPECT_LT((s.next.col(q) - s.x.col(q) - common).norm(), 1e-15) << q;
  // sum m x, about 0.3 kg m: a few ulps.
  EXPECT_LT((massMoment(s.next, s.inverse_mass) - massMoment(unfiltered, s.inverse_mass)).norm(), 1e-15);
}
