#pragma once
/// @file frame_writer.hpp
/// One configuration of a run as a file: VTK XML PolyData (.vtp, for ParaView) with the fields
/// pressure (gauge, per triangle) [Pa], strain (largest Green edge strain, per triangle) [-],
/// compartment (per triangle), member (per triangle) and velocity (per node) [m/s]; or DXF
/// 3DFACE entities, as the published system saved its configurations.

#include <string>

#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// Writes state.node_position with its fields to `path` (.vtp). Throws Error if it cannot.
void writeStateFrame(const Model& model, const State& state, const std::string& path);

/// Writes state.node_position as DXF 3DFACE entities (one layer per member) to `path`.
void writeStateDxf(const Model& model, const State& state, const std::string& path);

}  // namespace core
}  // namespace inflatable_deployment
