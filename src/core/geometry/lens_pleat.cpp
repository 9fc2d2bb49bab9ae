// lens_pleat: the lens folded into radial pleats and a meridional accordion, solved for the
// smallest edge strain within the stowage envelope (construction in fold_models.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/geometry/fold_models.hpp"
#include "inflatable_deployment/core/geometry/mesh_measures.hpp"
#include "lens_mesh.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

namespace {

constexpr int kPleatMaxReflectorTriangles = 1500;  ///< refinement 2 of the paper's 8 x 24 rings (1,488)
constexpr int kPleatMaxUnknowns = 200;             ///< refinement 2 with 24 sides (193)

/// The reflector at the member's own resolution (rings x nodes per ring, refined), in member-local
/// coordinates, with the pleat's unknowns: the apex height, then per ring i = 1..nr and per
/// azimuth class c = j mod period (one period = two polygon sides) a radius, a height and an
/// azimuth offset (pleatUnknowns).
struct PleatProblem {
  int nr = 0;
  int n = 0;
  int period = 0;
  double r_max = 0.0, z_min = 0.0, z_max = 0.0;
  double clearance = 0.0;
  double tension_weight = 0.0;
  double clearance_weight = 0.0;
  double min_normal_z = 0.0;   ///< every reflector triangle's unit normal keeps n_z at least this [-]
  double normal_weight = 0.0;
  Positions rest;
  Triangles triangles;
  std::vector<std::pair<int, int>> edges;
  std::vector<double> rest_length2;
  std::vector<std::pair<int, int>> far_pairs;  ///< triangle pairs sharing no node
  std::vector<double> azimuth;                 ///< unstressed azimuth of ring position j [rad]
  double azimuth_slack = 0.0;                  ///< bound of the azimuth offsets / node spacing [-]

  std::vector<Eigen::Matrix2d> rest_metric_inverse;  ///< per reflector triangle: G^-1 of its unstressed edges
  bool use_clearance = true;   ///< the clearance barrier on (off in the presolve)
  double stretch_weight = 0.0;  ///< weight of a triangle's largest principal Green strain (> 0 only) against an edge strain

  static constexpr int kPerNode = 3;  ///< radius, height, azimuth offset
  int numParams() const { return pleatUnknowns(2 * n / period, nr, n); }  ///< period = 2 n / sides
  int radiusParam(int i, int c) const { return 1 + kPerNode * ((i - 1) * period + c); }
  int paramCount(int first) const { return first == 0 ? 1 : kPerNode; }
  int nodeParam(int node) const { return node == 0 ? 0 : radiusParam(1 + (node - 1) / n, ((node - 1) % n) % period); }

  Positions place(const Eigen::VectorXd& p) const {
    Positions x(3, 1 + nr * n);
    x.col(0) = Vec3(0.0, 0.0, p[0]);
    for (int i = 1; i <= nr; ++i) {
      for (int j = 0; j < n; ++j) {
        const int k = radiusParam(i, j % period);
        const double phi = azimuth[static_cast<size_t>(j)] + p[k + 2];
        x.col(1 + (i - 1) * n + j) = Vec3(p[k] * std::cos(phi), p[k] * std::sin(phi), p[k + 1]);
      }
    }
    return x;
  }

  void clamp(Eigen::VectorXd& p) const {
    for (int k = 0; k < p.size(); ++k) p[k] = std::min(upper(k), std::max(lower(k), p[k]));
  }

  /// Green strain, weighted by tension_weight when stretched (blended over |eps| ~ 3e-3 so that
  /// the residual stays smooth for the solver; session 8, with a weight of 10: at 1e-3
  /// Levenberg-Marquardt crawled, 400 iterations without converging, at 3e-3 about 60).
  double edgeResidual(const Positions& x, size_t e) const {
    const double l2 = (x.col(edges[e].first) - x.col(edges[e].second)).squaredNorm();
    const double eps = 0.5 * (l2 - rest_length2[e]) / rest_length2[e];
    const double blend = 0.5 * (1.0 + std::tanh(eps / 3e-3));
    return eps * (1.0 + (tension_weight - 1.0) * blend);
  }

  /// Bounds: radius in [0, r_max], height in [z_min, z_max], azimuth offset 0 for the polygon's
  /// inner vertices (class 0) and within +-azimuth_slack x the node spacing for the others.
  double lower(int k) const {
    if (k == 0) return z_min;
    const int slot = (k - 1) % kPerNode;
    return slot == 0 ? 0.0 : slot == 1 ? z_min : -upper(k);
  }
  double upper(int k) const {
    if (k == 0) return z_max;
    const int slot = (k - 1) % kPerNode;
    if (slot == 0) return r_max;
    if (slot == 1) return z_max;
    return ((k - 1) / kPerNode) % period == 0 ? 0.0 : azimuth_slack * 2.0 * kPi / n;
  }

  /// The clearance barrier's residual at distance d between two non-adjacent triangles.
  double clearanceResidual(double d) const { return d < clearance ? clearance_weight * (clearance - d) / clearance : 0.0; }
  double pairResidual(const Positions& x, const std::pair<int, int>& pr) const { return clearanceResidual(distance(x, pr)); }

  /// The reflector stays a graph over the rim plane with every face at most acos(min_normal_z)
  /// from it, so the canopy, translated canopy_offset_m down the axis, is at least
  /// canopy_offset_m x min_normal_z from every reflector face.
  double normalZ(const Positions& x, int t) const {
    const Vec3 a = x.col(triangles(0, t)), b = x.col(triangles(1, t)), c = x.col(triangles(2, t));
    const Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    return len > 0.0 ? n.z() / len : -1.0;
  }
  /// The largest principal Green strain of triangle t (1/2 (lambda^2 - 1)), weighted (blended as edgeResidual) when
  /// positive: the edges may all be shortened while the triangle is sheared and stretched across
  /// them (a tension the membrane stores), which the edge residuals alone do not see.
  double stretchResidual(const Positions& x, int t) const {
    if (stretch_weight <= 0.0) return 0.0;
    const Vec3 a = x.col(triangles(0, t));
    const double lambda = largestStretchSquared(rest_metric_inverse[static_cast<size_t>(t)], x.col(triangles(1, t)) - a, x.col(triangles(2, t)) - a);
    const double eps = 0.5 * (lambda - 1.0);  // Green strain of the principal direction
    const double blend = 0.5 * (1.0 + std::tanh(eps / 3e-3));
    return stretch_weight * blend * eps;
  }

  double normalResidual(const Positions& x, int t) const {
    const double nz = normalZ(x, t);
    return nz < min_normal_z ? normal_weight * (min_normal_z - nz) / min_normal_z : 0.0;
  }

  double distance(const Positions& x, const std::pair<int, int>& pr) const {
    const int a = pr.first, b = pr.second;
    return triangleDistance(x.col(triangles(0, a)), x.col(triangles(1, a)), x.col(triangles(2, a)), x.col(triangles(0, b)),
                            x.col(triangles(1, b)), x.col(triangles(2, b)));
  }

  /// Triangle pairs sharing no node whose bounding boxes come within `cutoff`.
  std::vector<std::pair<int, int>> nearPairs(const Positions& x, double cutoff) const {
    const int nt = static_cast<int>(triangles.cols());
    std::vector<Eigen::Vector3d> lo(static_cast<size_t>(nt)), hi(static_cast<size_t>(nt));
    for (int t = 0; t < nt; ++t) {
      lo[static_cast<size_t>(t)] = x.col(triangles(0, t)).cwiseMin(x.col(triangles(1, t))).cwiseMin(x.col(triangles(2, t)));
      hi[static_cast<size_t>(t)] = x.col(triangles(0, t)).cwiseMax(x.col(triangles(1, t))).cwiseMax(x.col(triangles(2, t)));
    }
    std::vector<std::pair<int, int>> out;
    for (const auto& pr : far_pairs) {
      const auto a = static_cast<size_t>(pr.first), b = static_cast<size_t>(pr.second);
      if ((lo[a].array() - cutoff > hi[b].array()).any() || (lo[b].array() - cutoff > hi[a].array()).any()) continue;
      out.push_back(pr);
    }
    return out;
  }

  /// Sum of squared residuals over every edge, every face steeper than min_normal_z and every
  /// pair closer than the clearance; +infinity if two triangles intersect or a face turns over
  /// (the solver never accepts such a step).
  double cost(const Positions& x) const {
    double s = 0.0;
    for (size_t e = 0; e < edges.size(); ++e) s += std::pow(edgeResidual(x, e), 2);
    for (int t = 0; t < triangles.cols(); ++t) {
      if (!(normalZ(x, t) > 0.0)) return std::numeric_limits<double>::infinity();
      s += std::pow(normalResidual(x, t), 2) + std::pow(stretchResidual(x, t), 2);
    }
    if (!use_clearance) return s;
    for (const auto& pr : nearPairs(x, clearance)) {
      const double d = distance(x, pr);
      if (!(d > 0.0)) return std::numeric_limits<double>::infinity();
      s += std::pow(clearanceResidual(d), 2);
    }
    return s;
  }
};

PleatProblem pleatProblem(const MemberParams& m, const FoldOptions& o, double r_max, double z_min, double z_max) {
  const MemberGeometry g = lensUnstressed(m, Placement{});
  const LensIndex ix{lensRingCount(m), ringNodeCount(m)};
  PleatProblem pb;
  pb.nr = ix.nr;
  pb.n = ix.n;
  pb.period = 2 * ix.n / m.fold.sides;
  pb.r_max = r_max;
  pb.z_min = z_min;
  pb.z_max = z_max;
  pb.clearance = m.fold.layer_clearance_m;
  pb.tension_weight = o.lens_pleat_tension_weight;
  pb.azimuth_slack = o.lens_pleat_azimuth_slack;
  pb.clearance_weight = o.lens_pleat_clearance_weight;
  pb.min_normal_z = o.lens_pleat_min_normal_z;
  pb.normal_weight = o.lens_pleat_clearance_weight;
  pb.rest = g.unstressed.leftCols(1 + ix.nr * ix.n);
  pb.triangles = g.triangles.leftCols(ix.reflectorTriangles());
  for (int j = 0; j < ix.n; ++j) {
    pb.azimuth.push_back(2.0 * kPi * j / ix.n);
  }
  pb.stretch_weight = o.lens_pleat_stretch_weight;
  for (int t = 0; t < pb.triangles.cols(); ++t) {
    const Vec3 a = pb.rest.col(pb.triangles(0, t)), e1 = pb.rest.col(pb.triangles(1, t)) - a, e2 = pb.rest.col(pb.triangles(2, t)) - a;
    Eigen::Matrix2d g;
    g << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
    pb.rest_metric_inverse.push_back(g.inverse());
  }
  const Eigen::Matrix2Xi edges = uniqueEdges(pb.triangles);
  for (int e = 0; e < edges.cols(); ++e) {
    pb.edges.emplace_back(edges(0, e), edges(1, e));
    pb.rest_length2.push_back((pb.rest.col(edges(0, e)) - pb.rest.col(edges(1, e))).squaredNorm());
  }
  const int nt = static_cast<int>(pb.triangles.cols());
  for (int a = 0; a < nt; ++a) {
    for (int b = a + 1; b < nt; ++b) {
      bool shared = false;
      for (int i = 0; i < 3 && !shared; ++i) {
        for (int j = 0; j < 3; ++j) shared = shared || pb.triangles(i, a) == pb.triangles(j, b);
      }
      if (!shared) pb.far_pairs.emplace_back(a, b);
    }
  }
  return pb;
}

/// The accordion the solver starts from, free of intersections by construction:
/// - Pleats: in every period the class-0 nodes are the polygon's inner vertices, the class
///   period/2 nodes its outer ones, the classes between on the straight side. Each ring's side
///   keeps its unstressed length, and the rim's outer vertices are at r_max.
/// - Nesting: the inner vertices grow linearly from the axis to the rim's, so every ring's
///   polygon lies outside the one before it at every azimuth.
/// - Meridional fold: the rings alternate top / bottom (ring 1 at the top, the apex at the
///   bottom), each class's height span set so that its meridional edges keep their length.
/// Every wedge between two meridian planes then holds one zigzag band whose folds are nested.
Eigen::VectorXd accordion(const PleatProblem& pb, double ring_spacing) {
  Eigen::VectorXd p(pb.numParams());
  const int half = pb.period / 2;
  const double vertex_angle = 2.0 * kPi * half / pb.n;
  auto side = [&](int i) { return 2.0 * half * ring_spacing * i * std::sin(kPi / pb.n); };
  // Rim: outer vertices at r_max, inner ones where the side fits (the smaller root).
  const double s_rim = side(pb.nr), rs = pb.r_max * std::sin(vertex_angle);
  const double r_in_rim = std::max(0.0, pb.r_max * std::cos(vertex_angle) - std::sqrt(std::max(0.0, s_rim * s_rim - rs * rs)));
  std::vector<double> r_in(static_cast<size_t>(pb.nr + 1), 0.0), r_out(static_cast<size_t>(pb.nr + 1), 0.0);
  for (int i = 1; i <= pb.nr; ++i) {
    const double ri = r_in_rim * i / pb.nr, s = side(i), q = ri * std::sin(vertex_angle);
    r_in[static_cast<size_t>(i)] = ri;
    r_out[static_cast<size_t>(i)] = std::min(pb.r_max, ri * std::cos(vertex_angle) + std::sqrt(std::max(0.0, s * s - q * q)));
  }
  const double span = pb.z_max - pb.z_min, centre = 0.5 * (pb.z_max + pb.z_min);
  auto height = [&](const std::vector<double>& r, int i) {  // vertical span of the edge (i - 1, i)
    const double dr = r[static_cast<size_t>(i)] - r[static_cast<size_t>(i - 1)];
    return std::min(span, std::sqrt(std::max(0.0, ring_spacing * ring_spacing - dr * dr)));
  };
  const double h_in = height(r_in, 1);
  p[0] = centre - 0.5 * h_in;
  for (int i = 1; i <= pb.nr; ++i) {
    const double sign = i % 2 == 1 ? 1.0 : -1.0;
    const double z_in = centre + sign * 0.5 * height(r_in, std::max(1, i)), z_out = centre + sign * 0.5 * height(r_out, std::max(2, i));
    for (int c = 0; c < pb.period; ++c) {
      const double t = c <= half ? static_cast<double>(c) / half : static_cast<double>(pb.period - c) / half;
      p[pb.radiusParam(i, c)] = (1.0 - t) * r_in[static_cast<size_t>(i)] + t * r_out[static_cast<size_t>(i)];
      p[pb.radiusParam(i, c) + 1] = (1.0 - t) * z_in + t * z_out;
      p[pb.radiusParam(i, c) + 2] = 0.0;
    }
  }
  pb.clamp(p);
  return p;
}

/// Levenberg-Marquardt on the edge-strain and clearance residuals, the Jacobian by forward
/// differences over the residuals each unknown touches (its nodes' edges and near pairs).
Eigen::VectorXd solvePleat(const PleatProblem& pb, Eigen::VectorXd p, int max_iterations) {
  const int np = pb.numParams();
  // For each unknown, the residuals (edges, faces, pairs) whose nodes it moves, in increasing
  // order and once each.
  auto byUnknown = [&](int count, const auto& nodesOf) {
    std::vector<std::vector<int>> of(static_cast<size_t>(np));
    for (int item = 0; item < count; ++item) {
      for (int node : nodesOf(item)) {
        const int k = pb.nodeParam(node);
        for (int q = k; q < k + pb.paramCount(k); ++q) of[static_cast<size_t>(q)].push_back(item);
      }
    }
    for (auto& list : of) list.erase(std::unique(list.begin(), list.end()), list.end());  // pushed in item order
    return of;
  };
  const int ne = static_cast<int>(pb.edges.size());
  const int nn = static_cast<int>(pb.triangles.cols());
  const auto triangleNodes = [&](int t) { return std::array<int, 3>{pb.triangles(0, t), pb.triangles(1, t), pb.triangles(2, t)}; };
  const std::vector<std::vector<int>> edges_of = byUnknown(ne, [&](int e) {
    return std::array<int, 2>{pb.edges[static_cast<size_t>(e)].first, pb.edges[static_cast<size_t>(e)].second};
  });
  const std::vector<std::vector<int>> tris_of = byUnknown(nn, triangleNodes);
  Positions x = pb.place(p);
  double cost = pb.cost(x);
  double lambda = 1e-3;
  const double step = 1e-7;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    // The pairs whose residual or its difference quotient can be non-zero: closer than the
    // clearance plus what a step of `step` moves a node (at most step x r_max < 1e-6 m). The
    // others' rows of the Jacobian are exactly zero, so leaving them out changes nothing.
    std::vector<std::pair<int, int>> active;
    if (pb.use_clearance) {
      for (const auto& pr : pb.nearPairs(x, pb.clearance + 1e-6)) {
        if (pb.distance(x, pr) < pb.clearance + 1e-6) active.push_back(pr);
      }
    }
    const int na = static_cast<int>(active.size());
    const std::vector<std::vector<int>> pairs_of = byUnknown(na, [&](int q) {
      const std::array<int, 3> a = triangleNodes(active[static_cast<size_t>(q)].first), b = triangleNodes(active[static_cast<size_t>(q)].second);
      return std::array<int, 6>{a[0], a[1], a[2], b[0], b[1], b[2]};
    });
    Eigen::VectorXd r(ne + na + 2 * nn);
    for (int e = 0; e < ne; ++e) r[e] = pb.edgeResidual(x, static_cast<size_t>(e));
    for (int q = 0; q < na; ++q) r[ne + q] = pb.pairResidual(x, active[static_cast<size_t>(q)]);
    for (int t = 0; t < nn; ++t) r[ne + na + t] = pb.normalResidual(x, t);
    for (int t = 0; t < nn; ++t) r[ne + na + nn + t] = pb.stretchResidual(x, t);
    Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(r.size(), np);
    for (int k = 0; k < np; ++k) {
      Eigen::VectorXd pk = p;
      pk[k] += step;
      const Positions xk = pb.place(pk);
      for (int e : edges_of[static_cast<size_t>(k)]) jac(e, k) = (pb.edgeResidual(xk, static_cast<size_t>(e)) - r[e]) / step;
      for (int q : pairs_of[static_cast<size_t>(k)]) {
        jac(ne + q, k) = (pb.pairResidual(xk, active[static_cast<size_t>(q)]) - r[ne + q]) / step;
      }
      for (int t : tris_of[static_cast<size_t>(k)]) {
        jac(ne + na + t, k) = (pb.normalResidual(xk, t) - r[ne + na + t]) / step;
        jac(ne + na + nn + t, k) = (pb.stretchResidual(xk, t) - r[ne + na + nn + t]) / step;
      }
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * r;
    bool improved = false;
    while (lambda < 1e10) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      Eigen::VectorXd trial = p - a.ldlt().solve(g);
      pb.clamp(trial);
      const Positions xt = pb.place(trial);
      const double ct = pb.cost(xt);
      if (ct < cost) {
        improved = cost - ct > 1e-13 * cost;
        p = trial;
        x = xt;
        cost = ct;
        lambda = std::max(1e-9, lambda / 3.0);
        break;
      }
      lambda *= 4.0;
    }
    if (!improved) break;
  }
  return p;
}

}  // namespace

void pleatLens(const MemberParams& m, const FoldOptions& o, const Placement& p, MemberGeometry& g) {
  const LensIndex ix{lensRingCount(m), ringNodeCount(m)};
  const double fr = m.fold.fold_ratio;
  if (!(fr > 0.0 && fr <= 1.0)) throw ConfigError(m.name + ".fold.fold_ratio", toText(fr), "a value in (0, 1]");
  const int sides = m.fold.sides;
  if (!pleatSidesValid(sides, ix.n)) {
    throw ConfigError(m.name + ".fold.sides", toText(sides),
                      "an even number >= 4 dividing 2 x the ring's " + toText(ix.n) + " nodes (nodes_per_ring x refinement), at most " +
                          toText(ix.n));
  }
  const double offset = m.fold.canopy_offset_m;
  if (!(offset > 0.0)) throw ConfigError(m.name + ".fold.canopy_offset_m", toText(offset), "a positive value [m]");
  if (!(m.fold.layer_clearance_m > 0.0)) {
    throw ConfigError(m.name + ".fold.layer_clearance_m", toText(m.fold.layer_clearance_m), "a positive clearance [m]");
  }
  // One dense Levenberg-Marquardt problem over every pair of reflector triangles: at refinement 2
  // (1,488 reflector triangles) 20 s with sides = nodes per ring, 76 s with 24 sides; at 4 it
  // would take hours, so larger meshes are refused with the alternatives named.
  // The mesh's size is the refinement's; the unknowns, for a given mesh, are the pleat's (fewer
  // sides, longer periods, more unknowns), so each limit names its own key.
  const int unknowns = pleatUnknowns(sides, ix.nr, ix.n), reflector_triangles = ix.reflectorTriangles();
  if (reflector_triangles > kPleatMaxReflectorTriangles) {
    throw ConfigError(m.name + ".refinement", toText(m.refinement),
                      "a lens_pleat mesh of at most " + toText(kPleatMaxReflectorTriangles) + " reflector triangles (here " +
                          toText(reflector_triangles) + "; refinement <= 2, or fold.pattern lens_fold)");
  }
  if (unknowns > kPleatMaxUnknowns) {
    int fewest = 0;  // the fewest valid sides within the limit (sides = n always is: 1 + 6 nr)
    for (int s = 4; s <= ix.n && fewest == 0; ++s) {
      if (pleatSidesValid(s, ix.n) && pleatUnknowns(s, ix.nr, ix.n) <= kPleatMaxUnknowns) fewest = s;
    }
    throw ConfigError(m.name + ".fold.sides", toText(sides),
                      "at most " + toText(kPleatMaxUnknowns) + " lens_pleat unknowns (here " + toText(unknowns) +
                          "): sides >= " + toText(fewest) + " that divides 2 x " + toText(ix.n) + ", or fold.pattern lens_fold");
  }
  const double a = 0.5 * m.aperture_m;
  const double height = m.fold.max_height_m > 0.0 ? m.fold.max_height_m : o.lens_max_height_m;
  if (!(height > 2.0 * offset)) {
    throw ConfigError(m.name + ".fold.max_height_m", toText(height), "a height budget [m] above 2 x canopy_offset_m (" + toText(2.0 * offset) + ")");
  }
  // The reflector within [-height/2 + offset, height/2]: its canopy is translated `offset` down.
  const PleatProblem pb = pleatProblem(m, o, fr * a, -0.5 * height + offset, 0.5 * height);
  // From the nested accordion (free of intersection, a graph over the rim plane), never accepting
  // a step that makes two triangles intersect or a face turn over.
  const Eigen::VectorXd start = accordion(pb, a / ix.nr);
  if (!std::isfinite(pb.cost(pb.place(start)))) {
    throw ConfigError(m.name + ".fold", "fold_ratio " + toText(fr) + ", sides " + toText(sides) + ", max_height_m " + toText(height),
                      "a lens_pleat envelope whose nested accordion is free of intersection (raise fold_ratio or max_height_m, "
                      "or use sides = nodes_per_ring)");
  }
  // Presolve with soft weights and no clearance barrier (stretch lens_pleat_presolve_tension_weight
  // x shortening, the face-tilt barrier unnormalised): the stiff barriers of the solve proper
  // hold Levenberg-Marquardt in the accordion's neighbourhood (RMS 17 %, max 46 % at the
  // antenna's fold, against 10.6 % / 16.2 % from the presolve). Its result is kept only if the
  // solve proper can start from it (no two triangles intersect, no face turned over).
  Eigen::VectorXd solution = start;
  {
    PleatProblem soft = pb;
    soft.use_clearance = false;
    soft.tension_weight = o.lens_pleat_presolve_tension_weight;
    soft.normal_weight = o.lens_pleat_presolve_normal_weight * soft.min_normal_z;
    const Eigen::VectorXd presolved = solvePleat(soft, start, o.lens_pleat_presolve_iterations);
    if (std::isfinite(pb.cost(pb.place(presolved)))) solution = presolved;
  }
  solution = solvePleat(pb, solution, o.lens_pleat_max_iterations);
  // The mesh itself is solved (refined meshes too: mapped onto a coarse fold, the affine maps of
  // its shortened triangles stretched other directions, by up to 20 % at refinement 2).
  const Positions x = pb.place(solution);
  for (int i = 0; i <= ix.nr; ++i) {
    for (int j = 0; j < (i == 0 ? 1 : ix.n); ++j) g.folded.col(ix.reflector(i, j)) = p.toGlobal(x.col(ix.reflector(i, j)));
  }
  // (1) the canopy nested under the reflector by translation along the axis (METHOD.md 1.3): the
  // reflector is a graph over the rim plane, so the translate never meets it.
  for (int i = 0; i < ix.nr; ++i) {
    for (int j = 0; j < (i == 0 ? 1 : ix.n); ++j) {
      g.folded.col(ix.canopy(i, j)) = p.toGlobal(x.col(ix.reflector(i, j)) - Vec3(0.0, 0.0, offset));
    }
  }
}

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
