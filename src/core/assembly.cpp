#include "inflatable_deployment/core/assembly.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace inflatable_deployment {
namespace core {

int Assembly::compartmentIndex(const std::string& name) const { return indexByName(compartments, name); }
int Assembly::hingeIndex(const std::string& name) const { return indexByName(hinges, name); }
int Assembly::memberIndex(const std::string& name) const { return indexByName(members, name); }

Vec3 ringCentroid(const Positions& x, const IndexList& ring) {
  Vec3 c = Vec3::Zero();
  for (int node : ring) c += x.col(node);
  return ring.empty() ? c : Vec3(c / static_cast<double>(ring.size()));
}

double maxEdgeGreenStrain(const Assembly& assembly, const Positions& x, int triangle) {
  double worst = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const int i = assembly.triangles(k, triangle), j = assembly.triangles((k + 1) % 3, triangle);
    const double rest2 = (assembly.unstressed.col(i) - assembly.unstressed.col(j)).squaredNorm();
    const double current2 = (x.col(i) - x.col(j)).squaredNorm();
    worst = std::max(worst, (current2 - rest2) / (2.0 * rest2));
  }
  return worst;
}

Eigen::Matrix2Xi uniqueEdges(const Triangles& triangles) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<size_t>(triangles.cols()) * 3);
  for (int t = 0; t < triangles.cols(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(k, t);
      const int b = triangles((k + 1) % 3, t);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Eigen::Matrix2Xi out(2, static_cast<int>(edges.size()));
  for (size_t e = 0; e < edges.size(); ++e) {
    out(0, static_cast<int>(e)) = edges[e].first;
    out(1, static_cast<int>(e)) = edges[e].second;
  }
  return out;
}

}  // namespace core
}  // namespace inflatable_deployment
