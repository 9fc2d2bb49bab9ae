#include "inflatable_deployment/core/output/frame_writer.hpp"

#include <algorithm>

#include "inflatable_deployment/core/output/dxf.hpp"
#include "inflatable_deployment/core/output/vtk.hpp"

namespace inflatable_deployment {
namespace core {

void writeStateFrame(const Model& model, const State& state, const std::string& path) {
  const Assembly& a = model.assembly;
  const int num_triangles = a.numTriangles();
  const double ambient = model.scenario.gas.ambient_pressure_pa;
  // Cell fields: gauge pressure of the triangle's compartment [Pa], largest Green edge strain
  // [-], compartment and member indices; point field: velocity [m/s].
  Eigen::MatrixXd pressure(1, num_triangles), strain(1, num_triangles), compartment(1, num_triangles), member(1, num_triangles);
  for (int t = 0; t < num_triangles; ++t) {
    const int c = a.triangle_compartment(t);
    pressure(0, t) = (c >= 0 && c < static_cast<int>(state.compartment_pressure.size()))
                         ? state.compartment_pressure[static_cast<size_t>(c)] - ambient
                         : 0.0;
    double worst = -1e300;
    for (int k = 0; k < 3; ++k) {
      const int i = a.triangles(k, t), j = a.triangles((k + 1) % 3, t);
      const double rest2 = (a.unstressed.col(i) - a.unstressed.col(j)).squaredNorm();
      const double cur2 = (state.node_position.col(i) - state.node_position.col(j)).squaredNorm();
      worst = std::max(worst, (cur2 - rest2) / (2.0 * rest2));
    }
    strain(0, t) = worst;
    compartment(0, t) = c;
    member(0, t) = a.triangle_member(t);
  }
  output::writeVtp(path, state.node_position, a.triangles, {{"velocity", state.node_velocity}},
                   {{"pressure", pressure}, {"strain", strain}, {"compartment", compartment}, {"member", member}});
}

void writeStateDxf(const Model& model, const State& state, const std::string& path) {
  output::writeAssemblyDxf(path, model.assembly, state.node_position);
}

}  // namespace core
}  // namespace inflatable_deployment
