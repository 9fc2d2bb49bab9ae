#pragma once
/// @file model.hpp
/// The immutable half of the MuJoCo-style split: the compiled model of a run, built once from a
/// Scenario and its Assembly by buildModel(). Nothing here changes during a run (see State for
/// what does). Per-entity data are structure-of-arrays, named entity_property, unit and shape in
/// the comment. Triangle edge k joins corner k to corner (k + 1) mod 3.

#include <Eigen/Core>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/scenario.hpp"

namespace inflatable_deployment {
namespace core {

/// Per-triangle rest data of the constant-strain triangle as edge springs (METHOD.md 2, Eq 8).
/// 3x3 matrices are stored column-major in 9 rows per triangle.
struct MembraneModel {
  Eigen::Matrix3Xd edge_rest_length_sq;                    ///< L_k^2 [m^2] 3 x num_triangles
  Eigen::Matrix<double, 9, Eigen::Dynamic> edge_stiffness; ///< K_e = A0 t B^-T D B^-1 [N] 9 x num_triangles
  Eigen::Matrix<double, 9, Eigen::Dynamic> strain_from_edge_strain;  ///< B^-1: (exx, eyy, gxy) = B^-1 eps_edge [-] 9 x T
  Eigen::Matrix<double, 9, Eigen::Dynamic> tension_from_stress;      ///< A0 t B^-T [m^3] 9 x T: T = A0 t B^-T S
  Eigen::Matrix<double, 9, Eigen::Dynamic> elasticity;     ///< plane-stress D (engineering shear) [Pa] 9 x T
  Eigen::VectorXd triangle_rest_area;                      ///< A0 [m^2] (num_triangles)
  Eigen::VectorXd triangle_thickness;                      ///< t [m] (num_triangles)
  Eigen::VectorXd triangle_youngs_modulus;                 ///< E [Pa] (num_triangles)
  Eigen::VectorXd triangle_min_altitude;                   ///< smallest rest altitude 2 A0 / longest edge [m] (num_triangles)
  Eigen::VectorXd triangle_wave_speed;                     ///< c = sqrt(E / (rho (1 - nu^2))) [m/s] (num_triangles)
  /// Node -> incident triangle corners (CSR, fixed order): corners of node i are
  /// node_corner[node_corner_offset[i] .. node_corner_offset[i+1]), each 3 t + k.
  std::vector<int> node_corner_offset;                     ///< (num_nodes + 1)
  std::vector<int> node_corner;                            ///< (3 num_triangles)
  Eigen::VectorXd node_edge_stiffness;                     ///< sum of incident edge axial stiffness K_e,kk / L_k^2 [N/m] (num_nodes)
  bool wrinkling = true;                                   ///< tension-field model on
  double slack_residual_factor = 1e-3;                     ///< stress factor of a slack triangle [-]
};

/// Tension-only cables (METHOD.md 1.4) and stiff ties (joints), as two-node bars.
struct BarModel {
  Eigen::Matrix2Xi bar_node;                ///< end nodes 2 x num_bars
  Eigen::VectorXd bar_rest_length;          ///< L0 [m] (num_bars)
  Eigen::VectorXd bar_axial_stiffness;      ///< k = E A / L0 (cables) or the tie stiffness [N/m] (num_bars)
  Eigen::VectorXd bar_folded_excess;        ///< folded length - L0 [m] (num_bars; cables: max(0, .)), closed over closing_time_s
  double closing_time_s = 0.0;              ///< JointParams::closing_time_s [s]
  bool take_up_slack = false;               ///< JointParams::cables_take_up_slack (cables only)
  double reel_in_at_s = 0.0;                ///< JointParams::cables_reel_in_at_s (cables only) [s]
  double reel_tension_n = 0.0;              ///< JointParams::cables_reel_tension_n (cables only) [N]
  double reel_tension_until_s = 0.0;        ///< JointParams::cables_reel_tension_until_s (cables only) [s]
  double reel_tension_lift_length_m = 0.0;  ///< JointParams::cables_reel_tension_lift_length_m (cables only) [m]
  double release_at_s = 0.0;                ///< restraints: cut at this time, no force from then on [s]
  int numBars() const { return static_cast<int>(bar_node.cols()); }
};

/// A rigid body carried kinematically by its attached nodes (the validation tube's tip column).
/// Body frame = world frame in the folded configuration (orientation identity at t = 0); the
/// cluster (body + attached nodes) is integrated as one rigid body about its centre of mass.
struct RigidBodyModel {
  std::string name;
  IndexList nodes;                          ///< attached nodes (global)
  Eigen::Matrix3Xd node_offset;             ///< attached node positions relative to the cluster COM, body frame [m] 3 x num_attached
  Vec3 body_com_offset = Vec3::Zero();      ///< the body's own COM relative to the cluster COM, body frame [m]
  Vec3 initial_com = Vec3::Zero();          ///< cluster COM in the folded configuration [m]
  double body_mass = 0.0;                   ///< the body's own mass [kg]
  double total_mass = 0.0;                  ///< body + attached nodes' lumped membrane/cable mass [kg]
  Mat3 inertia = Mat3::Zero();              ///< cluster inertia about its COM, body frame [kg m^2]
};

/// Options of buildModel() that are not (yet) scenario keys.
struct ModelOptions {
  /// Tie stiffness k_tie = factor x min over its two nodes of the summed axial stiffness of the
  /// node's incident membrane edges [-]. 1 keeps the tie frequency at the membrane's order.
  double tie_stiffness_factor = 1.0;
};

struct Model {
  Scenario scenario;               ///< the validated scenario the model was built from
  Assembly assembly;               ///< global mesh, compartments, hinges, cables, ties
  Eigen::VectorXd node_mass;       ///< lumped mass per node (Eq 7 + cables + point masses) [kg] (num_nodes)

  Eigen::VectorXd node_point_mass;     ///< share of rigid-body masses lumped into node_mass [kg] (num_nodes)
  Eigen::VectorXd node_damping;        ///< mass-proportional viscous coefficient c_i (Eq 19) [kg/s] (num_nodes)
  double damping_reference_omega = 0;  ///< omega_ref of c_i = 2 zeta omega_ref m_i [rad/s]
  std::vector<char> node_fixed;        ///< 1 if the node keeps its position (num_nodes)
  std::vector<int> node_rigid_body;    ///< rigid body index carrying the node, -1 if none (num_nodes)
  MembraneModel membrane;
  BarModel cables;
  BarModel restraints;             ///< Assembly::restraints, cut at JointParams::lens_restraint_release_s
  BarModel ties;
  std::vector<RigidBodyModel> rigid_bodies;

  int numNodes() const { return assembly.numNodes(); }
  int numTriangles() const { return assembly.numTriangles(); }
};

/// Compiles the model: lumped masses by the mass-conserving Eq 7 (m_i = sum_k alpha_ik / pi
/// rho t A_k on the unstressed mesh) plus half of each cable's mass to each end plus rigid-body
/// masses shared over their nodes; per-triangle rest data; bars; damping coefficients
/// c_i = 2 zeta omega_ref m_i with zeta = damping.mass_proportional_ratio and
/// omega_ref = 2 pi reference_frequency_hz, or, when that is 0, the lowest longitudinal
/// estimate pi c / L_max (c the slowest membrane wave speed, L_max the unstressed bounding-box
/// diagonal). Throws ConfigError on a degenerate triangle, a bad index or a bad material.
Model buildModel(const Scenario& scenario, const Assembly& assembly, const ModelOptions& options = ModelOptions());

}  // namespace core
}  // namespace inflatable_deployment
