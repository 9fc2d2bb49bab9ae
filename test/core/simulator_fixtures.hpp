#pragma once
/// @file simulator_fixtures.hpp
/// The pre-stretched sheet under a point load shared by the Simulator and backward-Euler tests:
/// the sheet, the load term and the Newton solution of its discrete energy (a header: the CMake
/// glob builds only test_*.cpp as tests).

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/model.hpp"

#include "membrane_fixtures.hpp"

namespace inflatable_deployment {
namespace core {
namespace test_fixtures {

/// Pre-stretched square sheet 0.1 m of n x n cells, boundary fixed at `stretch`, the interior
/// bumped out of plane by bump_m sin(pi x / L) sin(pi y / L) [m] (flat by default).
inline Assembly prestretchedSheet(const Scenario& s, int n, double stretch, double bump_m = 0.0) {
  Assembly a = sheetAssembly(n, n, 0.1, 0.1, s);
  a.folded = a.unstressed * stretch;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const int k = j * (n + 1) + i;
      if (i == 0 || j == 0 || i == n || j == n) {
        a.fixed_nodes.push_back(k);
      } else {
        a.folded(2, k) = bump_m * std::sin(kPi * i / n) * std::sin(kPi * j / n);
      }
    }
  return a;
}

/// Damping of the sheet of prestretchedSheet(s, n, stretch): the fundamental out-of-plane mode,
/// f = c_t sqrt(2) / (2 L) with c_t the pre-stress's membrane wave speed, critically damped by mass
/// damping, and a little stiffness damping (2e-8 s).
inline void dampFundamentalMode(Scenario& s, double stretch) {
  const double tension = kE * 0.5 * (stretch * stretch - 1) / (1 - kNu) * kT;
  const double c_t = std::sqrt(tension / (kRho * kT));
  s.damping.reference_frequency_hz = c_t * std::sqrt(2.0) / (2 * 0.1);
  s.damping.mass_proportional_ratio = 1.0;
  s.damping.stiffness_proportional_ratio = 2e-8;
}

/// A rigid column (radius 5 mm, height 30 mm) of mass_kg [kg] carried by `nodes`.
inline RigidBodyAttachment columnBody(const std::string& name, const IndexList& nodes, double mass_kg) {
  RigidBodyAttachment body;
  body.name = name;
  body.nodes = nodes;
  body.mass_kg = mass_kg;
  body.radius_m = 0.005;
  body.height_m = 0.03;
  return body;
}

/// A point load (External) on one node, from `from_s` on.
class PointLoad : public ForceTerm {
 public:
  PointLoad(int node, Vec3 load, double from_s = 0.0) : node_(node), load_(load), from_s_(from_s) {}
  const char* name() const override { return "point_load"; }
  ForceKind kind() const override { return ForceKind::External; }
  double compute(StepContext& ctx, Forces& force) override {
    if (ctx.time_s >= from_s_) force.col(node_) += load_;
    return 0.0;
  }

 private:
  int node_;
  Vec3 load_;
  double from_s_;
};

/// The static configuration under `load` [N] along z at node `centre`: Newton on the membrane's
/// discrete energy with a dense central-difference Jacobian, from the folded configuration with
/// the centre 1 mm off the flat state. `residual` (optional): the final force residual norm [N].
inline Positions newtonSolution(const Model& model, int centre, double load, double* residual = nullptr) {
  MembraneTerm term(model);
  std::vector<int> free;
  for (int i = 0; i < model.numNodes(); ++i)
    if (!model.node_fixed[i]) free.push_back(i);
  const int m = 3 * static_cast<int>(free.size());
  Positions x = model.assembly.folded;
  auto forces = [&](const Positions& y) {
    Forces f = Forces::Zero(3, model.numNodes());
    term.computeForces(model, y, f);
    f(2, centre) += load;
    Eigen::VectorXd r(m);
    for (size_t k = 0; k < free.size(); ++k) r.segment<3>(3 * k) = f.col(free[k]);
    return r;
  };
  x(2, centre) = 1e-3;
  double norm = 0.0;
  for (int it = 0; it < 30; ++it) {
    const Eigen::VectorXd r = forces(x);
    norm = r.norm();
    if (norm < 1e-10 * load) break;
    Eigen::MatrixXd J(m, m);
    const double h = 1e-8;
    for (int c = 0; c < m; ++c) {
      Positions xp = x, xm = x;
      xp(c % 3, free[c / 3]) += h;
      xm(c % 3, free[c / 3]) -= h;
      J.col(c) = (forces(xp) - forces(xm)) / (2 * h);
    }
    const Eigen::VectorXd dx = J.fullPivLu().solve(-r);
    for (int c = 0; c < m; ++c) x(c % 3, free[c / 3]) += dx(c);
  }
  if (residual != nullptr) *residual = norm;
  return x;
}

}  // namespace test_fixtures
}  // namespace core
}  // namespace inflatable_deployment
