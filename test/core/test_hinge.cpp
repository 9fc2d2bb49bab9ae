// Fold-hinge restoring moments (METHOD.md section 5, Eq 11): saturation, small-angle slope,
// zero-net-force nodal forces with the exact torque, and the HingeTerm on a folded tube.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "inflatable_deployment/core/forces/hinge.hpp"
#include "inflatable_deployment/core/model.hpp"

using namespace inflatable_deployment::core;

namespace {
constexpr double kE = 1.08e8, kT = 104e-6, kR = 0.012, kC = 3.12;

Vec3 netTorque(const Forces& f, const Positions& x, const IndexList& nodes, const Vec3& about) {
  Vec3 torque = Vec3::Zero();
  for (int i : nodes) torque += (Vec3(x.col(i)) - about).cross(Vec3(f.col(i)));
  return torque;
}

// A tube of two straight segments of `rings_per_segment` rings each (ring spacing h, radius r)
// sharing the crease ring, folded to the given included angle about the y axis at the crease.
Model foldedTube(double included_deg, int ring_nodes, int rings_per_segment) {
  Model model;
  Assembly& a = model.assembly;
  const double h = 0.01;
  const int rings = 2 * rings_per_segment + 1;
  const double deflection = kPi - degToRad(included_deg);
  a.unstressed.resize(3, rings * ring_nodes);
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < ring_nodes; ++j) {
      const double phi = 2.0 * kPi * j / ring_nodes;
      Vec3 p(kR * std::cos(phi), kR * std::sin(phi), h * (i - rings_per_segment));  // crease at z = 0
      if (i > rings_per_segment) {  // segment b rotated about y through the crease
        p = Eigen::AngleAxisd(deflection, Vec3::UnitY()) * p;
      }
      a.unstressed.col(i * ring_nodes + j) = p;
    }
  }
  a.folded = a.unstressed;
  MembraneMaterial material;
  material.youngs_modulus_pa = kE;
  material.thickness_m = kT;
  a.materials.push_back(material);
  MemberMesh member;
  member.name = "tube";
  member.section_radius_m = kR;
  a.members.push_back(member);
  Hinge hinge;
  hinge.name = "tube_hinge_0";
  auto ring = [&](int i) {
    IndexList nodes;
    for (int j = 0; j < ring_nodes; ++j) nodes.push_back(i * ring_nodes + j);
    return nodes;
  };
  hinge.ring = ring(rings_per_segment);
  hinge.ring_a = ring(0);
  hinge.ring_b = ring(rings - 1);
  for (int i = 0; i < rings; ++i) {
    if (i == rings_per_segment) continue;
    for (int n : ring(i)) (i < rings_per_segment ? hinge.nodes_a : hinge.nodes_b).push_back(n);
  }
  hinge.compartment_a = 0;
  hinge.compartment_b = 1;
  hinge.section_radius_m = kR;
  a.hinges.push_back(hinge);
  model.node_mass = Eigen::VectorXd::Constant(a.numNodes(), 1e-4);
  for (int n : hinge.ring_b) model.node_mass(n) += 0.0757 / ring_nodes;  // tip column lumped
  model.scenario.gas.ambient_pressure_pa = 1030.0;
  model.scenario.hinges.enabled = true;
  return model;
}
}  // namespace

TEST(HingeMoment, SaturatesAtPiDpRCubed) {
  const double dp = 31e3 - 1030.0;
  const double saturation = kPi * dp * kR * kR * kR;
  EXPECT_NEAR(hingeMoment(dp, kR, kE, kT, kPi, kC), saturation, 1e-12 * saturation);
  EXPECT_NEAR(hingeMoment(dp, kR, kE, kT, degToRad(140.0), kC), saturation, 1e-12 * saturation);
  EXPECT_LT(hingeMoment(dp, kR, kE, kT, degToRad(1.0), kC), saturation);
  EXPECT_EQ(hingeMoment(0.0, kR, kE, kT, 1.0, kC), 0.0);
  EXPECT_EQ(hingeMoment(-5.0, kR, kE, kT, 1.0, kC), 0.0);
  EXPECT_EQ(hingeMoment(dp, kR, kE, kT, 0.0, kC), 0.0);
  std::printf("[ figures  ] hinge saturation pi dp r^3 = %.6e N m (dp = %.0f Pa, r = %.3f m)\n", saturation, dp, kR);
}

TEST(HingeMoment, SmallAngleSlopeMatchesTheFormula) {
  // dM/dtheta at 0 = pi dp r^3 * (c E t / (dp r)) / 2 = c pi E t r^2 / 2, independent of dp.
  const double slope = kC * kPi * kE * kT * kR * kR / 2.0;
  for (double dp : {1e5, 1e7}) {
    const double theta = 1e-9;
    EXPECT_NEAR(hingeMoment(dp, kR, kE, kT, theta, kC) / theta, slope, 1e-6 * slope) << "dp = " << dp;
  }
  // And the full formula at an intermediate angle.
  const double dp = 2e4, theta = 0.05;
  const double expected =
      kPi * dp * std::pow(kR, 3) * (1.0 - std::exp(-kC * kE * kT / (dp * kR) * std::tan(theta / 2.0)));
  EXPECT_NEAR(hingeMoment(dp, kR, kE, kT, theta, kC), expected, 1e-13 * expected);
  std::printf("[ figures  ] hinge small-angle slope c pi E t r^2 / 2 = %.6e N m/rad\n", slope);
}

// The closed-form inverse agrees with the decomposition on well-conditioned tensors (a tube
// segment's: condition up to about 1e3) and defers to it on singular ones (collinear nodes, where
// the least-squares solution has no component along the line).
TEST(HingeForces, InertiaSolveMatchesTheDecompositionAndHandlesCollinearNodes) {
  const Vec3 torque(0.3, -0.7, 0.2);
  for (int k = 0; k < 50; ++k) {
    Mat3 inertia = Mat3::Zero();
    for (int i = 0; i < 8; ++i) {
      const Vec3 r = Vec3(std::sin(1.7 * i + k), std::cos(0.9 * i + 0.3 * k), 0.5 * std::sin(2.3 * i + 1.0 + k)).cwiseProduct(
          Vec3(1.0, 0.1 + 0.02 * k, 1.0 + 0.1 * k));
      inertia += (1.0 + 0.3 * i) * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
    }
    const Vec3 expected = inertia.completeOrthogonalDecomposition().solve(torque);
    const Eigen::SelfAdjointEigenSolver<Mat3> eigen(inertia);
    const double condition = eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
    EXPECT_LT((solveInertia(inertia, torque) - expected).norm(), 1e-13 * condition * expected.norm()) << k;
  }
  // Nodes on a line along z: I = diag(s, s, 0), singular.
  Mat3 line = Mat3::Zero();
  for (int i = 0; i < 5; ++i) {
    const Vec3 r(0.0, 0.0, 0.1 * (i - 2));
    line += r.squaredNorm() * Mat3::Identity() - r * r.transpose();
  }
  const Vec3 alpha = solveInertia(line, torque);
  ASSERT_TRUE(alpha.allFinite());
  EXPECT_NEAR(alpha.z(), 0.0, 1e-12);
  EXPECT_NEAR(alpha.x(), torque.x() / line(0, 0), 1e-12 * std::abs(alpha.x()));
  EXPECT_NEAR(alpha.y(), torque.y() / line(1, 1), 1e-12 * std::abs(alpha.y()));
}

TEST(HingeForces, ZeroNetForceAndExactTorque) {
  Positions x(3, 40);
  Eigen::VectorXd mass(40);
  IndexList nodes;
  for (int i = 0; i < 40; ++i) {
    x.col(i) = Vec3(std::sin(1.7 * i), std::cos(0.9 * i + 0.3), 0.5 * std::sin(2.3 * i + 1.0)) * 0.02 + Vec3(1, 2, 3);
    mass(i) = 1e-3 * (1.0 + 0.5 * std::sin(3.1 * i));
    nodes.push_back(i);
  }
  const Vec3 torque(0.3, -0.7, 0.2);
  Forces f = Forces::Zero(3, 40);
  addTorqueAsNodalForces(nodes, x, mass, torque, f);
  const double scale = f.cwiseAbs().maxCoeff();
  EXPECT_LT(f.rowwise().sum().norm(), 1e-12 * scale * 40);
  // Torque about the centre of mass exactly; about any other point too (net force 0), up to
  // the cancellation of measuring it 200 cluster sizes away.
  Vec3 com = Vec3::Zero();
  for (int i : nodes) com += mass(i) * x.col(i);
  com /= mass.sum();
  EXPECT_LT((netTorque(f, x, nodes, com) - torque).norm(), 1e-12 * torque.norm());
  EXPECT_LT((netTorque(f, x, nodes, Vec3::Zero()) - torque).norm(), 1e-10 * torque.norm());
}

TEST(HingeForces, AboutThePivotWithRingReactionGivesTheSameTorqueAndNoNetForce) {
  Model model = foldedTube(40.0, 12, 5);
  const Hinge& hinge = model.assembly.hinges[0];
  const Positions& x = model.assembly.folded;
  Vec3 pivot = Vec3::Zero();
  for (int n : hinge.ring) pivot += x.col(n);
  pivot /= hinge.ring.size();
  const Vec3 torque(0.01, 0.16, -0.02);
  Forces f = Forces::Zero(3, x.cols());
  addTorqueAboutPivot(hinge.nodes_b, hinge.ring, pivot, x, model.node_mass, torque, f);
  IndexList all = hinge.nodes_b;
  all.insert(all.end(), hinge.ring.begin(), hinge.ring.end());
  EXPECT_LT(f.rowwise().sum().norm(), 1e-12 * f.cwiseAbs().sum());
  EXPECT_LT((netTorque(f, x, all, pivot) - torque).norm(), 1e-12 * torque.norm());
  EXPECT_LT((netTorque(f, x, all, Vec3::Zero()) - torque).norm(), 1e-11 * torque.norm());
}

TEST(HingeTerm, FoldedTubeAnglesMomentAndForces) {
  Model model = foldedTube(40.0, 12, 5);
  HingeTerm term(model);
  State state;
  state.node_position = model.assembly.folded;
  state.compartment_pressure = {31e3, 25e3};
  StepContext ctx{model, state, 0.0, 1e-6};
  Forces f = Forces::Zero(3, model.numNodes());
  term.compute(ctx, f);
  ASSERT_EQ(state.hinge_included_angle_rad.size(), 1u);
  EXPECT_NEAR(radToDeg(state.hinge_included_angle_rad[0]), 40.0, 1e-9);
  EXPECT_NEAR(radToDeg(state.hinge_deflection_rad[0]), 140.0, 1e-9);
  const double dp = 0.5 * (31e3 + 25e3) - 1030.0;
  const double expected = hingeMoment(dp, kR, kE, kT, degToRad(140.0), kC);
  EXPECT_NEAR(state.hinge_moment_nm[0], expected, 1e-12 * expected);

  // Net force zero on each segment, torque +M n on a and -M n on b, n = a x b: the fold opens.
  const Hinge& hinge = model.assembly.hinges[0];
  const HingeGeometry g = hingeGeometry(hinge, state.node_position);
  Vec3 force_a = Vec3::Zero(), force_b = Vec3::Zero();
  for (int i : hinge.nodes_a) force_a += f.col(i);
  for (int i : hinge.nodes_b) force_b += f.col(i);
  EXPECT_LT(force_a.norm() + force_b.norm(), 1e-12 * f.cwiseAbs().sum());
  EXPECT_LT((netTorque(f, state.node_position, hinge.nodes_a, Vec3::Zero()) - expected * g.axis).norm(),
            1e-12 * expected);
  EXPECT_LT((netTorque(f, state.node_position, hinge.nodes_b, Vec3::Zero()) + expected * g.axis).norm(),
            1e-12 * expected);
  // Opening: a small step along the forces increases the included angle.
  Positions moved = state.node_position + 1e-3 * f / f.cwiseAbs().maxCoeff() * 1e-3;
  EXPECT_GT(hingeGeometry(hinge, moved).included_rad, state.hinge_included_angle_rad[0]);

  // Switched off: angles still written, moment 0, no forces.
  model.scenario.hinges.enabled = false;
  HingeTerm off(model);
  Forces g0 = Forces::Zero(3, model.numNodes());
  state.hinge_included_angle_rad.clear();
  off.compute(ctx, g0);
  EXPECT_NEAR(radToDeg(state.hinge_included_angle_rad[0]), 40.0, 1e-9);
  EXPECT_EQ(state.hinge_moment_nm[0], 0.0);
  EXPECT_EQ(g0.cwiseAbs().maxCoeff(), 0.0);
}

TEST(HingeTerm, StraightTubeCarriesNoMoment) {
  Model model = foldedTube(180.0, 8, 3);
  HingeTerm term(model);
  State state;
  state.node_position = model.assembly.folded;
  state.compartment_pressure = {31e3, 31e3};
  StepContext ctx{model, state, 0.0, 1e-6};
  Forces f = Forces::Zero(3, model.numNodes());
  term.compute(ctx, f);
  EXPECT_NEAR(state.hinge_deflection_rad[0], 0.0, 1e-7);
  EXPECT_LT(state.hinge_moment_nm[0], 1e-6 * kPi * 3e4 * std::pow(kR, 3));
}

namespace {
// Eq 11 written out (METHOD.md 5), independently of hingeMoment(): dp [Pa], r [m], theta [rad].
double eq11Moment(double dp, double r, double theta) {
  return kPi * dp * r * r * r * (1.0 - std::exp(-kC * kE * kT / (dp * r) * std::tan(theta / 2.0)));
}

// What the hinge_ring distribution applied: per part (segment a, segment b, the crease ring) the
// net force and the torque about the pivot (the crease ring's centroid).
struct RingSplit {
  Vec3 pivot = Vec3::Zero();
  Vec3 force_a = Vec3::Zero(), force_b = Vec3::Zero(), force_ring = Vec3::Zero();
  Vec3 torque_a = Vec3::Zero(), torque_b = Vec3::Zero(), torque_ring = Vec3::Zero();
  double largest = 0.0;  // largest nodal force component [N]
};

RingSplit splitRingForces(const Hinge& hinge, const Positions& x, const Forces& f) {
  RingSplit s;
  for (int n : hinge.ring) s.pivot += x.col(n);
  s.pivot /= static_cast<double>(hinge.ring.size());
  for (int i : hinge.nodes_a) s.force_a += f.col(i);
  for (int i : hinge.nodes_b) s.force_b += f.col(i);
  for (int i : hinge.ring) s.force_ring += f.col(i);
  s.torque_a = netTorque(f, x, hinge.nodes_a, s.pivot);
  s.torque_b = netTorque(f, x, hinge.nodes_b, s.pivot);
  s.torque_ring = netTorque(f, x, hinge.ring, s.pivot);
  s.largest = f.cwiseAbs().maxCoeff();
  return s;
}
}  // namespace

// The hinge_ring distribution on a folded tube, at a deflection where Eq 11 saturates (140 deg)
// and at one where it does not (0.2 deg: exponent 0.73): the forces sum to zero; segment a's
// forces have the moment +M about the fold line through the crease ring's centroid along
// n = a x b (b's -M), with no moment across it; the crease ring's reactions have none (equal
// shares on a ring whose centroid is the pivot); each segment's forces are the rigid rotation
// about the pivot (f_i perpendicular to x_i - p). M from Eq 11 written out, with the deflection
// of the construction. Round-off tolerances (1e-12 of the forces' scale): everything is exact
// arithmetic on O(10) nodes.
TEST(HingeTerm, RingDistributionBalancesAndCarriesTheEq11MomentAboutTheFoldLine) {
  const double ambient = 1030.0;
  for (double included_deg : {40.0, 179.8}) {
    Model model = foldedTube(included_deg, 12, 5);
    HingeTerm term(model, HingeTorqueDistribution::HingeRing);
    State state;
    state.node_position = model.assembly.folded;
    state.compartment_pressure = {ambient + 12e3, ambient + 2e3};
    StepContext ctx{model, state, 0.0, 1e-6};
    Forces f = Forces::Zero(3, model.numNodes());
    term.compute(ctx, f);
    const double theta = degToRad(180.0 - included_deg);
    const double moment = eq11Moment(7e3, kR, theta);
    EXPECT_NEAR(state.hinge_moment_nm[0], moment, 1e-12 * moment) << included_deg;
    if (included_deg > 90.0) {
      EXPECT_LT(moment, 0.95 * kPi * 7e3 * std::pow(kR, 3));  // not saturated: the exponential matters
    }
    const Hinge& hinge = model.assembly.hinges[0];
    const Positions& x = state.node_position;
    // The fold line's direction from the construction: segment b is turned about +y, so
    // n = a x b = z x (R_y z) is +y.
    const Vec3 n = Vec3::UnitY();
    const RingSplit s = splitRingForces(hinge, x, f);
    const double tol_force = 1e-12 * s.largest * model.numNodes();
    const double tol_torque = 1e-12 * moment;
    EXPECT_LT(f.rowwise().sum().norm(), tol_force);
    EXPECT_NEAR(s.torque_a.dot(n), moment, tol_torque);
    EXPECT_NEAR(s.torque_b.dot(n), -moment, tol_torque);
    EXPECT_LT((s.torque_a - moment * n).norm(), tol_torque);
    EXPECT_LT((s.torque_b + moment * n).norm(), tol_torque);
    EXPECT_LT(s.torque_ring.norm(), 1e-12 * s.largest * kR * hinge.ring.size());
    // The ring takes the segments' net forces back (so the distribution is not the segment-COM one).
    EXPECT_GT(s.force_a.norm(), 1e-3 * s.largest);
    EXPECT_LT((s.force_ring + s.force_a + s.force_b).norm(), tol_force);
    // Rigid rotation of each segment about the pivot.
    for (const IndexList* part : {&hinge.nodes_a, &hinge.nodes_b}) {
      for (int i : *part) {
        const Vec3 r = Vec3(x.col(i)) - s.pivot;
        EXPECT_LT(std::abs(Vec3(f.col(i)).dot(r)), 1e-12 * s.largest * r.norm()) << "node " << i;
      }
    }
    // The moment opens the fold: a small step along the forces raises the included angle.
    const Positions moved = x + 1e-9 * f / s.largest;
    EXPECT_GT(hingeGeometry(hinge, moved).included_rad, state.hinge_included_angle_rad[0]) << included_deg;
  }
}

// hinge.hpp's clamp: dp = max(mean of the two compartments' gauge pressures, 0). One compartment
// below ambient lowers the mean (it is not clamped by itself: the mean of the clamped gauges
// would give 5 kPa here, not 4 kPa); a negative mean gives no moment and no force, with either
// distribution.
TEST(HingeTerm, GaugeBelowAmbientIsClampedAfterTheMean) {
  const double ambient = 1030.0;
  Model model = foldedTube(179.8, 12, 5);
  const double theta = degToRad(0.2);
  for (HingeTorqueDistribution distribution :
       {HingeTorqueDistribution::HingeRing, HingeTorqueDistribution::SegmentCentreOfMass}) {
    HingeTerm term(model, distribution);
    State state;
    state.node_position = model.assembly.folded;
    StepContext ctx{model, state, 0.0, 1e-6};
    // One compartment 2 kPa below ambient, the other 10 kPa above: dp = 4 kPa.
    state.compartment_pressure = {ambient - 2e3, ambient + 10e3};
    Forces f = Forces::Zero(3, model.numNodes());
    term.compute(ctx, f);
    const double expected = eq11Moment(4e3, kR, theta);
    EXPECT_NEAR(state.hinge_moment_nm[0], expected, 1e-12 * expected);
    EXPECT_GT(std::abs(state.hinge_moment_nm[0] - eq11Moment(5e3, kR, theta)), 1e-3 * expected);
    EXPECT_GT(f.cwiseAbs().maxCoeff(), 0.0);
    // Mean below ambient (-3 kPa): clamped to 0, no moment and no forces.
    state.compartment_pressure = {ambient - 8e3, ambient + 2e3};
    f.setZero();
    term.compute(ctx, f);
    EXPECT_EQ(state.hinge_moment_nm[0], 0.0);
    EXPECT_EQ(f.cwiseAbs().maxCoeff(), 0.0);
    // Both below ambient: the same.
    state.compartment_pressure = {ambient - 1.0, ambient - 1.0};
    f.setZero();
    term.compute(ctx, f);
    EXPECT_EQ(state.hinge_moment_nm[0], 0.0);
    EXPECT_EQ(f.cwiseAbs().maxCoeff(), 0.0);
  }
}
