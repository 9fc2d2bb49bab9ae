#pragma once
/// @file test_a_membrane_energy.hpp
/// The membrane's strain energy recomputed for the tests from the node positions (test code
/// only), by another route than MembraneTerm: the constant-strain triangle's deformation
/// gradient in an orthonormal frame of its unstressed plane, the Green strain E = (F^T F - I) / 2,
/// the plane-stress Saint-Venant-Kirchhoff energy 1/2 A0 t E : C : E (METHOD.md 2, Eq 8), and the
/// tension-field relaxation from the principal values: taut if both principal stresses are
/// positive; slack (the residual factor r times the SVK energy) if the major principal strain is
/// not; wrinkled otherwise, uniaxial 1/2 A0 t E e1^2 plus r times the rest.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace membrane_energy {

using inflatable_deployment::core::Assembly;
using inflatable_deployment::core::MembraneMaterial;
using inflatable_deployment::core::Positions;
using inflatable_deployment::core::Vec3;

/// The parts of a set of triangles' energy [J] and how many triangles are in each state.
struct EnergyParts {
  double total = 0.0;
  double svk = 0.0;            ///< the unrelaxed SVK energy of the same triangles
  double tension = 0.0;        ///< of `total`, the part carried in tension (taut, and wrinkled's uniaxial part)
  int taut = 0, wrinkled = 0, slack = 0;
  double max_major_strain = -1.0;  ///< largest major principal Green strain
};

/// Energy of triangle t of `a` at positions x, material m, residual factor r; adds into `parts`.
inline void addTriangleEnergy(const Assembly& a, int t, const Positions& x, const MembraneMaterial& m, double r, bool wrinkling,
                              EnergyParts& parts) {
  const Vec3 X0 = a.unstressed.col(a.triangles(0, t)), X1 = a.unstressed.col(a.triangles(1, t)), X2 = a.unstressed.col(a.triangles(2, t));
  const Vec3 ex = (X1 - X0).normalized();
  const Vec3 ey = ((X2 - X0) - (X2 - X0).dot(ex) * ex).normalized();
  Eigen::Matrix2d reference;  // columns: the unstressed edges in (ex, ey)
  reference << (X1 - X0).dot(ex), (X2 - X0).dot(ex), (X1 - X0).dot(ey), (X2 - X0).dot(ey);
  Eigen::Matrix<double, 3, 2> current;
  current.col(0) = x.col(a.triangles(1, t)) - x.col(a.triangles(0, t));
  current.col(1) = x.col(a.triangles(2, t)) - x.col(a.triangles(0, t));
  const Eigen::Matrix<double, 3, 2> F = current * reference.inverse();
  const Eigen::Matrix2d green = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  const double area = 0.5 * std::abs(reference.determinant());
  const double volume = area * m.thickness_m;
  const double E = m.youngs_modulus_pa, nu = m.poisson_ratio;
  // Plane stress, tensor form: S = E / (1 - nu^2) ((1 - nu) G + nu tr(G) I).
  const Eigen::Matrix2d stress = E / (1.0 - nu * nu) * ((1.0 - nu) * green + nu * green.trace() * Eigen::Matrix2d::Identity());
  const double svk = 0.5 * volume * (green.array() * stress.array()).sum();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> principal_stress(stress);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> principal_strain(green);
  const double e1 = principal_strain.eigenvalues()(1);
  parts.svk += svk;
  parts.max_major_strain = std::max(parts.max_major_strain, e1);
  if (!wrinkling || principal_stress.eigenvalues()(0) > 0.0) {
    parts.total += svk;
    parts.tension += svk;
    ++parts.taut;
  } else if (e1 <= 0.0) {
    parts.total += r * svk;
    ++parts.slack;
  } else {
    const double uniaxial = 0.5 * volume * E * e1 * e1;
    parts.total += uniaxial + r * (svk - uniaxial);
    parts.tension += uniaxial;
    ++parts.wrinkled;
  }
}

}  // namespace membrane_energy
