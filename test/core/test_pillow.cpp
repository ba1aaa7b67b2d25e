#include <catch2/catch.hpp>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/doublets.h>
#include <hexflow/generators.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/internal/lcc_hex_darts.h>
#include <hexflow/pillow.h>
#include <hexflow/quality.h>

#include "corner_pairs.h"

#include <cmath>
#include <map>

using namespace hexflow;

namespace {

struct Pillowed {
  Segmented_hex_mesh mesh;
  Boundary_data boundary;
  Pillow_report report;
  Decomposition_report before;
  std::map<int, double> volume_before;
};

std::map<int, double> volumes(const Hex_mesh_data& d) {
  std::map<int, double> v;
  for (std::size_t h = 0; h < d.hexes.size(); ++h) v[d.materials[h]] += hex_volume(hex_points(d, static_cast<Index>(h)));
  return v;
}

std::unique_ptr<Pillowed> run(const Hex_mesh_data& data, Pillow_parameters p = {}) {
  auto r = std::make_unique<Pillowed>();
  REQUIRE(build_segmented_hex_mesh(data, r->mesh).ok());
  r->before = decompose_boundary(r->mesh, r->boundary, p.decomposition);
  r->volume_before = volumes(data);
  r->report = pillow(r->mesh, r->boundary, p);
  return r;
}

/// What every pillowed mesh must satisfy.
void check_valid(const Pillowed& r) {
  REQUIRE(r.report.ok());
  CHECK(r.mesh.lcc().is_valid());
  const Hex_mesh_data d = to_hex_mesh_data(r.mesh);
  // The map rebuilt from its own arrays: conforming, every cell a hex.
  Segmented_hex_mesh again;
  CHECK(build_segmented_hex_mesh(d, again).ok());
  CHECK(r.report.new_hexes == r.report.outer_layer_quads);
  // Materials and their volumes are kept.
  const auto v = volumes(d);
  REQUIRE(v.size() == r.volume_before.size());
  for (const auto& [m, vol] : r.volume_before) CHECK(v.at(m) == Approx(vol).epsilon(1e-12));
  // The decomposition handed back is the mesh's.
  Boundary_data fresh;
  REQUIRE(decompose_boundary(r.mesh, fresh).ok());
  CHECK(fresh.vertex_class == r.boundary.vertex_class);
  CHECK(fresh.patches.size() == r.boundary.patches.size());
  // No two faces share two edges at a vertex (their hexes would be flat there).
  CHECK(hexflow_test::locked_corner_pairs(d) == 0);
}

double min_jacobian(const Hex_mesh_data& d, std::size_t from) {
  double m = 1e300;
  for (std::size_t h = from; h < d.hexes.size(); ++h)
    for (double j : hex_corner_metrics(hex_points(d, static_cast<Index>(h))).jacobian) m = std::min(m, j);
  return m;
}

} // namespace

TEST_CASE("pillow: a single cube component (Fig. 3): every hex keeps at most one boundary face", "[core][pillow]") {
  Pillow_parameters p;
  p.selection = Pillow_selection::all;
  auto r = run(make_grid(3, 3, 3, [](const Point_3d&, Index, Index, Index) { return 0; }), p);
  check_valid(*r);
  CHECK(r->report.outer_layer_quads == 54);
  CHECK(r->report.new_hexes == 54);
  CHECK(r->report.new_vertices == 56);
  CHECK(r->mesh.number_of_hexes() == 27 + 54);
  CHECK(r->mesh.number_of_vertices() == 64 + 56);
  CHECK(count_doublets(r->mesh.number_of_hexes(), r->boundary).hexes_with_two_boundary_faces == 0);
  CHECK(r->report.min_scaled_jacobian_new_hexes > 0.5);
  CHECK(r->report.offset_reductions == 0);
  // The boundary itself is unchanged: 54 quads, 6 patches, 12 curves, 8 fixed.
  CHECK(r->boundary.quads.size() == 54);
  CHECK(r->boundary.patches.size() == 6);
  CHECK(r->boundary.curves.size() == 12);
}

TEST_CASE("pillow: staircase sphere in a box: no doublet left, new hexes valid", "[core][pillow]") {
  auto r = run(make_nested_spheres(12, {4.3}));
  REQUIRE(r->report.hex_doublets_before > 0);
  check_valid(*r);
  CHECK(r->report.hex_doublets_after == 0);
  CHECK(count_doublets(r->mesh.number_of_hexes(), r->boundary).hexes_with_two_faces_on_one_patch == 0);
  // Only the components with doublets: the ball and the matrix around it.
  CHECK(r->report.components == 2);
  CHECK(r->report.components_pillowed == 2);
  const Hex_mesh_data d = to_hex_mesh_data(r->mesh);
  CHECK(min_jacobian(d, d.hexes.size() - r->report.new_hexes) > 0);
  CHECK(r->report.min_scaled_jacobian_new_hexes > 0);
  CHECK(r->report.new_nonpositive_corners == 0);
  CHECK(r->boundary.patches.size() == static_cast<std::size_t>(r->before.patches));
  CHECK(r->boundary.curves.size() == static_cast<std::size_t>(r->before.curves));
}

TEST_CASE("pillow: Voronoi polycrystal: doublets left only where hexes left the shrink set", "[core][pillow]") {
  const Hex_mesh_data poly = make_voronoi_polycrystal(12, 8, 5);
  auto r = run(poly);
  REQUIRE(r->report.hex_doublets_before == 405);
  check_valid(*r);
  // Two layers would meet with one copy for two sheets (two locked corner
  // pairs, 8 flat corners whatever the offsets): their 4 hexes stay out and
  // keep their doublets.
  CHECK(r->report.hex_doublets_after == 4);
  CHECK(r->report.excluded_hexes == 4);
  CHECK(r->report.split_hexes == 0);  // a voxel staircase: its saddles are the fairing's
  // Staircase saddles: a few new corners cannot be positive with planar
  // faces; they are counted, and are flat or barely inverted.
  const Hex_mesh_data d = to_hex_mesh_data(r->mesh);
  std::size_t nonpositive = 0;
  for (std::size_t h = d.hexes.size() - r->report.new_hexes; h < d.hexes.size(); ++h)
    for (double j : hex_corner_metrics(hex_points(d, static_cast<Index>(h))).jacobian) nonpositive += j <= 0;
  CHECK(nonpositive == r->report.new_nonpositive_corners);
  CHECK(nonpositive < r->report.new_hexes * 8 / 50);

  SECTION("excluding the saddles keeps every new hex valid") {
    Pillow_parameters p;
    p.exclude_saddles = true;
    auto s = run(poly, p);
    check_valid(*s);
    CHECK(s->report.new_nonpositive_corners == 0);
    CHECK(s->report.min_scaled_jacobian_new_hexes > 0.1);
    const Hex_mesh_data ds = to_hex_mesh_data(s->mesh);
    CHECK(min_jacobian(ds, ds.hexes.size() - s->report.new_hexes) > 0);
    CHECK(s->report.hex_doublets_after < s->report.hex_doublets_before / 2);
  }
}

TEST_CASE("pillow: saddles at fixed vertices off a staircase get a copy on each side", "[core][pillow]") {
  // Interface vertices snapped onto the true grain boundaries (like the demo).
  std::vector<Point_3d> seeds;
  Hex_mesh_data poly = make_voronoi_polycrystal(10, 8, 2, &seeds);
  snap_to_voronoi_interfaces(poly, seeds, 0.05, 2, 0.75);
  auto r = run(poly);
  check_valid(*r);
  Pillow_parameters off;
  off.split_fixed_saddles = false;
  auto o = run(poly, off);
  check_valid(*o);
  CHECK(o->report.split_hexes == 0);
  // 8 hexes split: no hex doublet left and nothing left out. Without the
  // split the layers meet round those saddles with one copy for two sheets
  // (locked corner pairs): 11 hexes leave the shrink set and 9 doublets
  // stay. (Flat corners of new hexes at fixed vertices: 19 with the split,
  // 16 without; before the locked pairs were left out, 19 and 27.)
  CHECK(r->report.split_hexes > 0);
  CHECK(r->report.hex_doublets_after == 0);
  CHECK(r->report.excluded_hexes == 0);
  CHECK(o->report.hex_doublets_after > 0);
  CHECK(o->report.excluded_hexes > 0);
  // A split hex is wrapped by the layer on its faces towards its component too.
  CHECK(r->report.new_hexes > o->report.new_hexes);
}

TEST_CASE("pillow: a halved offset stops at min_offset_fraction, no copy collapses onto its original", "[core][pillow]") {
  // A snapped polycrystal (12^3, 8 grains, like the demo): tangled, so many
  // new hexes start invalid and their copies' offsets are halved. Without a
  // floor some copies end almost on their originals: an edge of a new hex
  // shorter than 1e-3 of the mean edge, a corner whose condition number the
  // scaled Jacobian does not show.
  std::vector<Point_3d> seeds;
  Hex_mesh_data poly = make_voronoi_polycrystal(12, 8, 1, &seeds);
  snap_to_voronoi_interfaces(poly, seeds, 0.05, 2, 0.75);
  auto distance = [](const Point_3d& a, const Point_3d& b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  };
  double mean = 0;
  std::size_t edges = 0;
  for (const Hex& h : poly.hexes)
    for (int c = 0; c < 8; ++c)
      for (int j = 0; j < 3; ++j, ++edges)
        mean += distance(poly.points[h[c]], poly.points[h[internal::corner_neighbors[c][j]]]);
  mean /= static_cast<double>(edges);
  // The shortest edge at a new vertex, over the mean input edge.
  auto shortest_new = [&](const Pillowed& r) {
    const Hex_mesh_data d = to_hex_mesh_data(r.mesh);
    double m = 1e300;
    for (const Hex& h : d.hexes)
      for (int c = 0; c < 8; ++c)
        if (static_cast<std::size_t>(h[c]) >= poly.points.size())
          for (int j = 0; j < 3; ++j) m = std::min(m, distance(d.points[h[c]], d.points[h[internal::corner_neighbors[c][j]]]));
    return m / mean;
  };
  Pillow_parameters p;
  REQUIRE(p.min_offset_fraction == 0.125);
  auto floored = run(poly, p);
  check_valid(*floored);
  p.min_offset_fraction = 0;
  auto unfloored = run(poly, p);
  check_valid(*unfloored);
  CHECK(floored->report.offset_reductions > 0);
  CHECK(unfloored->report.new_hexes == floored->report.new_hexes);  // the same layer, placed differently
  CHECK(shortest_new(*unfloored) < 1e-3);
  CHECK(shortest_new(*floored) > 0.01);
  // Out of [0, 1]: refused, the mesh untouched.
  for (double f : {-0.1, 1.5}) {
    p.min_offset_fraction = f;
    auto bad = run(poly, p);
    CHECK(bad->report.status == Status::invalid_input);
    CHECK(bad->report.message.find("min_offset_fraction") != std::string::npos);
  }
}

TEST_CASE("pillow: the Fig. 1 cube and a four-material junction stay conforming", "[core][pillow]") {
  Pillow_parameters all;
  all.selection = Pillow_selection::all;
  auto cube = run(make_eight_material_cube(4), all);
  check_valid(*cube);
  CHECK(cube->report.components_pillowed == 8);
  CHECK(cube->boundary.patches.size() == 36);
  CHECK(cube->boundary.curves.size() == 54);
  CHECK(cube->boundary.count(Vertex_class::fixed) == 27);
  // Each octant (2^3 hexes) gets its 24 boundary quads as a layer.
  CHECK(cube->report.new_hexes == 8 * 24);

  auto junction = run(make_grid(4, 4, 3, [](const Point_3d& c, Index, Index, Index) {
    return int(c[0] > 2) + 2 * int(c[1] > 2);
  }), all);
  check_valid(*junction);
  CHECK(junction->boundary.curves.size() == 33);
}

TEST_CASE("pillow: a component touching itself along an edge stays conforming", "[core][pillow]") {
  Pillow_parameters all;
  all.selection = Pillow_selection::all;
  SECTION("the copies of one end only separate the two sheets: the hexes around the edge leave too") {
    // 2x2x2: material 1 at two diagonal cells of the bottom layer. Around the
    // bottom end of the centre edge the two material-0 hexes do not touch,
    // around its top end they join through the top layer: that end would get
    // one copy for both sheets, and the two new faces through the edge would
    // share its two edges there (four new corners flat whatever the offsets).
    const Hex_mesh_data grid = make_grid(2, 2, 2, [](const Point_3d&, Index i, Index j, Index k) {
      return (k == 0 && i != j) ? 1 : 0;
    });
    REQUIRE(hexflow_test::locked_corner_pairs(grid) == 0);
    auto r = run(grid, all);
    check_valid(*r);  // no locked corner pair
    CHECK(r->report.excluded_hexes == 2);
  }
  SECTION("both ends join the sheets: the hexes around the edge leave the shrink set (Fig. 4c)") {
    // 2x2x3: the diagonal pair in the middle layer; material 0 closes around
    // both ends of the centre edge through the layers below and above.
    auto r = run(make_grid(2, 2, 3, [](const Point_3d&, Index i, Index j, Index k) {
      return (k == 1 && i != j) ? 1 : 0;
    }), all);
    check_valid(*r);
    CHECK(r->report.excluded_hexes == 2);
  }
}

TEST_CASE("pillow: two components of one material touching at a vertex get separate copies", "[core][pillow]") {
  Pillow_parameters all;
  all.selection = Pillow_selection::all;
  auto r = run(make_grid(2, 2, 2, [](const Point_3d&, Index i, Index j, Index k) {
    return (i == j && j == k) ? 0 : 1;
  }), all);
  check_valid(*r);
  // The centre vertex is copied once for each of the two material-0 hexes
  // and once for the material-1 component.
  CHECK(r->report.components == 3);
}

TEST_CASE("pillow: dry run counts and changes nothing", "[core][pillow]") {
  Pillow_parameters dry;
  dry.dry_run = true;
  const Hex_mesh_data sphere = make_nested_spheres(10, {3.6});
  auto r = run(sphere, dry);
  REQUIRE(r->report.ok());
  CHECK(r->report.hex_doublets_before > 0);
  CHECK(r->report.outer_layer_quads > 0);
  CHECK(r->report.new_hexes == 0);
  CHECK(to_hex_mesh_data(r->mesh).hexes == sphere.hexes);
}

TEST_CASE("pillow: bad input is refused, the mesh untouched", "[core][pillow]") {
  SECTION("a non-conforming mesh: two hexes with a common face that is not sewn") {
    Segmented_hex_mesh mesh;
    REQUIRE(build_segmented_hex_mesh(make_grid(1, 1, 1, [](const Point_3d&, Index, Index, Index) { return 0; }), mesh).ok());
    // A second hex on the same top face, made by hand and left unsewn.
    Lcc& lcc = mesh.lcc();
    auto& verts = internal::Mesh_access::vertices(mesh);
    std::array<Vertex_handle, 8> v;
    for (int c = 0; c < 4; ++c) v[c] = verts[static_cast<std::size_t>(4 + c)];
    for (int c = 0; c < 4; ++c) {
      Point_3d p = mesh.point(4 + c);
      Vertex_handle vh = lcc.create_vertex_attribute(Kernel::Point_3(p[0], p[1], p[2] + 1));
      lcc.info_of_attribute<0>(vh) = static_cast<Index>(verts.size());
      verts.push_back(vh);
      v[4 + c] = vh;
    }
    Dart_handle d = internal::make_hex(lcc, v);
    lcc.set_attribute<3>(d, lcc.create_attribute<3>(Volume_info{0, 1}));
    internal::Mesh_access::hexes(mesh).push_back(d);
    Boundary_data b;
    Pillow_parameters all;
    all.selection = Pillow_selection::all;
    const Pillow_report r = pillow(mesh, b, all);
    CHECK(r.status == Status::invalid_input);
    CHECK_THAT(r.message, Catch::Contains("non-conforming") && Catch::Contains("hexes 0 and 1"));
    CHECK(mesh.number_of_hexes() == 2);
  }
  SECTION("an offset out of range") {
    Segmented_hex_mesh mesh;
    REQUIRE(build_segmented_hex_mesh(make_eight_material_cube(2), mesh).ok());
    Boundary_data b;
    Pillow_parameters p;
    p.offset = 0;
    CHECK(pillow(mesh, b, p).status == Status::invalid_input);
    p.offset = 0.8;
    CHECK(pillow(mesh, b, p).status == Status::invalid_input);
    CHECK(mesh.number_of_hexes() == 8);
  }
}

TEST_CASE("pillow: deterministic", "[core][pillow]") {
  const Hex_mesh_data m = make_voronoi_polycrystal(8, 5, 2);
  auto a = run(m), b = run(m);
  const Hex_mesh_data da = to_hex_mesh_data(a->mesh), db = to_hex_mesh_data(b->mesh);
  CHECK(da.hexes == db.hexes);
  CHECK(da.points == db.points);
}

TEST_CASE("pillow: use_given_boundary gives the same results as decomposing afresh", "[core][pillow]") {
  const Hex_mesh_data poly = make_voronoi_polycrystal(12, 8, 5);
  for (const bool saddles : {false, true}) {
    Pillow_parameters fresh;
    fresh.exclude_saddles = saddles;
    // Default path: pillow() gets an empty boundary and decomposes it itself.
    Segmented_hex_mesh a;
    REQUIRE(build_segmented_hex_mesh(poly, a).ok());
    Boundary_data ba;
    const Pillow_report ra = pillow(a, ba, fresh);
    REQUIRE(ra.ok());
    // The caller's current decomposition, used as it is.
    Pillow_parameters given = fresh;
    given.use_given_boundary = true;
    Segmented_hex_mesh b;
    REQUIRE(build_segmented_hex_mesh(poly, b).ok());
    Boundary_data bb;
    REQUIRE(decompose_boundary(b, bb, given.decomposition).ok());
    Pillow_parameters dry = given;
    dry.dry_run = true;
    const Pillow_report rd = pillow(b, bb, dry);
    REQUIRE(rd.ok());
    CHECK(rd.hex_doublets_before == ra.hex_doublets_before);
    CHECK(rd.outer_layer_quads > 0);
    const Pillow_report rb = pillow(b, bb, given);
    REQUIRE(rb.ok());
    CHECK(rb.hex_doublets_before == ra.hex_doublets_before);
    CHECK(rb.hex_doublets_after == ra.hex_doublets_after);
    CHECK(rb.quad_doublets_before == ra.quad_doublets_before);
    CHECK(rb.quad_doublets_after == ra.quad_doublets_after);
    CHECK(rb.components == ra.components);
    CHECK(rb.components_pillowed == ra.components_pillowed);
    CHECK(rb.excluded_hexes == ra.excluded_hexes);
    CHECK(rb.outer_layer_quads == ra.outer_layer_quads);
    CHECK(rb.new_vertices == ra.new_vertices);
    CHECK(rb.new_hexes == ra.new_hexes);
    CHECK(rb.offset_reductions == ra.offset_reductions);
    CHECK(rb.min_scaled_jacobian_new_hexes == ra.min_scaled_jacobian_new_hexes);
    CHECK(rb.new_nonpositive_corners == ra.new_nonpositive_corners);
    CHECK(rb.max_volume_change == ra.max_volume_change);
    const Hex_mesh_data da = to_hex_mesh_data(a), db = to_hex_mesh_data(b);
    CHECK(da.hexes == db.hexes);
    CHECK(da.materials == db.materials);
    CHECK(da.points == db.points);  // bitwise the same positions
    CHECK(ba.vertex_class == bb.vertex_class);
    CHECK(ba.vertex_patch == bb.vertex_patch);
    CHECK(ba.vertex_curve == bb.vertex_curve);
    CHECK(ba.patches.size() == bb.patches.size());
    CHECK(ba.curves.size() == bb.curves.size());
    REQUIRE(ba.quads.size() == bb.quads.size());
    for (std::size_t i = 0; i < ba.quads.size(); ++i) {
      CHECK(ba.quads[i].vertices == bb.quads[i].vertices);
      CHECK(ba.quads[i].patch == bb.quads[i].patch);
    }
  }
}

TEST_CASE("pillow: use_given_boundary refuses a boundary that is not the mesh's", "[core][pillow]") {
  Pillow_parameters given;
  given.use_given_boundary = true;
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(make_nested_spheres(10, {3.6}), mesh).ok());
  SECTION("an empty boundary") {
    Boundary_data b;
    const Pillow_report r = pillow(mesh, b, given);
    CHECK(r.status == Status::invalid_input);
    CHECK_THAT(r.message, Catch::Contains("use_given_boundary"));
  }
  SECTION("the decomposition of another mesh") {
    Segmented_hex_mesh other;
    REQUIRE(build_segmented_hex_mesh(make_nested_spheres(10, {2.6}), other).ok());
    Boundary_data b;
    REQUIRE(decompose_boundary(other, b).ok());
    const Boundary_data copy = b;
    const Pillow_report r = pillow(mesh, b, given);
    CHECK(r.status == Status::invalid_input);
    CHECK(b.vertex_class == copy.vertex_class);
    CHECK(b.quads.size() == copy.quads.size());
  }
  SECTION("a quad listed twice") {
    Boundary_data b;
    REQUIRE(decompose_boundary(mesh, b).ok());
    b.quads.back() = b.quads.front();
    CHECK(pillow(mesh, b, given).status == Status::invalid_input);
  }
  CHECK(mesh.number_of_hexes() == 1000);
}
