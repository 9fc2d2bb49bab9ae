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
