// What the pressure term gives a backward-Euler step (pressure.hpp, implicit.hpp), checked by
// central differences on two capped compartments sharing a cap: implicitForce() is the
// step's frozen gauge pressures times the volume gradient at any x; its Jacobian is symmetric
// (a gradient at frozen pressures), couples only nodes that share a triangle or a cap ring
// (implicitCouplings() must name the latter, which no triangle joins), and the coloured
// Jacobian the ImplicitSystem assembles from it equals the dense central-difference one.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/forces/pressure.hpp"
#include "inflatable_deployment/core/implicit.hpp"
#include "inflatable_deployment/core/model.hpp"

using namespace inflatable_deployment::core;

namespace {

constexpr int kRingNodes = 8;
constexpr int kRings = 5;
constexpr int kMiddle = 2;       // the shared cap's ring
constexpr double kAmbient = 1e3;  // [Pa]

int node(int ring, int j) { return ring * kRingNodes + (j % kRingNodes); }

// A cylinder r = 0.05 m, l = 0.2 m along z, wobbled off its symmetry (a smooth, generic point),
// split at ring kMiddle into compartments a (below) and b (above); all triangles outward.
struct TwoCompartments {
  Positions x;
  GasModel gas;
  Triangles triangles;  // every membrane triangle (both compartments)
};

TwoCompartments makeModel() {
  TwoCompartments m;
  m.x.resize(3, kRingNodes * kRings);
  for (int i = 0; i < kRings; ++i) {
    for (int j = 0; j < kRingNodes; ++j) {
      const double phi = 2.0 * kPi * j / kRingNodes;
      const int k = node(i, j);
      m.x.col(k) = Vec3(0.05 * std::cos(phi), 0.05 * std::sin(phi), 0.05 * i);
      m.x.col(k) += 0.004 * Vec3(std::sin(1.3 * k + 0.2), std::cos(0.7 * k + 1.1), std::sin(2.1 * k + 0.5));
    }
  }
  GasCompartment a, b;
  a.name = "a";
  b.name = "b";
  std::vector<Eigen::Vector3i> ta, tb;
  for (int i = 0; i + 1 < kRings; ++i) {
    for (int j = 0; j < kRingNodes; ++j) {
      auto& list = i < kMiddle ? ta : tb;
      list.emplace_back(node(i, j), node(i, j + 1), node(i + 1, j + 1));
      list.emplace_back(node(i, j), node(i + 1, j + 1), node(i + 1, j));
    }
  }
  auto toMatrix = [](const std::vector<Eigen::Vector3i>& list) {
    Triangles t(3, static_cast<int>(list.size()));
    for (size_t k = 0; k < list.size(); ++k) t.col(static_cast<int>(k)) = list[k];
    return t;
  };
  a.triangles = toMatrix(ta);
  b.triangles = toMatrix(tb);
  m.triangles.resize(3, a.triangles.cols() + b.triangles.cols());
  m.triangles << a.triangles, b.triangles;
  SignedCap bottom, middle, top;
  for (int j = 0; j < kRingNodes; ++j) {
    bottom.ring.push_back(node(0, j));
    middle.ring.push_back(node(kMiddle, j));
    top.ring.push_back(node(kRings - 1, j));
  }
  bottom.sign = -1;  // ring CCW seen from +z: its fan normal +z points into a
  middle.sign = +1;  // out of a ...
  top.sign = +1;
  a.caps = {bottom, middle};
  SignedCap middle_b = middle;
  middle_b.sign = -1;  // ... and into b
  b.caps = {middle_b, top};
  a.minimum_volume_m3 = b.minimum_volume_m3 = 1e-12;
  m.gas.cv = m.gas.gas.cv();
  m.gas.cp = m.gas.gas.cp();
  m.gas.ambient_pressure_pa = kAmbient;
  m.gas.initial_pressure_pa = 3e4;
  m.gas.initial_temperature_k = 300.0;
  m.gas.compartments = {a, b};
  return m;
}

// Central difference of the volume of compartment j along coordinate (d, i). V is linear in each
// node of a triangle and, along one coordinate, at most quadratic in a cap (a triple product with
// a repeated vector vanishes), so the central difference is exact but for round-off.
double volumeDerivative(const GasCompartment& c, const Positions& x, int d, int i, double h) {
  Positions xp = x, xm = x;
  xp(d, i) += h;
  xm(d, i) -= h;
  return (compartmentVolume(c, xp) - compartmentVolume(c, xm)) / (2.0 * h);
}

// The prepared term: gas state with a at 3e4 Pa, b at 1.2e4 Pa, volumes shrinking (so that the
// gas step raises the state's pressures past the step's load pressures), then prepare().
struct Prepared {
  TwoCompartments m;
  Model model;
  State state;
  std::unique_ptr<PressureTerm> term;
  std::vector<double> gauge;  // the load gauges P(t) - P_amb [Pa]
};

void prepare(Prepared& p) {
  p.m = makeModel();
  p.term = std::make_unique<PressureTerm>(p.m.gas);
  const GasModel& gas = p.term->gasModel();
  p.state.node_position = p.m.x;
  p.state.node_position_prev = p.m.x;
  initializeGasState(gas, p.m.x, p.state);
  p.state.compartment_internal_energy[1] *= 0.4;  // b at 1.2e4 Pa
  updateGasDerived(gas, p.state);
  p.gauge = {p.state.compartment_pressure[0] - kAmbient, p.state.compartment_pressure[1] - kAmbient};
  for (int j = 0; j < 2; ++j) p.state.compartment_volume_rate[j] = -0.2 * p.state.compartment_volume[j] / 1e-3;
  StepContext ctx{p.model, p.state, 0.0, 1e-4};
  p.term->prepare(ctx);
}

// Dense -df/dx of the term's implicitForce() at x by central differences (3n x 3n). The force is
// quadratic in x (gradient of a cubic), so central differences are exact but for round-off.
Eigen::MatrixXd denseJacobian(PressureTerm& term, const Model& model, State& state, const Positions& x, double h) {
  const int n = static_cast<int>(x.cols());
  StepContext ctx{model, state, 0.0, 1e-4};
  const Velocities v = Velocities::Zero(3, n);
  Eigen::MatrixXd jacobian(3 * n, 3 * n);
  double energy = 0.0;
  for (int c = 0; c < 3 * n; ++c) {
    Positions xp = x, xm = x;
    xp(c % 3, c / 3) += h;
    xm(c % 3, c / 3) -= h;
    Forces fp = Forces::Zero(3, n), fm = Forces::Zero(3, n);
    term.implicitForce(ctx, xp, v, fp, energy);
    term.implicitForce(ctx, xm, v, fm, energy);
    jacobian.col(c) = Eigen::Map<const Eigen::VectorXd>(fp.data(), 3 * n) - Eigen::Map<const Eigen::VectorXd>(fm.data(), 3 * n);
    jacobian.col(c) /= 2.0 * h;
  }
  return jacobian;
}

std::vector<std::pair<int, int>> triangleEdges(const Triangles& t) {
  std::vector<std::pair<int, int>> pairs;
  for (int k = 0; k < t.cols(); ++k) {
    for (int e = 0; e < 3; ++e) pairs.emplace_back(t(e, k), t((e + 1) % 3, k));
  }
  return pairs;
}

std::set<std::pair<int, int>> symmetricSet(const std::vector<std::pair<int, int>>& pairs) {
  std::set<std::pair<int, int>> out;
  for (const auto& p : pairs) {
    out.insert(p);
    out.insert({p.second, p.first});
  }
  return out;
}

}  // namespace

// implicitForce() at x(t) is compute()'s force, and at any other x the gauges frozen at
// prepare() (not the state's pressures, which the gas step has moved on) times dV_j/dx by
// central differences of the volumes (exact but for round-off: V ~ 8e-4 m^3 to 1e-16 relative,
// over 2 h = 2e-5 m, times 3e4 Pa, about 1e-10 N; tolerance 1e-9 of the largest force, 5e-8 N).
TEST(PressureImplicit, ForceIsTheFrozenGaugeTimesTheVolumeGradient) {
  Prepared p;
  prepare(p);
  ASSERT_GT(p.state.compartment_pressure[0], 1.02 * (p.gauge[0] + kAmbient));  // the gas moved on (2 % compression)
  const int n = static_cast<int>(p.m.x.cols());
  StepContext ctx{p.model, p.state, 0.0, 1e-4};
  Forces computed = Forces::Zero(3, n), implicit = Forces::Zero(3, n);
  p.term->compute(ctx, computed);
  double energy = 1.0;
  ASSERT_TRUE(p.term->implicitForce(ctx, p.m.x, Velocities::Zero(3, n), implicit, energy));
  EXPECT_EQ(energy, 0.0);  // External: no potential
  EXPECT_LE((implicit - computed).cwiseAbs().maxCoeff(), 1e-14 * computed.cwiseAbs().maxCoeff());
  // At a moved configuration (the Newton iterate x + h v).
  Positions y = p.m.x;
  for (int i = 0; i < n; ++i) y.col(i) += 0.002 * Vec3(std::cos(0.9 * i), std::sin(1.7 * i + 0.3), std::cos(2.3 * i + 0.7));
  Forces f = Forces::Zero(3, n);
  p.term->implicitForce(ctx, y, Velocities::Zero(3, n), f, energy);
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      double expected = 0.0;
      for (int j = 0; j < 2; ++j) expected += p.gauge[j] * volumeDerivative(p.term->gasModel().compartments[j], y, d, i, 1e-5);
      worst = std::max(worst, std::abs(f(d, i) - expected));
    }
  }
  EXPECT_LT(worst, 1e-9 * f.cwiseAbs().maxCoeff());
  std::printf("[ figures  ] implicit pressure force vs frozen gauge x central dV/dx: max diff %.2e N of %.2e N\n", worst,
              f.cwiseAbs().maxCoeff());
}

// The Jacobian by dense central differences: symmetric (f = grad(sum gauge_j V_j) at frozen
// gauges), and every block off the diagonal joins two corners of one triangle or two nodes of a
// cap ring named by implicitCouplings(); some cap-ring pairs share no triangle yet couple (the
// cap's centroid), so the couplings are needed. Round-off of the differences: |f| eps / h ~
// 1e-16 x 20 N / 1e-6 m = 2e-9 N/m against entries of 1e2-1e3 N/m: tolerance 1e-9 of the largest.
TEST(PressureImplicit, JacobianIsSymmetricAndCoupledThroughTrianglesAndCapRings) {
  Prepared p;
  prepare(p);
  const int n = static_cast<int>(p.m.x.cols());
  const Eigen::MatrixXd J = denseJacobian(*p.term, p.model, p.state, p.m.x, 1e-6);
  const double scale = J.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT((J - J.transpose()).cwiseAbs().maxCoeff(), 1e-9 * scale);

  std::vector<std::pair<int, int>> couplings;
  p.term->implicitCouplings(couplings);
  const std::set<std::pair<int, int>> by_triangle = symmetricSet(triangleEdges(p.m.triangles));
  const std::set<std::pair<int, int>> by_cap = symmetricSet(couplings);
  int uncovered = 0, cap_only = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double block = J.block<3, 3>(3 * i, 3 * j).cwiseAbs().maxCoeff();
      if (block <= 1e-9 * scale) continue;
      const bool triangle = by_triangle.count({i, j}) > 0, cap = by_cap.count({i, j}) > 0;
      if (!triangle && !cap) ++uncovered;
      if (cap && !triangle) ++cap_only;
    }
  }
  EXPECT_EQ(uncovered, 0);
  // Each of the three cap rings: all 8 x 7 ordered pairs couple, of which 16 are ring edges.
  EXPECT_EQ(cap_only, 3 * (kRingNodes * (kRingNodes - 1) - 2 * kRingNodes));
  std::printf("[ figures  ] pressure Jacobian: %d coupled ordered pairs joined only by a cap ring, 0 uncovered\n", cap_only);
}

// The ImplicitSystem's matrix A = M + h C - h J_v with the pressure term's implicitForce() and
// the couplings the Simulator gives it (triangle edges + implicitCouplings()), against
// M - h^2 J_dense (no damping, no velocity dependence): the coloured forward differences (a
// perturbation of 1e-7 x the edge length) differ from the central ones by e/2 times the force's
// second derivative (constant: the force is quadratic), about 1e-7 of the entries, and by the
// forward round-off |f| eps / e ~ 1e-9 of them: tolerance 1e-6 of h^2 max|J|. Without the cap
// couplings the colouring may differentiate two nodes of one ring together and the pattern
// lacks their blocks: the same comparison then fails, by the size of the cap-only entries.
TEST(PressureImplicit, ColouredJacobianOfTheStepEqualsTheDenseDifferences) {
  Prepared p;
  prepare(p);
  const int n = static_cast<int>(p.m.x.cols());
  const Eigen::MatrixXd J = denseJacobian(*p.term, p.model, p.state, p.m.x, 1e-6);
  const Eigen::VectorXd mass = Eigen::VectorXd::Constant(n, 1e-3);
  const Eigen::VectorXd damping = Eigen::VectorXd::Zero(n);
  const std::vector<char> fixed(static_cast<size_t>(n), 0);
  const double h = 1e-4, edge = 0.04;
  const Eigen::MatrixXd expected = Eigen::MatrixXd(Eigen::VectorXd::Constant(3 * n, 1e-3).asDiagonal()) - h * h * J;
  const double tolerance = 1e-6 * h * h * J.cwiseAbs().maxCoeff();

  StepContext ctx{p.model, p.state, 0.0, h};
  Forces f0 = Forces::Zero(3, n);
  double energy = 0.0;
  const Velocities v = Velocities::Zero(3, n);
  p.term->implicitForce(ctx, p.m.x, v, f0, energy);
  auto force = [&](const Positions& x, const Velocities& vel, Forces& out) { p.term->implicitForce(ctx, x, vel, out, energy); };

  auto assembled = [&](bool with_couplings, int* colours) {
    std::vector<std::pair<int, int>> differenced = triangleEdges(p.m.triangles);
    if (with_couplings) p.term->implicitCouplings(differenced);
    ImplicitSystem system(mass, damping, fixed, {}, differenced);
    system.formAndFactor(p.m.x, v, f0, h, 1e-7 * edge, force);
    *colours = system.numColours();
    return Eigen::MatrixXd(system.matrix());
  };
  int colours = 0, colours_without = 0;
  const double error = (assembled(true, &colours) - expected).cwiseAbs().maxCoeff();
  const double error_without = (assembled(false, &colours_without) - expected).cwiseAbs().maxCoeff();
  EXPECT_LT(error, tolerance);
  EXPECT_GT(error_without, 100.0 * tolerance);  // the check sees a missing coupling
  std::printf("[ figures  ] coloured pressure Jacobian vs dense: max diff %.2e (tolerance %.2e, %d colours); "
              "without cap couplings %.2e (%d colours)\n",
              error, tolerance, colours, error_without, colours_without);
}
