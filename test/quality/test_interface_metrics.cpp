// Interface measures (interface_metrics.h): distance of boundary vertices to
// a reference interface (self-distance 0, known normal and in-face offsets
// on a flat interface, the material-pair restriction, scale invariance) and
// dihedral angles between neighbouring quads of one patch (flat patches 0,
// hand-counted cube and staircase).

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/interface_metrics.h>
#include <hexflow/quality.h>
#include <hexflow/statistics.h>

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

using namespace hexflow;
using Catch::Detail::Approx;

namespace {

// A mesh in the vertex order of its map and its boundary decomposition.
struct Decomposed {
  Hex_mesh_data data;
  Boundary_data boundary;
};

Decomposed decompose(const Hex_mesh_data& input, const Decomposition_options& o = {}) {
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(input, mesh).ok());
  Decomposed d;
  REQUIRE(decompose_boundary(mesh, d.boundary, o).ok());
  d.data = to_hex_mesh_data(mesh);
  return d;
}

Index vertex_at(const Hex_mesh_data& m, double x, double y, double z) {
  for (std::size_t v = 0; v < m.points.size(); ++v)
    if (m.points[v][0] == x && m.points[v][1] == y && m.points[v][2] == z) return static_cast<Index>(v);
  FAIL("no vertex at " << x << " " << y << " " << z);
  return -1;
}

// 4 x 4 x 4 unit cells, material 1 above z = 2: one flat interface.
Hex_mesh_data flat_interface() {
  return make_grid(4, 4, 4, [](const Point_3d&, Index, Index, Index k) { return k >= 2 ? 1 : 0; });
}

int find_patch(const Boundary_data& b, int material, int other) {
  for (std::size_t i = 0; i < b.patches.size(); ++i)
    if (b.patches[i].material == material && b.patches[i].other_material == other) return static_cast<int>(i);
  FAIL("no patch " << material << "|" << other);
  return -1;
}

// Brute force, written differently from the library: the distance to the
// plane when the projection falls inside the triangle (barycentric
// coordinates from the 2 x 2 normal equations), else to the nearest edge.
double segment_distance(const Point_3d& p, const Point_3d& a, const Point_3d& b) {
  Point_3d ab, ap;
  for (int k = 0; k < 3; ++k) ab[k] = b[k] - a[k], ap[k] = p[k] - a[k];
  const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  const double t = l2 > 0 ? std::min(1.0, std::max(0.0, (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / l2)) : 0.0;
  double d = 0;
  for (int k = 0; k < 3; ++k) d += (ap[k] - t * ab[k]) * (ap[k] - t * ab[k]);
  return std::sqrt(d);
}

double triangle_distance(const Point_3d& p, const Point_3d& a, const Point_3d& b, const Point_3d& c) {
  Point_3d u, v, w;
  for (int k = 0; k < 3; ++k) u[k] = b[k] - a[k], v[k] = c[k] - a[k], w[k] = p[k] - a[k];
  auto dot = [](const Point_3d& x, const Point_3d& y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const double uu = dot(u, u), uv = dot(u, v), vv = dot(v, v), wu = dot(w, u), wv = dot(w, v);
  const double det = uu * vv - uv * uv;
  if (det > 1e-14 * uu * vv) {
    const double s = (wu * vv - wv * uv) / det, t = (wv * uu - wu * uv) / det;
    if (s >= 0 && t >= 0 && s + t <= 1) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += (w[k] - s * u[k] - t * v[k]) * (w[k] - s * u[k] - t * v[k]);
      return std::sqrt(d);
    }
  }
  return std::min({segment_distance(p, a, b), segment_distance(p, b, c), segment_distance(p, c, a)});
}

double quad_distance(const Point_3d& p, const std::vector<Point_3d>& x, const Boundary_quad& q) {
  Point_3d c{{0, 0, 0}};
  for (Index v : q.vertices)
    for (int k = 0; k < 3; ++k) c[k] += 0.25 * x[static_cast<std::size_t>(v)][k];
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < 4; ++j)
    best = std::min(best, triangle_distance(p, x[static_cast<std::size_t>(q.vertices[j])],
                                            x[static_cast<std::size_t>(q.vertices[(j + 1) % 4])], c));
  return best;
}

} // namespace

TEST_CASE("interface_distance: a mesh is at distance 0 from itself", "[quality][interface]") {
  Hex_mesh_data poly = make_voronoi_polycrystal(10, 6, 3);
  perturb_vertices(poly, 0.3, 11);  // not a grid any more: quads are not planar
  const Decomposed d = decompose(poly);
  for (bool same_pair : {true, false}) {
    Interface_distance_parameters p;
    p.same_material_pair = same_pair;
    const Interface_distance_report r = interface_distance(d.data, d.boundary, d.data, d.boundary, p);
    REQUIRE(r.ok());
    CHECK(r.vertices == d.boundary.vertex_class.size() - d.boundary.count(Vertex_class::interior));
    CHECK(r.reference_quads == d.boundary.quads.size());
    CHECK(r.unmatched == 0);
    CHECK(r.max == 0);
    CHECK(r.mean == 0);
    CHECK(r.relative_max == 0);
    CHECK(r.reference_edge_length > 0.9);
    CHECK(r.reference_edge_length < 1.2);
  }
}

TEST_CASE("interface_distance: known offsets from a flat interface", "[quality][interface]") {
  const Decomposed ref = decompose(flat_interface());
  // 5^3 - 3^3 skin vertices and the 3 x 3 inner vertices of the z = 2 interface.
  const std::size_t boundary_vertices = 98 + 9;
  const Index v = vertex_at(ref.data, 2, 2, 2);
  REQUIRE(ref.boundary.vertex_class[static_cast<std::size_t>(v)] == Vertex_class::surface);

  SECTION("normal offset: the vertex projects onto a quad corner") {
    Hex_mesh_data moved = ref.data;
    moved.points[static_cast<std::size_t>(v)][2] += 0.3;
    const Interface_distance_report r = interface_distance(ref.data, ref.boundary, moved, ref.boundary);
    REQUIRE(r.ok());
    CHECK(r.vertices == boundary_vertices);
    CHECK(r.reference_edge_length == 1.0);
    CHECK(r.max == Approx(0.3).epsilon(1e-14));
    CHECK(r.max_vertex == v);
    CHECK(r.mean == Approx(0.3 / boundary_vertices).epsilon(1e-14));
    CHECK(r.relative_max == Approx(0.3).epsilon(1e-14));
  }
  SECTION("in-face and normal offset: the vertex projects inside a triangle") {
    Hex_mesh_data moved = ref.data;
    moved.points[static_cast<std::size_t>(v)] = {{2.25, 2.5, 1.6}};
    std::vector<double> per_vertex;
    Interface_distance_parameters p;
    p.vertex_distances = &per_vertex;
    const Interface_distance_report r = interface_distance(ref.data, ref.boundary, moved, ref.boundary, p);
    REQUIRE(r.ok());
    CHECK(r.max == Approx(0.4).epsilon(1e-14));
    CHECK(r.max_vertex == v);
    REQUIRE(per_vertex.size() == moved.points.size());
    CHECK(per_vertex[static_cast<std::size_t>(v)] == r.max);
    CHECK(*std::max_element(per_vertex.begin(), per_vertex.end()) == r.max);
  }
  SECTION("the material pair decides which interface a vertex is measured to") {
    // 1.9 above the 0|1 interface, 0.1 below the top skin of material 1.
    Hex_mesh_data moved = ref.data;
    moved.points[static_cast<std::size_t>(v)][2] = 3.9;
    const Interface_distance_report same = interface_distance(ref.data, ref.boundary, moved, ref.boundary);
    REQUIRE(same.ok());
    CHECK(same.max == Approx(1.9).epsilon(1e-14));
    CHECK(same.max_vertex == v);
    CHECK(same.unmatched == 0);
    Interface_distance_parameters any;
    any.same_material_pair = false;
    const Interface_distance_report all = interface_distance(ref.data, ref.boundary, moved, ref.boundary, any);
    REQUIRE(all.ok());
    CHECK(all.max == Approx(0.1).epsilon(1e-12));
    CHECK(all.max_vertex == v);
  }
  SECTION("a vertex whose material pair the reference lacks is measured to everything") {
    Boundary_data relabelled = ref.boundary;
    relabelled.patches[static_cast<std::size_t>(find_patch(relabelled, 0, 1))].other_material = 7;
    const Interface_distance_report r = interface_distance(ref.data, ref.boundary, ref.data, relabelled);
    REQUIRE(r.ok());
    CHECK(r.unmatched > 0);
    CHECK(r.max == 0);
  }
}

TEST_CASE("interface_distance: a perturbed mesh, and invariance under scaling", "[quality][interface]") {
  const Decomposed ref = decompose(make_voronoi_polycrystal(12, 8, 5));
  Hex_mesh_data input = ref.data;
  perturb_vertices(input, 0.25, 99);
  const Decomposed mesh = decompose(input);
  const Interface_distance_report r = interface_distance(ref.data, ref.boundary, mesh.data, mesh.boundary);
  REQUIRE(r.ok());
  CHECK(r.reference_edge_length == 1.0);
  // Every vertex moved by at most 0.25 from a point of its own interfaces.
  CHECK(r.max > 0.05);
  CHECK(r.max <= 0.25 + 1e-12);
  CHECK(r.mean > 0);
  CHECK(r.mean < r.max);

  const double s = 3.7;
  Hex_mesh_data ref_scaled = ref.data, mesh_scaled = mesh.data;
  for (Point_3d& x : ref_scaled.points)
    for (double& c : x) c *= s;
  for (Point_3d& x : mesh_scaled.points)
    for (double& c : x) c *= s;
  const Interface_distance_report rs = interface_distance(ref_scaled, ref.boundary, mesh_scaled, mesh.boundary);
  REQUIRE(rs.ok());
  CHECK(rs.reference_edge_length == Approx(s).epsilon(1e-12));
  CHECK(rs.max == Approx(s * r.max).epsilon(1e-10));
  CHECK(rs.relative_max == Approx(r.relative_max).epsilon(1e-10));
  CHECK(rs.relative_mean == Approx(r.relative_mean).epsilon(1e-10));
  CHECK(rs.max_vertex == r.max_vertex);
}

TEST_CASE("interface_distance: the hierarchy finds what a brute-force search finds", "[quality][interface]") {
  Hex_mesh_data poly = make_voronoi_polycrystal(8, 5, 21);
  perturb_vertices(poly, 0.3, 4);  // non-planar reference quads
  const Decomposed ref = decompose(poly);
  Hex_mesh_data moved = ref.data;
  perturb_vertices(moved, 0.6, 5);  // far enough to pick other quads, edges and faces
  const Boundary_data& b = ref.boundary;
  auto pair_of = [&](const Boundary_quad& q) {
    const Patch& p = b.patches[static_cast<std::size_t>(q.patch)];
    return std::make_pair(p.material, p.other_material);
  };
  for (bool same_pair : {true, false}) {
    std::vector<double> fast;
    Interface_distance_parameters p;
    p.same_material_pair = same_pair;
    p.vertex_distances = &fast;
    const Interface_distance_report r = interface_distance(ref.data, b, moved, b, p);
    REQUIRE(r.ok());
    double max = 0;
    std::size_t checked = 0;
    for (std::size_t v = 0; v < moved.points.size(); ++v) {
      if (b.vertex_class[v] == Vertex_class::interior) continue;
      std::set<std::pair<int, int>> pairs;
      for (const Boundary_quad& q : b.quads)
        if (std::find(q.vertices.begin(), q.vertices.end(), static_cast<Index>(v)) != q.vertices.end())
          pairs.insert(pair_of(q));
      double best = std::numeric_limits<double>::infinity();
      for (const Boundary_quad& q : b.quads)
        if (!same_pair || pairs.count(pair_of(q))) best = std::min(best, quad_distance(moved.points[v], ref.data.points, q));
      CHECK(fast[v] == Approx(best).margin(1e-12));
      max = std::max(max, best);
      ++checked;
    }
    CHECK(checked == r.vertices);
    CHECK(r.max == Approx(max).margin(1e-12));
    CHECK(r.max > 0.3);
  }
}

TEST_CASE("interface_distance: refuses inconsistent input", "[quality][interface]") {
  const Decomposed ref = decompose(flat_interface());
  Boundary_data short_classes = ref.boundary;
  short_classes.vertex_class.pop_back();
  CHECK(interface_distance(ref.data, ref.boundary, ref.data, short_classes).status == Status::invalid_input);
  Boundary_data bad_patch = ref.boundary;
  bad_patch.quads[3].patch = 1000;
  CHECK(interface_distance(ref.data, bad_patch, ref.data, ref.boundary).status == Status::invalid_input);
  CHECK(patch_dihedral_angles(ref.data, bad_patch).status == Status::invalid_input);
  Hex_mesh_data empty;
  CHECK(interface_distance(empty, Boundary_data(), ref.data, ref.boundary).status == Status::invalid_input);
}

TEST_CASE("patch_dihedral_angles: flat patches give 0", "[quality][dihedral]") {
  const Decomposed d = decompose(flat_interface());
  const Dihedral_report r = patch_dihedral_angles(d.data, d.boundary);
  REQUIRE(r.ok());
  // Interface 4 x 4 quads: 24 pairs; top and bottom 4 x 4: 24 each; the four
  // sides are split at z = 2 into two 4 x 2 patches: 10 pairs each.
  CHECK(r.count == 24 + 2 * 24 + 8 * 10);
  CHECK(r.max == 0);
  CHECK(r.mean == 0);
  CHECK(r.degenerate == 0);
  REQUIRE(r.patch_count.size() == d.boundary.patches.size());
  CHECK(r.patch_count[static_cast<std::size_t>(find_patch(d.boundary, 0, 1))] == 24);
}

TEST_CASE("patch_dihedral_angles: a 2 x 2 x 2 cube inside a 4 x 4 x 4 box", "[quality][dihedral]") {
  const Decomposed d = decompose(make_grid(4, 4, 4, [](const Point_3d&, Index i, Index j, Index k) {
    auto in = [](Index a) { return a == 1 || a == 2; };
    return in(i) && in(j) && in(k) ? 1 : 0;
  }));
  const Dihedral_report r = patch_dihedral_angles(d.data, d.boundary);
  REQUIRE(r.ok());
  // The cube's 24 quads are one patch (its edges carry two quads of it):
  // 48 pairs, the 24 across the cube's 12 edges at 90 degrees. The six
  // sides of the box: 24 flat pairs each.
  const int cube = find_patch(d.boundary, 0, 1);
  CHECK(r.patch_count[static_cast<std::size_t>(cube)] == 48);
  CHECK(r.patch_mean[static_cast<std::size_t>(cube)] == Approx(45.0).epsilon(1e-12));
  CHECK(r.count == 48 + 6 * 24);
  CHECK(r.mean == Approx(24 * 90.0 / 192).epsilon(1e-12));
  CHECK(r.area_weighted_mean == Approx(24 * 90.0 / 192).epsilon(1e-12));  // unit quads
  CHECK(r.max == Approx(90.0).epsilon(1e-12));
}

TEST_CASE("patch_dihedral_angles: a voxel staircase", "[quality][dihedral]") {
  // 3 x 2 x 3 cells, material 1 where i > k: in each of the two y layers the
  // 0|1 interface is the chain x = 1 | z = 1 | x = 2 | z = 2 of four quads,
  // three 90-degree steps; along y the four pairs of quads are flat.
  const Decomposed d =
      decompose(make_grid(3, 2, 3, [](const Point_3d&, Index i, Index, Index k) { return i > k ? 1 : 0; }));
  const Dihedral_report r = patch_dihedral_angles(d.data, d.boundary);
  REQUIRE(r.ok());
  const std::size_t stairs = static_cast<std::size_t>(find_patch(d.boundary, 0, 1));
  CHECK(d.boundary.patches[stairs].quads == 8);
  CHECK(r.patch_count[stairs] == 10);
  CHECK(r.patch_mean[stairs] == Approx(6 * 90.0 / 10).epsilon(1e-12));
  CHECK(r.max == Approx(90.0).epsilon(1e-12));
  // Unit quads: the area-weighted mean is the plain one (weight 2 a pair).
  CHECK(r.patch_area_weighted_mean[stairs] == Approx(6 * 90.0 / 10).epsilon(1e-12));
  CHECK(r.patch_area[stairs] == Approx(20.0).epsilon(1e-12));

  // The column x in [2, 3] squashed to [2, 2.1]: the top step's quads (z = 2)
  // are 0.1 x 1. Per y layer the three steps weigh 2, 2 and 1.1; along y the
  // four pairs (flat) weigh 2, 2, 2 and 0.2. Plain mean unchanged (54).
  Hex_mesh_data squashed = d.data;
  for (Point_3d& x : squashed.points)
    if (x[0] > 2.5) x[0] = 2.1;
  const Dihedral_report w = patch_dihedral_angles(squashed, d.boundary);
  REQUIRE(w.ok());
  CHECK(w.patch_mean[stairs] == Approx(6 * 90.0 / 10).epsilon(1e-12));
  CHECK(w.patch_area[stairs] == Approx(2 * 5.1 + 6.2).epsilon(1e-12));
  CHECK(w.patch_area_weighted_mean[stairs] == Approx(90.0 * 2 * 5.1 / (2 * 5.1 + 6.2)).epsilon(1e-12));

  // The same chain moved onto the plane x - z = 1/2 (each vertex projected
  // along (1, 0, -1)): every quad of the patch in one plane, all angles 0.
  Hex_mesh_data flat = d.data;
  std::vector<bool> on_stairs(flat.points.size(), false);
  for (const Boundary_quad& q : d.boundary.quads)
    if (q.patch == static_cast<int>(stairs))
      for (Index v : q.vertices) on_stairs[static_cast<std::size_t>(v)] = true;
  for (std::size_t v = 0; v < flat.points.size(); ++v)
    if (on_stairs[v]) {
      Point_3d& x = flat.points[v];
      const double t = (x[0] - x[2] - 0.5) / 2;
      x[0] -= t;
      x[2] += t;
    }
  const Dihedral_report f = patch_dihedral_angles(flat, d.boundary);
  REQUIRE(f.ok());
  CHECK(f.patch_count[stairs] == 10);
  CHECK(f.patch_mean[stairs] < 1e-6);
}

TEST_CASE("patch_dihedral_angles: box edges count unless they are curves", "[quality][dihedral]") {
  const Hex_mesh_data cube = make_grid(2, 2, 2, [](const Point_3d&, Index, Index, Index) { return 0; });
  Decomposition_options one_patch;
  one_patch.split_box_sides = false;
  const Decomposed d = decompose(cube, one_patch);
  REQUIRE(d.boundary.patches.size() == 1);
  const Dihedral_report r = patch_dihedral_angles(d.data, d.boundary);
  REQUIRE(r.ok());
  CHECK(r.count == 48);
  CHECK(r.mean == Approx(45.0).epsilon(1e-12));

  Decomposition_options creases = one_patch;
  creases.feature_angle = 45;
  const Decomposed c = decompose(cube, creases);
  const Dihedral_report rc = patch_dihedral_angles(c.data, c.boundary);
  REQUIRE(rc.ok());
  CHECK(rc.count == 24);
  CHECK(rc.max == 0);
}

TEST_CASE("interface_distance and compute_statistics: one thread and all threads agree bit for bit",
          "[quality][interface][threads]") {
  // Large enough (17,576 hexes, 7,000+ boundary vertices) for the parallel
  // loops to split into several tasks.
  const Decomposed ref = decompose(make_voronoi_polycrystal(26, 12, 3));
  Hex_mesh_data input = ref.data;
  perturb_vertices(input, 0.45, 17);
  const Decomposed mesh = decompose(input);
  std::vector<double> d1, dn;
  Interface_distance_parameters p1, pn;
  p1.vertex_distances = &d1;
  pn.vertex_distances = &dn;
  Interface_distance_report r1;
  Mesh_statistics s1;
  std::map<int, double> v1;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    r1 = interface_distance(ref.data, ref.boundary, mesh.data, mesh.boundary, p1);
    s1 = compute_statistics(mesh.data, mesh.boundary);
    v1 = material_volumes(mesh.data);
  }
  const Interface_distance_report rn = interface_distance(ref.data, ref.boundary, mesh.data, mesh.boundary, pn);
  const Mesh_statistics sn = compute_statistics(mesh.data, mesh.boundary);
  REQUIRE(r1.ok());
  REQUIRE(rn.ok());
  CHECK(r1.max > 0.05);
  CHECK(d1 == dn);
  CHECK(r1.mean == rn.mean);
  CHECK(r1.max == rn.max);
  CHECK(r1.max_vertex == rn.max_vertex);
  CHECK(r1.vertices == rn.vertices);
  CHECK(s1.hex.negative > 0);  // the perturbation inverts corners: a real distribution
  CHECK(s1.hex.mean == sn.hex.mean);
  CHECK(s1.hex.min == sn.hex.min);
  CHECK(s1.hex.condition_max == sn.hex.condition_max);
  CHECK(s1.hex.bins.counts == sn.hex.bins.counts);
  CHECK(s1.quad.mean == sn.quad.mean);
  CHECK(s1.quad.negative == sn.quad.negative);
  CHECK(s1.volume == sn.volume);
  CHECK(s1.volume_by_material == sn.volume_by_material);
  CHECK(v1 == material_volumes(mesh.data));
  for (std::size_t m = 0; m < s1.per_material.size(); ++m) {
    CHECK(s1.per_material[m].hex.mean == sn.per_material[m].hex.mean);
    CHECK(s1.per_material[m].quad.mean == sn.per_material[m].quad.mean);
    CHECK(s1.per_material[m].boundary_area == sn.per_material[m].boundary_area);
  }
}
