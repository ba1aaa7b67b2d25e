// File I/O (read_hex_mesh, write_hex_mesh, write_vtk_cells): round trips of
// every format and variant, hand-written files in the layouts other tools
// write (VTK 5.1 from meshio, Gmsh entity blocks, MEDIT and MFEM sections),
// and malformed files, each refused with the right line and a message that
// names the problem. Every file is generated here, in a temporary folder.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/IO/write_vtk_cells.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

using namespace hexflow;
namespace fs = std::filesystem;

namespace {

// --- test support -------------------------------------------------------------

/// The temporary folder of this test run, removed at exit.
struct Temp_folder {
  fs::path path;
  Temp_folder() {
    path = fs::temp_directory_path() / ("hexflow_test_io_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Temp_folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string temp(const std::string& name) {
  static Temp_folder folder;
  return (folder.path / name).string();
}

void write_file(const std::string& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary);
  f << content;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// 1-based number of the first line of `content` containing `marker`.
long line_of(const std::string& content, const std::string& marker) {
  const std::size_t at = content.find(marker);
  REQUIRE(at != std::string::npos);
  long line = 1;
  for (std::size_t i = 0; i < at; ++i)
    if (content[i] == '\n') ++line;
  return line;
}

/// Files in the temporary folder whose name contains `part`.
std::vector<std::string> files_containing(const std::string& part) {
  std::vector<std::string> r;
  for (const auto& e : fs::directory_iterator(fs::path(temp("x")).parent_path()))
    if (e.path().filename().string().find(part) != std::string::npos)
      r.push_back(e.path().filename().string());
  return r;
}

/// Three hexes in a row (x from 0 to 3), with coordinates that only a
/// full-precision writer keeps, and materials -1, 0, 7.
Hex_mesh_data sample_mesh() {
  Hex_mesh_data m;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 4; ++x)
        m.points.push_back({x + 1.0 / 3.0, y * 0.1 + 1e-17 * x, z * 2.0 / 7.0 - 12345.678901234567});
  m.points[5][0] = 1e-300;
  m.points[6][1] = -2.5e17;
  auto id = [](int x, int y, int z) { return Index(x + 4 * y + 8 * z); };
  for (int x = 0; x < 3; ++x)
    m.hexes.push_back({id(x, 0, 0), id(x + 1, 0, 0), id(x + 1, 1, 0), id(x, 1, 0), id(x, 0, 1),
                       id(x + 1, 0, 1), id(x + 1, 1, 1), id(x, 1, 1)});
  m.materials = {-1, 0, 7};
  return m;
}

void require_same(const Hex_mesh_data& a, const Hex_mesh_data& b) {
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) REQUIRE(a.points[i][k] == b.points[i][k]); // exact
  REQUIRE(a.hexes == b.hexes);
  REQUIRE(a.materials == b.materials);
}

Hex_mesh_data round_trip(const std::string& name, const IO_options& options = IO_options()) {
  const Hex_mesh_data m = sample_mesh();
  const std::string path = temp(name);
  IO_report w = write_hex_mesh(path, m, options);
  REQUIRE(w.status == Status::success);
  Hex_mesh_data r;
  IO_report rr = read_hex_mesh(path, r, options);
  INFO(rr.message);
  REQUIRE(rr.status == Status::success);
  require_same(m, r);
  return r;
}

/// Reads `content` written to `name`; the report.
IO_report read_text(const std::string& name, const std::string& content, Hex_mesh_data& mesh,
                    const IO_options& options = IO_options()) {
  const std::string path = temp(name);
  write_file(path, content);
  return read_hex_mesh(path, mesh, options);
}

/// Expects `content` to be refused as invalid input at `line`, with a
/// message containing `what`, and the mesh left empty.
void expect_error(const std::string& name, const std::string& content, long line, const std::string& what) {
  Hex_mesh_data m;
  m.points.push_back({1, 2, 3}); // must be cleared
  const IO_report r = read_text(name, content, m);
  INFO(r.message);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.line == line);
  CHECK(r.message.find(what) != std::string::npos);
  CHECK(r.message.find(name + ":" + std::to_string(line) + ": ") != std::string::npos);
  CHECK(m.points.empty());
  CHECK(m.hexes.empty());
  CHECK(m.materials.empty());
}

bool has_warning(const IO_report& r, const std::string& part) {
  for (const std::string& w : r.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

// Big-endian binary for hand-written VTK BINARY files.
template <class T>
std::string big_endian(T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::string s(b, sizeof(T));
  const std::uint16_t one = 1;
  if (*reinterpret_cast<const unsigned char*>(&one) == 1) std::reverse(s.begin(), s.end());
  return s;
}

// A unit cube (8 points) in VTK ASCII, with `cells_and_data` after POINTS.
const std::string cube_points =
    "POINTS 8 float\n"
    "0 0 0  1 0 0  1 1 0  0 1 0\n"
    "0 0 1  1 0 1  1 1 1  0 1 1\n";

std::string vtk_header(const char* version = "4.2", const char* format = "ASCII") {
  return std::string("# vtk DataFile Version ") + version + "\ntest\n" + format +
         "\nDATASET UNSTRUCTURED_GRID\n";
}

std::string one_cube_vtk(const std::string& cell_data = "") {
  return vtk_header() + cube_points + "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n" + cell_data;
}

} // namespace

// --- VTK ------------------------------------------------------------------------

TEST_CASE("vtk: round trip ascii keeps coordinates, connectivity and materials") {
  round_trip("rt_ascii.vtk");
  const std::string text = read_file(temp("rt_ascii.vtk"));
  CHECK(text.find("# vtk DataFile Version 4.2\n") == 0);
  CHECK(text.find("\nASCII\n") != std::string::npos);
  CHECK(text.find("POINTS 16 double\n") != std::string::npos);
  CHECK(text.find("CELLS 3 27\n") != std::string::npos);
  CHECK(text.find("CELL_DATA 3\nSCALARS material int 1\nLOOKUP_TABLE default\n-1\n0\n7\n") !=
        std::string::npos);
}

TEST_CASE("vtk: round trip binary keeps coordinates, connectivity and materials") {
  IO_options o;
  o.binary = true;
  round_trip("rt_binary.vtk", o);
  const std::string text = read_file(temp("rt_binary.vtk"));
  CHECK(text.find("\nBINARY\n") != std::string::npos);
  // Big-endian: the CELLS block starts with the int32 8 as 00 00 00 08.
  const std::size_t cells = text.find("CELLS 3 27\n");
  REQUIRE(cells != std::string::npos);
  CHECK(text.compare(cells + 11, 4, std::string("\0\0\0\x08", 4)) == 0);
}

TEST_CASE("vtk: round trip with a custom material array name") {
  IO_options o;
  o.material_array = "grain id"; // a blank: written as %20
  round_trip("rt_named.vtk", o);
  CHECK(read_file(temp("rt_named.vtk")).find("SCALARS grain%20id int 1") != std::string::npos);
}

TEST_CASE("vtk: reads the 5.1 OFFSETS/CONNECTIVITY layout written by meshio (ascii)") {
  // A quad (skipped) and two hexes; numbers wrapped arbitrarily; METADATA
  // blocks after arrays; materials in a FIELD array of type vtktypeint64.
  const std::string text = vtk_header("5.1") +
                           "POINTS 12 double\n"
                           "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
                           "0 0 2\n1 0\n2 1 1 2 0 1 2\n"
                           "METADATA\nINFORMATION 0\n\n"
                           "CELLS 4 20\nOFFSETS vtktypeint64\n0\n4\n12 20\n"
                           "CONNECTIVITY vtktypeint64\n0 1 2 3\n0 1 2 3 4 5 6 7\n4 5 6 7 8 9 10 11\n"
                           "METADATA\nINFORMATION 2\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n"
                           "NAME L2_NORM_FINITE_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n"
                           "CELL_TYPES 3\n9\n12\n12\n"
                           "CELL_DATA 3\nFIELD FieldData 2\n"
                           "other 1 3 double\n1.5 2.5 3.5\nMETADATA\nINFORMATION 0\n\n"
                           "gmsh:physical 1 3 vtktypeint64\n7 3 -2\n";
  Hex_mesh_data m;
  const IO_report r = read_text("meshio51.vtk", text, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.points.size() == 12);
  CHECK(m.points[11] == Point_3d{{0, 1, 2}});
  REQUIRE(m.hexes.size() == 2);
  CHECK(m.hexes[0] == Hex{{0, 1, 2, 3, 4, 5, 6, 7}});
  CHECK(m.hexes[1] == Hex{{4, 5, 6, 7, 8, 9, 10, 11}});
  CHECK(m.materials == std::vector<int>{3, -2}); // the quad's 7 is dropped with it
  CHECK(has_warning(r, "skipped 1 lower-dimensional cell"));
}

TEST_CASE("vtk: reads the 5.1 layout in binary (big-endian, int64 offsets)") {
  std::string points;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x)
        for (double c : {x + 0.1, y + 0.2, z + 0.3}) points += big_endian<double>(c);
  const std::int64_t conn[16] = {0, 1, 3, 2, 4, 5, 7, 6, 4, 5, 7, 6, 8, 9, 11, 10};
  std::string offsets =
      big_endian<std::int64_t>(0) + big_endian<std::int64_t>(8) + big_endian<std::int64_t>(16);
  std::string connectivity;
  for (std::int64_t v : conn) connectivity += big_endian<std::int64_t>(v);
  const std::string text = vtk_header("5.1", "BINARY") + "POINTS 12 double\n" + points +
                           "\nMETADATA\nINFORMATION 0\n\n"
                           "CELLS 3 16\nOFFSETS vtktypeint64\n" +
                           offsets + "\nCONNECTIVITY vtktypeint64\n" + connectivity + "\nCELL_TYPES 2\n" +
                           big_endian<std::int32_t>(12) + big_endian<std::int32_t>(12) +
                           "\nCELL_DATA 2\nFIELD FieldData 1\nCellEntityIds 1 2 int\n" +
                           big_endian<std::int32_t>(5) + big_endian<std::int32_t>(-6) + "\n";
  Hex_mesh_data m;
  const IO_report r = read_text("meshio51b.vtk", text, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.points.size() == 12);
  CHECK(m.points[3] == Point_3d{{1.1, 1.2, 0.3}});
  REQUIRE(m.hexes.size() == 2);
  CHECK(m.hexes[0] == Hex{{0, 1, 3, 2, 4, 5, 7, 6}});
  CHECK(m.hexes[1] == Hex{{4, 5, 7, 6, 8, 9, 11, 10}});
  CHECK(m.materials == std::vector<int>{5, -6});
}

TEST_CASE("vtk: the material array is options.material_array, else the first fallback name present") {
  const std::string data =
      "CELL_DATA 1\n"
      "SCALARS mat int 1\nLOOKUP_TABLE default\n4\n"
      "SCALARS MaterialId int\nLOOKUP_TABLE default\n5\n"
      "SCALARS zone float 1\nLOOKUP_TABLE default\n6.0\n"
      "SCALARS gmsh:physical long 1\n7\n"; // no LOOKUP_TABLE line
  const std::string text = one_cube_vtk(data);
  Hex_mesh_data m;
  IO_options o;

  // "material" absent: MaterialId comes before mat in the fallback list.
  IO_report r = read_text("fallback.vtk", text, m, o);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{5});
  CHECK(r.warnings.empty());

  o.material_array = "zone"; // a float array with integral values
  r = read_text("fallback.vtk", text, m, o);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{6});

  o.material_array = "mat";
  r = read_text("fallback.vtk", text, m, o);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{4});

  // Only the last fallbacks present.
  r = read_text("fallback2.vtk",
                one_cube_vtk("CELL_DATA 1\nSCALARS block_id int 1\nLOOKUP_TABLE default\n9\n"
                             "SCALARS medit:ref int 1\nLOOKUP_TABLE default\n8\n"),
                m);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{8});
  r = read_text("fallback3.vtk", one_cube_vtk("CELL_DATA 1\nFIELD FieldData 1\nblock_id 1 1 int\n9\n"), m);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{9});
  r = read_text("fallback4.vtk", one_cube_vtk("CELL_DATA 1\nSCALARS gmsh:physical double\n-3\n"), m);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{-3});
}

TEST_CASE("vtk: without a material array every material is 0, with a warning") {
  Hex_mesh_data m;
  const IO_report r = read_text(
      "nomat.vtk", one_cube_vtk("CELL_DATA 1\nSCALARS GLOBAL_ID int 1\nLOOKUP_TABLE default\n42\n"), m);
  REQUIRE(r.ok());
  CHECK(m.materials == std::vector<int>{0});
  CHECK(has_warning(r, "every material is 0"));
}

TEST_CASE("vtk: a float material array must hold integers") {
  const std::string text = one_cube_vtk("CELL_DATA 1\nSCALARS material float 1\nLOOKUP_TABLE default\n2.5\n");
  expect_error("float_material.vtk", text, line_of(text, "2.5"), "is not an integer");
}

TEST_CASE("vtk: voxels are converted to hexahedra") {
  // Voxel order: x fastest, then y, then z.
  const std::string text = vtk_header() + cube_points + "CELLS 1 9\n8 0 1 3 2 4 5 7 6\nCELL_TYPES 1\n11\n";
  Hex_mesh_data m;
  const IO_report r = read_text("voxel.vtk", text, m);
  REQUIRE(r.ok());
  REQUIRE(m.hexes.size() == 1);
  CHECK(m.hexes[0] == Hex{{0, 1, 2, 3, 4, 5, 6, 7}});
}

TEST_CASE("vtk: lower-dimensional cells are skipped with a warning, with their cell data") {
  // vertex, line, triangle, quad around the hex; POINT_DATA and other cell
  // arrays (VECTORS, FIELD, Mesquite-style SCALARS without count) skipped.
  const std::string text = vtk_header("3.0") + cube_points +
                           "CELLS 5 23\n1 0\n2 0 1\n3 0 1 2\n8 0 1 2 3 4 5 6 7\n4 0 1 2 3\n"
                           "CELL_TYPES 5\n1 3 5 12 9\n"
                           "POINT_DATA 8\nSCALARS fixed float\nLOOKUP_TABLE default\n1 1 1 1 0 0 0 0\n"
                           "VECTORS disp double\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
                           "CELL_DATA 5\nVECTORS v float\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
                           "FIELD FieldData 2\nnames 2 5 int\n1 2 3 4 5 6 7 8 9 10\n"
                           "material 1 5 int\n10 20 30 40 50\n";
  Hex_mesh_data m;
  const IO_report r = read_text("mixed.vtk", text, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.hexes.size() == 1);
  CHECK(m.hexes[0] == Hex{{0, 1, 2, 3, 4, 5, 6, 7}});
  CHECK(m.materials == std::vector<int>{40}); // the hex is cell 3
  CHECK(has_warning(r, "skipped 4 lower-dimensional cells"));
}

// --- MEDIT ------------------------------------------------------------------------

TEST_CASE("medit: round trip keeps coordinates, connectivity and materials") {
  round_trip("rt.mesh");
  const std::string text = read_file(temp("rt.mesh"));
  CHECK(text.find("MeshVersionFormatted 2\n") == 0);
  CHECK(text.find("Hexahedra\n3\n1 2 6 5 9 10 14 13 -1\n") != std::string::npos); // 1-based, ref = material
}

TEST_CASE("medit: other sections are skipped, comments ignored, keywords case-insensitive") {
  const std::string text =
      "# written by hand\nMeshVersionFormatted 1\nDimension\n3\n"
      "Vertices 8 # count on the keyword's line\n"
      "0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n0 0 1 2\n1 0 1 2\n1 1 1 2\n0 1 1 2\n"
      "Edges\n1\n1 2 0\nTriangles\n2\n1 2 3 5\n1 3 4 5\n"
      "Quadrilaterals\n1\n1 2 3 4 6\nCorners\n2\n1 2\nRidges 1\n1\nRequiredVertices\n1 3\n"
      "Normals\n1\n0 0 1\nNormalAtVertices\n1\n1 1\n"
      "HEXAHEDRA\n1\n1 2 3 4 5 6 7 8 42\nEnd\n";
  Hex_mesh_data m;
  const IO_report r = read_text("sections.mesh", text, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.points.size() == 8);
  CHECK(m.points[6] == Point_3d{{1, 1, 1}});
  REQUIRE(m.hexes.size() == 1);
  CHECK(m.hexes[0] == Hex{{0, 1, 2, 3, 4, 5, 6, 7}});
  CHECK(m.materials == std::vector<int>{42});
  CHECK(has_warning(r, "skipped 4 lower-dimensional cells (1 Edges, 2 Triangles, 1 Quadrilaterals)"));
}

TEST_CASE("medit: tetrahedra are refused") {
  const std::string text =
      "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
      "Tetrahedra\n1\n1 2 3 4 1\nEnd\n";
  expect_error("tet.mesh", text, line_of(text, "Tetrahedra"), "Tetrahedra are not supported");
}

TEST_CASE("medit: a vertex index out of range is refused") {
  const std::string text =
      "MeshVersionFormatted 2\nDimension 3\nVertices\n8\n0 0 0 0\n1 0 0 0\n1 1 0 0\n0 1 0 0\n"
      "0 0 1 0\n1 0 1 0\n1 1 1 0\n0 1 1 0\nHexahedra\n1\n1 2 3 4 5 6 7 9 1\nEnd\n";
  expect_error("range.mesh", text, line_of(text, "1 2 3 4 5 6 7 9"), "vertex 9 out of range [1, 8]");
}

// --- MFEM -------------------------------------------------------------------------

namespace {
const std::string mfem_two_hexes =
    "MFEM mesh v1.3\n\n# geometry 5 = cube\n\ndimension\n3\n\nelements\n3\n"
    "1 5 0 1 4 3 6 7 10 9\n"
    "4 3 0 1 4 3\n" // a square among the elements: skipped
    "2 5 1 2 5 4 7 8 11 10\n\n"
    "attribute_sets\n2\n\"Left part\" 1 1\n\"Both\" 2 1 2\n\n"
    "boundary\n2\n1 3 0 3 9 6\n2 3 2 5 11 8\n\n"
    "bdr_attribute_sets\n0\n\n"
    "vertices\n12\n3\n"
    "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n"
    "0 0 1\n1 0 1\n2 0 1\n0 1 1\n1 1 1\n2 1 1\n";
} // namespace

TEST_CASE("mfem: reads hexes with attributes as materials (read only)") {
  Hex_mesh_data m;
  const IO_report r = read_text("two.mesh", mfem_two_hexes, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.points.size() == 12);
  CHECK(m.points[11] == Point_3d{{2, 1, 1}});
  REQUIRE(m.hexes.size() == 2);
  CHECK(m.hexes[0] == Hex{{0, 1, 4, 3, 6, 7, 10, 9}}); // MFEM's cube order is VTK's
  CHECK(m.hexes[1] == Hex{{1, 2, 5, 4, 7, 8, 11, 10}});
  CHECK(m.materials == std::vector<int>{1, 2});
  CHECK(has_warning(r, "skipped 1 lower-dimensional cell (1 squares)"));

  // Version 1.0 has no attribute sets.
  std::string v10 = mfem_two_hexes;
  v10.replace(0, 14, "MFEM mesh v1.0");
  v10.erase(v10.find("attribute_sets"), v10.find("boundary") - v10.find("attribute_sets"));
  v10.erase(v10.find("bdr_attribute_sets"), v10.find("vertices") - v10.find("bdr_attribute_sets"));
  Hex_mesh_data m10;
  REQUIRE(read_text("two10.mesh", v10, m10).ok());
  CHECK(m10.hexes == m.hexes);
  CHECK(m10.points == m.points);
  CHECK(m10.materials == m.materials);
}

TEST_CASE("mfem: curved meshes, tetrahedra and bad vertex indices are refused") {
  std::string curved = mfem_two_hexes.substr(0, mfem_two_hexes.find("vertices")) +
                       "vertices\n12\n\nnodes\nFiniteElementSpace\nFiniteElementCollection: H1_3D_P2\n";
  expect_error("curved.mesh", curved, line_of(curved, "nodes"), "curved MFEM meshes are not supported");

  std::string tet = mfem_two_hexes;
  tet.replace(tet.find("2 5 1 2 5 4 7 8 11 10"), 21, "2 4 1 2 5 4");
  expect_error("tet_mfem.mesh", tet, line_of(tet, "2 4 1 2 5 4"), "element 2 is a tetrahedron");

  std::string range = mfem_two_hexes;
  range.replace(range.find("2 5 1 2 5 4 7 8 11 10"), 21, "2 5 1 2 5 4 7 8 12 10");
  expect_error("range_mfem.mesh", range, line_of(range, "2 5 1 2 5 4 7 8 12 10"),
               "vertex index 12 out of range [0, 12)");
}

// --- Gmsh -------------------------------------------------------------------------

TEST_CASE("gmsh: round trip 4.1 keeps coordinates, connectivity and materials") {
  round_trip("rt41.msh");
  const std::string text = read_file(temp("rt41.msh"));
  CHECK(text.find("$MeshFormat\n4.1 0 8\n") == 0);
  // Materials -1, 0, 7 shifted by 2 to positive tags, named for the way back.
  CHECK(text.find("3 1 \"hexflow:material=-1\"\n3 2 \"hexflow:material=0\"\n3 9 \"hexflow:material=7\"\n") !=
        std::string::npos);
}

TEST_CASE("gmsh: round trip 2.2 keeps coordinates, connectivity and materials") {
  IO_options o;
  o.gmsh_version = 22;
  round_trip("rt22.msh", o);
  const std::string text = read_file(temp("rt22.msh"));
  CHECK(text.find("$MeshFormat\n2.2 0 8\n") == 0);
  CHECK(text.find("\n1 5 2 1 1 1 2 6 5 9 10 14 13\n") != std::string::npos);
}

TEST_CASE("gmsh: positive materials are written unchanged as physical and entity tags") {
  Hex_mesh_data m = sample_mesh();
  m.materials = {3, 1, 3};
  const std::string path = temp("positive.msh");
  REQUIRE(write_hex_mesh(path, m).ok());
  const std::string text = read_file(path);
  CHECK(text.find("\n3 3 5 2\n1 1 2 6 5 9 10 14 13\n3 3 4 8 7 11 12 16 15\n") != std::string::npos);
  CHECK(text.find("\n3 1 5 1\n2 2 3 7 6 10 11 15 14\n") != std::string::npos);
  Hex_mesh_data r;
  REQUIRE(read_hex_mesh(path, r).ok());
  require_same(m, r); // hexes back in element-tag order
}

TEST_CASE("gmsh: reads 2.2 with sparse node tags, skipped lower elements and physical/elementary tags") {
  const std::string text =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
      "$PhysicalNames\n1\n3 5 \"grain five\"\n$EndPhysicalNames\n"
      "$Nodes\n12\n"
      "10 0 0 0\n20 1 0 0\n30 1 1 0\n40 0 1 0\n50 0 0 1\n60 1 0 1\n70 1 1 1\n80 0 1 1\n"
      "1000000007 0 0 2\n90 1 0 2\n100 1 1 2\n110 0 1 2\n$EndNodes\n"
      "$Elements\n5\n"
      "1 15 2 0 1 10\n"
      "2 1 2 0 1 10 20\n"
      "3 3 2 0 1 10 20 30 40\n"
      "4 5 2 5 1 10 20 30 40 50 60 70 80\n"
      "5 5 3 0 9 1 50 60 70 80 1000000007 90 100 110\n"
      "$EndElements\n$Comments\nanything $here\n$EndComments\n";
  Hex_mesh_data m;
  const IO_report r = read_text("sparse22.msh", text, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.points.size() == 12);
  CHECK(m.points[8] == Point_3d{{0, 0, 2}});
  REQUIRE(m.hexes.size() == 2);
  CHECK(m.hexes[0] == Hex{{0, 1, 2, 3, 4, 5, 6, 7}});
  CHECK(m.hexes[1] == Hex{{4, 5, 6, 7, 8, 9, 10, 11}});
  CHECK(m.materials == std::vector<int>{5, 9}); // physical 5; physical 0 -> elementary 9
  CHECK(has_warning(r, "skipped 3 lower-dimensional cells"));
}

TEST_CASE("gmsh: reads 4.1 entities, node blocks with sparse tags and parametric nodes") {
  const std::string text =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"
      "$Entities\n1 0 1 2\n"
      "1 0 0 0 0\n"
      "1 0 0 0 1 1 0 1 11 0\n"
      "7 0 0 0 1 1 1 1 21 1 1\n"
      "8 0 0 1 1 1 2 0 1 -1\n"
      "$EndEntities\n"
      "$Nodes\n3 12 1 500\n"
      "0 1 0 1\n500\n0 0 0\n"
      "2 1 1 3\n2\n3\n4\n1 0 0 0.5 0\n1 1 0 0.5 0.5\n0 1 0 0 0.5\n"
      "3 7 0 8\n105\n106\n107\n108\n109\n110\n111\n112\n"
      "0 0 1\n1 0 1\n1 1 1\n0 1 1\n0 0 2\n1 0 2\n1 1 2\n0 1 2\n"
      "$EndNodes\n"
      "$Elements\n3 4 1 12\n"
      "2 1 3 2\n1 500 2 3 4\n2 500 3 4 2\n"
      "3 8 5 1\n12 105 106 107 108 109 110 111 112\n"
      "3 7 5 1\n3 500 2 3 4 105 106 107 108\n"
      "$EndElements\n";
  Hex_mesh_data m;
  const IO_report r = read_text("entities41.msh", text, m);
  INFO(r.message);
  REQUIRE(r.ok());
  REQUIRE(m.points.size() == 12);
  CHECK(m.points[1] == Point_3d{{1, 0, 0}});
  CHECK(m.points[4] == Point_3d{{0, 0, 1}});
  REQUIRE(m.hexes.size() == 2);
  // In element-tag order: tag 3 (entity 7, physical 21), then tag 12 (entity 8, no physical).
  CHECK(m.hexes[0] == Hex{{0, 1, 2, 3, 4, 5, 6, 7}});
  CHECK(m.hexes[1] == Hex{{4, 5, 6, 7, 8, 9, 10, 11}});
  CHECK(m.materials == std::vector<int>{21, 8});
  CHECK(has_warning(r, "skipped 2 lower-dimensional cells (2 of Gmsh type 3)"));
}

TEST_CASE("gmsh: binary files, tetrahedra and second-order hexahedra are refused") {
  expect_error("binary.msh", "$MeshFormat\n4.1 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n", 2,
               "binary Gmsh files are not supported");
  const std::string head =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n"
      "$EndNodes\n$Elements\n2\n1 2 2 1 1 1 2 3\n";
  const std::string tet = head + "2 4 2 1 1 1 2 3 4\n$EndElements\n";
  expect_error("tet.msh", tet, line_of(tet, "2 4 2"), "element 2 is a tetrahedron (Gmsh type 4)");
  const std::string hex20 = head + "2 17 2 1 1 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4\n$EndElements\n";
  expect_error("hex20.msh", hex20, line_of(hex20, "2 17 2"), "second-order hexahedron");
  const std::string unknown_node = head + "2 5 2 1 1 1 2 3 4 1 2 3 5\n$EndElements\n";
  expect_error("nonode.msh", unknown_node, line_of(unknown_node, "2 5 2"), "node tag 5 does not exist");
}

// --- malformed files --------------------------------------------------------------

TEST_CASE("errors: a truncated file names the end of the file and its last line") {
  std::string text = vtk_header() + "POINTS 2 double\n0.000000 0.000000 0.000000\n1.000000 0.0";
  expect_error("truncated.vtk", text, 7,
               "unexpected end of file (expected z coordinate of point 1 (POINTS 2))");

  const std::string mesh =
      "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0.000000 0.000000 0.000000 0\n1.0";
  expect_error("truncated.mesh", mesh, 6, "unexpected end of file (expected y coordinate of vertex 2");

  const std::string msh =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0.000000 0.000000 0.000000\n2 1 0";
  expect_error("truncated.msh", msh, 7, "unexpected end of file (expected a coordinate of node 2)");

  // Cut so short that the counts themselves cannot fit: refused at the count.
  text = one_cube_vtk();
  text = text.substr(0, text.find("5 6 7"));
  expect_error("truncated2.vtk", text, line_of(text, "CELLS"),
               "CELLS size 9 is more than the rest of the file can hold (12 bytes): a wrong count or a "
               "truncated file");
}

TEST_CASE("errors: a wrong point count") {
  // POINTS 9 but 8 points: CELLS is found where the 9th x is expected.
  std::string text = one_cube_vtk();
  text.replace(text.find("POINTS 8"), 8, "POINTS 9");
  expect_error("points9.vtk", text, line_of(text, "CELLS"),
               "expected x coordinate of point 8 (POINTS 9), found 'CELLS'");
  // POINTS 7 but 8 points: a number where a keyword is expected.
  text = one_cube_vtk();
  text.replace(text.find("POINTS 8"), 8, "POINTS 7");
  expect_error(
      "points7.vtk", text, line_of(text, "0 1 1\n"),
      "found the number '0' where a VTK keyword was expected (more values than the last count announced?)");
  // Gmsh: more nodes than the count.
  const std::string msh = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n2 1 0 0\n$EndNodes\n";
  expect_error("nodes.msh", msh, 7, "expected $EndNodes after 1 nodes");
}

TEST_CASE("errors: a wrong cell count") {
  std::string text = one_cube_vtk("CELL_DATA 1\nSCALARS material int 1\nLOOKUP_TABLE default\n1\n");
  text.replace(text.find("CELLS 1 9"), 9, "CELLS 2 18");
  expect_error("cells2.vtk", text, line_of(text, "CELL_TYPES"),
               "expected the vertex count of cell 1 (CELLS 2), found 'CELL_TYPES'");
  text = one_cube_vtk();
  text.replace(text.find("CELLS 1 9"), 9, "CELLS 1 10");
  expect_error("cellsize.vtk", text, line_of(text, "CELLS 1 10"), "CELLS size 10 differs from the 9 values");
  text = one_cube_vtk("CELL_DATA 1\nSCALARS material int 1\nLOOKUP_TABLE default\n1\n");
  text.replace(text.find("CELLS 1 9"), 9, "CELLS 3 10"); // no room left for cells 1 and 2
  expect_error("cells3.vtk", text, line_of(text, "8 0 1 2"),
               "cell 0: vertex count 8 overruns the CELLS size 10");
  text = one_cube_vtk();
  text.replace(text.find("CELL_TYPES 1"), 12, "CELL_TYPES 2");
  expect_error("types2.vtk", text, line_of(text, "CELL_TYPES"),
               "CELL_TYPES count 2 differs from the 1 cells");
  text = one_cube_vtk("CELL_DATA 2\n");
  expect_error("celldata2.vtk", text, line_of(text, "CELL_DATA"), "CELL_DATA count 2 differs");
}

TEST_CASE("errors: a tetrahedron among the cells names the cell and its line") {
  const std::string text =
      vtk_header() + cube_points + "CELLS 2 14\n8 0 1 2 3 4 5 6 7\n4 0 1 2 4\nCELL_TYPES 2\n12\n10\n";
  expect_error("tet.vtk", text, line_of(text, "10\n"), "cell 1 is a tetrahedron (VTK type 10)");
  const std::string wedge = vtk_header() + cube_points + "CELLS 1 7\n6 0 1 2 4 5 6\nCELL_TYPES 1\n13\n";
  expect_error("wedge.vtk", wedge, line_of(wedge, "13\n"), "cell 0 is a wedge");
  const std::string seven = vtk_header() + cube_points + "CELLS 1 8\n7 0 1 2 3 4 5 6\nCELL_TYPES 1\n12\n";
  expect_error("hex7.vtk", seven, line_of(seven, "12\n"), "with 7 vertices instead of 8");
}

TEST_CASE("errors: text where a number is expected") {
  std::string text = one_cube_vtk();
  text.replace(text.find("1 1 0"), 1, "one");
  expect_error("text.vtk", text, 6, "expected x coordinate of point 2 (POINTS 8), found 'one'");
  text = one_cube_vtk();
  text.replace(text.find("8 0 1 2 3"), 9, "8 0 1 2 x");
  expect_error("text2.vtk", text, line_of(text, "8 0 1 2 x"), "expected vertex 3 of cell 0, found 'x'");
  const std::string mesh = "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 zero 0\nEnd\n";
  expect_error("text.mesh", mesh, 5, "expected z coordinate of vertex 1 (Vertices 1), found 'zero'");
}

TEST_CASE("errors: a vertex index out of range") {
  std::string text = one_cube_vtk();
  text.replace(text.find("8 0 1 2 3 4 5 6 7"), 17, "8 0 1 2 3 4 5 6 8");
  expect_error("range.vtk", text, line_of(text, "8 0 1 2 3 4 5 6 8"),
               "cell 0: vertex index 8 out of range [0, 8)");
  text = one_cube_vtk();
  text.replace(text.find("8 0 1 2 3 4 5 6 7"), 17, "8 0 1 2 3 4 5 6 -1");
  expect_error("negative.vtk", text, line_of(text, "-1"), "vertex index -1 out of range");
}

TEST_CASE("errors: a header count of 10^12 points fails fast, without allocating") {
  const auto start = std::chrono::steady_clock::now();
  std::string text = one_cube_vtk();
  text.replace(text.find("POINTS 8"), 8, "POINTS 1000000000000");
  expect_error("huge.vtk", text, line_of(text, "POINTS"),
               "POINTS count 1000000000000 is more than the rest of the file can hold");
  const std::string mesh = "MeshVersionFormatted 2\nDimension 3\nVertices\n1000000000000\n0 0 0 0\n";
  expect_error("huge.mesh", mesh, 4,
               "Vertices count 1000000000000 is more than the rest of the file can hold");
  const std::string msh = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1000000000000 1 1000000000000\n";
  expect_error("huge.msh", msh, 5, "$Nodes count 1000000000000 is more than the rest of the file can hold");
  const std::string cells =
      vtk_header() + cube_points + "CELLS 1000000000000 9000000000000\n8 0 1 2 3 4 5 6 7\n";
  expect_error("hugecells.vtk", cells, line_of(cells, "CELLS"),
               "CELLS count 1000000000000 is more than the rest of the file can hold");
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
}

TEST_CASE("errors: a missing file is an io_error, an unknown extension invalid input") {
  Hex_mesh_data m;
  IO_report r = read_hex_mesh(temp("does_not_exist.vtk"), m);
  CHECK(r.status == Status::io_error);
  CHECK(r.message.find("cannot open") != std::string::npos);
  CHECK(r.line == 0);

  write_file(temp("mesh.stl"), "solid x\n");
  r = read_hex_mesh(temp("mesh.stl"), m);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("unknown file extension '.stl'") != std::string::npos);
  r = write_hex_mesh(temp("out.stl"), sample_mesh());
  CHECK(r.status == Status::invalid_input);
  CHECK(!fs::exists(temp("out.stl")));

  // The extension is case-insensitive.
  write_file(temp("UPPER.VTK"), one_cube_vtk());
  r = read_hex_mesh(temp("UPPER.VTK"), m);
  CHECK(r.ok());
  CHECK(m.hexes.size() == 1);
}

TEST_CASE("errors: not the expected format") {
  expect_error("notvtk.vtk", "solid cube\nfacet\n", 1, "not a VTK legacy file");
  expect_error("grid.vtk",
               vtk_header().replace(vtk_header().find("UNSTRUCTURED_GRID"), 17, "STRUCTURED_POINTS"), 4,
               "unsupported dataset type 'STRUCTURED_POINTS'");
  expect_error("version.msh", "$MeshFormat\n4.0 0 8\n$EndMeshFormat\n", 2, "MSH 4.0 is not supported");
  expect_error("nc.mesh", "MFEM NC mesh v1.0\n", 1, "unsupported MFEM format");
}

// --- writing ------------------------------------------------------------------------

TEST_CASE("write: into a folder that does not exist returns io_error and leaves nothing") {
  const std::string folder = temp("no_such_folder");
  for (const char* name : {"/out.vtk", "/out.mesh", "/out.msh"}) {
    const IO_report r = write_hex_mesh(folder + name, sample_mesh());
    CHECK(r.status == Status::io_error);
    CHECK(r.message.find("cannot create") != std::string::npos);
  }
  CHECK(!fs::exists(folder));
  Vtk_cells c;
  CHECK(write_vtk_cells(folder + "/cells.vtk", c).status == Status::io_error);
  CHECK(!fs::exists(folder));
}

TEST_CASE("write: bad data over an existing file keeps the old file intact") {
  for (const char* name : {"keep.vtk", "keep.mesh", "keep.msh"}) {
    const std::string path = temp(name);
    write_file(path, "old content\n");
    Hex_mesh_data bad = sample_mesh();
    bad.materials.pop_back(); // 3 hexes, 2 materials
    IO_report r = write_hex_mesh(path, bad);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("3 hexes but 2 materials") != std::string::npos);
    CHECK(read_file(path) == "old content\n");

    bad = sample_mesh();
    bad.hexes[1][4] = 16; // 16 points
    r = write_hex_mesh(path, bad);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("hex 1: vertex index 16 out of range") != std::string::npos);
    CHECK(read_file(path) == "old content\n");
  }
  CHECK(files_containing(".tmp.").empty());
}

TEST_CASE("write: an empty mesh round-trips in every format, with a warning on reading") {
  for (const char* name : {"empty.vtk", "empty.mesh", "empty.msh"}) {
    for (int version : {41, 22}) {
      IO_options o;
      o.gmsh_version = version;
      REQUIRE(write_hex_mesh(temp(name), Hex_mesh_data(), o).ok());
      Hex_mesh_data m;
      const IO_report r = read_hex_mesh(temp(name), m);
      INFO(name << ": " << r.message);
      CHECK(r.ok());
      CHECK(m.points.empty());
      CHECK(m.hexes.empty());
      CHECK(has_warning(r, "no hexahedron"));
    }
  }
  // Points without hexes.
  Hex_mesh_data points_only;
  points_only.points = {{{1, 2, 3}}, {{4, 5, 6}}};
  for (const char* name : {"points.vtk", "points.mesh", "points.msh"}) {
    REQUIRE(write_hex_mesh(temp(name), points_only).ok());
    Hex_mesh_data m;
    REQUIRE(read_hex_mesh(temp(name), m).ok());
    CHECK(m.points == points_only.points);
  }
}

TEST_CASE("write: a successful write replaces the file and leaves no temporary") {
  const std::string path = temp("replace.vtk");
  write_file(path, "old content\n");
  REQUIRE(write_hex_mesh(path, sample_mesh()).ok());
  CHECK(read_file(path).find("# vtk DataFile Version 4.2") == 0);
  CHECK(files_containing(".tmp.").empty());
}

TEST_CASE("write: write_vtk_cells writes mixed cells with int and real data") {
  Vtk_cells c;
  c.points = {{{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}},
              {{0, 0, 1}}, {{1, 0, 1}}, {{1, 1, 1}}, {{0, 1, 1}}};
  c.add_cell(9, {0, 1, 2, 3});
  c.add_cell(3, {0, 4});
  c.add_cell(12, {0, 1, 2, 3, 4, 5, 6, 7});
  c.cell_int_data = {{"material", {4, 5, 6}}};
  c.cell_real_data = {{"quality", {0.5, 0.25, 1.0 / 3.0}}};
  c.point_int_data = {{"fixed", {1, 0, 0, 0, 0, 0, 0, 1}}};
  c.point_real_data = {{"dist", {0, 1, 2, 3, 4, 5, 6, 0.1}}};
  for (bool binary : {false, true}) {
    const std::string path = temp(binary ? "cells_b.vtk" : "cells_a.vtk");
    REQUIRE(write_vtk_cells(path, c, binary).ok());
    const std::string text = read_file(path);
    CHECK(text.find("CELLS 3 17\n") != std::string::npos);
    CHECK(text.find("CELL_DATA 3\nSCALARS material int 1\n") != std::string::npos);
    CHECK(text.find("SCALARS quality double 1\n") != std::string::npos);
    CHECK(text.find("POINT_DATA 8\nSCALARS fixed int 1\n") != std::string::npos);
    if (!binary) CHECK(text.find("0.3333333333333333\n") != std::string::npos);
    // Our reader keeps the hex, skips the quad and the line, and finds the material.
    Hex_mesh_data m;
    const IO_report r = read_hex_mesh(path, m);
    INFO(r.message);
    REQUIRE(r.ok());
    CHECK(m.hexes == std::vector<Hex>{Hex{{0, 1, 2, 3, 4, 5, 6, 7}}});
    CHECK(m.materials == std::vector<int>{6});
    CHECK(has_warning(r, "skipped 2 lower-dimensional cells"));
  }
}

TEST_CASE("write: write_vtk_cells checks every array size first") {
  const std::string path = temp("cells_bad.vtk");
  write_file(path, "old content\n");
  Vtk_cells c;
  c.points = {{{0, 0, 0}}, {{1, 0, 0}}};
  c.add_cell(3, {0, 1});
  c.cell_real_data = {{"quality", {0.5, 0.25}}};
  IO_report r = write_vtk_cells(path, c);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("cell array 'quality' has 2 values for 1 cells") != std::string::npos);
  c.cell_real_data.clear();
  c.point_int_data = {{"fixed", {1}}};
  r = write_vtk_cells(path, c);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("point array 'fixed' has 1 values for 2 points") != std::string::npos);
  c.point_int_data.clear();
  c.connectivity[1] = 2;
  r = write_vtk_cells(path, c);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("cell 0: vertex index 2 out of range [0, 2)") != std::string::npos);
  c.connectivity[1] = 1;
  c.cell_types.push_back(1); // a type without offsets
  r = write_vtk_cells(path, c);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("offsets has 2 entries for 2 cells") != std::string::npos);
  CHECK(read_file(path) == "old content\n");
}

TEST_CASE("vtk: POINTS declared float are read in single precision", "[io]") {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / "hexflow_test_float_points.vtk";
  {
    std::ofstream o(p);
    o << "# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n"
         "0.1 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1.3\n"
         "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n";
  }
  hexflow::Hex_mesh_data m;
  REQUIRE(hexflow::read_hex_mesh(p.string(), m).ok());
  CHECK(m.points[0][0] == static_cast<double>(0.1f));
  CHECK(m.points[0][0] != 0.1);
  CHECK(m.points[7][2] == static_cast<double>(1.3f));
  std::filesystem::remove(p);
}
