#include <catch2/catch.hpp>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/quality.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/internal/lcc_hex_darts.h>

#include <cmath>
#include <limits>

using namespace hexflow;

namespace {

Hex_mesh_data unit_hex() {
  Hex_mesh_data m;
  m.points = {{{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}}, {{0, 0, 1}}, {{1, 0, 1}}, {{1, 1, 1}}, {{0, 1, 1}}};
  m.hexes = {{{0, 1, 2, 3, 4, 5, 6, 7}}};
  m.materials = {3};
  return m;
}

std::size_t free3_darts(const Lcc& lcc) {
  std::size_t n = 0;
  for (auto d = lcc.darts().begin(); d != lcc.darts().end(); ++d) n += lcc.is_free<3>(d);
  return n;
}

} // namespace

TEST_CASE("lcc tables: darts of a hexahedron match the VTK corners", "[core]") {
  const auto& t = internal::lcc_hex_tables();
  // Every directed edge of the hex appears exactly once, and only hex edges.
  int edges = 0;
  for (int u = 0; u < 8; ++u)
    for (int v = 0; v < 8; ++v) edges += t.dart_of_edge[u][v] >= 0;
  CHECK(edges == 24);
  for (const auto& e : internal::hex_edges) {
    CHECK(t.dart_of_edge[e[0]][e[1]] >= 0);
    CHECK(t.dart_of_edge[e[1]][e[0]] >= 0);
  }
  CHECK(t.faces_inward);  // measured on CGAL 5.5: face cycles run clockwise seen from outside
}

TEST_CASE("build: a single hex keeps its points, material and ordering", "[core]") {
  Segmented_hex_mesh mesh;
  const Build_report r = build_segmented_hex_mesh(unit_hex(), mesh);
  REQUIRE(r.ok());
  CHECK(mesh.lcc().is_valid());
  CHECK(mesh.lcc().number_of_darts() == 24);
  CHECK(free3_darts(mesh.lcc()) == 24);
  CHECK(r.free_faces == 6);
  CHECK(r.interior_faces == 0);
  const Hex_mesh_data back = to_hex_mesh_data(mesh);
  CHECK(back.points == unit_hex().points);
  CHECK(back.hexes == unit_hex().hexes);
  CHECK(back.materials == std::vector<int>{3});
  CHECK(mesh.materials() == std::vector<int>{3});
}

TEST_CASE("build: a grid is 3-sewn across every shared face", "[core]") {
  const Hex_mesh_data grid = make_grid(4, 3, 2, [](const Point_3d&, Index i, Index, Index) { return int(i % 2); });
  Segmented_hex_mesh mesh;
  const Build_report r = build_segmented_hex_mesh(grid, mesh);
  REQUIRE(r.ok());
  CHECK(mesh.lcc().is_valid());
  // interior faces: (nx-1)ny nz + nx(ny-1)nz + nx ny(nz-1)
  CHECK(r.interior_faces == 3 * 3 * 2 + 4 * 2 * 2 + 4 * 3 * 1);
  CHECK(r.free_faces == 2 * (4 * 3 + 3 * 2 + 4 * 2));
  CHECK(free3_darts(mesh.lcc()) == 4 * r.free_faces);
  CHECK(mesh.lcc().number_of_darts() == 24 * 24);
  // beta3 glues darts of the same edge with opposite directions.
  for (auto d = mesh.lcc().darts().begin(); d != mesh.lcc().darts().end(); ++d) {
    if (mesh.lcc().is_free<3>(d)) continue;
    auto e = mesh.lcc().beta<3>(d);
    CHECK(mesh.vertex_id(e) == mesh.vertex_id(mesh.lcc().beta<1>(d)));
    CHECK(mesh.vertex_id(mesh.lcc().beta<1>(e)) == mesh.vertex_id(d));
  }
  const Hex_mesh_data back = to_hex_mesh_data(mesh);
  CHECK(back.hexes == grid.hexes);
  CHECK(back.points == grid.points);
  CHECK(back.materials == grid.materials);
  CHECK(mesh.materials() == std::vector<int>{0, 1});
}

TEST_CASE("build: unused vertices are dropped and counted", "[core]") {
  Hex_mesh_data m = unit_hex();
  m.points.insert(m.points.begin(), Point_3d{{9, 9, 9}});
  m.points.push_back({{std::nan(""), 0, 0}});  // unused, so not an error
  for (Index& v : m.hexes[0]) ++v;
  Segmented_hex_mesh mesh;
  const Build_report r = build_segmented_hex_mesh(m, mesh);
  REQUIRE(r.ok());
  CHECK(r.unused_vertices_dropped == 2);
  CHECK(r.vertices == 8);
  REQUIRE(r.warnings.size() == 1);
  CHECK(to_hex_mesh_data(mesh).points == unit_hex().points);
}

TEST_CASE("build: bad input is refused with the element named", "[core]") {
  Segmented_hex_mesh mesh;
  SECTION("vertex index out of range") {
    Hex_mesh_data m = unit_hex();
    m.hexes[0][5] = 8;
    const Build_report r = build_segmented_hex_mesh(m, mesh);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.element == 0);
    CHECK_THAT(r.message, Catch::Contains("hex 0") && Catch::Contains("corner 5") && Catch::Contains("out of range"));
  }
  SECTION("repeated vertex") {
    Hex_mesh_data m = unit_hex();
    m.hexes[0][6] = 1;
    const Build_report r = build_segmented_hex_mesh(m, mesh);
    CHECK(r.status == Status::invalid_input);
    CHECK_THAT(r.message, Catch::Contains("hex 0") && Catch::Contains("vertex 1 is repeated"));
  }
  SECTION("NaN and infinite coordinates") {
    Hex_mesh_data m = unit_hex();
    m.points[6][1] = std::nan("");
    Build_report r = build_segmented_hex_mesh(m, mesh);
    CHECK(r.status == Status::invalid_input);
    CHECK_THAT(r.message, Catch::Contains("vertex 6") && Catch::Contains("NaN"));
    m.points[6][1] = std::numeric_limits<double>::infinity();
    r = build_segmented_hex_mesh(m, mesh);
    CHECK_THAT(r.message, Catch::Contains("vertex 6") && Catch::Contains("infinite"));
  }
  SECTION("materials and hexes differ in number") {
    Hex_mesh_data m = unit_hex();
    m.materials.push_back(1);
    CHECK(build_segmented_hex_mesh(m, mesh).status == Status::invalid_input);
  }
  SECTION("a face shared by three hexes") {
    // Three hexes on the face z = 1 of the unit hex: above, and two more
    // sharing the same top face from different apexes.
    Hex_mesh_data m = make_grid(1, 1, 2, [](const Point_3d&, Index, Index, Index) { return 0; });
    const Index base = static_cast<Index>(m.points.size());
    for (int c = 0; c < 4; ++c) {
      Point_3d p = m.points[static_cast<std::size_t>(m.hexes[1][4 + c])];
      p[2] += 5;
      m.points.push_back(p);
    }
    Hex third = m.hexes[1];
    for (int c = 0; c < 4; ++c) third[4 + c] = base + c;  // same bottom face as hex 1
    m.hexes.push_back(third);
    m.materials.push_back(0);
    const Build_report r = build_segmented_hex_mesh(m, mesh);
    CHECK(r.status == Status::invalid_input);
    CHECK_THAT(r.message, Catch::Contains("three or more hexes") && Catch::Contains("non-conforming"));
  }
  SECTION("a duplicated hex: neighbours with the same face orientation") {
    Hex_mesh_data m = unit_hex();
    m.hexes.push_back(m.hexes[0]);
    m.materials.push_back(1);
    const Build_report r = build_segmented_hex_mesh(m, mesh);
    CHECK(r.status == Status::invalid_input);
    CHECK_THAT(r.message, Catch::Contains("same orientation"));
  }
  CHECK(mesh.number_of_hexes() == 0);
  CHECK(mesh.lcc().number_of_darts() == 0);
}

TEST_CASE("build: a mirrored hex is refused, or reoriented on request", "[core]") {
  Hex_mesh_data m = make_grid(2, 1, 1, [](const Point_3d&, Index i, Index, Index) { return int(i); });
  std::swap(m.hexes[1][1], m.hexes[1][3]);  // bottom clockwise
  std::swap(m.hexes[1][5], m.hexes[1][7]);  // top clockwise: all 8 corners negative
  Segmented_hex_mesh mesh;
  Build_report r = build_segmented_hex_mesh(m, mesh);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.element == 1);
  CHECK_THAT(r.message, Catch::Contains("hex 1") && Catch::Contains("all eight corner Jacobians are negative"));
  Build_options o;
  o.reorient_inverted_hexes = true;
  r = build_segmented_hex_mesh(m, mesh, o);
  REQUIRE(r.ok());
  CHECK(r.reoriented_hexes == 1);
  CHECK(r.warnings.size() == 1);
  CHECK(mesh.lcc().is_valid());
  CHECK(r.interior_faces == 1);
}

TEST_CASE("build: a mirrored hex without neighbours, or a mirrored component, is mis-ordered", "[core]") {
  Segmented_hex_mesh mesh;
  Hex_mesh_data one = unit_hex();
  std::swap(one.hexes[0][0], one.hexes[0][4]);
  std::swap(one.hexes[0][1], one.hexes[0][5]);
  std::swap(one.hexes[0][2], one.hexes[0][6]);
  std::swap(one.hexes[0][3], one.hexes[0][7]);
  Build_report r = build_segmented_hex_mesh(one, mesh);
  CHECK(r.status == Status::invalid_input);
  CHECK_THAT(r.message, Catch::Contains("hex 0") && Catch::Contains("no neighbour"));

  Hex_mesh_data grid = make_grid(3, 2, 2, [](const Point_3d&, Index, Index, Index) { return 0; });
  for (Hex& h : grid.hexes) { std::swap(h[1], h[3]); std::swap(h[5], h[7]); }
  r = build_segmented_hex_mesh(grid, mesh);
  CHECK(r.status == Status::invalid_input);
  CHECK_THAT(r.message, Catch::Contains("all 12 hexes of its connected component"));
  Build_options o;
  o.reorient_inverted_hexes = true;
  r = build_segmented_hex_mesh(grid, mesh, o);
  REQUIRE(r.ok());
  CHECK(r.reoriented_hexes == 12);
  CHECK(mesh.lcc().is_valid());
  for (const Hex& h : to_hex_mesh_data(mesh).hexes) {
    std::array<Point_3d, 8> x;
    for (int c = 0; c < 8; ++c) x[c] = grid.points[static_cast<std::size_t>(h[c])];
    for (double j : hex_corner_metrics(x).jacobian) CHECK(j > 0);
  }
}

TEST_CASE("build: a genuinely inverted hex of a consistent mesh is kept (input of the untangler)", "[core]") {
  // 3x3x3 grid; the centre hex's bottom and top vertices swap places: it is
  // turned inside out (all 8 corners negative) but ordered like its neighbours.
  Hex_mesh_data g = make_grid(3, 3, 3, [](const Point_3d&, Index, Index, Index) { return 0; });
  const Hex centre = g.hexes[13];
  for (int c = 0; c < 4; ++c) std::swap(g.points[static_cast<std::size_t>(centre[c])][2], g.points[static_cast<std::size_t>(centre[c + 4])][2]);
  std::array<Point_3d, 8> x;
  for (int c = 0; c < 8; ++c) x[c] = g.points[static_cast<std::size_t>(centre[c])];
  for (double j : hex_corner_metrics(x).jacobian) REQUIRE(j < 0);
  Segmented_hex_mesh mesh;
  const Build_report r = build_segmented_hex_mesh(g, mesh);
  REQUIRE(r.ok());
  CHECK(r.reoriented_hexes == 0);
  CHECK(mesh.lcc().is_valid());
  CHECK(to_hex_mesh_data(mesh).hexes[13] == centre);
}

TEST_CASE("build: 1000 hexes at scale 1e-8 and 1e8 sew the same way", "[core]") {
  for (double s : {1e-8, 1.0, 1e8}) {
    const Hex_mesh_data g = make_grid(10, 10, 10, [](const Point_3d&, Index, Index, Index) { return 0; }, {{s, s, s}});
    Segmented_hex_mesh mesh;
    const Build_report r = build_segmented_hex_mesh(g, mesh);
    REQUIRE(r.ok());
    CHECK(r.interior_faces == 2700);
    CHECK(r.free_faces == 600);
  }
}
