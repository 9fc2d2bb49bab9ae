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
    strain(0, t) = maxEdgeGreenStrain(a, state.node_position, t);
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
