#include "inflatable_deployment/core/geometry/mesh_measures.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <unordered_map>

namespace inflatable_deployment {
namespace core {

double compartmentVolume(const Assembly& as, int c, const Positions& x) {
  const Compartment& comp = as.compartments[static_cast<size_t>(c)];
  double six_v = 0.0;
  for (int t : comp.triangles) {
    six_v += x.col(as.triangles(0, t)).dot(x.col(as.triangles(1, t)).cross(x.col(as.triangles(2, t))));
  }
  for (const auto& cs : comp.caps) {
    const IndexList& ring = as.caps[static_cast<size_t>(cs.first)].ring;
    Vec3 centroid = Vec3::Zero();
    for (int id : ring) centroid += x.col(id);
    centroid /= static_cast<double>(ring.size());
    double cap = 0.0;
    for (size_t i = 0; i < ring.size(); ++i) {
      cap += centroid.dot(x.col(ring[i]).cross(x.col(ring[(i + 1) % ring.size()])));
    }
    six_v += cs.second * cap;
  }
  return six_v / 6.0;
}

StrainStats memberEdgeStrain(const Assembly& as, int member, const Positions& x) {
  const MemberMesh& mm = as.members[static_cast<size_t>(member)];
  const Eigen::Matrix2Xi edges = uniqueEdges(as.triangles.middleCols(mm.first_triangle, mm.num_triangles));
  StrainStats s;
  double sum2 = 0.0;
  for (int e = 0; e < edges.cols(); ++e) {
    const double l0 = (as.unstressed.col(edges(0, e)) - as.unstressed.col(edges(1, e))).squaredNorm();
    const double l = (x.col(edges(0, e)) - x.col(edges(1, e))).squaredNorm();
    const double eps = (l - l0) / (2.0 * l0);
    s.max_abs = std::max(s.max_abs, std::abs(eps));
    s.max_tensile = std::max(s.max_tensile, eps);
    s.max_compressive = std::max(s.max_compressive, -eps);
    sum2 += eps * eps;
  }
  s.num_edges = static_cast<int>(edges.cols());
  s.rms = s.num_edges > 0 ? std::sqrt(sum2 / s.num_edges) : 0.0;
  s.max_principal = -std::numeric_limits<double>::infinity();
  for (int t = mm.first_triangle; t < mm.first_triangle + mm.num_triangles; ++t) {
    const int a = as.triangles(0, t), b = as.triangles(1, t), c = as.triangles(2, t);
    const Vec3 r1 = as.unstressed.col(b) - as.unstressed.col(a), r2 = as.unstressed.col(c) - as.unstressed.col(a);
    Eigen::Matrix2d rest;
    rest << r1.dot(r1), r1.dot(r2), r1.dot(r2), r2.dot(r2);
    const double lambda = largestStretchSquared(rest.inverse(), x.col(b) - x.col(a), x.col(c) - x.col(a));
    s.max_principal = std::max(s.max_principal, 0.5 * (lambda - 1.0));
  }
  if (mm.num_triangles == 0) s.max_principal = 0.0;
  return s;
}

double largestStretchSquared(const Eigen::Matrix2d& rest_metric_inverse, const Vec3& e1, const Vec3& e2) {
  Eigen::Matrix2d g;
  g << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
  const Eigen::Matrix2d m2 = rest_metric_inverse * g;
  const double tr = m2.trace(), det = m2.determinant();
  return 0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
}

Envelope envelope(const Positions& x, const IndexList& nodes, const Vec3& origin, const Vec3& axis) {
  const Vec3 a = axis.normalized();
  Envelope e;
  e.axial_min_m = std::numeric_limits<double>::infinity();
  e.axial_max_m = -std::numeric_limits<double>::infinity();
  for (int id : nodes) {
    const Vec3 d = x.col(id) - origin;
    const double h = d.dot(a);
    e.radius_m = std::max(e.radius_m, (d - h * a).norm());
    e.axial_min_m = std::min(e.axial_min_m, h);
    e.axial_max_m = std::max(e.axial_max_m, h);
  }
  e.height_m = nodes.empty() ? 0.0 : e.axial_max_m - e.axial_min_m;
  return e;
}

Envelope envelope(const Positions& x) {
  IndexList all(static_cast<size_t>(x.cols()));
  for (int i = 0; i < x.cols(); ++i) all[static_cast<size_t>(i)] = i;
  return envelope(x, all);
}

namespace {

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Squared distance between segments p1q1 and p2q2 (Ericson 5.1.9).
double segmentSegment2(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  const double eps = 1e-300;
  if (a <= eps && e <= eps) return r.squaredNorm();
  if (a <= eps) {
    t = std::min(1.0, std::max(0.0, f / e));
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::min(1.0, std::max(0.0, -c / a));
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 0.0 ? std::min(1.0, std::max(0.0, (b * f - c * e) / denom)) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::min(1.0, std::max(0.0, -c / a));
      } else if (t > 1.0) {
        t = 1.0;
        s = std::min(1.0, std::max(0.0, (b - c) / a));
      }
    }
  }
  return (p1 + s * d1 - (p2 + t * d2)).squaredNorm();
}

/// True if segment pq crosses triangle abc.
bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double dp = n.dot(p - a), dq = n.dot(q - a);
  if ((dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) || dp == dq) return false;
  const Vec3 x = p + (dp / (dp - dq)) * (q - p);
  const double s1 = n.dot((b - a).cross(x - a)), s2 = n.dot((c - b).cross(x - b)), s3 = n.dot((a - c).cross(x - c));
  return (s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) || (s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0);
}

}  // namespace

double triangleDistance(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1, const Vec3& b2) {
  const Vec3 A[3] = {a0, a1, a2}, B[3] = {b0, b1, b2};
  for (int i = 0; i < 3; ++i) {
    if (segmentCrossesTriangle(A[i], A[(i + 1) % 3], b0, b1, b2)) return 0.0;
    if (segmentCrossesTriangle(B[i], B[(i + 1) % 3], a0, a1, a2)) return 0.0;
  }
  double d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    d2 = std::min(d2, (A[i] - closestOnTriangle(A[i], b0, b1, b2)).squaredNorm());
    d2 = std::min(d2, (B[i] - closestOnTriangle(B[i], a0, a1, a2)).squaredNorm());
    for (int j = 0; j < 3; ++j) d2 = std::min(d2, segmentSegment2(A[i], A[(i + 1) % 3], B[j], B[(j + 1) % 3]));
  }
  return std::sqrt(d2);
}

double minNonAdjacentDistance(const Positions& x, const Triangles& tri, double cutoff, const IndexList& subset,
                              std::pair<int, int>* pair_out, const std::vector<int>& joint_side) {
  auto jointed = [&](int a, int b) {
    if (joint_side.empty()) return false;
    for (int i = 0; i < 3; ++i) {
      const int g = joint_side[static_cast<size_t>(tri(i, a))];
      if (g < 0) continue;
      for (int j = 0; j < 3; ++j) {
        if (joint_side[static_cast<size_t>(tri(j, b))] == (g ^ 1)) return true;
      }
    }
    return false;
  };
  const int nt = static_cast<int>(tri.cols());
  if (nt == 0) return std::numeric_limits<double>::infinity();
  // Cell size: at least the cutoff and the mean triangle box size.
  std::vector<Eigen::AlignedBox3d> boxes(static_cast<size_t>(nt));
  double mean_extent = 0.0;
  for (int t = 0; t < nt; ++t) {
    Eigen::AlignedBox3d box;
    for (int k = 0; k < 3; ++k) box.extend(Vec3(x.col(tri(k, t))));
    mean_extent += box.sizes().maxCoeff();
    box.min().array() -= 0.5 * cutoff;
    box.max().array() += 0.5 * cutoff;
    boxes[static_cast<size_t>(t)] = box;
  }
  const double cell = std::max(cutoff, mean_extent / nt) * 1.0000001 + 1e-12;
  auto key = [](long long i, long long j, long long k) { return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL); };
  std::unordered_map<long long, std::vector<int>> grid;
  for (int t = 0; t < nt; ++t) {
    const auto& b = boxes[static_cast<size_t>(t)];
    const Eigen::Vector3d lo = (b.min() / cell).array().floor(), hi = (b.max() / cell).array().floor();
    for (long long i = static_cast<long long>(lo.x()); i <= static_cast<long long>(hi.x()); ++i)
      for (long long j = static_cast<long long>(lo.y()); j <= static_cast<long long>(hi.y()); ++j)
        for (long long k = static_cast<long long>(lo.z()); k <= static_cast<long long>(hi.z()); ++k) grid[key(i, j, k)].push_back(t);
  }
  std::vector<char> in_subset(static_cast<size_t>(nt), subset.empty() ? 1 : 0);
  for (int t : subset) in_subset[static_cast<size_t>(t)] = 1;
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::pair<int, int>> pairs;
  for (auto& kv : grid) {
    const auto& list = kv.second;
    for (size_t p = 0; p < list.size(); ++p) {
      for (size_t q = p + 1; q < list.size(); ++q) {
        const int a = std::min(list[p], list[q]), b = std::max(list[p], list[q]);
        if (!in_subset[static_cast<size_t>(a)] && !in_subset[static_cast<size_t>(b)]) continue;
        if (!boxes[static_cast<size_t>(a)].intersects(boxes[static_cast<size_t>(b)])) continue;
        bool shared = false;
        for (int i = 0; i < 3 && !shared; ++i)
          for (int j = 0; j < 3; ++j) shared = shared || tri(i, a) == tri(j, b);
        if (!shared && !jointed(a, b)) pairs.emplace_back(a, b);
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& pr : pairs) {
    const int a = pr.first, b = pr.second;
    const double d = triangleDistance(x.col(tri(0, a)), x.col(tri(1, a)), x.col(tri(2, a)), x.col(tri(0, b)),
                                      x.col(tri(1, b)), x.col(tri(2, b)));
    if (d < best && d < cutoff) {
      best = d;
      if (pair_out) *pair_out = pr;
    }
  }
  return best;
}

std::vector<FoldReport> foldReports(const Assembly& as, double cutoff) {
  std::vector<FoldReport> out;
  for (size_t m = 0; m < as.members.size(); ++m) {
    const MemberMesh& mm = as.members[m];
    FoldReport r;
    r.member = mm.name;
    r.num_nodes = mm.num_nodes;
    r.num_triangles = mm.num_triangles;
    r.strain = memberEdgeStrain(as, static_cast<int>(m), as.folded);
    IndexList nodes;
    for (int i = mm.first_node; i < mm.first_node + mm.num_nodes; ++i) nodes.push_back(i);
    r.folded_envelope = envelope(as.folded, nodes);
    r.min_distance_m = minNonAdjacentDistance(as.folded, as.triangles.middleCols(mm.first_triangle, mm.num_triangles), cutoff);
    for (int c : mm.compartments) {
      r.folded_volume_m3 += compartmentVolume(as, c, as.folded);
      r.unstressed_volume_m3 += compartmentVolume(as, c, as.unstressed);
      r.design_volume_m3 += as.compartments[static_cast<size_t>(c)].design_volume_m3;
    }
    out.push_back(r);
  }
  return out;
}

void printFoldReports(std::ostream& out, const std::vector<FoldReport>& reports) {
  out << std::left << std::setw(14) << "member" << std::right << std::setw(7) << "nodes" << std::setw(7) << "tris"
      << std::setw(11) << "max|eps|" << std::setw(11) << "rms eps" << std::setw(11) << "max tens" << std::setw(11)
      << "max prin" << std::setw(10)
      << "R [m]" << std::setw(10) << "H [m]" << std::setw(12) << "min d [m]" << std::setw(13) << "V_unstr"
      << std::setw(13) << "V_design" << std::setw(13) << "V_folded" << "\n";
  for (const auto& r : reports) {
    out << std::left << std::setw(14) << r.member << std::right << std::setw(7) << r.num_nodes << std::setw(7)
        << r.num_triangles << std::setprecision(4) << std::setw(11) << r.strain.max_abs << std::setw(11) << r.strain.rms
        << std::setw(11) << r.strain.max_tensile << std::setw(11) << r.strain.max_principal << std::setw(10)
        << r.folded_envelope.radius_m << std::setw(10)
        << r.folded_envelope.height_m << std::setw(12) << r.min_distance_m << std::setw(13) << r.unstressed_volume_m3
        << std::setw(13) << r.design_volume_m3 << std::setw(13) << r.folded_volume_m3 << "\n";
  }
}

}  // namespace core
}  // namespace inflatable_deployment
