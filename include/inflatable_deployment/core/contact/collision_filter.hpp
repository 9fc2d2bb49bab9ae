#pragma once
/// @file collision_filter.hpp
/// Continuous collision filter of the update (Bridson, Fedkiw and Anderson 2002, "Robust treatment
/// of collisions, contact and friction for cloth animation", sections 7.1-7.4; Provot 1997 for
/// the impact zones), for node-triangle pairs. The penalty of METHOD.md 6 acts within h*; a layer
/// that closes faster than k h* / (m v) per step (the crease rings of a folded tube at 25 m/s in
/// its first steps, against h* = 0.11 mm) steps through it. This filter runs after the
/// central-difference update and makes sure that no node passes through a triangle during the
/// step, whatever its speed.
///
/// apply(x, x_next), x = x(t) free of crossings, x_next = the update's x(t+dt) (changed in place):
/// 1. Broad phase: the pairs of a ProximityList (proximity_list.hpp) valid for both x and x_next,
///    shared with the penalty when ContactTerm owns the filter (it is rebuilt only when a node
///    has moved farther than half its skin), else the filter's own.
/// 2. Narrow phase: a pair whose signed distance changes sign between x and x_next (end normals
///    each) is a collision if nodeCrossesTriangle() finds the node passing through the triangle
///    (the same continuous test, same tolerance 0, that ContactTerm uses to count crossings).
///    Pairs across one edge of the node's own triangles (NodeNeighbours::acrossOneEdge: they
///    meet only if the membrane folds flat over that edge) are left out: stopping such a flap
///    step after step against the pressure that folds it (the validation tube's crease as the
///    fold snaps open) took, measured over the tube's 0.6 s, 1.95 million impulses and 236,000
///    impact-zone nodes, 4.5 times the wall time, and an energy balance error of 88 %, against
///    a few hundred impulses and 3.0 % without them. They are fold-overs, counted apart by
///    ContactTerm (ContactDiagnostics::fold_overs: 5-12 on that run) and pushed back by its penalty.
///    So are crease pairs (a node on a hinge's fold line against a triangle on the same line,
///    ContactExclusions in proximity_list.hpp), when the list is ContactTerm's.
/// 3. Response, in node order (deterministic): the inelastic impulse that brings the node back to
///    its side of the triangle at distance delta = min(|h(t)|, h*) if it was over the face at t,
///    else h* (see collision_filter.cpp), by the mass-weighted projection
///        lambda = (side delta - h(t+dt)) / (1/m_A + sum_k w_k^2 / m_k),
///        x_A += lambda / m_A n,   x_k -= w_k lambda / m_k n   (w_k clamped to [0, 1], sum 1),
///    so that sum m dx = 0: linear momentum is conserved exactly (except through nodes of
///    infinite mass, fixed or rigid-body, which do not move).
/// 4. Steps 2-3 repeat on the pairs of step 1 that hold a node the last impulses moved, at most
///    kMaxImpulsePasses times, until none collides; then a full detection (the list made valid for
///    the corrected x_next first) verifies (at most kMaxRounds rounds).
///    (Measured on the antenna: a full detection per pass, with pairs colliding step after step,
///    took 83 % of the step.)
/// Steps 1 and 4 take the pairs from the list's near list (ProximityList, the second level), which
/// holds every pair that can touch during the step, in the list's order; step 4 falls back to the
/// whole list once a node moved by impulses leaves the near list's half skin.
/// Step 1 skips the pairs farther apart at the list's reference than their nodes have moved since
/// (ProximityList::referenceGap()): they cannot touch during the step. Measured over the shipped
/// antenna schedule, two runs at once: the filter 116 s -> 74 s, the run 275 s -> 223 s, every
/// output identical. (Skipping the verifying detection when the list still covers the corrected
/// x_next, which is sound, saved nothing measurable there: 74.6 s against 73.8 s.)
/// 5. Fallback, rigid impact zones: the nodes of the pairs still colliding are merged into zones
///    (union-find, growing with each pass); a zone moves rigidly by the mass-weighted mean of its
///    displacements (momentum conserved), or by the displacement of its first infinite-mass node
///    if it holds one. A zone translated rigidly from x(t) cannot cross itself; a pass merges
///    zones that hit each other, so the loop ends (at worst one zone, free of crossings like
///    x(t)), unless a zone holds immovable nodes that move differently: a pass that neither
///    merges nor adds nodes ends the loop, unresolved (the Simulator pauses with a diagnostic).
///
/// The Simulator books the change of x(t+dt) as the impulse force m dx / dt^2 of kind Dissipative
/// (simulator.cpp): an inelastic collision dissipates energy, and the balance accounts for it.
/// Allocation: buffers grow in the first steps only.

#include <memory>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/contact/proximity_list.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

/// What one apply() did.
struct CollisionFilterReport {
  int collisions = 0;      ///< node-triangle pairs corrected by an impulse (summed over passes)
  int passes = 0;          ///< detection passes run (1 if nothing collided)
  int zone_nodes = 0;      ///< nodes moved rigidly in impact zones (fallback), 0 normally
  bool resolved = true;    ///< false: pairs still cross after every fallback (the caller pauses)
  int unresolved = 0;      ///< pairs left crossing without impact zones (impact_zones off)
  int first_node = -1;     ///< lowest node of the first collision, -1 if none
};

class CollisionFilter {
 public:
  static constexpr int kMaxImpulsePasses = 32;
  static constexpr int kMaxRounds = 4;  ///< full detections per apply (each verifies the last round)

  /// @param triangles      3 x num_triangles node indices
  /// @param inverse_mass   1 / m per node [1/kg], 0 for nodes that must not move (fixed, rigid body)
  /// @param thickness_m    h* [m] (sets the separation left after an impulse)
  /// @param cell_size_m    hash cell [m] (the contact's)
  /// @param impact_zones  the rigid impact-zone fallback (false: pairs the impulses leave are
  ///                      left to the penalty, reported in CollisionFilterReport::unresolved)
  CollisionFilter(const Triangles& triangles, const Eigen::VectorXd& inverse_mass, double thickness_m, double cell_size_m,
                  bool impact_zones = true);

  /// Corrects x_next (3 x num_nodes) so that no node passes through a triangle moving linearly
  /// from x to x_next. x must itself be free of crossings. Uses the filter's own ProximityList.
  CollisionFilterReport apply(const Positions& x, Positions& x_next);
  /// The same with a shared list (built on the same triangles and nodes; ensure()d here).
  CollisionFilterReport apply(const Positions& x, Positions& x_next, ProximityList& list);

  /// Number of times a buffer had to grow.
  long long bufferGrowths() const { return growths_ + (own_list_ ? own_list_->bufferGrowths() : 0); }

 private:
  struct Collision {
    int node = -1;
    int triangle = -1;
    double start_distance = 0.0;  ///< signed h(t) [m]
    bool started_over_face = false;  ///< the node's projection at t was inside the triangle
  };
  struct ThreadScratch {
    std::vector<Collision> collisions;
  };

  /// Full detection over the list's pairs (made valid for x and x_next first): collisions into
  /// found_, in node order.
  void detect(const Positions& x, const Positions& x_next, ProximityList& list);
  /// The pairs with a node marked in dirty_ only (the passes after impulses): the near list's
  /// while every node moved since detect() is within half its skin of x_near, else the list's.
  void testCandidates(const Positions& x, const Positions& x_next, const ProximityList& list);
  /// Node a passes through triangle t moving linearly from x to x_next: its signed distance
  /// (area normals n0 at x, n1 at x_next) changes sign and nodeCrossesTriangle() confirms it.
  bool passesThrough(const Positions& x, const Positions& x_next, int a, int t, const Vec3& n0, const Vec3& n1) const;
  bool impulse(const Collision& c, Positions& x_next) const;
  int zonePass(const Positions& x, Positions& x_next, bool* grew);
  Collision makeCollision(const Positions& x, int node, int triangle) const;
  int findZone(int n);

  Triangles triangles_;
  Eigen::VectorXd inverse_mass_;
  double thickness_ = 0.0;
  bool impact_zones_ = true;
  int num_nodes_ = 0;
  std::unique_ptr<NodeNeighbours> neighbours_;  ///< of own_list_ (built with it)
  std::unique_ptr<ProximityList> own_list_;     ///< built by the first apply(x, x_next) only
  double cell_size_ = 0.0;                      ///< own_list_'s hash cell [m]
  Eigen::Matrix3Xd normal_start_, normal_end_;  ///< area normals of each triangle at x and x_next [m^2]
  std::vector<ThreadScratch> scratch_;
  std::vector<Collision> found_;     ///< collisions of the last detection, in node order
  std::vector<char> dirty_;          ///< nodes moved by the last impulses or zone pass
  std::vector<double> moved_;        ///< per node: max(|x - x_ref|, |x_next - x_ref|) of the detection [m]
  std::vector<double> moved_triangle_;  ///< per triangle: the largest moved_ of its nodes [m]
  std::vector<int> node_triangle_begin_, node_triangle_;  ///< CSR: the triangles of each node
  std::vector<int> candidates_;      ///< testCandidates(): the entries to test, ascending
  std::vector<unsigned> entry_stamp_;  ///< per list entry: the pass that last took it
  bool near_holds_ = false;          ///< the near list holds x_next (set by detect(), see testCandidates())
  unsigned stamp_ = 0;
  std::vector<int> zone_parent_;     ///< union-find over nodes (fallback only)
  std::vector<double> zone_mass_;
  std::vector<double> zone_displacement_;  ///< 3 per zone root
  std::vector<signed char> zone_pinned_;
  std::vector<char> in_zone_;
  long long growths_ = 0;
};

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
