#pragma once
/// @file contact_model.hpp
/// Resolved self-contact parameters (METHOD.md section 6) and the start-up check of the folded
/// configuration.
///
/// Default rules, applied when ContactParams leaves a value at 0:
/// - Contact thickness h* [m]:
///     h* = min( kSpacingFraction x s_min , kEdgeFraction x L_min ),
///   kSpacingFraction = 0.5, kEdgeFraction = 0.5, where L_min is the smallest edge of the folded
///   mesh and s_min the smallest layer spacing of the folded configuration: the smallest |h|
///   (Eq 14) over node-triangle pairs (node not a vertex of the triangle, projection inside the
///   triangle within kFootprintTolerance) with |h| < L_min. If no such pair exists, s_min = infinity and h* = 0.5 L_min.
///   A derived h* below 1e-6 L_min (layers that touch) is refused with an InterpenetrationError
///   naming the closest pair.
/// - Penalty stiffness k_contact [N/m]: k = E t of the stiffest membrane material (largest
///   E x t over Assembly::materials). It is of the order of a membrane edge spring: with the
///   lumped node mass m ~ rho t L^2, omega = sqrt(k / m) ~ sqrt(E / rho) / L, so at the
///   membrane's stable step dt = 0.866 h_alt / c (METHOD.md 7) omega dt ~ 0.866 (h_alt / L)
///   sqrt(1 - nu^2) ~ 0.6 whatever the material and mesh size (0.8 for a node pressed from both
///   sides): stable (< 2) with margin, the contact never sets the time step. (Measured in
///   test_contact_simulator: energy books within 2.4 % during the impact, 0.5 % at rest.)
///   Pressure scaling (ContactTerm, when k is derived): a coarse mesh's node carries far more
///   pressure load than E t h* (antenna at paper resolution: 23.6 kPa x 0.1 m^2 = 2.4 kN against
///   49 N), so each node's contacts get
///     k_A = max( E t, min( 2 p_ref A_A / h*, kStableStiffnessFraction m_A / dt^2 ) ),
///   p_ref the largest regulator target (else supply) gauge pressure of the scenario's valves,
///   A_A the node's tributary area (a third of its unstressed triangles): the reference pressure
///   is held at h*/2 of penetration, as long as the contact adds at most
///   2 kStableStiffnessFraction to (omega dt)^2 (a node pressed from both sides): it never sets
///   the time step (LS-DYNA's "soft constraint" penalty is the same m / dt^2 scaling). On fine
///   meshes E t dominates (validation tube: 2 p A / h* = 1.0e4 < E t = 1.1e4 N/m).
/// - Contact damping: c = 2 damping_ratio sqrt(k_A m_A) [N s/m], m_A the mass of the node.
/// - Memory band 1.5 h*: node-triangle pairs closer than this are remembered (with their side)
///   to count crossings, and the broad phase inflates every triangle box by it (and by the
///   footprint tolerance, see proximity.hpp footprintBox()).
/// - Hash cell: 1.5 x max(mean edge length of the folded mesh, 2 x memory band) [m], about the
///   size of an inflated triangle box (measured fastest on folded sheets: fewer box-cell
///   entries against a few more candidates per node).

#include <string>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/scenario.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

/// The folded (or any checked) configuration has a node closer to a triangle than allowed.
class InterpenetrationError : public Error {
 public:
  InterpenetrationError(const std::string& what, int node, int triangle, int node_member, int triangle_member,
                        double distance_m)
      : Error(what), node_(node), triangle_(triangle), node_member_(node_member),
        triangle_member_(triangle_member), distance_m_(distance_m) {}
  int node() const { return node_; }
  int triangle() const { return triangle_; }
  int nodeMember() const { return node_member_; }
  int triangleMember() const { return triangle_member_; }
  double distance() const { return distance_m_; }

 private:
  int node_;
  int triangle_;
  int node_member_;
  int triangle_member_;
  double distance_m_;
};

/// One node-triangle pair with the narrow-phase result.
struct NodeTrianglePair {
  int node = -1;
  int triangle = -1;
  double signed_distance_m = 0.0;  ///< h (Eq 14) [m]
};

/// Resolved contact parameters (every value in use, derived ones filled in).
struct ContactModel {
  static constexpr double kSpacingFraction = 0.5;  ///< h* <= this x smallest folded layer spacing
  static constexpr double kEdgeFraction = 0.5;     ///< h* <= this x smallest folded edge
  static constexpr double kMemoryBandFactor = 1.5; ///< pairs within this x h* keep side memory
  static constexpr double kCellFactor = 1.5;       ///< hash cell = this x max(mean edge, 2 x memory band)
  /// Pressure-scaled penalty cap, k_A <= this x m_A / dt^2 [-] (membrane at 0.9 of its limit:
  /// (omega dt)^2 = 1.8^2 + 2 x 0.15 = 3.54, omega dt = 1.88 < 2).
  static constexpr double kStableStiffnessFraction = 0.15;
  /// Barycentric tolerance of "projection inside the triangle" [-] (all weights >= -this).
  /// Without it a node facing a vertex or a crease of a bent layer can project outside every
  /// triangle around it and slip through; the overlapping footprints this creates are merged
  /// (one contact per node and mesh feature, see contact_term.hpp).
  static constexpr double kFootprintTolerance = 0.1;
  /// Barycentric tolerance of the side memory's footprint, so that a node slipping across a
  /// shared edge while crossing is still caught [-].
  static constexpr double kMemoryFootprintTolerance = 0.15;

  bool enabled = true;
  double thickness_m = 0.0;          ///< h* [m]
  double stiffness_n_m = 0.0;        ///< k_contact [N/m] (E t, the floor of the pressure-scaled rule)
  double damping_ratio = 0.0;        ///< fraction of critical [-]
  bool edge_edge = false;            ///< edge-edge proximity on
  bool collision_filter = true;      ///< continuous collision filter of the update (collision_filter.hpp)
  bool impact_zones = true;          ///< the filter's rigid impact-zone fallback
  double memory_band_m = 0.0;        ///< kMemoryBandFactor x h* [m]
  double cell_size_m = 0.0;          ///< spatial hash cell [m]
  double memory_budget_bytes = 512.0e6;  ///< contact.memory_budget_mb, per proximity structure [bytes]
  bool thickness_derived = false;    ///< h* came from the default rule
  bool stiffness_derived = false;    ///< k came from the default rule
  // What the rules saw in the folded configuration.
  double smallest_edge_m = 0.0;      ///< L_min [m]
  double mean_edge_m = 0.0;          ///< [m]
  double folded_layer_spacing_m = 0.0;  ///< s_min [m] (infinity if no layer within L_min)
  NodeTrianglePair closest_folded_pair; ///< the pair that set s_min (node -1 if none)

  /// Applies the default rules to `params` on the folded configuration of `assembly`.
  /// Throws ConfigError for a negative parameter or a mesh without triangles or materials (when
  /// k must be derived), InterpenetrationError if the layers touch (derived h* degenerate).
  static ContactModel resolve(const ContactParams& params, const Assembly& assembly);

  /// One line for logs: "contact: h* = ... m (derived: ...), k = ... N/m ...".
  std::string describe() const;
};

/// Reference gauge pressure of the pressure-scaled penalty [Pa]: the largest regulator target
/// (supply for the other valve modes) of the scenario's valves minus the ambient pressure, 0 if none.
double referenceGaugePressure(const Scenario& scenario);

/// Member of a node (by Assembly::members ranges), -1 if none.
int memberOfNode(const Assembly& assembly, int node);

/// All node-triangle pairs of configuration `positions` with the projection inside the triangle
/// (within ContactModel::kFootprintTolerance), |h| < band and the node not a vertex of the triangle, ordered by node then triangle. Uses the
/// spatial hash (allocates: for start-up and tests, not for the step).
std::vector<NodeTrianglePair> findNodeTrianglePairs(const Positions& positions, const Triangles& triangles,
                                                    double band_m, double cell_size_m);

/// Start-up check: throws InterpenetrationError naming the first pair (lowest node, then lowest
/// triangle) of `positions` (default: Assembly::folded) closer than h*, with both members and
/// the distance. Does nothing if contact is disabled.
void checkConfigurationFreeOfContact(const ContactModel& model, const Assembly& assembly);
void checkConfigurationFreeOfContact(const ContactModel& model, const Assembly& assembly, const Positions& positions);

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
