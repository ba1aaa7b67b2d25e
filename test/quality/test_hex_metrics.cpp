// Hex corner metrics and volumes (quality.h): the ideal, inverted and
// degenerate elements, hand-computed distorted ones, invariance under
// similarity transforms, analytic volumes and the exact-sign rule.

#include <hexflow/internal/hex_ordering.h>
#include <hexflow/quality.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace hexflow;
using Catch::Detail::Approx;

namespace {

const double inf = std::numeric_limits<double>::infinity();

// The unit cube [0,1]^3 in VTK order.
std::array<Point_3d, 8> unit_cube() {
  std::array<Point_3d, 8> x;
  for (std::size_t c = 0; c < 8; ++c)
    for (std::size_t k = 0; k < 3; ++k) x[c][k] = internal::corner_uvw[c][k];
  return x;
}

// The unit cube with vertex 6 moved from (1,1,1) to (1+d)(1,1,1): the
// trilinear map is x = u + d uvw (1,1,1), det J = 1 + d (vw + uw + uv).
std::array<Point_3d, 8> pulled_cube(double d) {
  std::array<Point_3d, 8> x = unit_cube();
  x[6] = {{1 + d, 1 + d, 1 + d}};
  return x;
}

template <class F>
std::array<Point_3d, 8> transformed(std::array<Point_3d, 8> x, F f) {
  for (Point_3d& p : x) p = f(p);
  return x;
}

// Rotation about the unit axis n by angle t (Rodrigues).
Point_3d rotate(const Point_3d& p, Point_3d n, double t) {
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (double& c : n) c /= l;
  const double c = std::cos(t), s = std::sin(t);
  const double nd = n[0] * p[0] + n[1] * p[1] + n[2] * p[2];
  const Point_3d nx = {{n[1] * p[2] - n[2] * p[1], n[2] * p[0] - n[0] * p[2], n[0] * p[1] - n[1] * p[0]}};
  Point_3d r;
  for (std::size_t k = 0; k < 3; ++k) r[k] = p[k] * c + nx[k] * s + n[k] * nd * (1 - c);
  return r;
}

} // namespace

TEST_CASE("hex_corner_metrics: the unit cube is ideal", "[quality][hex]") {
  const auto x = unit_cube();
  const Hex_corners m = hex_corner_metrics(x);
  for (int i = 0; i < 8; ++i) {
    INFO("corner " << i);
    CHECK(m.jacobian[i] == 1.0);  // also proves CGAL::POSITIVE means det > 0: else the sign would be flipped
    CHECK(m.scaled_jacobian[i] == 1.0);
    CHECK(m.condition[i] == Approx(1.0).epsilon(1e-15));
  }
  CHECK(hex_volume(x) == Approx(1.0).epsilon(1e-15));
}

TEST_CASE("hex_corner_metric: CGAL orientation sign at a unit cube corner", "[quality][hex]") {
  // Corner 0 with neighbours 1, 3, 4: e1 = x, e2 = y, e3 = z, det = +1.
  const Corner_metrics m = hex_corner_metric({{0, 0, 0}}, {{1, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}});
  CHECK(m.jacobian == 1.0);
  CHECK(m.scaled_jacobian == 1.0);
  CHECK(m.condition == Approx(1.0));
  // Swapping two neighbours inverts it.
  const Corner_metrics n = hex_corner_metric({{0, 0, 0}}, {{0, 1, 0}}, {{1, 0, 0}}, {{0, 0, 1}});
  CHECK(n.jacobian == -1.0);
  CHECK(n.scaled_jacobian == -1.0);
  CHECK(n.condition == Approx(1.0));
}

TEST_CASE("hex_corner_metrics: a mirrored cube is inverted at every corner", "[quality][hex]") {
  const auto x = transformed(unit_cube(), [](Point_3d p) { return Point_3d{{-p[0], p[1], p[2]}}; });
  const Hex_corners m = hex_corner_metrics(x);
  for (int i = 0; i < 8; ++i) {
    INFO("corner " << i);
    CHECK(m.jacobian[i] == -1.0);
    CHECK(m.scaled_jacobian[i] == -1.0);
    CHECK(m.condition[i] == Approx(1.0));  // the condition number measures shape, not orientation
  }
  CHECK(hex_volume(x) == Approx(-1.0));
}

TEST_CASE("hex_corner_metrics: a collapsed edge gives -1 and infinite condition at its ends", "[quality][hex]") {
  auto x = unit_cube();
  x[1] = x[0];  // edge 0-1 collapsed
  const Hex_corners m = hex_corner_metrics(x);
  for (int i : {0, 1}) {
    INFO("corner " << i);
    CHECK(m.jacobian[i] == 0.0);
    CHECK(m.scaled_jacobian[i] == -1.0);
    CHECK(m.condition[i] == inf);
  }
  // Corner 2: e1 = (-1,0,0), e2 = x1 - x2 = (-1,-1,0), e3 = (0,0,1): det 1, lengths 1, sqrt 2, 1.
  CHECK(m.jacobian[2] == Approx(1.0));
  CHECK(m.scaled_jacobian[2] == Approx(1 / std::sqrt(2.0)));
  // Corners 3, 4, 6, 7 keep their three unit edges.
  for (int i : {3, 4, 6, 7}) CHECK(m.scaled_jacobian[i] == Approx(1.0));
  for (int i = 2; i < 8; ++i) CHECK(std::isfinite(m.condition[i]));
  // Half the cube's bottom face is gone: the wedge-like hex has volume below 1.
  CHECK(hex_volume(x) > 0.0);
  CHECK(hex_volume(x) < 1.0);
}

TEST_CASE("hex_corner_metrics: a flattened corner gives 0 and infinite condition", "[quality][hex]") {
  auto x = unit_cube();
  x[4] = {{-0.5, -0.5, 0.0}};  // corner 0's neighbours 1, 3, 4 all in z = 0
  const Hex_corners m = hex_corner_metrics(x);
  CHECK(m.jacobian[0] == 0.0);
  CHECK(m.scaled_jacobian[0] == 0.0);
  CHECK_FALSE(m.scaled_jacobian[0] < 0.0);
  CHECK(m.condition[0] == inf);
  // Corner 4: e1 = (.5,1.5,1), e2 = (1.5,.5,1), e3 = (.5,.5,0): det = 1.
  CHECK(m.jacobian[4] == Approx(1.0));
  CHECK(m.scaled_jacobian[4] == Approx(1.0 / (std::sqrt(3.5) * std::sqrt(3.5) * std::sqrt(0.5))));
}

TEST_CASE("hex_corner_metrics: hand-computed values of a distorted hex", "[quality][hex]") {
  // Vertex 6 pulled to (2,2,2): d = 1.
  const auto x = pulled_cube(1.0);
  const Hex_corners m = hex_corner_metrics(x);
  // Corner 0 and its neighbours did not move: ideal.
  CHECK(m.jacobian[0] == 1.0);
  CHECK(m.scaled_jacobian[0] == 1.0);
  CHECK(m.condition[0] == Approx(1.0));
  // Corner 5 = (1,0,1): e1 = x4 - x5 = (-1,0,0), e2 = x6 - x5 = (1,2,1), e3 = x1 - x5 = (0,0,-1).
  // det = e1 . (e2 x e3) = (-1,0,0) . (-2,1,0) = 2; |e| = 1, sqrt 6, 1.
  // |J|_F^2 = 8, |adj J|_F^2 = |e2xe3|^2 + |e3xe1|^2 + |e1xe2|^2 = 5 + 1 + 5 = 11.
  CHECK(m.jacobian[5] == Approx(2.0));
  CHECK(m.scaled_jacobian[5] == Approx(2.0 / std::sqrt(6.0)));
  CHECK(m.condition[5] == Approx(std::sqrt(8.0) * std::sqrt(11.0) / (3.0 * 2.0)));
  // Corner 6 = (2,2,2): the frame is -J(1,1,1) up to a column swap, J = I + 1 1^T with
  // eigenvalues 4, 1, 1: det 4, |e|^2 = 6 each, kappa = (1/3) sqrt(18) sqrt(2 + 1/16).
  CHECK(m.jacobian[6] == Approx(4.0));
  CHECK(m.scaled_jacobian[6] == Approx(4.0 / std::pow(6.0, 1.5)));
  CHECK(m.condition[6] == Approx(std::sqrt(18.0) * std::sqrt(2.0 + 1.0 / 16.0) / 3.0));
  // Every corner Jacobian is det J at that corner: 1 + d (vw + uw + uv).
  for (std::size_t c = 0; c < 8; ++c) {
    const auto& p = internal::corner_uvw[c];
    INFO("corner " << c);
    CHECK(m.jacobian[c] == Approx(1.0 + (p[1] * p[2] + p[0] * p[2] + p[0] * p[1])));
    CHECK(m.condition[c] >= 1.0 - 1e-15);
  }
}

TEST_CASE("hex_corner_metrics: vector form equals the per-hex form", "[quality][hex]") {
  Hex_mesh_data mesh;
  for (const auto& x : {unit_cube(), pulled_cube(0.3)}) {
    Hex h;
    for (std::size_t c = 0; c < 8; ++c) {
      h[c] = static_cast<Index>(mesh.points.size());
      mesh.points.push_back(x[c]);
    }
    mesh.hexes.push_back(h);
    mesh.materials.push_back(0);
  }
  const std::vector<Hex_corners> all = hex_corner_metrics(mesh);
  REQUIRE(all.size() == 2);
  for (Index h = 0; h < 2; ++h) {
    const Hex_corners one = hex_corner_metrics(hex_points(mesh, h));
    CHECK(all[h].jacobian == one.jacobian);
    CHECK(all[h].scaled_jacobian == one.scaled_jacobian);
    CHECK(all[h].condition == one.condition);
  }
  CHECK(hex_points(mesh, 1)[6][0] == Approx(1.3));
}

TEST_CASE("hex_corner_metrics: scaled Jacobian and condition are similarity invariant", "[quality][hex]") {
  // A generic distorted hex (no symmetry): the pulled cube with two more vertices moved.
  auto x = pulled_cube(0.4);
  x[3] = {{-0.2, 1.1, 0.1}};
  x[5] = {{1.2, -0.1, 0.8}};
  const Hex_corners ref = hex_corner_metrics(x);
  const double ref_volume = hex_volume(x);

  struct Case {
    const char* name;
    double scale;  // the Jacobian and the volume scale by scale^3
    std::array<Point_3d, 8> x;
  };
  const Point_3d axis = {{0.3, -1.0, 2.0}};
  const std::vector<Case> cases = {
      {"translation", 1.0, transformed(x, [](Point_3d p) { return Point_3d{{p[0] + 3.5, p[1] - 7.25, p[2] + 1e3}}; })},
      {"rotation", 1.0, transformed(x, [&](Point_3d p) { return rotate(p, axis, 0.7); })},
      {"scale 1e8", 1e8, transformed(x, [](Point_3d p) { return Point_3d{{p[0] * 1e8, p[1] * 1e8, p[2] * 1e8}}; })},
      {"scale 1e-8", 1e-8, transformed(x, [](Point_3d p) { return Point_3d{{p[0] * 1e-8, p[1] * 1e-8, p[2] * 1e-8}}; })},
      {"all three", 1e-8, transformed(x, [&](Point_3d p) {
         p = rotate(p, axis, -2.1);
         return Point_3d{{p[0] * 1e-8 + 5e-8, p[1] * 1e-8 - 1e-7, p[2] * 1e-8}};
       })},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const Hex_corners m = hex_corner_metrics(c.x);
    const double s3 = c.scale * c.scale * c.scale;
    for (int i = 0; i < 8; ++i) {
      INFO("corner " << i);
      CHECK(m.scaled_jacobian[i] == Approx(ref.scaled_jacobian[i]).epsilon(1e-12));
      CHECK(m.condition[i] == Approx(ref.condition[i]).epsilon(1e-12));
      CHECK(m.jacobian[i] == Approx(ref.jacobian[i] * s3).epsilon(1e-12));
    }
    CHECK(hex_volume(c.x) == Approx(ref_volume * s3).epsilon(1e-12));
  }
}

TEST_CASE("hex_volume: sheared, tapered and non-planar hexes against analytic values", "[quality][hex]") {
  SECTION("parallelepiped: |det| of its edge vectors") {
    const Point_3d a = {{2, 0, 0}}, b = {{1, 3, 0}}, c = {{0.5, 0.7, 4}};
    std::array<Point_3d, 8> x;
    for (std::size_t k = 0; k < 8; ++k)
      for (std::size_t j = 0; j < 3; ++j) {
        const auto& p = internal::corner_uvw[k];
        x[k][j] = p[0] * a[j] + p[1] * b[j] + p[2] * c[j];
      }
    CHECK(hex_volume(x) == Approx(24.0).epsilon(1e-14));
    // An affine hex has the same frame at every corner (up to signs and order).
    const Hex_corners m = hex_corner_metrics(x);
    const double sj = 24.0 / (2.0 * std::sqrt(10.0) * std::sqrt(0.25 + 0.49 + 16.0));
    for (int i = 0; i < 8; ++i) CHECK(m.scaled_jacobian[i] == Approx(sj));
  }
  SECTION("frustum: bottom square of side 1, concentric top of side a, height h") {
    const double a = 0.5, h = 2.0, lo = 0.5 - a / 2, hi = 0.5 + a / 2;
    const std::array<Point_3d, 8> x = {{{{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}},
                                        {{lo, lo, h}}, {{hi, lo, h}}, {{hi, hi, h}}, {{lo, hi, h}}}};
    CHECK(hex_volume(x) == Approx(h * (1 + a + a * a) / 3).epsilon(1e-14));
  }
  SECTION("pulled vertex, non-planar faces: 1 + 3d/4") {
    for (double d : {0.25, 1.0, -0.5}) {
      INFO("d = " << d);
      CHECK(hex_volume(pulled_cube(d)) == Approx(1 + 0.75 * d).epsilon(1e-14));
    }
  }
}

TEST_CASE("hex_corner_metric: the exact sign decides", "[quality][hex][exact]") {
  // Found by search: four points on the plane z = x + y (every coordinate and
  // every difference is exact), so CGAL::orientation is ZERO, while the
  // floating-point e1 . (e2 x e3) rounds to 1.4e-18, not 0.
  SECTION("exactly coplanar: 0, not positive or negative; condition infinite") {
    const Point_3d p0 = {{0x1.5b8d9f1be222p+0, 0x1.6683684820ff4p+0, 0x1.610883b20190ap+1}};
    const Point_3d p1 = {{0x1.b07b6cd0ef55p+0, 0x1.8f4ad4924fbdcp+0, 0x1.9fe320b19f896p+1}};
    const Point_3d p2 = {{0x1.930f3d70d6dbp+0, 0x1.352b34d48f6c4p+0, 0x1.641d3922b323ap+1}};
    const Point_3d p3 = {{0x1.0756704bea85cp+0, 0x1.b05d5ac5e7f72p+0, 0x1.5bd9e588e93e7p+1}};
    for (const Point_3d& p : {p0, p1, p2, p3}) REQUIRE(p[2] == p[0] + p[1]);
    const Corner_metrics m = hex_corner_metric(p0, p1, p2, p3);
    CHECK(m.jacobian == 0.0);
    CHECK(m.scaled_jacobian == 0.0);
    CHECK(m.condition == inf);

    // The same corner inside a hex (corner 0, neighbours 1, 3, 4).
    std::array<Point_3d, 8> x = unit_cube();
    x[0] = p0;
    x[1] = p1;
    x[3] = p2;
    x[4] = p3;
    const Hex_corners h = hex_corner_metrics(x);
    CHECK(h.jacobian[0] == 0.0);
    CHECK(h.scaled_jacobian[0] == 0.0);
    CHECK(h.condition[0] == inf);
  }
  SECTION("one ulp off the plane: the exact sign wins over the rounded one") {
    // z of the last point one ulp above the plane: exactly positive, the
    // floating determinant is -2.8e-17.
    const Corner_metrics pos = hex_corner_metric({{0x1.3902588d681a4p+0, 0x1.ba5944d879302p+0, 0x1.79adceb2f0a53p+1}},
                                                 {{0x1.80b7f11226394p+0, 0x1.0c9412136b21p+0, 0x1.46a60192c8ad2p+1}},
                                                 {{0x1.5e50d711375eep+0, 0x1.5c27b653b3658p+0, 0x1.5d3c46b275623p+1}},
                                                 {{0x1.bd103a7817e0cp+0, 0x1.ec76ee392526ep+0, 0x1.d4c394589e83cp+1}});
    CHECK(pos.jacobian > 0.0);
    CHECK(pos.scaled_jacobian > 0.0);
    CHECK(pos.scaled_jacobian < 1e-15);
    CHECK(pos.condition > 1e15);
    // One ulp below: exactly negative, the floating determinant is +6.9e-18.
    const Corner_metrics neg = hex_corner_metric({{0x1.6f4fd4cce7be6p+0, 0x1.cceb454033d0cp+0, 0x1.9e1d8d068dc79p+1}},
                                                 {{0x1.a27303ae11d96p+0, 0x1.83e1d926f25d4p+0, 0x1.932a6e6a821b5p+1}},
                                                 {{0x1.d9c992294c9f6p+0, 0x1.1b98bc2ab608ep+0, 0x1.7ab1272a01542p+1}},
                                                 {{0x1.5346299870ec6p+0, 0x1.31502564abec8p+0, 0x1.424b277e8e6c8p+1}});
    CHECK(neg.jacobian < 0.0);
    CHECK(neg.scaled_jacobian < 0.0);
    CHECK(neg.scaled_jacobian > -1e-15);
  }
  SECTION("a floating zero with a non-zero exact sign keeps the sign") {
    // One ulp below the plane z = x + y; the rounded determinant is exactly 0.
    const Corner_metrics m = hex_corner_metric({{0x1.42c1bd5bec784p+0, 0x1.06d7b52e7d9f2p+0, 0x1.24ccb945350bbp+1}},
                                               {{0x1.1ba21ce5e532cp+0, 0x1.5ddf00595b228p+0, 0x1.3cc08e9fa02aap+1}},
                                               {{0x1.00feb91957592p+0, 0x1.f0a9e55861e44p+0, 0x1.78d44f38dc9ebp+1}},
                                               {{0x1.b0f7752ad630ap+0, 0x1.eb2daa8d2e2f8p+0, 0x1.ce128fdc023p+1}});
    CHECK(m.jacobian > 0.0);
    CHECK(m.scaled_jacobian > 0.0);
    CHECK(m.scaled_jacobian == std::numeric_limits<double>::denorm_min());
    CHECK(m.condition == inf);
  }
}

TEST_CASE("hex_corner_metric: non-finite coordinates are reported, not passed to CGAL", "[quality][hex]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Corner_metrics m = hex_corner_metric({{0, 0, 0}}, {{nan, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}});
  CHECK(std::isnan(m.jacobian));
  CHECK(m.scaled_jacobian == -1.0);
  CHECK(m.condition == inf);
  const Corner_metrics i = hex_corner_metric({{inf, 0, 0}}, {{1, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}});
  CHECK(i.scaled_jacobian == -1.0);
}
