#pragma once
/// @file assembly.hpp
/// The mesh data the physics needs, produced by the fold models (geometry/) from a Scenario:
/// one global node numbering over all members, the unstressed (design) and folded (initial)
/// positions with identical topology, triangles with their member and compartment, virtual caps,
/// hinges, cables, ties, fixed nodes and rigid-body attachments.
///
/// Naming rules (the scenario loader relies on them for cross-references):
/// - compartments: tube "<member>_<i>", i = 0 .. segments-1 from the base; torus "<member>_<i>",
///   i = 0 .. sides-1 (side i between fold points i and i+1); lens "<member>".
/// - hinges: tube "<member>_hinge_<i>" between segments i and i+1; torus "<member>_hinge_<i>" at
///   fold point i (between sides i-1 and i).

#include <string>
#include <vector>

#include "inflatable_deployment/core/scenario.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

/// One member's slice of the global arrays and the rings the measures need.
struct MemberMesh {
  std::string name;
  MemberType type = MemberType::Tube;
  int first_node = 0;                  ///< global index of the member's first node
  int num_nodes = 0;
  int first_triangle = 0;              ///< global index of the member's first triangle
  int num_triangles = 0;
  int material = 0;                    ///< index into Assembly::materials
  double section_radius_m = 0.0;       ///< tube R1 / torus r_s [m] (0 for the lens)
  /// Ordered node rings (global indices): tube rings base -> tip; torus sections by azimuth;
  /// lens: reflector rings apex -> rim then canopy rings rim -> apex (rim ring listed once).
  std::vector<IndexList> rings;
  std::vector<int> compartments;       ///< indices into Assembly::compartments
};

/// A closed compartment surface: its membrane triangles plus virtual caps.
struct Compartment {
  std::string name;
  int member = 0;
  IndexList triangles;                 ///< global triangle indices, outward-oriented
  /// Caps closing this compartment: (cap index, sign) with sign +1 if the cap's normal points
  /// out of this compartment, -1 if it points into it.
  std::vector<std::pair<int, int>> caps;
  double design_volume_m3 = 0.0;       ///< analytic volume in the unstressed configuration [m^3]
  double section_area_m2 = 0.0;        ///< pi r^2 of the member section [m^2] (passage default area)
};

/// A virtual cap: a fan from the ring centroid. Triangle i is (centroid, ring[i], ring[i+1 mod n]);
/// its normal (right-hand rule) points out of compartment `inside` and into `outside`.
struct Cap {
  IndexList ring;                      ///< ordered ring nodes (global)
  int inside = -1;                     ///< compartment the normal points out of (-1: none)
  int outside = -1;                    ///< compartment the normal points into (-1: none / ambient)
};

/// A fold line: the ring at the crease and the two segments it joins.
struct Hinge {
  std::string name;
  int member = 0;
  IndexList ring;                      ///< nodes on the fold line (global)
  IndexList ring_a;                    ///< far-end ring of segment a (defines segment a's axis)
  IndexList ring_b;                    ///< far-end ring of segment b
  IndexList nodes_a;                   ///< nodes of segment a, excluding `ring`
  IndexList nodes_b;                   ///< nodes of segment b, excluding `ring`
  int compartment_a = -1;
  int compartment_b = -1;
  double section_radius_m = 0.0;       ///< r of Eq 11 [m]
  double initial_included_angle_deg = 180.0;  ///< in the folded configuration [deg]
};

/// Tension-only bar.
struct CableElement {
  int node_a = 0;
  int node_b = 0;
  double rest_length_m = 0.0;          ///< L0 [m], the unstressed distance
  double area_m2 = 0.0;                ///< A [m^2]
  double youngs_modulus_pa = 0.0;      ///< E [Pa]
  double density_kg_m3 = 0.0;          ///< rho [kg/m^3] (lumped half to each end)
};

/// A stiff link between two nodes of different members (a joint).
struct Tie {
  int node_a = 0;
  int node_b = 0;
  double rest_length_m = 0.0;          ///< unstressed distance [m]
  std::string joint;                   ///< joint name, e.g. "tube_1_torus"
};

/// A rigid body carried by a set of nodes (kinematically attached).
struct RigidBodyAttachment {
  std::string name;
  IndexList nodes;                     ///< attached nodes (global)
  double mass_kg = 0.0;
  double radius_m = 0.0;               ///< solid cylinder radius [m]
  double height_m = 0.0;               ///< solid cylinder height [m]
  /// The body's centre of mass sits on the ring's axis, height/2 beyond the ring (outward).
};

/// A named joint frame (for tf): member joints (tube-base, tube-torus).
struct JointFrame {
  std::string name;
  IndexList ring;                      ///< ring whose centroid is the origin
  IndexList axis_ring;                 ///< ring whose centroid gives the member axis direction
};

/// Everything the physics needs, as one global numbering.
struct Assembly {
  std::string name;
  Positions unstressed;                ///< [m] 3 x num_nodes, defines every rest length and angle
  Positions folded;                    ///< [m] 3 x num_nodes, the initial configuration
  Triangles triangles;                 ///< 3 x num_triangles, outward CCW
  Eigen::VectorXi triangle_member;     ///< (num_triangles) member index
  Eigen::VectorXi triangle_compartment;///< (num_triangles) compartment index
  std::vector<MembraneMaterial> materials;
  std::vector<MemberMesh> members;
  std::vector<Compartment> compartments;
  std::vector<Cap> caps;
  std::vector<Hinge> hinges;
  std::vector<CableElement> cables;
  /// Tension-only cords holding a stowed member together until JointParams::
  /// lens_restraint_release_s (rest length = their stowed length): a folded lens's rim nodes to its
  /// two apexes.
  std::vector<CableElement> restraints;
  std::vector<Tie> ties;
  std::vector<JointFrame> joints;
  IndexList fixed_nodes;
  std::vector<RigidBodyAttachment> rigid_bodies;

  int numNodes() const { return static_cast<int>(unstressed.cols()); }
  int numTriangles() const { return static_cast<int>(triangles.cols()); }
  /// Index of the compartment with that name, or -1.
  int compartmentIndex(const std::string& name) const;
  /// Index of the hinge with that name, or -1.
  int hingeIndex(const std::string& name) const;
  /// Index of the member with that name, or -1.
  int memberIndex(const std::string& name) const;
};

/// Centroid [m] of the nodes `ring` at positions x (3 x num_nodes); zero for an empty ring.
Vec3 ringCentroid(const Positions& x, const IndexList& ring);

/// Largest Green strain (l^2 - L^2) / (2 L^2) [-] of the three edges of `triangle` at positions x
/// against the unstressed mesh.
double maxEdgeGreenStrain(const Assembly& assembly, const Positions& x, int triangle);

/// Unique undirected edges of a triangle mesh, 2 x num_edges, each (min, max), sorted.
Eigen::Matrix2Xi uniqueEdges(const Triangles& triangles);

/// The mesh neighbours of every node (nodes joined to it by an edge), sorted, in CSR form.
struct NodeNeighbours {
  std::vector<int> begin;  ///< (num_nodes + 1) first entry of each node
  std::vector<int> nodes;  ///< neighbours, ascending per node

  NodeNeighbours() = default;
  NodeNeighbours(const Triangles& triangles, int num_nodes);
  bool joined(int a, int b) const;
  /// True if node a and triangle (i, j, k), a not a vertex of it, lie across one mesh edge:
  /// two of the triangle's vertices are neighbours of a (a's own triangle shares that edge).
  /// Such a pair meets only if the membrane folds flat over that edge (a fold-over).
  bool acrossOneEdge(int a, int i, int j, int k) const {
    return (joined(a, i) ? 1 : 0) + (joined(a, j) ? 1 : 0) + (joined(a, k) ? 1 : 0) >= 2;
  }
};

}  // namespace core
}  // namespace inflatable_deployment
