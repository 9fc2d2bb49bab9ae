// Standalone fold models: validation tube (METHOD 1.6), Z-folded tube, torus, lens. Closed,
// outward-oriented compartments (divergence-theorem volumes against the analytic ones), fold
// angles, strain bounds, contact-free folded meshes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <iostream>
#include <set>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/geometry/fold_models.hpp"
#include "inflatable_deployment/core/geometry/mesh_measures.hpp"
#include "config_error_fixtures.hpp"
#include "member_fixtures.hpp"
#include "test_a_fold_angles.hpp"

using namespace inflatable_deployment::core;

namespace {

using config_error_fixtures::configErrorKey;
using member_fixtures::antennaLens;
using member_fixtures::antennaTorus;
using member_fixtures::singleMemberScenario;
using member_fixtures::validationTube;

/// Every compartment closed (volume invariant under translation) and equal to `exact` (the
/// closed-form volume of the polyhedral mesh) to round-off.
void expectClosedVolumes(const Assembly& a, const std::vector<double>& exact) {
  ASSERT_EQ(a.compartments.size(), exact.size());
  Positions shifted = a.unstressed;
  shifted.colwise() += Vec3(0.37, -1.3, 2.1);
  for (size_t c = 0; c < exact.size(); ++c) {
    const double v = compartmentVolume(a, static_cast<int>(c), a.unstressed);
    EXPECT_NEAR(v, exact[c], 1e-12 * exact[c]) << a.compartments[c].name;
    EXPECT_NEAR(compartmentVolume(a, static_cast<int>(c), shifted), v, 1e-9 * v) << "open surface " << a.compartments[c].name;
    Positions folded_shifted = a.folded;
    folded_shifted.colwise() += Vec3(-0.5, 0.25, 0.75);
    const double vf = compartmentVolume(a, static_cast<int>(c), a.folded);
    EXPECT_GT(vf, 0.0) << "folded compartment inside out " << a.compartments[c].name;
    EXPECT_NEAR(compartmentVolume(a, static_cast<int>(c), folded_shifted), vf, 1e-9 * v);
  }
}

}  // namespace

TEST(GeometryTube, ValidationTubeFoldInHalf) {
  for (double arc : {0.0, 0.1}) {
    Scenario s = singleMemberScenario(validationTube(arc));
    s.rigid_bodies.push_back(RigidBodyParams{"tip_column", "tube", "tip_ring", 0.0757, 0.005, 0.03});
    const Assembly a = buildAssembly(s);
    ASSERT_EQ(a.numNodes(), 21 * 12);
    ASSERT_EQ(a.numTriangles(), 2 * 12 * 20);
    ASSERT_EQ(a.compartments.size(), 2u);
    EXPECT_EQ(a.compartments[0].name, "tube_0");
    EXPECT_EQ(a.compartments[1].name, "tube_1");
    ASSERT_EQ(a.hinges.size(), 1u);
    const Hinge& h = a.hinges[0];
    EXPECT_EQ(h.name, "tube_hinge_0");
    EXPECT_NEAR(h.initial_included_angle_deg, 40.0, 1e-9);
    EXPECT_EQ(h.ring.size(), 12u);
    EXPECT_EQ(h.nodes_a.size(), 10u * 12u);
    EXPECT_EQ(h.nodes_b.size(), 10u * 12u);
    EXPECT_DOUBLE_EQ(h.section_radius_m, 0.012);
    // Measured included angle between the two segment axes in the folded mesh.
    auto centroid = [&](const IndexList& ring) {
      Vec3 c = Vec3::Zero();
      for (int id : ring) c += a.folded.col(id) / static_cast<double>(ring.size());
      return c;
    };
    const Vec3 fold = centroid(h.ring), pa = centroid(h.ring_a), pb = centroid(h.ring_b);
    EXPECT_NEAR(radToDeg(std::acos((pa - fold).normalized().dot((pb - fold).normalized()))), 40.0, 1e-9);
    // Fixed round base ring at its unstressed position; rigid column on the round tip ring.
    ASSERT_EQ(a.fixed_nodes.size(), 12u);
    for (int id : a.fixed_nodes) EXPECT_EQ((a.folded.col(id) - a.unstressed.col(id)).norm(), 0.0);
    ASSERT_EQ(a.rigid_bodies.size(), 1u);
    EXPECT_EQ(a.rigid_bodies[0].nodes, a.members[0].rings.back());
    EXPECT_DOUBLE_EQ(a.rigid_bodies[0].mass_kg, 0.0757);
    const IndexList& tip = a.members[0].rings.back();
    for (size_t j = 0; j < tip.size(); ++j) {
      const double l0 = (a.unstressed.col(tip[j]) - a.unstressed.col(tip[(j + 5) % tip.size()])).norm();
      const double l = (a.folded.col(tip[j]) - a.folded.col(tip[(j + 5) % tip.size()])).norm();
      EXPECT_NEAR(l, l0, 1e-12);  // the tip ring is moved rigidly
    }
    // Closed, outward compartments: a prism of regular 12-gons, pi R^2 L with the polygon factor.
    const double prism = 0.5 * 12 * 0.012 * 0.012 * std::sin(2.0 * kPi / 12) * 0.1;
    expectClosedVolumes(a, {prism, prism});
    EXPECT_NEAR(a.compartments[0].design_volume_m3, kPi * 0.012 * 0.012 * 0.1, 1e-15);
    // Tension (what springs back at the first step) below 4 %: the crease is bent about its outer
    // layer, which keeps its length; the round -> Eq 1 taper over the 7 end rings adds ~3 %
    // (measured 2.9 %; it was 6.3 % with the centred mitre). The inner layer of the crease is
    // shortened by about gap sin(70 deg) / ring spacing = 3 mm x 0.94 / 10 mm (measured 24 %):
    // compression, which the wrinkling model carries as slack, so it is bounded separately.
    const auto r = foldReports(a, 0.01);
    printFoldReports(std::cout, r);
    EXPECT_LT(r[0].strain.max_tensile, 0.04);
    EXPECT_LT(r[0].strain.max_compressive, 0.3);
    // Contact-free: non-adjacent triangles well apart (measured 0.55 mm; the closest pairs are
    // across the folded edges of the 3 mm crease).
    EXPECT_GT(r[0].min_distance_m, 0.3e-3);
  }
}

TEST(GeometryTube, ZFoldAndRingConstraint) {
  MemberParams t = validationTube();
  t.fold.pattern = FoldPattern::ZFold;
  t.fold.segments = 4;
  t.rings = 21;
  const Assembly a = buildAssembly(singleMemberScenario(t));
  EXPECT_EQ(a.compartments.size(), 4u);
  EXPECT_EQ(a.hinges.size(), 3u);
  EXPECT_EQ(a.caps.size(), 5u);
  const double prism = 0.5 * 12 * 0.012 * 0.012 * std::sin(2.0 * kPi / 12) * 0.05;
  expectClosedVolumes(a, {prism, prism, prism, prism});
  // Segment 0 stays on the axis, the others tilt by gamma = asin(pitch / L_s) from it, alternately
  // down and up (pitch = FoldOptions::zfold_pitch_ratio x R1 = 3 x 12 mm, L_s = 50 mm: gamma =
  // 46.05 deg): the included angle between segments 0 and 1 is gamma, between the tilted ones
  // 2 gamma. Measured from the folded mesh: each segment's axis through the centroids of its
  // first and last non-crease rings (Eq 1 sections centred on the fold polyline), to round-off.
  const double gamma = radToDeg(std::asin(3.0 * 0.012 / 0.05));
  const int per = 20 / 4;
  auto ringCentroid = [&](int ring) {
    Vec3 c = Vec3::Zero();
    for (int id : a.members[0].rings[static_cast<size_t>(ring)]) c += a.folded.col(id);
    return Vec3(c / static_cast<double>(a.members[0].rings[static_cast<size_t>(ring)].size()));
  };
  for (int s = 1; s < 4; ++s) {
    const Vec3 along_a = (ringCentroid(s * per - 1) - ringCentroid((s - 1) * per + 1)).normalized();
    const Vec3 along_b = (ringCentroid(s * per + per - 1) - ringCentroid(s * per + 1)).normalized();
    const double measured = radToDeg(std::acos(-along_a.dot(along_b)));
    const double expected = s == 1 ? gamma : 2.0 * gamma;
    EXPECT_NEAR(measured, expected, 1e-9) << "fold " << s;
    // The hinge's own measure (ring centroids, HingeTerm's) takes the crease rings, moved off the
    // polyline towards the inside of the fold by the crease half-thickness delta = 0.125 R1 =
    // 1.5 mm: each arm (L_s = 50 mm) turns by at most (delta at either end) / L_s, so the measure
    // is within 2 x 2 delta / L_s = 0.12 rad = 6.9 deg of the polyline's angle.
    const Hinge& h = a.hinges[static_cast<size_t>(s - 1)];
    EXPECT_NEAR(h.initial_included_angle_deg, expected, radToDeg(4.0 * 0.125 * 0.012 / 0.05)) << h.name;
    std::printf("z_fold %s: segment axes %.6f deg, hinge measure %.4f deg, closed form %.6f deg\n", h.name.c_str(), measured,
                h.initial_included_angle_deg, expected);
  }
  const auto r = foldReports(a, 0.01);
  printFoldReports(std::cout, r);
  EXPECT_GT(r[0].min_distance_m, 0.1e-3);
  // Fold lines must lie on rings.
  t.fold.segments = 3;
  EXPECT_THROW(buildAssembly(singleMemberScenario(t)), ConfigError);
  // Refinement multiplies rings-1 and nodes per ring.
  t.fold.segments = 4;
  t.refinement = 2;
  const Assembly b = buildAssembly(singleMemberScenario(t));
  EXPECT_EQ(b.numNodes(), 41 * 24);
  EXPECT_EQ(b.numTriangles(), 2 * 24 * 40);
}

TEST(GeometryTube, CreaseGapRatioSetsTheCreaseThickness) {
  // fold.crease_gap_ratio (layer gap / R1) sets the thickness of every crease ring: the extent of
  // its nodes across their two principal directions (width, fold line). Default 0.25 x 12 mm.
  MemberParams t = validationTube();
  t.fold.pattern = FoldPattern::ZFold;
  t.fold.segments = 4;
  t.rings = 21;
  auto thickness = [](const Assembly& a) {
    double thinnest = 1e9, thickest = 0.0;
    for (const Hinge& h : a.hinges) {
      Eigen::Matrix3Xd ring(3, static_cast<Eigen::Index>(h.ring.size()));
      for (size_t j = 0; j < h.ring.size(); ++j) ring.col(static_cast<Eigen::Index>(j)) = a.folded.col(h.ring[j]);
      const Eigen::Matrix3Xd centred = ring.colwise() - ring.rowwise().mean();
      const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred, Eigen::ComputeThinU);
      const Eigen::VectorXd across = svd.matrixU().col(1).transpose() * centred;
      const double extent = across.maxCoeff() - across.minCoeff();
      thinnest = std::min(thinnest, extent);
      thickest = std::max(thickest, extent);
    }
    return std::make_pair(thinnest, thickest);
  };
  const auto by_default = thickness(buildAssembly(singleMemberScenario(t)));
  t.fold.crease_gap_ratio = 0.4;
  const auto thicker = thickness(buildAssembly(singleMemberScenario(t)));
  std::printf("crease thickness: default %.4g..%.4g m, ratio 0.4 %.4g..%.4g m\n", by_default.first, by_default.second,
              thicker.first, thicker.second);
  EXPECT_NEAR(by_default.first, 0.25 * 0.012, 0.02 * 0.25 * 0.012);
  EXPECT_NEAR(by_default.second, 0.25 * 0.012, 0.02 * 0.25 * 0.012);
  EXPECT_NEAR(thicker.first, 0.4 * 0.012, 0.02 * 0.4 * 0.012);
  EXPECT_NEAR(thicker.second, 0.4 * 0.012, 0.02 * 0.4 * 0.012);
  t.fold.crease_gap_ratio = -0.1;
  EXPECT_EQ(configErrorKey([&] { t.fold.validate("members[0].fold", MemberType::Tube); }), "members[0].fold.crease_gap_ratio");
}

TEST(GeometryTorus, VolumesStrainContact) {
  for (int refinement : {1, 2}) {
    const Assembly a = buildAssembly(singleMemberScenario(antennaTorus(refinement, "film")));
    const int n = 24 * refinement, ns = 6 * refinement;
    ASSERT_EQ(a.compartments.size(), 24u);
    EXPECT_EQ(a.compartments[23].name, "torus_23");
    EXPECT_EQ(a.hinges[0].name, "torus_hinge_0");
    EXPECT_EQ(a.hinges[0].compartment_a, 23);
    EXPECT_EQ(a.hinges[0].compartment_b, 0);
    // Exact polyhedral torus: n sin(2 pi/n) R (ns/2) r^2 sin(2 pi/ns) (Pappus on the mesh).
    const double exact = n * std::sin(2.0 * kPi / n) * 3.625 * 0.5 * ns * 0.125 * 0.125 * std::sin(2.0 * kPi / ns) / 24.0;
    expectClosedVolumes(a, std::vector<double>(24, exact));
    const double analytic = 2.0 * kPi * kPi * 3.625 * 0.125 * 0.125 / 24.0;
    EXPECT_NEAR(a.compartments[0].design_volume_m3, analytic, 1e-15);
    EXPECT_LT(std::abs(exact / analytic - 1.0), 1.0 - ns * std::sin(2.0 * kPi / ns) / (2.0 * kPi) + 0.01);
    // Included angle at each fold point: the vertex angle of the Eqs 2-6 zigzag polygon (R =
    // 3.625 m, 24 sides, r = 1.8 m: 58.85 deg), from its closed form (test_a_fold_angles.hpp),
    // to round-off. Both refinements fold the same polygon.
    const double expected = fold_angles::torusZigzagIncludedAngleDeg(3.625, 24, 1.8);
    ASSERT_EQ(a.hinges.size(), 24u);
    for (const Hinge& h : a.hinges) EXPECT_NEAR(h.initial_included_angle_deg, expected, 1e-9) << h.name;
    std::printf("torus hinge %.6f deg, closed form %.6f deg\n", a.hinges[0].initial_included_angle_deg, expected);
    const auto r = foldReports(a, 0.05);
    printFoldReports(std::cout, r);
    // Straight flattened sides replace the curved torus (edge lengths differ by r_s/R = 3.4 %
    // between the inner and outer side): the fold is slack, never stretched (no tension
    // pre-strain to spring back); the compression (crease rings drawn 7 % small, sides
    // shortened to the shortest line) stays below 15 %.
    EXPECT_LT(r[0].strain.max_tensile, 1e-3);
    EXPECT_LT(r[0].strain.max_abs, 0.15);
    EXPECT_LE(r[0].folded_envelope.radius_m, 2.0);
    EXPECT_GT(r[0].min_distance_m, 0.5e-3);
  }
}

TEST(GeometryLens, CountsVolumeStrainContact) {
  for (int refinement : {1, 2}) {
    const Assembly a = buildAssembly(singleMemberScenario(antennaLens(refinement, "film")));
    const int nr = 8 * refinement, n = 24 * refinement;
    EXPECT_EQ(a.numNodes(), 2 + (2 * nr - 1) * n);
    EXPECT_EQ(a.numTriangles(), 2 * n * (2 * nr - 1));
    ASSERT_EQ(a.compartments.size(), 1u);
    EXPECT_TRUE(a.caps.empty());
    // Exact polyhedral lens: n sin(2 pi/n) x 2 x integral of rho z over the piecewise-linear
    // meridian (Pappus on the mesh), against the paraboloid pi a^2 d.
    const double ra = 3.0, f = 7.5, d = 36.0 / (16.0 * f);
    double moment = 0.0;
    for (int i = 0; i < nr; ++i) {
      const double r0 = ra * i / nr, r1 = ra * (i + 1) / nr;
      const double z0 = d - r0 * r0 / (4 * f), z1 = d - r1 * r1 / (4 * f);
      moment += (r1 - r0) * (r0 * (2 * z0 + z1) + r1 * (z0 + 2 * z1)) / 6.0;
    }
    const double exact = 2.0 * n * std::sin(2.0 * kPi / n) * moment;  // reflector + canopy
    expectClosedVolumes(a, {exact});
    const double analytic = kPi * ra * ra * d;
    EXPECT_NEAR(a.compartments[0].design_volume_m3, analytic, 1e-12);
    // Discretisation: polygon factor (~1.1 % at n = 24) plus the chordal meridian.
    EXPECT_LT(std::abs(exact / analytic - 1.0), 0.03);
    const auto r = foldReports(a, 0.05);
    printFoldReports(std::cout, r);
    // The folded lens is shortened, never stretched: max tensile strain below 0.5 % (the mitred
    // canopy offset adds at most offset / edge); compression is slack for the wrinkling model.
    EXPECT_LT(r[0].strain.max_tensile, 0.005);
    EXPECT_LE(r[0].folded_envelope.radius_m, 0.5 * 3.0 + 1e-9);
    EXPECT_LE(r[0].folded_envelope.height_m, 0.45);
    // Canopy nested 1 mm under the reflector: h* = 0.5 x canopy offset.
    EXPECT_GT(r[0].min_distance_m, 0.5e-3);
  }
}

// fold.max_height_m: the lens's folded height budget (default 0.45 m). The fold's amplitudes are
// scaled to fit it, so a taller budget leaves the edges less shortened (RMS strain down).
TEST(GeometryLens, MaxHeightSetsTheFoldedHeight) {
  double previous_rms = 1.0;
  for (double h : {0.3, 0.45, 0.6}) {
    MemberParams lens = antennaLens(1, "film");
    lens.fold.max_height_m = h;
    const Assembly a = buildAssembly(singleMemberScenario(lens));
    const auto r = foldReports(a, 0.05);
    std::printf("lens max_height_m %.2f: height %.4f m, rms strain %.4f, max |strain| %.4f\n", h, r[0].folded_envelope.height_m,
                r[0].strain.rms, r[0].strain.max_abs);
    EXPECT_LE(r[0].folded_envelope.height_m, h + 1e-9);
    EXPECT_GT(r[0].folded_envelope.height_m, 0.6 * h);
    EXPECT_LT(r[0].strain.rms, previous_rms);
    EXPECT_LT(r[0].strain.max_tensile, 0.005);
    previous_rms = r[0].strain.rms;
  }
  MemberParams bad = antennaLens(1, "film");
  bad.fold.max_height_m = -0.1;
  EXPECT_EQ(configErrorKey([&] { bad.fold.validate("members.lens.fold", MemberType::Lens); }), "members.lens.fold.max_height_m");
}

// lensDiagonalMirrored: the lens_pleat mesh's edge set is mapped onto itself by the reflection
// about every pleat's inner and outer meridian plane (so the pleat, solved with one radius and
// height per ring and per node of a period, meets the same diagonals on both of its flanks);
// lens_fold's one-direction diagonals are not (the check can fail). Period 2 (sides = nodes per
// ring) and period 4 (refinement 2, sides 24). The unstressed mesh only: no fold is solved.
TEST(GeometryLens, PleatMeshDiagonalsMirrorEveryPleat) {
  auto symmetricEdges = [](const MemberParams& lens, int period) {
    const geometry::MemberGeometry a = geometry::lensUnstressed(lens, geometry::Placement{});
    const Eigen::Matrix2Xi edges = uniqueEdges(a.triangles);
    const int n = 24 * lens.refinement;
    // Node k is position j of ring r (MemberGeometry::rings: apex, reflector rings, canopy rings,
    // apex); its mirror image about the meridian plane of position c is position 2c - j.
    const auto num_nodes = static_cast<size_t>(a.unstressed.cols());
    std::vector<int> ring_of(num_nodes), slot_of(num_nodes);
    for (size_t r = 0; r < a.rings.size(); ++r) {
      for (size_t j = 0; j < a.rings[r].size(); ++j) {
        ring_of[static_cast<size_t>(a.rings[r][j])] = static_cast<int>(r);
        slot_of[static_cast<size_t>(a.rings[r][j])] = static_cast<int>(j);
      }
    }
    std::set<std::pair<int, int>> set;
    for (int e = 0; e < edges.cols(); ++e) set.emplace(std::min(edges(0, e), edges(1, e)), std::max(edges(0, e), edges(1, e)));
    for (int c = 0; c < n; c += period / 2) {  // inner (c = 0 mod period) and outer meridian planes
      const double phi = 2.0 * kPi * c / n;
      const Vec3 w(-std::sin(phi), std::cos(phi), 0.0);  // normal of the meridian plane
      auto mirror = [&](int k) {
        const IndexList& ring = a.rings[static_cast<size_t>(ring_of[static_cast<size_t>(k)])];
        const int size = static_cast<int>(ring.size());
        const int image = ring[static_cast<size_t>(((2 * c - slot_of[static_cast<size_t>(k)]) % size + size) % size)];
        const Vec3 x = a.unstressed.col(k);
        EXPECT_NEAR((a.unstressed.col(image) - (x - 2.0 * w.dot(x) * w)).norm(), 0.0, 1e-9);  // it is the mirror image
        return image;
      };
      for (const auto& pr : set) {
        const int p = mirror(pr.first), q = mirror(pr.second);
        if (!set.count({std::min(p, q), std::max(p, q)})) return false;
      }
    }
    return true;
  };
  for (int refinement : {1, 2}) {
    MemberParams lens = antennaLens(refinement, "film");
    lens.fold.pattern = FoldPattern::LensPleat;
    lens.fold.fold_ratio = 0.35;
    lens.fold.canopy_offset_m = 0.015;
    lens.fold.sides = 24;
    const int period = 2 * 24 * refinement / lens.fold.sides;
    EXPECT_TRUE(symmetricEdges(lens, period)) << "refinement " << refinement;
    lens.fold.pattern = FoldPattern::LensFold;
    EXPECT_FALSE(symmetricEdges(lens, period)) << "refinement " << refinement;
  }
}

// fold.pattern lens_pleat (fold_models.hpp), the antenna's lens fold: the nested accordion solved
// for the least edge strain with no triangle stretched in any direction, on a mesh whose quad
// diagonals are mirror-symmetric about every pleat's inner and outer meridian planes. At the
// antenna's fold (fold_ratio 0.35, canopy 15 mm under the reflector, paper resolution) measured
// RMS edge strain 10.6 %, max 16.2 % (all shortening), largest principal strain 5e-5, against
// lens_fold's 39.8 % / 43.9 %; at refinement 2 (sides 48) 7.5 % / 11.4 %, 5e-5. Asserted: the
// reported RMS and max against their recomputation from the edges (round-off), the design's no
// edge stretched by 0.1 % and no triangle by 0.1 % in any direction, and the pleat's RMS below
// 0.3 of lens_fold's on the same nodes (the least-strain solve against the construction it
// replaces; paper resolution, where lens_fold at 0.35 is valid).
TEST(GeometryLens, PleatFoldKeepsTheEdgesAndClearsTheLayers) {
  for (int refinement : {1, 2}) {
    MemberParams lens = antennaLens(refinement, "film");
    lens.fold.pattern = FoldPattern::LensPleat;
    lens.fold.fold_ratio = 0.35;
    lens.fold.canopy_offset_m = 0.015;
    lens.fold.sides = 24 * refinement;  // one pleat per two nodes of a ring
    MemberParams shortened = lens;
    shortened.fold.pattern = FoldPattern::LensFold;
    const Assembly a = buildAssembly(singleMemberScenario(lens));
    const Assembly b = buildAssembly(singleMemberScenario(shortened));
    // The same nodes, counts and unstressed positions as lens_fold's lens; only the diagonals of
    // the quads on the rising half of each pleat differ.
    ASSERT_EQ(a.triangles.cols(), b.triangles.cols());
    ASSERT_EQ(a.unstressed, b.unstressed);
    const auto r = foldReports(a, 0.05), rb = foldReports(b, 0.05);
    printFoldReports(std::cout, r);
    printFoldReports(std::cout, rb);
    {
      // Green edge strains recomputed over the unique edges: strains of order 0.1 from squared
      // lengths of order 1 m^2, round-off 1e-14.
      const Eigen::Matrix2Xi edges = uniqueEdges(a.triangles);
      double max_abs = 0.0, sum2 = 0.0;
      for (int e = 0; e < edges.cols(); ++e) {
        const double q = (a.folded.col(edges(0, e)) - a.folded.col(edges(1, e))).norm() /
                         (a.unstressed.col(edges(0, e)) - a.unstressed.col(edges(1, e))).norm();
        const double eps = 0.5 * (q - 1.0) * (q + 1.0);
        max_abs = std::max(max_abs, std::abs(eps));
        sum2 += eps * eps;
      }
      EXPECT_NEAR(r[0].strain.max_abs, max_abs, 1e-12);
      EXPECT_NEAR(r[0].strain.rms, std::sqrt(sum2 / static_cast<double>(edges.cols())), 1e-12);
    }
    EXPECT_LT(r[0].strain.max_tensile, 1e-3);
    EXPECT_LT(r[0].strain.max_principal, 1e-3);
    if (refinement == 1) {
      EXPECT_LT(r[0].strain.rms, 0.3 * rb[0].strain.rms);  // lens_fold at 0.35 is not valid refined
    }
    EXPECT_LE(r[0].folded_envelope.radius_m, 0.35 * 3.0 + 1e-9);
    EXPECT_LE(r[0].folded_envelope.height_m, 0.45 + 1e-9);
    // Graph over the rim plane with every reflector face's n_z >= 0.02, the canopy its translate
    // 15 mm down: the layers are 0.3 mm apart (h* = half of that). The bounds are barriers, so
    // the solve may end a little inside them: 99 % of each is required.
    EXPECT_GT(r[0].min_distance_m, 0.99 * 0.015 * 0.02);
    const MemberMesh& mm = a.members[0];
    const int nr = 8 * refinement, n = 24 * refinement;
    const int reflector_triangles = n * (2 * nr - 1);
    for (int t = 0; t < reflector_triangles; ++t) {
      const Vec3 p0 = a.folded.col(a.triangles(0, t)), p1 = a.folded.col(a.triangles(1, t)), p2 = a.folded.col(a.triangles(2, t));
      ASSERT_GT((p1 - p0).cross(p2 - p0).normalized().z(), 0.99 * 0.02) << "reflector face " << t;
    }
    // The canopy is the reflector's mirror image translated down the axis: every canopy node
    // (but the shared rim) is 15 mm below its partner, so the canopy's edges are the reflector's.
    for (int i = 0; i < nr; ++i) {
      for (int j = 0; j < (i == 0 ? 1 : n); ++j) {
        const int reflector = i == 0 ? 0 : 1 + (i - 1) * n + j;
        const int canopy = i == 0 ? 1 + nr * n + (nr - 1) * n : 1 + nr * n + (nr - 1 - i) * n + j;
        const Vec3 d = a.folded.col(mm.first_node + reflector) - a.folded.col(mm.first_node + canopy);
        ASSERT_NEAR(d.z(), 0.015, 1e-12);
        ASSERT_NEAR(d.head<2>().norm(), 0.0, 1e-12);
      }
    }
    expectClosedVolumes(a, {compartmentVolume(b, 0, b.unstressed)});
  }
  MemberParams bad = antennaLens(1, "film");
  bad.fold.pattern = FoldPattern::LensPleat;
  bad.fold.layer_clearance_m = 0.0;
  EXPECT_EQ(configErrorKey([&] { bad.fold.validate("members.lens.fold", MemberType::Lens); }), "members.lens.fold.layer_clearance_m");
  bad.fold.layer_clearance_m = 0.003;
  bad.fold.max_height_m = 0.02;  // below 2 x canopy_offset_m of 15 mm
  bad.fold.canopy_offset_m = 0.015;
  EXPECT_EQ(configErrorKey([&] { buildAssembly(singleMemberScenario(bad)); }), "lens.fold.max_height_m");
  // Above refinement 2 the dense solve would take hours: refused, naming the refinement.
  MemberParams big = antennaLens(3, "film");
  big.fold.pattern = FoldPattern::LensPleat;
  big.fold.canopy_offset_m = 0.015;
  big.fold.sides = 72;
  EXPECT_EQ(configErrorKey([&] { buildAssembly(singleMemberScenario(big)); }), "lens.refinement");
  // At paper resolution few sides mean long periods: 4 sides of a 24-node ring, 12 nodes per
  // period, 1 + 3 x 12 x 8 = 289 unknowns: refused, naming the sides (6 sides give 193).
  MemberParams few = antennaLens(1, "film");
  few.fold.pattern = FoldPattern::LensPleat;
  few.fold.canopy_offset_m = 0.015;
  few.fold.sides = 4;
  EXPECT_EQ(geometry::pleatUnknowns(4, 8, 24), 289);
  EXPECT_EQ(geometry::pleatUnknowns(6, 8, 24), 193);
  EXPECT_EQ(configErrorKey([&] { buildAssembly(singleMemberScenario(few)); }), "lens.fold.sides");
}
