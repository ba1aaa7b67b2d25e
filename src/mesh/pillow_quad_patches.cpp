// Quad-patch pillowing (paper Fig. 2).

#include <hexflow/pillow_quad_patches.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

namespace hexflow {

namespace {

using Edge = std::pair<Index, Index>;

Edge edge(Index a, Index b) { return a < b ? Edge(a, b) : Edge(b, a); }

struct Union_find {
  std::vector<int> p;
  explicit Union_find(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int i) { while (p[i] != i) { p[i] = p[p[i]]; i = p[i]; } return i; }
  void unite(int a, int b) { a = find(a); b = find(b); if (a != b) p[std::max(a, b)] = std::min(a, b); }
};

Point_3d sub(const Point_3d& a, const Point_3d& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
double dot(const Point_3d& a, const Point_3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Point_3d& a) { return std::sqrt(dot(a, a)); }

std::size_t count_doublets(const Patched_quad_mesh& m, const std::vector<Edge>& curves) {
  std::size_t n = 0;
  for (const auto& q : m.quads) {
    int c = 0;
    for (int k = 0; k < 4; ++k) c += std::binary_search(curves.begin(), curves.end(), edge(q[k], q[(k + 1) % 4]));
    n += c >= 2;
  }
  return n;
}

} // namespace

std::vector<std::pair<Index, Index>> quad_curve_edges(const Patched_quad_mesh& m) {
  std::map<Edge, std::vector<int>> at;
  for (std::size_t i = 0; i < m.quads.size(); ++i)
    for (int k = 0; k < 4; ++k) at[edge(m.quads[i][k], m.quads[i][(k + 1) % 4])].push_back(m.patch[i]);
  std::vector<Edge> out;
  for (const auto& [e, patches] : at)
    if (patches.size() != 2 || patches[0] != patches[1]) out.push_back(e);
  return out;  // std::map keeps them sorted
}

Quad_pillow_report pillow_quad_patches(Patched_quad_mesh& m, const Quad_pillow_parameters& par) {
  const auto t0 = std::chrono::steady_clock::now();
  Quad_pillow_report r;
  auto done = [&] {
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (!(par.offset > 0 && par.offset <= 0.5) || !(par.small_angle >= 0 && par.small_angle <= 180)) {
    r.status = Status::invalid_input;
    r.message = "pillow_quad_patches: offset must be in (0, 0.5] and small_angle in [0, 180]";
    return done();
  }
  if (m.patch.size() != m.quads.size()) {
    r.status = Status::invalid_input;
    r.message = "pillow_quad_patches: " + std::to_string(m.quads.size()) + " quads but " +
                std::to_string(m.patch.size()) + " patch ids";
    return done();
  }
  const Index nv = static_cast<Index>(m.points.size());
  for (std::size_t i = 0; i < m.quads.size(); ++i)
    for (Index v : m.quads[i])
      if (v < 0 || v >= nv) {
        r.status = Status::invalid_input;
        r.message = "quad " + std::to_string(i) + ": vertex index " + std::to_string(v) + " out of range";
        return done();
      }
  const std::vector<Edge> curves = quad_curve_edges(m);
  auto is_curve = [&](Index a, Index b) { return std::binary_search(curves.begin(), curves.end(), edge(a, b)); };
  r.doublets_before = count_doublets(m, curves);

  // Selection and shrink set.
  const std::size_t nq = m.quads.size();
  std::vector<char> doublet(nq, 0), in_s(nq, 0);
  std::map<int, char> selected;
  for (std::size_t i = 0; i < nq; ++i) {
    int c = 0;
    for (int k = 0; k < 4; ++k) c += is_curve(m.quads[i][k], m.quads[i][(k + 1) % 4]);
    doublet[i] = c >= 2;
    if (par.all_patches || doublet[i]) selected[m.patch[i]] = 1;
  }
  r.patches_pillowed = selected.size();
  const double cos_small = std::cos(par.small_angle * M_PI / 180.0);
  for (std::size_t i = 0; i < nq; ++i) {
    if (!selected.count(m.patch[i])) continue;
    in_s[i] = 1;
    const auto& q = m.quads[i];
    // Two curve edges meeting at a corner with a small angle: left out.
    for (int k = 0; k < 4 && in_s[i]; ++k) {
      const Index prev = q[(k + 3) % 4], v = q[k], next = q[(k + 1) % 4];
      if (!is_curve(prev, v) || !is_curve(v, next)) continue;
      const Point_3d a = sub(m.points[static_cast<std::size_t>(next)], m.points[static_cast<std::size_t>(v)]);
      const Point_3d b = sub(m.points[static_cast<std::size_t>(prev)], m.points[static_cast<std::size_t>(v)]);
      const double c = dot(a, b) / std::max(norm(a) * norm(b), 1e-300);
      if (c > cos_small) { in_s[i] = 0; ++r.excluded_quads; }
    }
  }
  // Layer edges: edges of shrink-set quads that are curve edges or face a
  // quad outside the shrink set. Neighbours across non-curve edges are in the
  // same patch.
  std::map<Edge, std::vector<std::size_t>> quads_at;
  for (std::size_t i = 0; i < nq; ++i)
    for (int k = 0; k < 4; ++k) quads_at[edge(m.quads[i][k], m.quads[i][(k + 1) % 4])].push_back(i);
  std::vector<std::pair<std::size_t, int>> layer;  // (quad, edge k from vertex k to k+1)
  for (std::size_t i = 0; i < nq; ++i) {
    if (!in_s[i]) continue;
    for (int k = 0; k < 4; ++k) {
      const Index a = m.quads[i][k], b = m.quads[i][(k + 1) % 4];
      bool inside = !is_curve(a, b);
      if (inside)
        for (std::size_t j : quads_at[edge(a, b)]) if (j != i && !in_s[j]) inside = false;
      if (!inside) layer.emplace_back(i, k);
    }
  }
  r.layer_edges = layer.size();
  if (par.dry_run || layer.empty()) { r.doublets_after = r.doublets_before; return done(); }

  // Copies: one per fan (shrink-set quads of one patch around the vertex
  // connected through non-layer edges).
  std::vector<char> on_layer(m.points.size(), 0);
  for (const auto& [i, k] : layer) { on_layer[static_cast<std::size_t>(m.quads[i][k])] = 1; on_layer[static_cast<std::size_t>(m.quads[i][(k + 1) % 4])] = 1; }
  std::vector<std::vector<std::size_t>> around(m.points.size());
  for (std::size_t i = 0; i < nq; ++i)
    if (in_s[i]) for (Index v : m.quads[i]) if (on_layer[static_cast<std::size_t>(v)]) around[static_cast<std::size_t>(v)].push_back(i);
  auto layer_edge = [&](std::size_t i, Index a, Index b) {
    for (int k = 0; k < 4; ++k) {
      const Index p = m.quads[i][k], q = m.quads[i][(k + 1) % 4];
      if (edge(p, q) == edge(a, b))
        return std::find(layer.begin(), layer.end(), std::pair<std::size_t, int>(i, k)) != layer.end();
    }
    return false;
  };
  std::vector<std::array<Index, 4>> copy_of(nq, {{-1, -1, -1, -1}});
  struct Copy { Index original; std::vector<std::size_t> quads; };
  std::vector<Copy> copies;
  Patched_quad_mesh out = m;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const auto& fan = around[v];
    if (fan.empty()) continue;
    Union_find uf(fan.size());
    for (std::size_t x = 0; x < fan.size(); ++x)
      for (std::size_t y = x + 1; y < fan.size(); ++y) {
        if (m.patch[fan[x]] != m.patch[fan[y]]) continue;
        // share an edge at v that is not a layer edge?
        for (int k = 0; k < 4; ++k) {
          const Index a = m.quads[fan[x]][k], b = m.quads[fan[x]][(k + 1) % 4];
          if (a != static_cast<Index>(v) && b != static_cast<Index>(v)) continue;
          const auto& qy = m.quads[fan[y]];
          const bool shared = std::count(qy.begin(), qy.end(), a) && std::count(qy.begin(), qy.end(), b);
          if (shared && !layer_edge(fan[x], a, b) && !layer_edge(fan[y], a, b)) uf.unite(static_cast<int>(x), static_cast<int>(y));
        }
      }
    std::map<int, Index> id;
    for (std::size_t x = 0; x < fan.size(); ++x) {
      const int root = uf.find(static_cast<int>(x));
      auto it = id.find(root);
      if (it == id.end()) {
        it = id.emplace(root, static_cast<Index>(out.points.size())).first;
        out.points.push_back(m.points[v]);
        copies.push_back({static_cast<Index>(v), {}});
      }
      copies[static_cast<std::size_t>(it->second - nv)].quads.push_back(fan[x]);
      for (int k = 0; k < 4; ++k) if (m.quads[fan[x]][k] == static_cast<Index>(v)) copy_of[fan[x]][k] = it->second;
    }
  }
  // Placement: towards the centres of the fan's quads, in their tangent plane.
  std::vector<Point_3d> dir(copies.size());
  std::vector<double> step(copies.size());
  for (std::size_t c = 0; c < copies.size(); ++c) {
    const Point_3d& x = m.points[static_cast<std::size_t>(copies[c].original)];
    Point_3d d{{0, 0, 0}};
    double len = 0;
    int edges = 0;
    for (std::size_t i : copies[c].quads) {
      const auto& q = m.quads[i];
      Point_3d ctr{{0, 0, 0}};
      for (Index v : q) for (int k = 0; k < 3; ++k) ctr[k] += m.points[static_cast<std::size_t>(v)][k] / 4;
      for (int k = 0; k < 3; ++k) d[k] += ctr[k] - x[k];
      for (int k = 0; k < 4; ++k) {
        const Index a = q[k], b = q[(k + 1) % 4];
        if (a != copies[c].original && b != copies[c].original) continue;
        len += norm(sub(m.points[static_cast<std::size_t>(a)], m.points[static_cast<std::size_t>(b)]));
        ++edges;
      }
    }
    // Stay on the surface: go towards the centre of the fan quad best aligned
    // with the fan's mean direction (exactly on it where quads are planar).
    Point_3d best{{0, 0, 0}};
    double best_dot = -2;
    for (std::size_t i : copies[c].quads) {
      Point_3d ctr{{0, 0, 0}};
      for (Index v : m.quads[i]) for (int k = 0; k < 3; ++k) ctr[k] += m.points[static_cast<std::size_t>(v)][k] / 4;
      Point_3d e = sub(ctr, x);
      const double el = norm(e);
      if (el == 0) continue;
      for (double& t : e) t /= el;
      const double dd = dot(e, d);
      if (dd > best_dot) { best_dot = dd; best = e; }
    }
    dir[c] = best;
    step[c] = par.offset * (edges > 0 ? len / edges : 0);
  }
  auto place = [&](std::size_t c) {
    for (int k = 0; k < 3; ++k)
      out.points[static_cast<std::size_t>(nv) + c][k] = m.points[static_cast<std::size_t>(copies[c].original)][k] + step[c] * dir[c][k];
  };
  for (std::size_t c = 0; c < copies.size(); ++c) place(c);
  for (std::size_t i = 0; i < nq; ++i)
    if (in_s[i]) for (int k = 0; k < 4; ++k) if (copy_of[i][k] >= 0) out.quads[i][k] = copy_of[i][k];
  const std::size_t first_new = out.quads.size();
  for (const auto& [i, k] : layer) {
    const int k1 = (k + 1) % 4;
    out.quads.push_back({{m.quads[i][k], m.quads[i][k1], copy_of[i][k1], copy_of[i][k]}});
    out.patch.push_back(m.patch[i]);
  }
  // Validity of the new and shrunk quads, with each quad's own normal.
  auto quad_min = [&](const std::array<Index, 4>& q) {
    std::vector<Boundary_quad> one(1);
    one[0].vertices = q;
    one[0].patch = 0;
    const auto c = quad_corner_metrics(out.points, one);
    return *std::min_element(c[0].scaled_jacobian.begin(), c[0].scaled_jacobian.end());
  };
  std::vector<char> reduced(copies.size(), 0);
  for (int round = 0; round < 6; ++round) {
    bool changed = false;
    for (std::size_t i = 0; i < out.quads.size(); ++i) {
      if (i < first_new && !in_s[i]) continue;
      if (quad_min(out.quads[i]) > 0) continue;
      for (Index v : out.quads[i])
        if (v >= nv) {
          const std::size_t c = static_cast<std::size_t>(v - nv);
          step[c] *= 0.5; place(c); reduced[c] = 1; changed = true;
        }
    }
    if (!changed) break;
  }
  r.offset_reductions = static_cast<std::size_t>(std::count(reduced.begin(), reduced.end(), 1));
  for (std::size_t i = first_new; i < out.quads.size(); ++i)
    r.min_scaled_jacobian_new_quads = std::min(r.min_scaled_jacobian_new_quads, quad_min(out.quads[i]));
  r.new_quads = out.quads.size() - first_new;
  r.new_vertices = copies.size();
  r.doublets_after = count_doublets(out, quad_curve_edges(out));
  m = std::move(out);
  return done();
}

} // namespace hexflow
