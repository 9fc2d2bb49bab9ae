#pragma once
/// @file hinge.hpp
/// Fold-hinge restoring moments (METHOD.md section 5, Eq 11 made dimensionally consistent):
///   M = pi dp r^3 [1 - exp(-c E t / (dp r) tan(theta / 2))],  c = 3.12 (HingeParams),
/// dp the gauge pressure near the hinge (mean of the gauge pressures of the two compartments,
/// clamped at 0), r the section radius, E and t of the member's membrane, theta the deflection
/// from straight (0 straight, pi folded back). Saturates at pi dp r^3 (= dp dV/dtheta of a hinge
/// on the tube wall); small-angle slope dM/dtheta = c pi E t r^2 / 2.
///
/// Segment axes from ring centroids: a = c(ring) - c(ring_a), b = c(ring_b) - c(ring);
/// deflection = angle(a, b), included = pi - deflection. The moment +M n (n = a x b / |a x b|,
/// which turns segment a towards b) acts on segment a and -M n on segment b, each applied as
/// nodal forces f_i = m_i alpha x (x_i - c_s), alpha = I_s^-1 tau (I_s the segment's inertia
/// tensor about its centre of mass c_s): zero net force, net torque exactly tau.

#include <Eigen/Geometry>  // cross products
#include <Eigen/Core>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

/// Eq 11 moment [N m]; 0 when dp <= 0 or theta <= 0.
double hingeMoment(double gauge_pressure_pa, double section_radius_m, double youngs_modulus_pa, double thickness_m,
                   double deflection_rad, double exponent_coefficient = 3.12);

/// Geometry of one hinge at positions x.
struct HingeGeometry {
  double included_rad = kPi;     ///< pi - deflection [rad]
  double deflection_rad = 0.0;   ///< angle between the segment axes [rad], in [0, pi]
  Vec3 axis = Vec3::Zero();      ///< unit a x b (zero when straight or degenerate)
};
HingeGeometry hingeGeometry(const Hinge& hinge, const Positions& x);

/// alpha = I^-1 torque for a segment's inertia tensor I (symmetric, positive semi-definite):
/// by cofactors when I is well conditioned (det I > 1e-6 trace(I)^3, so a condition number
/// below 1e6), else the least-squares solution of a complete orthogonal decomposition (collinear
/// or coincident nodes). The decomposition took most of the hinge term's time.
Vec3 solveInertia(const Mat3& inertia, const Vec3& torque);

/// Adds f_i = m_i alpha x (x_i - c) to `out` for the given nodes, alpha = I^-1 torque about the
/// nodes' centre of mass c (masses m_i [kg] indexed by node). Net force 0, net torque `torque`.
/// Does nothing if the nodes have no mass; a singular inertia (collinear nodes) is inverted in
/// the least-squares sense.
void addTorqueAsNodalForces(const IndexList& nodes, const Positions& x, const Eigen::VectorXd& node_mass,
                            const Vec3& torque, Forces& out);

/// Same torque, but rotating the nodes about `pivot` (the hinge ring centroid): f_i = m_i alpha x
/// (x_i - p), alpha = I_p^-1 torque with the inertia about p; the resulting net force is taken
/// back equally by the `reaction` nodes (the hinge ring, whose centroid is p, so they add no
/// torque about p). Net force 0, net torque `torque`.
void addTorqueAboutPivot(const IndexList& nodes, const IndexList& reaction, const Vec3& pivot, const Positions& x,
                         const Eigen::VectorXd& node_mass, const Vec3& torque, Forces& out);

/// How a segment's share of the hinge moment is spread over its nodes.
enum class HingeTorqueDistribution {
  SegmentCentreOfMass,  ///< rigid rotation of each segment about its own centre of mass (default)
  HingeRing,            ///< rigid rotation about the hinge ring centroid, reaction on the ring
};

/// The Eq 11 hinge moments as a ForceTerm (External: the Simulator integrates their work).
/// Writes hinge_included_angle_rad, hinge_deflection_rad, hinge_moment_nm every step (the
/// moment is 0 when HingeParams::enabled is false). Pressures from state.compartment_pressure.
class HingeTerm : public ForceTerm {
 public:
  explicit HingeTerm(const Model& model,
                     HingeTorqueDistribution distribution = HingeTorqueDistribution::SegmentCentreOfMass);
  const char* name() const override { return "hinge"; }
  ForceKind kind() const override { return ForceKind::External; }
  double compute(StepContext& ctx, Forces& force) override;

 private:
  HingeTorqueDistribution distribution_ = HingeTorqueDistribution::SegmentCentreOfMass;
  bool enabled_ = true;
  double exponent_coefficient_ = 3.12;
  double ambient_pressure_pa_ = 0.0;
  std::vector<double> youngs_modulus_;   // per hinge [Pa]
  std::vector<double> thickness_;        // per hinge [m]
};

}  // namespace core
}  // namespace inflatable_deployment
