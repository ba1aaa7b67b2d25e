// Boundary quad metrics (quality.h): vertex normals within a patch, corner
// Jacobians on planar and bent patches, reflex and degenerate corners, areas.

#include <hexflow/quality.h>

#include <catch2/catch.hpp>

#include <cmath>

using namespace hexflow;
using Catch::Detail::Approx;

namespace {

Boundary_quad quad(Index a, Index b, Index c, Index d, int patch) {
  Boundary_quad q;
  q.vertices = {{a, b, c, d}};
  q.hex = 0;
  q.patch = patch;
  return q;
}

} // namespace

TEST_CASE("quad_corner_metrics: a planar patch of unit squares is ideal", "[quality][quad]") {
  // 3 x 3 vertices in z = 0, 2 x 2 unit squares, counter-clockwise seen from +z.
  std::vector<Point_3d> p;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) p.push_back({{double(i), double(j), 0.0}});
  std::vector<Boundary_quad> q;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const Index v = i + 3 * j;
      q.push_back(quad(v, v + 1, v + 4, v + 3, 0));
    }
  const auto normals = quad_vertex_normals(p, q);
  const auto m = quad_corner_metrics(p, q);
  REQUIRE(m.size() == 4);
  for (std::size_t i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      INFO("quad " << i << " corner " << j);
      CHECK(normals[i][j][2] == Approx(1.0));
      CHECK(m[i].jacobian[j] == Approx(1.0));
      CHECK(m[i].scaled_jacobian[j] == Approx(1.0));
    }
  CHECK(quad_area(p[0], p[1], p[4], p[3]) == Approx(1.0));
}

TEST_CASE("quad_corner_metrics: a reflex corner is negative", "[quality][quad]") {
  // An arrowhead: x2 = (.5,.5) lies inside the triangle x0 x1 x3.
  const std::vector<Point_3d> p = {{{0, 0, 0}}, {{2, 0, 0}}, {{0.5, 0.5, 0}}, {{0, 2, 0}}};
  const std::vector<Boundary_quad> q = {quad(0, 1, 2, 3, 0)};
  // Area vector (x2 - x0) x (x3 - x1) = (.5,.5,0) x (-2,2,0) = (0,0,2): the normal is +z.
  CHECK(quad_area(p[0], p[1], p[2], p[3]) == Approx(1.0));
  const auto m = quad_corner_metrics(p, q);
  // Corner 0: a = (2,0,0), b = (0,2,0).
  CHECK(m[0].jacobian[0] == Approx(4.0));
  CHECK(m[0].scaled_jacobian[0] == Approx(1.0));
  // Corner 1: a = x2 - x1 = (-1.5,.5,0), b = x0 - x1 = (-2,0,0): (a x b)_z = 1.
  CHECK(m[0].jacobian[1] == Approx(1.0));
  CHECK(m[0].scaled_jacobian[1] == Approx(1.0 / (std::sqrt(2.5) * 2.0)));
  // Corner 2: a = x3 - x2 = (-.5,1.5,0), b = x1 - x2 = (1.5,-.5,0): .25 - 2.25 = -2.
  CHECK(m[0].jacobian[2] == Approx(-2.0));
  CHECK(m[0].scaled_jacobian[2] == Approx(-2.0 / 2.5));
  // Corner 3 mirrors corner 1.
  CHECK(m[0].scaled_jacobian[3] == Approx(m[0].scaled_jacobian[1]));
}

TEST_CASE("quad_corner_metrics: on a bent patch the vertex normal matters", "[quality][quad]") {
  // Quad A in z = 0 (normal +z) and quad B in x = 1 (normal -x), sharing the
  // edge (1,0,0)-(1,1,0), folded at a right angle.
  const std::vector<Point_3d> p = {{{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}},
                                   {{1, 0, 1}}, {{1, 1, 1}}};
  SECTION("same patch: the shared vertices get the averaged normal (-1,0,1)/sqrt 2") {
    const std::vector<Boundary_quad> q = {quad(0, 1, 2, 3, 7), quad(2, 1, 4, 5, 7)};
    const auto n = quad_vertex_normals(p, q);
    CHECK(n[0][1][0] == Approx(-1 / std::sqrt(2.0)));
    CHECK(n[0][1][1] == Approx(0.0).margin(1e-15));
    CHECK(n[0][1][2] == Approx(1 / std::sqrt(2.0)));
    CHECK(n[1][1][0] == n[0][1][0]);  // the same (patch, vertex) normal seen from B
    CHECK(n[0][0][2] == Approx(1.0));  // vertex 0 is only in A
    const auto m = quad_corner_metrics(p, q);
    // A's corner 1: a = (0,1,0), b = (-1,0,0), a x b = (0,0,1), against n: 1/sqrt 2.
    CHECK(m[0].scaled_jacobian[1] == Approx(1 / std::sqrt(2.0)));
    CHECK(m[0].scaled_jacobian[2] == Approx(1 / std::sqrt(2.0)));
    CHECK(m[0].scaled_jacobian[0] == Approx(1.0));
    CHECK(m[0].scaled_jacobian[3] == Approx(1.0));
    CHECK(m[1].scaled_jacobian[0] == Approx(1 / std::sqrt(2.0)));
    CHECK(m[1].scaled_jacobian[2] == Approx(1.0));
  }
  SECTION("different patches: each quad keeps its own normal") {
    const std::vector<Boundary_quad> q = {quad(0, 1, 2, 3, 0), quad(2, 1, 4, 5, 1)};
    const auto n = quad_vertex_normals(p, q);
    CHECK(n[0][1][2] == Approx(1.0));
    CHECK(n[1][1][0] == Approx(-1.0));
    const auto m = quad_corner_metrics(p, q);
    for (std::size_t i = 0; i < 2; ++i)
      for (int j = 0; j < 4; ++j) CHECK(m[i].scaled_jacobian[j] == Approx(1.0));
  }
}

TEST_CASE("quad_corner_metrics: degenerate corners are -1", "[quality][quad]") {
  SECTION("a collapsed edge") {
    const std::vector<Point_3d> p = {{{0, 0, 0}}, {{0, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}}};
    const auto m = quad_corner_metrics(p, {quad(0, 1, 2, 3, 0)});
    CHECK(m[0].scaled_jacobian[0] == -1.0);
    CHECK(m[0].scaled_jacobian[1] == -1.0);
    CHECK(m[0].scaled_jacobian[2] > 0.0);
  }
  SECTION("a vanishing vertex normal (the same quad twice, opposite orientations, one patch)") {
    const std::vector<Point_3d> p = {{{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}}};
    const auto n = quad_vertex_normals(p, {quad(0, 1, 2, 3, 0), quad(0, 3, 2, 1, 0)});
    CHECK(n[0][0] == Point_3d{{0, 0, 0}});
    const auto m = quad_corner_metrics(p, {quad(0, 1, 2, 3, 0), quad(0, 3, 2, 1, 0)});
    for (std::size_t i = 0; i < 2; ++i)
      for (int j = 0; j < 4; ++j) CHECK(m[i].scaled_jacobian[j] == -1.0);
  }
}

TEST_CASE("quad_area: half the norm of the diagonals' cross product", "[quality][quad]") {
  // A non-planar quad: (x2 - x0) x (x3 - x1) = (1,1,1) x (-1,1,0) = (-1,-1,2).
  CHECK(quad_area({{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 1}}, {{0, 1, 0}}) == Approx(std::sqrt(6.0) / 2));
  // A 2 x 3 rectangle, scale 1e-8.
  CHECK(quad_area({{0, 0, 0}}, {{2e-8, 0, 0}}, {{2e-8, 3e-8, 0}}, {{0, 3e-8, 0}}) == Approx(6e-16));
}
