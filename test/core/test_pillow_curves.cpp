#include <catch2/catch.hpp>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/doublets.h>
#include <hexflow/generators.h>
#include <hexflow/pillow.h>
#include <hexflow/pillow_curves.h>
#include <hexflow/quality.h>

#include "corner_pairs.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

using namespace hexflow;

namespace {

struct Curved {
  Segmented_hex_mesh mesh;
  Boundary_data boundary;
  Pillow_report pillow;
  Pillow_curves_report curves;
  Hex_mesh_data before;  ///< after Algorithm 1, before curve pillowing
  Boundary_data boundary_before;
};

/// A 3^3 grid of material 0 with a column of two cells in its centre,
/// material 1 below material 2: the 1|2 interface is one quad with four
/// curve edges.
Hex_mesh_data column_grid() {
  return make_grid(3, 3, 3, [](const Point_3d&, Index i, Index j, Index k) {
    return i == 1 && j == 1 ? (k == 1 ? 1 : (k == 2 ? 2 : 0)) : 0;
  });
}

/// Boundary quads between materials 1 and 2.
std::size_t interface_quads(const Boundary_data& b) {
  std::size_t n = 0;
  for (const Boundary_quad& q : b.quads) {
    const Patch& p = b.patches[static_cast<std::size_t>(q.patch)];
    n += p.material == 1 && p.other_material == 2;
  }
  return n;
}

/// Algorithm 1 (on every component with `all`, else on those with hex
/// doublets), then curve pillowing.
std::unique_ptr<Curved> run(const Hex_mesh_data& data, Pillow_curves_parameters p = {}, bool all = false) {
  auto r = std::make_unique<Curved>();
  REQUIRE(build_segmented_hex_mesh(data, r->mesh).ok());
  Pillow_parameters pp;
  if (all) pp.selection = Pillow_selection::all;
  r->pillow = pillow(r->mesh, r->boundary, pp);
  REQUIRE(r->pillow.ok());
  r->before = to_hex_mesh_data(r->mesh);
  r->boundary_before = r->boundary;
  p.use_given_boundary = true;
  r->curves = pillow_curves(r->mesh, r->boundary, p);
  return r;
}

std::size_t nonpositive(const Hex_mesh_data& d, std::size_t from) {
  std::size_t n = 0;
  for (std::size_t h = from; h < d.hexes.size(); ++h)
    for (double j : hex_corner_metrics(hex_points(d, static_cast<Index>(h))).jacobian) n += j <= 0;
  return n;
}

/// Edges inside one material (on no boundary quad) with at most two hexes:
/// their two hexes share two faces, and their corners there are flat
/// whatever the placement.
std::size_t interior_edges_of_two_hexes(const Hex_mesh_data& d, const Boundary_data& b) {
  static const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                   {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  auto key = [](Index a, Index c) { return std::make_pair(std::min(a, c), std::max(a, c)); };
  std::map<std::pair<Index, Index>, int> valence;
  for (const Hex& h : d.hexes)
    for (const auto& e : edges) ++valence[key(h[static_cast<std::size_t>(e[0])], h[static_cast<std::size_t>(e[1])])];
  std::set<std::pair<Index, Index>> on_boundary;
  for (const Boundary_quad& q : b.quads)
    for (std::size_t k = 0; k < 4; ++k) on_boundary.insert(key(q.vertices[k], q.vertices[(k + 1) % 4]));
  std::size_t n = 0;
  for (const auto& [e, c] : valence) n += c <= 2 && on_boundary.count(e) == 0;
  return n;
}

/// What every curve-pillowed mesh must satisfy; `volume_tolerance` is 1e-12
/// on planar boundaries.
void check_valid(const Curved& r, double volume_tolerance) {
  REQUIRE(r.curves.ok());
  CHECK(r.mesh.lcc().is_valid());
  const Hex_mesh_data d = to_hex_mesh_data(r.mesh);
  Segmented_hex_mesh again;
  CHECK(build_segmented_hex_mesh(d, again).ok());
  CHECK(r.curves.new_hexes == r.curves.layer_quads);
  CHECK(d.hexes.size() == r.before.hexes.size() + r.curves.new_hexes);
  CHECK(d.points.size() == r.before.points.size() + r.curves.new_vertices);
  // The old vertices keep their places (they are the first ones).
  for (std::size_t v = 0; v < r.before.points.size(); ++v) REQUIRE(d.points[v] == r.before.points[v]);
  // Materials and their volumes.
  const auto v0 = material_volumes(r.before), v1 = material_volumes(d);
  REQUIRE(v0.size() == v1.size());
  for (const auto& [m, vol] : v0) CHECK(v1.at(m) == Approx(vol).epsilon(volume_tolerance));
  CHECK(r.curves.max_volume_change <= volume_tolerance);
  // The reported signs of the new corners are the real ones (the new hexes come last).
  CHECK(nonpositive(d, r.before.hexes.size()) == r.curves.new_nonpositive_corners);
  // The decomposition handed back is the mesh's; doublets recounted.
  Boundary_data fresh;
  REQUIRE(decompose_boundary(r.mesh, fresh).ok());
  CHECK(fresh.vertex_class == r.boundary.vertex_class);
  const Doublet_counts c = count_doublets(d.hexes.size(), fresh);
  CHECK(c.quads_with_two_curve_edges == r.curves.quad_doublets_after);
  CHECK(c.hexes_with_two_faces_on_one_patch == r.curves.hex_doublets_after);
  // Same patches, same curves: the boundary surfaces are kept.
  CHECK(fresh.patches.size() == r.boundary_before.patches.size());
  CHECK(fresh.curves.size() == r.boundary_before.curves.size());
  // No sheet folds round a vertex: no new interior edge of two hexes.
  CHECK(interior_edges_of_two_hexes(d, fresh) == interior_edges_of_two_hexes(r.before, r.boundary_before));
  // No two faces come to share two edges at a vertex.
  CHECK(hexflow_test::locked_corner_pairs(d) == hexflow_test::locked_corner_pairs(r.before));
}

/// Boundary area per material pair: kept when the boundary surfaces are.
std::map<std::pair<int, int>, double> patch_areas(const Hex_mesh_data& d, const Boundary_data& b) {
  std::map<std::pair<int, int>, double> a;
  for (const Boundary_quad& q : b.quads) {
    const Point_3d& x0 = d.points[static_cast<std::size_t>(q.vertices[0])];
    const Point_3d& x1 = d.points[static_cast<std::size_t>(q.vertices[1])];
    const Point_3d& x2 = d.points[static_cast<std::size_t>(q.vertices[2])];
    const Point_3d& x3 = d.points[static_cast<std::size_t>(q.vertices[3])];
    const double u[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
    const double w[3] = {x3[0] - x1[0], x3[1] - x1[1], x3[2] - x1[2]};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const Patch& p = b.patches[static_cast<std::size_t>(q.patch)];
    a[{p.material, p.other_material}] += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return a;
}

} // namespace

TEST_CASE("pillow_curves: a flat two-material interface in a cube: the corner doublets go, nothing else changes",
          "[core][pillow_curves]") {
  // 4x4x4, material 1 for x >= 2: the interface is a 4x4 square meeting the
  // skin along its border; every patch has quads with two curve edges at
  // its corners (90 degrees, pillowed). No hex has two faces on one patch:
  // Algorithm 1 is asked to pillow both components, so that every hex has
  // at most one boundary face.
  auto r = run(make_grid(4, 4, 4, [](const Point_3d& c, Index, Index, Index) { return c[0] > 2 ? 1 : 0; }), {}, true);
  check_valid(*r, 1e-12);
  CHECK(r->curves.quad_doublets_before > 0);
  CHECK(r->curves.quad_doublets_after == 0);
  CHECK(r->curves.hex_doublets_after == 0);
  CHECK(r->curves.new_nonpositive_corners == 0);
  CHECK(r->curves.min_scaled_jacobian_new_hexes > 0.05);  // measured 0.084: thin hexes at the box edges
  CHECK(r->curves.patches_pillowed == r->curves.patches);
  const Hex_mesh_data d = to_hex_mesh_data(r->mesh);
  const auto a0 = patch_areas(r->before, r->boundary_before), a1 = patch_areas(d, r->boundary);
  REQUIRE(a0.size() == a1.size());
  for (const auto& [k, v] : a0) CHECK(a1.at(k) == Approx(v).epsilon(1e-12));
  // All corners of the result are positive.
  CHECK(nonpositive(d, 0) == 0);
}

TEST_CASE("pillow_curves: excluded hexes stay out of the sheet", "[core][pillow_curves]") {
  const Hex_mesh_data grid = make_grid(4, 4, 4, [](const Point_3d& c, Index, Index, Index) { return c[0] > 2 ? 1 : 0; });
  auto full = run(grid, {}, true);
  check_valid(*full, 1e-12);
  REQUIRE(full->curves.quad_doublets_after == 0);
  // Every hex at one corner of the interface square (a fixed vertex of the
  // interface patch, on the skin) is left out.
  const Boundary_data& b = full->boundary_before;
  Index corner = -1;
  for (const Boundary_quad& q : b.quads)
    if (b.patches[static_cast<std::size_t>(q.patch)].other_material >= 0)
      for (Index v : q.vertices)
        if (corner < 0 && b.vertex_class[static_cast<std::size_t>(v)] == Vertex_class::fixed) corner = v;
  REQUIRE(corner >= 0);
  Pillow_curves_parameters p;
  for (std::size_t h = 0; h < full->before.hexes.size(); ++h) {
    const Hex& hx = full->before.hexes[h];
    if (std::find(hx.begin(), hx.end(), corner) != hx.end()) p.excluded_hexes.push_back(static_cast<Index>(h));
  }
  REQUIRE(p.excluded_hexes.size() == 6);  // the hexes at that vertex after Algorithm 1
  auto r = run(grid, p, true);
  check_valid(*r, 1e-12);
  // The doublets at that corner stay, the others go; no sheet there.
  CHECK(r->curves.quad_doublets_after > 0);
  CHECK(r->curves.quad_doublets_after < r->curves.quad_doublets_before);
  CHECK(r->curves.new_hexes < full->curves.new_hexes);
  const Hex_mesh_data d = to_hex_mesh_data(r->mesh);
  for (Index h : p.excluded_hexes) CHECK(d.hexes[static_cast<std::size_t>(h)] == r->before.hexes[static_cast<std::size_t>(h)]);
}

TEST_CASE("pillow_curves: a quad with a small and a flat curve corner is pillowed", "[core][pillow_curves]") {
  // A 3^3 grid of material 0 with a column of two cells in its centre,
  // material 1 below material 2: the 1|2 interface is one quad, bounded by
  // four curve edges. Its corner (2, 1, 2) moves to (1.5, 1.5, 2), onto the
  // segment between its quad neighbours: the quad's corners are 45, 180, 45
  // and 90 degrees. The 180-degree corner is flat and no motion opens it;
  // the sheet does (the 45-degree ones alone would leave the quad out as a
  // real corner of the patch).
  Hex_mesh_data grid = column_grid();
  bool moved = false;
  for (Point_3d& x : grid.points)
    if (x[0] == 2 && x[1] == 1 && x[2] == 2) {
      x = {{1.5, 1.5, 2}};
      moved = true;
    }
  REQUIRE(moved);
  auto r = run(grid, {}, true);
  REQUIRE(r->curves.ok());
  REQUIRE(interface_quads(r->boundary_before) == 1);
  CHECK(interface_quads(r->boundary) == 5);  // the quad and the sheet's four
}

TEST_CASE("pillow_curves: a quad between two curves meeting at both ends at a small angle is left out",
          "[core][pillow_curves]") {
  // The grid of the test above; the 1|2 interface quad's corners (2, 1, 2)
  // and (1, 2, 2) move towards its diagonal, to (1.6, 1.4, 2) and
  // (1.4, 1.6, 2): corners of 22.6, 157.4, 22.6 and 157.4 degrees, a lens
  // like the demo's patches of one quad between two curves. The 157-degree
  // corners are not flat (flat_angle 170): the quad stays a real corner,
  // where a sheet would split its 22.6-degree corners in two. With the
  // earlier rule (flat above 120 degrees) it is pillowed.
  Hex_mesh_data grid = column_grid();
  int moved = 0;
  for (Point_3d& x : grid.points) {
    if (x[0] == 2 && x[1] == 1 && x[2] == 2) x = {{1.6, 1.4, 2}}, ++moved;
    else if (x[0] == 1 && x[1] == 2 && x[2] == 2) x = {{1.4, 1.6, 2}}, ++moved;
  }
  REQUIRE(moved == 2);
  auto r = run(grid, {}, true);
  REQUIRE(r->curves.ok());
  REQUIRE(interface_quads(r->boundary_before) == 1);
  CHECK(interface_quads(r->boundary) == 1);
  CHECK(r->curves.small_angle_quads >= 1);
  Pillow_curves_parameters earlier;
  earlier.flat_angle = 120;
  auto e = run(grid, earlier, true);
  REQUIRE(e->curves.ok());
  CHECK(interface_quads(e->boundary) == 5);
  CHECK(e->curves.small_angle_quads + 1 <= r->curves.small_angle_quads);
}

TEST_CASE("pillow_curves: a three-material staircase: no quad doublet is left", "[core][pillow_curves]") {
  // A diagonal staircase between materials 0 and 1, and a slab of material 2
  // two cells thick on top.
  const Hex_mesh_data grid = make_grid(6, 6, 5, [](const Point_3d& c, Index i, Index j, Index) {
    if (c[2] > 3) return 2;
    return i + j >= 6 ? 1 : 0;
  });
  auto r = run(grid, {}, true);
  check_valid(*r, 1e-12);
  CHECK(r->curves.quad_doublets_before == 72);
  CHECK(r->curves.quad_doublets_after == 0);
  CHECK(r->curves.unassigned_hexes == 0);
  CHECK(r->curves.hex_doublets_after <= r->curves.hex_doublets_before);
  const Hex_mesh_data d = to_hex_mesh_data(r->mesh);
  const auto a0 = patch_areas(r->before, r->boundary_before), a1 = patch_areas(d, r->boundary);
  for (const auto& [k, v] : a0) CHECK(a1.at(k) == Approx(v).epsilon(1e-12));
  // With Algorithm 1 on the components with hex doublets only, the slab of
  // material 2 (none) keeps hexes with faces on two patches: they are in no
  // slab, and the doublets of its box edges stay.
  auto partial = run(grid);
  check_valid(*partial, 1e-12);
  CHECK(partial->curves.unassigned_hexes > 0);
  CHECK(partial->curves.quad_doublets_after > 0);
  CHECK(partial->curves.quad_doublets_after < partial->curves.quad_doublets_before);
}

TEST_CASE("pillow_curves: a snapped polycrystal (demo-style, 14^3, 8 grains)", "[core][pillow_curves]") {
  std::vector<Point_3d> seeds;
  Hex_mesh_data input = make_voronoi_polycrystal(14, 8, 1, &seeds);
  snap_to_voronoi_interfaces(input, seeds, 0.05, 2, 0.75);
  auto r = run(input);
  // Non-planar interface quads: the split changes the volumes a little.
  check_valid(*r, 2e-3);
  INFO("quad doublets " << r->curves.quad_doublets_before << " -> " << r->curves.quad_doublets_after
                        << ", new non-positive corners " << r->curves.new_nonpositive_corners);
  CHECK(r->curves.quad_doublets_before > 300);
  CHECK(r->curves.quad_doublets_after * 5 <= r->curves.quad_doublets_before);  // measured 354 -> 66
  // What is left are the real corners (small angles, left out by design)
  // and quads whose hexes had to leave the slab.
  CHECK(r->curves.small_angle_quads > 0);
  CHECK(r->curves.quad_doublets_after <= r->curves.small_angle_quads + r->curves.excluded_hexes);
  CHECK(r->curves.hex_doublets_after <= r->curves.hex_doublets_before);
  // Deterministic: the same input gives the same mesh.
  auto again = run(input);
  REQUIRE(again->curves.ok());
  const Hex_mesh_data d1 = to_hex_mesh_data(r->mesh), d2 = to_hex_mesh_data(again->mesh);
  CHECK(d1.points == d2.points);
  CHECK(d1.hexes == d2.hexes);
  CHECK(d1.materials == d2.materials);
}

TEST_CASE("pillow_curves: no copy leaves the mesh's bounding box", "[core][pillow_curves]") {
  // A copy moved beyond a box side is outside the mesh: its new hexes start
  // inverted, and next to a thin layer of Algorithm 1 along the side the
  // optimiser pressed it back onto the side, flat (half the negative
  // corners left on the 1M input). Its offset is halved until it is inside.
  // These snapped 12^3 polycrystals had 8 and 5 such copies.
  for (std::uint64_t seed : {5, 4}) {
    std::vector<Point_3d> seeds;
    Hex_mesh_data input = make_voronoi_polycrystal(12, 8, seed, &seeds);
    snap_to_voronoi_interfaces(input, seeds, 0.05, 2, 0.75);
    Point_3d lo = input.points[0], hi = input.points[0];
    for (const Point_3d& x : input.points)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], x[k]);
        hi[k] = std::max(hi[k], x[k]);
      }
    auto r = run(input);
    REQUIRE(r->curves.ok());
    REQUIRE(r->curves.new_hexes > 0);
    const Hex_mesh_data d = to_hex_mesh_data(r->mesh);
    std::size_t outside = 0;  // the copies on the box sides are on them up to rounding
    for (const Point_3d& x : d.points)
      for (int k = 0; k < 3; ++k)
        if (x[k] < lo[k] - 1e-9 || x[k] > hi[k] + 1e-9) {
          ++outside;
          break;
        }
    INFO("seed " << seed);
    CHECK(outside == 0);
  }
}

TEST_CASE("pillow_curves: min_slide_entry leaves out the clusters whose slide does not enter the layer",
          "[core][pillow_curves]") {
  // Copies of boundary vertices slide along their patch. A cluster whose
  // slide enters one of its layer quads by less than min_slide_entry (the
  // cosine with the quad's inward normal) is left out, and its quad
  // doublets stay. The default 0.01 places every slide that is not
  // (nearly) parallel to a layer quad or against it; 0.1 (the earlier rule)
  // also leaves out slides within about 6 degrees of parallel.
  REQUIRE(Pillow_curves_parameters().min_slide_entry == 0.01);
  std::vector<Point_3d> seeds;
  Hex_mesh_data input = make_voronoi_polycrystal(14, 8, 1, &seeds);
  snap_to_voronoi_interfaces(input, seeds, 0.05, 2, 0.75);
  std::map<double, std::unique_ptr<Curved>> runs;
  for (double entry : {0.01, 0.1, 0.5}) {
    Pillow_curves_parameters p;
    p.min_slide_entry = entry;
    runs[entry] = run(input, p);
    check_valid(*runs[entry], 2e-3);
  }
  const Pillow_curves_report &r0 = runs[0.01]->curves, &r1 = runs[0.1]->curves, &r5 = runs[0.5]->curves;
  INFO("quad doublets left " << r0.quad_doublets_after << " / " << r1.quad_doublets_after << " / "
                             << r5.quad_doublets_after << ", excluded hexes " << r0.excluded_hexes << " / "
                             << r1.excluded_hexes << " / " << r5.excluded_hexes);
  CHECK(r0.quad_doublets_before == r1.quad_doublets_before);
  CHECK(r0.quad_doublets_after < r1.quad_doublets_after);
  CHECK(r1.quad_doublets_after < r5.quad_doublets_after);
  CHECK(r0.excluded_hexes < r1.excluded_hexes);
  CHECK(r1.excluded_hexes < r5.excluded_hexes);
  CHECK(r0.new_hexes > r1.new_hexes);
}

TEST_CASE("pillow_curves: off-diagonal slides place more clusters", "[core][pillow_curves]") {
  // A boundary copy may slide off its quad's diagonal (bilinear points
  // (t, k t) and (k t, t)) where the slab's side faces are tilted. (After
  // Algorithm 1 even a voxel staircase has tilted layer faces at its new
  // corner hexes; the pipeline's staircase rule is tested in test_improve.)
  std::vector<Point_3d> seeds;
  Hex_mesh_data snapped = make_voronoi_polycrystal(14, 8, 1, &seeds);
  snap_to_voronoi_interfaces(snapped, seeds, 0.05, 2, 0.75);
  Pillow_curves_parameters off;
  off.off_diagonal_slides = false;
  auto on_run = run(snapped), off_run = run(snapped, off);
  check_valid(*on_run, 2e-3);
  check_valid(*off_run, 2e-3);
  INFO("quad doublets left " << on_run->curves.quad_doublets_after << " / " << off_run->curves.quad_doublets_after
                             << ", excluded hexes " << on_run->curves.excluded_hexes << " / "
                             << off_run->curves.excluded_hexes);
  CHECK(on_run->curves.quad_doublets_after < off_run->curves.quad_doublets_after);  // measured 44 / 45
  CHECK(on_run->curves.excluded_hexes < off_run->curves.excluded_hexes);            // measured 42 / 48
}

TEST_CASE("pillow_curves: the sheet never closes round a vertex with two quads", "[core][pillow_curves]") {
  // Where a grain touches itself diagonally along an edge, the sheet could
  // close round a vertex with two quads: the edge from the vertex to its copy
  // then has two hexes sharing two faces (flat corners whatever the
  // placement). Those clusters are left out. This input had two such edges
  // without that rule (measured).
  std::vector<Point_3d> seeds;
  Hex_mesh_data input = make_voronoi_polycrystal(10, 8, 2, &seeds);
  snap_to_voronoi_interfaces(input, seeds, 0.05, 2, 0.75);
  auto r = run(input);
  check_valid(*r, 2e-3);  // no new interior edge of two hexes
  CHECK(r->curves.excluded_hexes > 0);
  CHECK(r->curves.quad_doublets_after * 4 <= r->curves.quad_doublets_before);  // measured 273 -> 57
}

TEST_CASE("pillow_curves: dry run and bad parameters leave the mesh untouched", "[core][pillow_curves]") {
  const Hex_mesh_data grid = make_grid(4, 4, 4, [](const Point_3d& c, Index, Index, Index) { return c[1] > 2 ? 1 : 0; });
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(grid, mesh).ok());
  Boundary_data b;
  REQUIRE(pillow(mesh, b).ok());
  const Hex_mesh_data d0 = to_hex_mesh_data(mesh);
  SECTION("dry run") {
    Pillow_curves_parameters p;
    p.dry_run = true;
    const Pillow_curves_report r = pillow_curves(mesh, b, p);
    REQUIRE(r.ok());
    CHECK(r.quad_doublets_before > 0);
    CHECK(r.quad_doublets_after == r.quad_doublets_before);
    CHECK(r.layer_quads > 0);
    CHECK(r.new_hexes == 0);
  }
  SECTION("bad parameters") {
    for (double offset : {0.0, -0.1, 0.6}) {
      Pillow_curves_parameters p;
      p.offset = offset;
      CHECK(pillow_curves(mesh, b, p).status == Status::invalid_input);
    }
    for (double angle : {-1.0, 181.0, std::nan("")}) {
      Pillow_curves_parameters p;
      p.small_angle = angle;
      CHECK(pillow_curves(mesh, b, p).status == Status::invalid_input);
      Pillow_curves_parameters f;
      f.flat_angle = angle;
      const Pillow_curves_report r = pillow_curves(mesh, b, f);
      CHECK(r.status == Status::invalid_input);
      CHECK(r.message.find("flat_angle") != std::string::npos);
    }
    for (double entry : {-0.2, 1.5, std::nan("")}) {
      Pillow_curves_parameters p;
      p.min_slide_entry = entry;
      const Pillow_curves_report r = pillow_curves(mesh, b, p);
      CHECK(r.status == Status::invalid_input);
      CHECK(r.message.find("min_slide_entry") != std::string::npos);
    }
    for (Index h : {Index(-1), static_cast<Index>(d0.hexes.size())}) {
      Pillow_curves_parameters p;
      p.excluded_hexes = {0, h};
      const Pillow_curves_report r = pillow_curves(mesh, b, p);
      CHECK(r.status == Status::invalid_input);
      CHECK(r.message.find("excluded hex " + std::to_string(h) + " is not in the mesh") != std::string::npos);
    }
  }
  SECTION("a given boundary that does not fit") {
    Boundary_data wrong = b;
    wrong.quads.pop_back();
    Pillow_curves_parameters p;
    p.use_given_boundary = true;
    const Pillow_curves_report r = pillow_curves(mesh, wrong, p);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("use_given_boundary") != std::string::npos);
  }
  const Hex_mesh_data d1 = to_hex_mesh_data(mesh);
  CHECK(d1.points == d0.points);
  CHECK(d1.hexes == d0.hexes);
}
