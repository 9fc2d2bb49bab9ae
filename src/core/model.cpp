#include "inflatable_deployment/core/model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

void storeMatrix(const Mat3& m, Eigen::Matrix<double, 9, Eigen::Dynamic>& out, int col) {
  out.col(col) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(m.data());
}

/// Interior angle at p between the rays to q and r [rad].
double interiorAngle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = q - p;
  const Vec3 v = r - p;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

/// Rest data of every triangle (Eq 8) and the Eq 7 lumped masses.
void buildMembrane(const Scenario& scenario, const Assembly& assembly, Model& model) {
  const int num_triangles = assembly.numTriangles();
  const int num_nodes = assembly.numNodes();
  MembraneModel& mem = model.membrane;
  mem.wrinkling = scenario.membrane.wrinkling;
  mem.slack_residual_factor = scenario.membrane.slack_residual_factor;
  mem.edge_rest_length_sq.resize(3, num_triangles);
  mem.edge_stiffness.resize(9, num_triangles);
  mem.strain_from_edge_strain.resize(9, num_triangles);
  mem.tension_from_stress.resize(9, num_triangles);
  mem.elasticity.resize(9, num_triangles);
  mem.triangle_rest_area.resize(num_triangles);
  mem.triangle_thickness.resize(num_triangles);
  mem.triangle_youngs_modulus.resize(num_triangles);
  mem.triangle_min_altitude.resize(num_triangles);
  mem.triangle_wave_speed.resize(num_triangles);
  mem.node_edge_stiffness = Eigen::VectorXd::Zero(num_nodes);

  for (int t = 0; t < num_triangles; ++t) {
    // Material of the triangle's member
    int material = 0;
    if (assembly.triangle_member.size() == num_triangles && !assembly.members.empty()) {
      const int member = assembly.triangle_member(t);
      if (member < 0 || member >= static_cast<int>(assembly.members.size())) {
        throw ConfigError("assembly.triangle_member[" + toText(t) + "]", toText(member), "a member index");
      }
      material = assembly.members[member].material;
    }
    if (material < 0 || material >= static_cast<int>(assembly.materials.size())) {
      throw ConfigError("assembly.materials", toText(material), "a material index for triangle " + toText(t));
    }
    const MembraneMaterial& mat = assembly.materials[material];
    const double E = mat.youngs_modulus_pa;
    const double nu = mat.poisson_ratio;
    const double th = mat.thickness_m;
    const double rho = mat.density_kg_m3;
    if (!(E > 0) || !(nu > -1 && nu < 0.5) || !(th > 0) || !(rho > 0)) {
      throw ConfigError("materials." + mat.name, "E=" + toText(E) + " nu=" + toText(nu) + " t=" + toText(th) + " rho=" + toText(rho),
                        "E > 0, -1 < nu < 0.5, t > 0, rho > 0");
    }

    // Rest frame: x along edge 0, triangle in the xy plane
    int n[3];
    for (int k = 0; k < 3; ++k) {
      n[k] = assembly.triangles(k, t);
      if (n[k] < 0 || n[k] >= num_nodes) {
        throw ConfigError("assembly.triangles(" + toText(k) + "," + toText(t) + ")", toText(n[k]), "a node index");
      }
    }
    const Vec3 X0 = assembly.unstressed.col(n[0]);
    const Vec3 X1 = assembly.unstressed.col(n[1]);
    const Vec3 X2 = assembly.unstressed.col(n[2]);
    const double area = 0.5 * (X1 - X0).cross(X2 - X0).norm();
    double longest = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double L = (assembly.unstressed.col(n[(k + 1) % 3]) - assembly.unstressed.col(n[k])).norm();
      longest = std::max(longest, L);
    }
    if (!(area > 1e-14 * longest * longest) || !(longest > 0)) {
      throw ConfigError("assembly.triangles[" + toText(t) + "]", "area " + toText(area), "a non-degenerate unstressed triangle");
    }
    const Vec3 ex = (X1 - X0).normalized();
    const Vec3 ez = (X1 - X0).cross(X2 - X0).normalized();
    const Vec3 ey = ez.cross(ex);
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = assembly.unstressed.col(n[k]) - X0;
      p[k] = Eigen::Vector2d(d.dot(ex), d.dot(ey));
    }

    // B rows [cos^2, sin^2, sin cos] of the rest edge directions (Eq 8b/8c)
    Mat3 B;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d e = p[(k + 1) % 3] - p[k];
      const double L2 = e.squaredNorm();
      mem.edge_rest_length_sq(k, t) = L2;
      const double c = e.x() / std::sqrt(L2);
      const double s = e.y() / std::sqrt(L2);
      B.row(k) << c * c, s * s, s * c;
    }
    const Mat3 Binv = B.inverse();
    Mat3 D;
    D << 1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, 0.5 * (1.0 - nu);
    D *= E / (1.0 - nu * nu);
    const double volume = area * th;
    const Mat3 tension_from_stress = volume * Binv.transpose();
    const Mat3 K = tension_from_stress * D * Binv;
    storeMatrix(K, mem.edge_stiffness, t);
    storeMatrix(Binv, mem.strain_from_edge_strain, t);
    storeMatrix(tension_from_stress, mem.tension_from_stress, t);
    storeMatrix(D, mem.elasticity, t);
    mem.triangle_rest_area(t) = area;
    mem.triangle_thickness(t) = th;
    mem.triangle_youngs_modulus(t) = E;
    mem.triangle_min_altitude(t) = 2.0 * area / longest;
    mem.triangle_wave_speed(t) = std::sqrt(E / (rho * (1.0 - nu * nu)));
    for (int k = 0; k < 3; ++k) {
      // axial spring stiffness of edge k: d T_k / d l_k = K_kk l / L^2 / L ... at rest K_kk / L^2
      const double k_axial = std::abs(K(k, k)) / mem.edge_rest_length_sq(k, t);
      mem.node_edge_stiffness(n[k]) += k_axial;
      mem.node_edge_stiffness(n[(k + 1) % 3]) += k_axial;
    }

    // Eq 7, mass-conserving: m_i += alpha_ik / pi rho t A_k
    const double mass = rho * th * area;
    for (int k = 0; k < 3; ++k) {
      const double alpha = interiorAngle(assembly.unstressed.col(n[k]), assembly.unstressed.col(n[(k + 1) % 3]),
                                         assembly.unstressed.col(n[(k + 2) % 3]));
      model.node_mass(n[k]) += alpha / kPi * mass;
    }
  }

  // Node -> incident corners, in increasing corner order (fixed, thread-independent)
  mem.node_corner_offset.assign(static_cast<size_t>(num_nodes) + 1, 0);
  for (int t = 0; t < num_triangles; ++t) {
    for (int k = 0; k < 3; ++k) ++mem.node_corner_offset[assembly.triangles(k, t) + 1];
  }
  for (int i = 0; i < num_nodes; ++i) mem.node_corner_offset[i + 1] += mem.node_corner_offset[i];
  mem.node_corner.assign(static_cast<size_t>(3) * num_triangles, 0);
  std::vector<int> fill(mem.node_corner_offset.begin(), mem.node_corner_offset.end() - 1);
  for (int t = 0; t < num_triangles; ++t) {
    for (int k = 0; k < 3; ++k) mem.node_corner[fill[assembly.triangles(k, t)]++] = 3 * t + k;
  }
}

void checkNode(int node, int num_nodes, const std::string& key) {
  if (node < 0 || node >= num_nodes) throw ConfigError(key, toText(node), "a node index in [0, " + toText(num_nodes) + ")");
}

/// Cables (and restraint cords): E A / L0, half of rho A L0 to each end.
void buildCableBars(const std::vector<CableElement>& elements, const std::string& what, int num_nodes, BarModel& bars,
                    Eigen::VectorXd& node_mass) {
  const int num = static_cast<int>(elements.size());
  bars.bar_node.resize(2, num);
  bars.bar_rest_length.resize(num);
  bars.bar_axial_stiffness.resize(num);
  bars.bar_folded_excess.setZero(num);
  for (int c = 0; c < num; ++c) {
    const CableElement& cable = elements[static_cast<size_t>(c)];
    const std::string key = "assembly." + what + "[" + toText(c) + "]";
    checkNode(cable.node_a, num_nodes, key + ".node_a");
    checkNode(cable.node_b, num_nodes, key + ".node_b");
    if (!(cable.rest_length_m > 0) || !(cable.area_m2 > 0) || !(cable.youngs_modulus_pa > 0)) {
      throw ConfigError(key, "L0=" + toText(cable.rest_length_m) + " A=" + toText(cable.area_m2) + " E=" + toText(cable.youngs_modulus_pa),
                        "positive rest length, area and modulus");
    }
    bars.bar_node.col(c) << cable.node_a, cable.node_b;
    bars.bar_rest_length(c) = cable.rest_length_m;
    bars.bar_axial_stiffness(c) = cable.youngs_modulus_pa * cable.area_m2 / cable.rest_length_m;
    const double half_mass = 0.5 * cable.density_kg_m3 * cable.area_m2 * cable.rest_length_m;
    node_mass(cable.node_a) += half_mass;
    node_mass(cable.node_b) += half_mass;
  }
}

void buildCables(const Assembly& assembly, Model& model) {
  buildCableBars(assembly.cables, "cables", model.numNodes(), model.cables, model.node_mass);
  model.cables.closing_time_s = model.scenario.joints.closing_time_s;
  model.cables.take_up_slack = model.scenario.joints.cables_take_up_slack;
  model.cables.reel_in_at_s = model.scenario.joints.cables_reel_in_at_s;
  model.cables.reel_tension_n = model.scenario.joints.cables_reel_tension_n;
  model.cables.reel_tension_until_s = model.scenario.joints.cables_reel_tension_until_s;
  model.cables.reel_tension_lift_length_m = model.scenario.joints.cables_reel_tension_lift_length_m;
  for (int c = 0; c < model.cables.numBars(); ++c) {
    const CableElement& cable = assembly.cables[static_cast<size_t>(c)];
    model.cables.bar_folded_excess(c) =
        std::max(0.0, (assembly.folded.col(cable.node_a) - assembly.folded.col(cable.node_b)).norm() - cable.rest_length_m);
  }
  buildCableBars(assembly.restraints, "restraints", model.numNodes(), model.restraints, model.node_mass);
  model.restraints.release_at_s = model.scenario.joints.lens_restraint_release_s;
}

/// Ties: k_tie = factor x min(node edge stiffness of a, of b) (falls back to the max over the mesh).
void buildTies(const Assembly& assembly, const ModelOptions& options, Model& model) {
  const int num = static_cast<int>(assembly.ties.size());
  model.ties.bar_node.resize(2, num);
  model.ties.bar_rest_length.resize(num);
  model.ties.bar_axial_stiffness.resize(num);
  model.ties.bar_folded_excess.setZero(num);
  model.ties.closing_time_s = model.scenario.joints.closing_time_s;
  const Eigen::VectorXd& k_node = model.membrane.node_edge_stiffness;
  const double k_fallback = k_node.size() > 0 ? k_node.maxCoeff() : 0.0;
  // A node's ties share its membrane stiffness (a ball joint ties a whole ring to one node).
  std::vector<int> ties_at(static_cast<size_t>(model.numNodes()), 0);
  for (const Tie& tie : assembly.ties) {
    if (tie.node_a >= 0 && tie.node_a < model.numNodes()) ++ties_at[static_cast<size_t>(tie.node_a)];
    if (tie.node_b >= 0 && tie.node_b < model.numNodes()) ++ties_at[static_cast<size_t>(tie.node_b)];
  }
  for (int i = 0; i < num; ++i) {
    const Tie& tie = assembly.ties[i];
    const std::string key = "assembly.ties[" + toText(i) + "]";
    checkNode(tie.node_a, model.numNodes(), key + ".node_a");
    checkNode(tie.node_b, model.numNodes(), key + ".node_b");
    double k = std::min((k_node(tie.node_a) > 0 ? k_node(tie.node_a) : k_fallback) / ties_at[static_cast<size_t>(tie.node_a)],
                        (k_node(tie.node_b) > 0 ? k_node(tie.node_b) : k_fallback) / ties_at[static_cast<size_t>(tie.node_b)]);
    k *= options.tie_stiffness_factor;
    if (!(k > 0)) throw ConfigError(key, toText(k), "a positive tie stiffness (no membrane next to the tie?)");
    model.ties.bar_node.col(i) << tie.node_a, tie.node_b;
    model.ties.bar_rest_length(i) = tie.rest_length_m;
    model.ties.bar_axial_stiffness(i) = k;
    // Signed for a bilateral tie: one stowed shorter than its design length starts unstressed too
    // (a 1 cm mismatch of a tie as stiff as its membrane, ~6e7 N/m, would hold 4 kJ).
    model.ties.bar_folded_excess(i) = (assembly.folded.col(tie.node_a) - assembly.folded.col(tie.node_b)).norm() - tie.rest_length_m;
  }
}

/// Rigid bodies: cluster of the body (solid cylinder on the ring axis, COM height/2 beyond the
/// ring) and its attached nodes, in the folded configuration.
void buildRigidBodies(const Assembly& assembly, Model& model) {
  const int num_nodes = model.numNodes();
  // neighbours, to orient the ring normal outward (away from the member)
  const Eigen::Matrix2Xi edges = uniqueEdges(assembly.triangles);
  for (size_t b = 0; b < assembly.rigid_bodies.size(); ++b) {
    const RigidBodyAttachment& att = assembly.rigid_bodies[b];
    const std::string key = "assembly.rigid_bodies[" + att.name + "]";
    if (att.nodes.size() < 3) throw ConfigError(key + ".nodes", toText(att.nodes.size()), "at least 3 attached nodes");
    if (!(att.mass_kg >= 0) || !(att.radius_m >= 0) || !(att.height_m >= 0)) {
      throw ConfigError(key, "m=" + toText(att.mass_kg), "non-negative mass, radius and height");
    }
    for (int node : att.nodes) {
      checkNode(node, num_nodes, key + ".nodes");
      if (model.node_rigid_body[node] >= 0) throw ConfigError(key + ".nodes", toText(node), "a node of one rigid body only");
      if (model.node_fixed[node]) throw ConfigError(key + ".nodes", toText(node), "a node that is not fixed");
      model.node_rigid_body[node] = static_cast<int>(b);
    }
    // ring centroid and Newell normal
    const int k = static_cast<int>(att.nodes.size());
    Vec3 ring_centroid = Vec3::Zero();
    for (int node : att.nodes) ring_centroid += assembly.folded.col(node);
    ring_centroid /= k;
    Vec3 normal = Vec3::Zero();
    for (int i = 0; i < k; ++i) {
      const Vec3 a = assembly.folded.col(att.nodes[i]) - ring_centroid;
      const Vec3 c = assembly.folded.col(att.nodes[(i + 1) % k]) - ring_centroid;
      normal += a.cross(c);
    }
    if (!(normal.norm() > 0)) throw ConfigError(key + ".nodes", "a degenerate ring", "a ring spanning a plane");
    normal.normalize();
    Vec3 inner = Vec3::Zero();
    int num_inner = 0;
    for (int e = 0; e < edges.cols(); ++e) {
      const int a = edges(0, e), c = edges(1, e);
      const bool in_a = model.node_rigid_body[a] == static_cast<int>(b);
      const bool in_c = model.node_rigid_body[c] == static_cast<int>(b);
      if (in_a != in_c) {
        inner += assembly.folded.col(in_a ? c : a);
        ++num_inner;
      }
    }
    if (num_inner > 0 && normal.dot(ring_centroid - inner / num_inner) < 0) normal = -normal;

    RigidBodyModel body;
    body.name = att.name;
    body.nodes = att.nodes;
    body.body_mass = att.mass_kg;
    const Vec3 body_com = ring_centroid + 0.5 * att.height_m * normal;
    // the body's mass is shared over its nodes in node_mass (for terms that sum masses)
    for (int node : att.nodes) {
      model.node_point_mass(node) += att.mass_kg / k;
    }
    double node_mass_sum = 0.0;
    Vec3 weighted = att.mass_kg * body_com;
    for (int node : att.nodes) {
      node_mass_sum += model.node_mass(node);
      weighted += model.node_mass(node) * assembly.folded.col(node);
    }
    body.total_mass = node_mass_sum + att.mass_kg;
    if (!(body.total_mass > 0)) throw ConfigError(key + ".mass_kg", toText(att.mass_kg), "a positive cluster mass");
    body.initial_com = weighted / body.total_mass;
    body.body_com_offset = body_com - body.initial_com;
    body.node_offset.resize(3, k);
    // solid cylinder about its own COM, axis = normal
    const double r2 = att.radius_m * att.radius_m, h2 = att.height_m * att.height_m;
    const double i_axial = 0.5 * att.mass_kg * r2;
    const double i_trans = att.mass_kg * (3.0 * r2 + h2) / 12.0;
    Mat3 inertia = i_trans * Mat3::Identity() + (i_axial - i_trans) * normal * normal.transpose();
    const Vec3& d = body.body_com_offset;
    inertia += att.mass_kg * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    for (int i = 0; i < k; ++i) {
      const Vec3 r = assembly.folded.col(att.nodes[i]) - body.initial_com;
      body.node_offset.col(i) = r;
      inertia += model.node_mass(att.nodes[i]) * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
    }
    body.inertia = inertia;
    model.rigid_bodies.push_back(body);
  }
  model.node_mass += model.node_point_mass;
}

}  // namespace

Model buildModel(const Scenario& scenario, const Assembly& assembly, const ModelOptions& options) {
  Model model;
  model.scenario = scenario;
  model.assembly = assembly;
  const int num_nodes = assembly.numNodes();
  if (assembly.folded.cols() != num_nodes) {
    throw ConfigError("assembly.folded", toText(assembly.folded.cols()) + " nodes", toText(num_nodes) + " nodes (the unstressed count)");
  }
  model.node_mass = Eigen::VectorXd::Zero(num_nodes);
  model.node_point_mass = Eigen::VectorXd::Zero(num_nodes);
  model.node_fixed.assign(num_nodes, 0);
  model.node_rigid_body.assign(num_nodes, -1);
  for (int node : assembly.fixed_nodes) {
    checkNode(node, num_nodes, "assembly.fixed_nodes");
    model.node_fixed[node] = 1;
  }

  buildMembrane(scenario, assembly, model);
  buildCables(assembly, model);
  buildTies(assembly, options, model);
  buildRigidBodies(assembly, model);
  for (int i = 0; i < num_nodes; ++i) {
    if (!(model.node_mass(i) > 0) && !model.node_fixed[i]) {
      throw ConfigError("assembly node " + toText(i), "mass " + toText(model.node_mass(i)), "a positive lumped mass (node on no triangle or cable?)");
    }
  }

  // Mass-proportional damping c_i = 2 zeta omega_ref m_i
  const DampingParams& damping = scenario.damping;
  if (damping.reference_frequency_hz > 0) {
    model.damping_reference_omega = 2.0 * kPi * damping.reference_frequency_hz;
  } else if (num_nodes > 0 && model.numTriangles() > 0) {
    const Vec3 extent = assembly.unstressed.rowwise().maxCoeff() - assembly.unstressed.rowwise().minCoeff();
    const double c_min = model.membrane.triangle_wave_speed.minCoeff();
    model.damping_reference_omega = kPi * c_min / std::max(extent.norm(), 1e-12);
  }
  model.node_damping = 2.0 * damping.mass_proportional_ratio * model.damping_reference_omega * model.node_mass;
  return model;
}

}  // namespace core
}  // namespace inflatable_deployment
