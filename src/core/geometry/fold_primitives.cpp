#include "inflatable_deployment/core/geometry/fold_primitives.hpp"

#include <algorithm>
#include <cmath>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

double FlattenedSection::centralAngle() const { return kPi * section_radius_m / arc_radius_m; }
double FlattenedSection::halfWidth() const { return arc_radius_m * std::sin(0.5 * centralAngle()); }
double FlattenedSection::halfThickness() const { return arc_radius_m * (1.0 - std::cos(0.5 * centralAngle())); }

Eigen::Vector2d FlattenedSection::point(double phi) const {
  const double two_pi = 2.0 * kPi;
  double p = std::fmod(phi, two_pi);
  if (p < 0.0) p += two_pi;
  const bool upper = p <= kPi;
  const double s = section_radius_m * (upper ? p : two_pi - p);  // arc length from the +x edge
  const double theta1 = centralAngle();
  const double alpha = 0.5 * kPi - 0.5 * theta1 + s / arc_radius_m;
  const double cy = -arc_radius_m * std::cos(0.5 * theta1);
  Eigen::Vector2d q(arc_radius_m * std::cos(alpha), cy + arc_radius_m * std::sin(alpha));
  if (!upper) q.y() = -q.y();
  return q;
}

Eigen::Matrix2Xd flattenedRing(double section_radius_m, int num_nodes, double curvature_1_m) {
  if (num_nodes < 4 || num_nodes % 2 != 0) {
    throw ConfigError("nodes_per_ring", toText(num_nodes), "an even number >= 4 for a flattened section");
  }
  const double r1 = section_radius_m;
  const double kappa = std::min(std::max(curvature_1_m, 1e-9 / r1), 1.0 / r1);
  const double rho = 1.0 / kappa;
  const int half = num_nodes / 2;
  const double chord = 2.0 * r1 * std::sin(kPi / num_nodes);
  // Per-chord arc angle on radius rho, and the angle of one whole arc.
  const double delta = 2.0 * std::asin(std::min(1.0, 0.5 * chord / rho));
  const double theta = half * delta;
  Eigen::Matrix2Xd out(2, num_nodes);
  for (int j = 0; j <= half; ++j) {
    // Relative to the arc centre (0, -rho cos(theta/2)); written to avoid cancellation.
    const double a = -0.5 * theta + j * delta;  // angle from the arc's symmetry axis
    const double x = -rho * std::sin(a);
    const double t = rho * (std::cos(a) - std::cos(0.5 * theta));
    out(0, j) = x;
    out(1, j) = t;
    if (j > 0 && j < half) {
      out(0, num_nodes - j) = x;
      out(1, num_nodes - j) = -t;
    }
  }
  return out;
}

double flattenedRingHalfThickness(double section_radius_m, int num_nodes, double curvature_1_m) {
  const Eigen::Matrix2Xd ring = flattenedRing(section_radius_m, num_nodes, curvature_1_m);
  return ring.row(1).cwiseAbs().maxCoeff();
}

double curvatureForHalfThickness(double section_radius_m, int num_nodes, double half_thickness_m) {
  double lo = 1e-9 / section_radius_m;
  double hi = 1.0 / section_radius_m;
  if (half_thickness_m >= flattenedRingHalfThickness(section_radius_m, num_nodes, hi)) return hi;
  // Half-thickness grows monotonically with curvature.
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (flattenedRingHalfThickness(section_radius_m, num_nodes, mid) < half_thickness_m) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

double ZigzagPolygon::sideLength() const { return 2.0 * kPi * axis_radius_m / sides; }
double ZigzagPolygon::foldAngle() const {
  return std::acos(std::min(1.0, std::max(-1.0, folded_radius_m / axis_radius_m)));
}
double ZigzagPolygon::projectedSideLength() const { return sideLength() * std::cos(foldAngle()); }
double ZigzagPolygon::circumradius() const { return axis_radius_m * std::cos(foldAngle()); }
double ZigzagPolygon::height() const { return sideLength() * std::sin(foldAngle()); }

std::vector<Vec3> ZigzagPolygon::vertices() const {
  std::vector<Vec3> out(static_cast<size_t>(sides));
  const double r = circumradius();
  const double h = 0.5 * height();
  for (int i = 0; i < sides; ++i) {
    const double phi = 2.0 * kPi * i / sides;
    const bool low = (i % 2 == 0) == first_low;
    out[static_cast<size_t>(i)] = Vec3(r * std::cos(phi), r * std::sin(phi), low ? -h : h);
  }
  return out;
}

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
