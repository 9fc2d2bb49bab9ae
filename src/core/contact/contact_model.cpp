#include "inflatable_deployment/core/contact/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "inflatable_deployment/core/contact/proximity.hpp"
#include "inflatable_deployment/core/contact/spatial_hash.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool triangleHasNode(const Triangles& triangles, int t, int node) {
  return triangles(0, t) == node || triangles(1, t) == node || triangles(2, t) == node;
}

void requireNonNegative(const std::string& key, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) throw ConfigError(key, toText(value), "a finite value >= 0 (0 = derived)");
}

int triangleMemberOf(const Assembly& assembly, int t) {
  return t >= 0 && t < assembly.triangle_member.size() ? assembly.triangle_member[t] : -1;
}

std::string memberName(const Assembly& assembly, int m) {
  return m >= 0 && m < static_cast<int>(assembly.members.size()) ? "'" + assembly.members[static_cast<std::size_t>(m)].name + "'"
                                                                  : std::string("none");
}

/// The error naming one pair: node, triangle (with its nodes), both members, the distance.
InterpenetrationError pairError(const Assembly& assembly, const NodeTrianglePair& p, const std::string& prefix,
                                const std::string& suffix) {
  const int node_member = memberOfNode(assembly, p.node);
  const int triangle_member = triangleMemberOf(assembly, p.triangle);
  const Eigen::Vector3i tri = assembly.triangles.col(p.triangle);
  std::ostringstream what;
  what.precision(6);
  what << prefix << "node " << p.node << " (member " << memberName(assembly, node_member) << ") is "
       << std::abs(p.signed_distance_m) << " m from triangle " << p.triangle << " [nodes " << tri[0] << ", " << tri[1]
       << ", " << tri[2] << "] (member " << memberName(assembly, triangle_member) << ")" << suffix;
  return InterpenetrationError(what.str(), p.node, p.triangle, node_member, triangle_member,
                               std::abs(p.signed_distance_m));
}

}  // namespace

double referenceGaugePressure(const Scenario& scenario) {
  double p = 0.0;
  for (const ValveParams& v : scenario.valves) {
    const double absolute = v.mode == ValveMode::Regulator ? v.target_pressure_pa : v.supply_pressure_pa;
    p = std::max(p, absolute - scenario.gas.ambient_pressure_pa);
  }
  return p;
}

int memberOfNode(const Assembly& assembly, int node) {
  for (std::size_t m = 0; m < assembly.members.size(); ++m) {
    const MemberMesh& member = assembly.members[m];
    if (node >= member.first_node && node < member.first_node + member.num_nodes) return static_cast<int>(m);
  }
  return -1;
}

std::vector<NodeTrianglePair> findNodeTrianglePairs(const Positions& positions, const Triangles& triangles,
                                                    double band_m, double cell_size_m) {
  const int num_triangles = static_cast<int>(triangles.cols());
  Eigen::Matrix3Xd lower(3, num_triangles), upper(3, num_triangles);
  for (int t = 0; t < num_triangles; ++t) {
    const Vec3 a = positions.col(triangles(0, t)), b = positions.col(triangles(1, t)), c = positions.col(triangles(2, t));
    Vec3 box_lower, box_upper;
    footprintBox(a, b, c, band_m, ContactModel::kFootprintTolerance, box_lower, box_upper);
    lower.col(t) = box_lower;
    upper.col(t) = box_upper;
  }
  SpatialHash hash(cell_size_m, num_triangles);
  hash.build(lower, upper, num_triangles);
  std::vector<NodeTrianglePair> pairs;
  for (int node = 0; node < positions.cols(); ++node) {
    const Vec3 x = positions.col(node);
    const std::size_t first = pairs.size();
    hash.forEachBoxAt(x, [&](int t) {
      if (triangleHasNode(triangles, t, node)) return;
      NodeTriangleProximity p;
      if (!nodeTriangleProximity(x, positions.col(triangles(0, t)), positions.col(triangles(1, t)),
                                 positions.col(triangles(2, t)), p))
        return;
      if (p.insideFootprint(ContactModel::kFootprintTolerance) && std::abs(p.signed_distance) < band_m) pairs.push_back({node, t, p.signed_distance});
    });
    std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(first), pairs.end(),
              [](const NodeTrianglePair& a, const NodeTrianglePair& b) { return a.triangle < b.triangle; });
  }
  return pairs;
}

ContactModel ContactModel::resolve(const ContactParams& params, const Assembly& assembly) {
  requireNonNegative("contact.thickness_m", params.thickness_m);
  requireNonNegative("contact.stiffness_n_m", params.stiffness_n_m);
  requireNonNegative("contact.damping_ratio", params.damping_ratio);

  ContactModel model;
  model.enabled = params.enabled;
  model.damping_ratio = params.damping_ratio;
  model.edge_edge = params.edge_edge;
  model.collision_filter = params.collision_filter;
  model.impact_zones = params.impact_zones;
  const Positions& x = assembly.folded;

  // Edge statistics of the folded mesh.
  const Eigen::Matrix2Xi edges = uniqueEdges(assembly.triangles);
  double smallest = kInfinity, sum = 0.0;
  for (int e = 0; e < edges.cols(); ++e) {
    const double length = (x.col(edges(0, e)) - x.col(edges(1, e))).norm();
    smallest = std::min(smallest, length);
    sum += length;
  }
  if (edges.cols() == 0 || !(smallest > 0.0) || !std::isfinite(sum)) {
    if (!params.enabled) return model;
    throw ConfigError("contact", "a mesh of " + toText(assembly.numTriangles()) + " triangles, smallest edge " +
                                     toText(smallest) + " m",
                      "a folded mesh with triangles and edges of finite, non-zero length");
  }
  model.smallest_edge_m = smallest;
  model.mean_edge_m = sum / static_cast<double>(edges.cols());

  // Smallest layer spacing s_min: closest node-triangle pair within L_min.
  model.folded_layer_spacing_m = kInfinity;
  model.closest_folded_pair = NodeTrianglePair{};
  const double search_cell = std::max(model.mean_edge_m, 2.0 * smallest);
  for (const NodeTrianglePair& pair : findNodeTrianglePairs(x, assembly.triangles, smallest, search_cell)) {
    if (std::abs(pair.signed_distance_m) < model.folded_layer_spacing_m) {
      model.folded_layer_spacing_m = std::abs(pair.signed_distance_m);
      model.closest_folded_pair = pair;
    }
  }

  // h*: given, or the default rule.
  if (params.thickness_m > 0.0) {
    model.thickness_m = params.thickness_m;
  } else {
    model.thickness_derived = true;
    model.thickness_m = std::min(kSpacingFraction * model.folded_layer_spacing_m, kEdgeFraction * smallest);
    if (model.thickness_m < 1e-6 * smallest && params.enabled) {
      throw pairError(assembly, model.closest_folded_pair, "contact: the folded configuration has layers that touch: ",
                      "; cannot derive a contact thickness (set contact.thickness_m or fix the fold pattern)");
    }
  }

  // k_contact: given, or E t of the stiffest material.
  if (params.stiffness_n_m > 0.0) {
    model.stiffness_n_m = params.stiffness_n_m;
  } else {
    model.stiffness_derived = true;
    for (const MembraneMaterial& material : assembly.materials) {
      model.stiffness_n_m = std::max(model.stiffness_n_m, material.youngs_modulus_pa * material.thickness_m);
    }
    if (!(model.stiffness_n_m > 0.0) && params.enabled) {
      throw ConfigError("contact.stiffness_n_m", "0 with " + toText(assembly.materials.size()) + " materials",
                        "a stiffness > 0, or membrane materials with E t > 0 to derive it");
    }
  }

  model.memory_band_m = kMemoryBandFactor * model.thickness_m;
  model.memory_budget_bytes = params.memory_budget_mb * 1.0e6;
  model.cell_size_m = kCellFactor * std::max(model.mean_edge_m, 2.0 * model.memory_band_m);
  return model;
}

std::string ContactModel::describe() const {
  std::ostringstream out;
  out.precision(4);
  out << "contact: " << (enabled ? "on" : "off") << ", h* = " << thickness_m << " m ("
      << (thickness_derived ? "derived" : "given") << "; folded layer spacing " << folded_layer_spacing_m
      << " m, smallest edge " << smallest_edge_m << " m), k = " << stiffness_n_m << " N/m ("
      << (stiffness_derived ? "derived, E t; raised per node to hold the valves' pressure, see contact_model.hpp" : "given") << "), damping ratio " << damping_ratio << ", edge-edge "
      << (edge_edge ? "on" : "off") << ", collision filter " << (collision_filter ? (impact_zones ? "on" : "on without impact zones") : "off") << ", cell " << cell_size_m << " m";
  return out.str();
}

void checkConfigurationFreeOfContact(const ContactModel& model, const Assembly& assembly) {
  checkConfigurationFreeOfContact(model, assembly, assembly.folded);
}

void checkConfigurationFreeOfContact(const ContactModel& model, const Assembly& assembly, const Positions& positions) {
  if (!model.enabled) return;
  const std::vector<NodeTrianglePair> pairs =
      findNodeTrianglePairs(positions, assembly.triangles, model.thickness_m, model.cell_size_m);
  if (pairs.empty()) return;
  std::ostringstream prefix;
  prefix.precision(6);
  prefix << "contact: the initial configuration is in contact deeper than h* = " << model.thickness_m << " m: ";
  throw pairError(assembly, pairs.front(), prefix.str(), "; " + toText(pairs.size()) + " pair(s) in all");
}

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
