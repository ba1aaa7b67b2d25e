#include <catch2/catch.hpp>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>

#include <cmath>
#include <map>
#include <set>

using namespace hexflow;

namespace {

struct Decomposed {
  Segmented_hex_mesh mesh;
  Boundary_data boundary;
  Decomposition_report report;
};

std::unique_ptr<Decomposed> decompose(const Hex_mesh_data& data, const Decomposition_options& o = {}) {
  auto d = std::make_unique<Decomposed>();
  const Build_report b = build_segmented_hex_mesh(data, d->mesh);
  REQUIRE(b.ok());
  d->report = decompose_boundary(d->mesh, d->boundary, o);
  REQUIRE(d->report.ok());
  return d;
}

/// The invariants every decomposition must satisfy, checked on real counts.
void check_consistent(const Decomposed& d) {
  const Boundary_data& b = d.boundary;
  REQUIRE(b.vertex_class.size() == d.mesh.number_of_vertices());
  // Every boundary quad in exactly one patch, patch sizes add up.
  std::vector<std::size_t> size(b.patches.size(), 0);
  for (const Boundary_quad& q : b.quads) {
    REQUIRE(q.patch >= 0);
    REQUIRE(q.patch < static_cast<int>(b.patches.size()));
    ++size[static_cast<std::size_t>(q.patch)];
    const Patch& p = b.patches[static_cast<std::size_t>(q.patch)];
    CHECK(d.mesh.material(d.mesh.hex_dart(q.hex)) == p.material);
    if (q.other_hex >= 0) {
      CHECK(d.mesh.material(d.mesh.hex_dart(q.other_hex)) == p.other_material);
      CHECK(p.material < p.other_material);
    } else {
      CHECK(p.other_material == -1);
    }
  }
  for (std::size_t i = 0; i < b.patches.size(); ++i) CHECK(size[i] == b.patches[i].quads);
  // Boundary vertices are exactly the quads' vertices.
  std::set<Index> on_boundary;
  for (const Boundary_quad& q : b.quads) on_boundary.insert(q.vertices.begin(), q.vertices.end());
  for (std::size_t v = 0; v < b.vertex_class.size(); ++v)
    CHECK((b.vertex_class[v] != Vertex_class::interior) == (on_boundary.count(static_cast<Index>(v)) == 1));
  // Open curves end at fixed vertices, run through curve vertices of their own id.
  std::set<std::pair<Index, Index>> curve_edges;
  for (std::size_t c = 0; c < b.curves.size(); ++c) {
    const Curve& cv = b.curves[c];
    REQUIRE(cv.vertices.size() >= 2);
    if (cv.closed) {
      CHECK(cv.vertices.front() == cv.vertices.back());
    } else {
      CHECK(b.vertex_class[static_cast<std::size_t>(cv.vertices.front())] == Vertex_class::fixed);
      CHECK(b.vertex_class[static_cast<std::size_t>(cv.vertices.back())] == Vertex_class::fixed);
    }
    for (std::size_t i = 1; i + 1 < cv.vertices.size(); ++i) {
      CHECK(b.vertex_class[static_cast<std::size_t>(cv.vertices[i])] == Vertex_class::curve);
      CHECK(b.vertex_curve[static_cast<std::size_t>(cv.vertices[i])] == static_cast<int>(c));
    }
    CHECK(cv.patches.size() >= 2);
    for (std::size_t i = 0; i + 1 < cv.vertices.size(); ++i) {
      auto e = std::minmax(cv.vertices[i], cv.vertices[i + 1]);
      CHECK(curve_edges.insert(e).second);  // each curve edge in one curve only
    }
  }
  // Surface vertices carry their patch, and all their quads are in it.
  for (const Boundary_quad& q : b.quads)
    for (Index v : q.vertices)
      if (b.vertex_class[static_cast<std::size_t>(v)] == Vertex_class::surface)
        CHECK(b.vertex_patch[static_cast<std::size_t>(v)] == q.patch);
  // A quad edge is a curve edge iff its two sides are different patches (or it
  // is non-manifold): checked from the quads' side.
  std::map<std::pair<Index, Index>, std::set<int>> quads_at_edge;
  std::map<std::pair<Index, Index>, int> count_at_edge;
  for (const Boundary_quad& q : b.quads)
    for (int k = 0; k < 4; ++k) {
      auto e = std::minmax(q.vertices[k], q.vertices[(k + 1) % 4]);
      quads_at_edge[e].insert(q.patch);
      ++count_at_edge[e];
    }
  for (const auto& [e, patches] : quads_at_edge) {
    const bool expect_curve = patches.size() != 1 || count_at_edge[e] != 2;
    CHECK(expect_curve == (curve_edges.count(e) == 1));
  }
  CHECK(d.report.fixed + d.report.curve + d.report.surface + d.report.interior == d.mesh.number_of_vertices());
}

} // namespace

TEST_CASE("decompose: the paper's Fig. 1 cube has 36 patches, 54 curves, 27 fixed vertices", "[core]") {
  for (Index n : {2, 4, 6}) {
    auto d = decompose(make_eight_material_cube(n));
    CAPTURE(n);
    CHECK(d->report.patches == 36);
    CHECK(d->report.curves == 54);
    CHECK(d->report.fixed == 27);
    CHECK(d->report.closed_curves == 0);
    CHECK(d->report.interior == static_cast<std::size_t>(8 * (n / 2 - 1) * (n / 2 - 1) * (n / 2 - 1)));
    for (const Curve& c : d->boundary.curves) CHECK(c.vertices.size() == static_cast<std::size_t>(n / 2 + 1));
    // Interface quads: 3 planes of n*n; skin quads 6 n^2.
    CHECK(d->report.interface_quads == static_cast<std::size_t>(3 * n * n));
    CHECK(d->report.skin_quads == static_cast<std::size_t>(6 * n * n));
    check_consistent(*d);
  }
}

TEST_CASE("decompose: quads are oriented out of their (lower-material) hex", "[core]") {
  auto d = decompose(make_eight_material_cube(2));
  for (const Boundary_quad& q : d->boundary.quads) {
    // Right-hand normal of the quad against (quad centre - hex centre).
    Point_3d qc{{0, 0, 0}}, hc{{0, 0, 0}};
    for (Index v : q.vertices) for (int i = 0; i < 3; ++i) qc[i] += d->mesh.point(v)[i] / 4;
    const Hex_mesh_data arrays = to_hex_mesh_data(d->mesh);
    for (Index v : arrays.hexes[static_cast<std::size_t>(q.hex)]) for (int i = 0; i < 3; ++i) hc[i] += arrays.points[static_cast<std::size_t>(v)][i] / 8;
    const Point_3d a = d->mesh.point(q.vertices[0]), b = d->mesh.point(q.vertices[1]), c = d->mesh.point(q.vertices[2]);
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    CHECK(n[0] * (qc[0] - hc[0]) + n[1] * (qc[1] - hc[1]) + n[2] * (qc[2] - hc[2]) > 0);
  }
}

TEST_CASE("decompose: a single-material cube: box sides, or one patch", "[core]") {
  const Hex_mesh_data cube = make_grid(3, 3, 3, [](const Point_3d&, Index, Index, Index) { return 7; });
  auto d = decompose(cube);
  CHECK(d->report.patches == 6);
  CHECK(d->report.curves == 12);
  CHECK(d->report.fixed == 8);
  CHECK(d->report.curve == 12 * 2);
  CHECK(d->report.surface == 6 * 4);
  CHECK(d->report.interior == 8);
  check_consistent(*d);
  for (const Patch& p : d->boundary.patches) CHECK(p.box_side != no_box_side);

  Decomposition_options no_box;
  no_box.split_box_sides = false;
  auto one = decompose(cube, no_box);
  CHECK(one->report.patches == 1);
  CHECK(one->report.curves == 0);
  CHECK(one->report.fixed == 0);
  CHECK(one->report.surface == 56);
  check_consistent(*one);

  SECTION("the feature angle finds the cube's edges without the box rule") {
    Decomposition_options feat = no_box;
    feat.feature_angle = 45;
    auto f = decompose(cube, feat);
    CHECK(f->report.patches == 6);
    CHECK(f->report.curves == 12);
    CHECK(f->report.fixed == 8);
    CHECK(f->report.feature_edges == 12 * 3);
    check_consistent(*f);
  }
}

TEST_CASE("decompose: a vertex a little outside a box side costs the side only its own quads", "[core]") {
  // 4x4x4, one material. The centre vertex of the x = 0 side moves outward by
  // 1e-5 of the diagonal: 10 tolerances, so the bounding box grows. Its four
  // quads leave the side; the side's other 12 quads, and the other sides,
  // stay box sides.
  Hex_mesh_data cube = make_grid(4, 4, 4, [](const Point_3d&, Index, Index, Index) { return 1; });
  const double diag = std::sqrt(3.0) * 4;
  std::size_t moved = 0;
  for (Point_3d& p : cube.points)
    if (p[0] == 0 && p[1] == 2 && p[2] == 2) { p[0] = -1e-5 * diag; ++moved; }
  REQUIRE(moved == 1);
  auto d = decompose(cube);
  REQUIRE(d->report.ok());
  check_consistent(*d);
  std::map<int, std::size_t> per_side;
  for (const Boundary_quad& q : d->boundary.quads) ++per_side[d->boundary.patches[static_cast<std::size_t>(q.patch)].box_side];
  CHECK(per_side[x_min] == 12);
  CHECK(per_side[no_box_side] == 4);
  for (int side : {x_max, y_min, y_max, z_min, z_max}) CHECK(per_side[side] == 16);
  CHECK(d->report.patches == 7);  // the four quads round the vertex are a patch of their own
  // 200 tolerances out is a real bump of the skin: that side is not a box side any more.
  for (Point_3d& p : cube.points)
    if (p[0] < 0) p[0] = -2e-4 * diag;
  auto far = decompose(cube);
  REQUIRE(far->report.ok());
  std::map<int, std::size_t> far_side;
  for (const Boundary_quad& q : far->boundary.quads) ++far_side[far->boundary.patches[static_cast<std::size_t>(q.patch)].box_side];
  CHECK(far_side[x_min] == 0);
  CHECK(far_side[x_max] == 16);
}

TEST_CASE("decompose: a staircase sphere in a box has one closed interface patch", "[core]") {
  auto d = decompose(make_nested_spheres(12, {4.0}));
  CHECK(d->report.patches == 7);  // six box sides + the sphere
  CHECK(d->report.curves == 12);
  CHECK(d->report.fixed == 8);
  std::size_t sphere_patches = 0;
  for (const Patch& p : d->boundary.patches) sphere_patches += p.other_material == 1;
  CHECK(sphere_patches == 1);
  check_consistent(*d);

  SECTION("two nested spheres: two closed patches") {
    auto two = decompose(make_nested_spheres(16, {3.5, 6.5}));
    CHECK(two->report.patches == 8);
    CHECK(two->report.curves == 12);
    check_consistent(*two);
  }
}

TEST_CASE("decompose: a four-material junction line", "[core]") {
  // Quadrants in x,y, extruded along z: one junction line through the middle.
  const Hex_mesh_data m = make_grid(4, 4, 3, [](const Point_3d& c, Index, Index, Index) {
    return int(c[0] > 2) + 2 * int(c[1] > 2);
  });
  auto d = decompose(m);
  CHECK(d->report.patches == 20);  // 4 interfaces + 16 box-side pieces
  CHECK(d->report.fixed == 18);
  CHECK(d->report.curves == 33);
  // 3 junction edges, and each interface half-plane meets the skin along 2 + 2 + 3 edges
  CHECK(d->report.non_manifold_edges == 3 + 4 * (2 + 2 + 3));
  check_consistent(*d);
}

TEST_CASE("decompose: checkerboard with 4-material junctions at every interior vertex", "[core]") {
  // MFEM's checker-3d: 3x3x3 cells classed corner/edge/face/centre.
  const Hex_mesh_data m = make_grid(3, 3, 3, [](const Point_3d&, Index i, Index j, Index k) {
    return int(i == 1) + int(j == 1) + int(k == 1);
  });
  auto d = decompose(m);
  check_consistent(*d);
  CHECK(d->report.interior == 0);
  // Every vertex of the grid lies on a curve or is fixed, none is a surface
  // vertex inside a patch: each interior grid vertex joins 4 or more materials.
  for (std::size_t v = 0; v < d->mesh.number_of_vertices(); ++v) {
    const Point_3d p = d->mesh.point(static_cast<Index>(v));
    const bool inside = p[0] > 0 && p[0] < 3 && p[1] > 0 && p[1] < 3 && p[2] > 0 && p[2] < 3;
    if (inside) CHECK(d->boundary.vertex_class[v] == Vertex_class::fixed);
  }
}

TEST_CASE("decompose: Voronoi polycrystal is consistent and deterministic", "[core]") {
  const Hex_mesh_data m = make_voronoi_polycrystal(14, 12, 7);
  auto a = decompose(m);
  check_consistent(*a);
  CHECK(a->report.patches > 12);
  CHECK(a->report.curves > 12);
  auto b = decompose(m);
  CHECK(a->report.patches == b->report.patches);
  CHECK(a->report.curves == b->report.curves);
  CHECK(a->boundary.vertex_class == b->boundary.vertex_class);
  REQUIRE(a->boundary.curves.size() == b->boundary.curves.size());
  for (std::size_t c = 0; c < a->boundary.curves.size(); ++c)
    CHECK(a->boundary.curves[c].vertices == b->boundary.curves[c].vertices);
}

TEST_CASE("decompose: perturbed vertices do not change the decomposition (no feature angle)", "[core]") {
  Hex_mesh_data m = make_voronoi_polycrystal(10, 6, 3);
  auto a = decompose(m);
  perturb_vertices(m, 0.2, 11);
  auto b = decompose(m);
  CHECK(a->report.patches == b->report.patches);
  CHECK(a->report.curves == b->report.curves);
  CHECK(a->boundary.vertex_class == b->boundary.vertex_class);
}
