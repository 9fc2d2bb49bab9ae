// Eq 1 (flattened section) and Eqs 2-6 (zigzag polygon) to round-off at several parameter sets.
#include <gtest/gtest.h>

#include <cmath>

#include "inflatable_deployment/core/geometry/fold_primitives.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::geometry;

TEST(GeometryPrimitives, Eq1ContinuousCircumference) {
  for (double r1 : {0.012, 0.06, 0.125}) {
    for (double ratio : {1.0, 1.5, 4.0, 25.0}) {
      const FlattenedSection s{r1, ratio * r1};
      // 2 R2 theta1 = 2 pi R1 and theta1 = pi R1 / R2.
      EXPECT_NEAR(2.0 * s.arc_radius_m * s.centralAngle(), 2.0 * kPi * r1, 1e-15);
      // Fine polyline perimeter -> 2 pi R1; every point on one of the two arcs of radius R2.
      const int n = 20000;
      double perimeter = 0.0;
      const double cy = s.arc_radius_m * std::cos(0.5 * s.centralAngle());
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d p = s.point(2.0 * kPi * i / n), q = s.point(2.0 * kPi * (i + 1) / n);
        perimeter += (q - p).norm();
        const Eigen::Vector2d centre(0.0, p.y() >= 0.0 ? -cy : cy);
        EXPECT_NEAR((p - centre).norm(), s.arc_radius_m, 1e-12 * s.arc_radius_m + 1e-15);
      }
      EXPECT_NEAR(perimeter, 2.0 * kPi * r1, 1e-7 * r1);
      // Folded edges at (+-R2 sin(theta1/2), 0), half-thickness R2 (1 - cos(theta1/2)).
      EXPECT_NEAR(s.point(0.0).x(), s.halfWidth(), 1e-15);
      EXPECT_NEAR(s.point(kPi).x(), -s.halfWidth(), 1e-15);
      EXPECT_NEAR(s.point(0.5 * kPi).y(), s.halfThickness(), 1e-15);
    }
  }
  // R2 = R1 is the round section.
  const FlattenedSection round{0.05, 0.05};
  EXPECT_NEAR((round.point(1.0) - Eigen::Vector2d(0.05 * std::cos(1.0), 0.05 * std::sin(1.0))).norm(), 0.0, 1e-15);
}

TEST(GeometryPrimitives, Eq1DiscreteRingKeepsChords) {
  for (int n : {6, 12, 24, 48}) {
    for (double ratio : {1.0, 2.0, 4.0, 100.0}) {
      const double r1 = 0.06;
      const Eigen::Matrix2Xd ring = flattenedRing(r1, n, 1.0 / (ratio * r1));
      const double chord = 2.0 * r1 * std::sin(kPi / n);
      for (int j = 0; j < n; ++j) EXPECT_NEAR((ring.col((j + 1) % n) - ring.col(j)).norm(), chord, 1e-14);
      // Symmetric about the width axis, folded edges at nodes 0 and n/2.
      EXPECT_NEAR(ring(1, 0), 0.0, 1e-15);
      EXPECT_NEAR(ring(1, n / 2), 0.0, 1e-15);
      for (int j = 1; j < n / 2; ++j) {
        EXPECT_GT(ring(1, j), 0.0);
        EXPECT_NEAR(ring(1, n - j), -ring(1, j), 1e-15);
      }
    }
  }
  // Round at curvature 1/R1; converges to Eq 1's half-width as n grows.
  const Eigen::Matrix2Xd round = flattenedRing(1.0, 12, 1.0);
  for (int j = 0; j < 12; ++j) EXPECT_NEAR(round.col(j).norm(), 1.0, 1e-14);
  const FlattenedSection s{1.0, 4.0};
  EXPECT_NEAR(flattenedRing(1.0, 2000, 0.25)(0, 0), s.halfWidth(), 1e-5);
  // Crease curvature reaches the requested half-thickness.
  const double kappa = curvatureForHalfThickness(0.06, 6, 0.006);
  EXPECT_NEAR(flattenedRingHalfThickness(0.06, 6, kappa), 0.006, 1e-12);
}

TEST(GeometryPrimitives, Eqs2to6ZigzagPolygon) {
  struct Case { double big_r; int n; double r; };
  for (const Case c : {Case{3.625, 24, 1.8}, Case{1.0, 8, 0.5}, Case{2.0, 12, 1.999}, Case{5.0, 36, 0.3}}) {
    const ZigzagPolygon p{c.big_r, c.n, c.r, true};
    const double l = 2.0 * kPi * c.big_r / c.n;                  // Eq 2
    const double theta = std::acos(c.r / c.big_r);
    EXPECT_NEAR(p.sideLength(), l, 1e-15);
    EXPECT_NEAR(p.foldAngle(), theta, 1e-15);
    EXPECT_NEAR(p.projectedSideLength(), l * std::cos(theta), 1e-14);  // Eq 3
    EXPECT_NEAR(p.circumradius(), c.big_r * std::cos(theta), 1e-14);   // Eq 4
    EXPECT_NEAR(p.circumradius(), c.r, 1e-14);
    EXPECT_NEAR(p.height(), l * std::sin(theta), 1e-14);               // Eq 5
    const auto v = p.vertices();                                       // Eq 6
    ASSERT_EQ(static_cast<int>(v.size()), c.n);
    for (int i = 0; i < c.n; ++i) {
      const double phi = 2.0 * kPi * i / c.n;
      EXPECT_NEAR(v[i].x(), c.r * std::cos(phi), 1e-14);
      EXPECT_NEAR(v[i].y(), c.r * std::sin(phi), 1e-14);
      EXPECT_NEAR(v[i].z(), (i % 2 == 0 ? -0.5 : 0.5) * p.height(), 1e-14);  // alternating signs
      // Equilateral: all sides equal; Eq 6's vertices on the circle make the projected side the
      // chord 2 r sin(pi/n), which matches Eq 3's L cos(theta) = 2 pi r / n to (pi/n)^2/6.
      const Vec3 d = v[(i + 1) % c.n] - v[i];
      const double chord = 2.0 * c.r * std::sin(kPi / c.n);
      EXPECT_NEAR(d.norm(), std::hypot(chord, p.height()), 1e-13);
      EXPECT_NEAR(std::hypot(d.x(), d.y()) / p.projectedSideLength(), 1.0, std::pow(kPi / c.n, 2) / 6.0 + 1e-12);
      EXPECT_NEAR(std::abs(d.z()), p.height(), 1e-14);
    }
  }
}
