// Discrete geometry of Sec. 4.4 on analytic surfaces meshed with quads.

#include <catch2/catch.hpp>

#include <hexflow/discrete_geometry.h>
#include <hexflow/surface_generators.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

using namespace hexflow;

namespace {

double dot(const Point_3d& a, const Point_3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Largest relative errors of H and K (against 1/r, 1/r^2) and of the normal
/// (1 - cos of its angle with the radial direction) over the surface vertices.
struct Sphere_errors {
  double H = 0, K = 0, normal = 0, weight_sum = 0;
  std::size_t vertices = 0;
};

Sphere_errors sphere_errors(int n, double r, const Point_3d& c, const Geometry_parameters& gp) {
  const Quad_surface s = make_cube_sphere(n, r, c);
  Sphere_errors e;
  for (const Vertex_geometry& g : compute_discrete_geometry(s, gp)) {
    REQUIRE(g.kind == Fit_kind::first_ring);
    e.H = std::max(e.H, std::fabs(g.mean_curvature * r - 1));
    e.K = std::max(e.K, std::fabs(g.gaussian_curvature * r * r - 1));
    const Point_3d& p = s.points[static_cast<std::size_t>(g.vertex)];
    const Point_3d radial{{(p[0] - c[0]) / r, (p[1] - c[1]) / r, (p[2] - c[2]) / r}};
    e.normal = std::max(e.normal, 1 - dot(radial, g.normal));
    double sum = 0, scale = 0;
    for (double w : g.laplace_weights) { sum += w; scale += std::fabs(w); }
    e.weight_sum = std::max(e.weight_sum, std::fabs(sum) / scale);
    ++e.vertices;
  }
  return e;
}

} // namespace

TEST_CASE("discrete_geometry: a plane has H = K = 0 and a normal to the plane", "[fairing][geometry]") {
  // A tilted plane z = 0.3 x - 0.2 y on a 10 x 10 grid.
  const Quad_surface s = make_height_field(10, 10, 0.3, [](double x, double y) { return 0.3 * x - 0.2 * y; });
  const auto geometry = compute_discrete_geometry(s);
  REQUIRE(geometry.size() == 81);  // the 9 x 9 inner vertices
  const double l = std::sqrt(0.3 * 0.3 + 0.2 * 0.2 + 1);
  const Point_3d n{{-0.3 / l, 0.2 / l, 1 / l}};
  for (const Vertex_geometry& g : geometry) {
    CHECK(g.kind == Fit_kind::first_ring);
    CHECK(g.rank == 6);
    CHECK(std::fabs(g.mean_curvature) < 1e-12);
    CHECK(std::fabs(g.gaussian_curvature) < 1e-12);
    CHECK(dot(g.normal, n) == Approx(1).epsilon(1e-12));
    CHECK(g.ring.size() == 9);
    CHECK(g.area == Approx(0.09 * l));
  }
}

TEST_CASE("discrete_geometry: a sphere of radius r has H = 1/r, K = 1/r^2 within 2 %", "[fairing][geometry]") {
  // Equiangular cube sphere, 16 x 16 quads per face (1538 vertices, 8 of
  // valence 3): measured errors 0.43 % (H) and 0.87 % (K).
  for (double r : {1.0, 2.5, 1e3}) {
    CAPTURE(r);
    const Sphere_errors e = sphere_errors(16, r, {{0.5 * r, -3.0, 7.0}}, Geometry_parameters());
    CHECK(e.vertices == 1538);
    CHECK(e.H < 0.005);
    CHECK(e.K < 0.01);
    CHECK(e.normal < 1e-8);
    CHECK(e.weight_sum < 1e-12);  // the Laplacian of a constant vanishes
  }
}

TEST_CASE("discrete_geometry: the errors on a sphere are of second order", "[fairing][geometry]") {
  const Sphere_errors coarse = sphere_errors(8, 1, {{0, 0, 0}}, Geometry_parameters());
  const Sphere_errors fine = sphere_errors(16, 1, {{0, 0, 0}}, Geometry_parameters());
  CHECK(coarse.H / fine.H == Approx(4).epsilon(0.1));
  CHECK(coarse.K / fine.K == Approx(4).epsilon(0.1));
}

TEST_CASE("discrete_geometry: the paper's plain least squares and the normal equations agree", "[fairing][geometry]") {
  Geometry_parameters plain;
  plain.interpolate_vertex = false;
  const Sphere_errors a = sphere_errors(16, 1, {{0, 0, 0}}, plain);
  CHECK(a.H < 0.01);   // measured 0.56 %
  CHECK(a.K < 0.02);   // measured 1.1 %
  Geometry_parameters normal_equations;
  normal_equations.fit_method = Quadric_fit_method::normal_equations;
  const Sphere_errors b = sphere_errors(16, 1, {{0, 0, 0}}, normal_equations);
  const Sphere_errors c = sphere_errors(16, 1, {{0, 0, 0}}, Geometry_parameters());
  CHECK(b.H == Approx(c.H).epsilon(1e-4));
  CHECK(b.K == Approx(c.K).epsilon(1e-4));
}

TEST_CASE("discrete_geometry: a cylinder of radius r has H = 1/(2r), K = 0", "[fairing][geometry]") {
  const double r = 1.5;
  const Quad_surface s = make_cylinder(64, 20, r, 3.0);
  const auto geometry = compute_discrete_geometry(s);
  REQUIRE(geometry.size() == 64 * 19);  // the two border loops are curves
  for (const Vertex_geometry& g : geometry) {
    CHECK(std::fabs(2 * r * g.mean_curvature - 1) < 0.005);  // measured 0.24 %
    CHECK(std::fabs(g.gaussian_curvature) < 1e-10);
    CHECK(std::fabs(g.normal[2]) < 1e-12);
  }
}

TEST_CASE("discrete_geometry: the weights are the Laplace-Beltrami and Giaquinta-Hildebrandt operators", "[fairing][geometry]") {
  // On a sphere of radius r, Laplace-Beltrami(z) = -2 z / r^2 and
  // 1/2 sum w^D x = H, 1/2 sum w^B x = K n.
  const double r = 2;
  const Quad_surface s = make_cube_sphere(16, r);
  double worst_lap = 0, worst_h = 0, worst_k = 0;
  for (const Vertex_geometry& g : compute_discrete_geometry(s)) {
    double lap = 0;
    Point_3d h{}, k{};
    for (std::size_t j = 0; j < g.ring.size(); ++j) {
      const Point_3d& x = s.points[static_cast<std::size_t>(g.ring[j])];
      lap += g.laplace_weights[j] * x[2];
      for (int c = 0; c < 3; ++c) {
        h[c] += 0.5 * g.laplace_weights[j] * x[c];
        k[c] += 0.5 * g.gh_weights[j] * x[c];
      }
    }
    const double z = s.points[static_cast<std::size_t>(g.vertex)][2];
    worst_lap = std::max(worst_lap, std::fabs(lap + 2 * z / (r * r)) * r);
    for (int c = 0; c < 3; ++c) {
      worst_h = std::max(worst_h, std::fabs(h[c] - g.mean_curvature_vector[c]) * r);
      worst_k = std::max(worst_k, std::fabs(k[c] - g.gaussian_curvature * g.normal[c]) * r * r);
    }
  }
  CHECK(worst_lap < 0.01);
  CHECK(worst_h < 1e-9);
  CHECK(worst_k < 1e-3);
}

TEST_CASE("discrete_geometry: a rank-deficient ring falls back to the 2-ring", "[fairing][geometry]") {
  // A border vertex of a plane grid sees two quads: its six points lie on two
  // lines, so no quadric is determined by them (rank 5 of 6).
  const Quad_surface s = make_height_field(6, 6, 1.0, [](double x, double y) { return 0.05 * (x * x + y * y); });
  const Index border = 3;  // (3, 0): a curve vertex
  REQUIRE(s.vertex_class[border] == Vertex_class::curve);
  const Vertex_geometry g = vertex_geometry(s, border, 0);
  CHECK(g.kind == Fit_kind::second_ring);
  CHECK(g.rank == 6);
  CHECK(g.ring.size() == 15);  // the 5 x 3 grid points x = 1..5, y = 0..2
  // z = 0.05 (x^2 + y^2) at distance 3 from its apex: H = 0.0918, here from
  // a one-sided fit.
  CHECK(g.mean_curvature < 0);  // the paraboloid opens towards +z, the quads face +z
  CHECK(-g.mean_curvature == Approx(0.0918).epsilon(0.15));
}

#include <hexflow/internal/Quadric_fit.h>

TEST_CASE("Quadric_fitter: without the Gaussian terms (MCF) the mean curvature vector is the same", "[fairing][geometry]") {
  // The flows' fitter skips K and the Gauss vector for MCF; H and the mean
  // curvature vector must not change by a bit.
  const Quad_surface s = make_cube_sphere(8, 2.0);
  const std::vector<Vertex_geometry> gs = compute_discrete_geometry(s, Geometry_parameters());
  internal::Quadric_fitter fitter;
  std::size_t n = 0;
  for (const Vertex_geometry& g : gs) {
    if (g.kind != Fit_kind::first_ring) continue;
    std::vector<const Point_3d*> pts;
    for (Index v : g.ring) pts.push_back(&s.points[static_cast<std::size_t>(v)]);
    const internal::Vec3 n0 = internal::to_vec(g.normal);
    internal::Quadric_fit_result full, mean;
    REQUIRE(fitter.fit(pts.data(), static_cast<int>(pts.size()), n0, 0.5, 6, Geometry_parameters(), full, nullptr, nullptr));
    REQUIRE(fitter.fit(pts.data(), static_cast<int>(pts.size()), n0, 0.5, 6, Geometry_parameters(), mean, nullptr, nullptr,
                       false));
    CHECK(mean.mean_curvature_vector == full.mean_curvature_vector);
    CHECK(mean.H == full.H);
    CHECK(mean.normal == full.normal);
    CHECK(mean.K == 0);
    CHECK(full.K * 4 == Approx(1).epsilon(0.05));
    ++n;
  }
  CHECK(n > 100);
}

TEST_CASE("Quadric_fitter: a batch of fits gives the bits of the fits one by one", "[fairing][geometry]") {
  // fit_batch() runs the QR of up to batch_lanes systems interleaved; each
  // lane must give exactly the result, the weights and the failure of fit().
  // A staircase ball has rings of valence 3 to 6; a ring whose points lie on
  // the two tangent axes (u v = 0 at every point) is rank deficient.
  Quad_surface s = make_voxel_ball_surface(14, 5.0);
  std::uint64_t seed = 7;
  for (Point_3d& p : s.points)
    for (double& c : p) {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      c += 0.05 * (static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5);
    }
  const std::vector<Vertex_geometry> gs = compute_discrete_geometry(s, Geometry_parameters());
  std::vector<std::vector<Point_3d>> rings;  // copies: the degenerate ones are edited
  std::vector<internal::Vec3> normals;
  for (const Vertex_geometry& g : gs) {
    if (g.kind != Fit_kind::first_ring || g.ring.size() % 2 == 0) continue;
    std::vector<Point_3d> r;
    for (Index v : g.ring) r.push_back(s.points[static_cast<std::size_t>(v)]);
    rings.push_back(r);
    normals.push_back(internal::to_vec(g.normal));
    if (rings.size() % 5 == 0) {  // a degenerate copy: each ring point moved onto the nearer tangent axis
      const internal::Vec3 n = normals.back();
      internal::Vec3 a = std::fabs(n[0]) < 0.9 ? internal::Vec3(1, 0, 0) : internal::Vec3(0, 1, 0);
      const internal::Vec3 e1 = (a - a.dot(n) * n).normalized(), e2 = n.cross(e1);
      const internal::Vec3 x0 = internal::to_vec(r[0]);
      for (std::size_t k = 1; k < r.size(); ++k) {
        const internal::Vec3 d = internal::to_vec(r[k]) - x0;
        const double u = d.dot(e1), v = d.dot(e2);
        r[k] = internal::to_point(x0 + (std::fabs(u) > std::fabs(v) ? u * e1 : v * e2) + 0.1 * n);
      }
      rings.push_back(r);
      normals.push_back(n);
    }
  }
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  auto same_vec = [&](const internal::Vec3& a, const internal::Vec3& b) {
    return same(a[0], b[0]) && same(a[1], b[1]) && same(a[2], b[2]);
  };
  internal::Quadric_fitter one, batch;
  const Geometry_parameters gp;
  constexpr int L = internal::Quadric_fitter::batch_lanes;
  std::size_t compared = 0, failed = 0, shapes_seen[14] = {0};
  for (int gauss = 0; gauss < 2; ++gauss)
    for (int with_weights = 0; with_weights < 2; ++with_weights)
      for (int m : {7, 9, 11, 13}) {
        REQUIRE(internal::Quadric_fitter::batchable(m, 6, gp));
        std::vector<std::size_t> idx;
        for (std::size_t i = 0; i < rings.size(); ++i)
          if (static_cast<int>(rings[i].size()) == m) idx.push_back(i);
        shapes_seen[m] += idx.size();
        // batches of 1, 2, ..., L lanes in turn
        for (std::size_t i0 = 0, n = 1; i0 < idx.size(); i0 += n, n = n % L + 1) {
          const int k = static_cast<int>(std::min(n, idx.size() - i0));
          std::vector<const Point_3d*> pts[L];
          const Point_3d* const* pp[L];
          internal::Vec3 n0[L];
          double ell[L];
          std::vector<double> wd[L], wb[L];
          double* wD[L];
          double* wB[L];
          for (int l = 0; l < k; ++l) {
            const std::vector<Point_3d>& r = rings[idx[i0 + l]];
            for (const Point_3d& q : r) pts[l].push_back(&q);
            pp[l] = pts[l].data();
            n0[l] = normals[idx[i0 + l]];
            ell[l] = 0.9 + 0.05 * l;
            wd[l].assign(r.size(), -7.0);
            wb[l].assign(r.size(), -7.0);
            wD[l] = wd[l].data();
            wB[l] = l % 2 ? wb[l].data() : nullptr;  // weights may be asked for some lanes only
          }
          internal::Quadric_fit_result res[L];
          bool ok[L];
          batch.fit_batch(k, pp, m, n0, ell, gp, res, ok, with_weights ? wD : nullptr, with_weights ? wB : nullptr,
                          gauss == 1);
          for (int l = 0; l < k; ++l) {
            std::vector<double> wd1(static_cast<std::size_t>(m), -7.0), wb1(static_cast<std::size_t>(m), -7.0);
            internal::Quadric_fit_result r1;
            const bool ok1 = one.fit(pp[l], m, n0[l], ell[l], 6, gp, r1, with_weights ? wd1.data() : nullptr,
                                     with_weights && wB[l] ? wb1.data() : nullptr, gauss == 1);
            REQUIRE(ok[l] == ok1);
            ++compared;
            if (!ok1) {
              if (gauss == 1 || !with_weights) ++failed;  // (weights without the Gaussian terms: always refused)
              CHECK(res[l].rank == r1.rank);
              continue;
            }
            CHECK(res[l].kind == r1.kind);
            CHECK(res[l].rank == r1.rank);
            CHECK(same_vec(res[l].normal, r1.normal));
            CHECK(same_vec(res[l].mean_curvature_vector, r1.mean_curvature_vector));
            CHECK(same_vec(res[l].gauss_vector, r1.gauss_vector));
            CHECK(same(res[l].H, r1.H));
            CHECK(same(res[l].K, r1.K));
            if (with_weights)
              for (int j = 0; j < m; ++j) {
                CHECK(same(wd[l][static_cast<std::size_t>(j)], wd1[static_cast<std::size_t>(j)]));
                if (wB[l]) CHECK(same(wb[l][static_cast<std::size_t>(j)], wb1[static_cast<std::size_t>(j)]));
              }
          }
        }
      }
  for (int m : {7, 9, 11}) CHECK(shapes_seen[m] > 0);
  CHECK(compared > 400);
  CHECK(failed > 10);               // the degenerate rings are refused in the batch as one by one
  CHECK(failed < compared / 2);
}
