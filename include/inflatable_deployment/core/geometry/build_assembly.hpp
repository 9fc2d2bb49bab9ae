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
///   below. Joints are Tie links (rest length = unstressed distance). Folded: each tube's tip ring
///   is tied to one node P of the torus section at its azimuth, a ball joint (tubeTipJoint in the
///   .cpp: the stowed tube comes down into the torus bent back by about 135 degrees, which a joint
///   clamping the tip's direction would have to undo by rolling the pressurised torus section),
///   with the stowed ties exactly at their design length. Unfolded: each tip node to its nearest
///   torus node. Cables from each reflector rim node to its nearest torus node.
///   Folded (stowed) configuration:
///   * torus: Eqs 2-6 zigzag at folded_axis_radius_m (1.8 m), low vertices at the tube azimuths
///     (sides must be a multiple of 6), at the height where the tubes' last segments meet them.
///   * tubes: Z-folded in 4 segments in their radial plane, fold axis tangential. Band 0
///     continues the fixed round base along the design axis (so it is not twisted); the last
///     segment comes down into the torus vertex section, the tip ring where its ties are exact;
///     the third crease is 2 x FoldOptions::tube_fold_drift_m (0.1 m) further out than the first
///     and level with it; the bottom crease between them keeps both segments' length. Crease gap
///     FoldOptions::antenna_tube_crease_gap_ratio x R1. Base rings keep their unstressed (fixed)
///     positions. The tips overlap the torus section they are tied into (a joint pair, left out
///     of contact).
///   * lens: folded (fold_models.hpp) above the tubes' top creases, stowage_clearance_m higher.
///   Stowage at paper resolution: radius 1.973 m (torus creases), height 2.355 m.
///   Known limitation: the stowed cables are 2.3-4.1 x their rest lengths (the lens sits above
///   the tubes while the torus is at the bottom), so they are drawn in over
///   joints.closing_time_s (see cable.hpp); the mechanism's work is booked as external work
///   (ForceTerm::drivenWork).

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
