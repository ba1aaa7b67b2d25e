// Quad surfaces: built from a decomposed hex mesh, or classified from bare
// quads with patch ids by the rules of decompose_boundary().

#include <hexflow/Quad_surface.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hexflow {
namespace {

Surface_build_report refuse(Quad_surface& s, const std::string& message, bool clear_all) {
  Surface_build_report r;
  r.status = Status::invalid_input;
  r.message = message;
  if (clear_all) s = Quad_surface();
  s.curves.clear();
  s.vertex_class.clear();
  s.vertex_curve.clear();
  s.vertex_patch.clear();
  return r;
}

std::string check_quads(const Quad_surface& s) {
  const std::size_t nv = s.points.size();
  for (std::size_t i = 0; i < s.quads.size(); ++i) {
    const Boundary_quad& q = s.quads[i];
    for (int j = 0; j < 4; ++j) {
      const Index v = q.vertices[j];
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        return "quad " + std::to_string(i) + ": vertex index " + std::to_string(v) + " out of range (" +
               std::to_string(nv) + " points)";
      for (int k = 0; k < j; ++k)
        if (q.vertices[k] == v) return "quad " + std::to_string(i) + ": vertex " + std::to_string(v) + " repeated";
      for (double x : s.points[static_cast<std::size_t>(v)])
        if (!std::isfinite(x)) return "vertex " + std::to_string(v) + ": non-finite coordinate";
    }
    if (q.patch < 0) return "quad " + std::to_string(i) + ": negative patch id " + std::to_string(q.patch);
  }
  return std::string();
}

void fill_counts(const Quad_surface& s, Surface_build_report& r) {
  r.quads = s.quads.size();
  r.patches = s.patches.size();
  r.curves = s.curves.size();
  r.closed_curves = 0;
  for (const Curve& c : s.curves) r.closed_curves += c.closed;
  r.fixed = s.count(Vertex_class::fixed);
  r.curve = s.count(Vertex_class::curve);
  r.surface = s.count(Vertex_class::surface);
}

} // namespace

std::string check_quad_surface(const Quad_surface& s) {
  const std::size_t nv = s.points.size();
  if (s.vertex_class.size() != nv || s.vertex_curve.size() != nv || s.vertex_patch.size() != nv)
    return "the vertex classification has " + std::to_string(s.vertex_class.size()) + " entries for " +
           std::to_string(nv) + " points (classify the surface first)";
  std::string m = check_quads(s);
  if (!m.empty()) return m;
  for (std::size_t i = 0; i < s.quads.size(); ++i)
    if (static_cast<std::size_t>(s.quads[i].patch) >= s.patches.size())
      return "quad " + std::to_string(i) + ": patch " + std::to_string(s.quads[i].patch) + " of " +
             std::to_string(s.patches.size());
  for (std::size_t c = 0; c < s.curves.size(); ++c) {
    const Curve& cv = s.curves[c];
    if (cv.vertices.size() < 2) return "curve " + std::to_string(c) + ": fewer than 2 vertices";
    for (Index v : cv.vertices)
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        return "curve " + std::to_string(c) + ": vertex index " + std::to_string(v) + " out of range";
    if (cv.closed && cv.vertices.front() != cv.vertices.back())
      return "curve " + std::to_string(c) + ": closed but its last vertex is not its first";
    const std::size_t inner_end = cv.vertices.size() - 1;
    for (std::size_t i = cv.closed ? 0 : 1; i < inner_end; ++i) {
      const Index v = cv.vertices[i];
      if (s.vertex_class[static_cast<std::size_t>(v)] != Vertex_class::curve)
        return "curve " + std::to_string(c) + ": inner vertex " + std::to_string(v) + " is not a curve vertex";
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (s.vertex_class[v] == Vertex_class::surface &&
        (s.vertex_patch[v] < 0 || static_cast<std::size_t>(s.vertex_patch[v]) >= s.patches.size()))
      return "vertex " + std::to_string(v) + ": surface vertex without a valid patch";
  return std::string();
}

Surface_build_report make_quad_surface(const Hex_mesh_data& mesh, const Boundary_data& b, Quad_surface& s) {
  const std::size_t nv = mesh.points.size();
  if (b.vertex_class.size() != nv || b.vertex_curve.size() != nv || b.vertex_patch.size() != nv)
    return refuse(s, "the boundary data has " + std::to_string(b.vertex_class.size()) +
                         " vertex classes for a mesh of " + std::to_string(nv) + " vertices",
                  true);
  s = Quad_surface();
  s.points = mesh.points;
  s.quads = b.quads;
  s.patches = b.patches;
  s.curves = b.curves;
  s.vertex_class = b.vertex_class;
  s.vertex_curve = b.vertex_curve;
  s.vertex_patch = b.vertex_patch;
  const std::string m = check_quad_surface(s);
  if (!m.empty()) return refuse(s, m, true);
  Surface_build_report r;
  fill_counts(s, r);
  return r;
}

Surface_build_report classify_quad_surface(Quad_surface& s, const Surface_classification_options& options) {
  const std::string m = check_quads(s);
  if (!m.empty()) return refuse(s, m, false);
  const std::size_t nv = s.points.size(), nq = s.quads.size();
  for (Index v : options.fixed_vertices)
    if (v < 0 || static_cast<std::size_t>(v) >= nv)
      return refuse(s, "fixed vertex " + std::to_string(v) + " out of range", false);

  int max_patch = -1;
  for (const Boundary_quad& q : s.quads) max_patch = std::max(max_patch, q.patch);
  while (static_cast<int>(s.patches.size()) <= max_patch) {
    Patch p;
    p.material = 0;
    p.other_material = -1;
    s.patches.push_back(p);
  }
  for (Patch& p : s.patches) p.quads = 0;
  for (const Boundary_quad& q : s.quads) ++s.patches[static_cast<std::size_t>(q.patch)].quads;

  // Edges: (low, high, quad), sorted, grouped.
  struct Half {
    Index lo, hi;
    std::size_t quad;
  };
  std::vector<Half> halves;
  halves.reserve(4 * nq);
  for (std::size_t i = 0; i < nq; ++i)
    for (int j = 0; j < 4; ++j) {
      const Index a = s.quads[i].vertices[j], b = s.quads[i].vertices[(j + 1) % 4];
      halves.push_back({std::min(a, b), std::max(a, b), i});
    }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.quad < y.quad;
  });
  struct Edge {
    Index lo, hi;
    std::size_t first, count;  // into halves
    bool curve;
    std::vector<int> patches;  // sorted, unique
  };
  std::vector<Edge> edges;
  Surface_build_report r;
  for (std::size_t i = 0; i < halves.size();) {
    std::size_t j = i;
    while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
    Edge e{halves[i].lo, halves[i].hi, i, j - i, false, {}};
    for (std::size_t k = i; k < j; ++k) e.patches.push_back(s.quads[halves[k].quad].patch);
    std::sort(e.patches.begin(), e.patches.end());
    e.patches.erase(std::unique(e.patches.begin(), e.patches.end()), e.patches.end());
    e.curve = e.count != 2 || e.patches.size() != 1;
    r.non_manifold_edges += e.count >= 3;
    r.border_edges += e.count == 1;
    edges.push_back(std::move(e));
    i = j;
  }

  // Vertex -> curve edges, vertex -> quads.
  std::vector<std::vector<std::size_t>> vedges(nv);
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (edges[e].curve) {
      vedges[static_cast<std::size_t>(edges[e].lo)].push_back(e);
      vedges[static_cast<std::size_t>(edges[e].hi)].push_back(e);
    }
  std::vector<std::vector<std::size_t>> vquads(nv);
  for (std::size_t i = 0; i < nq; ++i)
    for (Index v : s.quads[i].vertices) vquads[static_cast<std::size_t>(v)].push_back(i);

  s.vertex_class.assign(nv, Vertex_class::interior);
  s.vertex_curve.assign(nv, -1);
  s.vertex_patch.assign(nv, -1);
  s.curves.clear();
  for (std::size_t v = 0; v < nv; ++v) {
    const auto& qs = vquads[v];
    if (qs.empty()) continue;
    const auto& ce = vedges[v];
    Vertex_class c = Vertex_class::fixed;
    if (ce.empty()) {
      // One fan? Link quads at v that share an edge at v.
      std::vector<std::size_t> comp(qs.size());
      std::iota(comp.begin(), comp.end(), 0);
      auto find = [&](std::size_t x) {
        while (comp[x] != x) x = comp[x] = comp[comp[x]];
        return x;
      };
      auto others = [&](std::size_t qi, Index& a, Index& b) {
        const auto& q = s.quads[qi].vertices;
        for (int j = 0; j < 4; ++j)
          if (q[j] == static_cast<Index>(v)) {
            a = q[(j + 1) % 4];
            b = q[(j + 3) % 4];
          }
      };
      for (std::size_t x = 0; x < qs.size(); ++x)
        for (std::size_t y = x + 1; y < qs.size(); ++y) {
          Index a1 = -1, b1 = -1, a2 = -2, b2 = -2;
          others(qs[x], a1, b1);
          others(qs[y], a2, b2);
          if (a1 == a2 || a1 == b2 || b1 == a2 || b1 == b2) comp[find(x)] = find(y);
        }
      std::size_t fans = 0;
      for (std::size_t x = 0; x < qs.size(); ++x) fans += find(x) == x;
      if (fans == 1) c = Vertex_class::surface;
    } else if (ce.size() == 2 && edges[ce[0]].patches == edges[ce[1]].patches) {
      c = Vertex_class::curve;
      for (std::size_t qi : qs)
        if (!std::binary_search(edges[ce[0]].patches.begin(), edges[ce[0]].patches.end(), s.quads[qi].patch))
          c = Vertex_class::fixed;
    }
    s.vertex_class[v] = c;
    if (c == Vertex_class::surface) s.vertex_patch[v] = s.quads[qs[0]].patch;
  }
  for (Index v : options.fixed_vertices)
    if (s.vertex_class[static_cast<std::size_t>(v)] != Vertex_class::interior)
      s.vertex_class[static_cast<std::size_t>(v)] = Vertex_class::fixed;
  // A forced fixed vertex may leave a former surface vertex with curve
  // edges and no curve: only curve vertices have two curve edges, so the
  // walk below stays consistent.

  // Curves.
  std::vector<char> used(edges.size(), 0);
  auto other_end = [&](std::size_t e, Index v) { return edges[e].lo == v ? edges[e].hi : edges[e].lo; };
  auto walk = [&](Index start, std::size_t e0) {
    Curve c;
    c.vertices.push_back(start);
    std::vector<int> patches = edges[e0].patches;
    std::size_t e = e0;
    Index v = start;
    for (;;) {
      used[e] = 1;
      const Index w = other_end(e, v);
      c.vertices.push_back(w);
      for (int p : edges[e].patches) patches.push_back(p);
      if (w == start) {  // a loop; closed only without a fixed vertex
        c.closed = s.vertex_class[static_cast<std::size_t>(start)] == Vertex_class::curve;
        break;
      }
      if (s.vertex_class[static_cast<std::size_t>(w)] != Vertex_class::curve) break;
      std::size_t next = edges.size();
      for (std::size_t f : vedges[static_cast<std::size_t>(w)])
        if (!used[f]) next = f;
      if (next == edges.size()) break;  // cannot happen for a curve vertex (two curve edges)
      e = next;
      v = w;
    }
    std::sort(patches.begin(), patches.end());
    patches.erase(std::unique(patches.begin(), patches.end()), patches.end());
    c.patches = patches;
    const int id = static_cast<int>(s.curves.size());
    for (std::size_t i = 0; i < c.vertices.size(); ++i) {
      const std::size_t x = static_cast<std::size_t>(c.vertices[i]);
      if (s.vertex_class[x] == Vertex_class::curve) s.vertex_curve[x] = id;
    }
    s.curves.push_back(std::move(c));
  };
  for (std::size_t v = 0; v < nv; ++v)
    if (s.vertex_class[v] == Vertex_class::fixed)
      for (std::size_t e : vedges[v])
        if (!used[e]) walk(static_cast<Index>(v), e);
  for (std::size_t v = 0; v < nv; ++v)
    if (s.vertex_class[v] == Vertex_class::curve)
      for (std::size_t e : vedges[v])
        if (!used[e]) walk(static_cast<Index>(v), e);
  // Surface vertices made fixed keep no curve edges; curve edges between a
  // forced-fixed vertex and a surface vertex cannot exist (a surface vertex
  // has no curve edge).

  fill_counts(s, r);
  return r;
}

} // namespace hexflow
