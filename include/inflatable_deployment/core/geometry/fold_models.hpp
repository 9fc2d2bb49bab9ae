#pragma once
/// @file fold_models.hpp
/// Parametric fold models of the three members (METHOD.md section 1): for each member the
/// unstressed (design) mesh and the folded (initial) mesh with identical topology, as pure
/// functions of MemberParams / FoldParams plus a placement.
///
/// Constructions (all lengths SI):
/// - **Tube** (1.1): rings x nodes_per_ring, refinement r -> (rings-1) r + 1 rings of
///   nodes_per_ring r nodes. Unstressed ring i at axial distance L i/(n_ring-1), node j at angle
///   2 pi j / n_c in the (e1, e2) plane. Folded: the axis becomes a polyline of `segments`
///   straight pieces of length L/k whose vertices are the fold rings (they must lie on mesh
///   rings: k divides n_ring - 1, else ConfigError). Every ring is a section of Eq 1
///   (flattenedRing, chord-preserving) with the width along the fold axis e1 and the thickness in
///   the fold plane: interior rings use R2 (flattened_arc_radius_m, default 4 R1); fold rings are
///   creases pressed down to a layer gap tubeCreaseGap() (0.25 R1, at most 0.5 x ring spacing)
///   and bent about their outer layer: the crease section is moved towards the inside of the fold
///   by its half-thickness, so the outer layer passes through the fold vertex and keeps its length
///   while the inner layer is shortened (compression, slack under the wrinkling model) -- a centred
///   mitre would instead stretch the outer layer by (gap/2) sin(deflection/2) / ring spacing and
///   spring back at the first step. Both end rings stay round (a fixed base and a rigid tip body
///   cannot change shape); the curvature is tapered linearly from the crease over
///   FoldOptions::tube_crease_taper_fraction of the segment and from a round end over the rest.
///   The crease ring's frame bisects the two segments (tangent = normalised sum of the segment
///   directions). Hinge included angles are measured between ring centroids (as HingeTerm does);
///   buildStandaloneMember corrects the fold_in_half deflection so that this measure is exactly
///   included_angle_deg.
///   fold_in_half: segment 0 stays on the axis, segment 1 is rotated about e1 by the deflection
///   180 - included_angle_deg. z_fold: segment 0 stays on the axis, segments 1.. alternate
///   down/up, tilted by zfold_tilt_deg (0: the smallest tilt giving a stacking pitch of
///   FoldOptions::zfold_pitch_ratio x R1), drifting along -e2.
/// - **Torus** (1.2): sections = rings x r, nodes_per_section = nodes_per_ring x r, axis circle
///   radius R about the placement axis; sections ordered by azimuth (axis tangent +e_phi), node m
///   at angle 2 pi m / n_s from the outward radial direction towards -axis. Folded (zigzag): the
///   axis is the polygon of Eqs 2-6 (ZigzagPolygon, vertex 0 low); sections at the vertices are
///   creases, the others Eq 1 sections, width along the radial direction of the side. A crease
///   ring's width is the intersection line of the adjacent sides' layer planes (no twist).
/// - **Lens** (1.3): reflector z = d - rho^2/(4 f) (d = D^2/(16 f), rim plane z = 0, vertex on
///   +axis), canopy its mirror image; rings at rho_i = (D/2) i / n_r, i = 1..n_r (ring n_r is the
///   shared rim), plus one apex node per surface; MemberGeometry::rings lists the apex as a
///   one-node ring: {apex}, reflector rings 1..n_r (rim), canopy rings n_r-1..1, {canopy apex}.
///   Folded (foldLens): (1) nest: canopy nodes at their mirror partners on the reflector;
///   (2) meridional fold: radii scaled by fold_ratio, with a zigzag along the axis alternating
///   ring by ring that returns part of the meridian length (a fold at every ring); the profile height is scaled by fold_ratio too; (3) circumferential zigzag of `sides` = nodes per ring
///   alternating offsets along the axis (each latitude circle becomes the zigzag polygon of
///   Eqs 2-6 at radius fold_ratio rho, its chords kept exactly when the height budget allows);
///   both amplitudes are scaled by one factor so the folded lens height stays below
///   fold.max_height_m (default FoldOptions::lens_max_height_m); finally the canopy is offset canopy_offset_m inwards along
///   the mitred normal of the folded reflector (so the layer gap is canopy_offset_m everywhere).
///   The folded lens is a graph over the (radius, azimuth) disk, so it cannot interpenetrate;
///   its edges are shortened (compression, taken up as slack by the wrinkling model), never
///   noticeably stretched.
///   Folded (pleatLens, pattern lens_pleat, the antenna's; lens_pleat.cpp): the reflector becomes
///   a nested accordion, solved for the least edge strain with no triangle stretched:
///   - the mesh: on the rising half of every pleat period (from its inner meridian towards its
///     outer one) the quads take the mirrored diagonal (lensDiagonalMirrored), so the diagonals
///     are mirror-symmetric about every pleat's inner and outer meridian planes, as the pleat is;
///   - every ring is a star polygon in azimuth: `sides` / 2 points, the pleat's inner nodes
///     on their unstressed meridian planes, the outer ones free in azimuth within
///     lens_pleat_azimuth_slack of the node spacing, each node at its own radius and height
///     (one set per ring and per node of a pleat period, so the fold keeps the pleat's symmetry);
///   - the rings alternate between the top and the bottom of the height budget (the meridian's
///     accordion), and each ring's star lies outside the one before it;
///   - Levenberg-Marquardt minimises the edges' strain (stretch weighted
///     lens_pleat_tension_weight x shortening) and every triangle's largest principal Green
///     strain when positive (weight lens_pleat_stretch_weight: edges at length or shortened do
///     not keep a sheared triangle from being stretched across them), with barriers keeping
///     non-adjacent reflector triangles layer_clearance_m apart and every face's unit normal at
///     an axial component of at least lens_pleat_min_normal_z, within radius fold_ratio x D / 2
///     and the height budget. It starts from an accordion that satisfies both, presolved with
///     soft weights and no clearance barrier (lens_pleat_presolve_*; kept only if free of
///     intersection), and never accepts a step that makes two triangles intersect or a face
///     turn over;
///   - so the reflector stays a graph over the rim plane, and step (1) of METHOD.md 1.3 applies as
///     written: the canopy is its mirror image translated canopy_offset_m down the axis (an
///     isometry of the reflector: the canopy's strains are the reflector's), clear of every
///     reflector face by canopy_offset_m x lens_pleat_min_normal_z.
///   The member's own mesh is solved, refined or not (sides = nodes per ring keeps one pleat per
///   two nodes). Antenna (fold_ratio 0.35, canopy 15 mm under): RMS edge strain 10.6 %, max
///   16.2 %, no edge stretched and no triangle stretched in any direction (largest principal
///   strain 5e-5), 0.30 mm between layers, about 6 s to solve, against lens_fold's 39.8 % /
///   43.9 %; at refinement 2 with sides 48, 7.5 % / 11.4 %, about 20 s. Why not less: the
///   graph over the rim plane (what lets the canopy nest by translation without crossing) is
///   what binds. Without it the same unknowns reach 1.6 % strain, through the reflector itself.

#include <string>
#include <vector>

#include "inflatable_deployment/core/scenario.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

/// Fold-construction constants (parameters with defaults, not buried literals).
struct FoldOptions {
  double crease_gap_ratio = 0.2;      ///< layer gap of a crease ring / section radius [-]
  /// Cap of the crease gap / ring spacing [-]: a crease is a mitre, the layers at +-gap/2 stretch
  /// the neighbouring edges by about (gap/2) sin(deflection/2) / spacing (<= 6 %).
  double crease_gap_spacing_ratio = 0.12;
  int taper_rings = 5;                ///< torus: rings over which the section curvature is tapered (at most half a side)
  /// Torus crease section scale deficit [-]: the flattened crease ring is drawn (1 - shrink) times
  /// its size, so its ring edges are slightly slack and the sheared straight sides stay slack
  /// (max principal strain <= 0) instead of wrinkling in tension (see foldTorus).
  double torus_crease_shrink = 0.07;
  /// Tube crease layer gap / section radius [-]: the crease is bent about its outer layer (see
  /// foldTube), so the gap costs compression of the inner layer, not tension; 0.25 R1 keeps the
  /// folded layers millimetres apart and h* a sensible fraction of them.
  double tube_crease_gap_ratio = 0.25;
  /// Cap of the tube crease gap / ring spacing [-]: the inner layer of the crease is shortened by
  /// about gap sin(deflection/2) / ring spacing (<= 50 %, it never folds past its neighbour ring).
  double tube_crease_gap_spacing_ratio = 0.5;
  /// Fraction of a tube segment's rings over which the crease section is tapered to Eq 1 [-]; the
  /// round -> Eq 1 taper at a free end takes the rest of the segment.
  double tube_crease_taper_fraction = 0.3;
  double zfold_pitch_ratio = 3.0;     ///< z_fold stacking pitch / R1 when zfold_tilt_deg = 0 [-]
  double lens_max_height_m = 0.45;    ///< folded lens height budget [m]
  /// lens_pleat: weight of a stretched edge's strain against a shortened one's [-] (stretch
  /// stores strain energy released at the first step; shortening is slack under wrinkling).
  double lens_pleat_tension_weight = 1000.0;
  /// lens_pleat: weight of a clearance deficit (clearance - d) / clearance against a strain [-].
  double lens_pleat_clearance_weight = 10.0;
  /// lens_pleat: azimuth offsets of the pleats' outer nodes at most this fraction of the node
  /// spacing [-] (0: every node on its unstressed meridian plane).
  double lens_pleat_azimuth_slack = 0.45;
  /// lens_pleat: every reflector face keeps its unit normal's axial component at least this [-],
  /// so the canopy translated canopy_offset_m down the axis clears it by offset x this.
  double lens_pleat_min_normal_z = 0.02;
  int lens_pleat_max_iterations = 300;  ///< lens_pleat: Levenberg-Marquardt iterations at most
  /// lens_pleat: weight of a triangle's largest principal Green strain, when positive, against an
  /// edge's strain [-]: with the edges all at length or shortened a triangle can still be
  /// sheared and stretched across them (tension the membrane stores: 145 kJ in the antenna's lens
  /// without this residual, its triangles stretched by up to 19.6 %).
  double lens_pleat_stretch_weight = 100.0;
  /// lens_pleat presolve (no clearance barrier): stretched edges weighted this x shortened ones [-].
  double lens_pleat_presolve_tension_weight = 30.0;
  /// lens_pleat presolve: the face-tilt barrier's weight, per unit of n_z below the bound [-].
  double lens_pleat_presolve_normal_weight = 10.0;
  int lens_pleat_presolve_iterations = 300;  ///< lens_pleat presolve: iterations at most
  // IAE antenna layout (METHOD 1.5)
  double base_circle_radius_m = 0.12; ///< tube bottoms on this circle about the base point [m]
  /// Antenna tubes (one band of triangles per segment at paper resolution): crease layer gap / R1
  /// [-]. A band between a ring perpendicular to it (the fixed round base) and an edge-on crease
  /// ring is sheared by about gap / ring chord: measured per tube, 0.25 stores 1.13 kJ, 0.1 (6 mm
  /// for R1 = 60 mm) 191 J, 0.05 56 J; 0.1 leaves the layers 0.32 mm apart (h* 0.16 mm) and
  /// gave the fewest crossings in the first 10 ms of the antenna run (75 against 99 and 129).
  double antenna_tube_crease_gap_ratio = 0.1;
  double tube_fold_drift_m = 0.1;     ///< antenna tubes: outward drift of each middle segment (third crease 2 x this beyond the first) [m]
  double stowage_clearance_m = 0.03;  ///< vertical gaps between stowed members [m]
};

/// A straight-line placement: origin and an orthonormal frame (e3 = member axis).
struct Placement {
  Vec3 origin = Vec3::Zero();
  Vec3 e1 = Vec3::UnitX();
  Vec3 e2 = Vec3::UnitY();
  Vec3 e3 = Vec3::UnitZ();
  /// Frame with e3 along `axis` and e1 the projection of `reference` (x, or y if nearly parallel).
  static Placement fromAxis(const Vec3& origin, const Vec3& axis);
  Vec3 toGlobal(const Vec3& local) const { return origin + local.x() * e1 + local.y() * e2 + local.z() * e3; }
  Vec3 dirToGlobal(const Vec3& local) const { return local.x() * e1 + local.y() * e2 + local.z() * e3; }
};

/// A virtual cap of one member (local ring index, compartments local to the member).
struct LocalCap {
  int ring = 0;                    ///< index into MemberGeometry::rings
  bool reversed = false;           ///< ring order reversed (normal along -axis)
  int inside = -1;                 ///< member-local compartment the normal points out of
  int outside = -1;                ///< member-local compartment the normal points into
};

/// A fold line of one member (member-local indices).
struct LocalHinge {
  int ring = 0;
  int ring_a = 0;
  int ring_b = 0;
  int compartment_a = 0;
  int compartment_b = 0;
  double included_angle_deg = 180.0;
};

/// One member's mesh in member-local node numbering (0 .. num_nodes-1), global coordinates.
struct MemberGeometry {
  Positions unstressed;               ///< [m] 3 x n
  Positions folded;                   ///< [m] 3 x n
  Triangles triangles;                ///< 3 x m, outward CCW
  std::vector<int> triangle_compartment;  ///< (m) member-local compartment
  int num_compartments = 1;
  std::vector<double> compartment_volume_m3;  ///< analytic design volume per compartment
  std::vector<IndexList> rings;       ///< local node rings (see MemberMesh::rings)
  std::vector<LocalCap> caps;
  std::vector<LocalHinge> hinges;
  /// Nodes of each compartment's segment (tube / torus), used for Hinge::nodes_a/b.
  std::vector<IndexList> segment_nodes;
};

/// Layer gap of a torus crease ring: min(crease_gap_ratio R, crease_gap_spacing_ratio x ring spacing) [m].
double creaseGap(const FoldOptions& options, double section_radius_m, double ring_spacing_m);
/// Layer gap of a tube crease ring: min(tube_crease_gap_ratio R, tube_crease_gap_spacing_ratio x ring spacing) [m].
double tubeCreaseGap(const FoldOptions& options, double section_radius_m, double ring_spacing_m);

/// Mesh resolution after refinement.
int tubeRingCount(const MemberParams& member);       ///< (rings-1) r + 1
int ringNodeCount(const MemberParams& member);       ///< nodes_per_ring r
int torusSectionCount(const MemberParams& member);   ///< rings r
int lensRingCount(const MemberParams& member);       ///< rings r (per surface, rim included)

/// Effective R2 of Eq 1 (flattened_arc_radius_m or 4 R1).
double flattenedArcRadius(const MemberParams& member);

/// Unstressed tube mesh at `placement` with folded = unstressed (no fold applied yet).
MemberGeometry tubeUnstressed(const MemberParams& member, const Placement& placement);

/// Folded tube along an axis polyline: vertices[0] = base centre, vertices[k] = fold points,
/// vertices.back() = tip centre (k+1 points for k = segments), fold axis `width_dir` (global,
/// perpendicular to every segment). The base ring keeps its unstressed position.
void foldTube(const MemberParams& member, const FoldOptions& options, const std::vector<Vec3>& vertices,
              const Vec3& width_dir, MemberGeometry& geometry);

/// Polyline of the standalone tube fold (fold_in_half / z_fold) in member-local coordinates.
std::vector<Vec3> tubeFoldPolylineLocal(const MemberParams& member, const FoldOptions& options);

/// Unstressed torus about `placement` (centre origin, normal e3); folded = unstressed.
MemberGeometry torusUnstressed(const MemberParams& member, const Placement& placement);

/// Folded torus: Eqs 2-6 polygon about `placement` (vertex 0 at azimuth of e1, low),
/// its centre raised by `centre_offset` along e3.
void foldTorus(const MemberParams& member, const FoldOptions& options, const Placement& placement,
               double centre_offset_m, MemberGeometry& geometry);

/// Unstressed lens: rim centre at placement origin, reflector vertex along +e3. Its quads'
/// diagonals follow lensDiagonalMirrored (so they depend on the fold pattern).
MemberGeometry lensUnstressed(const MemberParams& member, const Placement& placement);

/// Whether the lens quads between meridians j and j+1 (of n per ring) take the mirrored diagonal
/// (i, j+1)-(i+1, j) instead of (i, j)-(i+1, j+1): for lens_pleat with a valid `sides`, on the
/// rising half of every pleat period 2 n / sides (j mod period < period / 2), so that the
/// diagonals are mirror-symmetric about each pleat's inner and outer meridian planes; lens_fold
/// keeps one direction everywhere.
bool lensDiagonalMirrored(const MemberParams& member, int nodes_per_ring, int j);

/// Whether lens_pleat's `sides` fits a ring of n nodes: even, >= 4, at most n and dividing 2 n
/// (one pleat period, 2 n / sides nodes, per two sides). pleatLens rejects any other.
bool pleatSidesValid(int sides, int nodes_per_ring);

/// lens_pleat's unknowns for nr rings of n nodes folded into `sides` (valid): the apex height,
/// then a radius, a height and an azimuth offset per ring and per node of one pleat period.
int pleatUnknowns(int sides, int rings, int nodes_per_ring);

/// Folded lens (construction in the file doc) with rim centre at `placement`.
void foldLens(const MemberParams& member, const FoldOptions& options, const Placement& placement,
              MemberGeometry& geometry);

/// Pleated lens (lens_pleat, construction in the file doc) with rim centre at `placement`.
void pleatLens(const MemberParams& member, const FoldOptions& options, const Placement& placement,
               MemberGeometry& geometry);

/// Builds one member standalone at its base_position_m / axis, folded by its own FoldParams.
MemberGeometry buildStandaloneMember(const MemberParams& member, const FoldOptions& options);

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
