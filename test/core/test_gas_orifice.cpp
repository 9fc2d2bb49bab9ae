// Orifice mass flow (METHOD.md section 3): critical ratio, choked constant, branch continuity.
#include <gtest/gtest.h>

#include <cmath>

#include "inflatable_deployment/core/gas/orifice.hpp"

using namespace inflatable_deployment::core;

namespace {
GasProperties nitrogen() {
  GasProperties gas;
  gas.gas_constant_j_kgk = 296.798;
  gas.heat_capacity_ratio = 1.4;
  return gas;
}
}  // namespace

TEST(Orifice, CriticalRatioAndChokedConstantForAir) {
  EXPECT_NEAR(criticalPressureRatio(1.4), 0.528282, 1e-6);
  // sqrt(1.4) (2/2.4)^3 = 0.684731
  EXPECT_NEAR(chokedFlowFunction(1.4), std::sqrt(1.4) * std::pow(2.0 / 2.4, 3.0), 1e-15);
  EXPECT_NEAR(chokedFlowFunction(1.4), 0.684731, 1e-6);
}

TEST(Orifice, ChokedFlowIsIndependentOfDownstreamAndMatchesFormula) {
  const GasProperties gas = nitrogen();
  const double cda = 0.6 * 1e-5, pu = 2e5, tu = 300.0;
  const double expected = cda * pu / std::sqrt(gas.gas_constant_j_kgk * tu) * chokedFlowFunction(1.4);
  EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.0, gas), expected, 1e-15 * expected);
  EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.3 * pu, gas), expected, 1e-15 * expected);
  EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.5 * pu, gas), expected, 1e-15 * expected);
}

TEST(Orifice, BranchesMeetContinuously) {
  const GasProperties gas = nitrogen();
  const double cda = 1e-5, pu = 1e5, tu = 290.0;
  const double rc = criticalPressureRatio(gas.heat_capacity_ratio);
  const double rl = gas.linear_branch_ratio;
  const double eps = 1e-10;
  // Choked / subsonic at r_c.
  const double below_c = orificeMassFlow(cda, pu, tu, (rc - eps) * pu, gas);
  const double above_c = orificeMassFlow(cda, pu, tu, (rc + eps) * pu, gas);
  EXPECT_NEAR(above_c, below_c, 1e-8 * below_c);
  // Subsonic / linear at r_l.
  const double below_l = orificeMassFlow(cda, pu, tu, (rl - eps) * pu, gas);
  const double above_l = orificeMassFlow(cda, pu, tu, (rl + eps) * pu, gas);
  EXPECT_NEAR(above_l, below_l, 1e-6 * below_l);
  // Linear branch: zero at r = 1, half way at the midpoint.
  EXPECT_EQ(orificeMassFlow(cda, pu, tu, pu, gas), 0.0);
  const double mid = orificeMassFlow(cda, pu, tu, 0.5 * (1.0 + rl) * pu, gas);
  EXPECT_NEAR(mid, 0.5 * orificeMassFlow(cda, pu, tu, rl * pu, gas), 1e-12 * mid);
}

TEST(Orifice, MonotoneInPressureDifferenceAndSigned) {
  const GasProperties gas = nitrogen();
  const double cda = 1e-5, pu = 1e5, tu = 300.0;
  double previous = orificeMassFlow(cda, pu, tu, pu, gas);
  for (int i = 1; i <= 2000; ++i) {
    const double r = 1.0 - i / 2000.0;
    const double flow = orificeMassFlow(cda, pu, tu, r * pu, gas);
    EXPECT_GE(flow, previous - 1e-18) << "r = " << r;
    previous = flow;
  }
  EXPECT_DOUBLE_EQ(signedOrificeMassFlow(cda, 5e4, 300.0, 1e5, 280.0, gas),
                   -orificeMassFlow(cda, 1e5, 280.0, 5e4, gas));
  EXPECT_EQ(orificeMassFlow(cda, 1e5, 300.0, 2e5, gas), 0.0);
  EXPECT_EQ(orificeMassFlow(0.0, 1e5, 300.0, 0.0, gas), 0.0);
}

namespace {
// METHOD.md 3, written out here independently of orifice.cpp: the isentropic nozzle's subsonic
// and choked mass flows [kg/s] for effective area cda [m^2], upstream (pu [Pa], tu [K]),
// downstream pd [Pa], gas constant rs [J/(kg K)], k [-].
double subsonicReference(double cda, double pu, double tu, double pd, double rs, double k) {
  const double r = pd / pu;
  return cda * pu * std::sqrt(2.0 * k / ((k - 1.0) * rs * tu) * (std::pow(r, 2.0 / k) - std::pow(r, (k + 1.0) / k)));
}
double chokedReference(double cda, double pu, double tu, double rs, double k) {
  return cda * pu / std::sqrt(rs * tu) * std::sqrt(k) * std::pow(2.0 / (k + 1.0), (k + 1.0) / (2.0 * (k - 1.0)));
}
}  // namespace

// The subsonic branch over (r_c, r_l] against the formula, for nitrogen (k = 1.4) and helium
// (k = 5/3, r_c = 0.4871), so that neither k nor the branch limits are built in. The two are
// the same expression evaluated by different code: agreement to a few ulp of pow/sqrt (1e-13
// relative) is the tolerance.
TEST(Orifice, SubsonicBranchMatchesTheIsentropicFormula) {
  GasProperties helium;
  helium.gas_constant_j_kgk = 2077.1;
  helium.heat_capacity_ratio = 5.0 / 3.0;
  for (const GasProperties& gas : {nitrogen(), helium}) {
    const double k = gas.heat_capacity_ratio, rs = gas.gas_constant_j_kgk;
    const double cda = 0.6 * 2e-6, pu = 1.5e5, tu = 310.0;
    const double rc = std::pow(2.0 / (k + 1.0), k / (k - 1.0));
    ASSERT_NEAR(criticalPressureRatio(k), rc, 1e-14);
    int checked = 0;
    for (double r : {rc + 1e-6, 0.55, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99, 0.9989, gas.linear_branch_ratio}) {
      if (r <= rc) continue;  // helium's r_c is below 0.55, nitrogen's above 0.5283
      const double expected = subsonicReference(cda, pu, tu, r * pu, rs, k);
      EXPECT_NEAR(orificeMassFlow(cda, pu, tu, r * pu, gas), expected, 1e-13 * expected) << "k = " << k << ", r = " << r;
      ++checked;
    }
    EXPECT_GE(checked, 9);
    // Below r_c the choked value, which is the subsonic formula's maximum (at r = r_c).
    const double choked = chokedReference(cda, pu, tu, rs, k);
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.5 * rc * pu, gas), choked, 1e-13 * choked);
    EXPECT_NEAR(subsonicReference(cda, pu, tu, rc * pu, rs, k), choked, 1e-12 * choked);
  }
}

// Near equal pressures (r > r_l) the flow is linear in 1 - r, through the subsonic value at r_l
// and 0 at r = 1 (orifice.hpp): checked at several r against that formula, also for a wider
// linear band (r_l = 0.99) so that the branch follows GasProperties::linear_branch_ratio. The
// linear branch deviates from the subsonic formula it replaces; near r = 1 the subsonic flow goes
// as sqrt(1 - r), so the replaced value must be the smaller one (flow under-estimated, not over).
TEST(Orifice, LinearBranchFollowsItsStatedFormulaAndRatio) {
  for (double rl : {kLinearBranchRatio, 0.99}) {
    GasProperties gas = nitrogen();
    gas.linear_branch_ratio = rl;
    const double k = gas.heat_capacity_ratio, rs = gas.gas_constant_j_kgk;
    const double cda = 1e-6, pu = 3.1e4, tu = 300.68;
    const double at_rl = subsonicReference(cda, pu, tu, rl * pu, rs, k);
    for (double s : {0.1, 0.25, 0.5, 0.75, 0.9, 0.999}) {
      const double r = rl + s * (1.0 - rl);
      const double expected = at_rl * (1.0 - r) / (1.0 - rl);
      const double flow = orificeMassFlow(cda, pu, tu, r * pu, gas);
      // pd = r pu rounds, so r is known to 1 ulp: (1 - r) to 1e-16 / (1 - r) <= 1e-12 relative.
      EXPECT_NEAR(flow, expected, 1e-11 * at_rl) << "r_l = " << rl << ", r = " << r;
      EXPECT_LT(flow, subsonicReference(cda, pu, tu, r * pu, rs, k)) << "r = " << r;
    }
    // Continuity at r_l from both sides: 1e-12 away the flow changes by its slope (at most
    // mdot(r_l) / (1 - r_l), the linear branch's, 1e3 mdot at r_l = 0.999) times 1e-12.
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, (rl + 1e-12) * pu, gas), at_rl, 1e-8 * at_rl);
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, (rl - 1e-12) * pu, gas), at_rl, 1e-8 * at_rl);
  }
  // Between r = 0.99 and 0.999 the two settings differ (subsonic vs linear): the ratio is used.
  GasProperties wide = nitrogen();
  wide.linear_branch_ratio = 0.99;
  const double narrow_flow = orificeMassFlow(1e-6, 3.1e4, 300.0, 0.995 * 3.1e4, nitrogen());
  const double wide_flow = orificeMassFlow(1e-6, 3.1e4, 300.0, 0.995 * 3.1e4, wide);
  EXPECT_NEAR(narrow_flow, subsonicReference(1e-6, 3.1e4, 300.0, 0.995 * 3.1e4, 296.798, 1.4), 1e-13 * narrow_flow);
  EXPECT_LT(wide_flow, 0.95 * narrow_flow);
}

// The per-gas constants are cached between calls; alternating gases (k and r_l) call after call
// must each get their own constants (a stale cache would give helium nitrogen's choked function).
TEST(Orifice, AlternatingGasesEachGetTheirOwnConstants) {
  GasProperties helium;
  helium.gas_constant_j_kgk = 2077.1;
  helium.heat_capacity_ratio = 5.0 / 3.0;
  GasProperties wide = nitrogen();
  wide.linear_branch_ratio = 0.99;
  const double cda = 1e-6, pu = 1e5, tu = 300.0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.0, helium), chokedReference(cda, pu, tu, 2077.1, 5.0 / 3.0),
                1e-13 * chokedReference(cda, pu, tu, 2077.1, 5.0 / 3.0));
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.0, nitrogen()), chokedReference(cda, pu, tu, 296.798, 1.4),
                1e-13 * chokedReference(cda, pu, tu, 296.798, 1.4));
    const double at_rl = subsonicReference(cda, pu, tu, 0.99 * pu, 296.798, 1.4);
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.995 * pu, wide), 0.5 * at_rl, 1e-10 * at_rl);
    EXPECT_NEAR(orificeMassFlow(cda, pu, tu, 0.995 * pu, nitrogen()), subsonicReference(cda, pu, tu, 0.995 * pu, 296.798, 1.4),
                1e-12 * at_rl);
  }
}
