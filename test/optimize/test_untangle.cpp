// Local untangling (Eq. 19) and its LP.

#include "helpers.h"

#include <hexflow/generators.h>
#include <hexflow/internal/Max_min_lp.h>
#include <hexflow/quality.h>
#include <hexflow/untangle.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace hexflow;
using namespace hexflow_test;

namespace {
Hex_mesh_data unit_grid(Index n) {
  return make_grid(n, n, n, [](const Point_3d&, Index, Index, Index) { return 0; });
}
Index vertex_at(const Hex_mesh_data& m, double x, double y, double z) {
  for (std::size_t v = 0; v < m.points.size(); ++v)
    if (m.points[v][0] == x && m.points[v][1] == y && m.points[v][2] == z) return static_cast<Index>(v);
  return -1;
}
} // namespace

TEST_CASE("Max_min_lp: solves a small max-min program and refuses bad input", "[optimize][lp]") {
  auto& lp = internal::Max_min_lp::for_this_thread();
  // maximise min(u1, -u1 + 1, u2) on [-1,1]^2: t = 0.5 at u1 = 0.5, u2 >= 0.5
  std::vector<std::array<double, 3>> a = {{{1, 0, 0}}, {{-1, 0, 0}}, {{0, 1, 0}}};
  std::vector<double> b = {0, -1, 0};
  std::array<double, 3> u{};
  double t = 0;
  REQUIRE(lp.solve(2, a, b, u, t));
  CHECK(t == Approx(0.5));
  CHECK(u[0] == Approx(0.5));
  CHECK(u[1] >= 0.5 - 1e-12);
  // fewer rows next time: the problem is resized
  a.resize(1);
  b.resize(1);
  REQUIRE(lp.solve(1, a, b, u, t));
  CHECK(t == Approx(1.0));
  // unusable input is refused, never passed to GLPK
  CHECK_FALSE(lp.solve(0, a, b, u, t));
  CHECK_FALSE(lp.solve(4, a, b, u, t));
  a[0][0] = std::nan("");
  CHECK_FALSE(lp.solve(1, a, b, u, t));
  std::vector<std::array<double, 3>> none;
  std::vector<double> nob;
  CHECK_FALSE(lp.solve(3, none, nob, u, t));
}

TEST_CASE("Max_min_lp: the block program over many coordinates, with plain constraint rows", "[optimize][lp]") {
  auto& lp = internal::Max_min_lp::for_this_thread();
  // maximise min(u0 + u1, u2 - u0) subject to u1 - u2 >= -0.5 on [-1,1]^3:
  // u1 = 1 and u2 = 1 (the constraint holds), then u0 + 1 = 1 - u0 gives
  // u0 = 0 and t = 1.
  std::vector<int> start = {0, 2, 4, 6}, column = {0, 1, 2, 0, 1, 2};
  std::vector<double> value = {1, 1, 1, -1, 1, -1}, b = {0, 0, -0.5};
  std::vector<char> with_t = {1, 1, 0};
  std::vector<double> u;
  double t = 0;
  const double inf = std::numeric_limits<double>::infinity();
  REQUIRE(lp.solve_block(3, start, column, value, b, with_t, inf, 0.0, u, t));
  REQUIRE(u.size() == 3);
  CHECK(t == Approx(1.0));
  CHECK(u[0] == Approx(0.0).margin(1e-9));
  CHECK(u[1] - u[2] >= -0.5 - 1e-9);
  // t capped at 0.5 with a cost on |u|: the shortest move that reaches it,
  // u = (0, 0.5, 0.5) (L1 length 1; any other u0 needs more).
  REQUIRE(lp.solve_block(3, start, column, value, b, with_t, 0.5, 0.01, u, t));
  CHECK(t == Approx(0.5));
  CHECK(u[0] == Approx(0.0).margin(1e-9));
  CHECK(u[1] == Approx(0.5));
  CHECK(u[2] == Approx(0.5));
  CHECK_FALSE(lp.solve_block(3, start, column, value, b, with_t, 0.5, -1.0, u, t));  // a negative cost
  // The constraint row binds when it is tighter: u1 - u2 >= 0.5 leaves
  // u2 <= 0.5, so t = min(u0 + 1, 0.5 - u0) = 0.75 at u0 = -0.25.
  b[2] = 0.5;
  REQUIRE(lp.solve_block(3, start, column, value, b, with_t, inf, 0.0, u, t));
  CHECK(t == Approx(0.75));
  CHECK(u[0] == Approx(-0.25));
  // the small program still works after the block one (its own problem)
  std::vector<std::array<double, 3>> a = {{{1, 0, 0}}};
  std::vector<double> b1 = {0};
  std::array<double, 3> u1{};
  REQUIRE(lp.solve(1, a, b1, u1, t));
  CHECK(t == Approx(1.0));
  // unusable input is refused
  CHECK_FALSE(lp.solve_block(0, start, column, value, b, with_t, inf, 0.0, u, t));
  CHECK_FALSE(lp.solve_block(2, start, column, value, b, with_t, inf, 0.0, u, t));  // column 2 out of range
  std::vector<char> short_flags = {1, 1};
  CHECK_FALSE(lp.solve_block(3, start, column, value, b, short_flags, inf, 0.0, u, t));
  value[1] = std::nan("");
  CHECK_FALSE(lp.solve_block(3, start, column, value, b, with_t, inf, 0.0, u, t));
}

TEST_CASE("Max_min_lp: the block program with coefficients of its own for a coordinate's negative part",
          "[optimize][lp]") {
  // One coordinate, one row: t <= value p + value_negative q with u = p - q,
  // t capped at 0.5, a small cost on |u|. A projection onto a kinked
  // interface gives the two directions of an axis different effects.
  auto& lp = internal::Max_min_lp::for_this_thread();
  const std::vector<int> start = {0, 1}, column = {0};
  const std::vector<double> value = {1}, b = {0};
  const std::vector<char> with_t = {1};
  std::vector<double> u;
  double t = 0;
  // Without them the negative part costs what the positive part gains: u = 0.5.
  REQUIRE(lp.solve_block(1, start, column, value, b, with_t, 0.5, 1e-3, u, t));
  CHECK(t == Approx(0.5));
  CHECK(u[0] == Approx(0.5));
  // Moving back raises the row twice as fast: the shortest move is u = -0.25.
  const std::vector<double> twice = {2};
  REQUIRE(lp.solve_block(1, start, column, value, b, with_t, 0.5, 1e-3, u, t, &twice));
  CHECK(t == Approx(0.5));
  CHECK(u[0] == Approx(-0.25));
  // Both directions lower it: no move, t = 0.
  const std::vector<double> down = {-1}, minus = {-1};
  REQUIRE(lp.solve_block(1, start, column, down, b, with_t, 0.5, 1e-3, u, t, &minus));
  CHECK(t == Approx(0.0).margin(1e-12));
  CHECK(u[0] == Approx(0.0).margin(1e-12));
  // Its size must match, its values be finite.
  const std::vector<double> wrong = {1, 2}, nan = {std::nan("")};
  CHECK_FALSE(lp.solve_block(1, start, column, value, b, with_t, 0.5, 1e-3, u, t, &wrong));
  CHECK_FALSE(lp.solve_block(1, start, column, value, b, with_t, 0.5, 1e-3, u, t, &nan));
}

TEST_CASE("untangle: one inverted interior vertex of a 3x3x3 grid is untangled by the LP", "[optimize][untangle]") {
  Hex_mesh_data m = unit_grid(3);
  const Boundary_data b = boundary_of(m);
  const Index v = vertex_at(m, 1, 1, 1);
  REQUIRE(v >= 0);
  REQUIRE(b.vertex_class[v] == Vertex_class::interior);
  m.points[v] = {{2.4, 2.3, 2.2}};  // through the opposite corner of its cell
  const std::vector<Point_3d> before = m.points;
  REQUIRE(non_positive_corners(m) > 0);

  Untangle_parameters p;
  p.motion.boundary = Boundary_motion::fixed;
  p.laplacian_passes = 0;  // the LP alone
  const Optimization_report r = untangle(m, b, p);
  CHECK(r.status == Status::success);
  CHECK(r.before.negative > 0);
  CHECK(r.after.negative == 0);
  CHECK(r.after.non_positive == 0);
  CHECK(non_positive_corners(m) == 0);
  CHECK(min_scaled_jacobian(m) > 0);
  CHECK(r.lps_solved > 0);
  CHECK(r.lp_failures == 0);
  CHECK(r.moves_accepted > 0);
  for (std::size_t w = 0; w < m.points.size(); ++w)
    if (b.vertex_class[w] != Vertex_class::interior) CHECK(m.points[w] == before[w]);
}

TEST_CASE("untangle: a vertex is moved only when its neighbourhood improves", "[optimize][untangle]") {
  // An untangled grid: nothing to do, nothing moves.
  Hex_mesh_data m = unit_grid(3);
  const Boundary_data b = boundary_of(m);
  const std::vector<Point_3d> before = m.points;
  const Optimization_report r = untangle(m, b);
  CHECK(r.status == Status::success);
  CHECK(r.moves_accepted == 0);
  CHECK(m.points == before);
}

TEST_CASE("untangle: Laplacian pre-smoothing of the tangled region, kept only when it helps", "[optimize][untangle]") {
  Hex_mesh_data m = unit_grid(4);
  const Boundary_data b = boundary_of(m);
  const Index v = vertex_at(m, 1, 1, 1);
  const Index far = vertex_at(m, 3, 3, 3);  // interior, more than 2 rings from v's hexes? no: check it moves less
  REQUIRE(b.vertex_class[far] == Vertex_class::interior);
  m.points[v] = {{2.4, 2.3, 2.2}};
  Untangle_parameters p;
  p.motion.boundary = Boundary_motion::fixed;
  p.max_sweeps = 0;  // pre-smoothing only
  p.laplacian_rings = 0;
  const Optimization_report r = untangle(m, b, p);
  CHECK(r.status == Status::success);
  CHECK(non_positive_corners(m) == 0);
  // vertices outside the region (hexes with an inverted corner) did not move
  CHECK(m.points[far] == Point_3d{{3, 3, 3}});
}

TEST_CASE("untangle: sliding skin vertices untangle corners that fixed ones cannot", "[optimize][untangle]") {
  // A skin vertex in the middle of the bottom face pushed across its neighbour, in the face's plane.
  Hex_mesh_data m = unit_grid(3);
  const Boundary_data b = boundary_of(m);
  const Index v = vertex_at(m, 1, 1, 0);
  REQUIRE(b.vertex_class[v] == Vertex_class::surface);
  m.points[v] = {{2.3, 2.2, 0}};
  REQUIRE(non_positive_corners(m) > 0);
  Hex_mesh_data fixed = m;
  Untangle_parameters p;
  p.motion.boundary = Boundary_motion::fixed;
  const Optimization_report rf = untangle(fixed, b, p);
  CHECK(rf.status == Status::target_not_reached);
  CHECK(fixed.points[v] == m.points[v]);

  p.motion.boundary = Boundary_motion::slide;
  const Optimization_report rs = untangle(m, b, p);
  CHECK(rs.status == Status::success);
  CHECK(non_positive_corners(m) == 0);
  CHECK(rs.boundary_moves > 0);
  CHECK(m.points[v][2] == 0.0);  // still exactly in the plane z = 0
}

TEST_CASE("untangle: a curve vertex slides along its box edge, exactly on it", "[optimize][untangle][slide]") {
  Hex_mesh_data m = unit_grid(3);
  const Boundary_data b = boundary_of(m);
  const Index v = vertex_at(m, 1, 0, 0);
  REQUIRE(b.vertex_class[v] == Vertex_class::curve);
  m.points[v] = {{2.5, 0, 0}};  // past its neighbour on the edge
  REQUIRE(non_positive_corners(m) > 0);
  Untangle_parameters p;
  p.laplacian_passes = 0;
  const Optimization_report r = untangle(m, b, p);
  CHECK(r.status == Status::success);
  CHECK(non_positive_corners(m) == 0);
  CHECK(m.points[v][1] == 0.0);
  CHECK(m.points[v][2] == 0.0);
  CHECK(m.points[v][0] > 0.0);
  CHECK(m.points[v][0] < 2.0);
}
