// Pressure loads (METHOD.md section 4, Eq 10): zero resultant on closed surfaces, exact volume
// gradient, hoop line load and end thrust of a capped cylinder, pressure work = gas energy.
#include <gtest/gtest.h>

#include <cmath>

#include "inflatable_deployment/core/forces/pressure.hpp"
#include "inflatable_deployment/core/model.hpp"

using namespace inflatable_deployment::core;

namespace {

constexpr int kRingNodes = 24;
constexpr int kRings = 9;

// Closed cylinder of radius r, length l along z: side triangles + two virtual end caps.
struct Cylinder {
  Positions x;
  GasCompartment compartment;
};

Cylinder makeCylinder(double r, double l) {
  Cylinder c;
  c.x.resize(3, kRingNodes * kRings);
  for (int i = 0; i < kRings; ++i) {
    for (int j = 0; j < kRingNodes; ++j) {
      const double phi = 2.0 * kPi * j / kRingNodes;
      c.x.col(i * kRingNodes + j) = Vec3(r * std::cos(phi), r * std::sin(phi), l * i / (kRings - 1));
    }
  }
  auto node = [](int i, int j) { return i * kRingNodes + (j % kRingNodes); };
  c.compartment.triangles.resize(3, 2 * kRingNodes * (kRings - 1));
  int t = 0;
  for (int i = 0; i + 1 < kRings; ++i) {
    for (int j = 0; j < kRingNodes; ++j) {
      c.compartment.triangles.col(t++) = Eigen::Vector3i(node(i, j), node(i, j + 1), node(i + 1, j + 1));
      c.compartment.triangles.col(t++) = Eigen::Vector3i(node(i, j), node(i + 1, j + 1), node(i + 1, j));
    }
  }
  SignedCap bottom, top;
  for (int j = 0; j < kRingNodes; ++j) {
    bottom.ring.push_back(node(0, j));
    top.ring.push_back(node(kRings - 1, j));
  }
  bottom.sign = -1;  // ring CCW seen from +z: fan normal +z points into the compartment
  top.sign = +1;
  c.compartment.caps = {bottom, top};
  c.compartment.name = "cylinder";
  c.compartment.minimum_volume_m3 = 1e-12;
  return c;
}

GasModel modelOf(const GasCompartment& compartment, double ambient) {
  GasModel model;
  model.cv = model.gas.cv();
  model.cp = model.gas.cp();
  model.ambient_pressure_pa = ambient;
  model.compartments.push_back(compartment);
  return model;
}

// A deterministic, non-symmetric deformation.
Positions wobble(const Positions& x, double amplitude) {
  Positions y = x;
  for (int i = 0; i < x.cols(); ++i) {
    y(0, i) += amplitude * std::sin(1.3 * i + 0.2);
    y(1, i) += amplitude * std::cos(0.7 * i + 1.1);
    y(2, i) += amplitude * std::sin(2.1 * i + 0.5);
  }
  return y;
}

}  // namespace

TEST(Pressure, ResultantOnClosedSurfacesIsZero) {
  const Cylinder cylinder = makeCylinder(0.05, 0.3);
  const GasModel model = modelOf(cylinder.compartment, 0.0);
  const Positions x = wobble(cylinder.x, 0.004);
  Forces f = Forces::Zero(3, x.cols());
  addPressureForces(model, x, {2.5e4}, f);
  const Vec3 resultant = f.rowwise().sum();
  EXPECT_LT(resultant.norm(), 1e-12 * f.cwiseAbs().sum());
  // Net moment also vanishes (rotation invariance of the volume).
  Vec3 moment = Vec3::Zero();
  for (int i = 0; i < x.cols(); ++i) moment += Vec3(x.col(i)).cross(Vec3(f.col(i)));
  EXPECT_LT(moment.norm(), 1e-12 * f.cwiseAbs().sum());
}

TEST(Pressure, ForcesAreGaugeTimesTheVolumeGradient) {
  const Cylinder cylinder = makeCylinder(0.05, 0.3);
  const double p = 3e4, ambient = 1e3;
  const GasModel model = modelOf(cylinder.compartment, ambient);
  const Positions x = wobble(cylinder.x, 0.004);
  Forces f = Forces::Zero(3, x.cols());
  addPressureForces(model, x, {p - ambient}, f);
  double worst = 0.0;
  const double h = 1e-6;
  for (int i = 0; i < x.cols(); ++i) {
    for (int d = 0; d < 3; ++d) {
      Positions xp = x, xm = x;
      xp(d, i) += h;
      xm(d, i) -= h;
      const double gradient = (compartmentVolume(model.compartments[0], xp) - compartmentVolume(model.compartments[0], xm)) / (2 * h);
      worst = std::max(worst, std::abs(f(d, i) - (p - ambient) * gradient));
    }
  }
  EXPECT_LT(worst, 1e-7 * f.cwiseAbs().maxCoeff());
  std::printf("[ figures  ] pressure vs (P - P_amb) dV/dx: max abs diff %.3e N (max force %.3e N)\n", worst,
              f.cwiseAbs().maxCoeff());
}

TEST(Pressure, CylinderHoopLineLoadAndEndThrust) {
  const double r = 0.06, l = 0.4, p = 23.6e3;
  const Cylinder cylinder = makeCylinder(r, l);
  const GasModel model = modelOf(cylinder.compartment, 0.0);
  Forces f = Forces::Zero(3, cylinder.x.cols());
  addPressureForces(model, cylinder.x, {p}, f);
  const double dz = l / (kRings - 1);
  const double half_angle = kPi / kRingNodes;
  // Hoop: a side node's radial force balances two hoop tensions N at the polygon corner:
  // f_r = 2 N sin(pi / n) dz  ->  N = f_r / (2 sin(pi/n) dz), expected p r (hoop stress p r / t);
  // the inscribed polygon gives p r cos(pi/n).
  const int ring = kRings / 2;
  double worst = 0.0;
  for (int j = 0; j < kRingNodes; ++j) {
    const int i = ring * kRingNodes + j;
    const Vec3 radial = Vec3(cylinder.x(0, i), cylinder.x(1, i), 0.0).normalized();
    const double fr = f.col(i).dot(radial);
    EXPECT_LT((f.col(i) - fr * radial).norm(), 1e-9 * fr);
    const double hoop = fr / (2.0 * std::sin(half_angle) * dz);
    worst = std::max(worst, std::abs(hoop / (p * r) - 1.0));
    EXPECT_NEAR(hoop, p * r * std::cos(half_angle), 1e-9 * p * r);
  }
  EXPECT_LE(worst, 1.0 - std::cos(half_angle) + 1e-9);
  // End thrust: the top ring carries p x polygon area (-> p pi r^2 as n grows).
  double thrust = 0.0;
  for (int j = 0; j < kRingNodes; ++j) thrust += f(2, (kRings - 1) * kRingNodes + j);
  const double polygon = 0.5 * kRingNodes * r * r * std::sin(2.0 * kPi / kRingNodes);
  EXPECT_NEAR(thrust, p * polygon, 1e-9 * p * polygon);
  const double thrust_error = std::abs(thrust / (p * kPi * r * r) - 1.0);
  EXPECT_LE(thrust_error, 1.0 - polygon / (kPi * r * r) + 1e-9);
  std::printf("[ figures  ] cylinder n = %d: hoop line load / (p r) - 1 = %.4e, thrust / (p pi r^2) - 1 = %.4e\n",
              kRingNodes, -worst, thrust / (p * kPi * r * r) - 1.0);
}

TEST(Pressure, CapBetweenTwoCompartmentsCarriesTheNetPressure) {
  // Two stacked boxes-like cylinders sharing the middle ring cap: lower (a), upper (b).
  const double r = 0.05, l = 0.4, pa = 3e4, pb = 1e4, ambient = 2e3;
  Cylinder whole = makeCylinder(r, l);
  const int mid = kRings / 2;
  GasCompartment a, b;
  const int per_band = 2 * kRingNodes;
  a.triangles = whole.compartment.triangles.leftCols(per_band * mid);
  b.triangles = whole.compartment.triangles.rightCols(per_band * (kRings - 1 - mid));
  SignedCap middle;
  for (int j = 0; j < kRingNodes; ++j) middle.ring.push_back(mid * kRingNodes + j);
  a.caps = {whole.compartment.caps[0], middle};
  a.caps[1].sign = +1;   // normal +z out of the lower one
  b.caps = {middle, whole.compartment.caps[1]};
  b.caps[0].sign = -1;   // and into the upper one
  a.minimum_volume_m3 = b.minimum_volume_m3 = 1e-12;
  GasModel model = modelOf(a, ambient);
  model.compartments.push_back(b);
  EXPECT_NEAR(compartmentVolume(model.compartments[0], whole.x) + compartmentVolume(model.compartments[1], whole.x),
              compartmentVolume(whole.compartment, whole.x), 1e-15);
  Forces f = Forces::Zero(3, whole.x.cols());
  addPressureForces(model, whole.x, {pa - ambient, pb - ambient}, f);
  double axial = 0.0;
  for (int j = 0; j < kRingNodes; ++j) axial += f(2, mid * kRingNodes + j);
  const double polygon = 0.5 * kRingNodes * r * r * std::sin(2.0 * kPi / kRingNodes);
  EXPECT_NEAR(axial, (pa - pb) * polygon, 1e-9 * pa * polygon);
  EXPECT_LT(f.rowwise().sum().norm(), 1e-9);
}

TEST(Pressure, PressureWorkEqualsGasEnergyRemoved) {
  // PressureTerm on a closed cylinder expanding radially under an imposed smooth motion,
  // with the Simulator's work integral f(t) . (x(t+dt) - x(t-dt)) / 2.
  const double r = 0.05, l = 0.3, ambient = 1e4;
  const Cylinder cylinder = makeCylinder(r, l);
  GasModel gas = modelOf(cylinder.compartment, ambient);
  gas.initial_pressure_pa = 1e5;
  gas.initial_temperature_k = 300.0;
  Model model;
  PressureTerm term(gas);
  State state;
  state.node_position = cylinder.x;
  state.node_position_prev = cylinder.x;
  auto motion = [&](double t) {
    Positions x = cylinder.x;
    const double scale = 1.0 + 0.3 * (1.0 - std::cos(kPi * t / 0.01)) / 2.0;  // rest to rest
    x.row(0) *= scale;
    x.row(1) *= scale;
    return x;
  };
  const double dt = 1e-6;
  const int steps = 10000;
  double work = 0.0;
  double u0 = 0.0, v0 = 0.0;
  Forces f(3, cylinder.x.cols());
  for (int n = 0; n < steps; ++n) {
    const double t = n * dt;
    StepContext ctx{model, state, t, dt};
    term.prepare(ctx);
    if (n == 0) {
      u0 = state.compartment_internal_energy[0];
      v0 = state.compartment_volume[0];
    }
    f.setZero();
    term.compute(ctx, f);
    const Positions next = motion(t + dt);
    work += (f.cwiseProduct(next - state.node_position_prev)).sum() / 2.0;
    state.node_position_prev = state.node_position;
    state.node_position = next;
    state.time_s = t + dt;
    term.finish(ctx);
  }
  const double delta_u = state.compartment_internal_energy[0] - u0;
  const double delta_v = state.compartment_volume[0] - v0;
  // Gas does P dV; the structure receives (P - P_amb) dV.
  const double expected = -delta_u - ambient * delta_v;
  EXPECT_GT(delta_v, 0.5 * v0);
  EXPECT_NEAR(work, expected, 1e-6 * std::abs(expected));
  // Isentropic expansion check of the gas itself (T V^(k-1) constant).
  EXPECT_NEAR(state.compartment_temperature[0] * std::pow(state.compartment_volume[0], 0.4),
              300.0 * std::pow(v0, 0.4), 1e-9 * 300.0 * std::pow(v0, 0.4));
  std::printf("[ figures  ] pressure work %.6f J vs -dU - P_amb dV %.6f J (rel. %.2e)\n", work, expected,
              work / expected - 1.0);
}

// METHOD.md 4: every triangle of a compartment carries (P - P_amb) A n. The volume floor of 3 is
// the gas's (P = m R T / V stays finite when a compartment is folded flat), not the membrane's: a
// flat segment with gas in it is pushed open. (Until session 11 a clamped compartment carried no
// load; a flat middle segment of an antenna tube then stayed flat at 24 kPa, a conduit between
// its inflated neighbours, docs/VALIDATION.md 3.)
TEST(Pressure, CompartmentClampedAtItsMinimumVolumeKeepsItsLoad) {
  const Cylinder round = makeCylinder(0.05, 0.3);
  Cylinder flat = round;
  for (int i = 0; i < flat.x.cols(); ++i) flat.x(1, i) *= 1e-6;  // folded flat: V = 1e-6 V_round
  const double v_round = compartmentVolume(round.compartment, round.x);
  GasModel gas = modelOf(flat.compartment, 0.0);
  gas.initial_pressure_pa = 1e5;
  gas.compartments[0].minimum_volume_m3 = 1e-4 * v_round;
  ASSERT_LT(compartmentVolume(flat.compartment, flat.x), 1e-5 * v_round);
  PressureTerm term(gas);
  Model model;
  State state;
  state.node_position = flat.x;
  StepContext ctx{model, state, 0.0, 1e-6};
  term.prepare(ctx);
  EXPECT_EQ(state.compartment_volume[0], 1e-4 * v_round);  // the gas sees the floor
  const double gauge = state.compartment_pressure[0];
  ASSERT_GT(gauge, 0.0);
  Forces f = Forces::Zero(3, flat.x.cols());
  term.compute(ctx, f);
  // The load is P dV/dx of the flat surface itself, to round-off ...
  Forces gradient = Forces::Zero(3, flat.x.cols());
  addVolumeGradient(flat.compartment, flat.x, 1.0, gradient);
  EXPECT_LE((f - gauge * gradient).cwiseAbs().maxCoeff(), 1e-12 * gauge * gradient.cwiseAbs().maxCoeff());
  // ... and it opens the section: the two layers are pushed apart (y of each node away from the
  // mid-plane), the rate of volume change under the load f . dV/dx is positive.
  EXPECT_GT(gradient.cwiseAbs().maxCoeff(), 0.0);
  for (int i = 0; i < flat.x.cols(); ++i) {
    const double side = round.x(1, i);
    if (std::abs(side) > 1e-3) {
      EXPECT_GT(f(1, i) * side, 0.0) << "node " << i;
    }
  }
  EXPECT_GT((f.array() * gradient.array()).sum(), 0.0);
}
