// The flows of Sec. 4.2-4.5 and the improvement pipeline of Sec. 5.1 on
// generated surfaces (no hex mesh: see test_hex_attached.cpp for those).

#include <catch2/catch.hpp>

#include <hexflow/discrete_geometry.h>
#include <hexflow/fair_curves.h>
#include <hexflow/generators.h>
#include <hexflow/improve_surface.h>
#include <hexflow/regularize.h>
#include <hexflow/smooth_surface_patches.h>
#include <hexflow/surface_generators.h>

#include <cmath>

using namespace hexflow;

namespace {

double max_abs_z(const Quad_surface& s, Vertex_class c) {
  double m = 0;
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.vertex_class[v] == c) m = std::max(m, std::fabs(s.points[v][2]));
  return m;
}

/// z noise of amplitude `a` on the vertices of class `c` (seeded).
void add_z_noise(Quad_surface& s, Vertex_class c, double a, std::uint64_t seed) {
  Random rng(seed);
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.vertex_class[v] == c) s.points[v][2] += rng.uniform(-a, a);
}

double relative_change(double after, double before) { return std::fabs(after - before) / std::fabs(before); }

} // namespace

TEST_CASE("smooth_surface_patches: a sphere under Willmore flow barely moves", "[fairing][flows]") {
  Quad_surface s = make_cube_sphere(12, 1.0);
  Surface_smoothing_parameters p;
  p.flow = Surface_flow::wf;
  p.steps = 100;
  const Fairing_report r = smooth_surface_patches(s, p);
  REQUIRE(r.ok());
  CHECK(r.flow_steps == 100);
  CHECK(r.max_displacement < 1e-4);  // measured 2e-5 (H^2 = K and Laplacian(H) = 0 up to the fit's error)
  CHECK(r.willmore_limited_moves == 0);  // the curvature limit of the cubic term is never reached on a resolved sphere
  CHECK(relative_change(r.after.volume, r.before.volume) < 1e-5);
  CHECK(r.area_history.size() == 101);
  // Mean curvature flow on the same sphere shrinks it: dr/dt = -2/r.
  Quad_surface m = make_cube_sphere(12, 1.0);
  p.flow = Surface_flow::mcf;
  const Fairing_report rm = smooth_surface_patches(m, p);
  REQUIRE(rm.ok());
  CHECK(rm.after.volume < 0.9 * rm.before.volume);
}

/// Largest |z_i - mean z of its 4 edge neighbours| over the inner vertices
/// of an (nx+1) x (ny+1) height field: the local bumpiness.
double roughness(const Quad_surface& s, int nx) {
  double m = 0;
  const int w = nx + 1;
  for (std::size_t v = 0; v < s.points.size(); ++v) {
    if (s.vertex_class[v] != Vertex_class::surface) continue;
    const double mean = 0.25 * (s.points[v - 1][2] + s.points[v + 1][2] + s.points[v - static_cast<std::size_t>(w)][2] +
                                s.points[v + static_cast<std::size_t>(w)][2]);
    m = std::max(m, std::fabs(s.points[v][2] - mean));
  }
  return m;
}

TEST_CASE("smooth_surface_patches: a noisy plane becomes flat", "[fairing][flows]") {
  // z noise of +-0.3 edge lengths on the inner vertices of a 16 x 16 grid
  // whose border (four curves between fixed corners) stays put. MCF flattens
  // it; AMCF, SDF and WF keep the volume under it (their equilibria are
  // surfaces of constant H through the border, a shallow cap) but remove the
  // bumps.
  for (Surface_flow f : {Surface_flow::mcf, Surface_flow::amcf, Surface_flow::sdf, Surface_flow::wf}) {
    CAPTURE(to_string(f));
    Quad_surface s = make_height_field(16, 16, 1.0, [](double, double) { return 0.0; });
    add_z_noise(s, Vertex_class::surface, 0.3, 7);
    const double height = max_abs_z(s, Vertex_class::surface), bumps = roughness(s, 16);
    Surface_smoothing_parameters p;
    p.flow = f;
    p.steps = flow_order(f) == 4 ? 400 : 100;
    const Fairing_report r = smooth_surface_patches(s, p);
    REQUIRE(r.ok());
    CHECK(r.clamped_moves == 0);
    CHECK(roughness(s, 16) < 0.1 * bumps);
    if (f == Surface_flow::mcf) CHECK(max_abs_z(s, Vertex_class::surface) < 0.1 * height);  // measured 0.083
    CHECK(max_abs_z(s, Vertex_class::curve) == 0);  // the border curves did not move
    CHECK(r.after.area < r.before.area);
  }
}

namespace {

/// 100 steps of `f` on a voxel ball of radius 10 (1896 quads), regularized
/// every 50 steps: the small version of the Table 1 run.
Fairing_report staircase_ball(Surface_flow f) {
  Quad_surface s = make_voxel_ball_surface(24, 10);
  Improve_surface_parameters p;
  p.steps = 100;
  p.regularize_every = 50;
  p.smoothing.flow = f;
  const Fairing_report r = improve_surface(s, p);
  REQUIRE(r.ok());
  CHECK(r.flow_steps == 100);
  CHECK(r.regularization_passes == 3);
  REQUIRE(r.regularized.closed);
  CHECK(r.regularized.jacobian.negative == 0);  // after regularization: no negative quad Jacobian
  CHECK(r.after.jacobian.negative == 0);
  CHECK(r.after.jacobian.min > 0.7);
  CHECK(r.after.area < 0.8 * r.before.area);  // the staircase is gone
  REQUIRE(r.area_history.size() == 101);
  for (std::size_t i = 1; i < r.area_history.size(); ++i) CHECK(r.area_history[i] < r.area_history[0]);
  return r;
}

double volume_change(const Fairing_report& r) { return (r.after.volume - r.regularized.volume) / r.regularized.volume; }

} // namespace

// Measured (volume change from the regularized ball): MCF -19.5 %, AMCF
// +0.19 %, SDF +0.22 %, WF +0.37 %.
TEST_CASE("improve_surface: a staircase ball under SDF keeps its volume within 0.3 %", "[fairing][flows]") {
  CHECK(std::fabs(volume_change(staircase_ball(Surface_flow::sdf))) < 0.003);
}

TEST_CASE("improve_surface: a staircase ball under AMCF keeps its volume within 0.3 %", "[fairing][flows]") {
  CHECK(std::fabs(volume_change(staircase_ball(Surface_flow::amcf))) < 0.003);
}

TEST_CASE("improve_surface: a staircase ball under MCF shrinks by more than 1 %", "[fairing][flows]") {
  CHECK(volume_change(staircase_ball(Surface_flow::mcf)) < -0.01);
}

TEST_CASE("improve_surface: a staircase ball under WF keeps its volume within 1 %", "[fairing][flows]") {
  CHECK(std::fabs(volume_change(staircase_ball(Surface_flow::wf))) < 0.01);
}

TEST_CASE("improve_surface: fair_surfaces = false runs no surface flow", "[fairing][flows]") {
  Quad_surface s = make_voxel_ball_surface(12, 4.5);
  Improve_surface_parameters p;
  p.steps = 10;
  p.regularize_every = 5;
  p.fair_surfaces = false;
  const Fairing_report r = improve_surface(s, p);
  REQUIRE(r.ok());
  CHECK(r.flow_steps == 0);
  CHECK(r.regularization_passes == 3);
  CHECK(r.area_history.size() == 11);
  CHECK(r.after.area == Approx(r.regularized.area).epsilon(0.02));  // only tangential moves
}

TEST_CASE("improve_surface: two runs give bit-identical points", "[fairing][flows]") {
  const Quad_surface ball = make_voxel_ball_surface(14, 5.5);
  Improve_surface_parameters p;
  p.steps = 40;
  p.regularize_every = 20;
  Quad_surface a = ball, b = ball;
  const Fairing_report ra = improve_surface(a, p), rb = improve_surface(b, p);
  REQUIRE(ra.ok());
  CHECK(a.points == b.points);
  CHECK(ra.area_history == rb.area_history);
  CHECK(ra.volume_history == rb.volume_history);
}

TEST_CASE("improve_surface: scale invariant (a ball scaled by 1e3 and moved evolves the same)", "[fairing][flows]") {
  const Quad_surface ball = make_voxel_ball_surface(14, 5.5);
  Quad_surface big = ball;
  const double scale = 1e3;
  for (Point_3d& x : big.points)
    for (int k = 0; k < 3; ++k) x[k] = scale * x[k] + 12345.0;
  Quad_surface small = ball;
  Improve_surface_parameters p;
  p.steps = 40;
  p.regularize_every = 20;
  REQUIRE(improve_surface(small, p).ok());
  REQUIRE(improve_surface(big, p).ok());
  double worst = 0;
  for (std::size_t v = 0; v < small.points.size(); ++v)
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::fabs((big.points[v][k] - 12345.0) / scale - small.points[v][k]));
  CHECK(worst < 1e-9);
}

TEST_CASE("fair_curves: noisy border curves are smoothed, their end points stay", "[fairing][flows]") {
  Quad_surface s = make_height_field(12, 12, 1.0, [](double, double) { return 0.0; });
  add_z_noise(s, Vertex_class::curve, 0.2, 3);
  const Quad_surface before = s;
  const double noise = max_abs_z(s, Vertex_class::curve);
  Curve_fairing_parameters p;
  p.steps = 400;
  const Fairing_report r = fair_curves(s, p);
  REQUIRE(r.ok());
  CHECK(r.curve_steps == 400);
  CHECK(max_abs_z(s, Vertex_class::curve) < 0.3 * noise);
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.vertex_class[v] != Vertex_class::curve) CHECK(s.points[v] == before.points[v]);
}

namespace {
// |vector area| of a closed curve (front() repeated at back()).
double loop_area(const Quad_surface& s, const Curve& c) {
  Point_3d a{{0, 0, 0}};
  for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i) {
    const Point_3d& x = s.points[c.vertices[i]];
    const Point_3d& y = s.points[c.vertices[i + 1]];
    a[0] += 0.5 * (x[1] * y[2] - x[2] * y[1]);
    a[1] += 0.5 * (x[2] * y[0] - x[0] * y[2]);
    a[2] += 0.5 * (x[0] * y[1] - x[1] * y[0]);
  }
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}
} // namespace

TEST_CASE("fair_curves: a closed curve keeps its area (a 4-vertex loop does not shrink to a point)", "[fairing][flows]") {
  // The borders of a 4-sided cylinder are squares of four vertices: the
  // discrete curve diffusion pulls all four inwards alike, and before the
  // area projection 400 steps shrank them to a point (as on automesh's
  // spheres_radius_5, where a sphere touches each box side in one voxel face).
  for (int around : {4, 16}) {
    Quad_surface s = make_cylinder(around, 3, 1.0, 2.0);
    if (around == 16) add_z_noise(s, Vertex_class::curve, 0.15, 7);  // rough loops, out of their planes
    REQUIRE(s.curves.size() == 2);
    std::vector<double> a0;
    for (const Curve& c : s.curves) a0.push_back(loop_area(s, c));
    Curve_fairing_parameters p;
    p.steps = 400;
    const Fairing_report r = fair_curves(s, p);
    REQUIRE(r.ok());
    for (std::size_t k = 0; k < s.curves.size(); ++k) {
      CAPTURE(around, k);
      CHECK(loop_area(s, s.curves[k]) == Approx(a0[k]).epsilon(around == 4 ? 1e-12 : 0.02));
    }
  }
}

TEST_CASE("regularize_boundary: a jittered plane grid becomes regular and stays in its plane", "[fairing][flows]") {
  Quad_surface s = make_height_field(10, 10, 1.0, [](double, double) { return 0.0; });
  Random rng(11);
  for (std::size_t v = 0; v < s.points.size(); ++v) {
    if (s.vertex_class[v] == Vertex_class::surface) {
      s.points[v][0] += rng.uniform(-0.3, 0.3);
      s.points[v][1] += rng.uniform(-0.3, 0.3);
    } else if (s.vertex_class[v] == Vertex_class::curve) {  // slide along the border line
      const bool vertical = s.points[v][0] == 0 || s.points[v][0] == 10;
      s.points[v][vertical ? 1 : 0] += rng.uniform(-0.3, 0.3);
    }
  }
  Regularization_parameters p;
  p.iterations = 100;
  const Fairing_report r = regularize_boundary(s, p);
  REQUIRE(r.ok());
  CHECK(r.after.jacobian.min > r.before.jacobian.min + 0.1);
  CHECK(r.after.jacobian.min > 0.9);
  for (const Point_3d& x : s.points) CHECK(x[2] == 0);
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.vertex_class[v] == Vertex_class::curve) {  // still on the border
      const Point_3d& x = s.points[v];
      CHECK((x[0] == 0 || x[0] == 10 || x[1] == 0 || x[1] == 10));
    }
}

TEST_CASE("fairing operations: bad input is refused, divergence is undone", "[fairing][flows]") {
  Quad_surface s = make_cube_sphere(4, 1.0);
  const Quad_surface before = s;
  Surface_smoothing_parameters bad;
  bad.steps = -1;
  Fairing_report r = smooth_surface_patches(s, bad);
  CHECK(r.status == Status::invalid_input);
  CHECK(r.message.find("steps") != std::string::npos);
  Quad_surface broken = s;
  broken.vertex_class.pop_back();
  r = improve_surface(broken);
  CHECK(r.status == Status::invalid_input);
  CHECK(broken.points == before.points);
  // An absurd time step with no move cap diverges: the points come back.
  Surface_smoothing_parameters wild;
  wild.flow = Surface_flow::mcf;
  wild.steps = 200;
  wild.time_step = 1e8;
  wild.moves.max_move_fraction = 0;
  r = smooth_surface_patches(s, wild);
  CHECK(r.status == Status::solver_failed);
  CHECK(s.points == before.points);
}

TEST_CASE("fairing moves: one outlier move is refused for its vertex, the run goes on", "[fairing][flows]") {
  // A flat grid with one spike: under SDF with a large time step the spike's
  // move (and its ring's) exceeds 10 edge lengths, every other vertex stays
  // flat. Before, that single vertex ended the run with solver_failed (the
  // cause of the default SDF run failing on the 40^3 polycrystal after
  // pillowing: one fold-like pillow-layer vertex); now those few moves are
  // refused and counted, and the run succeeds.
  Quad_surface s = make_height_field(40, 40, 1.0, [](double x, double y) {
    return std::abs(x - 20) < 0.1 && std::abs(y - 20) < 0.1 ? 3.0 : 0.0;
  });
  Surface_smoothing_parameters p;
  p.flow = Surface_flow::sdf;
  p.steps = 1;
  p.time_step = 2.0;
  Fairing_report r = smooth_surface_patches(s, p);
  INFO(r.message);
  CHECK(r.status == Status::success);
  CHECK(r.outlier_moves > 0);
  CHECK(r.outlier_moves < 16);
  // With no tolerance at all the same step is a divergence (points restored).
  Quad_surface t = make_height_field(40, 40, 1.0, [](double x, double y) {
    return std::abs(x - 20) < 0.1 && std::abs(y - 20) < 0.1 ? 3.0 : 0.0;
  });
  const Quad_surface t0 = t;
  p.moves.max_outlier_fraction = 0;
  r = smooth_surface_patches(t, p);
  CHECK(r.status == Status::solver_failed);
  CHECK(t.points == t0.points);
}

TEST_CASE("smooth_surface_patches: the frame from the gathered ring agrees with the quads' frame", "[fairing][flows]") {
  // One MCF step on a jittered cube sphere: the step's fits take the normal
  // guess and l_i from the ordered ring; the public discrete geometry takes
  // them from the quads. With the same fit both give the same curvature
  // vector, so the step moves each vertex by tau * 2 H (checked against
  // compute_discrete_geometry up to round-off).
  Quad_surface s = make_cube_sphere(10, 1.0);
  Random rng(3);
  for (auto& p : s.points)
    for (double& c : p) c += rng.uniform(-0.01, 0.01);
  const Quad_surface s0 = s;
  const std::vector<Vertex_geometry> g = compute_discrete_geometry(s0, Geometry_parameters());
  Surface_smoothing_parameters p;
  p.flow = Surface_flow::mcf;
  p.steps = 1;
  p.moves.keep_quad_corners_positive = false;
  p.moves.max_move_fraction = 10;  // no clamp
  REQUIRE(smooth_surface_patches(s, p).ok());
  std::size_t checked = 0;
  for (const Vertex_geometry& vg : g) {
    if (vg.kind != Fit_kind::first_ring) continue;
    const std::size_t v = static_cast<std::size_t>(vg.vertex);
    double ell = 0;
    // l_i: the mean distance to the edge neighbours, from the quads.
    int n = 0;
    for (const Boundary_quad& q : s0.quads)
      for (int j = 0; j < 4; ++j)
        if (static_cast<std::size_t>(q.vertices[j]) == v)
          for (int o : {1, 3}) {
            const Point_3d& a = s0.points[static_cast<std::size_t>(q.vertices[(j + o) % 4])];
            const Point_3d& x = s0.points[v];
            ell += std::sqrt((a[0] - x[0]) * (a[0] - x[0]) + (a[1] - x[1]) * (a[1] - x[1]) + (a[2] - x[2]) * (a[2] - x[2]));
            ++n;
          }
    ell /= n;
    const double tau = default_time_step(Surface_flow::mcf) * ell * ell;
    for (int i = 0; i < 3; ++i)
      CHECK(s.points[v][i] - s0.points[v][i] == Approx(tau * 2 * vg.mean_curvature_vector[i]).margin(1e-12));
    ++checked;
  }
  CHECK(checked > 500);
}
