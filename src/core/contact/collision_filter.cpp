#include "inflatable_deployment/core/contact/collision_filter.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "inflatable_deployment/core/contact/proximity.hpp"
#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

namespace {

/// Loops over fewer nodes than this run on one thread (as in contact_term.cpp).
constexpr int kParallelThreshold = 4096;
/// Boxes touch within this much [m] (round-off of the min / max of the swept corners).
constexpr double kBoxSlack = 1e-12;
/// An impulse leaves the node at the end of the step at delta = min(|h(t)|, h*) from the plane on
/// its side (at least kMinSeparationM): a node that came from beyond the penalty's reach stops at
/// its edge (where the penalty's potential is zero, so it takes over without a jump), one already
/// inside stays at its distance (no normal velocity left: perfectly inelastic). Measured: putting
/// every node back at h* gave a sheet shot at 40 m/s a rebound at 8 m/s and an 8.6 % energy
/// balance error (a node that started inside h* was thrown out); a fixed fraction inside the
/// reach (h*/4) made the validation tube's books 29 % off, the same pairs colliding step after
/// step; half the distance at t let a pressed node creep to the plane (h(t) halving every step,
/// down to 1e-15 m); a floor of h*/100 made a node squeezed between two layers 1e-9 m apart
/// unresolvable by impulses (the target beyond the other layer): 393 impulses and 4 impact-zone
/// nodes on the tube, against 131 and 0 without it.
constexpr double kMinSeparationM = 1e-12;
/// Round-off allowance of the reference-gap rejection in detect() [m].
constexpr double kGapSlackM = 1e-9;

}  // namespace

CollisionFilter::CollisionFilter(const Triangles& triangles, const Eigen::VectorXd& inverse_mass, double thickness_m,
                                 double cell_size_m, bool impact_zones)
    : triangles_(triangles),
      inverse_mass_(inverse_mass),
      thickness_(thickness_m),
      impact_zones_(impact_zones),
      num_nodes_(static_cast<int>(inverse_mass.size())),
      cell_size_(cell_size_m) {
  normal_start_.resize(3, triangles_.cols());
  normal_end_.resize(3, triangles_.cols());
  node_triangle_begin_.assign(static_cast<std::size_t>(num_nodes_) + 1, 0);
  for (int t = 0; t < triangles_.cols(); ++t)
    for (int v = 0; v < 3; ++v) ++node_triangle_begin_[static_cast<std::size_t>(triangles_(v, t)) + 1];
  for (std::size_t n = 0; n < static_cast<std::size_t>(num_nodes_); ++n) node_triangle_begin_[n + 1] += node_triangle_begin_[n];
  node_triangle_.resize(static_cast<std::size_t>(node_triangle_begin_.back()));
  {
    std::vector<int> at(node_triangle_begin_.begin(), node_triangle_begin_.end() - 1);
    for (int t = 0; t < triangles_.cols(); ++t)
      for (int v = 0; v < 3; ++v) node_triangle_[static_cast<std::size_t>(at[static_cast<std::size_t>(triangles_(v, t))]++)] = t;
  }
  scratch_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
}

CollisionFilter::Collision CollisionFilter::makeCollision(const Positions& x, int a, int t) const {
  Collision c;
  c.node = a;
  c.triangle = t;
  NodeTriangleProximity p;
  if (nodeTriangleProximity(x.col(a), x.col(triangles_(0, t)), x.col(triangles_(1, t)), x.col(triangles_(2, t)), p)) {
    c.start_distance = p.signed_distance;
    c.started_over_face = p.insideFootprint();
  }
  return c;
}

void CollisionFilter::detect(const Positions& x, const Positions& xn, ProximityList& list) {
  // Valid for x and the current x_next (impulses may have moved nodes since the last call).
  list.ensure(x, &xn, 0.0);
  near_holds_ = true;
  const int num_triangles = static_cast<int>(triangles_.cols());
  // How far each node and each triangle has moved from the list's reference over the step: a
  // pair farther apart at the reference than both together can have moved cannot touch during
  // the step (ProximityList::referenceGap()), and is not tested. Measured on the antenna's lens
  // draw-out: the side test of passesThrough() took 20 % of the run over every listed pair.
  if (moved_.size() != static_cast<std::size_t>(num_nodes_) || moved_triangle_.size() != static_cast<std::size_t>(num_triangles)) {
    moved_.resize(static_cast<std::size_t>(num_nodes_));
    moved_triangle_.resize(static_cast<std::size_t>(num_triangles));
    ++growths_;
  }
  const Positions& ref = list.reference();
  for (int n = 0; n < num_nodes_; ++n) {
    moved_[static_cast<std::size_t>(n)] = std::sqrt(std::max((x.col(n) - ref.col(n)).squaredNorm(), (xn.col(n) - ref.col(n)).squaredNorm()));
  }
  // The triangles of the near list only: no other is read below (testCandidates() takes its
  // start normals afresh).
  for (int t : list.nearTriangles()) {
    const int i = triangles_(0, t), j = triangles_(1, t), k = triangles_(2, t);
    normal_start_.col(t) = (x.col(j) - x.col(i)).cross(x.col(k) - x.col(i));
    normal_end_.col(t) = (xn.col(j) - xn.col(i)).cross(xn.col(k) - xn.col(i));
    moved_triangle_[static_cast<std::size_t>(t)] =
        std::max({moved_[static_cast<std::size_t>(i)], moved_[static_cast<std::size_t>(j)], moved_[static_cast<std::size_t>(k)]});
  }
  const std::size_t parts = static_cast<std::size_t>(maxRangeParts());
  if (scratch_.size() < parts) {
    scratch_.resize(parts);
    ++growths_;
  }
  for (ThreadScratch& s : scratch_) s.collisions.clear();
  // One contiguous node range per part: the lists concatenated in part order are in node
  // order, for any split. Not shared with the step's helper thread (parallel.hpp): over the
  // antenna's first 0.5 s the filter took 3.88 s with the detection split at the near list's
  // middle entry against 3.45 s on the caller alone (the list's rebuilds shared in both). Most
  // pairs fail the gap test in a few nanoseconds, and the helper first had to fetch the node
  // and triangle arrays this thread had just written.
  parallelRanges(num_nodes_, num_nodes_ >= kParallelThreshold, false, [&](int begin, int end, int part) {
    ThreadScratch& s = scratch_[static_cast<std::size_t>(part)];
    // The per-entry arrays in the body's own locals: captured by reference, they were reloaded
    // through the closure at every entry (push_back might have changed them, for the compiler).
    const char* const kind = list.nearKindData();
    const int* const entry_triangle = list.nearTriangleData();
    const double* const gap = list.nearReferenceGapData();
    const double* const moved = moved_.data();
    const double* const moved_triangle = moved_triangle_.data();
    for (int a = begin; a < end; ++a) {
      const double moved_a = moved[a];
      // The near list: every pair of the list that can touch during the step, in the list's
      // order (proximity_list.hpp).
      const int end = list.nearEnd(a);
      for (int e = list.nearBegin(a); e < end; ++e) {
        // A fold-over (across one edge of the node's own triangles) or a crease pair, left to
        // the penalty (counted by ContactTerm), see collision_filter.hpp.
        if (kind[e] != 0) continue;
        const int t = entry_triangle[e];
        if (gap[e] > moved_a + moved_triangle[t] + kGapSlackM) continue;
        if (passesThrough(x, xn, a, t, normal_start_.col(t), normal_end_.col(t))) s.collisions.push_back(makeCollision(x, a, t));
      }
    }
  });
  found_.clear();
  const std::size_t capacity = found_.capacity();
  for (const ThreadScratch& s : scratch_) found_.insert(found_.end(), s.collisions.begin(), s.collisions.end());
  if (found_.capacity() != capacity) ++growths_;
}

void CollisionFilter::testCandidates(const Positions& x, const Positions& xn, const ProximityList& list) {
  // The pairs with a moved node: the entries of each moved node and those of each triangle with a
  // moved vertex, each once, tested in entry order (node order, triangles ascending), the order a
  // scan of the whole list would take. (The scan of the whole list per pass took 10 % of the
  // antenna's run over its lens hoist and draw-out.)
  // The near list's entries if it still holds x_next. Since detect() made it valid, only the
  // nodes marked dirty by this pass or an earlier one have moved; while each of them stays within
  // half its skin of x_near (checked as they move, and latched once one leaves), every pair that
  // can touch during the step is in it (proximity_list.hpp), in the list's order: the same
  // collisions, found in the same order, as from the list's entries. Otherwise the list's.
  const Positions& near_reference = list.nearReference();
  const double near_limit = 0.25 * list.nearSkin() * list.nearSkin();
  for (int n = 0; n < num_nodes_ && near_holds_; ++n) {
    if (dirty_[static_cast<std::size_t>(n)] && !((xn.col(n) - near_reference.col(n)).squaredNorm() <= near_limit)) near_holds_ = false;
  }
  const bool near = near_holds_;
  const int entries = near ? list.nearSize() : list.size();
  const int* const entry_triangle = near ? list.nearTriangleData() : list.triangleData();
  const char* const kind = near ? list.nearKindData() : list.kindData();
  const std::vector<int>& by_triangle = near ? list.nearEntriesOfTriangle() : list.entriesOfTriangle();
  auto nodeBegin = [&](int a) { return near ? list.nearBegin(a) : list.begin(a); };
  auto triangleBegin = [&](int t) { return near ? list.nearTriangleBegin(t) : list.triangleBegin(t); };
  found_.clear();
  const std::size_t capacity = found_.capacity();
  if (entry_stamp_.size() < static_cast<std::size_t>(entries)) {
    entry_stamp_.assign(static_cast<std::size_t>(entries) + static_cast<std::size_t>(entries) / 4 + 16, 0);
    stamp_ = 0;
    ++growths_;
  }
  if (++stamp_ == 0) {  // wrapped: start the stamps afresh
    std::fill(entry_stamp_.begin(), entry_stamp_.end(), 0);
    stamp_ = 1;
  }
  const std::size_t candidates_capacity = candidates_.capacity();
  candidates_.clear();
  auto take = [&](int e) {
    unsigned& s = entry_stamp_[static_cast<std::size_t>(e)];
    if (s == stamp_) return;
    s = stamp_;
    candidates_.push_back(e);
  };
  for (int n = 0; n < num_nodes_; ++n) {
    if (!dirty_[static_cast<std::size_t>(n)]) continue;
    for (int e = nodeBegin(n); e < nodeBegin(n + 1); ++e) take(e);
    for (int q = node_triangle_begin_[static_cast<std::size_t>(n)]; q < node_triangle_begin_[static_cast<std::size_t>(n) + 1]; ++q) {
      const int t = node_triangle_[static_cast<std::size_t>(q)];
      for (int r = triangleBegin(t); r < triangleBegin(t + 1); ++r) take(by_triangle[static_cast<std::size_t>(r)]);
    }
  }
  std::sort(candidates_.begin(), candidates_.end());
  if (candidates_.capacity() != candidates_capacity) ++growths_;
  int a = 0;
  for (int e : candidates_) {
    if (kind[e] != 0) continue;  // ProximityList::penaltyOnly
    while (nodeBegin(a + 1) <= e) ++a;  // the entry's node
    const int t = entry_triangle[e];
    const int i = triangles_(0, t), j = triangles_(1, t), k = triangles_(2, t);
    // Both normals afresh: x_next has moved since the detection, and the detection kept the
    // normals of the near list's triangles only (the same expressions: the same values there).
    const Vec3 n0 = (x.col(j) - x.col(i)).cross(x.col(k) - x.col(i));
    const Vec3 n1 = (xn.col(j) - xn.col(i)).cross(xn.col(k) - xn.col(i));
    if (passesThrough(x, xn, a, t, n0, n1)) found_.push_back(makeCollision(x, a, t));
  }
  if (found_.capacity() != capacity) ++growths_;
}

bool CollisionFilter::passesThrough(const Positions& x, const Positions& xn, int a, int t, const Vec3& n0, const Vec3& n1) const {
  const int i = triangles_(0, t), j = triangles_(1, t), k = triangles_(2, t);
  // Side at both ends (each with its own normal): no change of side, no crossing.
  const double h0 = n0.dot(x.col(a) - x.col(i)), h1 = n1.dot(xn.col(a) - xn.col(i));
  if (!(h0 != 0.0) || (h0 > 0.0 && h1 > 0.0) || (h0 < 0.0 && h1 < 0.0)) return false;
  return nodeCrossesTriangle(x.col(a), x.col(i), x.col(j), x.col(k), xn.col(a), xn.col(i), xn.col(j), xn.col(k), 0.0);
}

bool CollisionFilter::impulse(const Collision& c, Positions& xn) const {
  const int a = c.node, i = triangles_(0, c.triangle), j = triangles_(1, c.triangle), k = triangles_(2, c.triangle);
  NodeTriangleProximity p;
  if (!nodeTriangleProximity(xn.col(a), xn.col(i), xn.col(j), xn.col(k), p)) return false;
  const double side = c.start_distance > 0.0 ? 1.0 : -1.0;
  // Over the face at t: stay at that distance (within h*); a node that came round an edge (its
  // plane distance at t says nothing of its distance to the triangle) stops at h*.
  const double delta = c.started_over_face ? std::max(kMinSeparationM, std::min(std::abs(c.start_distance), thickness_))
                                           : thickness_;
  if (side * p.signed_distance >= delta) return false;  // already put back by an earlier impulse
  double w[3] = {std::max(0.0, p.weight_i), std::max(0.0, p.weight_j), std::max(0.0, p.weight_k)};
  const double sum = w[0] + w[1] + w[2];
  if (!(sum > 0.0)) return false;
  for (double& v : w) v /= sum;
  const int corner[3] = {i, j, k};
  double resistance = inverse_mass_[a];
  for (int v = 0; v < 3; ++v) resistance += w[v] * w[v] * inverse_mass_[corner[v]];
  if (!(resistance > 0.0)) return false;  // every node of the pair is immovable: the zones decide
  const double lambda = (side * delta - p.signed_distance) / resistance;
  xn.col(a) += inverse_mass_[a] * lambda * p.normal;
  for (int v = 0; v < 3; ++v) xn.col(corner[v]) -= w[v] * inverse_mass_[corner[v]] * lambda * p.normal;
  return true;
}

int CollisionFilter::findZone(int n) {
  while (zone_parent_[static_cast<std::size_t>(n)] != n) {
    zone_parent_[static_cast<std::size_t>(n)] = zone_parent_[static_cast<std::size_t>(zone_parent_[static_cast<std::size_t>(n)])];
    n = zone_parent_[static_cast<std::size_t>(n)];
  }
  return n;
}

int CollisionFilter::zonePass(const Positions& x, Positions& xn, bool* grew) {
  // Merge the nodes of every pair still colliding into zones.
  *grew = false;
  for (const Collision& c : found_) {
    const int nodes[4] = {c.node, triangles_(0, c.triangle), triangles_(1, c.triangle), triangles_(2, c.triangle)};
    for (int n : nodes) {
      if (!in_zone_[static_cast<std::size_t>(n)]) *grew = true;
      in_zone_[static_cast<std::size_t>(n)] = 1;
    }
    for (int m = 1; m < 4; ++m) {
      const int r0 = findZone(nodes[0]), r1 = findZone(nodes[m]);
      if (r0 != r1) {
        zone_parent_[static_cast<std::size_t>(std::max(r0, r1))] = std::min(r0, r1);
        *grew = true;
      }
    }
  }
  // Rigid translation of each zone: the mass-weighted mean displacement, or that of its first
  // immovable node.
  std::fill(zone_mass_.begin(), zone_mass_.end(), 0.0);
  std::fill(zone_displacement_.begin(), zone_displacement_.end(), 0.0);
  std::fill(zone_pinned_.begin(), zone_pinned_.end(), 0);
  for (int n = 0; n < num_nodes_; ++n) {
    if (!in_zone_[static_cast<std::size_t>(n)]) continue;
    const std::size_t r = static_cast<std::size_t>(findZone(n));
    const Vec3 d = xn.col(n) - x.col(n);
    if (zone_pinned_[r]) continue;
    if (!(inverse_mass_[n] > 0.0)) {
      zone_pinned_[r] = 1;
      for (int q = 0; q < 3; ++q) zone_displacement_[3 * r + q] = d[q];
      continue;
    }
    const double m = 1.0 / inverse_mass_[n];
    zone_mass_[r] += m;
    for (int q = 0; q < 3; ++q) zone_displacement_[3 * r + q] += m * d[q];
  }
  int moved = 0;
  for (int n = 0; n < num_nodes_; ++n) {
    if (!in_zone_[static_cast<std::size_t>(n)] || !(inverse_mass_[n] > 0.0)) continue;
    const std::size_t r = static_cast<std::size_t>(findZone(n));
    const double scale = zone_pinned_[r] ? 1.0 : 1.0 / zone_mass_[r];
    for (int q = 0; q < 3; ++q) xn(q, n) = x(q, n) + scale * zone_displacement_[3 * r + q];
    ++moved;
  }
  return moved;
}

CollisionFilterReport CollisionFilter::apply(const Positions& x, Positions& xn) {
  if (!own_list_) {  // a filter on its own (ContactTerm's shares the penalty's list instead)
    neighbours_ = std::make_unique<NodeNeighbours>(triangles_, num_nodes_);
    own_list_ = std::make_unique<ProximityList>(triangles_, *neighbours_, num_nodes_, 0.0, 0.0, cell_size_, 0.5 * cell_size_);
    ++growths_;
  }
  return apply(x, xn, *own_list_);
}

CollisionFilterReport CollisionFilter::apply(const Positions& x, Positions& xn, ProximityList& list) {
  if (list.numNodes() != num_nodes_) throw std::logic_error("CollisionFilter: the proximity list has another node count");
  CollisionFilterReport report;
  if (triangles_.cols() == 0 || num_nodes_ == 0) return report;
  if (dirty_.size() != static_cast<std::size_t>(num_nodes_)) {
    dirty_.assign(static_cast<std::size_t>(num_nodes_), 0);
    ++growths_;
  }
  bool zones_ready = false;
  for (int round = 0; round < kMaxRounds; ++round) {
    detect(x, xn, list);
    ++report.passes;
    if (found_.empty()) return report;
    if (report.first_node < 0) report.first_node = found_.front().node;
    // Impulses, then only the candidate pairs with a node moved by them, until none collides.
    for (int pass = 0; pass < kMaxImpulsePasses && !found_.empty(); ++pass) {
      std::fill(dirty_.begin(), dirty_.end(), 0);
      for (const Collision& c : found_) {
        // Dirty even if the impulse could not act (immovable nodes, a degenerate triangle): the
        // pair is then found again, and the impact zones get it.
        dirty_[static_cast<std::size_t>(c.node)] = 1;
        for (int v = 0; v < 3; ++v) dirty_[static_cast<std::size_t>(triangles_(v, c.triangle))] = 1;
        if (impulse(c, xn)) ++report.collisions;
      }
      testCandidates(x, xn, list);
      ++report.passes;
    }
    if (found_.empty()) continue;  // verify with a full detection
    if (!impact_zones_) {
      report.unresolved = static_cast<int>(found_.size());
      return report;
    }
    // Fallback: rigid impact zones, grown until nothing collides (each pass merges zones or adds
    // nodes, so at most num_nodes passes).
    if (!zones_ready) {
      if (zone_parent_.size() != static_cast<std::size_t>(num_nodes_)) {
        zone_parent_.resize(static_cast<std::size_t>(num_nodes_));
        zone_mass_.resize(static_cast<std::size_t>(num_nodes_));
        zone_displacement_.resize(3 * static_cast<std::size_t>(num_nodes_));
        zone_pinned_.resize(static_cast<std::size_t>(num_nodes_));
        in_zone_.resize(static_cast<std::size_t>(num_nodes_));
        ++growths_;
      }
      std::iota(zone_parent_.begin(), zone_parent_.end(), 0);
      std::fill(in_zone_.begin(), in_zone_.end(), 0);
      zones_ready = true;
    }
    // Each pass merges zones or adds nodes, or nothing changes any more (a zone holding two
    // immovable nodes that move differently cannot be made rigid): then give up.
    bool grew = true;
    while (!found_.empty() && grew) {
      report.zone_nodes = zonePass(x, xn, &grew);
      for (int n = 0; n < num_nodes_; ++n) dirty_[static_cast<std::size_t>(n)] = in_zone_[static_cast<std::size_t>(n)];
      testCandidates(x, xn, list);
      ++report.passes;
    }
    if (!found_.empty()) break;
  }
  // The last round's candidate passes are verified by one more full detection.
  if (found_.empty()) {
    detect(x, xn, list);
    ++report.passes;
    if (found_.empty()) return report;
  }
  report.resolved = false;
  return report;
}

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
