#include <catch2/catch.hpp>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/pillow_quad_patches.h>
#include <hexflow/quality.h>

using namespace hexflow;

namespace {

Patched_quad_mesh boundary_of(const Hex_mesh_data& data) {
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(data, mesh).ok());
  Boundary_data b;
  REQUIRE(decompose_boundary(mesh, b).ok());
  Patched_quad_mesh q;
  q.points = to_hex_mesh_data(mesh).points;
  for (const Boundary_quad& bq : b.quads) { q.quads.push_back(bq.vertices); q.patch.push_back(bq.patch); }
  return q;
}

double area(const Patched_quad_mesh& m) {
  double a = 0;
  for (const auto& q : m.quads)
    a += quad_area(m.points[static_cast<std::size_t>(q[0])], m.points[static_cast<std::size_t>(q[1])],
                   m.points[static_cast<std::size_t>(q[2])], m.points[static_cast<std::size_t>(q[3])]);
  return a;
}

void check_pillowed(const Patched_quad_mesh& before, const Patched_quad_mesh& after, const Quad_pillow_report& r) {
  REQUIRE(r.ok());
  CHECK(r.doublets_before > 0);
  CHECK(r.doublets_after == 0);
  CHECK(r.new_quads == r.layer_edges);
  CHECK(after.quads.size() == before.quads.size() + r.new_quads);
  CHECK(after.points.size() == before.points.size() + r.new_vertices);
  CHECK(r.min_scaled_jacobian_new_quads > 0);
  // The curves are the same edges: pillowing works inside the patches.
  CHECK(quad_curve_edges(after) == quad_curve_edges(before));
  // Original vertices did not move.
  for (std::size_t v = 0; v < before.points.size(); ++v) CHECK(after.points[v] == before.points[v]);
  CHECK(area(after) == Approx(area(before)).epsilon(0.02));
}

} // namespace

TEST_CASE("pillow quads: staircase sphere in a box: no quad keeps two curve edges", "[mesh][pillow]") {
  const Patched_quad_mesh before = boundary_of(make_nested_spheres(12, {4.3}));
  Patched_quad_mesh m = before;
  const Quad_pillow_report r = pillow_quad_patches(m);
  check_pillowed(before, m, r);
  // The box corners (90 degrees) are pillowed too with the default small angle.
  CHECK(r.excluded_quads == 0);
}

TEST_CASE("pillow quads: Voronoi polycrystal boundary", "[mesh][pillow]") {
  const Patched_quad_mesh before = boundary_of(make_voronoi_polycrystal(12, 8, 5));
  Patched_quad_mesh m = before;
  check_pillowed(before, m, pillow_quad_patches(m));
}

TEST_CASE("pillow quads: small angles are left out, dry run changes nothing", "[mesh][pillow]") {
  const Patched_quad_mesh before = boundary_of(make_grid(2, 2, 2, [](const Point_3d&, Index, Index, Index) { return 0; }));
  Patched_quad_mesh m = before;
  Quad_pillow_parameters p;
  p.small_angle = 100;  // the box corners' 90 degrees count as small now
  const Quad_pillow_report r = pillow_quad_patches(m, p);
  REQUIRE(r.ok());
  CHECK(r.doublets_before == 24);  // the corner quad of each box side quarter
  CHECK(r.excluded_quads == 24);
  CHECK(r.doublets_after == 24);
  Quad_pillow_parameters dry;
  dry.dry_run = true;
  Patched_quad_mesh d = before;
  const Quad_pillow_report rd = pillow_quad_patches(d, dry);
  CHECK(rd.layer_edges > 0);
  CHECK(d.quads == before.quads);
  Patched_quad_mesh bad = before;
  bad.patch.pop_back();
  CHECK(pillow_quad_patches(bad).status == Status::invalid_input);
}
