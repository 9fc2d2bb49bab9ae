// IAE antenna assembly (METHOD 1.5): paper-resolution counts, refinement scaling, stowage
// envelope, folded strain, contact-free start, closed outward compartments.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "inflatable_deployment/core/contact/contact_model.hpp"
#include "inflatable_deployment/core/contact/proximity_list.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/geometry/mesh_measures.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/session.hpp"
#include "member_fixtures.hpp"
#include "test_a_fold_angles.hpp"

using namespace inflatable_deployment::core;

namespace {

Scenario antenna(int refinement = 1) {
  Scenario s;
  s.name = "iae_antenna";
  s.assembly = AssemblyLayout::IaeAntenna;
  s.materials["kapton"] = MembraneMaterial{};
  for (int i = 1; i <= 3; ++i) s.members.push_back(member_fixtures::antennaTube(i, refinement, "kapton"));
  s.members.push_back(member_fixtures::antennaTorus(refinement, "kapton"));
  s.members.push_back(member_fixtures::antennaLens(refinement, "kapton"));
  return s;
}

}  // namespace

TEST(GeometryAntenna, PaperResolutionCounts) {
  const Assembly a = buildAssembly(antenna());
  EXPECT_EQ(a.numNodes(), 596);
  EXPECT_EQ(a.numTriangles(), 1152);
  ASSERT_EQ(a.members.size(), 5u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.members[i].num_nodes, 30);
    EXPECT_EQ(a.members[i].num_triangles, 48);
  }
  EXPECT_EQ(a.members[3].num_nodes, 144);
  EXPECT_EQ(a.members[3].num_triangles, 288);
  EXPECT_EQ(a.members[4].num_nodes, 362);
  EXPECT_EQ(a.members[4].num_triangles, 720);
  EXPECT_EQ(a.compartments.size(), 3u * 4u + 24u + 1u);
  EXPECT_EQ(a.hinges.size(), 3u * 3u + 24u);
  EXPECT_EQ(a.cables.size(), 24u);
  EXPECT_EQ(a.ties.size(), 18u);
  EXPECT_EQ(a.fixed_nodes.size(), 18u);
  EXPECT_EQ(a.joints.size(), 6u);
  EXPECT_GE(a.compartmentIndex("torus_23"), 0);
  EXPECT_GE(a.hingeIndex("tube_2_hinge_2"), 0);
  EXPECT_GE(a.hingeIndex("torus_hinge_0"), 0);
  EXPECT_GE(a.compartmentIndex("lens"), 0);
}

TEST(GeometryAntenna, RefinementScaling) {
  // Refinement r: tube (4r+1) x 6r, torus 24r x 6r, lens 2 + (16r-1) x 24r nodes.
  for (int r : {2, 3}) {
    const Assembly a = buildAssembly(antenna(r));
    EXPECT_EQ(a.members[0].num_nodes, (4 * r + 1) * 6 * r);
    EXPECT_EQ(a.members[0].num_triangles, 2 * 6 * r * 4 * r);
    EXPECT_EQ(a.members[3].num_nodes, 24 * r * 6 * r);
    EXPECT_EQ(a.members[3].num_triangles, 2 * 24 * r * 6 * r);
    EXPECT_EQ(a.members[4].num_nodes, 2 + (16 * r - 1) * 24 * r);
    EXPECT_EQ(a.members[4].num_triangles, 2 * 24 * r * (2 * 8 * r - 1));
  }
}

TEST(GeometryAntenna, UnstressedLayout) {
  const Assembly a = buildAssembly(antenna());
  // Torus plane from the tube length and the base circle (r_base = 0.12 m).
  const double z_t = std::sqrt(8.0498 * 8.0498 - (3.625 - 0.12) * (3.625 - 0.12));
  const MemberMesh& torus = a.members[3];
  double zmean = 0.0;
  for (int i = torus.first_node; i < torus.first_node + torus.num_nodes; ++i) zmean += a.unstressed(2, i);
  EXPECT_NEAR(zmean / torus.num_nodes, z_t, 1e-9);
  // Tube tops at the torus axis, 120 deg apart; tube length preserved.
  for (int t = 0; t < 3; ++t) {
    Vec3 top = Vec3::Zero(), base = Vec3::Zero();
    for (int id : a.members[t].rings.back()) top += a.unstressed.col(id) / 6.0;
    for (int id : a.members[t].rings.front()) base += a.unstressed.col(id) / 6.0;
    EXPECT_NEAR((top - base).norm(), 8.0498, 1e-9);
    EXPECT_NEAR(std::hypot(top.x(), top.y()), 3.625, 1e-9);
    EXPECT_NEAR(std::atan2(top.y(), top.x()), std::remainder(2.0 * kPi * t / 3.0, 2.0 * kPi), 1e-9);
  }
  // Reflector vertex D^2/(16 f) = 0.3 m above the rim plane.
  const MemberMesh& lens = a.members[4];
  EXPECT_NEAR(a.unstressed(2, lens.rings.front()[0]) - z_t, 0.3, 1e-12);
  EXPECT_NEAR(a.unstressed(2, lens.rings.back()[0]) - z_t, -0.3, 1e-12);
  // Ties and cables at their unstressed distances, cables to the inner torus side (0.5 m).
  for (const auto& c : a.cables) EXPECT_NEAR(c.rest_length_m, 0.5, 1e-9);
  // Ties: a ball joint per tube, its tip ring tied to one node of the torus section (the tube
  // ring's radius 0.06 m plus the section's 0.125 m bound a tie by 0.185 m), exactly at their
  // design length in the stowed configuration too (no closing needed).
  for (const auto& t : a.ties) {
    EXPECT_LT(t.rest_length_m, 0.185);
    EXPECT_NEAR((a.folded.col(t.node_a) - a.folded.col(t.node_b)).norm(), t.rest_length_m, 1e-9);
  }
  for (size_t k = 0; k < a.ties.size(); ++k) EXPECT_EQ(a.ties[k].node_b, a.ties[k - k % 6].node_b) << "tie " << k;
  // The three joints are tied alike (the 120-degree symmetry of the layout): the same rest and
  // stowed lengths, tie by tie in ring order (round-off once tied tube_1's two nodes equidistant
  // from two torus nodes to the far side of the flattened section: 0.56 m stowed instead of 0.25).
  ASSERT_EQ(a.ties.size(), 18u);
  for (int k = 0; k < 6; ++k) {
    const Tie& first = a.ties[static_cast<size_t>(k)];
    for (int tube = 1; tube < 3; ++tube) {
      const Tie& other = a.ties[static_cast<size_t>(6 * tube + k)];
      EXPECT_NEAR(other.rest_length_m, first.rest_length_m, 1e-9) << "tie " << k << " of tube " << tube;
      EXPECT_NEAR((a.folded.col(other.node_a) - a.folded.col(other.node_b)).norm(),
                  (a.folded.col(first.node_a) - a.folded.col(first.node_b)).norm(), 1e-6)
          << "tie " << k << " of tube " << tube;
    }
  }
}

TEST(GeometryAntenna, StowageAndFoldQuality) {
  const Assembly a = buildAssembly(antenna());
  const Envelope e = envelope(a.folded);
  std::cout << "stowage: radius " << e.radius_m << " m, height " << e.height_m << " m\n";
  EXPECT_LE(e.radius_m, 2.0);
  EXPECT_LE(e.height_m, 2.6);
  // Folded torus axis radius 1.8 m (vertex section centroids).
  const MemberMesh& torus = a.members[3];
  for (const auto& ring : torus.rings) {
    Vec3 c = Vec3::Zero();
    for (int id : ring) c += a.folded.col(id) / static_cast<double>(ring.size());
    EXPECT_NEAR(std::hypot(c.x(), c.y()), 1.8, 1e-9);
  }
  const auto reports = foldReports(a, 0.05);
  printFoldReports(std::cout, reports);
  // Whole-assembly clearance: no two non-adjacent triangles closer than the contact thickness h*
  // the default rule derives (half the smallest layer spacing: the tube crease layers, 0.30 mm).
  // The stowed tube tips sit inside the flattened torus section they are tied to: triangles on the
  // two sides of a joint are adjacent (contact leaves them out, ContactExclusions).
  const contact::ContactExclusions exclusions = contact::contactExclusions(a, NodeNeighbours(a.triangles, a.numNodes()));
  std::pair<int, int> pair{-1, -1};
  const double d = minNonAdjacentDistance(a.folded, a.triangles, 0.05, {}, &pair, exclusions.joint);
  const double thickness = contact::ContactModel::resolve(ContactParams{}, a).thickness_m;
  std::cout << "min non-adjacent distance " << d << " m (triangles " << pair.first << ", " << pair.second << "), h* "
            << thickness << " m\n";
  EXPECT_GT(thickness, 1e-4);
  EXPECT_GT(d, thickness);
}

TEST(GeometryAntenna, ClosedCompartmentsAndJoints) {
  const Assembly a = buildAssembly(antenna());
  // Every compartment closed and outward: translation-invariant positive volume, unstressed
  // volume = closed form of the polyhedral mesh (hexagonal prisms, polygonal torus, lens).
  Positions shifted = a.unstressed;
  shifted.colwise() += Vec3(1.0, -2.0, 0.5);
  const double hexagon = 1.5 * std::sqrt(3.0) * 0.06 * 0.06;
  const double torus_side = 24 * std::sin(2.0 * kPi / 24) * 3.625 * 1.5 * std::sqrt(3.0) * 0.125 * 0.125 / 24.0;
  for (size_t c = 0; c < a.compartments.size(); ++c) {
    const Compartment& comp = a.compartments[c];
    const double v = compartmentVolume(a, static_cast<int>(c), a.unstressed);
    EXPECT_NEAR(compartmentVolume(a, static_cast<int>(c), shifted), v, 1e-9 * v) << comp.name;
    EXPECT_GT(compartmentVolume(a, static_cast<int>(c), a.folded), 0.0) << comp.name;
    const MemberType type = a.members[comp.member].type;
    if (type == MemberType::Tube) {
      EXPECT_NEAR(v, hexagon * 8.0498 / 4.0, 1e-12) << comp.name;
    }
    if (type == MemberType::Torus) {
      EXPECT_NEAR(v, torus_side, 1e-12) << comp.name;
    }
  }
  // Hinges. Torus hinges at the zigzag vertices: the Eqs 2-6 polygon's vertex angle (58.85 deg,
  // test_a_fold_angles.hpp), to round-off. Tube hinges: folded back (an acute included angle); at
  // paper resolution every interior tube ring is a crease moved off the fold polyline, so their
  // ring-centroid measure has no closed form here (the polyline's is checked on the refined
  // Z-fold in test_geometry_members.cpp).
  const double torus_angle = fold_angles::torusZigzagIncludedAngleDeg(3.625, 24, 1.8);
  int torus_hinges = 0, tube_hinges = 0;
  for (const Hinge& h : a.hinges) {
    if (a.members[static_cast<size_t>(h.member)].type == MemberType::Torus) {
      EXPECT_NEAR(h.initial_included_angle_deg, torus_angle, 1e-9) << h.name;
      ++torus_hinges;
    } else {
      EXPECT_GT(h.initial_included_angle_deg, 0.0) << h.name;
      EXPECT_LT(h.initial_included_angle_deg, 90.0) << h.name;
      ++tube_hinges;
    }
  }
  EXPECT_EQ(torus_hinges, 24);
  EXPECT_EQ(tube_hinges, 9);
  // Joint frames: base and torus joint of every tube.
  for (const char* name : {"tube_1_base", "tube_2_torus", "tube_3_base"}) {
    bool found = false;
    for (const auto& j : a.joints) found = found || j.name == name;
    EXPECT_TRUE(found) << name;
  }
  // Fixed base rings keep their unstressed positions.
  for (int id : a.fixed_nodes) EXPECT_EQ((a.folded.col(id) - a.unstressed.col(id)).norm(), 0.0);
  // Folded lengths of the joints (reported; cables are tension-only, ties stiff).
  double tie_max = 0.0, cable_min = 1e9, cable_max = 0.0;
  for (const auto& t : a.ties) tie_max = std::max(tie_max, (a.folded.col(t.node_a) - a.folded.col(t.node_b)).norm() / t.rest_length_m);
  for (const auto& c : a.cables) {
    const double r = (a.folded.col(c.node_a) - a.folded.col(c.node_b)).norm() / c.rest_length_m;
    cable_min = std::min(cable_min, r);
    cable_max = std::max(cable_max, r);
  }
  std::cout << "folded/rest: ties max " << tie_max << ", cables " << cable_min << " .. " << cable_max << "\n";
}

// joints.lens_restraint_release_s: cords from every rim node of the folded lens to its two
// apexes, each at its stowed length, none without the key.
TEST(GeometryAntenna, LensRestraintCordsFromTheRimToTheApexes) {
  Scenario s = antenna();
  EXPECT_TRUE(buildAssembly(s).restraints.empty());
  s.joints.lens_restraint_release_s = 6.0;
  const Assembly a = buildAssembly(s);
  const MemberMesh& lens = a.members[static_cast<size_t>(a.memberIndex("lens"))];
  const IndexList& rim = lens.rings[8];
  ASSERT_EQ(a.restraints.size(), 2 * rim.size());
  for (size_t k = 0; k < a.restraints.size(); ++k) {
    const CableElement& c = a.restraints[k];
    EXPECT_EQ(c.node_a, rim[k % rim.size()]);
    EXPECT_EQ(c.node_b, k < rim.size() ? lens.rings.front().front() : lens.rings.back().front());
    EXPECT_NEAR(c.rest_length_m, (a.folded.col(c.node_a) - a.folded.col(c.node_b)).norm(), 1e-12);
    // about the folded rim's radius (1.5 m), well under the design's 3 m
    EXPECT_LT(c.rest_length_m, 1.6);
    EXPECT_GT(c.rest_length_m, 1.4);
  }
}

// Deployment measures (summary.json, members.csv) of the unstressed antenna: the design values.
// The lens's nodes lie on the paraboloid, so its RMS error is 0 and the fit returns f; its rim
// is the 24-gon of radius 3 m. A lens shrunk by 1/2 in its plane about the axis measures a rim
// of 3 m and a best-fit focal length 1/4 of the design's (z = h - rho^2 / 4f with rho halved).
TEST(GeometryAntenna, DeploymentMeasuresOfTheDesign) {
  Scenario s = antenna();
  const Model model = buildModel(s, buildAssembly(s));
  const std::vector<MemberMeasures> m = measureMembers(model, model.assembly.unstressed);
  ASSERT_EQ(m.size(), 5u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m[static_cast<size_t>(i)].tube_length_m, 8.0498, 1e-9);
    EXPECT_EQ(m[static_cast<size_t>(i)].measure, m[static_cast<size_t>(i)].tube_length_m);
  }
  EXPECT_NEAR(m[3].torus_outer_diameter_m, 7.5, 1e-9);
  EXPECT_NEAR(m[3].torus_inner_diameter_m, 7.0, 1e-9);
  EXPECT_NEAR(m[4].lens_rms_error_m, 0.0, 1e-12);
  EXPECT_NEAR(m[4].lens_best_fit_focal_length_m, 7.5, 1e-9);
  EXPECT_NEAR(m[4].lens_rim_diameter_m, 6.0, 1e-9);
  EXPECT_EQ(m[4].measure, m[4].lens_rim_diameter_m);
  Positions x = model.assembly.unstressed;
  const MemberMesh& lens = model.assembly.members[4];
  for (int i = lens.first_node; i < lens.first_node + lens.num_nodes; ++i) x.block<2, 1>(0, i) *= 0.5;
  const std::vector<MemberMeasures> shrunk = measureMembers(model, x);
  EXPECT_NEAR(shrunk[4].lens_rim_diameter_m, 3.0, 1e-9);
  EXPECT_NEAR(shrunk[4].lens_best_fit_focal_length_m, 7.5 / 4.0, 1e-9);
  EXPECT_GT(shrunk[4].lens_rms_error_m, 0.1);
}
