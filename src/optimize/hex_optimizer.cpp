// internal::Hex_optimizer: the local (Eq. 19), global (Eq. 20-22) and
// threshold (Sec. 4.6.3) moves of the interior optimisation.

#include <hexflow/internal/Hex_optimizer.h>
#include <hexflow/internal/Max_min_lp.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/quality.h>

#include "vec3.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace hexflow {
namespace internal {

using namespace opt;

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// slot[c][j]: the position of corner c among the edge neighbours of its j-th
// edge neighbour k = corner_neighbors[c][j] (corner_neighbors[k][slot] == c).
struct Slot_table {
  std::array<std::array<int, 3>, 8> slot{};
  std::array<std::array<int, 3>, 8> face_diagonal{};  // corners differing from c in two parameters
  Slot_table() {
    for (int c = 0; c < 8; ++c) {
      for (int j = 0; j < 3; ++j) {
        const int k = corner_neighbors[c][j];
        for (int s = 0; s < 3; ++s)
          if (corner_neighbors[k][s] == c) slot[c][j] = s;
      }
      int n = 0;
      for (int k = 0; k < 8; ++k) {
        int diff = 0;
        for (int a = 0; a < 3; ++a) diff += corner_uvw[c][a] != corner_uvw[k][a];
        if (diff == 2) face_diagonal[c][n++] = k;
      }
    }
  }
};
const Slot_table& tables() {
  static const Slot_table t;
  return t;
}

// The frame of corner k of hex `hex` at `points`.
struct Frame {
  Point_3d e[3];
  double l[3];
  double jacobian, product;
};
inline Frame frame(const std::vector<Point_3d>& x, const Hex& hex, int k) {
  Frame f;
  const Point_3d& xk = x[hex[k]];
  for (int s = 0; s < 3; ++s) {
    f.e[s] = x[hex[corner_neighbors[k][s]]] - xk;
    f.l[s] = norm(f.e[s]);
  }
  f.jacobian = dot(f.e[0], cross(f.e[1], f.e[2]));
  f.product = f.l[0] * f.l[1] * f.l[2];
  return f;
}

// The scaled Jacobian of corner k, equal to hex_corner_metric's: computed
// with the same formula in floating point when the determinant is far enough
// from zero for its sign to be certain (a static filter: |det| > 1e-13 m^3,
// m the largest edge coordinate, well above the 5.1e-15 m^3 rounding bound of
// CGAL's own filter), by hex_corner_metric (exact sign) otherwise.
inline double corner_sj(const std::vector<Point_3d>& x, const Hex& hex, int k) {
  const auto& n = corner_neighbors[k];
  const Point_3d& xi = x[hex[k]];
  const Point_3d e1 = x[hex[n[0]]] - xi, e2 = x[hex[n[1]]] - xi, e3 = x[hex[n[2]]] - xi;
  double m = 0;
  for (int a = 0; a < 3; ++a) m = std::max({m, std::fabs(e1[a]), std::fabs(e2[a]), std::fabs(e3[a])});
  const double det = dot(e1, cross(e2, e3));
  if (std::fabs(det) > 1e-13 * m * m * m)
    return det / (std::sqrt(dot(e1, e1)) * std::sqrt(dot(e2, e2)) * std::sqrt(dot(e3, e3)));
  return hex_corner_metric(xi, x[hex[n[0]]], x[hex[n[1]]], x[hex[n[2]]]).scaled_jacobian;
}

// The condition number of corner k, |A|_F |adj A|_F / (3 det A) with the
// columns of A its three edges (quality.h's formula); infinity when the
// corner is flat or inverted (the scaled Jacobian's business).
inline double corner_condition(const std::vector<Point_3d>& x, const Hex& hex, int k) {
  const auto& n = corner_neighbors[k];
  const Point_3d& xi = x[hex[k]];
  const Point_3d e1 = x[hex[n[0]]] - xi, e2 = x[hex[n[1]]] - xi, e3 = x[hex[n[2]]] - xi;
  const Point_3d c23 = cross(e2, e3), c31 = cross(e3, e1), c12 = cross(e1, e2);
  const double det = dot(e1, c23);
  if (!(det > 0)) return infinity;
  return std::sqrt(dot(e1, e1) + dot(e2, e2) + dot(e3, e3)) * std::sqrt(dot(c23, c23) + dot(c31, c31) + dot(c12, c12)) /
         (3.0 * det);
}

// The gradient of value() with respect to x[v] within the span of the d
// orthonormal vectors b, by central differences of step eps; x[v] is put
// back.
template <class Value>
Point_3d central_gradient(std::vector<Point_3d>& x, Index v, const std::array<Point_3d, 3>& b, int d, double eps,
                          Value value) {
  const Point_3d x0 = x[v];
  Point_3d g{{0, 0, 0}};
  for (int i = 0; i < d; ++i) {
    x[v] = x0 + eps * b[i];
    const double up = value();
    x[v] = x0 - eps * b[i];
    const double down = value();
    g += ((up - down) / (2 * eps)) * b[i];
  }
  x[v] = x0;
  return g;
}

// Gradient of the Jacobian of corner k with respect to the point of corner
// `at` of the same hex (`at` is k or one of its edge neighbours).
inline Point_3d jacobian_gradient(const Frame& f, int k, int at) {
  if (at == k) return -1.0 * (cross(f.e[1], f.e[2]) + cross(f.e[2], f.e[0]) + cross(f.e[0], f.e[1]));
  for (int s = 0; s < 3; ++s)
    if (corner_neighbors[k][s] == at) return cross(f.e[(s + 1) % 3], f.e[(s + 2) % 3]);
  return {{0, 0, 0}};
}

// Gradient of the scaled Jacobian of corner k with respect to corner `at`.
inline Point_3d scaled_jacobian_gradient(const Frame& f, int k, int at) {
  if (!(f.product > 0)) return jacobian_gradient(f, k, at);
  const double sj = f.jacobian / f.product;
  Point_3d g = (1.0 / f.product) * jacobian_gradient(f, k, at);
  if (at == k) {
    for (int s = 0; s < 3; ++s) g += (sj / (f.l[s] * f.l[s])) * f.e[s];
  } else {
    for (int s = 0; s < 3; ++s)
      if (corner_neighbors[k][s] == at) g += (-sj / (f.l[s] * f.l[s])) * f.e[s];
  }
  return g;
}

// An upper bound on the optimum t of the LP  max t  s.t.  t <= lin_r + a_r . u
// (every row r), |u_j| <= 1 (j < d), by weak duality: for weights w_r >= 0
// summing to 1, t <= sum w_r lin_r + |sum w_r a_r|_1. Tried: each row alone,
// and the worst row r0 (smallest lin) paired with each other row, at the
// breakpoints of the pair's piecewise linear bound. About 1 us for 32 rows,
// against 20-30 us for the GLPK solve it can spare.
double max_min_upper_bound(int d, const std::vector<std::array<double, 3>>& a, const std::vector<double>& lin) {
  const std::size_t m = a.size();
  if (m == 0) return infinity;
  std::size_t r0 = 0;
  double best = infinity;
  for (std::size_t r = 0; r < m; ++r) {
    if (lin[r] < lin[r0]) r0 = r;
    double l1 = 0;
    for (int j = 0; j < d; ++j) l1 += std::fabs(a[r][j]);
    best = std::min(best, lin[r] + l1);
  }
  auto pair_value = [&](std::size_t s, double w) {  // weight w on r0, 1 - w on s
    double v = w * lin[r0] + (1 - w) * lin[s];
    for (int j = 0; j < d; ++j) v += std::fabs(w * a[r0][j] + (1 - w) * a[s][j]);
    return v;
  };
  for (std::size_t s = 0; s < m; ++s) {
    if (s == r0) continue;
    for (int j = 0; j < d; ++j) {
      const double den = a[s][j] - a[r0][j];
      if (den == 0) continue;
      const double w = a[s][j] / den;  // where component j of the combination vanishes
      if (w > 0 && w < 1) best = std::min(best, pair_value(s, w));
    }
  }
  return best;
}

} // namespace

// ---------------------------------------------------------------------------
// Free helpers

std::string check_optimization_input(const Hex_mesh_data& mesh, const Boundary_data& boundary,
                                     const Motion_parameters& motion) {
  const std::size_t n = mesh.points.size();
  if (mesh.materials.size() != mesh.hexes.size())
    return "mesh: " + std::to_string(mesh.materials.size()) + " materials for " + std::to_string(mesh.hexes.size()) +
           " hexes";
  for (std::size_t v = 0; v < n; ++v)
    if (!finite(mesh.points[v])) return "vertex " + std::to_string(v) + ": non-finite coordinate";
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    const Hex& hex = mesh.hexes[h];
    for (int c = 0; c < 8; ++c) {
      if (hex[c] < 0 || static_cast<std::size_t>(hex[c]) >= n)
        return "hex " + std::to_string(h) + ": vertex index out of range";
      for (int d = 0; d < c; ++d)
        if (hex[d] == hex[c]) return "hex " + std::to_string(h) + ": vertex repeated";
    }
  }
  const std::string b = Boundary_projector::check(boundary, n);
  if (!b.empty()) return b;
  if (motion.reference_points) {
    if (motion.reference_points->size() != n) return "reference points: wrong number of points";
    for (std::size_t v = 0; v < n; ++v)
      if (!finite((*motion.reference_points)[v])) return "reference point " + std::to_string(v) + ": non-finite";
  }
  if (!motion.reference_volumes.empty()) {
    for (int m : mesh.materials)
      if (!motion.reference_volumes.count(m))
        return "reference volumes: material " + std::to_string(m) + " has none";
    for (const auto& e : motion.reference_volumes)
      if (!std::isfinite(e.second)) return "reference volume of material " + std::to_string(e.first) + ": non-finite";
  }
  if (!(motion.volume_tolerance >= 0) || !std::isfinite(motion.volume_tolerance))
    return "volume_tolerance must be a finite number >= 0";
  if (!(motion.min_edge_fraction >= 0 && motion.min_edge_fraction < 1))
    return "min_edge_fraction must be in [0, 1)";
  if (!(motion.min_quad_scaled_jacobian >= -1 && motion.min_quad_scaled_jacobian <= 1))
    return "min_quad_scaled_jacobian must be in [-1, 1]";
  if (!(motion.junction_radius >= 0 && motion.junction_radius <= 1))
    return "junction_radius must be in [0, 1]";
  if (!(motion.doublet_kink_radius >= 0 && motion.doublet_kink_radius <= 1))
    return "doublet_kink_radius must be in [0, 1]";
  if (!(motion.surface_release_radius >= 0 && motion.surface_release_radius <= 1))
    return "surface_release_radius must be in [0, 1]";
  if (!(motion.surface_release_below >= -1 && motion.surface_release_below <= 1))
    return "surface_release_below must be in [-1, 1]";
  return std::string();
}

namespace {
// Calls compute(i, slot) for i in [0, n) in parallel, chunk by chunk, and
// then reduce(i, slot) in index order: reductions (sums above all) come out
// the same for any number of threads. The buffer holds one chunk.
template <class T, class Compute, class Reduce>
void chunked_map_reduce(std::size_t n, Compute compute, Reduce reduce) {
  constexpr std::size_t chunk = std::size_t(1) << 15;
  std::vector<T> buffer(std::min(n, chunk));
  for (std::size_t first = 0; first < n; first += chunk) {
    const std::size_t last = std::min(n, first + chunk);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(first, last, 256), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) compute(i, buffer[i - first]);
    });
    for (std::size_t i = first; i < last; ++i) reduce(i, buffer[i - first]);
  }
}
} // namespace

Corner_summary summarize_corners(const Hex_mesh_data& mesh, double target) {
  Corner_summary s;
  double sum = 0, mn = infinity;
  chunked_map_reduce<Hex_corners>(
      mesh.hexes.size(),
      [&](std::size_t h, Hex_corners& c) { c = hex_corner_metrics(hex_points(mesh, static_cast<Index>(h))); },
      [&](std::size_t, const Hex_corners& c) {
        for (int k = 0; k < 8; ++k) {
          const double sj = c.scaled_jacobian[k];
          s.negative += c.jacobian[k] < 0;
          s.non_positive += !(sj > 0);
          s.below_target += sj < target;
          mn = std::min(mn, sj);
          sum += sj;
        }
      });
  s.corners = 8 * mesh.hexes.size();
  s.min_scaled_jacobian = s.corners ? mn : 0;
  s.mean_scaled_jacobian = s.corners ? sum / static_cast<double>(s.corners) : 0;
  return s;
}

std::vector<std::pair<int, double>> material_volumes(const Hex_mesh_data& mesh, const std::vector<Point_3d>& points) {
  std::map<int, double> v;
  chunked_map_reduce<double>(
      mesh.hexes.size(),
      [&](std::size_t h, double& vol) {
        std::array<Point_3d, 8> x;
        for (int c = 0; c < 8; ++c) x[c] = points[mesh.hexes[h][c]];
        vol = hex_volume(x);
      },
      [&](std::size_t h, double vol) { v[mesh.materials[h]] += vol; });
  return {v.begin(), v.end()};
}

// ---------------------------------------------------------------------------
// Construction

Hex_optimizer::Hex_optimizer(Hex_mesh_data& mesh, const Boundary_data& boundary, const Motion_parameters& motion)
    : mesh_(mesh), boundary_(boundary), motion_(motion), start_(mesh.points) {
  const std::size_t n = mesh.points.size(), nh = mesh.hexes.size();
  const std::vector<Point_3d>& reference = motion.reference_points ? *motion.reference_points : start_;
  projector_ = std::make_unique<Boundary_projector>(boundary, reference);
  motion_.reference_points = nullptr;  // not kept: the caller's vector may go away

  vh_offset_.assign(n + 1, 0);
  for (const Hex& hex : mesh.hexes)
    for (Index v : hex) ++vh_offset_[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < n; ++i) vh_offset_[i + 1] += vh_offset_[i];
  vh_.resize(vh_offset_[n]);
  {
    std::vector<std::size_t> fill(vh_offset_.begin(), vh_offset_.end() - 1);
    for (std::size_t h = 0; h < nh; ++h)
      for (int c = 0; c < 8; ++c) vh_[fill[static_cast<std::size_t>(mesh.hexes[h][c])]++] = static_cast<Index>(8 * h + c);
  }

  // The corners' scaled Jacobians at the start (the released surface
  // vertices below are chosen by them).
  sj_.resize(8 * nh);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nh, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t h = r.begin(); h != r.end(); ++h)
      for (int k = 0; k < 8; ++k) sj_[8 * h + k] = corner_sj(mesh.points, mesh.hexes[h], k);
  });

  mobility_.assign(n, immobile);
  for (std::size_t v = 0; v < n; ++v) {
    if (vh_offset_[v] == vh_offset_[v + 1]) continue;  // on no hex
    switch (boundary.vertex_class[v]) {
      case Vertex_class::interior: mobility_[v] = free_3d; break;
      case Vertex_class::surface: mobility_[v] = motion.boundary == Boundary_motion::slide ? on_surface : immobile; break;
      case Vertex_class::curve: mobility_[v] = motion.boundary == Boundary_motion::slide ? on_curve : immobile; break;
      case Vertex_class::fixed: mobility_[v] = immobile; break;
    }
  }
  // Junctions (Motion_parameters::junction_radius): a ball around the
  // reference position, of the given fraction of the mean edge length there;
  // on the outer skin the coordinate of every box side the vertex lies on is
  // kept, and a vertex at a box corner or on a skin off the box sides stays.
  // Doublet kinks (Motion_parameters::doublet_kink_radius): curve vertices at
  // a flat quad doublet corner, within a tube around the reference curve.
  // Released surface vertices (Motion_parameters::surface_release_radius):
  // interface vertices with a bad hex corner, within a slab around the
  // reference patch.
  const bool junctions = motion.boundary == Boundary_motion::slide && motion.junction_radius > 0;
  const bool kinks = motion.boundary == Boundary_motion::slide && motion.doublet_kink_radius > 0;
  const bool surfaces = motion.boundary == Boundary_motion::slide && motion.surface_release_radius > 0;
  if (junctions || kinks || surfaces) {
    junction_radius_.assign(n, 0.0);
    junction_kept_axes_.assign(n, 0);
    // the box sides v lies on (bit a: coordinate a), or 8 on a skin off them
    auto box_axes = [&](std::size_t v) {
      unsigned axes = 0;
      for (const int* q = projector_->quads_begin(static_cast<Index>(v)); q != projector_->quads_end(static_cast<Index>(v)); ++q) {
        const Boundary_quad& bq = boundary.quads[static_cast<std::size_t>(*q)];
        if (bq.other_hex != -1) continue;
        const int side = boundary.patches[static_cast<std::size_t>(bq.patch)].box_side;
        if (side == no_box_side) return 8u;
        axes |= 1u << (side / 2);
      }
      return axes;
    };
    // f times the mean reference length of the edges at v's hex corners
    auto radius = [&](std::size_t v, double f) {
      double sum = 0;
      int count = 0;
      for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
        const Hex& hex = mesh.hexes[vh_[i] / 8];
        for (int j = 0; j < 3; ++j, ++count) sum += distance(reference[v], reference[hex[corner_neighbors[vh_[i] % 8][j]]]);
      }
      return f * sum / count;
    };
    // the curve neighbours of every curve vertex
    std::vector<std::array<Index, 2>> curve_nb;
    if (kinks) {
      curve_nb.assign(n, {{-1, -1}});
      for (const Curve& c : boundary.curves)
        for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i) {
          const std::size_t a = static_cast<std::size_t>(c.vertices[i]), b = static_cast<std::size_t>(c.vertices[i + 1]);
          curve_nb[a][1] = c.vertices[i + 1];
          curve_nb[b][0] = c.vertices[i];
        }
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (vh_offset_[v] == vh_offset_[v + 1]) continue;
      const Vertex_class cls = boundary.vertex_class[v];
      if (cls == Vertex_class::fixed && junctions) {
        const unsigned axes = box_axes(v);
        if (axes >= 7u) continue;
        mobility_[v] = at_junction;
        junction_radius_[v] = radius(v, motion.junction_radius);
        junction_kept_axes_[v] = static_cast<std::uint8_t>(axes);
      } else if (cls == Vertex_class::curve && kinks && mobility_[v] == on_curve) {
        const Index a = curve_nb[v][0], b = curve_nb[v][1];
        if (a < 0 || b < 0) continue;
        bool flat = false;
        for (const int* q = projector_->quads_begin(static_cast<Index>(v)); q != projector_->quads_end(static_cast<Index>(v)) && !flat; ++q) {
          const auto& qv = boundary.quads[static_cast<std::size_t>(*q)].vertices;
          for (int j = 0; j < 4; ++j) {
            if (qv[j] != static_cast<Index>(v)) continue;
            const Index next = qv[(j + 1) % 4], prev = qv[(j + 3) % 4];
            if (((next == a && prev == b) || (next == b && prev == a)) &&
                projector_->quad_corner(*q, j, mesh.points) < motion.min_quad_scaled_jacobian)
              flat = true;
          }
        }
        if (!flat) continue;
        const unsigned axes = box_axes(v);
        if (axes == 8u || (axes & (axes - 1)) != 0) continue;  // off the box sides, or on a box edge
        mobility_[v] = off_curve;
        junction_radius_[v] = radius(v, motion.doublet_kink_radius);
        junction_kept_axes_[v] = static_cast<std::uint8_t>(axes);
      } else if (cls == Vertex_class::surface && surfaces && mobility_[v] == on_surface) {
        if (box_axes(v) != 0u) continue;  // on the outer skin
        if (!(star_min(static_cast<Index>(v)) < motion.surface_release_below)) continue;  // its worst dependent hex corner
        mobility_[v] = off_surface;
        junction_radius_[v] = radius(v, motion.surface_release_radius);
        junction_kept_axes_[v] = 0;
      }
    }
  }

  // Materials, their reference and current volumes, h = cbrt(mean |hex volume|).
  std::map<int, int> index;
  for (int m : mesh.materials) index.emplace(m, 0);
  for (auto& e : index) {
    e.second = static_cast<int>(materials_.size());
    materials_.push_back(e.first);
  }
  material_index_.resize(nh);
  for (std::size_t h = 0; h < nh; ++h) material_index_[h] = index[mesh.materials[h]];
  const std::size_t nm = materials_.size();
  reference_volume_.assign(nm, 0);
  volume_.assign(nm, 0);
  h_.assign(nm, 0);
  std::vector<double> abs_volume(nm, 0);
  std::vector<std::size_t> count(nm, 0);
  chunked_map_reduce<std::array<double, 2>>(
      nh,
      [&](std::size_t h, std::array<double, 2>& vols) {
        std::array<Point_3d, 8> x, xr;
        for (int c = 0; c < 8; ++c) {
          x[c] = mesh.points[mesh.hexes[h][c]];
          xr[c] = reference[mesh.hexes[h][c]];
        }
        vols = {{hex_volume(x), hex_volume(xr)}};
      },
      [&](std::size_t h, const std::array<double, 2>& vols) {
        const int m = material_index_[h];
        volume_[m] += vols[0];
        reference_volume_[m] += vols[1];
        abs_volume[m] += std::fabs(vols[0]);
        ++count[m];
      });
  start_volume_ = volume_;
  for (std::size_t m = 0; m < nm; ++m) {
    const auto it = motion.reference_volumes.find(materials_[m]);
    if (it != motion.reference_volumes.end()) reference_volume_[m] = it->second;
  }
  for (std::size_t m = 0; m < nm; ++m) h_[m] = count[m] ? std::cbrt(abs_volume[m] / static_cast<double>(count[m])) : 0;
}

// ---------------------------------------------------------------------------
// Stars and trial moves

std::size_t Hex_optimizer::star(Index v, std::vector<Index>& corners) const {
  corners.clear();
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Index hc = vh_[i];
    const Index h8 = hc - hc % 8;
    const int c = static_cast<int>(hc % 8);
    corners.push_back(hc);
    for (int j = 0; j < 3; ++j) corners.push_back(h8 + corner_neighbors[c][j]);
  }
  return corners.size();
}

double Hex_optimizer::star_min(Index v) const {
  double m = infinity;
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Index hc = vh_[i];
    const Index h8 = hc - hc % 8;
    const int c = static_cast<int>(hc % 8);
    m = std::min(m, sj_[hc]);
    for (int j = 0; j < 3; ++j) m = std::min(m, sj_[h8 + corner_neighbors[c][j]]);
  }
  return m;
}

double Hex_optimizer::edge_lengths(Index v, std::vector<double>& lengths) const {
  const Point_3d& x = mesh_.points[v];
  lengths.clear();
  double sum = 0;
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Hex& hex = mesh_.hexes[vh_[i] / 8];
    for (int j = 0; j < 3; ++j) {
      lengths.push_back(distance(x, mesh_.points[hex[corner_neighbors[vh_[i] % 8][j]]]));
      sum += lengths.back();
    }
  }
  return lengths.empty() ? 0 : sum / static_cast<double>(lengths.size());
}

bool Hex_optimizer::edges_allow(Index v, const Point_3d& p, const std::vector<double>& before, double shortest) const {
  std::size_t e = 0;
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Hex& hex = mesh_.hexes[vh_[i] / 8];
    for (int j = 0; j < 3; ++j, ++e) {
      // len < c, decided on the squares when they are clearly apart (a
      // relative band of 1e-14, far above the rounding of the squares), by
      // the rounded square root itself otherwise: the same answer as
      // comparing the rounded length, without its square root.
      const Point_3d d = p - mesh_.points[hex[corner_neighbors[vh_[i] % 8][j]]];
      const double d2 = dot(d, d);
      const double c = std::min(before[e], shortest), c2 = c * c;
      if (d2 < c2 * (1 - 1e-14)) return false;
      if (!(d2 > c2 * (1 + 1e-14)) && std::sqrt(d2) < c) return false;
    }
  }
  return true;
}

bool Hex_optimizer::evaluate_at(Index v, const Point_3d& p, double tau, Star_state& after, double reject_below,
                               bool reject_equal) {
  const Point_3d old = mesh_.points[v];
  // The star and the edges at v before the move: the same for every trial of
  // v until a vertex moves (keep() and the pre-smoothing forget them).
  if (star_cache_vertex_ != v) {
    star(v, scratch_corners_);
    star_cache_mean_length_ = edge_lengths(v, scratch_length_);
    star_cache_vertex_ = v;
  }
  scratch_sj_.resize(scratch_corners_.size());
  const double l_old = star_cache_mean_length_;
  const double shortest = motion_.min_edge_fraction * l_old;
  if (!edges_allow(v, p, scratch_length_, shortest)) return false;
  // The corners first (they refuse most trials, and a refusal stops at the
  // first corner that decides it), the boundary quads of a sliding vertex
  // last; every test must pass, so the order does not change the answer.
  mesh_.points[v] = p;
  after.min = infinity;
  after.deficit = 0;
  for (std::size_t i = 0; i < scratch_corners_.size(); ++i) {
    const Index hk = scratch_corners_[i];
    const double sj = corner_sj(mesh_.points, mesh_.hexes[hk / 8], static_cast<int>(hk % 8));
    scratch_sj_[i] = sj;
    if ((sj_[hk] > 0 && !(sj > 0)) || sj < reject_below || (reject_equal && sj == reject_below)) {
      mesh_.points[v] = old;
      return false;
    }
    after.min = std::min(after.min, sj);
    if (sj < tau) after.deficit += tau - sj;
  }
  mesh_.points[v] = old;
  const bool sliding = boundary_mobile(v);
  if (sliding) {
    // the quads at v before the move: the same for every trial of v until a
    // vertex moves (keep() and the pre-smoothing forget it)
    if (quad_cache_vertex_ != v) {
      projector_->quad_values(v, mesh_.points, quad_cache_values_);
      quad_cache_min_ = infinity;
      for (double x : quad_cache_values_) quad_cache_min_ = std::min(quad_cache_min_, x);
      quad_cache_vertex_ = v;
    }
    const double quad_floor = std::min(quad_cache_min_, motion_.min_quad_scaled_jacobian);
    mesh_.points[v] = p;
    projector_->quad_values(v, mesh_.points, quad_scratch_values_);
    mesh_.points[v] = old;
    if (!quads_allow(v, quad_cache_values_, quad_floor, quad_scratch_values_)) return false;
  }
  return true;
}

bool Hex_optimizer::quads_allow(Index v, const std::vector<double>& before, double floor,
                                const std::vector<double>& after) const {
  const bool off = mobility_[v] == at_junction || mobility_[v] == off_curve || mobility_[v] == off_surface;
  for (std::size_t i = 0; i < after.size(); ++i) {
    const double a = after[i];
    if (!(a >= floor)) return false;
    if (off && before[i] > 0 && !(a > 0)) return false;
  }
  return true;
}

void Hex_optimizer::keep(Index v, const Point_3d& p, int foot) {
  mesh_.points[v] = p;
  quad_cache_vertex_ = volume_cache_vertex_ = star_cache_vertex_ = -1;
  if (!lp_stuck_.empty())  // every star that depends on v may have changed
    for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i)
      for (Index u : mesh_.hexes[vh_[i] / 8]) lp_stuck_[u] = 0;
  for (std::size_t i = 0; i < scratch_corners_.size(); ++i) sj_[scratch_corners_[i]] = scratch_sj_[i];
  if (boundary_mobile(v)) {
    if (mobility_[v] != at_junction) projector_->commit(v, foot);
    for (std::size_t m = 0; m < scratch_delta_.size(); ++m) volume_[m] += scratch_delta_[m];
  }
}

bool Hex_optimizer::volume_allows(Index v, const Point_3d& p, std::vector<double>& delta) const {
  delta.assign(materials_.size(), 0.0);
  if (!boundary_mobile(v)) return true;
  Hex_mesh_data& mesh = mesh_;
  const Point_3d old = mesh.points[v];
  // The volumes before the move: the same for every trial of v until a vertex
  // moves (keep() and the pre-smoothing forget them).
  if (volume_cache_vertex_ != v) {
    volume_cache_.clear();
    for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) volume_cache_.push_back(hex_volume(hex_points(mesh, vh_[i] / 8)));
    volume_cache_vertex_ = v;
  }
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Index h = vh_[i] / 8;
    const double before = volume_cache_[i - vh_offset_[v]];
    mesh.points[v] = p;
    const double after = hex_volume(hex_points(mesh, h));
    mesh.points[v] = old;
    delta[material_index_[h]] += after - before;
  }
  return volume_change_allowed(delta);
}

bool Hex_optimizer::volume_change_allowed(const std::vector<double>& delta) const {
  for (std::size_t m = 0; m < materials_.size(); ++m) {
    if (delta[m] == 0) continue;
    const double dev_now = std::fabs(volume_[m] - reference_volume_[m]);
    const double dev_new = std::fabs(volume_[m] + delta[m] - reference_volume_[m]);
    if (dev_new > motion_.volume_tolerance * std::fabs(reference_volume_[m]) && dev_new > dev_now) return false;
  }
  return true;
}

double Hex_optimizer::local_edge_length(Index v) const {
  double sum = 0;
  int n = 0;
  const Point_3d& x = mesh_.points[v];
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Index hc = vh_[i];
    const Hex& hex = mesh_.hexes[hc / 8];
    for (int j = 0; j < 3; ++j) {
      sum += distance(x, mesh_.points[hex[corner_neighbors[hc % 8][j]]]);
      ++n;
    }
  }
  return n ? sum / n : 0;
}

int Hex_optimizer::basis(Index v, std::array<Point_3d, 3>& b) const {
  switch (mobility_[v]) {
    case at_junction:
    case off_curve:
    case off_surface: {
      int d = 0;
      for (int a = 0; a < 3; ++a)
        if (!(junction_kept_axes_[v] & (1u << a))) { b[d] = Point_3d{{0, 0, 0}}; b[d][a] = 1; ++d; }
      return d;
    }
    case free_3d:
      b = {{{{1, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}}}};
      return 3;
    case on_surface: {
      const Point_3d n = projector_->surface_normal(v, mesh_.points);
      if (norm(n) == 0) return 0;
      // the axis least aligned with n
      int a = 0;
      for (int i = 1; i < 3; ++i)
        if (std::fabs(n[i]) < std::fabs(n[a])) a = i;
      Point_3d axis{{0, 0, 0}};
      axis[a] = 1;
      b[0] = normalized(cross(n, axis));
      b[1] = cross(n, b[0]);
      return 2;
    }
    case on_curve: {
      b[0] = projector_->curve_tangent(v, mesh_.points);
      return norm(b[0]) == 0 ? 0 : 1;
    }
    default: return 0;
  }
}

Point_3d Hex_optimizer::constrain(Index v, const Point_3d& p, int& foot) const {
  foot = -1;
  if (mobility_[v] == on_surface) return projector_->project_surface(v, p, foot);
  if (mobility_[v] == on_curve) return projector_->project_curve(v, p, foot);
  if (mobility_[v] != off_curve && mobility_[v] != at_junction && mobility_[v] != off_surface) return p;
  // The coordinates of the box sides v lies on are the reference position's,
  // bit-exactly (a reference curve may be off a side's plane by rounding);
  // then the ball around the reference position (a junction), the tube
  // around the reference curve (a kink) or the slab along the reference patch
  // (a released surface vertex).
  const Point_3d& o = projector_->reference(v);
  auto keep_sides = [&](Point_3d& q) {
    for (int a = 0; a < 3; ++a)
      if (junction_kept_axes_[v] & (1u << a)) q[a] = o[a];
  };
  Point_3d q = p;
  keep_sides(q);
  const Point_3d c = mobility_[v] == off_curve     ? projector_->project_curve(v, q, foot)
                     : mobility_[v] == off_surface ? projector_->project_surface(v, q, foot)
                                                   : o;
  const Point_3d d = q - c;
  const double l = norm(d), r = junction_radius_[v];
  if (!(l > r)) return q;
  q = c + (r / l) * d;
  if (mobility_[v] == off_curve) keep_sides(q);
  return q;
}

// ---------------------------------------------------------------------------
// Local untangling, Eq. (19)

bool Hex_optimizer::lp_move(Index v, double trust_region, int halvings, double min_improvement,
                            Optimization_report& r) {
  const double l = local_edge_length(v);
  const double radius = trust_region * l;
  if (!(radius > 0) || !std::isfinite(radius)) return false;
  std::array<Point_3d, 3> b;
  const int d = basis(v, b);
  if (d == 0) return false;

  thread_local std::vector<std::array<double, 3>> rows;
  thread_local std::vector<double> rhs;
  thread_local std::vector<Index> corners;
  star(v, corners);
  rows.resize(corners.size());
  rhs.resize(corners.size());
  double old_min = infinity, linear_min = infinity;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Index hk = corners[i];
    const Hex& hex = mesh_.hexes[hk / 8];
    const int k = static_cast<int>(hk % 8);
    int at = 0;
    while (hex[at] != v) ++at;
    const Frame f = frame(mesh_.points, hex, k);
    const double scale = f.product > 0 ? f.product : l * l * l;
    const Point_3d g = jacobian_gradient(f, k, at);
    for (int j = 0; j < 3; ++j) rows[i][j] = j < d ? dot(g, b[j]) * radius / scale : 0.0;
    rhs[i] = -f.jacobian / scale;
    linear_min = std::min(linear_min, f.jacobian / scale);
    old_min = std::min(old_min, sj_[hk]);
  }
  std::array<double, 3> u{};
  double t = 0;
  ++r.vertices_visited;
  {
    // No move can gain: the LP's optimum is provably at most the current
    // linear minimum + min_improvement (with a margin well above GLPK's
    // feasibility tolerance of 1e-7), so its answer would be refused below.
    thread_local std::vector<double> lin;
    lin.resize(rhs.size());
    for (std::size_t i = 0; i < rhs.size(); ++i) lin[i] = -rhs[i];
    if (max_min_upper_bound(d, rows, lin) < linear_min + min_improvement - 1e-6) {
      ++r.lps_skipped;
      return false;
    }
  }
  if (!Max_min_lp::for_this_thread().solve(d, rows, rhs, u, t)) {
    ++r.lp_failures;
    return false;
  }
  ++r.lps_solved;
  if (!(t > linear_min + min_improvement)) return false;  // already optimal within its box
  Point_3d dx{{0, 0, 0}};
  for (int j = 0; j < d; ++j) dx += (radius * u[j]) * b[j];
  auto accept = [&](const Point_3d& p) {
    Star_state after;
    return evaluate_at(v, p, 0.0, after, old_min + min_improvement, true) && after.min > old_min + min_improvement;
  };
  return halving_move(v, mesh_.points[v], dx, 1.0, halvings, accept, nullptr, r, false);
}

void Hex_optimizer::lp_sweeps(double threshold, double trust_region, int max_sweeps, int halvings,
                              double min_improvement, Optimization_report& r) {
  const std::size_t n = mesh_.points.size();
  std::vector<char> mark(n);
  // Persistent over the calls of one stage: the LP does not depend on the
  // threshold (only the deficit fallback does), so a vertex stuck at one
  // threshold of the threshold pass is not retried at the next unless a
  // neighbour moved.
  std::vector<char>& stuck = lp_stuck_;
  stuck.resize(n, 0);
  std::vector<std::pair<double, Index>> order;
  // A vertex whose LP and deficit moves both failed is stuck until a vertex of
  // one of its hexes moves (its star, box and basis depend on nothing else):
  // keep() releases them.
  constexpr int stall_limit = 3;
  std::size_t best_bad = std::numeric_limits<std::size_t>::max();
  double best_min = -infinity;
  int stalled = 0;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    std::fill(mark.begin(), mark.end(), 0);
    bool any = false;
    for (std::size_t hk = 0; hk < sj_.size(); ++hk) {
      if (!(sj_[hk] < threshold)) continue;
      const Hex& hex = mesh_.hexes[hk / 8];
      const int k = static_cast<int>(hk % 8);
      mark[hex[k]] = 1;
      for (int j = 0; j < 3; ++j) mark[hex[corner_neighbors[k][j]]] = 1;
      any = true;
    }
    if (!any) break;
    // worst neighbourhoods first (ties in index order)
    order.clear();
    for (std::size_t v = 0; v < n; ++v)
      if (mark[v] && !stuck[v] && mobility_[v] != immobile)
        order.emplace_back(star_min(static_cast<Index>(v)), static_cast<Index>(v));
    if (order.empty()) break;
    std::sort(order.begin(), order.end());
    std::size_t accepted = 0;
    for (const auto& entry : order) {
      const Index v = entry.second;
      if (stuck[v] || !(star_min(v) < threshold)) continue;
      if (lp_move(v, trust_region, halvings, min_improvement, r) ||
          deficit_move(v, threshold, trust_region, halvings, min_improvement, r)) {
        ++accepted;
      } else {
        stuck[v] = 1;
      }
    }
    ++r.sweeps;
    if (accepted == 0) break;
    // Progress: fewer corners below the threshold, or a higher worst corner.
    // Sweeps that only creep (many tiny gains, none of either) stop after
    // `stall_limit` of them in a row.
    std::size_t bad = 0;
    double mn = infinity;
    for (double x : sj_) {
      bad += x < threshold;
      mn = std::min(mn, x);
    }
    if (sweep == 0 || bad < best_bad || mn > best_min + min_improvement) {
      best_bad = std::min(bad, best_bad);
      best_min = std::max(mn, best_min);
      stalled = 0;
    } else if (++stalled >= stall_limit) {
      break;
    }
  }
}

template <class Accept>
bool Hex_optimizer::halving_move(Index v, Point_3d x0, const Point_3d& dir, double s, int halvings,
                                 Accept accept, std::size_t Optimization_report::*kind, Optimization_report& r,
                                 bool visit) {
  if (visit) ++r.vertices_visited;
  bool volume_refused = false;
  for (int i = 0; i <= halvings; ++i, s *= 0.5) {
    int foot = -1;
    const Point_3d p = constrain(v, x0 + s * dir, foot);
    if (!finite(p) || !accept(p)) continue;
    if (!volume_allows(v, p, scratch_delta_)) {
      volume_refused = true;
      continue;
    }
    keep(v, p, foot);
    ++r.moves_accepted;
    if (kind) ++(r.*kind);
    if (i > 0) ++r.moves_shortened;
    if (mobility_[v] != free_3d) ++r.boundary_moves;
    if (mobility_[v] == at_junction) ++r.junction_moves;
    if (mobility_[v] == off_curve) ++r.kink_moves;
    if (mobility_[v] == off_surface) ++r.release_moves;
    return true;
  }
  if (volume_refused) ++r.moves_refused_volume;
  else ++r.moves_refused;
  return false;
}

bool Hex_optimizer::deficit_move(Index v, double tau, double step, int halvings, double min_improvement,
                                 Optimization_report& r) {
  std::array<Point_3d, 3> b;
  const int d = basis(v, b);
  if (d == 0) return false;
  thread_local std::vector<Index> corners;
  star(v, corners);
  Point_3d g{{0, 0, 0}};
  double old_min = infinity, old_deficit = 0;
  for (Index hk : corners) {
    old_min = std::min(old_min, sj_[hk]);
    if (!(sj_[hk] < tau)) continue;
    old_deficit += tau - sj_[hk];
    const Hex& hex = mesh_.hexes[hk / 8];
    const int k = static_cast<int>(hk % 8);
    int at = 0;
    while (hex[at] != v) ++at;
    g += scaled_jacobian_gradient(frame(mesh_.points, hex, k), k, at);
  }
  Point_3d gt{{0, 0, 0}};
  for (int j = 0; j < d; ++j) gt += dot(g, b[j]) * b[j];
  const Point_3d dir = normalized(gt);
  const double l = local_edge_length(v);
  if (norm(dir) == 0 || !finite(dir) || !(l > 0)) return false;
  auto accept = [&](const Point_3d& p) {
    Star_state after;
    return evaluate_at(v, p, tau, after, old_min) && after.deficit < old_deficit - min_improvement &&
           after.min >= old_min;
  };
  return halving_move(v, mesh_.points[v], dir, step * l, halvings, accept, &Optimization_report::gradient_moves, r);
}

std::vector<char> Hex_optimizer::vertices_within(std::vector<char>& in_hex, int rings) const {
  std::vector<char> in_vertex(mesh_.points.size(), 0);
  for (int ring = 0; ring <= rings; ++ring) {
    for (std::size_t h = 0; h < in_hex.size(); ++h)
      if (in_hex[h])
        for (Index v : mesh_.hexes[h]) in_vertex[static_cast<std::size_t>(v)] = 1;
    if (ring == rings) break;
    for (std::size_t v = 0; v < in_vertex.size(); ++v)
      if (in_vertex[v])
        for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) in_hex[vh_[i] / 8] = 1;
  }
  return in_vertex;
}

bool Hex_optimizer::laplacian_presmoothing(int passes, int rings, Optimization_report& r) {
  const std::size_t n = mesh_.points.size(), nh = mesh_.hexes.size();
  auto score = [&](std::size_t& bad, double& mn) {
    bad = 0;
    mn = infinity;
    for (double sj : sj_) {
      bad += !(sj > 0);
      mn = std::min(mn, sj);
    }
  };
  std::size_t bad0;
  double min0;
  score(bad0, min0);
  if (bad0 == 0 || passes <= 0) return false;
  // the region: hexes with a bad corner, grown by `rings` rings through shared vertices
  std::vector<char> in_hex(nh, 0);
  for (std::size_t h = 0; h < nh; ++h)
    for (int k = 0; k < 8; ++k)
      if (!(sj_[8 * h + k] > 0)) in_hex[h] = 1;
  const std::vector<char> in_vertex = vertices_within(in_hex, rings);  // in_hex grown too
  std::vector<Index> moving;
  for (std::size_t v = 0; v < n; ++v)
    if (in_vertex[v] && mobility_[v] == free_3d) moving.push_back(static_cast<Index>(v));
  if (moving.empty()) return false;
  std::vector<Point_3d> saved(moving.size()), next(moving.size());
  for (std::size_t i = 0; i < moving.size(); ++i) saved[i] = mesh_.points[moving[i]];
  quad_cache_vertex_ = volume_cache_vertex_ = star_cache_vertex_ = -1;
  std::vector<Index> nb;
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t i = 0; i < moving.size(); ++i) {
      const Index v = moving[i];
      nb.clear();
      for (std::size_t j = vh_offset_[v]; j < vh_offset_[v + 1]; ++j) {
        const Hex& hex = mesh_.hexes[vh_[j] / 8];
        for (int e = 0; e < 3; ++e) nb.push_back(hex[corner_neighbors[vh_[j] % 8][e]]);
      }
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      Point_3d c{{0, 0, 0}};
      for (Index w : nb) c += mesh_.points[w];
      next[i] = (1.0 / static_cast<double>(nb.size())) * c;
    }
    for (std::size_t i = 0; i < moving.size(); ++i) mesh_.points[moving[i]] = next[i];
  }
  std::vector<double> saved_sj;
  std::vector<Index> touched;
  for (std::size_t h = 0; h < nh; ++h)
    if (in_hex[h]) touched.push_back(static_cast<Index>(h));
  for (Index h : touched)
    for (int k = 0; k < 8; ++k) {
      saved_sj.push_back(sj_[8 * h + k]);
      sj_[8 * h + k] = corner_sj(mesh_.points, mesh_.hexes[h], k);
    }
  std::size_t bad1;
  double min1;
  score(bad1, min1);
  ++r.sweeps;
  if (bad1 < bad0 || (bad1 == bad0 && min1 > min0)) {
    r.moves_accepted += moving.size();
    return true;
  }
  for (std::size_t i = 0; i < moving.size(); ++i) mesh_.points[moving[i]] = saved[i];
  std::size_t j = 0;
  for (Index h : touched)
    for (int k = 0; k < 8; ++k) sj_[8 * h + k] = saved_sj[j++];
  r.moves_refused += moving.size();
  return false;
}

// ---------------------------------------------------------------------------
// Global optimisation, Eq. (20)-(22)

double Hex_optimizer::material_h(Index v) const {
  const std::size_t i = vh_offset_[v];
  return h_[material_index_[vh_[i] / 8]];
}

void Hex_optimizer::build_neighbourhoods() const {
  if (!nb_offset_.empty()) return;
  // Per free vertex: its distinct edge neighbours and distinct face-diagonal
  // neighbours (each sorted by index) and its hex diagonals (one per incident
  // corner, in incidence order), as one list; the connectivity never changes,
  // so the sorting is done once instead of at every gradient.
  const std::size_t n = mesh_.points.size();
  const Slot_table& t = tables();
  nb_offset_.assign(n + 1, 0);
  nb_edge_end_.assign(n, 0);
  nb_face_end_.assign(n, 0);
  std::vector<Index> edge, face;
  for (std::size_t v = 0; v < n; ++v) {
    nb_offset_[v + 1] = nb_offset_[v];
    if (mobility_[v] != free_3d) continue;
    edge.clear();
    face.clear();
    for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
      const Index hc = vh_[i];
      const Hex& hex = mesh_.hexes[hc / 8];
      const int c = static_cast<int>(hc % 8);
      for (int j = 0; j < 3; ++j) {
        edge.push_back(hex[corner_neighbors[c][j]]);
        face.push_back(hex[t.face_diagonal[c][j]]);
      }
    }
    std::sort(edge.begin(), edge.end());
    edge.erase(std::unique(edge.begin(), edge.end()), edge.end());
    std::sort(face.begin(), face.end());
    face.erase(std::unique(face.begin(), face.end()), face.end());
    for (Index w : edge) nb_.push_back(static_cast<std::int32_t>(w));
    nb_edge_end_[v] = static_cast<std::uint32_t>(edge.size());
    for (Index w : face) nb_.push_back(static_cast<std::int32_t>(w));
    nb_face_end_[v] = static_cast<std::uint32_t>(edge.size() + face.size());
    for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i)
      nb_.push_back(static_cast<std::int32_t>(mesh_.hexes[vh_[i] / 8][opposite_corner[vh_[i] % 8]]));
    nb_offset_[v + 1] = nb_.size();
  }
}

Point_3d Hex_optimizer::energy_gradient(Index v, double lambda0, double& weight, double& energy) const {
  thread_local std::vector<double> jac;
  thread_local std::vector<Point_3d> sums;
  jac.clear();
  sums.clear();
  weight = 0;
  energy = 0;
  const double h = material_h(v);
  const double lambda = h > 0 ? lambda0 / (h * h * h * h) : 0;
  const Point_3d& x = mesh_.points[v];
  double jmean = 0;
  for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i) {
    const Index hc = vh_[i];
    const Hex& hex = mesh_.hexes[hc / 8];
    const int c = static_cast<int>(hc % 8);
    const Frame f = frame(mesh_.points, hex, c);
    jac.push_back(f.jacobian);
    sums.push_back(cross(f.e[1], f.e[2]) + cross(f.e[2], f.e[0]) + cross(f.e[0], f.e[1]));
    jmean += f.jacobian;
  }
  if (jac.empty()) return {{0, 0, 0}};
  jmean /= static_cast<double>(jac.size());
  const std::int32_t* list = nb_.data() + nb_offset_[v];
  const std::size_t n_edge = nb_edge_end_[v], n_face_end = nb_face_end_[v], n_all = nb_offset_[v + 1] - nb_offset_[v];
  Point_3d g{{0, 0, 0}};
  double e1 = 0;
  auto spring = [&](std::size_t from, std::size_t to, double rest) {
    for (std::size_t k = from; k < to; ++k) {
      const Point_3d d = x - mesh_.points[static_cast<std::size_t>(list[k])];
      const double len = norm(d);
      e1 += (len - rest) * (len - rest);
      if (len > 0) g += ((len - rest) / len) * d;
    }
  };
  spring(0, n_edge, h);
  spring(n_edge, n_face_end, std::sqrt(2.0) * h);
  spring(n_face_end, n_all, std::sqrt(3.0) * h);
  weight = static_cast<double>(n_all);
  double e2 = 0;
  for (std::size_t i = 0; i < jac.size(); ++i) {
    const double dj = jac[i] - jmean;
    e2 += dj * dj;
    g += (-lambda * dj) * sums[i];
    weight += lambda * dot(sums[i], sums[i]);
  }
  energy = 0.5 * e1 + lambda * e2;
  return g;
}

double Hex_optimizer::energy(double lambda0) const {
  build_neighbourhoods();
  const std::size_t n = mesh_.points.size();
  std::vector<double> ev(n, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      if (mobility_[v] == free_3d) {
        double w;
        energy_gradient(static_cast<Index>(v), lambda0, w, ev[v]);
      }
  });
  double e = 0;  // summed in vertex order, whatever the threads did
  for (std::size_t v = 0; v < n; ++v)
    if (mobility_[v] == free_3d) e += ev[v];
  return e;
}

// One global-flow move of interior vertex v: x_v + s step, s = 1, 1/2, ...
// (`halvings` times), kept at the first trial that evaluate_at() would pass
// with the floor min(p.floor, the star's minimum) and whose minimum reaches
// it; the same arithmetic as evaluate_at() and keep() for an interior
// vertex, with the scratch of the calling thread. Returns 1 (kept at s = 1),
// 2 (kept after halving) or 3 (refused).
unsigned char Hex_optimizer::flow_move(std::size_t v, const Point_3d& dx, const Global_optimization_parameters& p,
                                       Flow_scratch& f) {
  const Index vi = static_cast<Index>(v);
  const double old_min = star_min(vi);
  const double floor = std::min(p.floor, old_min);
  const Point_3d x0 = mesh_.points[v];
  star(vi, f.corners);
  const double shortest = motion_.min_edge_fraction * edge_lengths(vi, f.length);
  f.sj.resize(f.corners.size());
  double s = 1;
  for (int t = 0; t <= p.halvings; ++t, s *= 0.5) {
    const Point_3d x = x0 + s * dx;
    if (!finite(x) || !edges_allow(vi, x, f.length, shortest)) continue;
    bool ok = true;
    mesh_.points[v] = x;
    double after_min = infinity;
    for (std::size_t i = 0; ok && i < f.corners.size(); ++i) {
      const Index hk = f.corners[i];
      const double sj = corner_sj(mesh_.points, mesh_.hexes[hk / 8], static_cast<int>(hk % 8));
      f.sj[i] = sj;
      if ((sj_[hk] > 0 && !(sj > 0)) || sj < floor) ok = false;
      else after_min = std::min(after_min, sj);
    }
    if (!ok || !(after_min >= floor)) {
      mesh_.points[v] = x0;
      continue;
    }
    for (std::size_t i = 0; i < f.corners.size(); ++i) sj_[f.corners[i]] = f.sj[i];
    return t == 0 ? 1 : 2;
  }
  return 3;
}

void Hex_optimizer::global_flow(const Global_optimization_parameters& p, Optimization_report& r) {
  const std::size_t n = mesh_.points.size();
  std::vector<Point_3d> step(n, Point_3d{{0, 0, 0}});
  double previous = infinity;
  build_neighbourhoods();
  std::vector<double> ev(n, 0.0);
  // The moving vertices: every interior one, or those within
  // p.active_rings rings of a hex with a corner below p.active_below.
  std::vector<char> active(n, 0);
  if (p.active_rings < 0) {
    for (std::size_t v = 0; v < n; ++v) active[v] = mobility_[v] == free_3d;
  } else {
    std::vector<char> low(mesh_.hexes.size(), 0);
    for (std::size_t h = 0; h < low.size(); ++h)
      for (int k = 0; k < 8; ++k)
        if (sj_[8 * h + static_cast<std::size_t>(k)] < p.active_below) low[h] = 1;
    const std::vector<char> near = vertices_within(low, p.active_rings);
    for (std::size_t v = 0; v < n; ++v) active[v] = near[v] && mobility_[v] == free_3d;
  }
  // The levels of the interior vertices (see the moves below): 1 + the
  // highest level of a lower-numbered interior vertex sharing a hex.
  std::vector<std::uint32_t> level(n, 0);
  std::uint32_t levels = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (!active[v]) continue;
    std::uint32_t l = 0;
    for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i)
      for (Index u : mesh_.hexes[vh_[i] / 8])
        if (static_cast<std::size_t>(u) < v && active[static_cast<std::size_t>(u)]) l = std::max(l, level[u]);
    level[v] = l + 1;
    levels = std::max(levels, l + 1);
  }
  std::vector<std::size_t> level_start(levels + 1, 0), by_level;
  for (std::size_t v = 0; v < n; ++v)
    if (level[v] > 0) ++level_start[level[v]];
  for (std::uint32_t l = 1; l <= levels; ++l) level_start[l] += level_start[l - 1];
  by_level.resize(level_start[levels]);
  {
    std::vector<std::size_t> at(level_start.begin(), level_start.end() - 1);
    for (std::size_t v = 0; v < n; ++v)
      if (level[v] > 0) by_level[at[level[v] - 1]++] = v;
  }
  std::vector<unsigned char> outcome(n, 0);
  tbb::enumerable_thread_specific<Flow_scratch> scratch;
  for (int it = 0; it < p.iterations; ++it) {
    // Explicit Euler: every gradient at the same positions, so they are
    // formed in parallel; the energy is summed in vertex order afterwards
    // (the same result for any number of threads).
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        if (!active[v]) continue;
        double w = 0;
        const Point_3d g = energy_gradient(static_cast<Index>(v), p.lambda, w, ev[v]);
        step[v] = w > 0 ? (-p.time_step / w) * g : Point_3d{{0, 0, 0}};
      }
    });
    double e = 0;  // the energy at this iterate
    for (std::size_t v = 0; v < n; ++v)
      if (active[v]) e += ev[v];
    if (it == 0) r.energy_before = p.active_rings < 0 ? e : energy(p.lambda);  // of every interior vertex
    if (it > 0 && !(previous - e > p.relative_tolerance * previous)) break;  // converged
    previous = e;
    // The moves, in vertex order (Gauss-Seidel), by levels: the vertices of
    // one level share no hex, and each comes after every lower-numbered
    // vertex it shares a hex with, so a level runs in parallel with exactly
    // the results of the sequential order.
    for (std::size_t l = 0; l + 1 < level_start.size(); ++l) {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(level_start[l], level_start[l + 1], 64),
          [&](const tbb::blocked_range<std::size_t>& range) {
            Flow_scratch& f = scratch.local();
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
              const std::size_t v = by_level[i];
              outcome[v] = step[v][0] == 0 && step[v][1] == 0 && step[v][2] == 0 ? 0 : flow_move(v, step[v], p, f);
            }
          });
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (outcome[v] == 0) continue;
      ++r.vertices_visited;
      if (outcome[v] == 3) ++r.moves_refused;
      else {
        ++r.moves_accepted;
        if (outcome[v] == 2) ++r.moves_shortened;
        if (!lp_stuck_.empty())  // as keep(): every star that depends on v may have changed
          for (std::size_t i = vh_offset_[v]; i < vh_offset_[v + 1]; ++i)
            for (Index u : mesh_.hexes[vh_[i] / 8]) lp_stuck_[u] = 0;
      }
    }
    ++r.sweeps;
  }
  quad_cache_vertex_ = volume_cache_vertex_ = star_cache_vertex_ = -1;
  r.energy_after = energy(p.lambda);
  if (p.iterations == 0) r.energy_before = r.energy_after;
}

// ---------------------------------------------------------------------------
// Further improvement, Sec. 4.6.3

bool Hex_optimizer::gradient_move(Index m, Index hk, double tau, double step, int halvings, double min_improvement,
                                  Optimization_report& r) {
  const Hex& hex = mesh_.hexes[hk / 8];
  const int k = static_cast<int>(hk % 8);
  int at = 0;
  while (hex[at] != m) ++at;
  const Frame f = frame(mesh_.points, hex, k);
  const Point_3d g = scaled_jacobian_gradient(f, k, at);
  std::array<Point_3d, 3> b;
  const int d = basis(m, b);
  Point_3d gt{{0, 0, 0}};
  for (int j = 0; j < d; ++j) gt += dot(g, b[j]) * b[j];
  const Point_3d dir = normalized(gt);
  if (norm(dir) == 0 || !finite(dir)) return false;
  const double l = local_edge_length(m);
  if (!(l > 0)) return false;

  thread_local std::vector<Index> corners;
  star(m, corners);
  double old_min = infinity, old_deficit = 0;
  for (Index c : corners) {
    old_min = std::min(old_min, sj_[c]);
    if (sj_[c] < tau) old_deficit += tau - sj_[c];
  }
  auto accept = [&](const Point_3d& p) {
    Star_state after;
    return evaluate_at(m, p, tau, after, old_min) && after.deficit < old_deficit - min_improvement &&
           after.min >= old_min;
  };
  return halving_move(m, mesh_.points[m], dir, step * l, halvings, accept, &Optimization_report::gradient_moves, r);
}

bool Hex_optimizer::quad_move(Index v, int q, int j, double hex_floor, double step, int halvings,
                              double min_improvement, Optimization_report& r) {
  std::array<Point_3d, 3> b;
  const int d = basis(v, b);
  const double l = local_edge_length(v);
  if (d == 0 || !(l > 0)) return false;
  // The corner's gradient at x_v, by central differences along the basis
  // (the normal at the corner depends on every quad of the patch there).
  const Point_3d x0 = mesh_.points[v];
  const double before = projector_->quad_corner(q, j, mesh_.points);
  const Point_3d g = central_gradient(mesh_.points, v, b, d, 1e-6 * l,
                                      [&]() { return projector_->quad_corner(q, j, mesh_.points); });
  const Point_3d dir = normalized(g);
  if (norm(dir) == 0 || !finite(dir)) return false;
  const double star_floor = std::min(star_min(v), hex_floor);
  auto accept = [&](const Point_3d& p) {
    mesh_.points[v] = p;
    const double after = projector_->quad_corner(q, j, mesh_.points);
    mesh_.points[v] = x0;
    if (!(after > before + min_improvement)) return false;
    // Hex corners may give way down to the quad corner's new value: every
    // corner is one of the paper's, hex or quad, and the smallest of the
    // star's hex corners and this one does not fall. A valid corner never
    // turns non-positive (evaluate_at), nor does a dependent quad corner
    // fall below min(their minimum, min_quad_scaled_jacobian).
    Star_state st;
    return evaluate_at(v, p, 0.0, st, std::min(star_floor, after));
  };
  return halving_move(v, x0, dir, step * l, halvings, accept, &Optimization_report::quad_moves, r);
}

void Hex_optimizer::quad_sweeps(double threshold, double hex_floor, int sweeps, double step, int halvings,
                                double min_improvement, Optimization_report& r) {
  const std::size_t nq = boundary_.quads.size();
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    std::size_t moved = 0;
    bool any = false;
    for (std::size_t q = 0; q < nq; ++q) {
      const auto& verts = boundary_.quads[q].vertices;
      for (int j = 0; j < 4; ++j) {
        if (!(projector_->quad_corner(static_cast<int>(q), j, mesh_.points) < threshold)) continue;
        any = true;
        // the corner's own vertex, its two edge neighbours, the opposite one
        const int order[4] = {j, (j + 1) % 4, (j + 3) % 4, (j + 2) % 4};
        for (int o : order) {
          const Index m = verts[o];
          if (!boundary_mobile(m)) continue;
          if (!(projector_->quad_corner(static_cast<int>(q), j, mesh_.points) < threshold)) break;
          if (quad_move(m, static_cast<int>(q), j, hex_floor, step, halvings, min_improvement, r)) ++moved;
        }
      }
    }
    ++r.sweeps;
    if (!any || moved == 0) break;
  }
}

void Hex_optimizer::threshold_pass(const Threshold_parameters& p, Optimization_report& r) {
  std::vector<double> levels;
  if (p.levels <= 1) levels.push_back(p.target);
  else
    for (int i = 0; i < p.levels; ++i) levels.push_back(p.start + (p.target - p.start) * i / (p.levels - 1));
  // A corner none of whose vertices could raise it is stuck until a vertex
  // of its hex moves (a heuristic: the moved vertices' stars reach one ring
  // further, but retrying those too costs more than it gains).
  std::vector<char> stuck(sj_.size(), 0);
  auto release = [&](Index w) {
    for (std::size_t i = vh_offset_[w]; i < vh_offset_[w + 1]; ++i) {
      const std::size_t h8 = static_cast<std::size_t>(vh_[i] - vh_[i] % 8);
      std::fill(stuck.begin() + static_cast<std::ptrdiff_t>(h8), stuck.begin() + static_cast<std::ptrdiff_t>(h8 + 8), 0);
    }
  };
  // The boundary quads first: their corners are the paper's metric too, and
  // the hex moves below never lower a quad corner at a sliding vertex under
  // min(its value, min_quad_scaled_jacobian).
  if (p.quad_sweeps > 0) quad_sweeps(p.quad_threshold, p.target, p.quad_sweeps, p.step, p.halvings, p.min_improvement, r);
  for (double tau : levels) {
    r.thresholds.push_back(tau);
    std::fill(stuck.begin(), stuck.end(), 0);
    for (int sweep = 0; sweep < p.gradient_sweeps; ++sweep) {
      std::size_t moved = 0;
      bool any = false;
      for (std::size_t hk = 0; hk < sj_.size(); ++hk) {
        if (!(sj_[hk] < tau) || stuck[hk]) continue;
        any = true;
        const Hex& hex = mesh_.hexes[hk / 8];
        const int k = static_cast<int>(hk % 8);
        const Index verts[4] = {hex[k], hex[corner_neighbors[k][0]], hex[corner_neighbors[k][1]],
                                hex[corner_neighbors[k][2]]};
        bool raised = false;
        for (Index m : verts) {
          if (!(sj_[hk] < tau)) break;
          if (mobility_[m] == immobile) continue;
          if (gradient_move(m, static_cast<Index>(hk), tau, p.step, p.halvings, p.min_improvement, r)) {
            ++moved;
            raised = true;
            release(m);
          }
        }
        if (!raised) stuck[hk] = 1;
      }
      ++r.sweeps;
      if (!any || moved == 0) break;
    }
    // The LP raises the worst corner of a star and may lower the others to
    // it: run against every corner below tau, it pushes healthy corners below
    // the target (on the demo's optimised mesh, 9,743 -> 11,581 corners below
    // 0.2). Only the corners below `lp_threshold` are its business.
    if (p.lp_sweeps > 0)
      lp_sweeps(std::min(tau, p.lp_threshold), p.trust_region, p.lp_sweeps, p.halvings, p.min_improvement, r);
  }
  cluster_pass(p, r);
  condition_pass(p, r);
}

// ---------------------------------------------------------------------------
// Block moves: Eq. (19) for several interior vertices at once

bool Hex_optimizer::cluster_move(const std::vector<Index>& cluster, const std::vector<Index>& corners, double tau,
                                 double trust_region, int halvings, double min_improvement, Optimization_report& r) {
  const std::size_t nv = cluster.size();
  if (nv == 0 || corners.empty()) return false;
  std::vector<int>& col = cluster_column_;
  col.resize(mesh_.points.size(), -1);
  std::vector<double> length(nv), radius(nv);  // l_v and the box of v
  // The LP's columns of vertex i: first[i] .. first[i] + dims[i], its move
  // radius[i] * sum_j u_j b_j in its basis (3 axes inside; the tangent
  // plane, the curve's tangent or the free axes of a sliding vertex).
  std::vector<std::array<Point_3d, 3>> axes(nv);
  std::vector<int> first(nv + 1, 0);
  bool usable = true;
  for (std::size_t i = 0; i < nv; ++i) {
    col[cluster[i]] = static_cast<int>(i);
    length[i] = local_edge_length(cluster[i]);
    radius[i] = trust_region * length[i];
    if (!(radius[i] > 0) || !std::isfinite(radius[i])) usable = false;
    const int d = basis(cluster[i], axes[i]);
    if (d <= 0) usable = false;
    first[i + 1] = first[i] + std::max(d, 0);
  }
  // The realised moves of a sliding vertex per unit of its columns, each
  // direction on its own: x0 + h b_j projected back onto the interface, for
  // a step h of 1e-3 of its box. On a kinked (faceted) interface the two
  // directions of an axis differ, and both from b_j: the LP takes the
  // positive and the negative part of a column with their own coefficients.
  std::vector<Point_3d> ahead, back;
  bool slides = false;
  for (std::size_t i = 0; usable && i < nv; ++i) slides = slides || mobility_[cluster[i]] != free_3d;
  if (slides) {
    ahead.resize(static_cast<std::size_t>(first[nv]));
    back.resize(static_cast<std::size_t>(first[nv]));
    for (std::size_t i = 0; i < nv; ++i)
      for (int j = 0; j < first[i + 1] - first[i]; ++j) {
        const std::size_t c = static_cast<std::size_t>(first[i] + j);
        const Point_3d& b = axes[i][static_cast<std::size_t>(j)];
        if (mobility_[cluster[i]] == free_3d) {
          ahead[c] = b;
          back[c] = -1.0 * b;
          continue;
        }
        const double h = 1e-3;
        const Point_3d& x = mesh_.points[cluster[i]];
        int foot = -1;
        ahead[c] = (1.0 / (h * radius[i])) * (constrain(cluster[i], x + (h * radius[i]) * b, foot) - x);
        back[c] = (1.0 / (h * radius[i])) * (constrain(cluster[i], x - (h * radius[i]) * b, foot) - x);
        if (!finite(ahead[c]) || !finite(back[c])) usable = false;
      }
  }
  std::vector<double> value_back;  // with `slides`: the coefficients of the columns' negative parts
  auto forget = [&]() {
    for (Index v : cluster) col[v] = -1;
  };
  // One row per dependent corner: its scaled Jacobian, linearised in the
  // moves of the cluster's vertices of that corner. The corners below tau
  // make the minimum t that is raised; the others must stay at tau or above.
  std::vector<int> start(1, 0), column;
  std::vector<double> value, rhs;
  std::vector<char> with_t;
  double old_min = infinity;
  for (std::size_t i = 0; usable && i < corners.size(); ++i) {
    const Index hk = corners[i];
    const Hex& hex = mesh_.hexes[hk / 8];
    const int k = static_cast<int>(hk % 8);
    const Frame f = frame(mesh_.points, hex, k);
    if (!(f.product > 0)) {
      usable = false;
      break;
    }
    const int at[4] = {k, corner_neighbors[k][0], corner_neighbors[k][1], corner_neighbors[k][2]};
    for (int a : at) {
      const int c = col[hex[a]];
      if (c < 0) continue;
      const Point_3d g = scaled_jacobian_gradient(f, k, a);
      const std::size_t ci = static_cast<std::size_t>(c);
      for (int j = 0; j < first[ci + 1] - first[ci]; ++j) {
        column.push_back(first[ci] + j);
        if (!slides) {
          value.push_back(dot(g, axes[ci][static_cast<std::size_t>(j)]) * radius[ci]);
          continue;
        }
        const std::size_t cc = static_cast<std::size_t>(first[ci] + j);
        value.push_back(dot(g, ahead[cc]) * radius[ci]);
        value_back.push_back(dot(g, back[cc]) * radius[ci]);
      }
    }
    start.push_back(static_cast<int>(column.size()));
    const bool low = sj_[hk] < tau;
    with_t.push_back(low);
    rhs.push_back(low ? -sj_[hk] : tau - sj_[hk]);
    if (low) old_min = std::min(old_min, sj_[hk]);
  }
  if (!(old_min < tau)) usable = false;  // nothing to raise
  // One row per edge at a cluster vertex v (each edge once from each of its
  // cluster ends): the move keeps it at min(its length, min_edge_fraction
  // l_v) or longer, the rule that refuses a move below. Linearised along the
  // edge, |d + delta| >= |d| + d.delta / |d| (Cauchy-Schwarz), so every point
  // of the LP's box that meets the row meets the rule, at any halving too.
  // Without these rows the LP shortened a short edge of a thin hex, and every
  // halving of its move was refused (tutorial 5).
  if (usable && motion_.min_edge_fraction > 0) {
    std::vector<Index> seen;
    for (std::size_t i = 0; i < nv; ++i) {
      const Index v = cluster[i];
      const double shortest = motion_.min_edge_fraction * length[i];
      seen.clear();
      for (std::size_t c = vh_offset_[v]; c < vh_offset_[v + 1]; ++c)
        for (int j = 0; j < 3; ++j) {
          const Index w = mesh_.hexes[vh_[c] / 8][corner_neighbors[vh_[c] % 8][j]];
          if (std::find(seen.begin(), seen.end(), w) != seen.end()) continue;
          seen.push_back(w);
          const Point_3d d = mesh_.points[v] - mesh_.points[w];
          const double len = norm(d);
          if (!(len > 0)) continue;
          const double floor = std::min(len, shortest);
          const int cw = col[w];
          // Only an edge that the box can shorten to its floor needs a row.
          const double reach = std::sqrt(3.0) * (radius[i] + (cw >= 0 ? radius[static_cast<std::size_t>(cw)] : 0.0));
          if (len - floor >= reach) continue;
          // In units of the trust region of v, with a margin of 1e-6 of it
          // against the simplex's feasibility tolerance (none where it would
          // refuse u = 0).
          for (int k = 0; k < 3; ++k) {
            if (k < first[i + 1] - first[i]) {
              column.push_back(first[i] + k);
              if (!slides) value.push_back(dot(d, axes[i][static_cast<std::size_t>(k)]) / len);
              else {
                const std::size_t cc = static_cast<std::size_t>(first[i] + k);
                value.push_back(dot(d, ahead[cc]) / len);
                value_back.push_back(dot(d, back[cc]) / len);
              }
            }
            const std::size_t wi = static_cast<std::size_t>(cw);
            if (cw >= 0 && k < first[wi + 1] - first[wi]) {
              column.push_back(first[wi] + k);
              if (!slides)
                value.push_back(-dot(d, axes[wi][static_cast<std::size_t>(k)]) / len * radius[wi] / radius[i]);
              else {
                const std::size_t cc = static_cast<std::size_t>(first[wi] + k);
                value.push_back(-dot(d, ahead[cc]) / len * radius[wi] / radius[i]);
                value_back.push_back(-dot(d, back[cc]) / len * radius[wi] / radius[i]);
              }
            }
          }
          start.push_back(static_cast<int>(column.size()));
          with_t.push_back(0);
          rhs.push_back(std::min(0.0, (floor - len) / radius[i] + 1e-6));
        }
    }
  }
  if (!usable) {
    forget();
    return false;
  }
  std::vector<double> u;
  double t = 0;
  ++r.vertices_visited;
  // t is capped a little above tau, and |u| costs a little: the shortest move
  // that reaches the target, not one with every coordinate at a corner of its
  // box, where the linearisation is far off (tutorial 5).
  constexpr double t_margin = 0.1, move_cost = 1e-3;
  if (!Max_min_lp::for_this_thread().solve_block(first[nv], start, column, value, rhs, with_t,
                                                 tau + t_margin, move_cost, u, t, slides ? &value_back : nullptr)) {
    ++r.lp_failures;
    forget();
    return false;
  }
  ++r.lps_solved;
  ++r.cluster_lps;
  forget();
  if (!(t > old_min + min_improvement)) return false;  // no gain within the box
  // The edges at the cluster's vertices before the move (the same rule as evaluate_at()).
  auto neighbour = [&](std::size_t c, int j) -> const Point_3d& {  // of the corner vh_[c], its j-th
    return mesh_.points[mesh_.hexes[vh_[c] / 8][corner_neighbors[vh_[c] % 8][j]]];
  };
  std::vector<Point_3d> x0(nv);
  std::vector<double> shortest(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    x0[i] = mesh_.points[cluster[i]];
    shortest[i] = motion_.min_edge_fraction * length[i];
  }
  std::vector<double> before_length;
  for (std::size_t i = 0; i < nv; ++i) {
    const Index v = cluster[i];
    for (std::size_t c = vh_offset_[v]; c < vh_offset_[v + 1]; ++c)
      for (int j = 0; j < 3; ++j)
        before_length.push_back(distance(x0[i], neighbour(c, j)));
  }
  // The sliding vertices: their quads' corners before the move (the rule of
  // evaluate_at()), and the hexes whose volumes they change (the volume
  // guard of volume_allows(), for the whole block).
  std::vector<std::size_t> sliding;
  std::vector<std::vector<double>> quads_before;
  std::vector<double> quad_floor;
  std::vector<Index> volume_hexes;
  std::vector<double> volume_before;
  for (std::size_t i = 0; i < nv; ++i) {
    const Index v = cluster[i];
    if (!boundary_mobile(v)) continue;
    sliding.push_back(i);
    quads_before.emplace_back();
    projector_->quad_values(v, mesh_.points, quads_before.back());
    double m = infinity;
    for (double a : quads_before.back()) m = std::min(m, a);
    quad_floor.push_back(std::min(m, motion_.min_quad_scaled_jacobian));
    for (std::size_t c = vh_offset_[v]; c < vh_offset_[v + 1]; ++c) volume_hexes.push_back(vh_[c] / 8);
  }
  std::sort(volume_hexes.begin(), volume_hexes.end());
  volume_hexes.erase(std::unique(volume_hexes.begin(), volume_hexes.end()), volume_hexes.end());
  for (Index h : volume_hexes) volume_before.push_back(hex_volume(hex_points(mesh_, h)));
  std::vector<int> foot(nv, -1);
  std::vector<double> delta(materials_.size(), 0.0), quads_after;
  bool volume_refused = false;
  std::vector<double> now(corners.size());
  double s = 1;
  for (int trial = 0; trial <= halvings; ++trial, s *= 0.5) {
    bool finite_move = true;
    for (std::size_t i = 0; i < nv; ++i) {
      Point_3d p = x0[i];
      if (mobility_[cluster[i]] == free_3d) {
        for (int j = 0; j < 3; ++j) p[j] += s * radius[i] * u[static_cast<std::size_t>(first[i] + j)];
      } else {
        for (int j = 0; j < first[i + 1] - first[i]; ++j) {
          const std::size_t cc = static_cast<std::size_t>(first[i] + j);
          const double uj = u[cc];
          p += (s * radius[i] * std::fabs(uj)) * (uj >= 0 ? ahead[cc] : back[cc]);
        }
        p = constrain(cluster[i], p, foot[i]);
      }
      if (!finite(p)) finite_move = false;
      mesh_.points[cluster[i]] = p;
    }
    bool ok = finite_move;
    std::size_t e = 0;
    for (std::size_t i = 0; ok && i < nv; ++i) {
      const Index v = cluster[i];
      for (std::size_t c = vh_offset_[v]; ok && c < vh_offset_[v + 1]; ++c)
        for (int j = 0; ok && j < 3; ++j, ++e) {
          if (distance(mesh_.points[v], neighbour(c, j)) < std::min(before_length[e], shortest[i])) ok = false;
        }
    }
    double new_min = infinity;
    for (std::size_t i = 0; ok && i < corners.size(); ++i) {
      const Index hk = corners[i];
      now[i] = corner_sj(mesh_.points, mesh_.hexes[hk / 8], static_cast<int>(hk % 8));
      if (sj_[hk] > 0 && !(now[i] > 0)) ok = false;  // a valid corner never turns invalid
      if (sj_[hk] >= tau && !(now[i] >= tau)) ok = false;  // nor one at the target below it
      new_min = std::min(new_min, now[i]);
    }
    ok = ok && new_min > old_min + min_improvement;
    for (std::size_t n = 0; ok && n < sliding.size(); ++n) {
      const Index v = cluster[sliding[n]];
      projector_->quad_values(v, mesh_.points, quads_after);
      ok = quads_allow(v, quads_before[n], quad_floor[n], quads_after);
    }
    if (ok && !volume_hexes.empty()) {
      std::fill(delta.begin(), delta.end(), 0.0);
      for (std::size_t n = 0; n < volume_hexes.size(); ++n) {
        const Index h = volume_hexes[n];
        delta[static_cast<std::size_t>(material_index_[h])] += hex_volume(hex_points(mesh_, h)) - volume_before[n];
      }
      if (!volume_change_allowed(delta)) {
        ok = false;
        volume_refused = true;
      }
    }
    if (ok) {
      for (std::size_t n : sliding) {
        const Index v = cluster[n];
        if (mobility_[v] != at_junction) projector_->commit(v, foot[n]);
        ++r.boundary_moves;
        ++r.cluster_slides;
        if (mobility_[v] == at_junction) ++r.junction_moves;
        if (mobility_[v] == off_curve) ++r.kink_moves;
        if (mobility_[v] == off_surface) ++r.release_moves;
      }
      if (!volume_hexes.empty())
        for (std::size_t m = 0; m < materials_.size(); ++m) volume_[m] += delta[m];
      for (std::size_t i = 0; i < corners.size(); ++i) sj_[corners[i]] = now[i];
      quad_cache_vertex_ = volume_cache_vertex_ = star_cache_vertex_ = -1;
      if (!lp_stuck_.empty())
        for (Index v : cluster)
          for (std::size_t c = vh_offset_[v]; c < vh_offset_[v + 1]; ++c)
            for (Index w : mesh_.hexes[vh_[c] / 8]) lp_stuck_[w] = 0;
      ++r.moves_accepted;
      ++r.cluster_moves;
      if (trial > 0) ++r.moves_shortened;
      return true;
    }
  }
  for (std::size_t i = 0; i < nv; ++i) mesh_.points[cluster[i]] = x0[i];
  if (volume_refused) ++r.moves_refused_volume;
  else ++r.moves_refused;
  return false;
}

void Hex_optimizer::cluster_pass(const Threshold_parameters& p, Optimization_report& r) {
  if (p.cluster_lps <= 0) return;
  const std::size_t nh = mesh_.hexes.size();
  auto hex_min = [&](std::size_t h) {
    double m = infinity;
    for (std::size_t k = 0; k < 8; ++k) m = std::min(m, sj_[8 * h + k]);
    return m;
  };
  // The hexes with a corner below the target, worst first (ties in index order).
  std::vector<std::pair<double, std::size_t>> seeds;
  // Hexes with an inverted or flat corner are left to the single-vertex
  // moves (tutorial 5: block moves round them cost the demo more negative
  // corners than they gained).
  for (std::size_t h = 0; h < nh; ++h) {
    const double m = hex_min(h);
    if (m > 0 && m < p.target) seeds.emplace_back(m, h);
  }
  std::sort(seeds.begin(), seeds.end());
  std::vector<std::size_t> hexes, next;
  std::vector<Index> cluster, corners, star_corners;
  std::vector<char> hex_mark(nh, 0);
  std::array<Point_3d, 3> axes;
  for (const auto& seed : seeds) {
    if (r.cluster_lps >= static_cast<std::size_t>(p.cluster_lps)) break;
    if (!(hex_min(seed.second) < p.target)) continue;  // raised by an earlier cluster
    // The hexes within `cluster_rings` vertex rings of the seed, and their interior vertices.
    hexes.assign(1, seed.second);
    hex_mark[seed.second] = 1;
    for (int ring = 0; ring < p.cluster_rings; ++ring) {
      next.clear();
      for (std::size_t g : hexes)
        for (Index v : mesh_.hexes[g])
          for (std::size_t c = vh_offset_[v]; c < vh_offset_[v + 1]; ++c) {
            const std::size_t h = static_cast<std::size_t>(vh_[c] / 8);
            if (!hex_mark[h]) {
              hex_mark[h] = 1;
              next.push_back(h);
            }
          }
      hexes.insert(hexes.end(), next.begin(), next.end());
    }
    for (std::size_t g : hexes) hex_mark[g] = 0;
    // The interior vertices first; then, where the hex is still below the
    // target, those with its sliding boundary vertices too.
    bool counted = false;
    for (int pass = 0; pass < (p.cluster_sliding ? 2 : 1); ++pass) {
      if (pass == 1 && !(hex_min(seed.second) < p.target)) break;
      cluster.clear();
      bool slides = false;
      for (std::size_t g : hexes)
        for (Index v : mesh_.hexes[g])
          if (mobility_[v] == free_3d) cluster.push_back(v);
          else if (pass == 1 && boundary_mobile(v) && basis(v, axes) > 0) {
            cluster.push_back(v);
            slides = true;
          }
      if (pass == 1 && !slides) break;
      std::sort(cluster.begin(), cluster.end());
      cluster.erase(std::unique(cluster.begin(), cluster.end()), cluster.end());
      if (cluster.empty()) continue;
      corners.clear();
      for (Index v : cluster) {
        star(v, star_corners);
        corners.insert(corners.end(), star_corners.begin(), star_corners.end());
      }
      std::sort(corners.begin(), corners.end());
      corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
      if (!counted) ++r.clusters;
      counted = true;
      // A block with sliding vertices is further from linear (their
      // projections, the curved interface): where its move fails at every
      // halving, the LP is solved again in a box 4 and 16 times smaller.
      double box = p.trust_region;
      for (int it = 0; it < p.cluster_iterations && r.cluster_lps < static_cast<std::size_t>(p.cluster_lps); ++it) {
        if (cluster_move(cluster, corners, p.target, box, p.halvings, p.min_improvement, r)) continue;
        if (pass == 0 || !(box > p.trust_region / 32)) break;
        box *= 0.25;
      }
    }
  }
}

// ---------------------------------------------------------------------------

void Hex_optimizer::finish_report(Optimization_report& r) const {
  const auto now = material_volumes(mesh_, mesh_.points);
  r.volumes.clear();
  r.max_relative_volume_change = 0;
  for (std::size_t m = 0; m < materials_.size(); ++m) {
    Material_volume_change c;
    c.material = materials_[m];
    c.reference = reference_volume_[m];
    c.before = start_volume_[m];
    c.after = now[m].second;
    r.max_relative_volume_change = std::max(r.max_relative_volume_change, std::fabs(c.relative_change()));
    r.volumes.push_back(c);
  }
  double d = 0;
  for (std::size_t v = 0; v < start_.size(); ++v) d = std::max(d, distance(start_[v], mesh_.points[v]));
  r.max_displacement = d;
}

// ---------------------------------------------------------------------------
// Condition numbers: corners with a nearly collapsed edge

bool Hex_optimizer::condition_move(Index m, Index hk, double kappa_target, double sj_floor, double step, int halvings,
                                   double min_improvement, Optimization_report& r) {
  std::array<Point_3d, 3> b;
  const int d = basis(m, b);
  const double l = local_edge_length(m);
  if (d == 0 || !(l > 0)) return false;
  const Hex& hex = mesh_.hexes[hk / 8];
  const int k = static_cast<int>(hk % 8);
  const Point_3d x0 = mesh_.points[m];
  auto in_basis = [&](const Point_3d& v) {
    Point_3d t{{0, 0, 0}};
    for (int i = 0; i < d; ++i) t += dot(v, b[i]) * b[i];
    return normalized(t);
  };
  // The directions tried, in order. At an end of the corner's shortest
  // edge: away from its other end (a large condition number is nearly
  // always a nearly collapsed edge, and along the gradient the neighbouring
  // corners of that edge invert within a fraction of its length; measured
  // on a voxel polycrystal, tutorial 5). Then down the gradient of the
  // corner's condition number (central differences along the basis).
  std::array<Point_3d, 2> dirs;
  int n_dirs = 0;
  {
    int shortest = 0;
    double best = infinity;
    for (int j = 0; j < 3; ++j) {
      const double len = distance(mesh_.points[hex[k]], mesh_.points[hex[corner_neighbors[k][j]]]);
      if (len < best) best = len, shortest = j;
    }
    const Index w = hex[corner_neighbors[k][shortest]];
    const Index other = m == hex[k] ? w : m == w ? hex[k] : -1;
    if (other >= 0) {
      const Point_3d away = in_basis(x0 - mesh_.points[other]);
      if (norm(away) > 0 && finite(away)) dirs[n_dirs++] = away;
    }
  }
  {
    const Point_3d g =
        central_gradient(mesh_.points, m, b, d, 1e-6 * l, [&]() { return corner_condition(mesh_.points, hex, k); });
    const Point_3d down_hill = normalized(-1.0 * g);
    if (norm(down_hill) > 0 && finite(down_hill)) dirs[n_dirs++] = down_hill;
  }
  thread_local std::vector<Index> corners;
  star(m, corners);
  // The star's excess over the target and its largest condition number
  // (at the current positions).
  auto excess = [&](double& largest) {
    double e = 0;
    largest = 0;
    for (Index c : corners) {
      const double kappa = corner_condition(mesh_.points, mesh_.hexes[c / 8], static_cast<int>(c % 8));
      largest = std::max(largest, kappa);
      if (kappa > kappa_target) e += kappa - kappa_target;
    }
    return e;
  };
  double old_largest = 0;
  const double old_excess = excess(old_largest);
  double old_min = infinity;
  for (Index c : corners) old_min = std::min(old_min, sj_[c]);
  const double floor = std::min(old_min, sj_floor);
  const double ceiling = std::max(old_largest, kappa_target);
  auto accept = [&](const Point_3d& p) {
    Star_state after;
    if (!evaluate_at(m, p, 0.0, after, floor)) return false;
    // No corner at sj_floor or above falls below it, none below it falls.
    for (std::size_t i = 0; i < scratch_corners_.size(); ++i)
      if (scratch_sj_[i] < std::min(sj_[scratch_corners_[i]], sj_floor)) return false;
    mesh_.points[m] = p;
    double largest = 0;
    const double e = excess(largest);
    mesh_.points[m] = x0;
    return e < old_excess - min_improvement && largest <= ceiling;
  };
  for (int i = 0; i < n_dirs; ++i)
    if (halving_move(m, x0, dirs[static_cast<std::size_t>(i)], step * l, halvings, accept,
                     &Optimization_report::condition_moves, r))
      return true;
  return false;
}

void Hex_optimizer::condition_pass(const Threshold_parameters& p, Optimization_report& r) {
  if (!(p.condition_target > 0) || p.condition_sweeps == 0) return;
  const double target = p.condition_target;
  auto above = [&](Index hk) {
    const double kappa = corner_condition(mesh_.points, mesh_.hexes[hk / 8], static_cast<int>(hk % 8));
    return kappa > target && std::isfinite(kappa);
  };
  // The corners above the target, in index order; a kept move may push a
  // corner of the moved vertex's star above it (while the star's excess
  // falls): those join the list.
  std::vector<Index> list;
  std::vector<char> listed(sj_.size(), 0);
  for (std::size_t hk = 0; hk < sj_.size(); ++hk)
    if (above(static_cast<Index>(hk))) {
      list.push_back(static_cast<Index>(hk));
      listed[hk] = 1;
    }
  thread_local std::vector<Index> corners;
  for (int sweep = 0; sweep < p.condition_sweeps && !list.empty(); ++sweep) {
    std::size_t moved = 0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Index hk = list[i];
      const Hex& hex = mesh_.hexes[hk / 8];
      const int k = static_cast<int>(hk % 8);
      const Index verts[4] = {hex[k], hex[corner_neighbors[k][0]], hex[corner_neighbors[k][1]],
                              hex[corner_neighbors[k][2]]};
      for (Index m : verts) {
        if (!above(hk)) break;
        if (mobility_[m] == immobile) continue;
        if (!condition_move(m, hk, target, p.target, p.step, p.halvings, p.min_improvement, r)) continue;
        ++moved;
        star(m, corners);
        for (Index c : corners)
          if (!listed[static_cast<std::size_t>(c)] && above(c)) {
            list.push_back(c);
            listed[static_cast<std::size_t>(c)] = 1;
          }
      }
    }
    // The corners now at or below the target leave the list.
    std::size_t kept = 0;
    for (Index hk : list) {
      if (above(hk)) list[kept++] = hk;
      else listed[static_cast<std::size_t>(hk)] = 0;
    }
    list.resize(kept);
    if (moved == 0) break;
  }
}

} // namespace internal
} // namespace hexflow
