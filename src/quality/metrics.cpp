// The paper's per-corner metrics (Sec. 3.2) of hexahedra and boundary quads,
// and exact trilinear volumes. The only translation unit of hexflow_quality
// that includes CGAL: the sign of every hex corner Jacobian is
// CGAL::orientation of Epick (a static filter, exact only when needed).

#include <hexflow/internal/hex_ordering.h>
#include <hexflow/quality.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cassert>
#include <cmath>
#include <limits>

namespace hexflow {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

constexpr double infinity = std::numeric_limits<double>::infinity();

// Small vector algebra on Point_3d used as a vector.
inline Point_3d operator-(const Point_3d& a, const Point_3d& b) {
  return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
}
inline Point_3d operator+(const Point_3d& a, const Point_3d& b) {
  return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}};
}
inline Point_3d operator*(double s, const Point_3d& a) { return {{s * a[0], s * a[1], s * a[2]}}; }
inline double dot(const Point_3d& a, const Point_3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Point_3d cross(const Point_3d& a, const Point_3d& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
inline bool is_zero(const Point_3d& a) { return a[0] == 0 && a[1] == 0 && a[2] == 0; }
inline Kernel::Point_3 to_cgal(const Point_3d& p) { return Kernel::Point_3(p[0], p[1], p[2]); }

// The frame (a, b, n) of quad corner j: a = x_{j+1} - x_j, b = x_{j+3} - x_j
// and the unit vertex normal n (zero when it vanished).
struct Quad_frame {
  Point_3d a, b, n;
};
inline Quad_frame quad_corner_frame(const std::vector<Point_3d>& points, const std::array<Index, 4>& q,
                                    int j, const Point_3d& n) {
  const Point_3d& x = points[q[j]];
  return {points[q[(j + 1) % 4]] - x, points[q[(j + 3) % 4]] - x, n};
}

// The area vector (x2 - x0) x (x3 - x1) of a quad (twice its vector area).
inline Point_3d area_vector(const Point_3d& x0, const Point_3d& x1, const Point_3d& x2, const Point_3d& x3) {
  return cross(x2 - x0, x3 - x1);
}

} // namespace

Corner_metrics hex_corner_metric(const Point_3d& xi, const Point_3d& xa, const Point_3d& xb,
                                 const Point_3d& xc) {
  // The corner frame: the one place where e1, e2, e3 are formed.
  const Point_3d e1 = xa - xi, e2 = xb - xi, e3 = xc - xi;
  const double d1 = dot(e1, e1), d2 = dot(e2, e2), d3 = dot(e3, e3);
  if (!std::isfinite(d1 + d2 + d3))  // NaN or infinite coordinates: keep them away from CGAL
    return {std::numeric_limits<double>::quiet_NaN(), -1.0, infinity};
  if (is_zero(e1) || is_zero(e2) || is_zero(e3))  // 0/0 in hexeval, which makes it -1
    return {0.0, -1.0, infinity};

  const Point_3d c23 = cross(e2, e3);
  double det = dot(e1, c23);
  // Static filter: with m the largest coordinate of e1, e2, e3 (each exact
  // or rounded once), the rounding error of det is far below 1e-13 m^3 (CGAL's
  // own filter for this determinant uses 5.1e-15), so beyond that the sign
  // is certain and CGAL's exact predicate is needed only below it.
  double m = 0;
  for (const Point_3d* e : {&e1, &e2, &e3})
    for (double c : *e) m = std::max(m, std::fabs(c));
  if (!(std::fabs(det) > 1e-13 * m * m * m)) {
    const CGAL::Orientation exact = CGAL::orientation(to_cgal(xi), to_cgal(xa), to_cgal(xb), to_cgal(xc));
    if (exact == CGAL::ZERO) return {0.0, 0.0, infinity};
    const bool positive = (exact == CGAL::POSITIVE);
    if (det == 0) {  // below rounding: keep the exact sign with the least magnitude
      const double tiny = positive ? std::numeric_limits<double>::denorm_min()
                                   : -std::numeric_limits<double>::denorm_min();
      return {tiny, tiny, infinity};
    }
    if ((det > 0) != positive) det = -det;
  }

  const double scaled = det / (std::sqrt(d1) * std::sqrt(d2) * std::sqrt(d3));
  const Point_3d c31 = cross(e3, e1), c12 = cross(e1, e2);
  const double adjugate = std::sqrt(dot(c23, c23) + dot(c31, c31) + dot(c12, c12));
  const double condition = std::sqrt(d1 + d2 + d3) * adjugate / (3.0 * std::fabs(det));
  return {det, scaled, condition};
}

Hex_corners hex_corner_metrics(const std::array<Point_3d, 8>& x) {
  Hex_corners r;
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& n = internal::corner_neighbors[i];
    const Corner_metrics m = hex_corner_metric(x[i], x[n[0]], x[n[1]], x[n[2]]);
    r.jacobian[i] = m.jacobian;
    r.scaled_jacobian[i] = m.scaled_jacobian;
    r.condition[i] = m.condition;
  }
  return r;
}

std::map<int, double> material_volumes(const Hex_mesh_data& mesh) {
  // Volumes in parallel, a chunk at a time, summed in hex order.
  std::map<int, double> v;
  const std::size_t nh = mesh.hexes.size();
  constexpr std::size_t chunk = std::size_t(1) << 15;
  std::vector<double> vol(std::min(nh, chunk));
  for (std::size_t first = 0; first < nh; first += chunk) {
    const std::size_t last = std::min(nh, first + chunk);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(first, last, 256), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t h = r.begin(); h != r.end(); ++h) vol[h - first] = hex_volume(hex_points(mesh, static_cast<Index>(h)));
    });
    for (std::size_t h = first; h < last; ++h) v[mesh.materials[h]] += vol[h - first];
  }
  return v;
}

std::array<Point_3d, 8> hex_points(const Hex_mesh_data& mesh, Index h) {
  assert(h >= 0 && static_cast<std::size_t>(h) < mesh.hexes.size());
  const Hex& hex = mesh.hexes[h];
  std::array<Point_3d, 8> x;
  for (std::size_t c = 0; c < 8; ++c) {
    assert(hex[c] >= 0 && static_cast<std::size_t>(hex[c]) < mesh.points.size());
    x[c] = mesh.points[hex[c]];
  }
  return x;
}

std::vector<Hex_corners> hex_corner_metrics(const Hex_mesh_data& mesh) {
  std::vector<Hex_corners> r(mesh.hexes.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, r.size(), 256), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t h = b.begin(); h != b.end(); ++h) r[h] = hex_corner_metrics(hex_points(mesh, static_cast<Index>(h)));
  });
  return r;
}

namespace {

// The shape-function derivatives of hex_volume() at its 8 Gauss points,
// computed once by the same expressions (the same bits as computing them
// at every call).
struct Volume_rule {
  double d[8][8][3];  // [Gauss point][corner][d/du, d/dv, d/dw]
  Volume_rule() {
    const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
    int i = 0;
    for (double u : g)
      for (double v : g)
        for (double w : g) {
          const double p[3] = {u, v, w};
          for (std::size_t c = 0; c < 8; ++c) {
            const auto& uvw = internal::corner_uvw[c];
            double f[3], s[3];  // shape factor and its derivative per parameter
            for (int k = 0; k < 3; ++k) {
              f[k] = uvw[k] == 1 ? p[k] : 1.0 - p[k];
              s[k] = uvw[k] == 1 ? 1.0 : -1.0;
            }
            d[i][c][0] = s[0] * f[1] * f[2];
            d[i][c][1] = f[0] * s[1] * f[2];
            d[i][c][2] = f[0] * f[1] * s[2];
          }
          ++i;
        }
  }
};

} // namespace

double hex_volume(const std::array<Point_3d, 8>& x) {
  // det J of the trilinear map is of degree <= 2 in each parameter: the 2x2x2
  // Gauss rule integrates it exactly.
  static const Volume_rule rule;
  double volume = 0;
  for (int i = 0; i < 8; ++i) {
    Point_3d du{}, dv{}, dw{};  // dx/du, dx/dv, dx/dw
    for (std::size_t c = 0; c < 8; ++c) {
      const double* d = rule.d[i][c];
      du = du + d[0] * x[c];
      dv = dv + d[1] * x[c];
      dw = dw + d[2] * x[c];
    }
    volume += dot(du, cross(dv, dw)) / 8.0;
  }
  return volume;
}

double quad_area(const Point_3d& x0, const Point_3d& x1, const Point_3d& x2, const Point_3d& x3) {
  const Point_3d n = area_vector(x0, x1, x2, x3);
  return 0.5 * std::sqrt(dot(n, n));
}

std::vector<std::array<Point_3d, 4>> quad_vertex_normals(const std::vector<Point_3d>& points,
                                                         const std::vector<Boundary_quad>& quads) {
  // Incident (quad, corner) slots of every vertex, in quad order (so that the
  // sums are taken in the same order as hexeval's).
  const std::size_t nq = quads.size();
  std::vector<std::size_t> first(points.size() + 1, 0);
  for (const Boundary_quad& q : quads)
    for (Index v : q.vertices) {
      assert(v >= 0 && static_cast<std::size_t>(v) < points.size());
      ++first[v + 1];
    }
  for (std::size_t v = 0; v < points.size(); ++v) first[v + 1] += first[v];
  std::vector<std::size_t> slots(4 * nq), fill(first.begin(), first.end() - 1);
  std::vector<Point_3d> area(nq);
  for (std::size_t i = 0; i < nq; ++i) {
    const auto& q = quads[i].vertices;
    area[i] = area_vector(points[q[0]], points[q[1]], points[q[2]], points[q[3]]);
    for (std::size_t j = 0; j < 4; ++j) slots[fill[q[j]]++] = 4 * i + j;
  }

  std::vector<std::array<Point_3d, 4>> normals(nq);
  for (std::size_t v = 0; v < points.size(); ++v) {
    // Group the slots of v by patch: a vertex lies in few patches, so a
    // quadratic scan over its own slots is cheap.
    for (std::size_t s = first[v]; s < first[v + 1]; ++s) {
      const std::size_t qi = slots[s] / 4;
      const int patch = quads[qi].patch;
      bool seen = false;
      for (std::size_t t = first[v]; t < s && !seen; ++t) seen = quads[slots[t] / 4].patch == patch;
      if (seen) continue;
      Point_3d sum{};
      for (std::size_t t = s; t < first[v + 1]; ++t)
        if (quads[slots[t] / 4].patch == patch) sum = sum + area[slots[t] / 4];
      const double length = std::sqrt(dot(sum, sum));
      const Point_3d n = length > 0 ? (1.0 / length) * sum : Point_3d{};
      for (std::size_t t = s; t < first[v + 1]; ++t)
        if (quads[slots[t] / 4].patch == patch) normals[slots[t] / 4][slots[t] % 4] = n;
    }
  }
  return normals;
}

std::vector<Quad_corners> quad_corner_metrics(const std::vector<Point_3d>& points,
                                              const std::vector<Boundary_quad>& quads) {
  const std::vector<std::array<Point_3d, 4>> normals = quad_vertex_normals(points, quads);
  std::vector<Quad_corners> r(quads.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, quads.size(), 512), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t i = b.begin(); i != b.end(); ++i)
      for (int j = 0; j < 4; ++j) {
        const Quad_frame f = quad_corner_frame(points, quads[i].vertices, j, normals[i][j]);
        const double det = dot(cross(f.a, f.b), f.n);
        const double la = std::sqrt(dot(f.a, f.a)), lb = std::sqrt(dot(f.b, f.b));
        r[i].jacobian[j] = det;
        r[i].scaled_jacobian[j] = (la > 0 && lb > 0 && !is_zero(f.n)) ? det / (la * lb) : -1.0;
      }
  });
  return r;
}

} // namespace hexflow
