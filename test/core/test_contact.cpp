/// Self-contact (METHOD.md section 6): narrow phase, penalty forces against finite differences,
/// momentum, approach from both sides, broad phase against brute force, default parameters,
/// the start-up check, determinism and the allocation-free step.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/contact/contact_model.hpp"
#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/contact/proximity.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;
using contact_test::addMember;
using contact_test::emptyAssembly;
using contact_test::gridMesh;
using contact_test::makeModel;

namespace {

/// The triangle (0,0,0) (1,0,0) (0,1,0), columns = vertices.
Positions unitTriangle() {
  Positions tri(3, 3);
  tri << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  return tri;
}

/// One triangle `tri` (member "sheet", default the unit triangle) and one free node (member
/// "probe", no triangles).
Assembly nodeAndTriangle(const Vec3& node, const Positions& tri = unitTriangle()) {
  Assembly a = emptyAssembly();
  Triangles t(3, 1);
  t << 0, 1, 2;
  addMember(a, "sheet", tri, t);
  Positions probe(3, 1);
  probe.col(0) = node;
  addMember(a, "probe", probe, Triangles(3, 0));
  return a;
}

ContactModel givenParameters(const Assembly& a, double thickness, double stiffness, bool edge_edge = false) {
  ContactParams p;
  p.thickness_m = thickness;
  p.stiffness_n_m = stiffness;
  p.edge_edge = edge_edge;
  return ContactModel::resolve(p, a);
}

/// Two parallel grid sheets, the upper shifted in-plane by (dx, dy) and lifted by gap.
Assembly twoSheets(int n, double spacing, double gap, double dx = 0.0, double dy = 0.0) {
  Assembly a = emptyAssembly();
  Positions x;
  Triangles t;
  gridMesh(n, n, [&](int i, int j) { return Vec3(i * spacing, j * spacing, 0.0); }, x, t);
  addMember(a, "lower", x, t);
  gridMesh(n, n, [&](int i, int j) { return Vec3(i * spacing + dx, j * spacing + dy, gap); }, x, t);
  addMember(a, "upper", x, t);
  return a;
}

double energyAt(ContactTerm& term, const Positions& x) {
  Forces f = Forces::Zero(3, x.cols());
  ContactDiagnostics d;
  return term.evaluate(x, f, d);
}

/// Central finite difference of the contact energy in coordinate `axis` of `node` [N].
double energyGradient(ContactTerm& term, const Positions& x, int node, int axis, double delta) {
  Positions xp = x, xm = x;
  xp(axis, node) += delta;
  xm(axis, node) -= delta;
  return (energyAt(term, xp) - energyAt(term, xm)) / (2.0 * delta);
}

}  // namespace

TEST(ContactProximity, SignedDistanceAndBarycentricWeights) {
  NodeTriangleProximity p;
  ASSERT_TRUE(nodeTriangleProximity(Vec3(0.2, 0.3, -0.4), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), p));
  EXPECT_NEAR(p.signed_distance, -0.4, 1e-15);
  EXPECT_NEAR(p.normal.z(), 1.0, 1e-15);
  EXPECT_NEAR(p.weight_i, 0.5, 1e-15);
  EXPECT_NEAR(p.weight_j, 0.2, 1e-15);
  EXPECT_NEAR(p.weight_k, 0.3, 1e-15);
  EXPECT_TRUE(p.insideFootprint());
  ASSERT_TRUE(nodeTriangleProximity(Vec3(0.8, 0.8, 0.1), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), p));
  EXPECT_FALSE(p.insideFootprint());
  EXPECT_FALSE(nodeTriangleProximity(Vec3(0, 0, 1), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), p));

  EdgeEdgeProximity e;
  ASSERT_TRUE(edgeEdgeProximity(Vec3(0, 0, 0.1), Vec3(1, 0, 0.1), Vec3(0.25, -1, 0), Vec3(0.25, 1, 0), e));
  EXPECT_NEAR(e.s, 0.25, 1e-15);
  EXPECT_NEAR(e.t, 0.5, 1e-15);
  EXPECT_NEAR(e.distance, 0.1, 1e-15);
}

TEST(ContactForce, PenaltyPushesToTheSideTheNodeIsOnAndConservesMomentum) {
  for (double side : {1.0, -1.0}) {
    const Assembly a = nodeAndTriangle(Vec3(0.2, 0.3, side * 0.5));
    const Model model = makeModel(a, 1.0);
    ContactTerm term(model, givenParameters(a, 0.1, 1000.0));
    Forces f = Forces::Zero(3, a.numNodes());
    ContactDiagnostics d;
    Positions x = a.folded;
    x(2, 3) = side * 0.04;
    const double energy = term.evaluate(x, f, d);
    // k (h* - |h|) = 1000 x 0.06 = 60 N along +-z on the node.
    EXPECT_NEAR(f(2, 3), side * 60.0, 1e-9);
    EXPECT_NEAR(f(2, 0), -side * 60.0 * 0.5, 1e-9);
    EXPECT_NEAR(f(2, 1), -side * 60.0 * 0.2, 1e-9);
    EXPECT_NEAR(f(2, 2), -side * 60.0 * 0.3, 1e-9);
    EXPECT_NEAR(energy, 0.5 * 1000.0 * 0.06 * 0.06, 1e-12);
    EXPECT_LT(f.rowwise().sum().norm(), 1e-13 * 60.0);
    EXPECT_EQ(d.active_contacts, 1);
    EXPECT_NEAR(d.min_gap_m, 0.04, 1e-15);
    EXPECT_NEAR(d.max_penetration_m, 0.06, 1e-15);
    EXPECT_EQ(d.crossings, 0);
  }
}

TEST(ContactForce, ForcesAreMinusTheFiniteDifferenceGradientOfTheEnergy) {
  // A tilted, scaled triangle and a node inside its footprint; also two crossing edges.
  Positions tri(3, 3);
  tri << 0.1, 1.2, 0.3, -0.05, 0.1, 0.9, 0.02, 0.15, -0.1;
  const Assembly a = nodeAndTriangle(Vec3(0.5, 0.3, 0.4), tri);
  const Model model = makeModel(a, 1.0);
  ContactTerm term(model, givenParameters(a, 0.2, 500.0));
  Positions x = a.folded;
  x.col(3) = Vec3(0.5, 0.3, 0.09);
  Forces f = Forces::Zero(3, x.cols());
  ContactDiagnostics d;
  term.evaluate(x, f, d);
  ASSERT_EQ(d.active_contacts, 1);
  double worst = 0.0;
  for (int n = 0; n < x.cols(); ++n)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(f(c, n) + energyGradient(term, x, n, c, 1e-6)));
  EXPECT_LT(worst, 1e-6 * f.col(3).norm());
}

TEST(ContactForce, EdgeEdgeForcesMatchGradientAndConserveMomentum) {
  // Two triangles whose edges cross at a distance 0.05 with no node over the other's footprint.
  Assembly a = emptyAssembly();
  Positions lower(3, 3), upper(3, 3);
  lower << 0.0, 1.0, 0.5, 0.0, 0.0, -1.0, 0.0, 0.0, -0.5;
  upper << 0.3, 0.3, 0.8, -0.5, 0.5, 0.0, 0.05, 0.05, 0.6;
  Triangles t(3, 1);
  t << 0, 1, 2;
  addMember(a, "lower", lower, t);
  addMember(a, "upper", upper, t);
  const Model model = makeModel(a, 1.0);
  ContactTerm term(model, givenParameters(a, 0.05 + 0.03, 300.0, true));
  Positions x = a.folded;
  x(2, 3) = x(2, 4) = 0.02;
  Forces f = Forces::Zero(3, x.cols());
  ContactDiagnostics d;
  term.evaluate(x, f, d);
  ASSERT_EQ(d.edge_edge_contacts, 1);
  EXPECT_NEAR(f.col(3).z() + f.col(4).z(), 300.0 * (0.08 - 0.02), 1e-9);
  EXPECT_LT(f.rowwise().sum().norm(), 1e-12);
  const double delta = 1e-6;
  double worst = 0.0;
  for (int n = 0; n < x.cols(); ++n)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(f(c, n) + energyGradient(term, x, n, c, delta)));
  EXPECT_LT(worst, 1e-6 * f.norm());
}

TEST(ContactDynamics, NodeApproachingFromEitherSideStopsAtAboutHStarAndNeverCrosses) {
  const double thickness = 0.1, stiffness = 100.0, speed = 0.5, dt = 1e-3;
  for (double side : {1.0, -1.0}) {
    // Node above (or below) the centroid, all masses 1 kg, everything free.
    const Assembly a = nodeAndTriangle(Vec3(1.0 / 3.0, 1.0 / 3.0, side * 0.5));
    const Model model = makeModel(a, 1.0);
    ContactTerm term(model, givenParameters(a, thickness, stiffness));
    Positions x = a.folded;
    Velocities v = Velocities::Zero(3, 4);
    v(2, 3) = -side * speed;
    const Eigen::Vector3d momentum0 = v.rowwise().sum();
    double min_gap = 1e9, energy0 = 0.5 * speed * speed, worst_energy = 0.0, worst_momentum = 0.0;
    ContactDiagnostics d;
    // Central differences in velocity form (kick-drift), unit masses.
    Forces f = Forces::Zero(3, 4);
    double potential = term.evaluate(x, f, d);
    for (int step = 0; step < 3000; ++step) {
      Velocities v_half = v + 0.5 * dt * f;
      x += dt * v_half;
      f.setZero();
      potential = term.evaluate(x, f, d);
      v = v_half + 0.5 * dt * f;
      const double gap = side * (x(2, 3) - x.block(2, 0, 1, 3).mean());
      min_gap = std::min(min_gap, gap);
      ASSERT_GT(gap, 0.0) << "crossed at step " << step;
      ASSERT_EQ(d.crossings, 0);
      const double kinetic = 0.5 * v.squaredNorm();
      worst_energy = std::max(worst_energy, std::abs(kinetic + potential - energy0) / energy0);
      worst_momentum = std::max(worst_momentum, (v.rowwise().sum() - momentum0).norm());
    }
    // Relative motion of a 1 kg node against a 3 kg translating triangle: reduced mass 3/4.
    const double expected = thickness - speed * std::sqrt(0.75 / stiffness);
    EXPECT_NEAR(min_gap, expected, 0.01 * thickness) << "side " << side;
    EXPECT_LT(worst_momentum, 1e-13);
    EXPECT_LT(worst_energy, 0.01);
    EXPECT_EQ(d.total_crossings, 0);
    // It bounced back: separating now.
    EXPECT_GT(side * (v(2, 3) - v(2, 0)), 0.9 * speed);
  }
}

TEST(ContactDynamics, DampingGivesTheSpringDashpotRestitutionAndConservesMomentum) {
  // A 1 kg node dropped at 0.5 m/s onto the centroid of a free triangle of three 1 kg nodes,
  // penalty k = 100 N/m and contact damping c = 2 zeta sqrt(k m_node) (contact_model.hpp) with
  // zeta = 0.5. In the relative coordinate g (node minus the triangle's centroid) the reduced mass
  // is mu = 1 x 3 / (1 + 3) = 3/4 kg, so g obeys mu g'' + c g' + k (g - h*) = 0 while g < h*: a
  // linear spring-dashpot whose damping ratio is zeta_eff = c / (2 sqrt(k mu)) = zeta sqrt(m_node /
  // mu) = 0.577. Contact starts and ends at g = h* (the damping acts only on active contacts), so
  // the restitution is the half-period closed form e = exp(-zeta_eff pi / sqrt(1 - zeta_eff^2)) =
  // 0.108.
  const Assembly a = nodeAndTriangle(Vec3(1.0 / 3.0, 1.0 / 3.0, 0.3));
  Model model = makeModel(a, 1.0);
  const double thickness = 0.1, stiffness = 100.0, zeta = 0.5, speed = 0.5;
  ContactModel p = givenParameters(a, thickness, stiffness);
  p.damping_ratio = zeta;
  ContactTerm term(model, p);
  ContactDampingTerm damping(term);
  Positions x = a.folded;
  Velocities v = Velocities::Zero(3, 4);
  v(2, 3) = -speed;
  ContactDiagnostics d;
  const double dt = 1e-3;
  Forces f = Forces::Zero(3, 4);
  bool touched = false;
  for (int step = 0; step < 2000; ++step) {
    f.setZero();
    term.evaluate(x, f, d);
    damping.evaluate(v, f);
    touched = touched || d.active_contacts > 0;
    v += dt * f;
    x += dt * v;
    ASSERT_LT(std::abs(v.rowwise().sum().z() + speed), 1e-12);  // momentum, to round-off
  }
  ASSERT_TRUE(touched);
  ASSERT_EQ(d.active_contacts, 0) << "still in contact after 2 s (the contact lasts pi / omega_d = 0.33 s)";
  const double mu = 1.0 * 3.0 / 4.0;
  const double zeta_eff = zeta * std::sqrt(1.0 / mu);
  const double restitution = std::exp(-zeta_eff * kPi / std::sqrt(1.0 - zeta_eff * zeta_eff));
  const double separation = v(2, 3) - v.block(2, 0, 1, 3).mean();
  // Semi-implicit Euler at omega dt = sqrt(k / mu) dt = 0.012: its first-order error in the decay
  // exponent (zeta_eff omega dt ~ 0.7 %) and the contact's start and end resolved to a step
  // (v dt / (v / omega) ~ 1 % of the contact) keep it within a few per cent; measured 1.6 % low.
  // A damping that used the reduced mass instead of the node's (zeta_eff = 0.5) gives 0.163.
  EXPECT_NEAR(separation / speed, restitution, 0.03 * restitution);
  std::printf("restitution %.5f, spring-dashpot closed form %.5f\n", separation / speed, restitution);
}

TEST(ContactParameters, DefaultsFromTheFoldedMeshAndMaterial) {
  // Two sheets 0.02 apart, edges 0.1: h* = 0.5 x 0.02; k = E t.
  const Assembly a = twoSheets(6, 0.1, 0.02, 0.03, 0.02);
  const ContactModel c = ContactModel::resolve(ContactParams(), a);
  EXPECT_TRUE(c.thickness_derived);
  EXPECT_TRUE(c.stiffness_derived);
  EXPECT_NEAR(c.folded_layer_spacing_m, 0.02, 1e-12);
  EXPECT_NEAR(c.thickness_m, 0.01, 1e-12);
  EXPECT_NEAR(c.stiffness_n_m, 3.5e9 * 1.27e-4, 1e-6);
  EXPECT_NEAR(c.smallest_edge_m, 0.1, 1e-12);
  EXPECT_NEAR(c.memory_band_m, 0.015, 1e-12);
  EXPECT_GE(c.cell_size_m, 2.0 * c.memory_band_m);
  // Far-apart layers: bounded by half the smallest edge.
  const ContactModel far = ContactModel::resolve(ContactParams(), twoSheets(6, 0.1, 5.0));
  EXPECT_NEAR(far.thickness_m, 0.05, 1e-12);
  EXPECT_FALSE(std::isfinite(far.folded_layer_spacing_m));
  // Given values are kept; negative ones are refused naming the key.
  ContactParams given;
  given.thickness_m = 0.004;
  given.stiffness_n_m = 12.0;
  const ContactModel g = ContactModel::resolve(given, a);
  EXPECT_EQ(g.thickness_m, 0.004);
  EXPECT_EQ(g.stiffness_n_m, 12.0);
  given.stiffness_n_m = -1.0;
  try {
    ContactModel::resolve(given, a);
    FAIL() << "negative stiffness accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "contact.stiffness_n_m");
  }
  EXPECT_NE(c.describe().find("derived"), std::string::npos);
}

TEST(ContactStartup, NamesTheFirstOffendingPair) {
  // Upper sheet 0.01 above the lower one; h* = 0.05 given: the folded configuration is in contact.
  const Assembly a = twoSheets(5, 0.1, 0.01, 0.03, 0.02);
  ContactParams p;
  p.thickness_m = 0.05;
  p.stiffness_n_m = 10.0;
  const ContactModel c = ContactModel::resolve(p, a);
  // Brute force: the lowest node with a pair, then its lowest triangle.
  int first_node = -1, first_triangle = -1;
  for (int n = 0; n < a.numNodes() && first_node < 0; ++n)
    for (int t = 0; t < a.numTriangles(); ++t) {
      if ((a.triangles.col(t).array() == n).any()) continue;
      NodeTriangleProximity q;
      if (!nodeTriangleProximity(a.folded.col(n), a.folded.col(a.triangles(0, t)), a.folded.col(a.triangles(1, t)),
                                 a.folded.col(a.triangles(2, t)), q))
        continue;
      if (q.insideFootprint(ContactModel::kFootprintTolerance) && std::abs(q.signed_distance) < 0.05) {
        first_node = n;
        first_triangle = t;
        break;
      }
    }
  ASSERT_GE(first_node, 0);
  try {
    checkConfigurationFreeOfContact(c, a);
    FAIL() << "contact within h* not detected";
  } catch (const InterpenetrationError& e) {
    EXPECT_EQ(e.node(), first_node);
    EXPECT_EQ(e.triangle(), first_triangle);
    EXPECT_EQ(e.nodeMember(), first_node < 25 ? 0 : 1);
    EXPECT_EQ(e.triangleMember(), first_node < 25 ? 1 : 0);
    EXPECT_NEAR(e.distance(), 0.01, 1e-12);
    const std::string what = e.what();
    EXPECT_NE(what.find("node " + std::to_string(first_node) + " (member 'lower')"), std::string::npos) << what;
    EXPECT_NE(what.find("triangle " + std::to_string(first_triangle)), std::string::npos) << what;
    EXPECT_NE(what.find("(member 'upper')"), std::string::npos) << what;
    EXPECT_NE(what.find("0.01 m"), std::string::npos) << what;
  }
  // The term runs the same check at construction.
  Model model = makeModel(a, 1.0);
  model.scenario.contact = p;
  EXPECT_THROW(ContactTerm term(model), InterpenetrationError);
  // A clear configuration passes.
  p.thickness_m = 0.005;
  EXPECT_NO_THROW(checkConfigurationFreeOfContact(ContactModel::resolve(p, a), a));
}

TEST(ContactBroadPhase, FindsExactlyThePairsBruteForceFinds) {
  // Two crumpled, interleaved sheets (deterministic seed) and a folded strip.
  std::mt19937 generator(20261212);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  Assembly a = emptyAssembly();
  Positions x;
  Triangles t;
  const double h = 0.05;
  gridMesh(24, 20, [&](int i, int j) { return Vec3(i * h, j * h, 0.0); }, x, t, true);
  addMember(a, "lower", x, t);
  gridMesh(20, 24, [&](int i, int j) { return Vec3(0.1 + i * h, 0.05 + j * h, 0.2); }, x, t);
  addMember(a, "upper", x, t);
  contact_test::zFoldedSheet(30, 12, h, 0.06, 3, x, t);
  x.row(2).array() += 0.5;
  addMember(a, "strip", x, t);
  const ContactModel c = givenParameters(a, 0.02, 10.0);
  const Model model = makeModel(a, 1.0);
  ContactTerm term(model, c);

  // Crumple: every node moved by up to 0.45 h in each direction, the upper sheet lowered.
  Positions y = a.folded;
  for (int n = 0; n < y.cols(); ++n) {
    for (int d = 0; d < 3; ++d) y(d, n) += 0.45 * h * jitter(generator);
    if (n >= 480 && n < 960) y(2, n) -= 0.2;
  }
  Forces f = Forces::Zero(3, y.cols());
  ContactDiagnostics diagnostics;
  term.evaluate(y, f, diagnostics);
  std::vector<std::pair<int, int>> hashed;
  term.candidatePairs(hashed);

  std::vector<std::pair<int, int>> brute;
  int active = 0;
  for (int n = 0; n < y.cols(); ++n)
    for (int k = 0; k < a.numTriangles(); ++k) {
      if ((a.triangles.col(k).array() == n).any()) continue;
      NodeTriangleProximity q;
      if (!nodeTriangleProximity(y.col(n), y.col(a.triangles(0, k)), y.col(a.triangles(1, k)), y.col(a.triangles(2, k)), q))
        continue;
      if (std::abs(q.signed_distance) < c.memory_band_m && q.insideFootprint(ContactModel::kMemoryFootprintTolerance))
        brute.emplace_back(n, k);
      if (std::abs(q.signed_distance) < c.thickness_m && q.insideFootprint(ContactModel::kFootprintTolerance)) ++active;
    }
  EXPECT_GT(brute.size(), 100u);
  EXPECT_EQ(hashed, brute);
  // Contacts: the active pairs, less the duplicates around shared edges and vertices.
  EXPECT_LE(diagnostics.active_contacts, active);
  EXPECT_GT(diagnostics.active_contacts, active / 2);
  const std::vector<NodeTrianglePair> pairs = findNodeTrianglePairs(y, a.triangles, c.thickness_m, c.cell_size_m);
  EXPECT_EQ(static_cast<int>(pairs.size()), active);
}

TEST(ContactBroadPhase, EdgeEdgePairsMatchBruteForce) {
  std::mt19937 generator(7);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  const Assembly a = twoSheets(12, 0.05, 0.2, 0.013, 0.021);
  const ContactModel c = givenParameters(a, 0.02, 10.0, true);
  ContactTerm term(makeModel(a, 1.0), c);
  Positions y = a.folded;
  for (int n = 0; n < y.cols(); ++n) {
    for (int d = 0; d < 3; ++d) y(d, n) += 0.02 * jitter(generator);
    if (n >= 144) y(2, n) -= 0.2;
  }
  Forces f = Forces::Zero(3, y.cols());
  ContactDiagnostics diagnostics;
  term.evaluate(y, f, diagnostics);
  const Eigen::Matrix2Xi& e = term.edges();
  int brute = 0;
  for (int i = 0; i < e.cols(); ++i)
    for (int j = i + 1; j < e.cols(); ++j) {
      if (e(0, i) == e(0, j) || e(0, i) == e(1, j) || e(1, i) == e(0, j) || e(1, i) == e(1, j)) continue;
      EdgeEdgeProximity p;
      if (!edgeEdgeProximity(y.col(e(0, i)), y.col(e(1, i)), y.col(e(0, j)), y.col(e(1, j)), p)) continue;
      if (p.s > 0.0 && p.s < 1.0 && p.t > 0.0 && p.t < 1.0 && p.distance < c.thickness_m && p.distance > 0.0) ++brute;
    }
  EXPECT_GT(brute, 10);
  EXPECT_EQ(diagnostics.edge_edge_contacts, brute);
  EXPECT_LT(f.rowwise().sum().norm(), 1e-9);
}

TEST(ContactTerm, DeterministicForAnyThreadCountAndAllocationFreeOnceWarm) {
  // 5000 nodes: above the size where the loops go parallel.
  const Assembly a = twoSheets(50, 0.02, 0.03, 0.007, 0.004);
  const ContactModel c = givenParameters(a, 0.01, 50.0);
  Model model = makeModel(a, 1.0);
  Positions y = a.folded;
  for (int n = 2500; n < y.cols(); ++n) y(2, n) -= 0.025 + 0.002 * std::sin(0.37 * n);
  const int max_threads = omp_get_max_threads();
  std::vector<Forces> results;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    ContactTerm term(model, c);
    Forces f = Forces::Zero(3, y.cols());
    ContactDiagnostics d;
    term.evaluate(y, f, d);
    EXPECT_GT(d.active_contacts, 500);
    results.push_back(f);
    // Warm: small motions afterwards allocate nothing.
    const long long growths = term.bufferGrowths();
    for (int step = 0; step < 5; ++step) {
      Positions z = y;
      z.row(2).array() += 1e-4 * step;
      f.setZero();
      term.evaluate(z, f, d);
    }
    EXPECT_EQ(term.bufferGrowths(), growths);
  }
  omp_set_num_threads(max_threads);
  EXPECT_TRUE(results[0] == results[1]);
  EXPECT_TRUE(results[0] == results[2]);
}

TEST(ContactTerm, ComputeWritesDiagnosticsIntoTheStateAndDisabledDoesNothing) {
  const Assembly a = twoSheets(5, 0.1, 0.04, 0.03, 0.02);
  Model model = makeModel(a, 1.0);
  model.scenario.contact.thickness_m = 0.03;
  model.scenario.contact.stiffness_n_m = 10.0;
  model.scenario.contact.damping_ratio = 0.2;
  std::vector<std::unique_ptr<ForceTerm>> terms = makeContactTerms(model);
  ASSERT_EQ(terms.size(), 2u);
  EXPECT_STREQ(terms[0]->name(), "contact");
  EXPECT_EQ(terms[0]->kind(), ForceKind::Conservative);
  EXPECT_STREQ(terms[1]->name(), "contact_damping");
  EXPECT_EQ(terms[1]->kind(), ForceKind::Dissipative);
  State state;
  state.node_position = a.folded;
  state.node_position.bottomRightCorner(1, 25).array() -= 0.02;  // upper sheet at 0.02
  state.node_velocity = Velocities::Zero(3, a.numNodes());
  state.node_velocity.bottomRightCorner(1, 25).array() = -1.0;
  StepContext ctx{model, state, 0.0, 1e-4};
  Forces f = Forces::Zero(3, a.numNodes());
  const double energy = terms[0]->compute(ctx, f);
  EXPECT_GT(state.contact.active_contacts, 0);
  EXPECT_NEAR(state.contact.min_gap_m, 0.02, 1e-12);
  EXPECT_NEAR(state.contact.max_penetration_m, 0.01, 1e-12);
  EXPECT_NEAR(energy, state.contact.active_contacts * 0.5 * 10.0 * 0.01 * 0.01, 1e-12);
  Forces g = Forces::Zero(3, a.numNodes());
  EXPECT_EQ(terms[1]->compute(ctx, g), 0.0);
  EXPECT_GT(g.bottomRightCorner(1, 25).sum(), 0.0);  // damping opposes the approach
  EXPECT_LT(g.rowwise().sum().norm(), 1e-12);

  model.scenario.contact.enabled = false;
  EXPECT_TRUE(makeContactTerms(model).empty());
  ContactTerm off(model);
  f.setZero();
  EXPECT_EQ(off.compute(ctx, f), 0.0);
  EXPECT_EQ(f.norm(), 0.0);
}

TEST(ContactForce, AlignedLayersGiveOneContactPerNodeOnSharedEdgesAndVertices) {
  // Vertex above vertex: each projection lies on a vertex shared by up to 6 triangles.
  const Assembly a = twoSheets(6, 0.1, 0.5);
  ContactTerm term(makeModel(a, 1.0), givenParameters(a, 0.03, 100.0));
  Positions y = a.folded;
  y.bottomRightCorner(1, 36).array() = 0.02;
  Forces f = Forces::Zero(3, y.cols());
  ContactDiagnostics d;
  const double energy = term.evaluate(y, f, d);
  EXPECT_EQ(d.active_contacts, 72);
  EXPECT_NEAR(energy, 72 * 0.5 * 100.0 * 0.01 * 0.01, 1e-12);
  // Own contact + the reaction of the node below: 2 k (h* - gap) on every upper node.
  for (int n = 36; n < 72; ++n) EXPECT_NEAR(f(2, n), 2.0 * 100.0 * 0.01, 1e-9) << "node " << n;
  // Upper shifted by half a cell in x: projections on shared edges.
  Positions z = y;
  z.block(0, 36, 1, 36).array() += 0.05;
  f.setZero();
  term.evaluate(z, f, d);
  EXPECT_EQ(d.active_contacts, 30 + 30);  // the 6 upper nodes beyond the lower edge see nothing
}

TEST(ContactCrossing, ContinuousTestFindsPassagesThroughTheTriangleOnly) {
  const Vec3 i(0, 0, 0), j(1, 0, 0), k(0, 1, 0);
  // Straight through the interior within one step: crossed.
  EXPECT_TRUE(nodeCrossesTriangle(Vec3(0.2, 0.2, 1e-4), i, j, k, Vec3(0.2, 0.2, -1e-4), i, j, k, 0.0));
  // Through the plane beside the triangle (past its hypotenuse): not a crossing.
  EXPECT_FALSE(nodeCrossesTriangle(Vec3(0.6, 0.6, 1e-4), i, j, k, Vec3(0.6, 0.6, -1e-4), i, j, k, 0.0));
  // The node stays on its side: no crossing.
  EXPECT_FALSE(nodeCrossesTriangle(Vec3(0.2, 0.2, 1e-4), i, j, k, Vec3(0.3, 0.2, 2e-5), i, j, k, 0.0));
  // The triangle sweeps through a resting node: crossed (all four nodes move).
  const Vec3 up(0, 0, 2e-4);
  EXPECT_TRUE(nodeCrossesTriangle(Vec3(0.2, 0.2, 1e-4), i, j, k, Vec3(0.2, 0.2, 1e-4), i + up, j + up, k + up, 0.0));
  // Sliding in the plane round an edge into the footprint while changing side only outside it:
  // the node crosses the plane at x = 1.0, y = 0.1 (outside), then enters the footprint above it.
  EXPECT_FALSE(nodeCrossesTriangle(Vec3(1.2, 0.1, -1e-4), i, j, k, Vec3(0.4, 0.1, 3e-4), i, j, k, 0.0));
  // The same path crossing the plane inside (at x = 0.8): crossed.
  EXPECT_TRUE(nodeCrossesTriangle(Vec3(1.2, 0.1, -1e-4), i, j, k, Vec3(0.4, 0.1, 1e-4), i, j, k, 0.0));
}

TEST(ContactForce, FootprintRampIsContinuousAndItsNodeForceIsTheGradient) {
  // A node at h = 0.05 < h* = 0.2 moving sideways off the edge x + y = 1 of the triangle
  // (0,0,0) (1,0,0) (0,1,0): the potential fades from 1/2 k pen^2 to 0 over the tolerance
  // band, continuously, and the force on the node is minus the gradient of that potential in all
  // three directions (the lateral part included).
  const Assembly a = nodeAndTriangle(Vec3(0.3, 0.3, 0.5));
  const Model model = makeModel(a, 1.0);
  ContactTerm term(model, givenParameters(a, 0.2, 500.0));
  const double tol = ContactModel::kFootprintTolerance, h = 0.05, full = 0.5 * 500.0 * 0.15 * 0.15;
  // Along the diagonal s: the smallest weight is w_i = 1 - 2 s (s = 0.5 on the edge).
  auto at = [&](double s) {
    Positions x = a.folded;
    x.col(3) = Vec3(s, s, h);
    return x;
  };
  EXPECT_NEAR(energyAt(term, at(0.45)), full, 1e-12);                      // inside
  EXPECT_NEAR(energyAt(term, at(0.5)), full, 1e-9);                        // on the edge
  EXPECT_LT(energyAt(term, at(0.5 + 0.5 * tol - 1e-6)), 1e-6 * full);      // end of the ramp
  double previous = energyAt(term, at(0.5));
  for (int q = 1; q <= 50; ++q) {  // monotone, no step
    const double e = energyAt(term, at(0.5 + 0.5 * tol * q / 50.0));
    EXPECT_LE(e, previous + 1e-12);
    EXPECT_LT(previous - e, 0.1 * full);
    previous = e;
  }
  for (double s : {0.51, 0.525, 0.54}) {
    const Positions x = at(s);
    Forces f = Forces::Zero(3, x.cols());
    ContactDiagnostics d;
    term.evaluate(x, f, d);
    ASSERT_EQ(d.active_contacts, 1) << s;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(f(c, 3), -energyGradient(term, x, 3, c, 1e-7), 1e-5 * f.col(3).norm() + 1e-9) << "s " << s << " axis " << c;
    }
    // Momentum: the reaction on the triangle balances the node's force.
    EXPECT_LT(f.rowwise().sum().norm(), 1e-12 * f.col(3).norm());
  }
}

TEST(Contact, BackwardEulerStepsCapThePenaltyAtTheStepsStableStiffness) {
  // In a backward-Euler step the penalty stays explicit: every node's stiffness, the E t floor
  // included, is capped at kStableStiffnessFraction m / h^2 (a soft constraint of the step in
  // use); an explicit step restores the given stiffness.
  const Assembly a = nodeAndTriangle(Vec3(0.2, 0.2, 0.5));
  const double mass = 1e-3, stiffness = 1e4;
  const Model model = makeModel(a, mass);
  ContactTerm term(model, givenParameters(a, 0.01, stiffness));
  const int probe = 3;
  EXPECT_EQ(term.nodeStiffness(probe), stiffness);
  const double h = 1e-3;  // cap 0.15 x 1e-3 / 1e-6 = 150 N/m
  term.timeStepChanged(h, true);
  EXPECT_NEAR(term.nodeStiffness(probe), ContactModel::kStableStiffnessFraction * mass / (h * h), 1e-9);
  term.timeStepChanged(1e-5, true);  // cap 1.5e6 N/m: the given stiffness
  EXPECT_EQ(term.nodeStiffness(probe), stiffness);
  term.timeStepChanged(h, false);
  EXPECT_EQ(term.nodeStiffness(probe), stiffness);
}

// The node-triangle pass's pre-test computes the plane distance in offset form, n . x_a - n . x_i,
// where the exact test computes n . (x_a - x_i); ContactTerm widens the pre-test by its round-off
// bound (16 eps max |x|_1) so that it rejects only pairs the exact test rejects. A triangle up to
// 10 km from the origin and a node over its footprint at a distance within a few round-off units
// of the memory band's edge: ContactTerm's remembered pairs must be exactly those the exact test
// (nodeTriangleProximity: |h| < band, inside the memory footprint) accepts. The same samples
// with the unwidened pre-test would lose pairs (counted here, and required to be many), so the
// check fails if the widening goes.
TEST(ContactProximity, PlaneOffsetPreTestLosesNoPairFarFromTheOrigin) {
  const Assembly a = nodeAndTriangle(Vec3(0.2, 0.3, 1.0));
  const Model model = makeModel(a, 1.0);
  const ContactModel c = givenParameters(a, 0.01, 10.0);
  const double band = c.memory_band_m, eps = std::numeric_limits<double>::epsilon();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int accepted = 0, rejected = 0, lost_unwidened = 0;
  std::vector<std::pair<int, int>> pairs;
  for (int sample = 0; sample < 20000; ++sample) {
    const double scale = std::pow(10.0, 4.0 * (0.5 * unit(rng) + 0.5));  // 1 m .. 10 km from the origin
    Positions x(3, 4);
    const Vec3 origin = scale * Vec3(unit(rng), unit(rng), unit(rng));
    x.col(0) = origin;
    x.col(1) = origin + Vec3(1.0, 0.1 * unit(rng), 0.1 * unit(rng));
    x.col(2) = origin + Vec3(0.1 * unit(rng), 1.0, 0.1 * unit(rng));
    const Vec3 area_normal = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0));
    const Vec3 normal = area_normal / area_normal.norm();
    // Over the footprint's interior, at the band's edge give or take 8 eps |x|_1.
    const double distance = band + 8.0 * eps * origin.lpNorm<1>() * unit(rng);
    x.col(3) = x.col(0) + 0.25 * (x.col(1) - x.col(0)) + 0.25 * (x.col(2) - x.col(0)) + distance * normal;
    // A fresh term per sample: its proximity list sizes its skin from the last step's motion,
    // and the samples are kilometres apart.
    ContactTerm term(model, c);
    Forces f = Forces::Zero(3, 4);
    ContactDiagnostics d;
    term.evaluate(x, f, d);
    term.candidatePairs(pairs);
    NodeTriangleProximity q;
    ASSERT_TRUE(nodeTriangleProximity(x.col(3), x.col(0), x.col(1), x.col(2), q));
    const bool exact = std::abs(q.signed_distance) < band && q.insideFootprint(ContactModel::kMemoryFootprintTolerance);
    const std::vector<std::pair<int, int>> expected = exact ? std::vector<std::pair<int, int>>{{3, 0}} : std::vector<std::pair<int, int>>{};
    ASSERT_EQ(pairs, expected) << "sample " << sample << " at " << scale << " m, h - band = " << q.signed_distance - band;
    (exact ? accepted : rejected) += 1;
    // The pre-test's own expression, without the widening.
    const double offset_form = normal[0] * x(0, 3) + normal[1] * x(1, 3) + normal[2] * x(2, 3) - normal.dot(x.col(0));
    if (exact && !(std::abs(offset_form) < band)) ++lost_unwidened;
  }
  std::printf("band edge: %d pairs accepted, %d rejected; the unwidened pre-test would lose %d\n", accepted, rejected, lost_unwidened);
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(rejected, 1000);
  EXPECT_GT(lost_unwidened, 10);
}
