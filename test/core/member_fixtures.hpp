#pragma once
/// @file member_fixtures.hpp
/// Member parameters of the two shipped scenarios (config/tube_validation.yaml and
/// config/iae_antenna.yaml, METHOD.md 1.5-1.6) built in code, shared by the geometry and export
/// tests so that they do not depend on the YAML files.

#include <string>

#include "inflatable_deployment/core/scenario.hpp"

namespace member_fixtures {

using inflatable_deployment::core::FoldPattern;
using inflatable_deployment::core::MemberParams;
using inflatable_deployment::core::MemberType;
using inflatable_deployment::core::MembraneMaterial;
using inflatable_deployment::core::Scenario;

/// A scenario of one member and its material (default MembraneMaterial).
inline Scenario singleMemberScenario(const MemberParams& m, const std::string& name = "test") {
  Scenario s;
  s.name = name;
  s.materials[m.material] = MembraneMaterial{};
  s.members.push_back(m);
  return s;
}

/// The validation tube: R1 = 12 mm, L = 200 mm, 21 x 12, folded in half at 40 deg.
inline MemberParams validationTube(double arc_radius = 0.0) {
  MemberParams t;
  t.name = "tube";
  t.type = MemberType::Tube;
  t.material = "film";
  t.length_m = 0.2;
  t.section_radius_m = 0.012;
  t.rings = 21;
  t.nodes_per_ring = 12;
  t.fold.pattern = FoldPattern::FoldInHalf;
  t.fold.segments = 2;
  t.fold.included_angle_deg = 40.0;
  t.fold.flattened_arc_radius_m = arc_radius;
  return t;
}

/// Antenna tube i (1-3): 8.0498 m x 0.06 m, 5 x 6, Z-folded in 4 (R2 = 0.24 m).
inline MemberParams antennaTube(int i, int refinement, const std::string& material) {
  MemberParams t;
  t.name = "tube_" + std::to_string(i);
  t.type = MemberType::Tube;
  t.material = material;
  t.length_m = 8.0498;
  t.section_radius_m = 0.06;
  t.rings = 5;
  t.nodes_per_ring = 6;
  t.refinement = refinement;
  t.fold.pattern = FoldPattern::ZFold;
  t.fold.segments = 4;
  t.fold.flattened_arc_radius_m = 0.24;
  return t;
}

/// Antenna torus: axis radius 3.625 m, section 0.125 m, 24 x 6, zigzag of 24 sides to 1.8 m.
inline MemberParams antennaTorus(int refinement, const std::string& material) {
  MemberParams m;
  m.name = "torus";
  m.type = MemberType::Torus;
  m.material = material;
  m.axis_radius_m = 3.625;
  m.section_radius_m = 0.125;
  m.rings = 24;
  m.nodes_per_ring = 6;
  m.refinement = refinement;
  m.fold.pattern = FoldPattern::Zigzag;
  m.fold.sides = 24;
  m.fold.folded_axis_radius_m = 1.8;
  m.fold.flattened_arc_radius_m = 0.5;
  return m;
}

/// Antenna lens: D = 6 m, f = 7.5 m, 8 x 24 per surface, folded to ratio 0.5, 24 sides,
/// canopy 1 mm under the reflector.
inline MemberParams antennaLens(int refinement, const std::string& material) {
  MemberParams m;
  m.name = "lens";
  m.type = MemberType::Lens;
  m.material = material;
  m.aperture_m = 6.0;
  m.focal_length_m = 7.5;
  m.rings = 8;
  m.nodes_per_ring = 24;
  m.refinement = refinement;
  m.fold.pattern = FoldPattern::LensFold;
  m.fold.fold_ratio = 0.5;
  m.fold.sides = 24;
  m.fold.canopy_offset_m = 1e-3;
  return m;
}

}  // namespace member_fixtures
