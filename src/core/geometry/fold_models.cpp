#include "inflatable_deployment/core/geometry/fold_models.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/geometry/fold_primitives.hpp"
#include "inflatable_deployment/core/geometry/mesh_measures.hpp"
#include "fold_checks.hpp"
#include "lens_mesh.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

namespace {

int foldSegments(const MemberParams& m) {
  if (m.fold.pattern == FoldPattern::FoldInHalf) return 2;
  if (m.fold.pattern == FoldPattern::ZFold) return m.fold.segments;
  return 1;
}

/// Angle between (a - v) and (b - v) [deg].
double includedAngleDeg(const Vec3& a, const Vec3& v, const Vec3& b) {
  const Vec3 p = (a - v).normalized();
  const Vec3 q = (b - v).normalized();
  return radToDeg(std::acos(std::max(-1.0, std::min(1.0, p.dot(q)))));
}

/// Section curvature of ring `i` from the distance to the nearest special ring (linear taper).
double taperedCurvature(double special_curvature, double flat_curvature, int distance, int taper) {
  const double w = std::min(1.0, static_cast<double>(distance) / std::max(1, taper));
  return special_curvature + (flat_curvature - special_curvature) * w;
}

/// Places a ring of section coordinates at `centre` with tangent `tangent` and width `width`.
/// keep_width: the width (crease line) is exact and the tangent is made perpendicular to it.
void placeRing(const Eigen::Matrix2Xd& section, const Vec3& centre, const Vec3& tangent, const Vec3& width,
               const IndexList& ring, Positions& x, bool keep_width = false) {
  Vec3 t = tangent.normalized();
  Vec3 w = (width - width.dot(t) * t).normalized();
  if (keep_width) {
    w = width.normalized();
    t = (tangent - tangent.dot(w) * w).normalized();
  }
  const Vec3 n = t.cross(w);
  for (size_t j = 0; j < ring.size(); ++j) {
    x.col(ring[j]) = centre + section(0, static_cast<int>(j)) * w + section(1, static_cast<int>(j)) * n;
  }
}

/// Crease line between two flat segments (width w_in / w_out, directions u_in / u_out): the
/// intersection of their layer planes, so both flattened layers fold about it without twist.
Vec3 creaseLine(const Vec3& w_in, const Vec3& u_in, const Vec3& w_out, const Vec3& u_out) {
  const Vec3 c = w_in.cross(u_in).cross(w_out.cross(u_out));
  const Vec3 ref = (w_in + w_out).normalized();
  if (c.norm() < 1e-9) return ref;
  return c.dot(ref) >= 0.0 ? c.normalized() : Vec3(-c.normalized());
}

/// Tangent of a crease between incoming and outgoing directions (bisector of the axis).
Vec3 creaseTangent(const Vec3& u_in, const Vec3& u_out, const Vec3& width) {
  const Vec3 s = u_in + u_out;
  if (s.norm() > 1e-9) return s.normalized();
  return width.cross(u_in).normalized();
}

}  // namespace

double creaseGap(const FoldOptions& o, double section_radius_m, double ring_spacing_m) {
  return std::min(o.crease_gap_ratio * section_radius_m, o.crease_gap_spacing_ratio * ring_spacing_m);
}

double tubeCreaseGap(const FoldOptions& o, double section_radius_m, double ring_spacing_m) {
  return std::min(o.tube_crease_gap_ratio * section_radius_m, o.tube_crease_gap_spacing_ratio * ring_spacing_m);
}

Placement Placement::fromAxis(const Vec3& origin, const Vec3& axis) {
  Placement p;
  p.origin = origin;
  if (!(axis.norm() > 0.0)) throw ConfigError("axis", "0 0 0", "a non-zero direction");
  p.e3 = axis.normalized();
  const Vec3 ref = std::abs(p.e3.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  p.e1 = (ref - ref.dot(p.e3) * p.e3).normalized();
  p.e2 = p.e3.cross(p.e1);
  return p;
}

int tubeRingCount(const MemberParams& m) { return (m.rings - 1) * m.refinement + 1; }
int ringNodeCount(const MemberParams& m) { return m.nodes_per_ring * m.refinement; }
int torusSectionCount(const MemberParams& m) { return m.rings * m.refinement; }
int lensRingCount(const MemberParams& m) { return m.rings * m.refinement; }

double flattenedArcRadius(const MemberParams& m) {
  return m.fold.flattened_arc_radius_m > 0.0 ? m.fold.flattened_arc_radius_m : 4.0 * m.section_radius_m;
}

// ------------------------------------------------------------------------------------------
// Tube
MemberGeometry tubeUnstressed(const MemberParams& m, const Placement& p) {
  requirePositive(m.name + ".length_m", m.length_m);
  requirePositive(m.name + ".section_radius_m", m.section_radius_m);
  if (m.rings < 2) throw ConfigError(m.name + ".rings", toText(m.rings), ">= 2");
  if (m.nodes_per_ring < 3) throw ConfigError(m.name + ".nodes_per_ring", toText(m.nodes_per_ring), ">= 3");
  if (m.refinement < 1) throw ConfigError(m.name + ".refinement", toText(m.refinement), ">= 1");
  const int nr = tubeRingCount(m);
  const int nc = ringNodeCount(m);
  const int k = foldSegments(m);
  if (k < 1 || (nr - 1) % k != 0) {
    throw ConfigError(m.name + ".fold.segments", toText(k),
                      "a divisor of (rings-1) x refinement = " + toText(nr - 1) + " (fold lines on mesh rings)");
  }
  const int per = (nr - 1) / k;
  MemberGeometry g;
  g.unstressed.resize(3, nr * nc);
  g.rings.assign(static_cast<size_t>(nr), IndexList(static_cast<size_t>(nc)));
  // Rings base -> tip, nodes counter-clockwise about the axis.
  for (int i = 0; i < nr; ++i) {
    const double z = m.length_m * i / (nr - 1);
    for (int j = 0; j < nc; ++j) {
      const double phi = 2.0 * kPi * j / nc;
      const int id = i * nc + j;
      g.rings[static_cast<size_t>(i)][static_cast<size_t>(j)] = id;
      g.unstressed.col(id) =
          p.toGlobal(Vec3(m.section_radius_m * std::cos(phi), m.section_radius_m * std::sin(phi), z));
    }
  }
  // Two triangles per quad, outward (counter-clockwise seen from outside).
  g.triangles.resize(3, 2 * nc * (nr - 1));
  g.triangle_compartment.resize(static_cast<size_t>(2 * nc * (nr - 1)));
  int t = 0;
  for (int i = 0; i + 1 < nr; ++i) {
    for (int j = 0; j < nc; ++j) {
      const int a = i * nc + j, b = i * nc + (j + 1) % nc, c = (i + 1) * nc + (j + 1) % nc, d = (i + 1) * nc + j;
      g.triangles.col(t) << a, b, c;
      g.triangle_compartment[static_cast<size_t>(t++)] = i / per;
      g.triangles.col(t) << a, c, d;
      g.triangle_compartment[static_cast<size_t>(t++)] = i / per;
    }
  }
  g.num_compartments = k;
  const double volume = kPi * m.section_radius_m * m.section_radius_m * m.length_m / k;
  g.compartment_volume_m3.assign(static_cast<size_t>(k), volume);
  // Caps: base (reversed: normal -axis, out of compartment 0), each fold ring, tip.
  g.caps.push_back(LocalCap{0, true, 0, -1});
  for (int s = 0; s + 1 < k; ++s) g.caps.push_back(LocalCap{(s + 1) * per, false, s, s + 1});
  g.caps.push_back(LocalCap{nr - 1, false, k - 1, -1});
  for (int s = 0; s < k; ++s) {
    IndexList nodes;
    for (int i = s * per; i <= (s + 1) * per; ++i) {
      for (int id : g.rings[static_cast<size_t>(i)]) nodes.push_back(id);
    }
    g.segment_nodes.push_back(nodes);
  }
  for (int s = 0; s + 1 < k; ++s) {
    g.hinges.push_back(LocalHinge{(s + 1) * per, s * per, (s + 2) * per, s, s + 1, 180.0});
  }
  g.folded = g.unstressed;
  return g;
}

std::vector<Vec3> tubeFoldPolylineLocal(const MemberParams& m, const FoldOptions& o) {
  const int k = foldSegments(m);
  const double ls = m.length_m / k;
  std::vector<Vec3> v{Vec3::Zero(), Vec3(0.0, 0.0, ls)};
  if (m.fold.pattern == FoldPattern::FoldInHalf) {
    const double included = m.fold.included_angle_deg;
    if (!(included > 0.0 && included <= 180.0)) {
      throw ConfigError(m.name + ".fold.included_angle_deg", toText(included), "a value in (0, 180]");
    }
    const double beta = degToRad(180.0 - included);  // deflection, rotation about e1
    v.push_back(v[1] + ls * Vec3(0.0, -std::sin(beta), std::cos(beta)));
    return v;
  }
  if (m.fold.pattern != FoldPattern::ZFold) return {Vec3::Zero(), Vec3(0.0, 0.0, m.length_m)};
  const double gamma = m.fold.zfold_tilt_deg > 0.0
                           ? degToRad(m.fold.zfold_tilt_deg)
                           : std::asin(std::min(1.0, o.zfold_pitch_ratio * m.section_radius_m / ls));
  for (int s = 1; s < k; ++s) {
    const double dir = (s % 2 == 1) ? -1.0 : 1.0;
    v.push_back(v.back() + ls * Vec3(0.0, -std::sin(gamma), dir * std::cos(gamma)));
  }
  return v;
}

void foldTube(const MemberParams& m, const FoldOptions& o, const std::vector<Vec3>& v, const Vec3& width_dir,
              MemberGeometry& g) {
  const int nr = tubeRingCount(m);
  const int nc = ringNodeCount(m);
  const int k = static_cast<int>(v.size()) - 1;
  if (k < 1 || (nr - 1) % k != 0) throw ConfigError(m.name + ".fold.segments", toText(k), "a divisor of rings-1");
  const int per = (nr - 1) / k;
  const double r1 = m.section_radius_m;
  const double kappa_round = 1.0 / r1;
  const double kappa_flat = 1.0 / std::max(flattenedArcRadius(m), r1);
  FoldOptions crease_options = o;
  if (m.fold.crease_gap_ratio > 0.0) crease_options.tube_crease_gap_ratio = m.fold.crease_gap_ratio;
  const double gap = tubeCreaseGap(crease_options, r1, m.length_m / (nr - 1));
  const double kappa_crease = std::min(kappa_flat, curvatureForHalfThickness(r1, nc, 0.5 * gap));
  // Crease taper first (short: the crease section is only somewhat thinner than the Eq 1 one), the
  // end taper takes the rest of the segment (a long round -> Eq 1 transition keeps the folded
  // strain small). Both scale with the refinement.
  const int crease_taper = std::max(1, std::min(static_cast<int>(std::lround(o.tube_crease_taper_fraction * per)), per / 2));
  const int end_taper = std::max(1, per - crease_taper);
  std::vector<Vec3> u(static_cast<size_t>(k));
  for (int s = 0; s < k; ++s) u[static_cast<size_t>(s)] = (v[static_cast<size_t>(s + 1)] - v[static_cast<size_t>(s)]).normalized();
  for (int i = 1; i < nr; ++i) {
    const int s = std::min(i / per, k - 1);
    const int q = i - s * per;
    const Vec3 centre = v[static_cast<size_t>(s)] + (static_cast<double>(q) / per) * (v[static_cast<size_t>(s + 1)] - v[static_cast<size_t>(s)]);
    // Nearest special ring: round ends, creases at interior vertices.
    const int d_round = std::min(i, nr - 1 - i);
    int d_crease = nr;
    for (int c = 1; c < k; ++c) d_crease = std::min(d_crease, std::abs(i - c * per));
    const double kappa = (d_crease < crease_taper && d_crease <= d_round)
                             ? taperedCurvature(kappa_crease, kappa_flat, d_crease, crease_taper)
                             : taperedCurvature(kappa_round, kappa_flat, d_round, end_taper);
    Vec3 tangent = u[static_cast<size_t>(s)];
    Vec3 width = width_dir;
    const bool crease = q == 0 && s > 0;
    if (crease) {
      const Vec3& ua = u[static_cast<size_t>(s - 1)];
      const Vec3& ub = u[static_cast<size_t>(s)];
      tangent = creaseTangent(ua, ub, width_dir);
      width = creaseLine(width_dir, ua, width_dir, ub);
    }
    if (i == nr - 1) tangent = u[static_cast<size_t>(k - 1)];
    const Eigen::Matrix2Xd section = flattenedRing(r1, nc, kappa);
    Vec3 ring_centre = centre;
    if (crease) {
      // Bent about the outer layer: the crease section is moved towards the inside of the fold by
      // its half-thickness, so the outer layer runs through the fold vertex (its edges keep their
      // length, as the outer face of a folded sheet does) and the inner layer takes up the length
      // difference in compression (slack, wrinkled), instead of a centred mitre that stretches the
      // outer layer by (gap/2) sin(deflection/2) / ring spacing.
      const Vec3& ua = u[static_cast<size_t>(s - 1)];
      const Vec3& ub = u[static_cast<size_t>(s)];
      Vec3 inward = ub - ua;
      inward -= inward.dot(width.normalized()) * width.normalized();
      if (inward.norm() > 1e-12) ring_centre += section.row(1).cwiseAbs().maxCoeff() * inward.normalized();
    }
    placeRing(section, ring_centre, tangent, width, g.rings[static_cast<size_t>(i)], g.folded, crease);
  }
  // Included angle between ring centroids, the measure HingeTerm uses.
  auto centroid = [&](int ring) {
    Vec3 c = Vec3::Zero();
    for (int id : g.rings[static_cast<size_t>(ring)]) c += g.folded.col(id);
    return Vec3(c / static_cast<double>(g.rings[static_cast<size_t>(ring)].size()));
  };
  for (auto& h : g.hinges) h.included_angle_deg = includedAngleDeg(centroid(h.ring_a), centroid(h.ring), centroid(h.ring_b));
}

// ------------------------------------------------------------------------------------------
// Torus
MemberGeometry torusUnstressed(const MemberParams& m, const Placement& p) {
  requirePositive(m.name + ".axis_radius_m", m.axis_radius_m);
  requirePositive(m.name + ".section_radius_m", m.section_radius_m);
  if (m.section_radius_m >= m.axis_radius_m) {
    throw ConfigError(m.name + ".section_radius_m", toText(m.section_radius_m), "less than axis_radius_m");
  }
  if (m.refinement < 1) throw ConfigError(m.name + ".refinement", toText(m.refinement), ">= 1");
  const int ns = torusSectionCount(m);
  const int nn = ringNodeCount(m);
  if (ns < 3 || nn < 3) throw ConfigError(m.name + ".rings", toText(m.rings), "sections >= 3 and nodes >= 3");
  const bool folded = m.fold.pattern == FoldPattern::Zigzag;
  const int k = folded ? m.fold.sides : 1;
  if (folded && (k < 4 || k % 2 != 0 || ns % k != 0)) {
    throw ConfigError(m.name + ".fold.sides", toText(k),
                      "an even number >= 4 dividing the section count " + toText(ns));
  }
  const int per = ns / k;
  MemberGeometry g;
  g.unstressed.resize(3, ns * nn);
  g.rings.assign(static_cast<size_t>(ns), IndexList(static_cast<size_t>(nn)));
  for (int i = 0; i < ns; ++i) {
    const double phi = 2.0 * kPi * i / ns;
    const Vec3 er = std::cos(phi) * p.e1 + std::sin(phi) * p.e2;
    const Vec3 centre = p.origin + m.axis_radius_m * er;
    for (int j = 0; j < nn; ++j) {
      const double psi = 2.0 * kPi * j / nn;
      const int id = i * nn + j;
      g.rings[static_cast<size_t>(i)][static_cast<size_t>(j)] = id;
      g.unstressed.col(id) = centre + m.section_radius_m * (std::cos(psi) * er - std::sin(psi) * p.e3);
    }
  }
  g.triangles.resize(3, 2 * nn * ns);
  g.triangle_compartment.resize(static_cast<size_t>(2 * nn * ns));
  int t = 0;
  for (int i = 0; i < ns; ++i) {
    const int i1 = (i + 1) % ns;
    for (int j = 0; j < nn; ++j) {
      const int j1 = (j + 1) % nn;
      const int a = i * nn + j, b = i * nn + j1, c = i1 * nn + j1, d = i1 * nn + j;
      g.triangles.col(t) << a, b, c;
      g.triangle_compartment[static_cast<size_t>(t++)] = i / per;
      g.triangles.col(t) << a, c, d;
      g.triangle_compartment[static_cast<size_t>(t++)] = i / per;
    }
  }
  g.num_compartments = k;
  const double volume = 2.0 * kPi * kPi * m.axis_radius_m * m.section_radius_m * m.section_radius_m / k;
  g.compartment_volume_m3.assign(static_cast<size_t>(k), volume);
  if (k > 1) {
    for (int s = 0; s < k; ++s) {
      // Cap at fold point s: normal +e_phi, out of side s-1, into side s.
      g.caps.push_back(LocalCap{s * per, false, (s + k - 1) % k, s});
      g.hinges.push_back(LocalHinge{s * per, ((s + k - 1) % k) * per, ((s + 1) % k) * per, (s + k - 1) % k, s, 180.0});
    }
  }
  for (int s = 0; s < k; ++s) {
    IndexList nodes;
    for (int i = s * per; i <= (s + 1) * per; ++i) {
      for (int id : g.rings[static_cast<size_t>(i % ns)]) nodes.push_back(id);
    }
    g.segment_nodes.push_back(nodes);
  }
  g.folded = g.unstressed;
  return g;
}

// Zigzag torus: every side is a straight, flattened two-layer strip between the crease rings at
// its polygon vertices (Eqs 2-6). A straight side cannot reproduce the curved torus exactly: the
// design edge of section node j between neighbouring sections is 2 (R + r cos psi_j) sin(pi/n)
// per section step, the side is the arc length 2 pi R / n. The folded line of node j runs from
// crease ring s to crease ring s+1, so its length follows from where the flattened section's
// nodes sit on the crease: the crease line (the flattened section's long axis) lies in the
// vertical plane through the vertex, tilted by `tilt` from the outward radial, up at high and
// down at low vertices (mirror-symmetric about every vertex plane, so all sides are congruent);
// the tilt sets how much longer the outer line is than the inner one. The crease ring is offset
// by `drop` towards the polygon's mid-plane (along the axis, the section centroid stays on the
// folded axis radius), which shortens every line of both neighbouring sides. Rings inside a side
// are interpolated between its crease rings, so their nodes stay on the straight lines (their
// ring edges are a convex combination of congruent edges: never longer). A straight flattened
// side cannot be isometric (the flattened node offsets are not proportional to cos psi_j), so
// the fold is made slack instead of stretched: the crease section is drawn torus_crease_shrink
// smaller, and for each (lean, tilt) the drop brings the largest principal stretch of every
// triangle to -kTorusStrainMargin (no edge and no sheared direction in tension, so the
// tension-field membrane carries only its slack residual); the (lean, tilt) pair with the
// smallest RMS longitudinal/diagonal edge strain and layers kept apart is taken.
namespace {
constexpr double kTorusStrainMargin = 1e-5;
constexpr double kTorusLayerClearance = 0.1;  ///< min non-adjacent triangle distance / crease gap

}  // namespace

void foldTorus(const MemberParams& m, const FoldOptions& o, const Placement& p, double centre_offset_m,
               MemberGeometry& g) {
  const int ns = torusSectionCount(m);
  const int nn = ringNodeCount(m);
  const int k = m.fold.sides;
  const double r = m.fold.folded_axis_radius_m;
  if (!(r > 0.0 && r <= m.axis_radius_m)) {
    throw ConfigError(m.name + ".fold.folded_axis_radius_m", toText(r), "a value in (0, axis_radius_m]");
  }
  const int per = ns / k;
  ZigzagPolygon poly{m.axis_radius_m, k, r, true};
  std::vector<Vec3> v = poly.vertices();
  for (auto& q : v) q = p.origin + q.x() * p.e1 + q.y() * p.e2 + (q.z() + centre_offset_m) * p.e3;
  const double rs = m.section_radius_m;
  const double kappa_flat = 1.0 / std::max(flattenedArcRadius(m), rs);
  const double gap = creaseGap(o, rs, poly.sideLength() / per);
  const double kappa_crease = std::min(kappa_flat, curvatureForHalfThickness(rs, nn, 0.5 * gap));
  const Eigen::Matrix2Xd crease_section = (1.0 - o.torus_crease_shrink) * flattenedRing(rs, nn, kappa_crease);
  auto radial = [&](double phi) { return Vec3(std::cos(phi) * p.e1 + std::sin(phi) * p.e2); };
  // +1 at high vertices, -1 at low ones.
  std::vector<double> sigma(static_cast<size_t>(k));
  std::vector<Vec3> tangent(static_cast<size_t>(k));
  for (int s = 0; s < k; ++s) {
    const Vec3& prev = v[static_cast<size_t>((s + k - 1) % k)];
    const Vec3& a = v[static_cast<size_t>(s)];
    const Vec3& b = v[static_cast<size_t>((s + 1) % k)];
    sigma[static_cast<size_t>(s)] = (a - b).dot(p.e3) > 0.0 ? 1.0 : -1.0;
    tangent[static_cast<size_t>(s)] = creaseTangent((a - prev).normalized(), (b - a).normalized(), radial(2.0 * kPi * s / k));
  }
  double lean = 0.0;  // section plane normal leaned from the crease tangent towards e3 [rad]
  auto place = [&](double tilt, double drop, Positions& x) {
    for (int s = 0; s < k; ++s) {
      const double sg = sigma[static_cast<size_t>(s)];
      const Vec3 width = std::cos(tilt) * radial(2.0 * kPi * s / k) + sg * std::sin(tilt) * p.e3;
      const Vec3 centre = v[static_cast<size_t>(s)] - sg * drop * p.e3;
      const Vec3 normal = std::cos(lean) * tangent[static_cast<size_t>(s)] + std::sin(lean) * p.e3;
      placeRing(crease_section, centre, normal, width, g.rings[static_cast<size_t>(s * per)], x, true);
    }
    for (int i = 0; i < ns; ++i) {
      const int q = i % per;
      if (q == 0) continue;
      const IndexList& ra = g.rings[static_cast<size_t>(i - q)];
      const IndexList& rb = g.rings[static_cast<size_t>((i - q + per) % ns)];
      const IndexList& ri = g.rings[static_cast<size_t>(i)];
      const double w = static_cast<double>(q) / per;
      for (int j = 0; j < nn; ++j) {
        const size_t jj = static_cast<size_t>(j);
        x.col(ri[jj]) = (1.0 - w) * x.col(ra[jj]) + w * x.col(rb[jj]);
      }
    }
  };
  // Max principal strain over the triangles (stretch against the reference metric: the
  // tension-field membrane is slack only if it is <= 0, else wrinkled) and the RMS strain of the
  // longitudinal and diagonal edges.
  auto strain = [&](const Positions& x, double* rms) {
    double mx = -1.0;
    for (int t = 0; t < g.triangles.cols(); ++t) {
      const int a = g.triangles(0, t), b = g.triangles(1, t), c = g.triangles(2, t);
      const Vec3 E1 = g.unstressed.col(b) - g.unstressed.col(a), E2 = g.unstressed.col(c) - g.unstressed.col(a);
      Eigen::Matrix2d G;
      G << E1.dot(E1), E1.dot(E2), E1.dot(E2), E2.dot(E2);
      const double lam = largestStretchSquared(G.inverse(), x.col(b) - x.col(a), x.col(c) - x.col(a));  // principal stretch^2
      mx = std::max(mx, std::sqrt(std::max(0.0, lam)) - 1.0);
    }
    if (rms) {
      double sum = 0.0;
      int count = 0;
      for (int i = 0; i < ns; ++i) {
        const IndexList& ra = g.rings[static_cast<size_t>(i)];
        const IndexList& rb = g.rings[static_cast<size_t>((i + 1) % ns)];
        for (int j = 0; j < nn; ++j) {
          for (int dj = 0; dj <= 1; ++dj) {
            const int a = ra[static_cast<size_t>(j)], b = rb[static_cast<size_t>((j + dj) % nn)];
            const double e = (x.col(a) - x.col(b)).norm() / (g.unstressed.col(a) - g.unstressed.col(b)).norm() - 1.0;
            sum += e * e;
            ++count;
          }
        }
      }
      *rms = std::sqrt(sum / std::max(1, count));
    }
    return mx;
  };
  Positions x = g.folded;
  const double h = 0.5 * poly.height();
  // Drop that brings the max strain to -margin (max strain falls as the drop shortens the sides).
  auto solveDrop = [&](double tilt, double* rms) {
    double lo = -0.25 * h, hi = 0.75 * h;
    place(tilt, lo, x);
    if (strain(x, rms) <= -kTorusStrainMargin) return lo;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      place(tilt, mid, x);
      (strain(x, nullptr) > -kTorusStrainMargin ? lo : hi) = mid;
    }
    place(tilt, hi, x);
    strain(x, rms);
    return hi;
  };
  auto cost = [&](double tilt) {
    double rms = 0.0;
    solveDrop(tilt, &rms);
    return rms;
  };
  // (lean, tilt) scan: a tilt away from the one whose crease lines are coplanar with the side
  // twists the flattened side, which brings its two layers together at the folded edges; leaning
  // the section plane (its layers' offset direction) out of the vertical mitre plane keeps them
  // apart at smaller tilts. Candidates whose folded torus has non-adjacent triangles closer than
  // kTorusLayerClearance x gap are rejected; the rest are ranked by the RMS edge strain.
  // Fine sections (refinement 4: 24 nodes per ring) bring the layers near the flattened
  // section's tips closer than any (lean, tilt) can undo (measured: at most 2.29 mm against the
  // 2.5 mm clearance); then the candidate with the widest spacing is taken instead.
  const double clearance = kTorusLayerClearance * gap;
  double tilt = 0.0, best_lean = 0.0, best_cost = std::numeric_limits<double>::infinity();
  double widest = 0.0, widest_lean = 0.0, widest_tilt = 0.0;
  auto consider = [&](double candidate_lean, double candidate_tilt) {
    lean = candidate_lean;
    const double c = cost(candidate_tilt);
    if (!(c < best_cost) && best_cost < std::numeric_limits<double>::infinity()) return;
    place(candidate_tilt, solveDrop(candidate_tilt, nullptr), x);
    const double spacing = minNonAdjacentDistance(x, g.triangles, clearance);
    if (spacing > widest) widest = spacing, widest_lean = candidate_lean, widest_tilt = candidate_tilt;
    if (spacing < clearance || !(c < best_cost)) return;
    best_cost = c, tilt = candidate_tilt, best_lean = candidate_lean;
  };
  const double dt = degToRad(0.5);
  for (int il = 0; il <= 12; ++il) {
    for (int it = -10; it <= 60; ++it) consider(0.05 * il, it * dt);
  }
  const bool cleared = best_cost < std::numeric_limits<double>::infinity();
  const double coarse_lean = cleared ? best_lean : widest_lean, coarse_tilt = cleared ? tilt : widest_tilt;
  for (int il = -5; il <= 5; ++il) {
    for (int it = -5; it <= 5; ++it) consider(coarse_lean + 0.01 * il, coarse_tilt + 0.1 * dt * it);
  }
  if (!(best_cost < std::numeric_limits<double>::infinity())) {
    if (!(widest > 0.0)) {
      throw ConfigError(m.name + ".fold", "zigzag", "a fold whose flattened sides keep their layers apart");
    }
    best_lean = widest_lean;
    tilt = widest_tilt;
  }
  lean = best_lean;
  const double drop = solveDrop(tilt, nullptr);
  place(tilt, drop, g.folded);
  for (auto& hg : g.hinges) {
    const int s = hg.ring / per;
    hg.included_angle_deg = includedAngleDeg(v[static_cast<size_t>((s + k - 1) % k)], v[static_cast<size_t>(s)],
                                             v[static_cast<size_t>((s + 1) % k)]);
  }
}

MemberGeometry buildStandaloneMember(const MemberParams& m, const FoldOptions& o) {
  const Placement p = Placement::fromAxis(Vec3(m.base_position_m[0], m.base_position_m[1], m.base_position_m[2]),
                                          Vec3(m.axis[0], m.axis[1], m.axis[2]));
  switch (m.type) {
    case MemberType::Tube: {
      MemberGeometry g = tubeUnstressed(m, p);
      if (m.fold.pattern == FoldPattern::ZFold || m.fold.pattern == FoldPattern::FoldInHalf) {
        // fold_in_half: the crease centroid sits inside the polyline vertex (bent about the outer
        // layer), so the polyline's deflection is corrected until the measured included angle is
        // the requested one (a few fixed-point steps, the sensitivity is about 1).
        MemberParams folded = m;
        for (int iteration = 0; iteration < 8; ++iteration) {
          std::vector<Vec3> v = tubeFoldPolylineLocal(folded, o);
          for (auto& q : v) q = p.toGlobal(q);
          foldTube(folded, o, v, p.e1, g);
          if (m.fold.pattern != FoldPattern::FoldInHalf || g.hinges.empty()) break;
          const double error_deg = m.fold.included_angle_deg - g.hinges.front().included_angle_deg;
          if (std::abs(error_deg) < 1e-12) break;
          folded.fold.included_angle_deg = std::min(180.0, std::max(1e-6, folded.fold.included_angle_deg + error_deg));
        }
      }
      return g;
    }
    case MemberType::Torus: {
      MemberGeometry g = torusUnstressed(m, p);
      if (m.fold.pattern == FoldPattern::Zigzag) foldTorus(m, o, p, 0.0, g);
      return g;
    }
    case MemberType::Lens: {
      MemberGeometry g = lensUnstressed(m, p);
      if (m.fold.pattern == FoldPattern::LensFold) foldLens(m, o, p, g);
      if (m.fold.pattern == FoldPattern::LensPleat) pleatLens(m, o, p, g);
      return g;
    }
  }
  return MemberGeometry{};
}

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
