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

NodeNeighbours::NodeNeighbours(const Triangles& triangles, int num_nodes) {
  const Eigen::Matrix2Xi edges = uniqueEdges(triangles);
  begin.assign(static_cast<size_t>(num_nodes) + 1, 0);
  for (int e = 0; e < edges.cols(); ++e) {
    ++begin[static_cast<size_t>(edges(0, e)) + 1];
    ++begin[static_cast<size_t>(edges(1, e)) + 1];
  }
  for (size_t n = 0; n < static_cast<size_t>(num_nodes); ++n) begin[n + 1] += begin[n];
  nodes.assign(static_cast<size_t>(begin.back()), 0);
  std::vector<int> fill(begin.begin(), begin.end() - 1);
  for (int e = 0; e < edges.cols(); ++e) {
    nodes[static_cast<size_t>(fill[static_cast<size_t>(edges(0, e))]++)] = edges(1, e);
    nodes[static_cast<size_t>(fill[static_cast<size_t>(edges(1, e))]++)] = edges(0, e);
  }
  for (size_t n = 0; n < static_cast<size_t>(num_nodes); ++n) {
    std::sort(nodes.begin() + begin[n], nodes.begin() + begin[n + 1]);
  }
}

bool NodeNeighbours::joined(int a, int b) const {
  return std::binary_search(nodes.begin() + begin[static_cast<size_t>(a)], nodes.begin() + begin[static_cast<size_t>(a) + 1], b);
}

}  // namespace core
}  // namespace inflatable_deployment
