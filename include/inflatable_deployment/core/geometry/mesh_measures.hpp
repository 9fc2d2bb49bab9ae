#pragma once
/// @file mesh_measures.hpp
/// Measures of an Assembly configuration: compartment volumes (divergence theorem), edge strain
/// of a configuration against the unstressed one, bounding-cylinder envelopes, and the smallest
/// distance between non-adjacent triangles (spatial grid, never all pairs). FoldReport gathers
/// them per member.

#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

/// V = (1/6) sum x1 . (x2 x x3) over the compartment's triangles plus its signed virtual caps
/// (fans to the ring centroid of x) [m^3]. Positive for a closed, outward-oriented surface.
double compartmentVolume(const Assembly& assembly, int compartment, const Positions& x);

/// Green edge strain (l^2 - L^2) / (2 L^2) of configuration x against the unstressed one.
struct StrainStats {
  double max_abs = 0.0;       ///< max |eps| [-]
  double rms = 0.0;           ///< sqrt(mean eps^2) [-]
  double max_tensile = 0.0;   ///< max(eps, 0) [-]
  double max_compressive = 0.0;  ///< max(-eps, 0) [-]
  int num_edges = 0;
  /// Largest principal Green strain over the member's triangles [-]: above 0, some direction of a
  /// triangle is stretched (a tension the membrane stores) even if none of its edges is, as
  /// when a triangle is sheared with its edges shortened.
  double max_principal = 0.0;
};
/// Over the unique edges of the member's triangles (max_principal over its triangles).
StrainStats memberEdgeStrain(const Assembly& assembly, int member, const Positions& x);

/// Largest eigenvalue of G^-1 g, g the metric of the edge vectors (e1, e2) of a triangle and G
/// that of its unstressed ones (inverse given): the square of its largest principal stretch.
double largestStretchSquared(const Eigen::Matrix2d& rest_metric_inverse, const Vec3& e1, const Vec3& e2);

/// Bounding cylinder of a node set about an axis through `origin` along `axis`.
struct Envelope {
  double radius_m = 0.0;      ///< max distance from the axis [m]
  double height_m = 0.0;      ///< max - min of the axial coordinate [m]
  double axial_min_m = 0.0;   ///< [m]
  double axial_max_m = 0.0;   ///< [m]
};
Envelope envelope(const Positions& x, const IndexList& nodes, const Vec3& origin = Vec3::Zero(),
                  const Vec3& axis = Vec3::UnitZ());
/// All nodes of x about the z axis.
Envelope envelope(const Positions& x);

/// Distance between two triangles (0 if they intersect) [m].
double triangleDistance(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1, const Vec3& b2);

/// Smallest distance between two triangles sharing no node, among pairs closer than `cutoff_m`
/// (uniform grid of cell >= cutoff over inflated bounding boxes). Returns +infinity if no pair is
/// closer than the cutoff. `triangle_subset` empty: all triangles; else only pairs with at least
/// one triangle in the subset. pair_out (optional) receives the closest pair. `joint_side`
/// (optional, per node: 2 x joint + side or -1, ContactExclusions::joint): triangles with vertices
/// on the two sides of one joint count as adjacent (the members overlap there by design, and
/// contact leaves such pairs out).
double minNonAdjacentDistance(const Positions& x, const Triangles& triangles, double cutoff_m,
                              const IndexList& triangle_subset = {}, std::pair<int, int>* pair_out = nullptr,
                              const std::vector<int>& joint_side = {});

/// Fold quality of one member.
struct FoldReport {
  std::string member;
  int num_nodes = 0;
  int num_triangles = 0;
  StrainStats strain;               ///< folded vs unstressed
  Envelope folded_envelope;         ///< about the z axis
  double min_distance_m = std::numeric_limits<double>::infinity();  ///< non-adjacent triangles of the folded member (within cutoff)
  double folded_volume_m3 = 0.0;    ///< sum of its compartments, folded
  double unstressed_volume_m3 = 0.0;///< sum of its compartments, unstressed mesh
  double design_volume_m3 = 0.0;    ///< sum of analytic design volumes
};

/// One report per member; min distance searched within `cutoff_m`.
std::vector<FoldReport> foldReports(const Assembly& assembly, double cutoff_m);
/// Table with one line per member.
void printFoldReports(std::ostream& out, const std::vector<FoldReport>& reports);

}  // namespace core
}  // namespace inflatable_deployment
