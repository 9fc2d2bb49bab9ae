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

/// What every member sets: name, type, material and its mesh (rings x nodes per ring, refinement).
inline MemberParams member(const std::string& name, MemberType type, const std::string& material, int rings,
                           int nodes_per_ring, int refinement) {
  MemberParams m;
  m.name = name;
  m.type = type;
  m.material = material;
  m.rings = rings;
  m.nodes_per_ring = nodes_per_ring;
  m.refinement = refinement;
  return m;
}

/// The validation tube: R1 = 12 mm, L = 200 mm, 21 x 12, folded in half at 40 deg.
inline MemberParams validationTube(double arc_radius = 0.0) {
  MemberParams t = member("tube", MemberType::Tube, "film", 21, 12, 1);
  t.length_m = 0.2;
  t.section_radius_m = 0.012;
  t.fold.pattern = FoldPattern::FoldInHalf;
  t.fold.segments = 2;
  t.fold.included_angle_deg = 40.0;
  t.fold.flattened_arc_radius_m = arc_radius;
  return t;
}

/// Antenna tube i (1-3): 8.0498 m x 0.06 m, 5 x 6, Z-folded in 4 (R2 = 0.24 m).
inline MemberParams antennaTube(int i, int refinement, const std::string& material) {
  MemberParams t = member("tube_" + std::to_string(i), MemberType::Tube, material, 5, 6, refinement);
  t.length_m = 8.0498;
  t.section_radius_m = 0.06;
  t.fold.pattern = FoldPattern::ZFold;
  t.fold.segments = 4;
  t.fold.flattened_arc_radius_m = 0.24;
  return t;
}

/// Antenna torus: axis radius 3.625 m, section 0.125 m, 24 x 6, zigzag of 24 sides to 1.8 m.
inline MemberParams antennaTorus(int refinement, const std::string& material) {
  MemberParams m = member("torus", MemberType::Torus, material, 24, 6, refinement);
  m.axis_radius_m = 3.625;
  m.section_radius_m = 0.125;
  m.fold.pattern = FoldPattern::Zigzag;
  m.fold.sides = 24;
  m.fold.folded_axis_radius_m = 1.8;
  m.fold.flattened_arc_radius_m = 0.5;
  return m;
}

/// Antenna lens: D = 6 m, f = 7.5 m, 8 x 24 per surface, folded to ratio 0.5, 24 sides,
/// canopy 1 mm under the reflector.
inline MemberParams antennaLens(int refinement, const std::string& material) {
  MemberParams m = member("lens", MemberType::Lens, material, 8, 24, refinement);
  m.aperture_m = 6.0;
  m.focal_length_m = 7.5;
  m.fold.pattern = FoldPattern::LensFold;
  m.fold.fold_ratio = 0.5;
  m.fold.sides = 24;
  m.fold.canopy_offset_m = 1e-3;
  return m;
}

}  // namespace member_fixtures
