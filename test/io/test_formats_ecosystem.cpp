// The simulation-ecosystem mesh formats: Abaqus .inp, VTK XML .vtu (ASCII
// and appended raw, plus base64 as other tools write it) and Exodus II:
// round trips, files in other tools' layouts, and malformed files.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

using namespace hexflow;
namespace fs = std::filesystem;

namespace {

struct Eco_temp {
  fs::path path;
  Eco_temp() {
    path = fs::temp_directory_path() / ("hexflow_test_eco_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~Eco_temp() { std::error_code ec; fs::remove_all(path, ec); }
};
std::string etmp(const std::string& name) {
  static Eco_temp t;
  return (t.path / name).string();
}
void put(const std::string& file, const std::string& s) { std::ofstream(file, std::ios::binary) << s; }

/// Two unit cubes side by side (materials -2 and 5) in scrambled material order, plus a third.
Hex_mesh_data sample() {
  Hex_mesh_data m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 4; ++i) m.points.push_back({{i * 0.1 + 1e-17, j * 1.0 / 3.0, k * 2.5}});
  auto id = [](int i, int j, int k) { return static_cast<Index>(i + 4 * (j + 2 * k)); };
  for (int i = 0; i < 3; ++i)
    m.hexes.push_back({{id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0), id(i, 0, 1), id(i + 1, 0, 1),
                        id(i + 1, 1, 1), id(i, 1, 1)}});
  m.materials = {5, -2, 5};
  return m;
}
void check_same(const Hex_mesh_data& a, const Hex_mesh_data& b) {
  CHECK(a.points == b.points);
  CHECK(a.hexes == b.hexes);
  CHECK(a.materials == b.materials);
}
Hex_mesh_data round_trip(const std::string& name, const IO_options& o = IO_options()) {
  const Hex_mesh_data m = sample();
  const IO_report w = write_hex_mesh(etmp(name), m, o);
  INFO(w.message);
  REQUIRE(w.ok());
  Hex_mesh_data b;
  const IO_report r = read_hex_mesh(etmp(name), b, o);
  INFO(r.message);
  REQUIRE(r.ok());
  return b;
}
std::string read_error(const std::string& file) {
  Hex_mesh_data m;
  const IO_report r = read_hex_mesh(file, m);
  REQUIRE_FALSE(r.ok());
  CHECK(m.hexes.empty());
  return r.message;
}

} // namespace

TEST_CASE("Abaqus .inp: round trip with EB<material> sets, negative materials, order kept", "[formats][inp]") {
  check_same(round_trip("a.inp"), sample());
  std::ifstream in(etmp("a.inp"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("*ELEMENT, TYPE=C3D8, ELSET=EB5"));
  CHECK_THAT(text, Catch::Contains("ELSET=EBm2"));
}

TEST_CASE("Abaqus .inp: automesh layout, *ELSET lists, continuation lines, failures", "[formats][inp]") {
  const std::string nodes = "** comment\n*HEADING\nmesh\n*NODE, NSET=ALLNODES\n";
  std::string n;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i)
        n += "  " + std::to_string(1 + i + 3 * (j + 2 * k)) + ",  " + std::to_string(i) + ".0e0, " + std::to_string(j) + ", " +
             std::to_string(k) + "\n";
  put(etmp("am.inp"), nodes + n + "*ELEMENT, TYPE=C3D8R, ELSET=EB3\n 1, 1, 2, 5, 4, 7, 8, 11, 10\n"
                      " 2, 2, 3, 6, 5,\n 8, 9, 12, 11\n*SOLID SECTION, ELSET=EB3, MATERIAL=steel\n1.0\n"
                      "*ELSET, ELSET=EB9\n2\n");
  Hex_mesh_data m;
  const IO_report r = read_hex_mesh(etmp("am.inp"), m);
  INFO(r.message);
  REQUIRE(r.ok());
  CHECK(m.hexes.size() == 2);
  CHECK(m.points.size() == 12);
  CHECK(m.materials == std::vector<int>{3, 9});
  CHECK(m.hexes[1] == Hex{{1, 2, 5, 4, 7, 8, 11, 10}});
  put(etmp("undef.inp"), nodes + n + "*ELEMENT, TYPE=C3D8\n1, 1, 2, 5, 4, 7, 8, 11, 99\n");
  CHECK_THAT(read_error(etmp("undef.inp")), Catch::Contains("undefined node 99"));
  put(etmp("tet.inp"), nodes + n + "*ELEMENT, TYPE=C3D4\n1, 1, 2, 5, 4\n");
  CHECK_THAT(read_error(etmp("tet.inp")), Catch::Contains("tet.inp:17: unsupported volume element type C3D4"));
  put(etmp("badnode.inp"), "*NODE\n1, 0, x, 0\n");
  CHECK_THAT(read_error(etmp("badnode.inp")), Catch::Contains("badnode.inp:2: node 1: bad coordinate 'x'"));
  put(etmp("short.inp"), nodes + n + "*ELEMENT, TYPE=C3D8\n1, 1, 2, 5\n");
  CHECK_THAT(read_error(etmp("short.inp")), Catch::Contains("incomplete element record"));
}

TEST_CASE("VTK XML .vtu: ASCII and appended raw round trips, base64 from other tools, failures", "[formats][vtu]") {
  check_same(round_trip("a.vtu"), sample());
  IO_options bin;
  bin.binary = true;
  check_same(round_trip("b.vtu", bin), sample());
  // base64 inline, UInt32 header (as meshio and ParaView write), voxel cells, a skipped quad
  auto b64 = [](const std::string& s) {
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string o;
    for (std::size_t i = 0; i < s.size(); i += 3) {
      std::uint32_t v = std::uint32_t(static_cast<unsigned char>(s[i])) << 16;
      if (i + 1 < s.size()) v |= std::uint32_t(static_cast<unsigned char>(s[i + 1])) << 8;
      if (i + 2 < s.size()) v |= static_cast<unsigned char>(s[i + 2]);
      o += a[(v >> 18) & 63];
      o += a[(v >> 12) & 63];
      o += i + 1 < s.size() ? a[(v >> 6) & 63] : '=';
      o += i + 2 < s.size() ? a[v & 63] : '=';
    }
    return o;
  };
  auto arr = [&](const void* p, std::uint32_t n) {
    std::string s(reinterpret_cast<const char*>(&n), 4);
    s.append(static_cast<const char*>(p), n);
    return b64(s);
  };
  const float pts[24] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
  const std::int64_t conn[12] = {0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 3, 2};
  const std::int64_t offs[2] = {8, 12};
  const std::uint8_t types[2] = {11, 9};
  const std::int32_t mats[2] = {4, 0};
  const std::string f = std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n") +
      "<UnstructuredGrid>\n<Piece NumberOfPoints=\"8\" NumberOfCells=\"2\">\n<Points>\n<DataArray type=\"Float32\" "
      "NumberOfComponents=\"3\" format=\"binary\">\n" + arr(pts, 96) + "\n</DataArray>\n</Points>\n<Cells>\n"
      "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">" + arr(conn, 96) + "</DataArray>\n"
      "<DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">" + arr(offs, 16) + "</DataArray>\n"
      "<DataArray type=\"UInt8\" Name=\"types\" format=\"binary\">" + arr(types, 2) + "</DataArray>\n</Cells>\n"
      "<CellData>\n<DataArray type=\"Int32\" Name=\"gmsh:physical\" format=\"binary\">" + arr(mats, 8) + "</DataArray>\n"
      "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  put(etmp("meshio.vtu"), f);
  Hex_mesh_data m;
  const IO_report r = read_hex_mesh(etmp("meshio.vtu"), m);
  INFO(r.message);
  REQUIRE(r.ok());
  CHECK(m.hexes.size() == 1);
  CHECK(m.hexes[0] == Hex{{0, 1, 3, 2, 4, 5, 7, 6}});  // voxel reordered into a hexahedron
  CHECK(m.materials == std::vector<int>{4});
  CHECK(r.warnings.size() == 1);
  // failures
  std::string bad = f;
  bad.replace(bad.find("NumberOfCells=\"2\""), 17, "NumberOfCells=\"3\"");
  put(etmp("count.vtu"), bad);
  CHECK_THAT(read_error(etmp("count.vtu")), Catch::Contains("wrong sizes"));
  put(etmp("tag.vtu"), "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n</Piece>\n");
  CHECK_THAT(read_error(etmp("tag.vtu")), Catch::Contains("tag.vtu:4: unexpected end tag </Piece>"));
  put(etmp("image.vtu"), "<VTKFile type=\"ImageData\"></VTKFile>");
  CHECK_THAT(read_error(etmp("image.vtu")), Catch::Contains("not a VTK UnstructuredGrid"));
}

TEST_CASE("Exodus II: one block per material, round trip, failures", "[formats][exodus]") {
  Hex_mesh_data m = sample();
  const IO_report w = write_hex_mesh(etmp("a.exo"), m);
  if (!w.ok() && w.message.find("not built in") != std::string::npos) {
    WARN("Exodus II support is not built in: " << w.message);
    return;
  }
  REQUIRE(w.ok());
  Hex_mesh_data b;
  const IO_report r = read_hex_mesh(etmp("a.exo"), b);
  INFO(r.message);
  REQUIRE(r.ok());
  check_same(b, m);
  CHECK(write_hex_mesh(etmp("b.e"), m).ok());
  put(etmp("bad.exo"), "not an exodus file");
  CHECK_THAT(read_error(etmp("bad.exo")), Catch::Contains("not an Exodus II file"));
  CHECK(read_hex_mesh(etmp("missing.exo"), b).status == Status::io_error);
  CHECK(write_hex_mesh(etmp("nofolder/x.exo"), m).status == Status::io_error);
}
