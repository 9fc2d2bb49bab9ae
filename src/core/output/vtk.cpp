#include "inflatable_deployment/core/output/vtk.hpp"

#include <filesystem>
#include <fstream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/output/dxf.hpp"

namespace inflatable_deployment {
namespace core {
namespace output {

namespace {
std::ofstream openOrThrow(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write '" + path + "'");
  out.precision(12);
  return out;
}

void writeFields(std::ofstream& out, const std::vector<VtkField>& fields) {
  for (const auto& f : fields) {
    out << "        <DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\"" << f.values.rows()
        << "\" format=\"ascii\">\n";
    for (int c = 0; c < f.values.cols(); ++c) {
      out << "         ";
      for (int r = 0; r < f.values.rows(); ++r) out << ' ' << f.values(r, c);
      out << '\n';
    }
    out << "        </DataArray>\n";
  }
}
}  // namespace

void writeVtp(const std::string& path, const Positions& points, const Triangles& triangles,
              const std::vector<VtkField>& point_data, const std::vector<VtkField>& cell_data) {
  std::ofstream out = openOrThrow(path);
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <PolyData>\n"
      << "    <Piece NumberOfPoints=\"" << points.cols() << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
      << "NumberOfStrips=\"0\" NumberOfPolys=\"" << triangles.cols() << "\">\n";
  out << "      <PointData>\n";
  writeFields(out, point_data);
  out << "      </PointData>\n      <CellData>\n";
  writeFields(out, cell_data);
  out << "      </CellData>\n";
  out << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int i = 0; i < points.cols(); ++i) out << "          " << points(0, i) << ' ' << points(1, i) << ' ' << points(2, i) << '\n';
  out << "        </DataArray>\n      </Points>\n      <Polys>\n";
  out << "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (int t = 0; t < triangles.cols(); ++t) out << "          " << triangles(0, t) << ' ' << triangles(1, t) << ' ' << triangles(2, t) << '\n';
  out << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (int t = 0; t < triangles.cols(); ++t) out << "          " << 3 * (t + 1) << '\n';
  out << "        </DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  if (!out) throw Error("error while writing '" + path + "'");
}

void writePvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  std::ofstream out = openOrThrow(path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
  for (const auto& e : entries) {
    out << "    <DataSet timestep=\"" << e.time_s << "\" group=\"\" part=\"0\" file=\"" << e.file << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  if (!out) throw Error("error while writing '" + path + "'");
}

void writeAssemblyVtp(const std::string& path, const Assembly& as, const Positions& x) {
  VtkField member{"member", Eigen::MatrixXd(1, as.numTriangles())};
  VtkField compartment{"compartment", Eigen::MatrixXd(1, as.numTriangles())};
  for (int t = 0; t < as.numTriangles(); ++t) {
    member.values(0, t) = as.triangle_member(t);
    compartment.values(0, t) = as.triangle_compartment(t);
  }
  writeVtp(path, x, as.triangles, {}, {member, compartment});
}

void exportConfigurations(const Assembly& as, const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw Error("cannot create directory '" + directory + "': " + ec.message());
  const std::filesystem::path dir(directory);
  writeAssemblyVtp((dir / "unstressed.vtp").string(), as, as.unstressed);
  writeAssemblyVtp((dir / "folded.vtp").string(), as, as.folded);
  writeAssemblyDxf((dir / "unstressed.dxf").string(), as, as.unstressed);
  writeAssemblyDxf((dir / "folded.dxf").string(), as, as.folded);
}

}  // namespace output
}  // namespace core
}  // namespace inflatable_deployment
