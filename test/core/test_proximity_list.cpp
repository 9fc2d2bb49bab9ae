/// The shared Verlet list of node-triangle pairs (proximity_list.hpp): while every node stays
/// within half the skin of the reference positions, the list holds every pair the penalty's
/// footprint test and the collision filter's continuous test can need (checked against brute
/// force over all pairs); so does its near list (the second level) within half its own skin;
/// it rebuilds exactly when a node moves farther; a ContactTerm driven
/// through many small steps finds, step for step, the same contacts as brute force; and the
/// antenna's crease pairs are flagged and its joint pairs left out (ContactExclusions).

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/contact/proximity.hpp"
#include "inflatable_deployment/core/contact/proximity_list.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;

namespace {

constexpr double kSpacing = 0.02;  // [m]
constexpr double kGap = 0.004;     // layer spacing of the folded strip [m]

struct Strip {
  Positions x;
  Triangles triangles;
};

/// A 3-layer Z-folded strip (30 x 8 nodes): layers 4 mm apart, so many pairs lie within a skin.
Strip foldedStrip() {
  Strip s;
  contact_test::zFoldedSheet(30, 8, kSpacing, kGap, 3, s.x, s.triangles);
  return s;
}

/// Random displacement of every node, each of length below `largest` [m].
Positions displaced(const Positions& x, double largest, std::mt19937& generator) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Positions y = x;
  for (int n = 0; n < x.cols(); ++n) {
    Vec3 d(u(generator), u(generator), u(generator));
    while (d.norm() > 1.0 || d.norm() == 0.0) d = Vec3(u(generator), u(generator), u(generator));
    y.col(n) += largest * d;
  }
  return y;
}

std::set<std::pair<int, int>> listed(const ProximityList& list) {
  std::set<std::pair<int, int>> pairs;
  for (int a = 0; a < list.numNodes(); ++a)
    for (int e = list.begin(a); e < list.end(a); ++e) pairs.insert({a, list.triangle(e)});
  return pairs;
}

bool holds(const Triangles& t, int k, int a) { return t(0, k) == a || t(1, k) == a || t(2, k) == a; }

}  // namespace

// Penalty side: every node inside a triangle's footprint box (band, tolerance 0.15) of the moved
// configuration is listed, for nodes moved by up to 0.499 skin from the reference.
TEST(ProximityList, HoldsEveryFootprintPairWhileNodesStayWithinHalfTheSkin) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  const double band = 0.0015, tolerance = ContactModel::kMemoryFootprintTolerance;
  ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), band, tolerance, 0.03, 0.01);
  // First call builds; the skin from a 1 mm step is 2 x 32 x 1 mm, capped at 10 mm.
  ASSERT_TRUE(list.ensure(s.x, nullptr, 0.001));
  EXPECT_DOUBLE_EQ(list.skin(), 0.01);
  const std::set<std::pair<int, int>> pairs = listed(list);
  std::mt19937 generator(7);
  int needed = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const Positions y = displaced(s.x, 0.499 * list.skin(), generator);
    EXPECT_FALSE(list.ensure(y, nullptr, 0.0)) << "no node left the half skin: no rebuild";
    for (int a = 0; a < y.cols(); ++a)
      for (int k = 0; k < s.triangles.cols(); ++k) {
        if (holds(s.triangles, k, a)) continue;
        Vec3 lower, upper;
        footprintBox(y.col(s.triangles(0, k)), y.col(s.triangles(1, k)), y.col(s.triangles(2, k)), band, tolerance, lower, upper);
        if ((y.col(a).array() < lower.array()).any() || (y.col(a).array() > upper.array()).any()) continue;
        ++needed;
        EXPECT_TRUE(pairs.count({a, k})) << "node " << a << " triangle " << k << " trial " << trial;
      }
  }
  EXPECT_GT(needed, 1000);  // the check is not vacuous
  // Fold-over flags: exactly the pairs across one mesh edge.
  for (int a = 0; a < list.numNodes(); ++a)
    for (int e = list.begin(a); e < list.end(a); ++e) {
      const int k = list.triangle(e);
      EXPECT_EQ(list.foldOver(e), neighbours.acrossOneEdge(a, s.triangles(0, k), s.triangles(1, k), s.triangles(2, k)));
    }
  // One node beyond the half skin: a rebuild from the new positions.
  Positions moved = s.x;
  moved(2, 40) += 0.51 * list.skin();
  const long long before = list.rebuilds();
  EXPECT_TRUE(list.ensure(moved, nullptr, 0.0));
  EXPECT_EQ(list.rebuilds(), before + 1);
  EXPECT_FALSE(list.ensure(moved, nullptr, 0.0));
}

// A skin chosen in a fast phase is shrunk once the motion calms down: after one 2.5 mm step (skin
// 2 x 64 x 2.5 mm = 0.32 m) the still mesh is rebuilt with a smaller skin within about 50 calls
// (the recent step decays by 0.97 per call; rebuilt when the skin exceeds 4 x the one wanted),
// and not rebuilt again while still.
TEST(ProximityList, ShrinksASkinLeftLargeByAFastPhase) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), 0.0015, 0.15, 0.03, 0.5);
  ASSERT_TRUE(list.ensure(s.x, nullptr, 0.0025));
  EXPECT_NEAR(list.skin(), 0.32, 1e-12);
  const int large = list.size();
  int calls = 0;
  while (!list.ensure(s.x, nullptr, 0.0) && calls < 200) ++calls;
  EXPECT_GT(calls, 30);
  EXPECT_LT(calls, 60);
  EXPECT_LT(list.skin(), 0.25 * 0.32);
  EXPECT_LT(list.size(), large);
  for (int k = 0; k < 100; ++k) {
    if (list.ensure(s.x, nullptr, 0.0) && list.skin() > 0.0015) {
      // Further shrinking down to the smallest skin is allowed; growing back is not.
      EXPECT_LE(list.skin(), 0.25 * 0.32);
    }
  }
}

/// The pairs (node, triangle) whose node passes through the triangle during x -> next (brute force).
std::vector<std::pair<int, int>> collidingPairs(const Strip& s, const Positions& next) {
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < s.x.cols(); ++a)
    for (int k = 0; k < s.triangles.cols(); ++k) {
      if (holds(s.triangles, k, a)) continue;
      const int i = s.triangles(0, k), j = s.triangles(1, k), l = s.triangles(2, k);
      if (nodeCrossesTriangle(s.x.col(a), s.x.col(i), s.x.col(j), s.x.col(l), next.col(a), next.col(i), next.col(j), next.col(l), 0.0))
        pairs.emplace_back(a, k);
    }
  return pairs;
}

std::set<std::pair<int, int>> nearListed(const ProximityList& list) {
  std::set<std::pair<int, int>> pairs;
  for (int a = 0; a < list.numNodes(); ++a)
    for (int e = list.nearBegin(a); e < list.nearEnd(a); ++e) pairs.insert({a, list.nearTriangleData()[e]});
  return pairs;
}

// The near list (the second level): a subsequence of the list with the same per-entry data,
// holding every pair within the penalty's reach (|h| < band over the footprint, tolerance 0.15)
// for nodes moved by up to 0.499 of its skin from where it was built, without a rebuild of
// either; a node beyond half the near skin (within half the list's) rebuilds only the near list.
TEST(ProximityList, NearListHoldsEveryPairInReachWhileNodesStayWithinHalfItsSkin) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  const double band = 0.0015, tolerance = ContactModel::kMemoryFootprintTolerance;
  ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), band, tolerance, 0.03, 0.01);
  // A 0.2 mm step: list skin 2 x 64 x 0.2 mm = 25.6 mm, capped at 10 mm; near 2 x 12 x 0.2 = 4.8 mm.
  ASSERT_TRUE(list.ensure(s.x, nullptr, 0.0002));
  EXPECT_DOUBLE_EQ(list.skin(), 0.01);
  EXPECT_NEAR(list.nearSkin(), 0.0048, 1e-15);
  // Subsequence with the same data, in the list's order.
  for (int a = 0; a < list.numNodes(); ++a) {
    int e = list.begin(a);
    for (int q = list.nearBegin(a); q < list.nearEnd(a); ++q) {
      while (e < list.end(a) && list.triangle(e) != list.nearTriangleData()[q]) ++e;
      ASSERT_LT(e, list.end(a)) << "node " << a << ": near entry " << q << " is not in the list, in order";
      EXPECT_EQ(list.nearReferenceGapData()[q], list.referenceGap(e));
      EXPECT_EQ(list.nearKindData()[q], list.kindData()[e]);
      ++e;
    }
  }
  // The plane test makes it smaller than the list: the strip's layers are 4 mm apart, beyond
  // band + 1.5 x 4.8 mm of each other's planes only for the outer layers, so expect a real cut.
  EXPECT_LT(list.nearSize(), list.size());
  const std::set<std::pair<int, int>> pairs = nearListed(list);
  const long long rebuilds = list.rebuilds(), near_rebuilds = list.nearRebuilds();
  std::mt19937 generator(5);
  int needed = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const Positions y = displaced(s.x, 0.499 * list.nearSkin(), generator);
    EXPECT_FALSE(list.ensure(y, nullptr, 0.0));
    for (int a = 0; a < y.cols(); ++a)
      for (int k = 0; k < s.triangles.cols(); ++k) {
        if (holds(s.triangles, k, a)) continue;
        NodeTriangleProximity q;
        if (!nodeTriangleProximity(y.col(a), y.col(s.triangles(0, k)), y.col(s.triangles(1, k)), y.col(s.triangles(2, k)), q)) continue;
        if (!(std::abs(q.signed_distance) < band && q.insideFootprint(tolerance))) continue;
        ++needed;
        EXPECT_TRUE(pairs.count({a, k})) << "node " << a << " triangle " << k << " trial " << trial;
      }
  }
  EXPECT_GT(needed, 100);  // the check is not vacuous
  EXPECT_EQ(list.rebuilds(), rebuilds);
  EXPECT_EQ(list.nearRebuilds(), near_rebuilds);
  Positions moved = s.x;
  moved(2, 40) += 0.51 * list.nearSkin();  // beyond half the near skin, within half the list's
  EXPECT_FALSE(list.ensure(moved, nullptr, 0.0));
  EXPECT_EQ(list.rebuilds(), rebuilds);
  EXPECT_EQ(list.nearRebuilds(), near_rebuilds + 1);
}

// Filter side of the near list: every pair that collides during a step x -> x_next is in it once
// ensure(x, &x_next) has run (steps shorter and longer than the capped skins).
TEST(ProximityList, NearListHoldsEveryPairThatCollidesDuringTheStep) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  std::mt19937 generator(13);
  for (const double step : {0.001, 0.004, 0.02}) {
    ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), 0.0, 0.0, 0.03, 0.01);
    const Positions next = displaced(s.x, step, generator);
    list.ensure(s.x, &next, 0.0);
    const std::set<std::pair<int, int>> pairs = nearListed(list);
    const std::vector<std::pair<int, int>> colliding = collidingPairs(s, next);
    for (const auto& c : colliding) EXPECT_TRUE(pairs.count(c)) << "step " << step << ": node " << c.first << " triangle " << c.second;
    if (step > 0.002) {
      EXPECT_FALSE(colliding.empty()) << "step " << step << ": the layers 4 mm apart must collide";
    }
  }
}

// Filter side: every pair whose node passes through the triangle during a step x -> x_next is
// listed once ensure(x, &x_next) has run, even for a step longer than the largest skin (the
// skin then grows to hold the step).
TEST(ProximityList, HoldsEveryPairThatCollidesDuringTheStep) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  std::mt19937 generator(11);
  for (const double step : {0.004, 0.008, 0.02}) {
    ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), 0.0, 0.0, 0.03, 0.01);
    const Positions next = displaced(s.x, step, generator);
    list.ensure(s.x, &next, 0.0);
    EXPECT_GE(list.skin(), 2.0 * step * 0.99) << "the skin holds the step";
    const std::set<std::pair<int, int>> pairs = listed(list);
    const std::vector<std::pair<int, int>> colliding = collidingPairs(s, next);
    for (const auto& c : colliding) EXPECT_TRUE(pairs.count(c)) << "step " << step << ": node " << c.first << " triangle " << c.second;
    EXPECT_FALSE(colliding.empty()) << "step " << step << ": the layers 4 mm apart must collide";
  }
}

// The ContactTerm over 320 small steps of a strip pressed together (the list rebuilt a few
// times, most steps reusing it): each step's remembered pairs equal brute force.
TEST(ProximityList, ContactTermFindsTheBruteForcePairsStepAfterStep) {
  Strip s = foldedStrip();
  Assembly a = contact_test::emptyAssembly();
  contact_test::addMember(a, "strip", s.x, s.triangles);
  ContactParams p;
  p.thickness_m = 0.001;  // band 1.5 mm
  p.stiffness_n_m = 10.0;
  const ContactModel c = ContactModel::resolve(p, a);
  const Model model = contact_test::makeModel(a, 1.0);
  ContactTerm term(model, c);
  std::mt19937 generator(3);
  Positions y = a.folded;
  ContactDiagnostics diagnostics;
  int mismatches = 0, nonempty = 0;
  for (int step = 0; step < 320; ++step) {
    // Press the outer layers onto the middle one, 10 um per step with a little noise: within
    // the band (gap below 1.5 mm) from step 250.
    for (int n = 0; n < y.cols(); ++n) {
      if (a.folded(2, n) > 1.5 * kGap) y(2, n) -= 1e-5;
      if (a.folded(2, n) < 0.5 * kGap) y(2, n) += 1e-5;
    }
    y = displaced(y, 2e-6, generator);
    Forces f = Forces::Zero(3, y.cols());
    term.evaluate(y, f, diagnostics);
    std::vector<std::pair<int, int>> hashed;
    term.candidatePairs(hashed);
    std::vector<std::pair<int, int>> brute;
    for (int n = 0; n < y.cols(); ++n)
      for (int k = 0; k < a.numTriangles(); ++k) {
        if (holds(a.triangles, k, n)) continue;
        NodeTriangleProximity q;
        if (!nodeTriangleProximity(y.col(n), y.col(a.triangles(0, k)), y.col(a.triangles(1, k)), y.col(a.triangles(2, k)), q))
          continue;
        if (std::abs(q.signed_distance) < c.memory_band_m && q.insideFootprint(ContactModel::kMemoryFootprintTolerance))
          brute.emplace_back(n, k);
      }
    if (hashed != brute) ++mismatches;
    if (!brute.empty()) ++nonempty;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(nonempty, 50) << "the layers come within the band";
  EXPECT_GT(term.listRebuilds(), 1);
  EXPECT_LT(term.listRebuilds(), 100) << "most steps reuse the list";
}

// The antenna's exclusions: every hinge's fold-line nodes carry that hinge; every tied node and
// its mesh neighbours carry their joint and side; a crease pair is listed and flagged (the filter
// gives it impulses but no impact zone), a joint pair is left out, a pair of two folded bands of one
// tube away from the fold line is neither. Built on the stowed antenna, the shared list holds
// no joint pair, flags the crease pairs, and still pairs across members.
TEST(ProximityList, AntennaCreaseAndJointPairsAreLeftOut) {
  const Scenario scenario = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml");
  const Assembly a = buildAssembly(scenario);
  const NodeNeighbours neighbours(a.triangles, a.numNodes());
  const ContactExclusions e = contactExclusions(a, neighbours);
  ASSERT_EQ(static_cast<int>(e.creases.size()), a.numNodes());
  ASSERT_EQ(static_cast<int>(e.joint.size()), a.numNodes());
  for (std::size_t h = 0; h < a.hinges.size(); ++h)
    for (int n : a.hinges[h].ring) EXPECT_EQ(e.creases[static_cast<std::size_t>(n)], static_cast<int>(h)) << a.hinges[h].name;
  for (const Tie& tie : a.ties) {
    EXPECT_EQ(e.joint[static_cast<std::size_t>(tie.node_a)] % 2, 0) << tie.joint;
    EXPECT_EQ(e.joint[static_cast<std::size_t>(tie.node_b)] % 2, 1) << tie.joint;
    EXPECT_EQ(e.joint[static_cast<std::size_t>(tie.node_a)] ^ 1, e.joint[static_cast<std::size_t>(tie.node_b)]) << tie.joint;
  }
  // A crease pair: a fold-line node and a triangle with a vertex on the same line (not its own).
  const Hinge& hinge = a.hinges.front();
  const int on_line = hinge.ring.front();
  int crease_pairs = 0, band_pairs = 0;
  for (int t = 0; t < a.numTriangles(); ++t) {
    const int i = a.triangles(0, t), j = a.triangles(1, t), k = a.triangles(2, t);
    if (i == on_line || j == on_line || k == on_line) continue;
    const bool touches_line = std::count(hinge.ring.begin(), hinge.ring.end(), i) + std::count(hinge.ring.begin(), hinge.ring.end(), j) +
                                  std::count(hinge.ring.begin(), hinge.ring.end(), k) > 0;
    if (touches_line) {
      EXPECT_TRUE(e.crease(on_line, i, j, k)) << "triangle " << t;
      EXPECT_FALSE(e.excludes(on_line, i, j, k)) << "triangle " << t;
      ++crease_pairs;
    } else if (a.triangle_member[t] == hinge.member) {
      // The other bands of the same tube (the first hinge's ring is not at a joint).
      ASSERT_LT(e.joint[static_cast<std::size_t>(on_line)], 0);
      EXPECT_FALSE(e.excludes(on_line, i, j, k) || e.crease(on_line, i, j, k)) << "triangle " << t;
      ++band_pairs;
    }
  }
  EXPECT_GT(crease_pairs, 0);
  EXPECT_GT(band_pairs, 0);
  // A joint pair: a tube node tied to the torus against a torus triangle at the tied node.
  const Tie& tie = a.ties.front();
  int joint_pairs = 0;
  for (int t = 0; t < a.numTriangles(); ++t) {
    const int i = a.triangles(0, t), j = a.triangles(1, t), k = a.triangles(2, t);
    if (i != tie.node_b && j != tie.node_b && k != tie.node_b) continue;
    EXPECT_TRUE(e.excludes(tie.node_a, i, j, k));
    ++joint_pairs;
  }
  EXPECT_GT(joint_pairs, 0);
  // The list on the stowed antenna: nothing excluded in it, and pairs between members remain.
  ProximityList list(a.triangles, neighbours, a.numNodes(), 0.01, 0.15, 0.5, 0.05);
  list.setExclusions(e);
  list.ensure(a.folded, nullptr, 0.0);
  int across_members = 0, crease_listed = 0;
  auto memberOf = [&](int n) {
    for (std::size_t m = 0; m < a.members.size(); ++m)
      if (n >= a.members[m].first_node && n < a.members[m].first_node + a.members[m].num_nodes) return static_cast<int>(m);
    return -1;
  };
  for (int n = 0; n < a.numNodes(); ++n)
    for (int q = list.begin(n); q < list.end(n); ++q) {
      const int t = list.triangle(q);
      const int i = a.triangles(0, t), j = a.triangles(1, t), k = a.triangles(2, t);
      EXPECT_FALSE(e.excludes(n, i, j, k));
      EXPECT_EQ(list.foldOver(q), neighbours.acrossOneEdge(n, i, j, k));
      EXPECT_EQ(list.crease(q), !neighbours.acrossOneEdge(n, i, j, k) && e.crease(n, i, j, k));
      if (e.crease(n, i, j, k)) ++crease_listed;
      if (memberOf(n) != a.triangle_member[t]) ++across_members;
    }
  EXPECT_GT(across_members, 0);
  EXPECT_GT(crease_listed, 0) << "crease pairs stay listed";
}

// The collision filter skips listed pairs farther apart at the reference than their nodes have
// moved (ProximityList::referenceGap()): the gap is a lower bound of the node-triangle distance
// at the reference (against the distance to 231 points of each triangle, an upper bound of it),
// and no pair that collides during a step is beyond that rejection.
TEST(ProximityList, ReferenceGapBoundsTheDistanceAndKeepsEveryCollidingPair) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  std::mt19937 generator(5);
  int checked = 0, rejected = 0, collisions = 0;
  for (const double step : {0.004, 0.008}) {
    ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), 0.0, 0.0, 0.03, 0.01);
    const Positions next = displaced(s.x, step, generator);
    list.ensure(s.x, &next, 0.0);
    const Positions& ref = list.reference();
    auto moved = [&](int n) { return std::sqrt(std::max((s.x.col(n) - ref.col(n)).squaredNorm(), (next.col(n) - ref.col(n)).squaredNorm())); };
    for (int a = 0; a < s.x.cols(); ++a) {
      for (int e = list.begin(a); e < list.end(a); ++e) {
        const int k = list.triangle(e);
        const int i = s.triangles(0, k), j = s.triangles(1, k), l = s.triangles(2, k);
        double sampled = 1e300;
        for (int p = 0; p <= 20; ++p)
          for (int q = 0; p + q <= 20; ++q) {
            const Vec3 point = ref.col(i) + (p / 20.0) * (ref.col(j) - ref.col(i)) + (q / 20.0) * (ref.col(l) - ref.col(i));
            sampled = std::min(sampled, (ref.col(a) - point).norm());
          }
        EXPECT_LE(list.referenceGap(e), sampled + 1e-12) << "node " << a << " triangle " << k;
        ++checked;
        const double reach = moved(a) + std::max({moved(i), moved(j), moved(l)});
        const bool skipped = list.referenceGap(e) > reach;
        rejected += skipped ? 1 : 0;
        if (nodeCrossesTriangle(s.x.col(a), s.x.col(i), s.x.col(j), s.x.col(l), next.col(a), next.col(i), next.col(j), next.col(l), 0.0)) {
          ++collisions;
          EXPECT_FALSE(skipped) << "step " << step << ": colliding node " << a << " triangle " << k << " rejected";
        }
      }
    }
  }
  std::printf("%d listed pairs checked, %d rejected by the reference gap, %d colliding\n", checked, rejected, collisions);
  EXPECT_GT(collisions, 0);
  EXPECT_GT(rejected, 0);
}

// The entries by triangle (the collision filter's candidate passes take a moved triangle's pairs
// from it), of the list and of its near list: every entry once, under its own triangle, ascending.
TEST(ProximityList, EntriesByTriangleHoldEveryEntryOnceInOrder) {
  const Strip s = foldedStrip();
  const NodeNeighbours neighbours(s.triangles, static_cast<int>(s.x.cols()));
  ProximityList list(s.triangles, neighbours, static_cast<int>(s.x.cols()), 0.0, 0.0, 0.03, 0.01);
  std::mt19937 generator(3);
  const Positions next = displaced(s.x, 0.004, generator);
  list.ensure(s.x, &next, 0.0);
  ASSERT_GT(list.size(), 0);
  std::vector<int> seen(static_cast<std::size_t>(list.size()), 0);
  for (int t = 0; t < s.triangles.cols(); ++t) {
    for (int r = list.triangleBegin(t); r < list.triangleBegin(t + 1); ++r) {
      const int e = list.entriesOfTriangle()[static_cast<std::size_t>(r)];
      EXPECT_EQ(list.triangle(e), t);
      if (r > list.triangleBegin(t)) {
        EXPECT_LT(list.entriesOfTriangle()[static_cast<std::size_t>(r) - 1], e);
      }
      ++seen[static_cast<std::size_t>(e)];
    }
  }
  EXPECT_EQ(list.triangleBegin(static_cast<int>(s.triangles.cols())), list.size());
  for (int count : seen) EXPECT_EQ(count, 1);
  // The same for the near list's entries, and nearTriangles() are its triangles, ascending.
  ASSERT_GT(list.nearSize(), 0);
  std::vector<int> near_seen(static_cast<std::size_t>(list.nearSize()), 0);
  std::vector<int> with_entries;
  for (int t = 0; t < s.triangles.cols(); ++t) {
    if (list.nearTriangleBegin(t + 1) > list.nearTriangleBegin(t)) with_entries.push_back(t);
    for (int r = list.nearTriangleBegin(t); r < list.nearTriangleBegin(t + 1); ++r) {
      const int e = list.nearEntriesOfTriangle()[static_cast<std::size_t>(r)];
      EXPECT_EQ(list.nearTriangleData()[e], t);
      if (r > list.nearTriangleBegin(t)) {
        EXPECT_LT(list.nearEntriesOfTriangle()[static_cast<std::size_t>(r) - 1], e);
      }
      ++near_seen[static_cast<std::size_t>(e)];
    }
  }
  EXPECT_EQ(list.nearTriangleBegin(static_cast<int>(s.triangles.cols())), list.nearSize());
  for (int count : near_seen) EXPECT_EQ(count, 1);
  EXPECT_EQ(list.nearTriangles(), with_entries);
}
