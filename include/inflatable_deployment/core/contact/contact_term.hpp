#pragma once
/// @file contact_term.hpp
/// Self-contact penalty force (METHOD.md section 6, Eqs 12-17) as a ForceTerm.
///
/// Usage (session.cpp does this):
/// @code
///   for (auto& term : contact::makeContactTerms(*model)) simulator.addTerm(std::move(term));
///   // throws contact::InterpenetrationError if the folded configuration is closer than h*
/// @endcode
///
/// Per step:
/// 1. Broad phase: a ProximityList (proximity_list.hpp, a Verlet list with a skin) of the pairs
///    whose node lies in the triangle's footprintBox() (memory band 1.5 h*, memory footprint
///    tolerance), rebuilt from a SpatialHash (cell 1.5 x max(mean edge, 3 h*)) only when a node
///    has moved farther than half the skin; each step re-tests the listed pairs against the
///    current boxes, so the pairs found are exactly those of a hash built every step. The
///    collision filter uses the same list.
/// 2. Narrow phase, per node A (in parallel over nodes) against every triangle IJK in A's cell
///    that does not contain A: signed distance h = n . (x_A - x_I) and barycentric weights
///    (w_I, w_J, w_K) of A's projection (Eqs 12-15).
/// 3. For a projection inside the triangle (barycentric tolerance
///    ContactModel::kFootprintTolerance) and |h| < h*, the penalty (Eqs 16-17)
///        f_A = k (h* - |h|) sign(h) n,   f_I = -w_I f_A,  f_J = -w_J f_A,  f_K = -w_K f_A
///    (sum zero: linear momentum conserved), potential 1/2 k (h* - |h|)^2 per active pair,
///    returned by compute(). These forces are exactly minus the gradient of that potential (the
///    tilt of n does not change h to first order while the projection is inside).
///    Outside the triangle but within the tolerance (smallest weight w in [-tol, 0)) the
///    potential is faded by phi = smoothstep((w + tol) / tol), and f_A gains the lateral part
///    -1/2 k pen^2 phi'(w) grad_A w (off the edge), its reaction again by the weights: without
///    the ramp a node entering a footprint sideways within h* met a step of potential (measured:
///    the validation tube's energy balance error, 0.4 % without contact, was 20 % with it).
/// 4. A projection near an edge or vertex shared by several triangles (within the tolerance of
///    each) is one contact: per node, records are taken in decreasing order of their smallest
///    weight, and one is dropped if a kept one (same side) holds every vertex whose weight
///    exceeds the tolerance.
/// 5. Optional edge-edge proximity (ContactParams::edge_edge): two edges sharing no node whose
///    closest points are interior to both and closer than h* get the same penalty along the
///    separation, split by the segment parameters (1 - s, s) and (1 - t, t).
///
/// Side memory: every pair within the band with the projection inside the triangle (tolerance
/// ContactModel::kMemoryFootprintTolerance) is remembered with its side. A node found on the
/// other side of a remembered triangle has crossed it only if, moving linearly over the last
/// step (all four nodes), it passed through the triangle itself (nodeCrossesTriangle(), no
/// tolerance); then it counts as a crossing (ContactDiagnostics::crossings, should stay 0) and
/// is held: its penalty keeps pushing it back to the remembered side, with penetration
/// h* - side h = h* + |h| (continuous through the plane, so still conservative), until it is back
/// or leaves the band. A side change without passing through the triangle (sliding round an
/// edge or a crease of the other layer) just updates the memory: it is not a crossing.
///
/// Fold-overs: a node and a triangle across one edge of the node's own triangles
/// (NodeNeighbours::acrossOneEdge) meet only if the membrane folds flat over that edge, and a
/// node on a hinge's fold line meets the triangles of the same line as the crease flattens
/// (crease pairs, proximity_list.hpp); their crossings are counted apart
/// (ContactDiagnostics::fold_overs), not as crossings, and the filter leaves them to the penalty.
/// Joint pairs (the tube tops inside the torus, by construction) are not contacts at all.
///
/// Collision filter (contact.collision_filter, on by default; collision_filter.hpp): after the
/// update, a continuous test of every node's path against every triangle's sweep, with inelastic
/// impulses (and rigid impact zones as the fallback) so that no node passes through a triangle
/// however fast it moves; the penalty alone lets a layer closing at more than about h* per step
/// through (the antenna's crease rings at 25 m/s in its first steps, h* = 0.11 mm). With the
/// filter on, ContactDiagnostics::crossings stays 0 by construction; `collisions` counts the
/// pairs it stopped.
///
/// Determinism: each thread handles one contiguous range of nodes (static schedule) and writes
/// its own record list; forces and energy are then accumulated serially in node order, so the
/// result is bit-identical for any thread count. Meshes below 4096 nodes run on one thread.
/// Buffers grow only in the first steps (bufferGrowths() then stays constant).
///
/// Contact damping (damping_ratio > 0) is a separate ContactDampingTerm (ForceKind::Dissipative)
/// so that its work is booked as dissipation; makeContactTerms() returns both, in order. The
/// ContactTerm copies what it needs from the Model; a ContactDampingTerm refers to its
/// ContactTerm, which must outlive it.

#include <memory>
#include <vector>

#include "inflatable_deployment/core/contact/collision_filter.hpp"
#include "inflatable_deployment/core/contact/contact_model.hpp"
#include "inflatable_deployment/core/contact/proximity_list.hpp"
#include "inflatable_deployment/core/contact/spatial_hash.hpp"
#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

/// One active contact of the last compute(). Node m of `nodes` receives coefficient[m] x force.
/// Node-triangle: nodes {A, I, J, K}, coefficients {1, -w_I, -w_J, -w_K}.
/// Edge-edge: nodes {P0, P1, Q0, Q1}, coefficients {1 - s, s, -(1 - t), -t}.
struct ContactRecord {
  int nodes[4] = {-1, -1, -1, -1};
  double coefficient[4] = {0.0, 0.0, 0.0, 0.0};
  int triangle = -1;           ///< triangle index (node-triangle), -1 for edge-edge
  int edge_pair[2] = {-1, -1}; ///< edge indices into ContactTerm::edges() (edge-edge)
  Vec3 normal = Vec3::Zero();  ///< unit direction of the force on nodes[0] [-]
  double distance_m = 0.0;     ///< |h| (or edge distance) [m]
  double penetration_m = 0.0;  ///< h* - |h| > 0 [m]
  Vec3 force = Vec3::Zero();   ///< force on nodes[0]: k pen phi normal, plus the ramp's lateral part [N]
  double footprint_weight = 1.0;  ///< phi of the footprint ramp (node-triangle), 1 inside the triangle [-]
  double mass_kg = 0.0;        ///< mass used for the critical damping [kg]
  double stiffness_n_m = 0.0;  ///< penalty stiffness of this contact (node A's) [N/m]
};

class ContactTerm : public ForceTerm {
 public:
  /// Resolves the parameters from model.scenario.contact and model.assembly (default rules in
  /// contact_model.hpp), runs the start-up check on Assembly::folded (throws
  /// InterpenetrationError naming the first pair closer than h*) and sizes every buffer.
  explicit ContactTerm(const Model& model);
  /// Same with already resolved parameters (the start-up check runs too).
  ContactTerm(const Model& model, const ContactModel& parameters);

  const char* name() const override { return "contact"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  /// Adds the penalty forces [N] of ctx.state.node_position into `force`, writes
  /// ctx.state.contact, returns the contact potential [J].
  double compute(StepContext& ctx, Forces& force) override;

  /// The same on bare arrays: positions 3 x num_nodes [m], force 3 x num_nodes [N] (added to).
  /// Updates the side memory and `diagnostics` (total_crossings accumulates). Returns [J].
  double evaluate(const Positions& positions, Forces& force, ContactDiagnostics& diagnostics);

  const ContactModel& parameters() const { return parameters_; }
  /// Penalty stiffness of node n's contacts [N/m] (E t, or the pressure-scaled rule once a
  /// time step is known).
  double nodeStiffness(int n) const { return node_stiffness_[n]; }
  /// Caps the pressure-scaled stiffness at kStableStiffnessFraction m / dt^2 for step dt [s]
  /// (compute() does this at step 0 with the step in use; no-op unless k is derived and a valve
  /// gives a reference pressure).
  void applyTimeStep(double dt);
  /// A backward-Euler step (implicit) caps every node's stiffness, the E t floor included, at
  /// kStableStiffnessFraction m / dt^2: the penalty stays explicit within the step, a soft
  /// constraint of the step in use (LS-DYNA's SOFT = 1 rule), so that it never sets the step.
  /// Explicit steps restore the rule above.
  void timeStepChanged(double dt_s, bool implicit) override;
  /// Active contacts of the last evaluation, node-triangle ones in node order, then edge-edge.
  const std::vector<ContactRecord>& activeContacts() const { return active_; }
  /// The remembered node-triangle pairs of the last evaluation, as (node, triangle), ordered by
  /// node then triangle index: node not a vertex, |h| < memory band (1.5 h*), projection inside
  /// the triangle within ContactModel::kMemoryFootprintTolerance. The broad phase's result.
  void candidatePairs(std::vector<std::pair<int, int>>& pairs) const;
  /// Unique edges (2 x num_edges), used by edge-edge proximity.
  const Eigen::Matrix2Xi& edges() const { return edges_; }
  /// Number of times a buffer had to grow (constant once warmed up: no allocation per step).
  long long bufferGrowths() const;
  /// Rebuilds of the shared proximity list so far (a fraction of the steps).
  long long listRebuilds() const { return list_.rebuilds(); }
  /// Makes the next evaluation rebuild the proximity list (benchmarks: the broad phase's cost).
  void invalidateProximityList() { list_.invalidate(); }
  /// Drops the side memory and the previous positions (compute() does this at step 0).
  void forget();

  /// The continuous collision filter (collision_filter.hpp), if contact.collision_filter.
  bool filtersUpdate() const override { return filter_ != nullptr; }
  /// Runs the filter on x(t) -> next, writes collisions / zone_nodes into ctx.state.contact;
  /// throws NumericalError (the run pauses) if crossings remain after the impact zones.
  bool filterUpdate(StepContext& ctx, Positions& next) override;

 private:
  struct Memory {
    int node = -1;
    int triangle = -1;
    signed char side = 0;
  };
  struct ThreadScratch {
    std::vector<ContactRecord> records;
    std::vector<Memory> memory;
    double min_gap = 0.0;
    int candidates = 0;
    int crossing_nodes = 0;
    int fold_over_nodes = 0;
    int first_crossing_node = -1;
    std::size_t records_capacity = 0;
    std::size_t memory_capacity = 0;
  };

  void updateBoxes(const Positions& positions);
  void nodeTrianglePass(const Positions& positions);
  void edgeEdgePass(const Positions& positions);
  void rebuildMemory();

  ContactModel parameters_;
  Triangles triangles_;            ///< 3 x num_triangles (copied from the assembly)
  Eigen::VectorXd node_mass_;      ///< [kg] (num_nodes)
  Eigen::VectorXd node_stiffness_; ///< penalty stiffness of each node's contacts [N/m] (num_nodes)
  Eigen::VectorXd node_pressure_stiffness_;  ///< 2 p_ref A / h* per node [N/m] (empty if not scaled)
  bool implicit_ = false;          ///< the step in use is a backward-Euler step (timeStepChanged())
  double step_s_ = 0.0;            ///< the step in use, once known [s]
  int num_nodes_ = 0;
  NodeNeighbours neighbours_;      ///< tells fold-overs (across one edge) from crossings
  Eigen::Matrix2Xi edges_;         ///< 2 x num_edges
  Eigen::Matrix3Xd box_lower_;     ///< [m] 3 x num_triangles, inflated by the band
  Eigen::Matrix3Xd box_upper_;
  /// Per triangle of the step: its unit normal [-] and the plane offset n . x_i [m], one column of
  /// 4 (the node-triangle pass's quick rejection reads one contiguous column per listed pair).
  Eigen::Matrix4Xd triangle_plane_;
  double plane_test_margin_ = 0.0;  ///< bound of that offset form's round-off against n . (x_a - x_i) [m]
  ProximityList list_;             ///< node-triangle pairs near enough to matter (shared with filter_)
  Eigen::Matrix3Xd edge_box_lower_;  ///< [m] 3 x num_edges, inflated by h* (edge-edge only)
  Eigen::Matrix3Xd edge_box_upper_;
  SpatialHash edge_hash_;
  std::vector<ThreadScratch> scratch_;     ///< one per OpenMP thread
  std::vector<ThreadScratch> edge_scratch_;
  std::vector<int> memory_begin_;          ///< (num_nodes + 1) CSR of the remembered pairs
  std::vector<int> memory_triangle_;
  std::vector<signed char> memory_side_;
  std::vector<ContactRecord> active_;
  Positions previous_positions_;           ///< x of the last evaluation [m] (continuous crossing test)
  bool have_previous_ = false;
  long long growths_ = 0;
  std::unique_ptr<CollisionFilter> filter_;  ///< null if contact.collision_filter is off
};

/// Contact damping: for each active contact of `contact` (the same step; register it after the
/// ContactTerm), the force -c (n . v_rel) n split by the same coefficients, v_rel =
/// sum coefficient[m] v[m], c = 2 damping_ratio sqrt(k m) (m: the node's mass). Dissipative.
class ContactDampingTerm : public ForceTerm {
 public:
  explicit ContactDampingTerm(const ContactTerm& contact) : contact_(contact) {}
  const char* name() const override { return "contact_damping"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Dissipative; }
  /// Reads the contact's active pairs of this step.
  const ForceTerm* computesAfter() const override { return &contact_; }
  double compute(StepContext& ctx, Forces& force) override;
  /// The same on bare arrays: velocities 3 x num_nodes [m/s]; force added to [N].
  void evaluate(const Velocities& velocities, Forces& force) const;

 private:
  const ContactTerm& contact_;
};

/// The contact terms of a model in the order to register them: ContactTerm, then
/// ContactDampingTerm if damping_ratio > 0. Empty if contact is disabled.
std::vector<std::unique_ptr<ForceTerm>> makeContactTerms(const Model& model);

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
