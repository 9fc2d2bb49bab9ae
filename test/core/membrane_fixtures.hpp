#pragma once
// Hand-made membrane meshes shared by the membrane, integrator and simulator tests (a header:
// the CMake glob builds only test_*.cpp as tests).
#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/scenario.hpp"

namespace inflatable_deployment {
namespace core {
namespace test_fixtures {

constexpr double kE = 3.5e9, kNu = 0.35, kT = 1.27e-4, kRho = 1450.0;  // Kapton [Pa, -, m, kg/m^3]

/// A scenario with one Kapton material named "film".
inline Scenario filmScenario() {
  Scenario s;
  s.name = "membrane_test";
  MembraneMaterial film;
  film.name = "film";
  film.youngs_modulus_pa = kE;
  film.poisson_ratio = kNu;
  film.thickness_m = kT;
  film.density_kg_m3 = kRho;
  s.materials["film"] = film;
  return s;
}

/// One member "sheet" of `triangles` over `nodes`, unstressed = folded, material "film".
inline Assembly meshAssembly(const Positions& nodes, const Triangles& triangles, const Scenario& s) {
  Assembly a;
  a.name = "hand_made";
  a.unstressed = nodes;
  a.folded = nodes;
  a.triangles = triangles;
  a.triangle_member = Eigen::VectorXi::Zero(triangles.cols());
  a.triangle_compartment = Eigen::VectorXi::Zero(triangles.cols());
  a.materials.push_back(s.materials.at("film"));
  MemberMesh member;
  member.name = "sheet";
  member.num_nodes = static_cast<int>(nodes.cols());
  member.num_triangles = static_cast<int>(triangles.cols());
  a.members.push_back(member);
  return a;
}

/// nx x ny cells of a Lx x Ly sheet in the xy plane, alternating diagonals, CCW seen from +z.
inline Assembly sheetAssembly(int nx, int ny, double lx, double ly, const Scenario& s) {
  Positions x(3, (nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) x.col(j * (nx + 1) + i) = Vec3(lx * i / nx, ly * j / ny, 0.0);
  Triangles t(3, 2 * nx * ny);
  int k = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      if ((i + j) % 2 == 0) {
        t.col(k++) << a, b, c;
        t.col(k++) << a, c, d;
      } else {
        t.col(k++) << a, b, d;
        t.col(k++) << b, c, d;
      }
    }
  return meshAssembly(x, t, s);
}

}  // namespace test_fixtures
}  // namespace core
}  // namespace inflatable_deployment
