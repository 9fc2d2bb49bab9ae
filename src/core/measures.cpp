// Deployment measures of each member (METHOD.md section 9): tube length, torus diameters,
// lens surface error and best-fit focal length.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "inflatable_deployment/core/session.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

// Centroid and unit normal of the best-fit plane through points (smallest principal direction).
void fitPlane(const std::vector<Vec3>& points, Vec3* centre, Vec3* normal) {
  Vec3 c = Vec3::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(std::max<size_t>(1, points.size()));
  Mat3 cov = Mat3::Zero();
  for (const auto& p : points) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  *centre = c;
  *normal = eig.eigenvectors().col(0).normalized();
}

}  // namespace

std::vector<MemberMeasures> measureMembers(const Model& model, const Positions& x) {
  std::vector<MemberMeasures> out;
  for (const MemberMesh& member : model.assembly.members) {
    MemberMeasures m;
    m.name = member.name;
    m.type = member.type;
    if (member.type == MemberType::Tube) {
      // Deployed length: straight distance from the base-ring centroid to the tip-ring centroid
      // (a Z-folded tube keeps its polyline length, so only the end-to-end distance tells).
      if (member.rings.size() >= 2)
        m.tube_length_m = (ringCentroid(x, member.rings.back()) - ringCentroid(x, member.rings.front())).norm();
      m.measure = m.tube_length_m;
    } else if (member.type == MemberType::Torus) {
      // Radial extent of the section nodes about the axis normal to the best-fit axis plane.
      std::vector<Vec3> centroids;
      for (const auto& ring : member.rings) centroids.push_back(ringCentroid(x, ring));
      Vec3 c, n;
      fitPlane(centroids, &c, &n);
      double r_min = 1e300, r_max = 0.0;
      for (int i = member.first_node; i < member.first_node + member.num_nodes; ++i) {
        Vec3 d = x.col(i) - c;
        d -= d.dot(n) * n;
        r_min = std::min(r_min, d.norm());
        r_max = std::max(r_max, d.norm());
      }
      m.torus_outer_diameter_m = 2.0 * r_max;
      m.torus_inner_diameter_m = 2.0 * r_min;
      m.measure = m.torus_outer_diameter_m;
    } else {
      // Reflector = rings apex -> rim (the first half of the ring list, the rim included).
      const size_t num_reflector_rings = (member.rings.size() + 1) / 2;
      if (num_reflector_rings < 2) {
        out.push_back(m);
        continue;
      }
      const IndexList& rim = member.rings[num_reflector_rings - 1];
      std::vector<Vec3> rim_points;
      for (int i : rim) rim_points.push_back(x.col(i));
      Vec3 c, n;
      fitPlane(rim_points, &c, &n);
      const Vec3 apex = ringCentroid(x, member.rings.front());
      if ((apex - c).dot(n) < 0.0) n = -n;  // +n toward the reflector's vertex
      const MemberParams* params = nullptr;
      for (const auto& p : model.scenario.members) if (p.name == member.name) params = &p;
      const double f = params ? params->focal_length_m : 1.0;
      const double D = params ? params->aperture_m : 1.0;
      const double vertex_height = D * D / (16.0 * f);
      // Axial deviation from the design paraboloid z' = h_v - rho^2 / (4 f) (rim at z' = 0),
      // and the least-squares fit z' = alpha - beta rho^2 -> best-fit focal length 1 / (4 beta).
      double sum_sq = 0.0;
      int count = 0;
      Eigen::Matrix2d normal_matrix = Eigen::Matrix2d::Zero();
      Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
      for (size_t r = 0; r < num_reflector_rings; ++r) {
        for (int i : member.rings[r]) {
          const Vec3 d = x.col(i) - c;
          const double z = d.dot(n);
          const double rho2 = (d - z * n).squaredNorm();
          const double design = vertex_height - rho2 / (4.0 * f);
          sum_sq += (z - design) * (z - design);
          ++count;
          const Eigen::Vector2d row(1.0, -rho2);
          normal_matrix += row * row.transpose();
          rhs += row * z;
        }
      }
      m.lens_rms_error_m = count ? std::sqrt(sum_sq / count) : 0.0;
      const Eigen::Vector2d fit = normal_matrix.ldlt().solve(rhs);
      m.lens_best_fit_focal_length_m = fit(1) > 0.0 ? 1.0 / (4.0 * fit(1)) : std::numeric_limits<double>::infinity();
      double rim_sum = 0.0;
      for (const Vec3& q : rim_points) {
        const Vec3 d = q - c;
        rim_sum += (d - d.dot(n) * n).norm();
      }
      m.lens_rim_diameter_m = rim_points.empty() ? 0.0 : 2.0 * rim_sum / static_cast<double>(rim_points.size());
      m.measure = m.lens_rim_diameter_m;
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace core
}  // namespace inflatable_deployment
