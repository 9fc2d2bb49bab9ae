#pragma once
/// @file proximity_list.hpp
/// Verlet list of node-triangle pairs shared by the contact penalty and the collision filter
/// (the neighbour list of molecular dynamics, with a skin). Built from reference positions x_ref
/// with a skin s, it holds every pair (node a, triangle t), a not a vertex of t, with
///     x_ref(a) in footprintBox(x_ref(t), reach, tolerance) grown by 1.5 s,
/// in node order, triangles ascending per node. It stays valid while every node is within s / 2
/// of x_ref:
/// - penalty: a node inside footprintBox(x(t), reach, tolerance) of the current x is in the
///   list, since the box's corners move by at most (1 + 4 tolerance) s / 2 <= 0.8 s (for
///   tolerance <= 0.15) and the node by s / 2: 1.3 s < 1.5 s;
/// - collision filter: a node that touches a triangle during a step x -> x_next (both within
///   s / 2 of x_ref, so every point of the linear path too) is inside the triangle's box grown by
///   s / 2 at x_ref, at most s / 2 from where it was: inside the box grown by s <= 1.5 s.
/// ensure() tests that (one pass over the nodes) and rebuilds only when a node has moved farther;
/// the skin is then chosen from the fastest node's recent displacement per step, so that a
/// rebuild comes about every kStepsPerRebuild steps (at least kMinSkinFactor x reach, at most
/// max_skin_m unless a single step moves farther); a skin more than kShrinkRatio x the one wanted
/// now is rebuilt smaller. The hash (spatial_hash.hpp) is built only at
/// a rebuild: measured on the antenna, a hash per step and per consumer took two thirds of the
/// step.
///
/// The near list (the second level of a two-level Verlet list): the entries of the list whose
/// node, at x_near (the positions at the near list's own, more frequent, rebuild), lies within
/// the triangle's footprint box grown by 1.5 s_n and within reach + 1.5 s_n of the triangle's
/// plane, in the list's order; its skin s_n <= s is chosen the same way for about
/// kNearStepsPerRebuild steps. It is valid while every node is also within s_n / 2 of x_near.
/// Then every pair the penalty or the filter can act on is in it: by the argument above with
/// s_n for s for the box; for the plane, a pair within reach of the footprint (the triangle
/// grown to barycentric weights >= -tolerance, whose corners move by (1 + 4 tolerance) s_n / 2)
/// at x was within reach + (1 + 2 tolerance) s_n < reach + 1.5 s_n of it, so of its plane, at
/// x_near. (The list also holds it, valid too.) So the per-step passes (the penalty's and the
/// filter's detection) scan the near list and find what a scan of the whole list finds, entry for
/// entry, in the same order; the whole list is scanned only at a near rebuild. The box alone
/// kept 79 % of the antenna's entries (its triangles are large against the skin); with the plane,
/// 15 %. Measured in docs/PERFORMANCE.md (session 12): kStepsPerRebuild 32 -> 64 and
/// kNearStepsPerRebuild 12 were the best of the pairs tried.
///
/// Fold-over pairs (across one mesh edge, NodeNeighbours::acrossOneEdge) and crease pairs
/// (ContactExclusions::crease) are flagged once per rebuild; joint pairs are left out. Allocation: buffers grow in the first rebuilds only.

#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/contact/spatial_hash.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

/// Node-triangle pairs that contact treats apart by construction:
/// - crease pairs: a node on a hinge's fold line (Hinge::ring) and a triangle with a vertex on
///   the same fold line, left to the penalty (which holds a crossed node on its side) and skipped
///   by the collision filter, like fold-overs; their crossings count as fold-overs. The mesh folds
///   there by up to 180 degrees over one ring, a crease of zero radius: the ring's own nodes lie
///   on the line the triangles fanning out of it rotate about, so the fold opening sweeps those
///   triangles' planes through them. Measured on the antenna (whole schedule, 5 s):
///   - filter on them with impact zones (session 3): those pairs, 1e-12 to 7e-6 m apart, collided
///     step after step (tube_2 hinge 2, torus rings 6 and 14), the zones froze the creases shut,
///     no tube deployed (4.46 / 5.06 / 4.21 m of 8.05), energy balance error 12.6 %;
///   - filter impulses on them but no zones: no zone node, still no tube deployed (4.50 / 4.59 /
///     3.89 m), the tubes' third compartments pinched to zero volume, 3.4 %;
///   - left out of contact altogether: sections turned inside out (3 compartments at zero
///     volume, one tube hinge closed to 3 degrees), 1.2 %;
///   - penalty only (this rule): tubes 2 and 3 deployed (8.02 and 8.04 m), tube 1 5.94 m, 6.2 %.
///   The crease's mechanics is the hinge moment (METHOD.md 5).
/// - joint pairs, left out altogether: the members of a joint (Tie::joint) overlap there by
///   construction (a tube's top ring lies on the torus axis, METHOD.md 1.5, inside the torus's
///   section: a bonded fitting; stowed, the tube tip sits inside the flattened torus section it
///   is tied into). The joint region of each side is its tied nodes, the nodes of its member within
///   the joint's longest tie of the other side's tied nodes (unstressed; for the antenna's ball
///   joints the whole torus section at the joint), and the mesh neighbours of all of them; a node
///   of one side's region and a triangle with a vertex in the other side's region are not a contact.
struct ContactExclusions {
  std::vector<int> creases;  ///< per node: the hinge whose fold line holds it, -1 if none
  std::vector<int> joint;    ///< per node: 2 x joint + side (0: node_a's, 1: node_b's), -1 if none
  bool empty() const { return creases.empty() && joint.empty(); }
  /// True if node a and triangle (i, j, k) are a joint pair (left out of contact).
  bool excludes(int a, int i, int j, int k) const {
    if (joint.empty()) return false;
    const int g = joint[static_cast<std::size_t>(a)];
    if (g < 0) return false;
    const int other = g ^ 1;
    return joint[static_cast<std::size_t>(i)] == other || joint[static_cast<std::size_t>(j)] == other ||
           joint[static_cast<std::size_t>(k)] == other;
  }
  /// True if node a and triangle (i, j, k) are a crease pair (penalty only).
  bool crease(int a, int i, int j, int k) const {
    if (creases.empty()) return false;
    const int c = creases[static_cast<std::size_t>(a)];
    return c >= 0 && (creases[static_cast<std::size_t>(i)] == c || creases[static_cast<std::size_t>(j)] == c ||
                      creases[static_cast<std::size_t>(k)] == c);
  }
};

/// The crease and joint exclusions of an assembly (a node in two joint regions keeps the first).
ContactExclusions contactExclusions(const Assembly& assembly, const NodeNeighbours& neighbours);

class ProximityList {
 public:
  /// Rebuild about this often for a node moving at constant speed (skin = 2 x this x step).
  static constexpr double kStepsPerRebuild = 64.0;
  /// Smallest skin, as a multiple of max(reach, 1e-9 m) (a still mesh rebuilds only when a node
  /// drifts by half of it). Measured on a compressed folded sheet: 0.5 costs 0.38-0.47 us per
  /// triangle per evaluation, 2 costs 0.58-0.83 (more pairs listed).
  static constexpr double kMinSkinFactor = 0.5;
  /// The recent largest step decays by this factor per ensure() call (sets the skin wanted now).
  static constexpr double kRecentStepDecay = 0.97;
  /// A list whose skin exceeds this x the skin wanted now is rebuilt (with the smaller skin):
  /// measured on a folded sheet after a jump of 3 cm, a skin left at 7.5 cm made every
  /// evaluation 8 x slower than one at the smallest skin.
  static constexpr double kShrinkRatio = 4.0;
  /// The near list is rebuilt about this often (its skin = 2 x this x the recent step, at least
  /// kMinSkinFactor x reach, at most the list's skin).
  static constexpr double kNearStepsPerRebuild = 12.0;

  /// @param triangles   3 x num_triangles node indices
  /// @param neighbours  mesh neighbours of the nodes (outlives the list)
  /// @param num_nodes   number of nodes
  /// @param reach_m     band of the footprint box (the penalty's memory band; 0 for the filter) [m]
  /// @param tolerance   footprint tolerance of the box (fraction of the extent, <= 0.15) [-]
  /// @param cell_size_m cell of the rebuild's hash [m]
  /// @param max_skin_m  largest skin chosen from the motion [m] (> 0)
  ProximityList(const Triangles& triangles, const NodeNeighbours& neighbours, int num_nodes, double reach_m, double tolerance,
                double cell_size_m, double max_skin_m);
  /// Not copyable: it refers to its owner's NodeNeighbours.
  ProximityList(const ProximityList&) = delete;
  ProximityList& operator=(const ProximityList&) = delete;

  /// Makes the list and its near list valid for x (and for x_next, if given: the filter's
  /// step); rebuilds the list from x if some node is farther than skin / 2 from x_ref, the near
  /// list from x if the list was rebuilt or some node is farther than its skin / 2 from x_near.
  /// `step_displacement_m` is the largest node displacement of one step [m] (sets the skins of a
  /// rebuild; for x_next given, the larger of it and max |x_next - x| is used). Returns true if
  /// the list rebuilt.
  bool ensure(const Positions& x, const Positions* x_next, double step_displacement_m);
  /// Drops the list (the next ensure() rebuilds).
  void invalidate() { valid_ = false; }
  /// Memory a rebuild may take [bytes], for its hash's entries and, apart, for its node-triangle
  /// pairs (bounded from above by the hash's buckets before they are collected): a rebuild over
  /// budget throws NumericalError before it allocates. 512 MB each until set.
  void setMemoryBudget(double bytes) {
    hash_.setMemoryBudget(bytes);
    pair_budget_bytes_ = bytes;
  }
  /// Pairs to leave out of the list from the next rebuild on (sized num_nodes, or empty).
  void setExclusions(const ContactExclusions& exclusions) {
    exclusions_ = exclusions;
    valid_ = false;
  }

  int numNodes() const { return num_nodes_; }
  /// Entries [begin(a), end(a)) of node a.
  int begin(int a) const { return begin_[static_cast<std::size_t>(a)]; }
  int end(int a) const { return begin_[static_cast<std::size_t>(a) + 1]; }
  int triangle(int e) const { return triangle_[static_cast<std::size_t>(e)]; }
  /// Distance [m] from x_ref(a) to the axis-aligned box of triangle(e) at x_ref (no reach): a
  /// lower bound of their distance at x_ref. A node and a triangle whose nodes have each moved by
  /// at most d_a and d_t from x_ref are at least referenceGap(e) - d_a - d_t apart.
  double referenceGap(int e) const { return gap_[static_cast<std::size_t>(e)]; }
  /// The entries whose triangle is t, ascending: entriesOfTriangle()[triangleBegin(t) ..
  /// triangleBegin(t + 1)).
  int triangleBegin(int t) const { return triangle_begin_[static_cast<std::size_t>(t)]; }
  const std::vector<int>& entriesOfTriangle() const { return triangle_entry_; }
  /// x_ref [m] 3 x num_nodes (valid after the first ensure()).
  const Positions& reference() const { return reference_; }
  /// True if entry e is a fold-over pair: its node and triangle lie across one mesh edge
  /// (NodeNeighbours::acrossOneEdge).
  bool foldOver(int e) const { return kind_[static_cast<std::size_t>(e)] == kFoldOverPair; }
  /// True if entry e is a crease pair (ContactExclusions::crease) and not a fold-over.
  bool crease(int e) const { return kind_[static_cast<std::size_t>(e)] == kCreasePair; }
  /// True if entry e is a fold-over or a crease pair: left to the penalty, skipped by the
  /// collision filter, its crossings counted as fold-overs.
  bool penaltyOnly(int e) const { return kind_[static_cast<std::size_t>(e)] != 0; }
  int size() const { return begin_.empty() ? 0 : begin_.back(); }
  /// The per-entry arrays behind triangle(), referenceGap() and penaltyOnly() (kind != 0), for
  /// the hot loops: held in locals, they are not reloaded through the list at every entry.
  const int* triangleData() const { return triangle_.data(); }
  const double* referenceGapData() const { return gap_.data(); }
  const char* kindData() const { return kind_.data(); }
  /// The near list (valid after ensure()): entries [nearBegin(a), nearEnd(a)) of node a, a
  /// subsequence of [begin(a), end(a)) with the same triangle, reference gap and kind.
  int nearBegin(int a) const { return near_begin_[static_cast<std::size_t>(a)]; }
  int nearEnd(int a) const { return near_begin_[static_cast<std::size_t>(a) + 1]; }
  const int* nearTriangleData() const { return near_triangle_.data(); }
  const double* nearReferenceGapData() const { return near_gap_.data(); }
  const char* nearKindData() const { return near_kind_.data(); }
  int nearSize() const { return near_begin_.empty() ? 0 : near_begin_.back(); }
  /// x_near [m] 3 x num_nodes (valid after the first ensure()).
  const Positions& nearReference() const { return near_reference_; }
  /// The near entries whose triangle is t, ascending: nearEntriesOfTriangle()[nearTriangleBegin(t)
  /// .. nearTriangleBegin(t + 1)) (as entriesOfTriangle() for the list).
  int nearTriangleBegin(int t) const { return near_triangle_begin_[static_cast<std::size_t>(t)]; }
  const std::vector<int>& nearEntriesOfTriangle() const { return near_triangle_entry_; }
  /// The triangles of the near list, each once, ascending: a per-step pass needs the current
  /// geometry of these only.
  const std::vector<int>& nearTriangles() const { return near_triangles_; }
  double nearSkin() const { return near_skin_; }
  long long nearRebuilds() const { return near_rebuilds_; }
  double skin() const { return skin_; }
  long long rebuilds() const { return rebuilds_; }
  long long bufferGrowths() const { return growths_ + hash_.numGrowths(); }

 private:
  struct ThreadScratch {
    std::vector<int> node;
    std::vector<int> triangle;
  };
  /// Whether every node of x is within skin / 2 of x_ref (*list) and within the near skin / 2
  /// of x_near (*near): one pass.
  void covers(const Positions& x, bool* list, bool* near) const;
  void rebuild(const Positions& x, double skin);
  void rebuildNear(const Positions& x, double skin);

  Triangles triangles_;
  const NodeNeighbours& neighbours_;
  int num_nodes_ = 0;
  double reach_ = 0.0;
  double tolerance_ = 0.0;
  double max_skin_ = 0.0;
  double skin_ = 0.0;
  double recent_step_ = 0.0;             ///< decaying largest step of the recent calls [m]
  bool valid_ = false;
  ContactExclusions exclusions_;
  Positions reference_;                  ///< x_ref [m]
  Eigen::Matrix3Xd box_lower_, box_upper_;
  SpatialHash hash_;
  double pair_budget_bytes_ = 512.0e6;  ///< setMemoryBudget() for the pairs [bytes]
  std::vector<ThreadScratch> scratch_;
  std::vector<int> begin_;               ///< (num_nodes + 1) CSR
  std::vector<int> triangle_;
  static constexpr char kFoldOverPair = 1;
  static constexpr char kCreasePair = 2;
  std::vector<char> kind_;               ///< per entry: 0, kFoldOverPair or kCreasePair
  std::vector<double> gap_;              ///< per entry: referenceGap() [m]
  std::vector<int> triangle_begin_;      ///< (num_triangles + 1) CSR of triangle_entry_
  std::vector<int> triangle_entry_;      ///< entries grouped by triangle, ascending within each
  Positions near_reference_;            ///< x_near [m]
  double near_skin_ = 0.0;
  std::vector<int> near_begin_;          ///< (num_nodes + 1) CSR of the near list
  std::vector<int> near_triangle_;
  std::vector<double> near_gap_;
  std::vector<char> near_kind_;
  std::vector<char> near_flag_;          ///< per entry of the list: in the near list (scratch)
  std::vector<int> near_triangles_;      ///< nearTriangles()
  std::vector<int> near_triangle_begin_; ///< (num_triangles + 1) CSR of near_triangle_entry_
  std::vector<int> near_triangle_entry_; ///< near entries grouped by triangle, ascending within each
  Eigen::Matrix4Xd near_plane_;          ///< per triangle at x_near: unit normal, offset n . x_i (scratch)
  long long rebuilds_ = 0;
  long long near_rebuilds_ = 0;
  long long growths_ = 0;
};

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
