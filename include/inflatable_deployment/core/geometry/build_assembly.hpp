#pragma once
/// @file build_assembly.hpp
/// Scenario -> Assembly (assembly.hpp): the global mesh of every member in its unstressed and
/// folded configurations, with compartments, caps, hinges, cables, ties, joints, fixed nodes and
/// rigid bodies, numbered member after member in the order of Scenario::members.
///
/// Layouts:
/// - AssemblyLayout::Standalone: each member at its base_position_m / axis with its own fold
///   (fold_models.hpp). A tube with fix_base fixes its base ring; rigid_bodies attach to the
///   member's tip_ring (last ring) or base_ring.
/// - AssemblyLayout::IaeAntenna (METHOD 1.5): exactly 3 tubes, 1 torus, 1 lens (ConfigError
///   otherwise). Unstressed: tube bottoms on a base circle of radius
///   FoldOptions::base_circle_radius_m (0.12 m, so the three fixed round base rings do not
///   overlap) at azimuths 0, 120, 240 deg; tube tops at the torus axis points of the same
///   azimuths, so the torus plane is at z_t = sqrt(L^2 - (R - r_base)^2) (= sqrt(L^2 - R^2) for
///   r_base = 0); the lens rim in the torus plane, reflector vertex D^2/(16 f) above it, canopy
///   below. Joints are Tie links (each tube top ring node to its nearest torus node, rest length
///   = unstressed distance); cables from each reflector rim node to its nearest torus node.
///   Folded (stowed) configuration:
///   * torus: Eqs 2-6 zigzag at folded_axis_radius_m (1.8 m), lowest node at z = 0, low
///     vertices at the tube azimuths (sides must be a multiple of 6).
///   * tubes: Z-folded in `segments` (4) in their radial plane, fold axis tangential; segment
///     ends alternate between z = 0 and z = h = sqrt(L_s^2 - d^2) drifting outwards by d per
///     segment; the last segment ends inside the V of the torus low vertex, at the folded axis
///     radius and FoldOptions::tube_tip_above_vertex_m (0.2 m) above the vertex (d from a fixed
///     point so every segment keeps L_s). Base rings keep their unstressed (fixed) positions.
///   * lens: folded (fold_models.hpp) above the tubes' top creases, stowage_clearance_m higher.
///   Stowage at paper resolution: radius 1.982 m (torus creases), height 2.373 m.
///   Known limitation: the stowed joints are longer than their rest lengths (ties up to ~3.6 x,
///   cables 2.5-4.4 x: the lens sits above the tubes while the torus is at the bottom), so
///   tension-only cables and ties pull at t = 0; see the report of issue 3.

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/geometry/fold_models.hpp"
#include "inflatable_deployment/core/scenario.hpp"

namespace inflatable_deployment {
namespace core {

/// Builds the assembly of a scenario (throws ConfigError on inconsistent parameters).
Assembly buildAssembly(const Scenario& scenario);
/// Same with explicit fold-construction options.
Assembly buildAssembly(const Scenario& scenario, const geometry::FoldOptions& options);

}  // namespace core
}  // namespace inflatable_deployment
