#pragma once
/// @file dxf.hpp
/// Minimal ASCII DXF (R12 style): an ENTITIES section of 3DFACE entities (one per triangle,
/// fourth corner = third), terminated by EOF. Readable by AutoCAD, LibreCAD, ezdxf, ParaView.

#include <string>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace output {

/// Writes one 3DFACE per triangle; layer_names (optional, one per triangle) name the layers
/// (default "0"). Throws core::Error if the file cannot be written.
void writeDxf(const std::string& path, const Positions& points, const Triangles& triangles,
              const std::vector<std::string>& layer_names = {});

/// The assembly at configuration x, one layer per member.
void writeAssemblyDxf(const std::string& path, const Assembly& assembly, const Positions& x);

}  // namespace output
}  // namespace core
}  // namespace inflatable_deployment
