#include "inflatable_deployment/core/forces/hinge.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

double hingeMoment(double dp, double r, double e, double t, double theta, double c) {
  if (!(dp > 0.0) || !(theta > 0.0) || !(r > 0.0)) return 0.0;
  const double saturation = kPi * dp * r * r * r;
  const double exponent = c * e * t / (dp * r) * std::tan(0.5 * std::min(theta, kPi));
  return saturation * -std::expm1(-exponent);
}

HingeGeometry hingeGeometry(const Hinge& hinge, const Positions& x) {
  HingeGeometry g;
  const Vec3 a = ringCentroid(x, hinge.ring) - ringCentroid(x, hinge.ring_a);
  const Vec3 b = ringCentroid(x, hinge.ring_b) - ringCentroid(x, hinge.ring);
  const Vec3 normal = a.cross(b);
  const double sine = normal.norm();
  g.deflection_rad = std::atan2(sine, a.dot(b));
  g.included_rad = kPi - g.deflection_rad;
  if (sine > 1e-12 * a.norm() * b.norm()) g.axis = normal / sine;
  return g;
}

Vec3 solveInertia(const Mat3& inertia, const Vec3& torque) {
  // Symmetric: the cofactors of the upper triangle are the adjugate.
  const double a = inertia(0, 0), b = inertia(0, 1), c = inertia(0, 2), d = inertia(1, 1), e = inertia(1, 2),
               f = inertia(2, 2);
  const double c00 = d * f - e * e, c01 = c * e - b * f, c02 = b * e - c * d;
  const double c11 = a * f - c * c, c12 = b * c - a * e, c22 = a * d - b * b;
  const double det = a * c00 + b * c01 + c * c02;
  const double trace = a + d + f;
  // det = l1 l2 l3 with l2, l3 <= trace, so l_min >= det / trace^2: det > kRelativeDeterminant
  // trace^3 bounds the condition number by 1 / kRelativeDeterminant (round-off of the cofactor
  // form about 1e6 eps). Otherwise the least-squares solve (collinear or coincident nodes). An
  // antenna tube segment: det / trace^3 about 1e-3.
  constexpr double kRelativeDeterminant = 1e-6;
  if (trace > 0.0 && det > kRelativeDeterminant * trace * trace * trace) {
    return Vec3(c00 * torque.x() + c01 * torque.y() + c02 * torque.z(), c01 * torque.x() + c11 * torque.y() + c12 * torque.z(),
                c02 * torque.x() + c12 * torque.y() + c22 * torque.z()) /
           det;
  }
  return inertia.completeOrthogonalDecomposition().solve(torque);
}

namespace {

/// Inertia tensor of the nodes (point masses) about the point p [kg m^2].
Mat3 inertiaAbout(const IndexList& nodes, const Positions& x, const Eigen::VectorXd& node_mass, const Vec3& p) {
  Mat3 inertia = Mat3::Zero();
  for (int i : nodes) {
    const Vec3 r = x.col(i) - p;
    inertia += node_mass(i) * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
  return inertia;
}

}  // namespace

void addTorqueAsNodalForces(const IndexList& nodes, const Positions& x, const Eigen::VectorXd& node_mass,
                            const Vec3& torque, Forces& out) {
  // Centre of mass and inertia tensor about it.
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  for (int i : nodes) {
    mass += node_mass(i);
    com += node_mass(i) * x.col(i);
  }
  if (!(mass > 0.0)) return;
  com /= mass;
  // Angular acceleration of the segment as a rigid body, then f_i = m_i alpha x r_i.
  const Vec3 alpha = solveInertia(inertiaAbout(nodes, x, node_mass, com), torque);
  for (int i : nodes) out.col(i) += node_mass(i) * alpha.cross(x.col(i) - com);
}

void addTorqueAboutPivot(const IndexList& nodes, const IndexList& reaction, const Vec3& pivot, const Positions& x,
                         const Eigen::VectorXd& node_mass, const Vec3& torque, Forces& out) {
  if (reaction.empty()) return;
  const Mat3 inertia = inertiaAbout(nodes, x, node_mass, pivot);
  if (!(inertia.trace() > 0.0)) return;
  const Vec3 alpha = solveInertia(inertia, torque);
  Vec3 net = Vec3::Zero();
  for (int i : nodes) {
    const Vec3 f = node_mass(i) * alpha.cross(x.col(i) - pivot);
    out.col(i) += f;
    net += f;
  }
  // The pivot takes the reaction: equal shares on the ring whose centroid is the pivot.
  const Vec3 share = -net / static_cast<double>(reaction.size());
  for (int i : reaction) out.col(i) += share;
}

HingeTerm::HingeTerm(const Model& model, HingeTorqueDistribution distribution)
    : distribution_(distribution),
      enabled_(model.scenario.hinges.enabled),
      exponent_coefficient_(model.scenario.hinges.exponent_coefficient),
      ambient_pressure_pa_(model.scenario.gas.ambient_pressure_pa) {
  const Assembly& assembly = model.assembly;
  for (const Hinge& hinge : assembly.hinges) {
    const MemberMesh& member = assembly.members.at(static_cast<size_t>(hinge.member));
    const MembraneMaterial& material = assembly.materials.at(static_cast<size_t>(member.material));
    youngs_modulus_.push_back(material.youngs_modulus_pa);
    thickness_.push_back(material.thickness_m);
  }
}

double HingeTerm::compute(StepContext& ctx, Forces& force) {
  const Assembly& assembly = ctx.model.assembly;
  State& state = ctx.state;
  const size_t nh = assembly.hinges.size();
  state.hinge_included_angle_rad.resize(nh);
  state.hinge_deflection_rad.resize(nh);
  state.hinge_moment_nm.resize(nh);
  for (size_t h = 0; h < nh; ++h) {
    const Hinge& hinge = assembly.hinges[h];
    const HingeGeometry g = hingeGeometry(hinge, state.node_position);
    state.hinge_included_angle_rad[h] = g.included_rad;
    state.hinge_deflection_rad[h] = g.deflection_rad;

    // Gauge pressure near the hinge: mean of the two compartments, clamped at 0.
    double gauge = 0.0;
    int count = 0;
    for (int j : {hinge.compartment_a, hinge.compartment_b}) {
      if (j >= 0 && static_cast<size_t>(j) < state.compartment_pressure.size()) {
        gauge += state.compartment_pressure[static_cast<size_t>(j)] - ambient_pressure_pa_;
        ++count;
      }
    }
    gauge = count > 0 ? std::max(gauge / count, 0.0) : 0.0;

    const double moment = enabled_ ? hingeMoment(gauge, hinge.section_radius_m, youngs_modulus_[h], thickness_[h],
                                                 g.deflection_rad, exponent_coefficient_)
                                   : 0.0;
    state.hinge_moment_nm[h] = moment;
    if (moment > 0.0 && g.axis.squaredNorm() > 0.0) {
      // +M n turns segment a towards b, -M n turns b towards a: the fold opens.
      const Positions& x = state.node_position;
      if (distribution_ == HingeTorqueDistribution::HingeRing) {
        const Vec3 pivot = ringCentroid(x, hinge.ring);
        addTorqueAboutPivot(hinge.nodes_a, hinge.ring, pivot, x, ctx.model.node_mass, moment * g.axis, force);
        addTorqueAboutPivot(hinge.nodes_b, hinge.ring, pivot, x, ctx.model.node_mass, -moment * g.axis, force);
      } else {
        addTorqueAsNodalForces(hinge.nodes_a, x, ctx.model.node_mass, moment * g.axis, force);
        addTorqueAsNodalForces(hinge.nodes_b, x, ctx.model.node_mass, -moment * g.axis, force);
      }
    }
  }
  return 0.0;
}

}  // namespace core
}  // namespace inflatable_deployment
