#include "inflatable_deployment/core/contact/proximity_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "inflatable_deployment/core/contact/proximity.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

namespace {
/// Loops over fewer nodes than this run on one thread (as in contact_term.cpp).
constexpr int kParallelThreshold = 4096;
/// List entries (a quarter of that in nodes for a rebuild's hash queries) from which a loop
/// shares its range with the step's helper thread (parallel.hpp: a hand-off costs well under a
/// microsecond).
constexpr int kHelperThreshold = 1024;
/// Growth of the reference boxes, in skins (see proximity_list.hpp: 1.3 s is needed).
constexpr double kBoxGrowthSkins = 1.5;

/// The entries [0, total) of a list grouped by triangle (a counting sort: ascending within each
/// triangle) into the CSR (begin, entry); returns how many of the two buffers grew.
int groupByTriangle(const std::vector<int>& triangle, std::size_t total, int num_triangles, std::vector<int>& begin,
                    std::vector<int>& entry) {
  int growths = 0;
  if (begin.size() != static_cast<std::size_t>(num_triangles) + 1) {
    begin.resize(static_cast<std::size_t>(num_triangles) + 1);
    ++growths;
  }
  if (entry.size() < total) {
    entry.resize(triangle.size());
    ++growths;
  }
  std::fill(begin.begin(), begin.end(), 0);
  for (std::size_t e = 0; e < total; ++e) ++begin[static_cast<std::size_t>(triangle[e]) + 1];
  for (std::size_t t = 0; t < static_cast<std::size_t>(num_triangles); ++t) begin[t + 1] += begin[t];
  for (std::size_t e = 0; e < total; ++e) {
    int& at = begin[static_cast<std::size_t>(triangle[e])];
    entry[static_cast<std::size_t>(at++)] = static_cast<int>(e);
  }
  for (std::size_t t = static_cast<std::size_t>(num_triangles); t > 0; --t) begin[t] = begin[t - 1];
  begin[0] = 0;
  return growths;
}
}  // namespace

ContactExclusions contactExclusions(const Assembly& assembly, const NodeNeighbours& neighbours) {
  const int num_nodes = assembly.numNodes();
  ContactExclusions e;
  if (!assembly.hinges.empty()) {
    e.creases.assign(static_cast<std::size_t>(num_nodes), -1);
    for (std::size_t h = 0; h < assembly.hinges.size(); ++h) {
      for (int n : assembly.hinges[h].ring) {
        if (n >= 0 && n < num_nodes && e.creases[static_cast<std::size_t>(n)] < 0) e.creases[static_cast<std::size_t>(n)] = static_cast<int>(h);
      }
    }
  }
  if (!assembly.ties.empty()) {
    e.joint.assign(static_cast<std::size_t>(num_nodes), -1);
    // Code 2 x joint + side of each tie's two ends, joints numbered in order of appearance.
    std::vector<std::string> joints;
    std::vector<int> code_a(assembly.ties.size());
    std::vector<double> reach;  // per joint: its longest tie [m]
    for (std::size_t t = 0; t < assembly.ties.size(); ++t) {
      const auto it = std::find(joints.begin(), joints.end(), assembly.ties[t].joint);
      code_a[t] = 2 * static_cast<int>(it - joints.begin());
      if (it == joints.end()) {
        joints.push_back(assembly.ties[t].joint);
        reach.push_back(0.0);
      }
      double& longest = reach[static_cast<std::size_t>(code_a[t] / 2)];
      longest = std::max(longest, assembly.ties[t].rest_length_m);
    }
    auto mark = [&](int n, int code) {
      if (n >= 0 && n < num_nodes && e.joint[static_cast<std::size_t>(n)] < 0) e.joint[static_cast<std::size_t>(n)] = code;
    };
    auto markNeighbours = [&](int n, int code) {
      if (n < 0 || n >= num_nodes) return;
      for (int q = neighbours.begin[static_cast<std::size_t>(n)]; q < neighbours.begin[static_cast<std::size_t>(n) + 1]; ++q) {
        mark(neighbours.nodes[static_cast<std::size_t>(q)], code);
      }
    };
    // The tied nodes first (both sides), then every node of a side's member within the joint's
    // longest tie of the other side's tied nodes (unstressed: a ring tied to one node reaches
    // around that node's section), then the neighbours of all of them: a tied node keeps its own side.
    for (std::size_t t = 0; t < assembly.ties.size(); ++t) {
      mark(assembly.ties[t].node_a, code_a[t]);
      mark(assembly.ties[t].node_b, code_a[t] + 1);
    }
    auto memberOf = [&](int n) {
      for (std::size_t m = 0; m < assembly.members.size(); ++m) {
        const MemberMesh& mm = assembly.members[m];
        if (n >= mm.first_node && n < mm.first_node + mm.num_nodes) return static_cast<int>(m);
      }
      return -1;
    };
    for (std::size_t t = 0; t < assembly.ties.size(); ++t) {
      const double joint_reach = reach[static_cast<std::size_t>(code_a[t] / 2)];
      for (int side = 0; side < 2; ++side) {
        const int own = side == 0 ? assembly.ties[t].node_a : assembly.ties[t].node_b;
        const int other = side == 0 ? assembly.ties[t].node_b : assembly.ties[t].node_a;
        const int member = memberOf(own);
        if (member < 0 || other < 0 || other >= num_nodes) continue;
        const MemberMesh& mm = assembly.members[static_cast<std::size_t>(member)];
        for (int n = mm.first_node; n < mm.first_node + mm.num_nodes; ++n) {
          if ((assembly.unstressed.col(n) - assembly.unstressed.col(other)).norm() <= joint_reach) mark(n, code_a[t] + side);
        }
      }
    }
    std::vector<int> region;
    for (int n = 0; n < num_nodes; ++n) {
      if (e.joint[static_cast<std::size_t>(n)] >= 0) region.push_back(n);
    }
    for (int n : region) markNeighbours(n, e.joint[static_cast<std::size_t>(n)]);
  }
  return e;
}

ProximityList::ProximityList(const Triangles& triangles, const NodeNeighbours& neighbours, int num_nodes, double reach_m,
                             double tolerance, double cell_size_m, double max_skin_m)
    : triangles_(triangles),
      neighbours_(neighbours),
      num_nodes_(num_nodes),
      reach_(reach_m),
      tolerance_(tolerance),
      max_skin_(max_skin_m),
      hash_(cell_size_m, static_cast<int>(triangles.cols())) {
  box_lower_.resize(3, triangles_.cols());
  box_upper_.resize(3, triangles_.cols());
  begin_.assign(static_cast<std::size_t>(num_nodes_) + 1, 0);
  scratch_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
}

void ProximityList::covers(const Positions& x, bool* list, bool* near) const {
  const double limit = 0.25 * skin_ * skin_;  // (s / 2)^2
  const double near_limit = 0.25 * near_skin_ * near_skin_;
  bool in_list = true, in_near = true;
  for (int n = 0; n < num_nodes_ && in_list; ++n) {
    if (!((x.col(n) - reference_.col(n)).squaredNorm() <= limit)) in_list = false;  // also NaN
    if (!((x.col(n) - near_reference_.col(n)).squaredNorm() <= near_limit)) in_near = false;
  }
  *list = in_list;
  *near = in_list && in_near;
}

bool ProximityList::ensure(const Positions& x, const Positions* x_next, double step_displacement_m) {
  double step = std::isfinite(step_displacement_m) ? std::max(0.0, step_displacement_m) : 0.0;
  if (x_next != nullptr) {
    double largest = 0.0;
    for (int n = 0; n < num_nodes_; ++n) largest = std::max(largest, (x_next->col(n) - x.col(n)).squaredNorm());
    if (std::isfinite(largest)) step = std::max(step, std::sqrt(largest));
  }
  // The recent largest step (decaying), for the skin a rebuild would choose now.
  recent_step_ = std::max(step, kRecentStepDecay * recent_step_);

  const double floor = kMinSkinFactor * std::max(reach_, 1e-9);
  const double wanted = std::max(floor, std::min(max_skin_, 2.0 * kStepsPerRebuild * recent_step_));
  const double near_wanted = std::max(floor, std::min(max_skin_, 2.0 * kNearStepsPerRebuild * recent_step_));
  // A skin left large by a violent phase is shrunk once the motion has calmed down.
  const bool oversized = skin_ > kShrinkRatio * wanted;
  bool list = false, near = false;
  if (valid_ && !oversized) {
    covers(x, &list, &near);
    if (list && x_next != nullptr) {
      bool list_next = false, near_next = false;
      covers(*x_next, &list_next, &near_next);
      list = list_next;
      near = near && near_next;
    }
  }
  // One step must fit inside either skin whatever the cap: x_next within s / 2 of x (with slack).
  // A near skin that would exceed the list's rebuilds both.
  const double near_skin = std::max(near_wanted, 2.5 * step);
  if (list) {
    if (near && !(near_skin_ > kShrinkRatio * near_wanted)) return false;
    if (near_skin <= skin_) {
      rebuildNear(x, near_skin);
      return false;
    }
  }
  rebuild(x, std::max(wanted, 2.5 * step));
  rebuildNear(x, std::min(skin_, near_skin));
  return true;
}

void ProximityList::rebuild(const Positions& x, double skin) {
  skin_ = skin;
  reference_ = x;  // same size every rebuild: no allocation once warm
  const int num_triangles = static_cast<int>(triangles_.cols());
  const double growth = kBoxGrowthSkins * skin;
  for (int t = 0; t < num_triangles; ++t) {
    Vec3 lower, upper;
    footprintBox(x.col(triangles_(0, t)), x.col(triangles_(1, t)), x.col(triangles_(2, t)), reach_ + growth, tolerance_,
                 lower, upper);
    box_lower_.col(t) = lower;
    box_upper_.col(t) = upper;
  }
  hash_.build(box_lower_, box_upper_, num_triangles);
  {
    // Budget of the pairs: each node meets at most the boxes of its cell's bucket. Per pair: the
    // scratch (node, triangle), the list (triangle, kind, gap) and the near list's copy.
    constexpr double kBytesPerPair = 2 * (sizeof(int) + sizeof(int) + sizeof(char) + sizeof(double));
    double bound = 0.0;
    for (int a = 0; a < num_nodes_; ++a) bound += static_cast<double>(hash_.bucketSizeAt(x.col(a)));
    if (bound * kBytesPerPair > pair_budget_bytes_) {
      throw NumericalError("contact: the proximity list could take " + toText(bound) + " node-triangle pairs (" +
                           toText(bound * kBytesPerPair / 1e6) + " MB), above contact.memory_budget_mb = " +
                           toText(pair_budget_bytes_ / 1e6) + " MB (the mesh has blown up, or the budget is too small for it)");
    }
  }

  const std::size_t parts = static_cast<std::size_t>(maxRangeParts());
  if (scratch_.size() < parts) {
    scratch_.resize(parts);
    ++growths_;
  }
  for (ThreadScratch& s : scratch_) {
    s.node.clear();
    s.triangle.clear();
  }
  // One contiguous node range per part: concatenated in part order, the lists are in node
  // order (and the hash gives each cell's boxes in increasing order), for any split. The split
  // with the helper: where the last list had half its entries.
  const int split = splitByEntries(begin_.data(), num_nodes_);
  parallelRanges(num_nodes_, num_nodes_ >= kParallelThreshold, num_nodes_ >= kHelperThreshold / 4, [&](int first, int last, int part) {
    ThreadScratch& s = scratch_[static_cast<std::size_t>(part)];
    for (int a = first; a < last; ++a) {
      const Vec3 x_a = x.col(a);
      hash_.forEachBoxAt(x_a, [&](int t) {
        const int i = triangles_(0, t), j = triangles_(1, t), k = triangles_(2, t);
        if (i == a || j == a || k == a) return;
        if (!exclusions_.empty() && exclusions_.excludes(a, i, j, k)) return;
        if (outsideBox(x_a, box_lower_.col(t), box_upper_.col(t))) return;
        s.node.push_back(a);
        s.triangle.push_back(t);
      });
    }
  }, split);
  std::size_t total = 0;
  for (const ThreadScratch& s : scratch_) total += s.node.size();
  if (triangle_.size() < total) {
    triangle_.resize(total + total / 4 + 16);
    kind_.resize(triangle_.size());
    gap_.resize(triangle_.size());
    ++growths_;
  }
  std::fill(begin_.begin(), begin_.end(), 0);
  std::size_t slot = 0;
  for (const ThreadScratch& s : scratch_) {
    for (std::size_t q = 0; q < s.node.size(); ++q, ++slot) {
      const int a = s.node[q], t = s.triangle[q];
      ++begin_[static_cast<std::size_t>(a) + 1];
      triangle_[slot] = t;
      const int i = triangles_(0, t), j = triangles_(1, t), k = triangles_(2, t);
      kind_[slot] = neighbours_.acrossOneEdge(a, i, j, k) ? kFoldOverPair : (exclusions_.crease(a, i, j, k) ? kCreasePair : 0);
      const Vec3 lower = x.col(i).cwiseMin(x.col(j)).cwiseMin(x.col(k)), upper = x.col(i).cwiseMax(x.col(j)).cwiseMax(x.col(k));
      gap_[slot] = (lower - x.col(a)).cwiseMax(x.col(a) - upper).cwiseMax(0.0).norm();
    }
  }
  for (std::size_t n = 0; n < static_cast<std::size_t>(num_nodes_); ++n) begin_[n + 1] += begin_[n];
  // The entries by triangle.
  growths_ += groupByTriangle(triangle_, total, num_triangles, triangle_begin_, triangle_entry_);
  valid_ = true;
  ++rebuilds_;
}

void ProximityList::rebuildNear(const Positions& x, double skin) {
  near_skin_ = skin;
  near_reference_ = x;  // same size every rebuild: no allocation once warm
  const int num_triangles = static_cast<int>(triangles_.cols());
  const double growth = kBoxGrowthSkins * skin;
  // The list's boxes are scratch between rebuilds: the near boxes in them; and each triangle's
  // plane (unit normal, offset; NaN if degenerate, which keeps every pair of it).
  if (near_plane_.cols() != num_triangles) {
    near_plane_.resize(4, num_triangles);
    ++growths_;
  }
  parallelFor(num_triangles, num_triangles >= kParallelThreshold, [&](int t) {
    const Vec3 a = x.col(triangles_(0, t)), b = x.col(triangles_(1, t)), c = x.col(triangles_(2, t));
    Vec3 lower, upper;
    footprintBox(a, b, c, reach_ + growth, tolerance_, lower, upper);
    box_lower_.col(t) = lower;
    box_upper_.col(t) = upper;
    const Vec3 area_normal = (b - a).cross(c - a);
    const Vec3 normal = area_normal / area_normal.norm();
    near_plane_.col(t) << normal, normal.dot(a);
  });
  // A pair farther than the reach + 1.5 s_n from the triangle's plane is farther than that from
  // its footprint (the triangle grown to barycentric weights >= -tolerance): while each node stays
  // within s_n / 2 of x_near the footprint's corners move by (1 + 4 tolerance) s_n / 2, so the
  // pair stays out of the penalty's reach and cannot touch (the filter). 1.5 > 1 + 2 tolerance
  // for tolerance <= 0.15 (the margin is far above round-off).
  // The offset form n . x_a - n . x_i is within 16 eps max |x|_1 of n . (x_a - x_i)
  // (ContactTerm::updateBoxes): widened by that too.
  double largest = 0.0;
  for (int n = 0; n < num_nodes_; ++n) largest = std::max(largest, x.col(n).lpNorm<1>());
  const double plane_reach = reach_ + growth + 16.0 * std::numeric_limits<double>::epsilon() * largest;
  const std::size_t total = static_cast<std::size_t>(size());
  if (near_flag_.size() < total) {
    near_flag_.resize(triangle_.size());
    near_triangle_.resize(triangle_.size());
    near_gap_.resize(triangle_.size());
    near_kind_.resize(triangle_.size());
    ++growths_;
  }
  if (near_begin_.size() != static_cast<std::size_t>(num_nodes_) + 1) {
    near_begin_.assign(static_cast<std::size_t>(num_nodes_) + 1, 0);
    ++growths_;
  }
  // Which entries are near, per node in parallel; then the counts, their prefix sum and the
  // compaction in entry order.
  // (Node ranges split with the helper where the list has half its entries.)
  const bool share = static_cast<int>(total) >= kHelperThreshold;
  const int split = splitByEntries(begin_.data(), num_nodes_);
  parallelRanges(num_nodes_, num_nodes_ >= kParallelThreshold, share, [&](int first, int last, int) {
    for (int a = first; a < last; ++a) {
      const Vec3 x_a = x.col(a);
      int count = 0;
      for (int e = begin(a); e < end(a); ++e) {
        const int t = triangle_[static_cast<std::size_t>(e)];
        const bool inside = !(std::abs(near_plane_.col(t).head<3>().dot(x_a) - near_plane_(3, t)) >= plane_reach) &&
                            !outsideBox(x_a, box_lower_.col(t), box_upper_.col(t));
        near_flag_[static_cast<std::size_t>(e)] = inside ? 1 : 0;
        count += inside ? 1 : 0;
      }
      near_begin_[static_cast<std::size_t>(a) + 1] = count;
    }
  }, split);
  near_begin_[0] = 0;
  for (std::size_t n = 0; n < static_cast<std::size_t>(num_nodes_); ++n) near_begin_[n + 1] += near_begin_[n];
  parallelRanges(num_nodes_, num_nodes_ >= kParallelThreshold, share, [&](int first, int last, int) {
    for (int a = first; a < last; ++a) {
      std::size_t slot = static_cast<std::size_t>(near_begin_[static_cast<std::size_t>(a)]);
      for (int e = begin(a); e < end(a); ++e) {
        const std::size_t q = static_cast<std::size_t>(e);
        if (!near_flag_[q]) continue;
        near_triangle_[slot] = triangle_[q];
        near_gap_[slot] = gap_[q];
        near_kind_[slot] = kind_[q];
        ++slot;
      }
    }
  }, split);
  // Its entries by triangle.
  growths_ += groupByTriangle(near_triangle_, static_cast<std::size_t>(nearSize()), num_triangles, near_triangle_begin_,
                              near_triangle_entry_);
  // Its triangles (those with an entry), ascending.
  if (near_triangles_.capacity() < static_cast<std::size_t>(num_triangles)) {
    near_triangles_.reserve(static_cast<std::size_t>(num_triangles));
    ++growths_;
  }
  near_triangles_.clear();
  for (int t = 0; t < num_triangles; ++t) {
    if (nearTriangleBegin(t + 1) > nearTriangleBegin(t)) near_triangles_.push_back(t);
  }
  ++near_rebuilds_;
}

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
