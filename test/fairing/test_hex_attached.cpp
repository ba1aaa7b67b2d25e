// The fairing stages on the boundary of real segmented hex meshes (built in
// the LCC and decomposed), with and without the hex mesh attached. The only
// test file of the module that includes the LCC.

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/improve_surface.h>
#include <hexflow/interface_metrics.h>
#include <hexflow/pillow.h>
#include <hexflow/internal/Surface_fairer.h>
#include <hexflow/quality.h>
#include <hexflow/regularize.h>
#include <hexflow/smooth_surface_patches.h>
#include <hexflow/statistics.h>
#include <hexflow/surface_generators.h>
#include <hexflow/surface_statistics.h>

#include <array>
#include <set>
#include <algorithm>
#include <cmath>

using namespace hexflow;

namespace {

struct Decomposed {
  Hex_mesh_data data;
  Boundary_data boundary;
  Quad_surface surface;
};

Decomposed decompose(Hex_mesh_data data, bool box_sides = true) {
  Decomposed d;
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(data, mesh).ok());
  d.data = to_hex_mesh_data(mesh);
  Decomposition_options o;
  o.split_box_sides = box_sides;
  REQUIRE(decompose_boundary(mesh, d.boundary, o).ok());
  REQUIRE(make_quad_surface(d.data, d.boundary, d.surface).ok());
  return d;
}

} // namespace

TEST_CASE("make_quad_surface: a staircase ball's boundary equals the one made from voxels", "[fairing][hex]") {
  // (Without box sides: the ball's extreme faces would be patches of their own.)
  const Decomposed d = decompose(make_nested_spheres(14, {5.5}, true), false);
  const Quad_surface voxels = make_voxel_ball_surface(14, 5.5);
  CHECK(d.surface.quads.size() == voxels.quads.size());
  CHECK(d.surface.count(Vertex_class::surface) == voxels.count(Vertex_class::surface));
  CHECK(d.surface.curves.empty());
  const Surface_statistics a = compute_surface_statistics(d.surface), b = compute_surface_statistics(voxels);
  CHECK(a.area == b.area);
  CHECK(a.volume == Approx(b.volume).epsilon(1e-14));
  CHECK(a.jacobian.fine_bins.counts == b.jacobian.fine_bins.counts);
  // The enclosed volume is the sum of the hex volumes.
  CHECK(a.volume == Approx(compute_statistics(d.data, d.boundary).volume).epsilon(1e-13));
}

TEST_CASE("make_quad_surface: per-material volumes of the Fig. 1 cube", "[fairing][hex]") {
  Hex_mesh_data cube = make_eight_material_cube(6);
  perturb_vertices(cube, 0.3, 5);
  const Decomposed d = decompose(cube);
  const Surface_statistics s = compute_surface_statistics(d.surface);
  const Mesh_statistics m = compute_statistics(d.data, d.boundary);
  CHECK(s.closed);
  REQUIRE(s.volume_by_material.size() == 8);
  for (const auto& kv : s.volume_by_material) {
    CAPTURE(kv.first);
    CHECK(kv.second == Approx(m.volume_by_material.at(kv.first)).epsilon(1e-12));
  }
  CHECK(s.volume == Approx(216).epsilon(1e-12));
}

TEST_CASE("improve_surface: fixed vertices never move, attached hexes do not invert", "[fairing][hex]") {
  Hex_mesh_data cube = make_eight_material_cube(8);
  perturb_vertices(cube, 0.3, 2);
  Decomposed d = decompose(cube);
  const Quad_surface start = d.surface;
  const std::vector<Hex_corners> corners_before = hex_corner_metrics(d.data);

  Improve_surface_parameters p;
  p.steps = 40;
  p.regularize_every = 20;
  p.initial_regularization_iterations = 20;
  const Fairing_report r = improve_surface(d.surface, d.data, p);
  REQUIRE(r.ok());
  CHECK(r.curve_steps == 40);

  std::size_t moved_curve = 0, moved_surface = 0;
  for (std::size_t v = 0; v < start.points.size(); ++v) {
    const Vertex_class c = start.vertex_class[v];
    if (c == Vertex_class::fixed) CHECK(d.surface.points[v] == start.points[v]);
    moved_curve += c == Vertex_class::curve && d.surface.points[v] != start.points[v];
    moved_surface += c == Vertex_class::surface && d.surface.points[v] != start.points[v];
    CHECK(d.data.points[v] == d.surface.points[v]);  // written to the hex mesh too (interior vertices: as followed)
  }
  CHECK(moved_curve > 0.9 * static_cast<double>(start.count(Vertex_class::curve)));
  CHECK(moved_surface > 0.9 * static_cast<double>(start.count(Vertex_class::surface)));

  // No positive corner became non-positive.
  const std::vector<Hex_corners> corners_after = hex_corner_metrics(d.data);
  std::size_t inverted = 0;
  for (std::size_t h = 0; h < corners_after.size(); ++h)
    for (int c = 0; c < 8; ++c)
      inverted += corners_before[h].jacobian[c] > 0 && !(corners_after[h].jacobian[c] > 0);
  CHECK(inverted == 0);
  CHECK(r.moves > 0);
  CHECK(r.hex_certified_moves > r.moves / 2);  // most hex checks were spared by the per-step bound
  CHECK(r.after.jacobian.min > r.before.jacobian.min);

  // Without the hex mesh the same run moves the same vertices, unguarded.
  Quad_surface free = start;
  const Fairing_report rf = improve_surface(free, p);
  REQUIRE(rf.ok());
  CHECK(rf.refused_moves == 0);
  CHECK(rf.shortened_moves == 0);
  for (std::size_t v = 0; v < start.points.size(); ++v)
    if (start.vertex_class[v] == Vertex_class::fixed) CHECK(free.points[v] == start.points[v]);
}

TEST_CASE("improve_surface: the same result for any number of threads", "[fairing][hex]") {
  // The fits and the per-step certificates run in parallel; the moves, and
  // so every point, must not depend on how many threads there are.
  Hex_mesh_data poly = make_voronoi_polycrystal(12, 6, 1);
  perturb_vertices(poly, 0.3, 5);
  const Decomposed d = decompose(poly);
  Improve_surface_parameters p;
  p.steps = 60;
  p.regularize_every = 30;
  p.initial_regularization_iterations = 20;
  Quad_surface s1 = d.surface, s2 = d.surface;
  Hex_mesh_data h1 = d.data, h2 = d.data;
  Fairing_report r1;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    r1 = improve_surface(s1, h1, p);
  }
  const Fairing_report r2 = improve_surface(s2, h2, p);
  REQUIRE(r1.ok());
  REQUIRE(r2.ok());
  CHECK(s1.points != d.surface.points);
  CHECK(s1.points == s2.points);
  CHECK(h1.points == h2.points);
  CHECK(r1.moves == r2.moves);
  CHECK(r1.refused_moves == r2.refused_moves);
  CHECK(r1.shortened_moves == r2.shortened_moves);
  CHECK(r1.flow_quad_refused_moves == r2.flow_quad_refused_moves);
  CHECK(r1.wider_ring_fits == r2.wider_ring_fits);
  CHECK(r1.planar_fits == r2.planar_fits);
  // The certificates too (the hex ones are decided in parallel rounds that
  // read only the masks at each round's start).
  CHECK(r1.hex_certified_moves == r2.hex_certified_moves);
  CHECK(r1.quad_certified_moves == r2.quad_certified_moves);
  CHECK(r1.refused_moves + r1.shortened_moves > 0);  // the hex guard had work to do
  CHECK(r1.hex_certified_moves > 0);
  CHECK(r1.quad_certified_moves > 0);
}

namespace {
// The doublet corners of a surface: (a, v, b) of a quad whose edges v-a and
// v-b both lie on curves, and their angles at v (degrees).
std::vector<std::array<Index, 3>> doublet_corners(const Quad_surface& s) {
  std::set<std::pair<Index, Index>> ce;
  for (const Curve& c : s.curves)
    for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i)
      ce.insert(std::minmax(c.vertices[i], c.vertices[i + 1]));
  std::vector<std::array<Index, 3>> out;
  for (const Boundary_quad& q : s.quads)
    for (int k = 0; k < 4; ++k) {
      const Index v = q.vertices[k], a = q.vertices[(k + 3) % 4], b = q.vertices[(k + 1) % 4];
      if (ce.count(std::minmax(v, a)) && ce.count(std::minmax(v, b))) out.push_back({{a, v, b}});
    }
  return out;
}
double corner_angle(const Quad_surface& s, const std::array<Index, 3>& d) {
  const Point_3d& x = s.points[d[1]];
  const Point_3d e{{s.points[d[0]][0] - x[0], s.points[d[0]][1] - x[1], s.points[d[0]][2] - x[2]}};
  const Point_3d f{{s.points[d[2]][0] - x[0], s.points[d[2]][1] - x[1], s.points[d[2]][2] - x[2]}};
  const Point_3d c{{e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]}};
  return std::atan2(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), e[0] * f[0] + e[1] * f[1] + e[2] * f[2]) * 180 /
         M_PI;
}
} // namespace

TEST_CASE("improve_surface: max_doublet_angle keeps the doublet corners from opening beyond it", "[fairing][hex]") {
  // A perturbed polycrystal (12^3, 6 grains) has quads with two edges on
  // curves; the curve flow straightens the curves through them and opens
  // those corners towards 180 degrees (a flat quad and flat hexes there).
  Hex_mesh_data poly = make_voronoi_polycrystal(12, 6, 1);
  perturb_vertices(poly, 0.3, 5);
  const Decomposed d = decompose(poly);
  const auto doublets = doublet_corners(d.surface);
  REQUIRE(doublets.size() > 50);
  Improve_surface_parameters p;
  REQUIRE(p.curves.moves.max_doublet_angle == 180);
  p.steps = 60;
  p.regularize_every = 30;
  p.initial_regularization_iterations = 20;
  // The largest angle reached by a doublet corner that started at or below 150 degrees.
  auto widest = [&](const Quad_surface& s) {
    double w = 0;
    for (const auto& c : doublets)
      if (corner_angle(d.surface, c) <= 150) w = std::max(w, corner_angle(s, c));
    return w;
  };
  Quad_surface s_off = d.surface, s_on = d.surface;
  Hex_mesh_data h_off = d.data, h_on = d.data;
  const Fairing_report off = improve_surface(s_off, h_off, p);
  REQUIRE(off.ok());
  CHECK(off.doublet_refused_moves + off.doublet_shortened_moves == 0);
  CHECK(widest(s_off) > 170);
  p.curves.moves.max_doublet_angle = p.regularization.moves.max_doublet_angle = p.smoothing.moves.max_doublet_angle = 150;
  const Fairing_report on = improve_surface(s_on, h_on, p);
  REQUIRE(on.ok());
  CHECK(on.doublet_refused_moves + on.doublet_shortened_moves > 0);
  CHECK(widest(s_on) <= 150 + 1e-9);
  // and none opened wider than it started
  for (const auto& c : doublets) CHECK(corner_angle(s_on, c) <= std::max(150.0, corner_angle(d.surface, c)) + 1e-9);
  // Out of [90, 180]: refused.
  for (double a : {80.0, 190.0}) {
    Improve_surface_parameters bad = p;
    bad.curves.moves.max_doublet_angle = a;
    Quad_surface s = d.surface;
    Hex_mesh_data h = d.data;
    CHECK(improve_surface(s, h, bad).status == Status::invalid_input);
    CHECK(s.points == d.surface.points);
  }
}

namespace {
std::size_t newly_inverted(const std::vector<Hex_corners>& before, const Hex_mesh_data& mesh) {
  const std::vector<Hex_corners> after = hex_corner_metrics(mesh);
  std::size_t n = 0;
  for (std::size_t h = 0; h < after.size(); ++h)
    for (int c = 0; c < 8; ++c) n += before[h].jacobian[c] > 0 && !(after[h].jacobian[c] > 0);
  return n;
}
} // namespace

TEST_CASE("smooth_surface_patches: moves that would invert an attached hex are shortened or refused", "[fairing][hex]") {
  // A staircase ball of radius 4.5 under MCF for 60 steps: it would shrink
  // by more than a cell and crush its outer hexes.
  const Hex_mesh_data ball = make_nested_spheres(12, {4.5}, true);
  Surface_smoothing_parameters p;
  p.flow = Surface_flow::mcf;
  p.steps = 60;
  Decomposed guarded = decompose(ball, false);
  const std::vector<Hex_corners> before = hex_corner_metrics(guarded.data);
  const Fairing_report r = smooth_surface_patches(guarded.surface, guarded.data, p);
  REQUIRE(r.ok());
  CHECK(newly_inverted(before, guarded.data) == 0);
  CHECK(r.shortened_moves > 0);
  CHECK(r.refused_moves > 0);
  CHECK(r.hex_certified_moves > 0);  // the per-step hex bound spared some exact checks, and no corner folded
  // Unguarded, the same steps invert corners.
  Decomposed unguarded = decompose(ball, false);
  const Fairing_report ru = smooth_surface_patches(unguarded.surface, p);
  INFO(ru.message);
  REQUIRE(ru.ok());
  unguarded.data.points = unguarded.surface.points;
  CHECK(newly_inverted(before, unguarded.data) > 0);
}

TEST_CASE("improve_surface: the attached hex mesh must match the surface", "[fairing][hex]") {
  Decomposed d = decompose(make_eight_material_cube(4));
  d.data.points[static_cast<std::size_t>(d.surface.quads[0].vertices[0])][0] += 0.1;
  const Fairing_report r = improve_surface(d.surface, d.data);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("disagree") != std::string::npos);
}

TEST_CASE("pillow_quad_surface: a polycrystal boundary loses its quad doublets, keeps its vertices and curves",
          "[fairing][hex][pillow]") {
  Decomposed d = decompose(make_voronoi_polycrystal(12, 6, 3));
  const Quad_surface before = d.surface;
  const Surface_statistics s0 = compute_surface_statistics(before);
  REQUIRE(s0.quad_doublets > 0);
  Quad_surface s = before;
  const Quad_pillow_report r = pillow_quad_surface(s);
  REQUIRE(r.ok());
  CHECK(r.doublets_before == s0.quad_doublets);
  CHECK(r.doublets_after == 0);
  CHECK(check_quad_surface(s).empty());
  CHECK(s.points.size() == before.points.size() + r.new_vertices);
  CHECK(s.quads.size() == before.quads.size() + r.new_quads);
  std::vector<char> on(s.points.size(), 0);
  for (const Boundary_quad& q : s.quads)
    for (Index v : q.vertices) on[static_cast<std::size_t>(v)] = 1;
  for (std::size_t v = 0; v < before.points.size(); ++v) {
    CHECK(s.points[v] == before.points[v]);  // nothing moved, ids kept
    // Merged folded pairs can take a vertex off every quad (a pinch at a
    // non-manifold edge opens); the others keep their class.
    if (on[v]) CHECK(s.vertex_class[v] == before.vertex_class[v]);
  }
  for (std::size_t v = before.points.size(); v < s.points.size(); ++v) CHECK(s.vertex_class[v] == Vertex_class::surface);
  CHECK(s.curves.size() <= before.curves.size());
  const Surface_statistics s1 = compute_surface_statistics(s);
  CHECK(s1.quad_doublets == 0);
  for (const auto& kv : s0.volume_by_material) CHECK(s1.volume_by_material.at(kv.first) == Approx(kv.second).epsilon(1e-2));

  // improve_surface() keeps the number of vertices; with unguarded flows,
  // far fewer corners fold over on the pillowed surface than without
  // pillowing (with the flow quad guard, the default, neither folds).
  const std::size_t n = s.points.size();
  Improve_surface_parameters unguarded;
  unguarded.smoothing.moves.keep_quad_corners_positive = false;
  unguarded.curves.moves.keep_quad_corners_positive = false;
  Quad_surface sg = s;
  const Fairing_report f = improve_surface(s, unguarded);
  REQUIRE(f.ok());
  CHECK(s.points.size() == n);
  CHECK(f.after.quad_doublets == 0);
  const Fairing_report fg = improve_surface(sg);
  REQUIRE(fg.ok());
  CHECK(fg.after.jacobian.negative == 0);
  Quad_surface plain = before;
  const Fairing_report fp = improve_surface(plain, unguarded);
  REQUIRE(fp.ok());
  CHECK(fp.after.quad_doublets > 0);
  CHECK(5 * f.after.jacobian.negative < fp.after.jacobian.negative);  // measured: 6 against 56

  // A surface without doublets (one patch, no curve) is left as it is.
  Quad_surface ball = make_voxel_ball_surface(12, 4.5);
  const Quad_surface ball0 = ball;
  const Quad_pillow_report rb = pillow_quad_surface(ball);
  REQUIRE(rb.ok());
  CHECK(rb.new_quads == 0);
  CHECK(ball.points == ball0.points);
  CHECK(ball.quads.size() == ball0.quads.size());
}

TEST_CASE("regularize_boundary: no quad corner folds on a pillowed polycrystal boundary", "[fairing][hex][pillow]") {
  // make_voronoi_polycrystal(16, 8, 1), pillowed as `hexflow improve-surface`
  // does: the pillowing leaves 3 negative corners (copies at staircase bends);
  // without the quad guard the regularization folds 53 thin layer quads'
  // corners, with it none, and it opens the 3 it was given.
  const Decomposed d = decompose(make_voronoi_polycrystal(16, 8, 1));
  Quad_surface pillowed = d.surface;
  REQUIRE(pillow_quad_surface(pillowed).ok());
  const std::size_t given = compute_surface_statistics(pillowed).jacobian.negative;
  CHECK(given <= 3);
  Regularization_parameters p;
  p.iterations = 50;  // improve_surface()'s first pass
  Quad_surface s = pillowed;
  Fairing_report r = regularize_boundary(s, p);
  REQUIRE(r.ok());
  CHECK(r.quad_refused_moves + r.quad_shortened_moves > 0);
  CHECK(compute_surface_statistics(s).jacobian.negative == 0);
  // Unguarded (the old behaviour): folds.
  Quad_surface u = pillowed;
  p.keep_quad_corners_positive = false;
  REQUIRE(regularize_boundary(u, p).ok());
  CHECK(compute_surface_statistics(u).jacobian.negative > given);
}

TEST_CASE("improve_surface: the flows fold no quad corner on a pillowed polycrystal boundary", "[fairing][hex][pillow]") {
  // make_voronoi_polycrystal(16, 8, 1), pillowed, default SDF (400 steps,
  // regularized every 100). The regularization leaves no negative corner;
  // unguarded, the flow steps fold 2 thin pillow quads' corners (measured:
  // SDF 2, AMCF 1); with the flow quad guard (the default) none.
  const Decomposed d = decompose(make_voronoi_polycrystal(16, 8, 1));
  Quad_surface pillowed = d.surface;
  REQUIRE(pillow_quad_surface(pillowed).ok());
  Improve_surface_parameters p;
  CHECK(p.smoothing.moves.keep_quad_corners_positive);
  CHECK(p.curves.moves.keep_quad_corners_positive);
  Quad_surface s = pillowed;
  Fairing_report r = improve_surface(s, p);
  REQUIRE(r.ok());
  CHECK(r.flow_quad_refused_moves + r.flow_quad_shortened_moves > 0);
  // Most flow moves are certified by the per-step bound (no exact check).
  CHECK(r.quad_certified_moves > r.moves / 4);
  CHECK(compute_surface_statistics(s).jacobian.negative == 0);
  CHECK(to_json(r).find("\"flow_quad_guard_refused\": " + std::to_string(r.flow_quad_refused_moves)) !=
        std::string::npos);
  // Unguarded flows (the old behaviour): folds.
  Quad_surface u = pillowed;
  p.smoothing.moves.keep_quad_corners_positive = false;
  p.curves.moves.keep_quad_corners_positive = false;
  const Fairing_report ru = improve_surface(u, p);
  REQUIRE(ru.ok());
  CHECK(ru.flow_quad_refused_moves + ru.flow_quad_shortened_moves == 0);
  CHECK(compute_surface_statistics(u).jacobian.negative > 0);
}

TEST_CASE("improve_surface: Willmore flow completes on a polycrystal with one-voxel fins", "[fairing][hex][pillow]") {
  // make_voronoi_polycrystal(16, 30, 1), pillowed as `hexflow improve-surface`
  // does, default WF run (400 steps, regularized every 100). Its staircase
  // has one-voxel fins (K ~ 0, |H| l_i > 1.6) where the cubic term
  // 2H(H^2 - K) outgrows the damping: with the term unlimited (the paper's
  // flow, willmore_curvature_limit = 0, the behaviour before the limit) a fin
  // runs away until the outliers end the run (solver_failed, points
  // restored). With the default limit the term is dropped there, the run
  // completes with no outlier, bounded moves and grain volumes kept about
  // as well as by SDF (measured on the same input: SDF 1.85 %, WF 1.58 %
  // largest grain change; with the term clipped to the bound instead of
  // dropped, WF changed one grain by 18 %).
  const Decomposed d = decompose(make_voronoi_polycrystal(16, 30, 1));
  Quad_surface pillowed = d.surface;
  REQUIRE(pillow_quad_surface(pillowed).ok());
  const Surface_statistics before = compute_surface_statistics(pillowed);
  Improve_surface_parameters p;
  p.smoothing.flow = Surface_flow::wf;
  CHECK(p.smoothing.willmore_curvature_limit == 0.5);
  Quad_surface u = pillowed;
  p.smoothing.willmore_curvature_limit = 0;
  const Fairing_report ru = improve_surface(u, p);
  CHECK(ru.status == Status::solver_failed);
  CHECK(ru.willmore_limited_moves == 0);
  CHECK(u.points == pillowed.points);

  Quad_surface s = pillowed;
  p.smoothing.willmore_curvature_limit = 0.5;
  const Fairing_report r = improve_surface(s, p);
  INFO(r.message);
  REQUIRE(r.ok());
  CHECK(r.flow_steps == 400);
  CHECK(r.willmore_limited_moves > 0);
  CHECK(r.outlier_moves == 0);
  // Bounded: no vertex ends farther than 2 voxels from its start
  // (measured 1.19; a runaway fin leaves by 10 edge lengths per step).
  CHECK(r.max_displacement < 2);
  const Surface_statistics after = compute_surface_statistics(s);
  CHECK(after.jacobian.negative == 0);
  CHECK(after.area < before.area);
  double worst = 0;  // the largest relative change of one grain's volume
  for (const auto& kv : before.volume_by_material)
    worst = std::max(worst, std::fabs(after.volume_by_material.at(kv.first) - kv.second) / kv.second);
  INFO("largest grain volume change " << worst);
  CHECK(worst < 0.025);
  CHECK(to_json(r).find("\"willmore_limited\": " + std::to_string(r.willmore_limited_moves)) != std::string::npos);
}

TEST_CASE("hex_corner_positive: the sign of hex_corner_metric's Jacobian, also near zero", "[fairing][hex]") {
  Random rng(7);
  int near_zero = 0;
  for (int t = 0; t < 20000; ++t) {
    Point_3d x[4];
    for (auto& p : x)
      for (double& c : p) c = rng.uniform(-1, 1) * (t % 3 == 0 ? 1e6 : 1.0);
    if (t % 2 == 1) {
      // Nearly coplanar: xc in the plane of xi, xa, xb, plus a tiny offset
      // (or none), so that the static filter cannot decide.
      const double a = rng.uniform(-1, 1), b = rng.uniform(-1, 1);
      for (int i = 0; i < 3; ++i)
        x[3][i] = x[0][i] + a * (x[1][i] - x[0][i]) + b * (x[2][i] - x[0][i]) +
                  (t % 4 == 1 ? 0.0 : rng.uniform(-1, 1) * 1e-15 * std::fabs(x[0][i] + 1));
      ++near_zero;
    }
    if (t % 97 == 0) x[2] = x[0];  // a vanishing edge
    const bool want = hex_corner_metric(x[0], x[1], x[2], x[3]).jacobian > 0;
    CAPTURE(t);
    CHECK(internal::hex_corner_positive(x[0], x[1], x[2], x[3]) == want);
  }
  CHECK(near_zero == 10000);
  const Point_3d o{{0, 0, 0}}, ex{{1, 0, 0}}, ey{{0, 1, 0}}, ez{{0, 0, 1}}, nan{{std::nan(""), 0, 0}};
  CHECK(internal::hex_corner_positive(o, ex, ey, ez));
  CHECK_FALSE(internal::hex_corner_positive(o, ey, ex, ez));
  CHECK_FALSE(internal::hex_corner_positive(o, ex, ey, nan));
  CHECK_FALSE(internal::hex_corner_positive(o, o, ey, ez));
}

TEST_CASE("improve_surface: the material volume change history follows the grains and not the box",
          "[fairing][hex]") {
  // MCF on a 12^3 six-grain polycrystal with box sides: the box does not
  // change, so the total enclosed volume stays flat, while the grains
  // exchange volume (MCF shrinks the convex side of every interface).
  Decomposed d = decompose(make_voronoi_polycrystal(12, 6, 3));
  Improve_surface_parameters p;
  p.steps = 30;
  p.regularize_every = 0;
  p.initial_regularization_iterations = 0;
  p.smoothing.flow = Surface_flow::mcf;
  const std::map<int, double> v0 = enclosed_volumes(d.surface);
  const Fairing_report r = improve_surface(d.surface, p);
  REQUIRE(r.ok());
  REQUIRE(r.material_volume_change_history.size() == r.volume_history.size());
  REQUIRE(r.volume_history.size() == 31);
  CHECK(r.material_volume_change_history.front() == 0);
  const std::map<int, double> v1 = enclosed_volumes(d.surface);
  double largest = 0;
  for (const auto& kv : v0) largest = std::max(largest, std::fabs(v1.at(kv.first) - kv.second) / kv.second);
  CHECK(largest > 0.005);
  CHECK(r.material_volume_change_history.back() == Approx(largest).epsilon(1e-12));
  CHECK(std::fabs(r.volume_history.back() - r.volume_history.front()) < 1e-9 * r.volume_history.front());
}

TEST_CASE("improve_surface: the interior of an attached hex mesh follows the boundary", "[fairing][hex]") {
  // A perturbed 10^3 polycrystal (6 grains) with Algorithm 1's layer behind
  // every interface: the boundary can move only as far as the thin pillow
  // hexes behind it allow, unless their inner vertices follow.
  Hex_mesh_data poly = make_voronoi_polycrystal(10, 6, 1);
  perturb_vertices(poly, 0.2, 1001);
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(poly, mesh).ok());
  Boundary_data boundary;
  REQUIRE(decompose_boundary(mesh, boundary).ok());
  REQUIRE(pillow(mesh, boundary).ok());
  const Hex_mesh_data pillowed = to_hex_mesh_data(mesh);
  const std::vector<Hex_corners> corners_before = hex_corner_metrics(pillowed);
  auto run = [&](int every, Hex_mesh_data& data) {
    data = pillowed;
    Quad_surface s;
    REQUIRE(make_quad_surface(data, boundary, s).ok());
    Improve_surface_parameters p;
    p.interior_follow_every = every;
    const Fairing_report r = improve_surface(s, data, p);
    REQUIRE(r.ok());
    CHECK(newly_inverted(corners_before, data) == 0);  // the guard holds for the interior moves too
    for (std::size_t v = 0; v < s.points.size(); ++v) CHECK(s.points[v] == data.points[v]);
    return r;
  };
  REQUIRE(Improve_surface_parameters().interior_follow_every == 10);
  Hex_mesh_data fixed_interior, followed;
  const Fairing_report off = run(0, fixed_interior), on = run(10, followed);
  std::size_t interior = 0, moved = 0;
  for (std::size_t v = 0; v < pillowed.points.size(); ++v) {
    if (boundary.vertex_class[v] != Vertex_class::interior) continue;
    ++interior;
    CHECK(fixed_interior.points[v] == pillowed.points[v]);
    moved += followed.points[v] != pillowed.points[v];
  }
  CHECK(off.interior_moves == 0);
  CHECK(on.interior_moves > 0);
  CHECK(moved > interior / 2);
  // Measured: 142,049 boundary moves refused by the hex guard with the
  // interior fixed, 73,936 with it following; the interfaces' mean dihedral
  // angle 18.8 deg at the start, 16.3 and 6.4 deg after.
  CHECK(on.refused_moves < 0.6 * static_cast<double>(off.refused_moves));
  const double start = patch_dihedral_angles(pillowed, boundary).mean;
  const double a = patch_dihedral_angles(fixed_interior, boundary).mean, b = patch_dihedral_angles(followed, boundary).mean;
  CHECK(a < start);
  CHECK(b < a / 2);
  // Invalid values are refused.
  Quad_surface s;
  REQUIRE(make_quad_surface(fixed_interior, boundary, s).ok());
  Improve_surface_parameters bad;
  bad.interior_follow_every = -1;
  CHECK(improve_surface(s, fixed_interior, bad).status == Status::invalid_input);
  bad.interior_follow_every = 10;
  bad.interior_follow_passes = 0;
  CHECK(improve_surface(s, fixed_interior, bad).status == Status::invalid_input);
}
