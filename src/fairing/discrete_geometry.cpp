// The public discrete geometry (Sec. 4.4): per-vertex quadric fits with
// their weights, on top of internal::Quadric_fitter.

#include <hexflow/discrete_geometry.h>
#include <hexflow/internal/Quadric_fit.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <cmath>

namespace hexflow {
namespace {

class Geometry_builder {
public:
  explicit Geometry_builder(const Quad_surface& s) : s_(s) {
    const std::size_t nv = s.points.size();
    first_.assign(nv + 1, 0);
    for (const Boundary_quad& q : s.quads)
      for (Index v : q.vertices) ++first_[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < nv; ++v) first_[v + 1] += first_[v];
    vq_.assign(first_[nv], 0);
    std::vector<std::size_t> fill(first_.begin(), first_.end() - 1);
    for (std::size_t i = 0; i < s.quads.size(); ++i)
      for (Index v : s.quads[i].vertices) vq_[fill[static_cast<std::size_t>(v)]++] = i;
  }

  /// The other vertices of the quads of `patch` at `v`, in quad order.
  std::vector<Index> ring(Index v, int patch) const {
    std::vector<Index> r;
    for (std::size_t k = first_[static_cast<std::size_t>(v)]; k < first_[static_cast<std::size_t>(v) + 1]; ++k) {
      const Boundary_quad& q = s_.quads[vq_[k]];
      if (q.patch != patch) continue;
      for (int j = 0; j < 4; ++j)
        if (q.vertices[j] == v)
          for (int o = 1; o < 4; ++o) {
            const Index x = q.vertices[(j + o) % 4];
            if (std::find(r.begin(), r.end(), x) == r.end()) r.push_back(x);
          }
    }
    return r;
  }

  Vertex_geometry compute(Index v, int patch, const Geometry_parameters& gp) {
    Vertex_geometry g;
    g.vertex = v;
    g.patch = patch;
    const auto& x = s_.points;
    Point_3d sum{};
    for (std::size_t k = first_[static_cast<std::size_t>(v)]; k < first_[static_cast<std::size_t>(v) + 1]; ++k) {
      const Boundary_quad& q = s_.quads[vq_[k]];
      if (q.patch != patch) continue;
      const auto& a = x[q.vertices[0]];
      const auto& b = x[q.vertices[1]];
      const auto& c = x[q.vertices[2]];
      const auto& d = x[q.vertices[3]];
      const Point_3d u{{c[0] - a[0], c[1] - a[1], c[2] - a[2]}}, w{{d[0] - b[0], d[1] - b[1], d[2] - b[2]}};
      sum[0] += u[1] * w[2] - u[2] * w[1];
      sum[1] += u[2] * w[0] - u[0] * w[2];
      sum[2] += u[0] * w[1] - u[1] * w[0];
      g.area += 0.25 * quad_area(a, b, c, d);
    }
    internal::Vec3 n0 = internal::to_vec(sum);
    const std::vector<Index> r1 = ring(v, patch);
    if (n0.norm() == 0 || r1.empty()) return g;
    n0.normalize();
    double ell = 0;
    for (Index y : r1) ell += (internal::to_vec(x[y]) - internal::to_vec(x[v])).norm();
    ell /= static_cast<double>(r1.size());

    auto attempt = [&](const std::vector<Index>& ring, int basis, Fit_kind kind) {
      std::vector<const Point_3d*> pts{&x[v]};
      for (Index y : ring) pts.push_back(&x[y]);
      const int m = static_cast<int>(pts.size());
      std::vector<double> wD(static_cast<std::size_t>(m), 0.0), wB(static_cast<std::size_t>(m), 0.0);
      internal::Quadric_fit_result fr;
      if (!fitter_.fit(pts.data(), m, n0, ell, basis, gp, fr, wD.data(), wB.data())) {
        g.rank = fr.rank;
        return false;
      }
      g.kind = kind;
      g.rank = fr.rank;
      g.normal = internal::to_point(fr.normal);
      g.mean_curvature_vector = internal::to_point(fr.mean_curvature_vector);
      g.mean_curvature = fr.H;
      g.gaussian_curvature = fr.K;
      g.ring.assign(1, v);
      g.ring.insert(g.ring.end(), ring.begin(), ring.end());
      g.laplace_weights = wD;
      g.gh_weights = wB;
      return true;
    };
    if (attempt(r1, 6, Fit_kind::first_ring)) return g;
    std::vector<Index> r2 = r1;
    for (Index y : r1)
      for (Index z : ring(y, patch))
        if (z != v && std::find(r2.begin(), r2.end(), z) == r2.end()) r2.push_back(z);
    if (attempt(r2, 6, Fit_kind::second_ring)) return g;
    if (attempt(r1, 3, Fit_kind::planar)) return g;
    g.kind = Fit_kind::failed;
    return g;
  }

private:
  const Quad_surface& s_;
  std::vector<std::size_t> first_, vq_;
  internal::Quadric_fitter fitter_;
};

} // namespace

Vertex_geometry vertex_geometry(const Quad_surface& surface, Index v, int patch, const Geometry_parameters& p) {
  Geometry_builder b(surface);
  return b.compute(v, patch, p);
}

std::vector<Vertex_geometry> compute_discrete_geometry(const Quad_surface& surface, const Geometry_parameters& p) {
  Geometry_builder b(surface);
  std::vector<Vertex_geometry> r;
  for (std::size_t v = 0; v < surface.vertex_class.size(); ++v)
    if (surface.vertex_class[v] == Vertex_class::surface)
      r.push_back(b.compute(static_cast<Index>(v), surface.vertex_patch[v], p));
  return r;
}

} // namespace hexflow
