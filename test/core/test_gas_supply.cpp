// A supply valve feeding a rigid tank (METHOD.md 3): the valve's flow against the isentropic
// orifice formula at the tank pressure in each regime, and the tank's pressure history against
// the closed form of the choked phase and an independent RK4 integration of the fill.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/gas/gas_network.hpp"

using namespace inflatable_deployment::core;

namespace {

constexpr double kRs = 296.798, kK = 1.4;        // nitrogen [J/(kg K)], [-]
constexpr double kSupplyPa = 1e5, kSupplyK = 300.0;
constexpr double kArea = 1e-6, kCd = 0.6;         // [m^2], [-]
constexpr double kTankM3 = 1e-4;                  // rigid tank volume [m^3]

// METHOD.md 3 and orifice.hpp's linear branch, written out independently of orifice.cpp:
// flow [kg/s] from (pu, tu) to pd through cda [m^2], r_l the linear branch ratio.
double referenceFlow(double cda, double pu, double tu, double pd, double rl = 0.999) {
  if (pd >= pu) return 0.0;
  const double k = kK;
  const double rc = std::pow(2.0 / (k + 1.0), k / (k - 1.0));
  const auto subsonic = [&](double r) {
    return cda * pu * std::sqrt(2.0 * k / ((k - 1.0) * kRs * tu) * (std::pow(r, 2.0 / k) - std::pow(r, (k + 1.0) / k)));
  };
  const double r = pd / pu;
  if (r <= rc) return cda * pu / std::sqrt(kRs * tu) * std::sqrt(k) * std::pow(2.0 / (k + 1.0), (k + 1.0) / (2.0 * (k - 1.0)));
  if (r > rl) return subsonic(rl) * (1.0 - r) / (1.0 - rl);
  return subsonic(r);
}

// One rigid tank (no surface: the volume is set by hand) fed by a supply valve open at `fraction`.
GasModel tankWithSupply(double fraction) {
  GasModel model;
  model.gas.gas_constant_j_kgk = kRs;
  model.gas.heat_capacity_ratio = kK;
  model.cv = model.gas.cv();
  model.cp = model.gas.cp();
  model.initial_temperature_k = 300.0;
  model.ambient_temperature_k = 300.0;
  GasCompartment tank;
  tank.name = "tank";
  tank.minimum_volume_m3 = 1e-12;
  model.compartments.push_back(tank);
  GasValve valve;
  valve.name = "inlet";
  valve.compartment = 0;
  valve.mode = ValveMode::Supply;
  valve.supply_pressure_pa = kSupplyPa;
  valve.supply_temperature_k = kSupplyK;
  valve.area_m2 = kArea;
  valve.discharge_coefficient = kCd;
  valve.initial_open_fraction = fraction;
  model.valves.push_back(valve);
  return model;
}

// The state with the tank holding gas at (p [Pa], t [K]).
State tankAt(const GasModel& model, double p, double t) {
  State state;
  initializeGasState(model, Positions(3, 0), state);
  state.compartment_volume[0] = kTankM3;
  state.compartment_gas_mass[0] = p * kTankM3 / (kRs * t);
  state.compartment_internal_energy[0] = p * kTankM3 / (kK - 1.0);
  updateGasDerived(model, state);
  return state;
}

}  // namespace

// gasRates() of the tank at pressures in the choked, subsonic and linear regimes and above the
// supply: dm/dt = fraction Cd A x the orifice flow from the supply to the tank, dU/dt = c_p
// T_supply dm/dt (rigid tank, no outflow). Same formula, different code: 1e-13 relative.
TEST(GasSupply, ValveFlowIsTheOrificeFormulaAtTheTankPressure) {
  const double fraction = 0.5;
  const GasModel model = tankWithSupply(fraction);
  const double cda = kCd * kArea * fraction;
  const double rc = std::pow(2.0 / (kK + 1.0), kK / (kK - 1.0));
  for (double p : {1e3, 0.5 * rc * kSupplyPa, 0.6 * kSupplyPa, 0.9 * kSupplyPa, 0.9995 * kSupplyPa, 1.2 * kSupplyPa}) {
    State state = tankAt(model, p, 280.0);
    GasFlows flows;
    flows.resize(1, 1, 0, 0);
    double mass = state.compartment_gas_mass[0], energy = state.compartment_internal_energy[0];
    double volume = kTankM3, rate = 0.0, dmass = 0.0, denergy = 0.0;
    gasRates(model, state, &mass, &energy, &volume, &rate, &dmass, &denergy, &flows);
    const double expected = referenceFlow(cda, kSupplyPa, kSupplyK, p);
    const double scale = referenceFlow(cda, kSupplyPa, kSupplyK, 0.0);
    EXPECT_NEAR(dmass, expected, 1e-13 * scale) << "P = " << p;
    EXPECT_NEAR(flows.valve[0], expected, 1e-13 * scale) << "P = " << p;
    EXPECT_NEAR(denergy, model.cp * kSupplyK * expected, 1e-13 * model.cp * kSupplyK * scale) << "P = " << p;
    if (p >= kSupplyPa) {
      EXPECT_EQ(dmass, 0.0);  // a check valve: never out of the tank
    }
  }
}

// Filling from 1 kPa: while the flow is choked (P < r_c P_supply) it is constant, so
//   P(t) = P0 + (k - 1) c_p T_s mdot_c t / V = P0 + k R_s T_s mdot_c t / V,
// linear in t, which RK4 integrates exactly: 1e-12 relative (round-off over the steps). After
// that, the whole history against RK4 of the same ODE in the test at a 100 x finer step
// (dm/dt = mdot(P), dU/dt = c_p T_s mdot(P), P = (k - 1) U / V). Both are fourth order where
// the flow is smooth; the kink of the flow at r_l (its slope jumps) costs them the order over
// the step that crosses it, an error of order (slope jump) dt^2 / V: the tolerance 1e-6
// relative covers it with a margin of about 20 at the step used (measured 4.6e-8, printed below).
TEST(GasSupply, TankFillFollowsTheChokedClosedFormAndAnIndependentIntegration) {
  const GasModel model = tankWithSupply(1.0);
  const double p0 = 1e3, t0 = 300.0;
  State state = tankAt(model, p0, t0);
  const double cda = kCd * kArea;
  const double choked = referenceFlow(cda, kSupplyPa, kSupplyK, 0.0);
  const double rc = std::pow(2.0 / (kK + 1.0), kK / (kK - 1.0));
  const double cp = kK * kRs / (kK - 1.0);

  // Reference: RK4 on (m, U) with h = dt / 100.
  double m_ref = state.compartment_gas_mass[0], u_ref = state.compartment_internal_energy[0];
  const auto rates = [&](double m, double u, double& dm, double& du) {
    (void)m;
    const double p = (kK - 1.0) * u / kTankM3;
    dm = referenceFlow(cda, kSupplyPa, kSupplyK, p);
    du = cp * kSupplyK * dm;
  };
  const double dt = 1e-3;
  const int fine = 100;
  const double h = dt / fine;
  GasWorkspace workspace;
  double worst_choked = 0.0, worst = 0.0, worst_temperature = 0.0;
  int choked_steps = 0, implicit_substeps = 0;
  for (int step = 1; step <= 1500; ++step) {
    const GasStepReport report = advanceGas(model, state, dt, workspace);
    implicit_substeps += report.implicit_substeps;
    for (int s = 0; s < fine; ++s) {
      double k1m, k1u, k2m, k2u, k3m, k3u, k4m, k4u;
      rates(m_ref, u_ref, k1m, k1u);
      rates(m_ref + 0.5 * h * k1m, u_ref + 0.5 * h * k1u, k2m, k2u);
      rates(m_ref + 0.5 * h * k2m, u_ref + 0.5 * h * k2u, k3m, k3u);
      rates(m_ref + h * k3m, u_ref + h * k3u, k4m, k4u);
      m_ref += h / 6.0 * (k1m + 2.0 * k2m + 2.0 * k3m + k4m);
      u_ref += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    }
    const double p = state.compartment_pressure[0];
    const double p_ref = (kK - 1.0) * u_ref / kTankM3;
    const double t = step * dt;
    const double p_closed = p0 + kK * kRs * kSupplyK * choked * t / kTankM3;
    if (p_closed < rc * kSupplyPa) {
      worst_choked = std::max(worst_choked, std::abs(p / p_closed - 1.0));
      ++choked_steps;
    }
    worst = std::max(worst, std::abs(p / p_ref - 1.0));
    const double t_ref = u_ref / (m_ref * model.cv);
    worst_temperature = std::max(worst_temperature, std::abs(state.compartment_temperature[0] / t_ref - 1.0));
  }
  EXPECT_GT(choked_steps, 100);                    // the choked phase is resolved ...
  EXPECT_LT(worst_choked, 1e-12);
  EXPECT_GT(state.compartment_pressure[0], 0.99 * kSupplyPa);  // ... and the fill nearly ends
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_temperature, 1e-6);
  // The rates were smooth enough for RK4 throughout (no backward-Euler sub-step, whose first
  // order would need a looser tolerance).
  EXPECT_EQ(implicit_substeps, 0);
  // Adiabatic filling heats the gas: T -> k T_s as the initial gas becomes negligible.
  EXPECT_GT(state.compartment_temperature[0], 1.2 * kSupplyK);
  std::printf("[ figures  ] tank fill: choked phase %d steps, max |P / closed form - 1| = %.2e; "
              "whole fill max |P / RK4 - 1| = %.2e, |T / RK4 - 1| = %.2e; P_end = %.2f Pa, T_end = %.2f K\n",
              choked_steps, worst_choked, worst, worst_temperature, state.compartment_pressure[0],
              state.compartment_temperature[0]);
}
