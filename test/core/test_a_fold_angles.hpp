#pragma once
/// @file test_a_fold_angles.hpp
/// Closed-form fold angles for the geometry tests (test code only).

#include <cmath>

namespace fold_angles {

/// Included angle [deg] at a vertex of the torus's folded axis (METHOD.md 1.2, Eqs 2-6): the
/// zigzag polygon of n sides of length L = 2 pi R / n, theta = acos(r / R), vertices at radius r
/// (Eq 4) and azimuths 2 pi i / n, alternately at z = -+L sin(theta) / 2 (Eqs 5-6). With
/// Delta = 2 pi / n and H = L sin(theta) the vertical rise of a side, the two sides leaving
/// vertex 0 at (r, 0, H/2) are d+- = (r (cos Delta - 1), +-r sin Delta, -H), so
/// cos(alpha) = (r^2 (1 - cos Delta)^2 - r^2 sin^2 Delta + H^2) / (2 r^2 (1 - cos Delta) + H^2).
/// (180 - 2 theta is this angle's value for sides whose projections are collinear: 59.5 deg
/// against 58.85 deg for the antenna's torus.)
inline double torusZigzagIncludedAngleDeg(double axis_radius_m, int sides, double folded_radius_m) {
  const double pi = 3.14159265358979323846;
  const double delta = 2.0 * pi / sides;
  const double theta = std::acos(folded_radius_m / axis_radius_m);
  const double rise = 2.0 * pi * axis_radius_m / sides * std::sin(theta);
  const double r = axis_radius_m * std::cos(theta);
  const double c = 1.0 - std::cos(delta), s = std::sin(delta);
  const double cosine = (r * r * c * c - r * r * s * s + rise * rise) / (2.0 * r * r * c + rise * rise);
  return std::acos(cosine) * 180.0 / pi;
}

}  // namespace fold_angles
