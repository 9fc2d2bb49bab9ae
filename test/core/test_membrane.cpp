// Membrane mechanics (METHOD.md 2): patch tests against analytic plane stress, edge springs ==
// Saint-Venant-Kirchhoff energy, forces == -grad(energy) by finite differences, rigid motions,
// wrinkling, lumped mass, thread determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <random>

#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/parallel.hpp"
#include "inflatable_deployment/core/model.hpp"

#include "membrane_fixtures.hpp"

using namespace inflatable_deployment::core;

namespace {

using namespace test_fixtures;

Assembly triangleAssembly(const Scenario& s) {
  Positions x(3, 3);
  x.col(0) = Vec3(0.0, 0.0, 0.0);
  x.col(1) = Vec3(0.03, 0.004, 0.0);
  x.col(2) = Vec3(0.011, 0.025, 0.0);
  Triangles t(3, 1);
  t << 0, 1, 2;
  return meshAssembly(x, t, s);
}

/// Independent SVK energy of one triangle from its deformation gradient (plane stress).
double svkEnergy(const Vec3& X0, const Vec3& X1, const Vec3& X2, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  const Vec3 ex = (X1 - X0).normalized();
  const Vec3 ez = (X1 - X0).cross(X2 - X0).normalized();
  const Vec3 ey = ez.cross(ex);
  Eigen::Matrix2d Dm;
  Dm << (X1 - X0).dot(ex), (X2 - X0).dot(ex), (X1 - X0).dot(ey), (X2 - X0).dot(ey);
  Eigen::Matrix<double, 3, 2> Ds;
  Ds.col(0) = x1 - x0;
  Ds.col(1) = x2 - x0;
  const Eigen::Matrix<double, 3, 2> F = Ds * Dm.inverse();
  const Eigen::Matrix2d G = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  const double lambda = kE * kNu / (1 - kNu * kNu), mu = kE / (2 * (1 + kNu));
  const double area = 0.5 * std::abs(Dm.determinant());
  return area * kT * (0.5 * lambda * G.trace() * G.trace() + mu * (G * G).trace());
}

double energyAt(MembraneTerm& term, const Model& model, const Positions& x) {
  Forces f = Forces::Zero(3, model.numNodes());
  return term.computeForces(model, x, f);
}

/// max |f + grad E| / max |f| by central differences.
double gradientError(MembraneTerm& term, const Model& model, const Positions& x) {
  Forces f = Forces::Zero(3, model.numNodes());
  term.computeForces(model, x, f);
  double scale = f.cwiseAbs().maxCoeff(), err = 0.0;
  const double h = 1e-7 * (model.assembly.unstressed.rowwise().maxCoeff() - model.assembly.unstressed.rowwise().minCoeff()).norm();
  for (int i = 0; i < model.numNodes(); ++i)
    for (int j = 0; j < 3; ++j) {
      Positions xp = x, xm = x;
      xp(j, i) += h;
      xm(j, i) -= h;
      const double g = (energyAt(term, model, xp) - energyAt(term, model, xm)) / (2 * h);
      err = std::max(err, std::abs(f(j, i) + g));
    }
  return err / scale;
}

Mat3 someRotation() { return Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix(); }

}  // namespace

TEST(Membrane, LumpedMassIsExact) {
  const Scenario s = filmScenario();
  const Model model = buildModel(s, sheetAssembly(5, 4, 0.1, 0.07, s));
  EXPECT_NEAR(model.node_mass.sum(), kRho * kT * 0.1 * 0.07, 1e-15);
  const Model tri = buildModel(s, triangleAssembly(s));
  EXPECT_NEAR(tri.node_mass.sum(), kRho * kT * tri.membrane.triangle_rest_area(0), 1e-18);
}

TEST(Membrane, PatchTestUniformStretchTriangleAndSheet) {
  Scenario s = filmScenario();
  const double lx = 1.02, ly = 1.005;  // stretches
  const double exx = 0.5 * (lx * lx - 1), eyy = 0.5 * (ly * ly - 1);
  const double sxx = kE / (1 - kNu * kNu) * (exx + kNu * eyy), syy = kE / (1 - kNu * kNu) * (eyy + kNu * exx);
  for (int mesh = 0; mesh < 2; ++mesh) {
    const Assembly a = mesh == 0 ? triangleAssembly(s) : sheetAssembly(6, 5, 0.1, 0.08, s);
    const Model model = buildModel(s, a);
    MembraneTerm term(model);
    Positions x = a.unstressed;
    x.row(0) *= lx;
    x.row(1) *= ly;
    // also rotate the whole stretched sheet: stresses are in the rest frame, unchanged
    const Positions xr = someRotation() * x;
    Forces f = Forces::Zero(3, model.numNodes());
    const double energy = term.computeForces(model, xr, f);
    for (int t = 0; t < model.numTriangles(); ++t) {
      // rest frame of triangle t is rotated by angle theta from the global x axis
      const Vec3 e = (a.unstressed.col(a.triangles(1, t)) - a.unstressed.col(a.triangles(0, t))).normalized();
      const double c = e.x(), sn = e.y();
      const double Sxx = c * c * sxx + sn * sn * syy, Syy = sn * sn * sxx + c * c * syy, Sxy = c * sn * (syy - sxx);
      EXPECT_NEAR(term.triangleStress()(0, t), Sxx, 1e-6 * sxx);
      EXPECT_NEAR(term.triangleStress()(1, t), Syy, 1e-6 * sxx);
      EXPECT_NEAR(term.triangleStress()(2, t), Sxy, 1e-6 * sxx);
      EXPECT_EQ(term.triangleState()[t], TriangleState::Taut);
    }
    const double area = model.membrane.triangle_rest_area.sum();
    EXPECT_NEAR(energy, 0.5 * area * kT * (sxx * exx + syy * eyy), 1e-9 * energy);
    if (mesh == 1) {
      // interior nodes are in equilibrium under uniform stress
      const Vec3 interior = f.col(2 * 7 + 3);
      EXPECT_LT(interior.norm(), 1e-9 * f.colwise().norm().maxCoeff());
    }
  }
}

TEST(Membrane, EdgeSpringEnergyEqualsSvkAndForcesAreMinusGradient) {
  Scenario s = filmScenario();
  s.membrane.wrinkling = false;
  const Assembly a = triangleAssembly(s);
  const Model model = buildModel(s, a);
  MembraneTerm term(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.004, 0.004);
  for (int trial = 0; trial < 5; ++trial) {
    Positions x = someRotation() * a.unstressed;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) x(j, i) += u(rng);
    const double e = energyAt(term, model, x);
    const double ref = svkEnergy(a.unstressed.col(0), a.unstressed.col(1), a.unstressed.col(2), x.col(0), x.col(1), x.col(2));
    EXPECT_NEAR(e, ref, 1e-10 * ref);
    EXPECT_LT(gradientError(term, model, x), 1e-6);
  }
}

TEST(Membrane, ForcesAreMinusGradientOnWrinkledSheet) {
  Scenario s = filmScenario();  // wrinkling on (default)
  const Assembly a = sheetAssembly(4, 3, 0.1, 0.08, s);
  const Model model = buildModel(s, a);
  MembraneTerm term(model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.002, 0.002);
  Positions x = a.unstressed;
  x.row(0) *= 1.01;
  x.row(1) *= 0.995;
  for (int i = 0; i < x.cols(); ++i)
    for (int j = 0; j < 3; ++j) x(j, i) += u(rng);
  Forces f = Forces::Zero(3, model.numNodes());
  term.computeForces(model, x, f);
  int taut = 0, wrinkled = 0, slack = 0;
  for (TriangleState st : term.triangleState()) (st == TriangleState::Taut ? taut : st == TriangleState::Wrinkled ? wrinkled : slack)++;
  std::printf("sheet states: taut %d wrinkled %d slack %d\n", taut, wrinkled, slack);
  EXPECT_GT(wrinkled, 0);
  EXPECT_LT(gradientError(term, model, x), 1e-6);
}

TEST(Membrane, RigidMotionsGiveZeroForceAndInternalForcesBalance) {
  Scenario s = filmScenario();
  const Assembly a = sheetAssembly(5, 5, 0.1, 0.1, s);
  const Model model = buildModel(s, a);
  MembraneTerm term(model);
  // rigid rotation + translation of the rest configuration
  Positions x = someRotation() * a.unstressed;
  x.colwise() += Vec3(0.3, -1.0, 2.0);
  Forces f = Forces::Zero(3, model.numNodes());
  const double e = term.computeForces(model, x, f);
  // reference force scale: 1e-3 strain
  const double f_scale = kE * kT * 0.1 / 5 * 1e-3;
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-9 * f_scale);
  EXPECT_LT(e, 1e-20);
  // a random deformation: zero net force and torque
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.003, 0.003);
  for (int i = 0; i < x.cols(); ++i)
    for (int j = 0; j < 3; ++j) x(j, i) += u(rng);
  f.setZero();
  term.computeForces(model, x, f);
  const double fmax = f.cwiseAbs().maxCoeff();
  Vec3 torque = Vec3::Zero();
  for (int i = 0; i < x.cols(); ++i) torque += x.col(i).cross(f.col(i));
  EXPECT_LT(f.rowwise().sum().norm(), 1e-11 * fmax * x.cols());
  EXPECT_LT(torque.norm(), 1e-11 * fmax * x.cols() * x.norm());
}

TEST(Membrane, WrinkledAndSlackTrianglesCarryNoCompression) {
  Scenario s = filmScenario();
  const Assembly a = triangleAssembly(s);
  // wrinkled: stretch x by 1 %, compress y by 1 %; residual 0 -> exactly uniaxial, default ->
  // minor principal stress at most r of the SVK one
  for (double residual : {0.0, 1e-3}) {
    s.membrane.slack_residual_factor = residual;
    const Model model = buildModel(s, a);
    MembraneTerm term(model);
    Positions x = a.unstressed;
    x.row(0) *= 1.01;
    x.row(1) *= 0.99;
    energyAt(term, model, x);
    ASSERT_EQ(term.triangleState()[0], TriangleState::Wrinkled);
    const Eigen::Vector3d S = term.triangleStress().col(0);
    const double mean = 0.5 * (S(0) + S(1)), r = std::sqrt(0.25 * (S(0) - S(1)) * (S(0) - S(1)) + S(2) * S(2));
    const double e1 = 0.5 * (1.01 * 1.01 - 1), e2 = 0.5 * (0.99 * 0.99 - 1);
    const double s2_svk = kE / (1 - kNu * kNu) * (e2 + kNu * e1);
    EXPECT_GT(mean + r, 0.0);
    EXPECT_GE(mean - r, residual * s2_svk - 1e-9 * (mean + r));  // no compression beyond the residual
    EXPECT_NEAR(mean + r, kE * e1, 1e-6 * kE * 0.01 + residual * kE * 0.02);
    if (residual == 0.0) {
      EXPECT_NEAR(mean - r, 0.0, 1e-9 * (mean + r));
    }
  }
  // slack: compressed both ways; residual 0 -> exactly no stress, default -> 1e-3 of SVK
  for (double residual : {0.0, 1e-3}) {
    s.membrane.slack_residual_factor = residual;
    const Model model = buildModel(s, a);
    MembraneTerm term(model);
    Positions x = a.unstressed * 0.98;
    Forces f = Forces::Zero(3, 3);
    term.computeForces(model, x, f);
    ASSERT_EQ(term.triangleState()[0], TriangleState::Slack);
    const double e_green = 0.5 * (0.98 * 0.98 - 1);
    const double s_svk = kE / (1 - kNu) * e_green;
    EXPECT_LE(term.triangleStress().col(0).cwiseAbs().maxCoeff(), residual * std::abs(s_svk) * (1 + 1e-9) + 1e-300);
    if (residual == 0.0) {
      EXPECT_EQ(f.cwiseAbs().maxCoeff(), 0.0);
    }
  }
  // wrinkling off: the same compression is carried (SVK)
  s.membrane.wrinkling = false;
  const Model model = buildModel(s, a);
  MembraneTerm term(model);
  energyAt(term, model, a.unstressed * 0.98);
  EXPECT_LT(term.triangleStress()(0, 0), -1e6);
}

TEST(Membrane, BitIdenticalForOneAndTwoThreads) {
  Scenario s = filmScenario();
  const Assembly a = sheetAssembly(40, 30, 0.4, 0.3, s);
  const Model model = buildModel(s, a);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.002, 0.002);
  Positions x = a.unstressed;
  for (int i = 0; i < x.cols(); ++i)
    for (int j = 0; j < 3; ++j) x(j, i) += u(rng);
  Forces f1 = Forces::Zero(3, model.numNodes()), f2 = f1;
  MembraneTerm t1(model), t2(model);
  // The thread count is a process-wide setting: restored whatever happens below.
  struct RestoreThreads {
    int saved = omp_get_max_threads();
    ~RestoreThreads() { omp_set_num_threads(saved); }
  } restore;
  omp_set_num_threads(1);
  const double e1 = t1.computeForces(model, x, f1);
  omp_set_num_threads(2);
  // 2,400 triangles and 1,271 nodes, above the loops' 256: two threads do fork a team here, so
  // the comparison is between a one-thread and a two-thread computation.
  ASSERT_GT(model.numTriangles(), 256);
  ASSERT_TRUE(forkThreads(model.numTriangles() > 256));
  const double e2 = t2.computeForces(model, x, f2);
  EXPECT_EQ(e1, e2);
  EXPECT_TRUE((f1.array() == f2.array()).all());
}
