#pragma once
/// @file test_contact_helpers.hpp
/// Small hand-built assemblies for the self-contact tests and benchmark (test code only).

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace contact_test {

using inflatable_deployment::core::Assembly;
using inflatable_deployment::core::MemberMesh;
using inflatable_deployment::core::Model;
using inflatable_deployment::core::Positions;
using inflatable_deployment::core::Triangles;
using inflatable_deployment::core::Vec3;

/// Appends nodes (3 x n, the same in unstressed and folded) and triangles (3 x t, local
/// indices) as one member; returns its index.
inline int addMember(Assembly& assembly, const std::string& name, const Positions& nodes, const Triangles& local) {
  MemberMesh member;
  member.name = name;
  member.first_node = assembly.numNodes();
  member.num_nodes = static_cast<int>(nodes.cols());
  member.first_triangle = assembly.numTriangles();
  member.num_triangles = static_cast<int>(local.cols());
  const int m = static_cast<int>(assembly.members.size());
  assembly.members.push_back(member);

  Positions x(3, assembly.numNodes() + nodes.cols());
  x << assembly.folded, nodes;
  assembly.folded = x;
  assembly.unstressed = x;
  Triangles t(3, assembly.numTriangles() + local.cols());
  t << assembly.triangles, (local.array() + member.first_node).matrix();
  assembly.triangles = t;
  Eigen::VectorXi tm(t.cols()), tc(t.cols());
  tm << assembly.triangle_member, Eigen::VectorXi::Constant(local.cols(), m);
  tc << assembly.triangle_compartment, Eigen::VectorXi::Zero(local.cols());
  assembly.triangle_member = tm;
  assembly.triangle_compartment = tc;
  return m;
}

inline Assembly emptyAssembly() {
  Assembly a;
  a.name = "contact_test";
  a.folded.resize(3, 0);
  a.unstressed.resize(3, 0);
  a.triangles.resize(3, 0);
  a.triangle_member.resize(0);
  a.triangle_compartment.resize(0);
  inflatable_deployment::core::MembraneMaterial material;
  material.name = "test";
  a.materials.push_back(material);
  return a;
}

/// A structured grid nu x nv of nodes placed by place(i, j), two triangles per cell
/// (alternating diagonals if `alternate`).
inline void gridMesh(int nu, int nv, const std::function<Vec3(int, int)>& place, Positions& nodes, Triangles& triangles,
                     bool alternate = false) {
  nodes.resize(3, nu * nv);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) nodes.col(j * nu + i) = place(i, j);
  triangles.resize(3, 2 * (nu - 1) * (nv - 1));
  int t = 0;
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const int a = j * nu + i, b = a + 1, c = a + nu, d = c + 1;
      if (alternate && ((i + j) % 2 == 1)) {
        triangles.col(t++) << a, b, c;
        triangles.col(t++) << b, d, c;
      } else {
        triangles.col(t++) << a, b, d;
        triangles.col(t++) << a, d, c;
      }
    }
}

/// Point at arc length s of a strip Z-folded into `layers` flat layers of length `layer_length`
/// (x from 0), stacked `gap` apart in z, joined by semicircular bends of diameter `gap`.
inline Vec3 zFoldPoint(double s, double y, double layer_length, double gap, int layers) {
  const double bend = 0.5 * inflatable_deployment::core::kPi * gap;
  const double period = layer_length + bend;
  int layer = std::min(static_cast<int>(std::floor(s / period)), layers - 1);
  double local = s - layer * period;
  const bool forward = (layer % 2) == 0;
  if (local <= layer_length || layer == layers - 1) {
    const double along = std::min(local, layer_length + bend);
    const double x = forward ? along : layer_length - along;
    return Vec3(x, y, layer * gap);
  }
  // In the bend after `layer`: centre at the layer's end, half a gap up.
  const double angle = (local - layer_length) / (0.5 * gap);  // 0 .. pi
  const double cx = forward ? layer_length : 0.0;
  const double dx = 0.5 * gap * std::sin(angle);
  return Vec3(forward ? cx + dx : cx - dx, y, layer * gap + 0.5 * gap * (1.0 - std::cos(angle)));
}

/// A strip of nu x nv nodes (spacing `spacing` along both) Z-folded into `layers` layers.
inline void zFoldedSheet(int nu, int nv, double spacing, double gap, int layers, Positions& nodes, Triangles& triangles) {
  const double length = (nu - 1) * spacing;
  const double bend = 0.5 * inflatable_deployment::core::kPi * gap;
  const double layer_length = (length - (layers - 1) * bend) / layers;
  gridMesh(
      nu, nv, [&](int i, int j) { return zFoldPoint(i * spacing, j * spacing, layer_length, gap, layers); }, nodes,
      triangles, true);
}

/// Model with the given assembly, default scenario, node masses `mass` [kg].
inline Model makeModel(const Assembly& assembly, double mass) {
  Model model;
  model.assembly = assembly;
  model.node_mass = Eigen::VectorXd::Constant(assembly.numNodes(), mass);
  return model;
}

/// Edge springs of a mesh with their rest lengths (the test's membrane stand-in).
struct Springs {
  Eigen::Matrix2Xi edges;
  Eigen::VectorXd rest;
  double stiffness = 0.0;  ///< [N/m]
  Springs(const Triangles& triangles, const Positions& rest_positions, double k)
      : edges(inflatable_deployment::core::uniqueEdges(triangles)), rest(edges.cols()), stiffness(k) {
    for (int e = 0; e < edges.cols(); ++e) rest[e] = (rest_positions.col(edges(0, e)) - rest_positions.col(edges(1, e))).norm();
  }
  void addForces(const Positions& x, Eigen::Matrix3Xd& f) const {
    for (int e = 0; e < edges.cols(); ++e) {
      const Vec3 d = x.col(edges(1, e)) - x.col(edges(0, e));
      const double l = d.norm();
      const Vec3 fe = stiffness * (l - rest[e]) * d / l;
      f.col(edges(0, e)) += fe;
      f.col(edges(1, e)) -= fe;
    }
  }
};

}  // namespace contact_test
