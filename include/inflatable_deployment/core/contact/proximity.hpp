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

/// Continuous test: with every node moving linearly from its position 0 to its position 1
/// (one step), does node A pass through triangle IJK, i.e. is there a time s in [0, 1] at which A
/// lies in the triangle's plane with its projection inside (weights >= -tolerance)? The
/// coplanarity function n(s) . (A(s) - I(s)) is a cubic in s; it is sampled at kSamples
/// sub-intervals and every sign change is bisected (a root pair inside one sub-interval, a node
/// touching and leaving the plane within 1/16 of a step, is missed: it did not pass through).
inline bool nodeCrossesTriangle(const Vec3& a0, const Vec3& i0, const Vec3& j0, const Vec3& k0, const Vec3& a1,
                                const Vec3& i1, const Vec3& j1, const Vec3& k1, double tolerance) {
  constexpr int kSamples = 16;
  auto at = [&](double s, Vec3& a, Vec3& i, Vec3& j, Vec3& k) {
    a = a0 + s * (a1 - a0);
    i = i0 + s * (i1 - i0);
    j = j0 + s * (j1 - j0);
    k = k0 + s * (k1 - k0);
    return (j - i).cross(k - i).dot(a - i);
  };
  Vec3 a, i, j, k;
  double lo = 0.0, f_lo = at(0.0, a, i, j, k);
  for (int q = 1; q <= kSamples; ++q) {
    const double hi = static_cast<double>(q) / kSamples;
    const double f_hi = at(hi, a, i, j, k);
    if (f_lo == 0.0 || f_lo * f_hi < 0.0) {
      double left = lo, right = hi, f_left = f_lo;
      for (int it = 0; it < 40 && f_left != 0.0; ++it) {
        const double mid = 0.5 * (left + right);
        const double f_mid = at(mid, a, i, j, k);
        if (f_left * f_mid <= 0.0) {
          right = mid;
        } else {
          left = mid;
          f_left = f_mid;
        }
      }
      at(f_left == 0.0 ? left : 0.5 * (left + right), a, i, j, k);
      NodeTriangleProximity p;
      if (nodeTriangleProximity(a, i, j, k, p) && p.insideFootprint(tolerance)) return true;
    }
    lo = hi;
    f_lo = f_hi;
  }
  return false;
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

/// True if p lies outside the axis-aligned box [lower, upper] (columns of the box matrices).
template <typename Lower, typename Upper>
inline bool outsideBox(const Vec3& p, const Lower& lower, const Upper& upper) {
  return (p.array() < lower.array()).any() || (p.array() > upper.array()).any();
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
