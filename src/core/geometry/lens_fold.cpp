// lens_fold and the lens's unstressed mesh (METHOD.md 1.3; construction in fold_models.hpp);
// lens_pleat's solve is in lens_pleat.cpp.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "fold_checks.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/geometry/fold_models.hpp"
#include "inflatable_deployment/core/geometry/fold_primitives.hpp"
#include "lens_mesh.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

bool lensDiagonalMirrored(const MemberParams& m, int n, int j) {
  if (m.fold.pattern != FoldPattern::LensPleat) return false;
  const int sides = m.fold.sides;
  if (!pleatSidesValid(sides, n)) return false;  // pleatLens rejects it
  const int period = 2 * n / sides;
  return j % period < period / 2;
}

bool pleatSidesValid(int sides, int n) { return sides >= 4 && sides % 2 == 0 && sides <= n && (2 * n) % sides == 0; }

int pleatUnknowns(int sides, int rings, int n) { return 1 + 3 * (2 * n / sides) * rings; }

MemberGeometry lensUnstressed(const MemberParams& m, const Placement& p) {
  requirePositive(m.name + ".aperture_m", m.aperture_m);
  requirePositive(m.name + ".focal_length_m", m.focal_length_m);
  if (m.refinement < 1) throw ConfigError(m.name + ".refinement", toText(m.refinement), ">= 1");
  LensIndex ix{lensRingCount(m), ringNodeCount(m)};
  if (ix.nr < 1 || ix.n < 3) throw ConfigError(m.name + ".rings", toText(m.rings), ">= 1 rings of >= 3 nodes");
  const double a = 0.5 * m.aperture_m;
  const double f = m.focal_length_m;
  const double depth = m.aperture_m * m.aperture_m / (16.0 * f);
  MemberGeometry g;
  g.unstressed.resize(3, ix.count());
  g.unstressed.col(ix.reflector(0, 0)) = p.toGlobal(Vec3(0.0, 0.0, depth));
  g.unstressed.col(ix.canopy(0, 0)) = p.toGlobal(Vec3(0.0, 0.0, -depth));
  g.rings.push_back({ix.reflector(0, 0)});
  for (int i = 1; i <= ix.nr; ++i) {
    const double rho = a * i / ix.nr;
    const double z = depth - rho * rho / (4.0 * f);
    IndexList ring;
    for (int j = 0; j < ix.n; ++j) {
      const double phi = 2.0 * kPi * j / ix.n;
      g.unstressed.col(ix.reflector(i, j)) = p.toGlobal(Vec3(rho * std::cos(phi), rho * std::sin(phi), z));
      if (i < ix.nr) g.unstressed.col(ix.canopy(i, j)) = p.toGlobal(Vec3(rho * std::cos(phi), rho * std::sin(phi), -z));
      ring.push_back(ix.reflector(i, j));
    }
    g.rings.push_back(ring);
  }
  for (int i = ix.nr - 1; i >= 1; --i) {
    IndexList ring;
    for (int j = 0; j < ix.n; ++j) ring.push_back(ix.canopy(i, j));
    g.rings.push_back(ring);
  }
  g.rings.push_back({ix.canopy(0, 0)});
  // Reflector: normal along +e3 (outward); canopy: reversed winding (normal -e3).
  std::vector<Eigen::Vector3i> tris;
  for (int j = 0; j < ix.n; ++j) tris.emplace_back(ix.reflector(0, 0), ix.reflector(1, j), ix.reflector(1, j + 1));
  // Quad (i, j) between rings i, i+1 and meridians j, j+1: diagonal (i, j)-(i+1, j+1), or for
  // lens_pleat on the rising half of a pleat (from its inner meridian towards its outer one)
  // the mirrored (i, j+1)-(i+1, j), so that every pleat's diagonals are mirror-symmetric about
  // its inner and outer meridian planes (see lensDiagonalMirrored).
  for (int i = 1; i < ix.nr; ++i) {
    for (int j = 0; j < ix.n; ++j) {
      if (lensDiagonalMirrored(m, ix.n, j)) {
        tris.emplace_back(ix.reflector(i, j), ix.reflector(i + 1, j), ix.reflector(i, j + 1));
        tris.emplace_back(ix.reflector(i, j + 1), ix.reflector(i + 1, j), ix.reflector(i + 1, j + 1));
        continue;
      }
      tris.emplace_back(ix.reflector(i, j), ix.reflector(i + 1, j), ix.reflector(i + 1, j + 1));
      tris.emplace_back(ix.reflector(i, j), ix.reflector(i + 1, j + 1), ix.reflector(i, j + 1));
    }
  }
  for (int j = 0; j < ix.n; ++j) tris.emplace_back(ix.canopy(0, 0), ix.canopy(1, j + 1), ix.canopy(1, j));
  for (int i = 1; i < ix.nr; ++i) {
    for (int j = 0; j < ix.n; ++j) {
      if (lensDiagonalMirrored(m, ix.n, j)) {
        tris.emplace_back(ix.canopy(i, j), ix.canopy(i, j + 1), ix.canopy(i + 1, j));
        tris.emplace_back(ix.canopy(i, j + 1), ix.canopy(i + 1, j + 1), ix.canopy(i + 1, j));
        continue;
      }
      tris.emplace_back(ix.canopy(i, j), ix.canopy(i + 1, j + 1), ix.canopy(i + 1, j));
      tris.emplace_back(ix.canopy(i, j), ix.canopy(i, j + 1), ix.canopy(i + 1, j + 1));
    }
  }
  g.triangles.resize(3, static_cast<int>(tris.size()));
  for (size_t t = 0; t < tris.size(); ++t) g.triangles.col(static_cast<int>(t)) = tris[t];
  g.triangle_compartment.assign(tris.size(), 0);
  g.num_compartments = 1;
  g.compartment_volume_m3 = {kPi * a * a * depth};
  IndexList all(static_cast<size_t>(ix.count()));
  for (int i = 0; i < ix.count(); ++i) all[static_cast<size_t>(i)] = i;
  g.segment_nodes.push_back(all);
  g.folded = g.unstressed;
  return g;
}

void foldLens(const MemberParams& m, const FoldOptions& o, const Placement& p, MemberGeometry& g) {
  LensIndex ix{lensRingCount(m), ringNodeCount(m)};
  const double fr = m.fold.fold_ratio;
  if (!(fr > 0.0 && fr <= 1.0)) throw ConfigError(m.name + ".fold.fold_ratio", toText(fr), "a value in (0, 1]");
  const int sides = m.fold.sides;
  if (sides < 4 || sides % 2 != 0) throw ConfigError(m.name + ".fold.sides", toText(sides), "an even number >= 4");
  const double offset = m.fold.canopy_offset_m;
  requirePositive(m.name + ".fold.canopy_offset_m", offset);
  const double a = 0.5 * m.aperture_m;
  const double f = m.focal_length_m;
  const double depth = m.aperture_m * m.aperture_m / (16.0 * f);
  // Unstressed meridian (radius, height) per ring, ring 0 = apex.
  std::vector<double> rho0(static_cast<size_t>(ix.nr + 1)), z0(static_cast<size_t>(ix.nr + 1));
  for (int i = 0; i <= ix.nr; ++i) {
    rho0[static_cast<size_t>(i)] = a * i / ix.nr;
    z0[static_cast<size_t>(i)] = depth - rho0[static_cast<size_t>(i)] * rho0[static_cast<size_t>(i)] / (4.0 * f);
  }
  // (2) meridional fold: radii scaled by fold_ratio, vertical zigzag amplitude b returning the
  // meridian length on average; (3) circumferential zigzag amplitude a_i keeping the chords.
  double b = 0.0, a_max = 0.0, zeta_min = 1e300, zeta_max = -1e300;
  std::vector<double> amp(static_cast<size_t>(ix.nr + 1));
  for (int i = 0; i <= ix.nr; ++i) {
    const double r0 = rho0[static_cast<size_t>(i)];
    amp[static_cast<size_t>(i)] = std::sin(kPi / sides) * r0 * std::sqrt(std::max(0.0, 1.0 - fr * fr));
    a_max = std::max(a_max, amp[static_cast<size_t>(i)]);
    zeta_min = std::min(zeta_min, fr * z0[static_cast<size_t>(i)]);
    zeta_max = std::max(zeta_max, fr * z0[static_cast<size_t>(i)]);
    if (i < ix.nr) {
      const double dr = rho0[static_cast<size_t>(i + 1)] - r0;
      const double dz = z0[static_cast<size_t>(i + 1)] - z0[static_cast<size_t>(i)];
      const double len2 = dr * dr + dz * dz;
      b += 0.5 * std::sqrt(std::max(0.0, len2 - fr * fr * len2)) / ix.nr;
    }
  }
  const double max_height = m.fold.max_height_m > 0.0 ? m.fold.max_height_m : o.lens_max_height_m;
  const double budget = max_height - (zeta_max - zeta_min) - 4.0 * offset;
  const double scale = (a_max + b) > 0.0 ? std::max(0.0, std::min(1.0, 0.5 * budget / (a_max + b))) : 0.0;
  // Triangle wave of azimuth with period 2 sides^-1 turns, +-1 at the polygon vertices.
  auto wave = [&](double phi) {
    const double u = phi * sides / (2.0 * kPi);  // vertex index as a real number
    const double frac = u - 2.0 * std::floor(u / 2.0);  // in [0, 2)
    return frac <= 1.0 ? 1.0 - 2.0 * frac : -3.0 + 2.0 * frac;
  };
  auto reflectorLocal = [&](int i, double phi) {
    const double rp = fr * rho0[static_cast<size_t>(i)];
    const double zig = (i == 0) ? 0.0 : ((i % 2 == 0) ? b : -b);
    const double z = fr * z0[static_cast<size_t>(i)] + scale * (amp[static_cast<size_t>(i)] * wave(phi) + zig);
    return Vec3(rp * std::cos(phi), rp * std::sin(phi), z);
  };
  g.folded.col(ix.reflector(0, 0)) = p.toGlobal(reflectorLocal(0, 0.0));
  for (int i = 1; i <= ix.nr; ++i) {
    for (int j = 0; j < ix.n; ++j) g.folded.col(ix.reflector(i, j)) = p.toGlobal(reflectorLocal(i, 2.0 * kPi * j / ix.n));
  }
  nestCanopy(ix, offset, g);
}

void nestCanopy(const LensIndex& ix, double offset, MemberGeometry& g) {
  const int num_reflector_triangles = ix.reflectorTriangles();
  std::vector<Vec3> normal_sum(static_cast<size_t>(ix.count()), Vec3::Zero());
  std::vector<std::vector<Vec3>> face_normals(static_cast<size_t>(ix.count()));
  for (int t = 0; t < num_reflector_triangles; ++t) {
    const Vec3 x0 = g.folded.col(g.triangles(0, t)), x1 = g.folded.col(g.triangles(1, t)), x2 = g.folded.col(g.triangles(2, t));
    const Vec3 n = (x1 - x0).cross(x2 - x0);
    for (int k = 0; k < 3; ++k) {
      normal_sum[static_cast<size_t>(g.triangles(k, t))] += n;
      face_normals[static_cast<size_t>(g.triangles(k, t))].push_back(n.normalized());
    }
  }
  for (int i = 0; i < ix.nr; ++i) {
    for (int j = 0; j < (i == 0 ? 1 : ix.n); ++j) {
      const int r = ix.reflector(i, j);
      const Vec3 n = normal_sum[static_cast<size_t>(r)].normalized();
      double c = 1.0;
      for (const Vec3& fn : face_normals[static_cast<size_t>(r)]) c = std::min(c, n.dot(fn));
      g.folded.col(ix.canopy(i, j)) = g.folded.col(r) - offset / std::max(0.25, c) * n;
    }
  }
}

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
