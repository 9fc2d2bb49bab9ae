#include "inflatable_deployment/core/output/dxf.hpp"

#include <fstream>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {
namespace output {

void writeDxf(const std::string& path, const Positions& points, const Triangles& triangles,
              const std::vector<std::string>& layer_names) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write '" + path + "'");
  out.precision(12);
  out << "0\nSECTION\n2\nENTITIES\n";
  for (int t = 0; t < triangles.cols(); ++t) {
    const std::string layer = static_cast<size_t>(t) < layer_names.size() ? layer_names[static_cast<size_t>(t)] : "0";
    out << "0\n3DFACE\n8\n" << layer << "\n";
    // Corners 0..3 (group codes 10/20/30 + k); the fourth repeats the third.
    for (int k = 0; k < 4; ++k) {
      const int node = triangles(k < 3 ? k : 2, t);
      out << 10 + k << "\n" << points(0, node) << "\n" << 20 + k << "\n" << points(1, node) << "\n" << 30 + k << "\n"
          << points(2, node) << "\n";
    }
  }
  out << "0\nENDSEC\n0\nEOF\n";
  if (!out) throw Error("error while writing '" + path + "'");
}

void writeAssemblyDxf(const std::string& path, const Assembly& as, const Positions& x) {
  std::vector<std::string> layers(static_cast<size_t>(as.numTriangles()));
  for (int t = 0; t < as.numTriangles(); ++t) layers[static_cast<size_t>(t)] = as.members[static_cast<size_t>(as.triangle_member(t))].name;
  writeDxf(path, x, as.triangles, layers);
}

}  // namespace output
}  // namespace core
}  // namespace inflatable_deployment
