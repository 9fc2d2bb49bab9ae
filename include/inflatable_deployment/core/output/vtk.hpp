#pragma once
/// @file vtk.hpp
/// VTK XML PolyData (.vtp, ASCII) of a triangle mesh with optional named point/cell fields, and
/// the .pvd index of a time series (ParaView). Throws core::Error if a file cannot be written.

#include <string>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace output {

/// A named field: values is num_components x num_points (or x num_cells); 1 = scalar, 3 = vector.
struct VtkField {
  std::string name;
  Eigen::MatrixXd values;
};

/// Writes points (3 x n) and triangles (3 x m) as a .vtp file.
void writeVtp(const std::string& path, const Positions& points, const Triangles& triangles,
              const std::vector<VtkField>& point_data = {}, const std::vector<VtkField>& cell_data = {});

/// One entry of a .pvd series.
struct PvdEntry {
  double time_s = 0.0;
  std::string file;   ///< path of the .vtp, relative to the .pvd's directory
};
/// Writes the .pvd collection index.
void writePvd(const std::string& path, const std::vector<PvdEntry>& entries);

/// Writes the assembly at configuration x with cell fields "member" and "compartment".
void writeAssemblyVtp(const std::string& path, const Assembly& assembly, const Positions& x);

/// Writes unstressed.vtp, folded.vtp, unstressed.dxf and folded.dxf into `directory`
/// (created, with parents, if missing). Entry point of `deploy_sim --export-only`.
void exportConfigurations(const Assembly& assembly, const std::string& directory);

}  // namespace output
}  // namespace core
}  // namespace inflatable_deployment
