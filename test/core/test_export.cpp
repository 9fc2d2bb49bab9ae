// VTK XML PolyData, PVD and DXF writers: files parse back with the right counts.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/output/dxf.hpp"
#include "inflatable_deployment/core/output/vtk.hpp"
#include "member_fixtures.hpp"

using namespace inflatable_deployment::core;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

/// Reads NumberOfPoints / NumberOfPolys and counts the numbers inside the Points and
/// connectivity arrays.
void expectVtpCounts(const std::string& text, int points, int polys) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("NumberOfPoints=\"(\\d+)\"")));
  EXPECT_EQ(std::stoi(m[1]), points);
  ASSERT_TRUE(std::regex_search(text, m, std::regex("NumberOfPolys=\"(\\d+)\"")));
  EXPECT_EQ(std::stoi(m[1]), polys);
  auto numbersIn = [&](const std::string& open_tag) {
    size_t start = text.find(open_tag);
    if (open_tag[0] == '<') start = text.find("<DataArray", start);  // an element: its first array
    const size_t a = text.find('>', start) + 1;
    const size_t b = text.find("</DataArray>", a);
    std::istringstream in(text.substr(a, b - a));
    double v;
    int n = 0;
    while (in >> v) ++n;
    return n;
  };
  EXPECT_EQ(numbersIn("<Points>"), 3 * points);
  EXPECT_EQ(numbersIn("Name=\"connectivity\""), 3 * polys);
  EXPECT_EQ(numbersIn("Name=\"offsets\""), polys);
  EXPECT_NE(text.find("</VTKFile>"), std::string::npos);
}

/// A fresh directory unique to this process and call (mkdtemp), removed when the test ends.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "idp_test_export_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    path = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

Scenario tubeScenario() { return member_fixtures::singleMemberScenario(member_fixtures::validationTube(), "export"); }

}  // namespace

TEST(Export, VtpWithFieldsAndPvd) {
  const TempDir temp;
  const fs::path& dir = temp.path;
  Positions x(3, 4);
  x << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  Triangles t(3, 4);
  t << 0, 0, 0, 1, 2, 1, 3, 2, 1, 3, 2, 3;
  output::VtkField speed{"speed", Eigen::MatrixXd::Constant(1, 4, 2.5)};
  output::VtkField velocity{"velocity", Eigen::MatrixXd::Zero(3, 4)};
  output::VtkField pressure{"pressure", Eigen::MatrixXd::Constant(1, 4, 100.0)};
  output::writeVtp((dir / "tet.vtp").string(), x, t, {speed, velocity}, {pressure});
  const std::string text = slurp(dir / "tet.vtp");
  expectVtpCounts(text, 4, 4);
  EXPECT_NE(text.find("Name=\"speed\" NumberOfComponents=\"1\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"velocity\" NumberOfComponents=\"3\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"pressure\""), std::string::npos);
  output::writePvd((dir / "run.pvd").string(), {{0.0, "tet.vtp"}, {0.5, "tet.vtp"}});
  const std::string pvd = slurp(dir / "run.pvd");
  EXPECT_EQ(countOf(pvd, "<DataSet "), 2);
  EXPECT_NE(pvd.find("timestep=\"0.5\""), std::string::npos);
  EXPECT_THROW(output::writeVtp((dir / "missing" / "x.vtp").string(), x, t), Error);
}

TEST(Export, DxfFaces) {
  const TempDir temp;
  const fs::path& dir = temp.path;
  Positions x(3, 3);
  x << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  Triangles t(3, 1);
  t << 0, 1, 2;
  output::writeDxf((dir / "one.dxf").string(), x, t, {"membrane"});
  const std::string text = slurp(dir / "one.dxf");
  EXPECT_EQ(text.rfind("0\nSECTION\n2\nENTITIES\n", 0), 0u);
  EXPECT_EQ(countOf(text, "\n3DFACE\n"), 1);
  EXPECT_NE(text.find("8\nmembrane\n"), std::string::npos);
  // Group codes 10..13 / 20..23 / 30..33, fourth corner = third.
  for (const char* code : {"\n13\n0\n23\n1\n33\n0\n", "\n12\n0\n22\n1\n32\n0\n"}) EXPECT_NE(text.find(code), std::string::npos);
  const std::string tail = "\n0\nENDSEC\n0\nEOF\n";
  EXPECT_EQ(text.substr(text.size() - tail.size()), tail);
}

TEST(Export, ExportConfigurationsCreatesDirectory) {
  const TempDir temp;
  const fs::path dir = temp.path / "cfg" / "nested";  // two levels that do not exist yet
  ASSERT_FALSE(fs::exists(dir.parent_path()));
  const Assembly a = buildAssembly(tubeScenario());
  output::exportConfigurations(a, dir.string());
  for (const char* name : {"unstressed.vtp", "folded.vtp"}) {
    const std::string text = slurp(dir / name);
    expectVtpCounts(text, a.numNodes(), a.numTriangles());
    EXPECT_NE(text.find("Name=\"member\""), std::string::npos);
    EXPECT_NE(text.find("Name=\"compartment\""), std::string::npos);
  }
  for (const char* name : {"unstressed.dxf", "folded.dxf"}) {
    const std::string text = slurp(dir / name);
    EXPECT_EQ(countOf(text, "\n3DFACE\n"), a.numTriangles());
    EXPECT_NE(text.find("0\nEOF\n"), std::string::npos);
  }
}
