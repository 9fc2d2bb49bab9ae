#pragma once
/// @file proximity.hpp
/// Narrow phase of self-contact (METHOD.md section 6, Eqs 12-15): the signed distance of a node
/// to the plane of a triangle and the barycentric coordinates of its projection, plus the
/// closest points of two segments for the optional edge-edge proximity.

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

/// Node A against triangle IJK.
struct NodeTriangleProximity {
  Vec3 normal = Vec3::Zero();   ///< n = (X_J - X_I) x (X_K - X_I) / |.| (Eqs 12-13) [-]
  double signed_distance = 0.0; ///< h = n . (X_A - X_I) (Eq 14) [m]; its sign is the side
  double weight_i = 0.0;        ///< barycentric coordinates of the projection of A (Eq 15) [-]
  double weight_j = 0.0;
  double weight_k = 0.0;
  /// True if the projection lies in the closed triangle (all weights >= -tolerance).
  bool insideFootprint(double tolerance = 0.0) const {
    return weight_i >= -tolerance && weight_j >= -tolerance && weight_k >= -tolerance;
  }
};

/// Computes h, n and the barycentric weights of the projection of x_a onto the plane of
/// (x_i, x_j, x_k). Returns false for a degenerate (zero-area or non-finite) triangle.
/// The weights solve x_a - h n = w_i x_i + w_j x_j + w_k x_k exactly (w_i = 1 - w_j - w_k).
inline bool nodeTriangleProximity(const Vec3& x_a, const Vec3& x_i, const Vec3& x_j, const Vec3& x_k,
                                  NodeTriangleProximity& out) {
  const Vec3 e1 = x_j - x_i;
  const Vec3 e2 = x_k - x_i;
  const Vec3 area_normal = e1.cross(e2);
  const double twice_area = area_normal.norm();
  if (!(twice_area > 0.0) || !std::isfinite(twice_area)) return false;
  out.normal = area_normal / twice_area;
  const Vec3 d = x_a - x_i;
  out.signed_distance = out.normal.dot(d);
  // The component of d along n drops out of both cross products: no explicit projection needed.
  out.weight_j = d.cross(e2).dot(out.normal) / twice_area;
  out.weight_k = e1.cross(d).dot(out.normal) / twice_area;
  out.weight_i = 1.0 - out.weight_j - out.weight_k;
  return std::isfinite(out.signed_distance);
}

/// Bounding box of every point within `band` of the plane of triangle (a, b, c) whose projection
/// has barycentric weights >= -tolerance: the triangle's box grown per axis by
/// band + 2 tolerance x its extent (a weight of -tolerance moves the point by at most
/// tolerance x (two edges) along each axis).
inline void footprintBox(const Vec3& a, const Vec3& b, const Vec3& c, double band, double tolerance, Vec3& lower,
                         Vec3& upper) {
  lower = a.cwiseMin(b).cwiseMin(c);
  upper = a.cwiseMax(b).cwiseMax(c);
  const Vec3 grow = Vec3::Constant(band) + 2.0 * tolerance * (upper - lower);
  lower -= grow;
  upper += grow;
}

/// Closest points of segments P0P1 and Q0Q1: P0 + s (P1 - P0) and Q0 + t (Q1 - Q0).
struct EdgeEdgeProximity {
  double s = 0.0;               ///< parameter on edge P, in [0, 1]
  double t = 0.0;               ///< parameter on edge Q, in [0, 1]
  Vec3 separation = Vec3::Zero();  ///< closest point on P minus closest point on Q [m]
  double distance = 0.0;        ///< |separation| [m]
};

/// Closest points of two segments (clamped to both). Returns false if the edges are (nearly)
/// parallel or degenerate: then the node-triangle test covers them, and no edge-edge force is
/// applied.
inline bool edgeEdgeProximity(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                              EdgeEdgeProximity& out) {
  const Vec3 u = p1 - p0;
  const Vec3 v = q1 - q0;
  const Vec3 w = p0 - q0;
  const double a = u.dot(u);
  const double b = u.dot(v);
  const double c = v.dot(v);
  const double d = u.dot(w);
  const double e = v.dot(w);
  const double denominator = a * c - b * b;
  // Parallel edges (sin^2 of the angle below 1e-6): no unique closest pair.
  if (!(a > 0.0) || !(c > 0.0) || denominator <= 1e-6 * a * c) return false;
  double s = (b * e - c * d) / denominator;
  s = std::min(1.0, std::max(0.0, s));
  double t = (b * s + e) / c;
  if (t < 0.0 || t > 1.0) {
    t = std::min(1.0, std::max(0.0, t));
    s = std::min(1.0, std::max(0.0, (b * t - d) / a));
  }
  out.s = s;
  out.t = t;
  out.separation = (p0 + s * u) - (q0 + t * v);
  out.distance = out.separation.norm();
  return std::isfinite(out.distance);
}

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
