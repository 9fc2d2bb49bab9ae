#pragma once
/// @file fold_primitives.hpp
/// The closed-form pieces of the fold patterns (METHOD.md 1.1, 1.2): the flattened section of
/// Eq 1 and the zigzag polygon of Eqs 2-6. Pure functions, SI units.

#include <vector>

#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

/// Eq 1, continuous form: a section of radius R1 flattened into two circular arcs of radius
/// R2 >= R1, each of central angle theta1 = pi R1 / R2, so 2 R2 theta1 = 2 pi R1.
/// Section coordinates (x: width, along the fold axis; t: thickness). The arcs meet at the two
/// folded edges (+-R2 sin(theta1/2), 0); the upper arc (t >= 0) carries section angles [0, pi].
struct FlattenedSection {
  double section_radius_m = 0.0;   ///< R1 [m]
  double arc_radius_m = 0.0;       ///< R2 [m]
  double centralAngle() const;     ///< theta1 = pi R1 / R2 [rad]
  double halfWidth() const;        ///< R2 sin(theta1/2) [m]
  double halfThickness() const;    ///< R2 (1 - cos(theta1/2)) [m]
  /// Point of the flattened section for unstressed section angle phi (arc length R1 phi from the
  /// folded edge at +x). Returns (x, t) [m].
  Eigen::Vector2d point(double phi) const;
};

/// Eq 1 on the mesh: `num_nodes` (even) section nodes of a ring of radius R1 placed on two arcs of
/// radius 1/curvature so that every chord keeps its unstressed length 2 R1 sin(pi/num_nodes)
/// (the discrete perimeter is preserved exactly; the arc angle tends to pi R1 / R2 as num_nodes
/// grows). curvature = 1/R1 gives the round section. Node j corresponds to unstressed angle
/// 2 pi j / num_nodes; nodes 0 and num_nodes/2 are the folded edges. Returns 2 x num_nodes (x, t).
Eigen::Matrix2Xd flattenedRing(double section_radius_m, int num_nodes, double curvature_1_m);

/// Half-thickness (max |t|) of flattenedRing at that curvature [m].
double flattenedRingHalfThickness(double section_radius_m, int num_nodes, double curvature_1_m);

/// Curvature at which flattenedRing has half-thickness `half_thickness_m` (bisection; a crease
/// pressed flat down to a small layer gap). Clamped to (0, 1/R1].
double curvatureForHalfThickness(double section_radius_m, int num_nodes, double half_thickness_m);

/// Eqs 2-6: the folded axis of a torus. An equilateral zigzag polygon with n sides of length
/// L = 2 pi R / n (Eq 2), each tilted by theta = acos(r / R) out of the XY plane (theta from
/// the folded circumradius r), L_xy = L cos(theta) (Eq 3), r = R cos(theta) (Eq 4),
/// L_xz = L sin(theta) (Eq 5), vertices (r cos phi_i, r sin phi_i, +-L_xz/2) alternating,
/// phi_i = 2 pi i / n (Eq 6). Vertex 0 is low (z = -L_xz/2) when first_low is true.
struct ZigzagPolygon {
  double axis_radius_m = 0.0;          ///< R [m]
  int sides = 0;                       ///< n
  double folded_radius_m = 0.0;        ///< r [m], 0 < r <= R
  bool first_low = true;
  double sideLength() const;           ///< Eq 2
  double foldAngle() const;            ///< theta = acos(r/R) [rad]
  double projectedSideLength() const;  ///< Eq 3
  double circumradius() const;         ///< Eq 4: R cos(theta) (= r)
  double height() const;               ///< Eq 5: L sin(theta)
  std::vector<Vec3> vertices() const;  ///< Eq 6, n vertices about the origin, z = +-height/2
};

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
