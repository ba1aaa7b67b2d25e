// Quad surfaces: classification from bare quads, generators, statistics,
// the VTK reader and writer.

#include <catch2/catch.hpp>

#include <hexflow/IO/read_quad_surface.h>
#include <hexflow/IO/write_quad_surface.h>
#include <hexflow/surface_generators.h>
#include <hexflow/surface_statistics.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace hexflow;

namespace {

std::string temp_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("hexflow_fairing_" + name)).string();
}

} // namespace

TEST_CASE("classify_quad_surface: a height field has four fixed corners and four border curves", "[fairing][surface]") {
  const Quad_surface s = make_height_field(5, 3, 1.0, [](double, double) { return 0.0; });
  CHECK(s.count(Vertex_class::fixed) == 4);
  CHECK(s.count(Vertex_class::curve) == 2 * (4 + 2));
  CHECK(s.count(Vertex_class::surface) == 4 * 2);
  REQUIRE(s.curves.size() == 4);
  for (const Curve& c : s.curves) {
    CHECK_FALSE(c.closed);
    CHECK(s.vertex_class[static_cast<std::size_t>(c.vertices.front())] == Vertex_class::fixed);
    CHECK(s.vertex_class[static_cast<std::size_t>(c.vertices.back())] == Vertex_class::fixed);
    CHECK(c.patches == std::vector<int>{0});
  }
  CHECK(check_quad_surface(s).empty());
}

TEST_CASE("classify_quad_surface: a cylinder's borders are closed curves, a sphere has none", "[fairing][surface]") {
  const Quad_surface c = make_cylinder(12, 4, 1.0, 2.0);
  REQUIRE(c.curves.size() == 2);
  for (const Curve& cv : c.curves) {
    CHECK(cv.closed);
    CHECK(cv.vertices.size() == 13);
    CHECK(cv.vertices.front() == cv.vertices.back());
  }
  CHECK(c.count(Vertex_class::fixed) == 0);
  const Quad_surface s = make_cube_sphere(4, 1.0);
  CHECK(s.curves.empty());
  CHECK(s.count(Vertex_class::surface) == s.points.size());
  CHECK(s.points.size() == 6 * 16 + 2);
}

TEST_CASE("classify_quad_surface: two patches meeting along a line, a T-junction is fixed", "[fairing][surface]") {
  // A 4 x 2 grid whose left half is patch 0 and right half patch 1: the
  // middle column is a curve between the two border curves.
  Quad_surface s = make_height_field(4, 2, 1.0, [](double, double) { return 0.0; });
  for (std::size_t i = 0; i < s.quads.size(); ++i) s.quads[i].patch = (i % 4) < 2 ? 0 : 1;
  s.patches.clear();
  Surface_classification_options corners;
  corners.fixed_vertices = {0, 4, 10, 14};
  const Surface_build_report r = classify_quad_surface(s, corners);
  REQUIRE(r.ok());
  CHECK(r.patches == 2);
  // Fixed: the 4 corners and the 2 ends of the middle column (three curve edges meet there).
  CHECK(r.fixed == 6);
  const Index middle = 1 * 5 + 2;  // (2, 1)
  CHECK(s.vertex_class[middle] == Vertex_class::curve);
  CHECK(s.vertex_class[2] == Vertex_class::fixed);
  CHECK(s.curves.size() == 7);
}

TEST_CASE("classify_quad_surface: bad quads are refused", "[fairing][surface]") {
  Quad_surface s = make_height_field(2, 2, 1.0, [](double, double) { return 0.0; });
  s.quads[1].vertices[2] = s.quads[1].vertices[0];
  Surface_build_report r = classify_quad_surface(s);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("quad 1") != std::string::npos);
  CHECK(s.vertex_class.empty());
  s = make_height_field(2, 2, 1.0, [](double, double) { return 0.0; });
  s.quads[0].vertices[0] = 99;
  CHECK(classify_quad_surface(s).message.find("out of range") != std::string::npos);
  CHECK_FALSE(check_quad_surface(s).empty());
}

TEST_CASE("surface statistics: area and enclosed volume of a voxel ball are exact", "[fairing][surface]") {
  const Quad_surface s = make_voxel_ball_surface(12, 5);
  const Surface_statistics st = compute_surface_statistics(s);
  // Count the cells directly.
  int cells = 0;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i) {
        const double x = i + 0.5 - 6, y = j + 0.5 - 6, z = k + 0.5 - 6;
        cells += std::sqrt(x * x + y * y + z * z) < 5;
      }
  CHECK(st.closed);
  CHECK(st.volume == Approx(cells).epsilon(1e-14));
  CHECK(st.area == Approx(static_cast<double>(s.quads.size())).epsilon(1e-14));
  CHECK(st.jacobian.min > 0);
  CHECK(st.jacobian.corners == 4 * s.quads.size());
  // An open surface is not closed; its volume is reported but flagged.
  CHECK_FALSE(compute_surface_statistics(make_cylinder(8, 2, 1, 1)).closed);
}

TEST_CASE("write_quad_surface / read_quad_surface: round trip, ASCII and BINARY", "[fairing][surface][io]") {
  Quad_surface s = make_height_field(4, 3, 0.5, [](double x, double y) { return 0.1 * x * y + 1.0 / 3.0; });
  for (std::size_t i = 0; i < s.quads.size(); ++i) s.quads[i].patch = static_cast<int>(i % 2);
  s.patches.clear();
  REQUIRE(classify_quad_surface(s).ok());
  s.patches[1].material = 4;
  s.patches[1].other_material = 7;
  for (bool binary : {false, true}) {
    CAPTURE(binary);
    const std::string f = temp_file(binary ? "rt_binary.vtk" : "rt_ascii.vtk");
    REQUIRE(write_quad_surface(f, s, binary).ok());
    Quad_surface t;
    const Quad_surface_IO_report r = read_quad_surface(f, t);
    REQUIRE(r.ok());
    CHECK(r.warnings.empty());
    CHECK(t.points == s.points);  // every point is on a quad: same numbering, exact coordinates
    REQUIRE(t.quads.size() == s.quads.size());
    for (std::size_t i = 0; i < s.quads.size(); ++i) {
      CHECK(t.quads[i].vertices == s.quads[i].vertices);
      CHECK(t.quads[i].patch == s.quads[i].patch);
    }
    REQUIRE(t.patches.size() == 2);
    CHECK(t.patches[1].material == 4);
    CHECK(t.patches[1].other_material == 7);
    REQUIRE(classify_quad_surface(t).ok());
    CHECK(t.vertex_class == s.vertex_class);
    std::remove(f.c_str());
  }
}

TEST_CASE("read_quad_surface: located errors, volume meshes and missing arrays", "[fairing][surface][io]") {
  Quad_surface t;
  Quad_surface_IO_report r = read_quad_surface(temp_file("does_not_exist.vtk"), t);
  CHECK(r.status == Status::io_error);
  const std::string f = temp_file("bad.vtk");
  {
    std::ofstream out(f);
    out << "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0\nCELLS 1 5\n4 0 1 2 7\nCELL_TYPES 1\n9\n";
  }
  r = read_quad_surface(f, t);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.line == 11);
  CHECK(r.message.find("out of range") != std::string::npos);
  {
    std::ofstream out(f);
    out << "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n";
  }
  r = read_quad_surface(f, t);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.volume_cells == 1);
  {
    std::ofstream out(f);
    out << "# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0\nCELLS 3 6\nOFFSETS vtktypeint64\n0 4 6\nCONNECTIVITY vtktypeint64\n"
           "0 1 2 3 0 1\nCELL_TYPES 2\n9\n3\n";
  }
  r = read_quad_surface(f, t);
  REQUIRE(r.ok());
  CHECK(t.quads.size() == 1);
  CHECK(r.skipped_cells == 1);
  CHECK(r.warnings.size() == 2);  // no patch array, one line cell skipped
  std::remove(f.c_str());
}
