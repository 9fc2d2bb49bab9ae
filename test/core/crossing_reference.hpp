#pragma once
/// @file crossing_reference.hpp
/// A brute-force continuous crossing test for the collision-filter tests, written apart from
/// proximity.hpp (nodeCrossesTriangle()) so that it can serve as their reference: dense sampling
/// of the signed volume of (node, triangle) along the step, bisection at each change of sign, and
/// a barycentric inside test at the root.

#include <Eigen/Geometry>

#include <vector>

#include "inflatable_deployment/core/types.hpp"

namespace crossing_reference {

using inflatable_deployment::core::Positions;
using inflatable_deployment::core::Triangles;
using inflatable_deployment::core::Vec3;

/// Samples of the brute-force continuous test per pair and step (the path parameter s in [0, 1]).
constexpr int kSamples = 4000;

/// Barycentric weights of the projection of p onto the plane of (a, b, c), by the normal
/// equations of p - a = u (b - a) + v (c - a) (written here, not taken from proximity.hpp).
inline Vec3 barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, d = p - a;
  const double g11 = e1.dot(e1), g12 = e1.dot(e2), g22 = e2.dot(e2);
  const double r1 = d.dot(e1), r2 = d.dot(e2);
  const double det = g11 * g22 - g12 * g12;
  const double u = (g22 * r1 - g12 * r2) / det, v = (g11 * r2 - g12 * r1) / det;
  return Vec3(1.0 - u - v, u, v);
}

/// Passages of node a through triangle (i, j, k) while all four move linearly from x to x_next:
/// the roots of the signed volume f(s) = (p_a - p_i) . ((p_j - p_i) x (p_k - p_i)), a cubic in
/// s, found by dense sampling and bisection at each change of sign, at which p_a(s) lies in the
/// closed triangle (every weight >= -1e-9, the bisection's round-off): a node passing through an
/// edge or a vertex passes through the surface, and counts for each triangle holding that point.
inline int passagesBruteForce(const Positions& x, const Positions& x_next, int a, int i, int j, int k) {
  auto at = [&](int n, double s) -> Vec3 { return x.col(n) + s * (x_next.col(n) - x.col(n)); };
  auto volume = [&](double s) {
    const Vec3 pi = at(i, s);
    return (at(a, s) - pi).dot((at(j, s) - pi).cross(at(k, s) - pi));
  };
  // Bracket each change of sign between the last sample of nonzero volume and the next one of the
  // other sign (a sample can land exactly on a root, f = 0), then bisect.
  int passages = 0;
  double s0 = 0.0, f0 = volume(0.0);
  for (int q = 1; q <= kSamples; ++q) {
    const double s1 = static_cast<double>(q) / kSamples, f1 = volume(s1);
    if (f1 == 0.0) continue;
    if (f0 != 0.0 && (f0 < 0.0) != (f1 < 0.0)) {
      double lo = s0, hi = s1;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi), fm = volume(mid);
        if (fm == 0.0) {
          lo = hi = mid;
          break;
        }
        if ((fm < 0.0) == (f0 < 0.0)) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      const double s = 0.5 * (lo + hi);
      const Vec3 w = barycentric(at(a, s), at(i, s), at(j, s), at(k, s));
      if (w.minCoeff() >= -1e-9) ++passages;
    }
    s0 = s1;
    f0 = f1;
  }
  return passages;
}

/// What crossingsBruteForce() counts: the pairs whose node passes through the triangle and ends
/// the step on the other side of its plane (what the filter's end-of-step test sees: its
/// signed distance changes sign, collision_filter.hpp), or those whose node passes through it at
/// all (through and back within the step too, through this triangle or a neighbour).
enum class Count { Net, Any };

/// Every (node, triangle not holding it) pair of which some node moved over the step, tested by
/// passagesBruteForce(). A pair none of whose nodes moved keeps its signed volume (x is free of
/// crossings), so the others need no test.
inline int crossingsBruteForce(const Triangles& triangles, const Positions& x, const Positions& x_next, Count count_what = Count::Net) {
  const int n = static_cast<int>(x.cols());
  std::vector<char> moved(static_cast<std::size_t>(n), 0);
  for (int q = 0; q < n; ++q) moved[static_cast<std::size_t>(q)] = (x.col(q) != x_next.col(q));
  int count = 0;
  for (int t = 0; t < triangles.cols(); ++t) {
    const int i = triangles(0, t), j = triangles(1, t), k = triangles(2, t);
    const bool triangle_moved = moved[static_cast<std::size_t>(i)] || moved[static_cast<std::size_t>(j)] || moved[static_cast<std::size_t>(k)];
    for (int a = 0; a < n; ++a) {
      if (a == i || a == j || a == k) continue;
      if (!triangle_moved && !moved[static_cast<std::size_t>(a)]) continue;
      const int passages = passagesBruteForce(x, x_next, a, i, j, k);
      if (passages == 0) continue;
      if (count_what == Count::Any) {
        ++count;
        continue;
      }
      const double h0 = (x.col(a) - x.col(i)).dot((x.col(j) - x.col(i)).cross(x.col(k) - x.col(i)));
      const double h1 = (x_next.col(a) - x_next.col(i)).dot((x_next.col(j) - x_next.col(i)).cross(x_next.col(k) - x_next.col(i)));
      if ((h0 < 0.0) != (h1 < 0.0)) ++count;
    }
  }
  return count;
}

}  // namespace crossing_reference
