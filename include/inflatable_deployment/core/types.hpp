#pragma once
/// @file types.hpp
/// Meaningful aliases shared by the whole ROS-free core. SI units everywhere.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace inflatable_deployment {
namespace core {

using Vec3 = Eigen::Vector3d;              ///< a point or a vector [m], [N], [m/s] ...
using Mat3 = Eigen::Matrix3d;
using Positions = Eigen::Matrix3Xd;        ///< node positions, 3 x num_nodes [m]
using Velocities = Eigen::Matrix3Xd;       ///< node velocities, 3 x num_nodes [m/s]
using Forces = Eigen::Matrix3Xd;           ///< nodal forces, 3 x num_nodes [N]
using Triangles = Eigen::Matrix3Xi;        ///< node indices, 3 x num_triangles, counter-clockwise seen from outside
using IndexList = std::vector<int>;        ///< a list of node (or triangle) indices

constexpr double kPi = 3.14159265358979323846;

inline double degToRad(double deg) { return deg * kPi / 180.0; }
inline double radToDeg(double rad) { return rad * 180.0 / kPi; }

/// Index of the first item whose `name` member equals `name`, or -1.
template <typename Items>
int indexByName(const Items& items, const std::string& name) {
  for (size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace core
}  // namespace inflatable_deployment
