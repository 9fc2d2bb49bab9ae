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
/// the skin is then chosen from the fastest node's displacement per step, so that a rebuild
/// comes about every kStepsPerRebuild steps (at least kMinSkinFactor x reach, at most
/// max_skin_m unless a single step moves farther). The hash (spatial_hash.hpp) is built only at
/// a rebuild: measured on the antenna, a hash per step and per consumer took two thirds of the
/// step.
///
/// Pairs across one mesh edge (NodeNeighbours::acrossOneEdge, fold-overs) are flagged once per
/// rebuild. Allocation: buffers grow in the first rebuilds only.

#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/contact/spatial_hash.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

class ProximityList {
 public:
  /// Rebuild about this often for a node moving at constant speed (skin = 2 x this x step).
  static constexpr double kStepsPerRebuild = 32.0;
  /// Smallest skin, as a multiple of max(reach, 1e-9 m) (a still mesh rebuilds only when a node
  /// drifts by half of it).
  static constexpr double kMinSkinFactor = 2.0;

  /// @param triangles   3 x num_triangles node indices
  /// @param neighbours  mesh neighbours of the nodes (outlives the list)
  /// @param num_nodes   number of nodes
  /// @param reach_m     band of the footprint box (the penalty's memory band; 0 for the filter) [m]
  /// @param tolerance   footprint tolerance of the box (fraction of the extent, <= 0.15) [-]
  /// @param cell_size_m cell of the rebuild's hash [m]
  /// @param max_skin_m  largest skin chosen from the motion [m] (> 0)
  ProximityList(const Triangles& triangles, const NodeNeighbours& neighbours, int num_nodes, double reach_m, double tolerance,
                double cell_size_m, double max_skin_m);

  /// Makes the list valid for x (and for x_next, if given: the filter's step); rebuilds from x
  /// if some node is farther than skin / 2 from x_ref. `step_displacement_m` is the largest
  /// node displacement of one step [m] (sets the skin of a rebuild; for x_next given, the larger
  /// of it and max |x_next - x| is used). Returns true if it rebuilt.
  bool ensure(const Positions& x, const Positions* x_next, double step_displacement_m);
  /// Drops the list (the next ensure() rebuilds).
  void invalidate() { valid_ = false; }

  int numNodes() const { return num_nodes_; }
  /// Entries [begin(a), end(a)) of node a.
  int begin(int a) const { return begin_[static_cast<std::size_t>(a)]; }
  int end(int a) const { return begin_[static_cast<std::size_t>(a) + 1]; }
  int triangle(int e) const { return triangle_[static_cast<std::size_t>(e)]; }
  /// True if entry e's node and triangle lie across one mesh edge (a fold-over pair).
  bool acrossOneEdge(int e) const { return fold_over_[static_cast<std::size_t>(e)] != 0; }
  int size() const { return begin_.empty() ? 0 : begin_.back(); }
  double skin() const { return skin_; }
  long long rebuilds() const { return rebuilds_; }
  long long bufferGrowths() const { return growths_ + hash_.numGrowths(); }

 private:
  struct ThreadScratch {
    std::vector<int> node;
    std::vector<int> triangle;
  };
  bool covers(const Positions& x) const;
  void rebuild(const Positions& x, double skin);

  Triangles triangles_;
  const NodeNeighbours& neighbours_;
  int num_nodes_ = 0;
  double reach_ = 0.0;
  double tolerance_ = 0.0;
  double max_skin_ = 0.0;
  double skin_ = 0.0;
  bool valid_ = false;
  Positions reference_;                  ///< x_ref [m]
  Eigen::Matrix3Xd box_lower_, box_upper_;
  SpatialHash hash_;
  std::vector<ThreadScratch> scratch_;
  std::vector<int> begin_;               ///< (num_nodes + 1) CSR
  std::vector<int> triangle_;
  std::vector<char> fold_over_;
  long long rebuilds_ = 0;
  long long growths_ = 0;
};

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
