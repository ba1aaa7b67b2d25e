// Boundary decomposition into patches, curves and vertex classes.

#include <hexflow/boundary_decomposition.h>
#include <hexflow/internal/Boundary_decomposer.h>
#include <hexflow/internal/lcc_hex_darts.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace hexflow {
namespace internal {

namespace {

struct Union_find {
  std::vector<int> parent;
  explicit Union_find(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) { parent[i] = parent[parent[i]]; i = parent[i]; }
    return i;
  }
  void unite(int a, int b) {
    a = find(a); b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

std::array<double, 3> area_vector(const Segmented_hex_mesh& m, const Boundary_quad& q) {
  const Point_3d x0 = m.point(q.vertices[0]), x1 = m.point(q.vertices[1]);
  const Point_3d x2 = m.point(q.vertices[2]), x3 = m.point(q.vertices[3]);
  const double a[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
  const double b[3] = {x3[0] - x1[0], x3[1] - x1[1], x3[2] - x1[2]};
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}

} // namespace

void Boundary_decomposer::collect_quads(Boundary_data& out, Decomposition_report& report) {
  const auto& t = lcc_hex_tables();
  for (std::size_t h = 0; h < mesh_.number_of_hexes(); ++h) {
    Dart_const_handle d1 = mesh_.hex_dart(static_cast<Index>(h));
    if (!lcc_.is_volume_combinatorial_hexahedron(d1))
      throw Input_error("hex " + std::to_string(h) + ": the volume is not a combinatorial hexahedron");
    const auto darts = hex_darts(lcc_, d1);
    const int m = mesh_.material(d1);
    for (int f = 0; f < 6; ++f) {
      Dart_const_handle d = darts[4 * f];
      Boundary_quad q;
      q.hex = mesh_.hex_id(d1);
      if (!lcc_.is_free<3>(d)) {
        Dart_const_handle o = lcc_.beta<3>(d);
        const int mo = mesh_.material(o);
        if (mo <= m) continue;  // same material, or recorded from the lower side
        q.other_hex = mesh_.hex_id(o);
      }
      // Vertices in outward order: the beta1 cycle, reversed if it runs inward.
      for (int k = 0; k < 4; ++k) {
        const int j = t.faces_inward ? (4 - k) % 4 : k;
        q.vertices[k] = mesh_.vertex_id(darts[4 * f + j]);
      }
      const int id = static_cast<int>(out.quads.size());
      out.quads.push_back(q);
      quad_dart_.push_back(d);
      for (int k = 0; k < 4; ++k) {
        Dart_const_handle e = darts[4 * f + k];
        quad_of_dart_[&*e] = id;
        if (!lcc_.is_free<3>(e)) quad_of_dart_[&*lcc_.beta<3>(e)] = id;
      }
      if (q.other_hex < 0) ++report.skin_quads; else ++report.interface_quads;
    }
  }
  report.boundary_quads = out.quads.size();
}

void Boundary_decomposer::find_box_sides(Boundary_data& out) {
  quad_side_.assign(out.quads.size(), no_box_side);
  if (!options_.split_box_sides) return;
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  bool any = false;
  for (const Boundary_quad& q : out.quads) {
    if (q.other_hex >= 0) continue;
    for (Index v : q.vertices) {
      const Point_3d p = mesh_.point(v);
      for (int i = 0; i < 3; ++i) { lo[i] = std::min(lo[i], p[i]); hi[i] = std::max(hi[i], p[i]); }
      any = true;
    }
  }
  if (!any) return;
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  const double tol = options_.box_tolerance * diag;
  // The sides' planes: on each axis, the lowest and the highest coordinate
  // of a skin quad that is flat across the axis (its four vertices within
  // tol), when that is within 100 tol of the bounding box. So one vertex a
  // little outside a side (up to 1e-4 of the diagonal with the default) costs
  // the side only its own quads, not the whole side.
  double side_lo[3], side_hi[3];
  for (int ax = 0; ax < 3; ++ax) { side_lo[ax] = HUGE_VAL; side_hi[ax] = -HUGE_VAL; }
  auto extent = [&](const Boundary_quad& q, int ax, double& a, double& b) {
    a = HUGE_VAL;
    b = -HUGE_VAL;
    for (Index v : q.vertices) {
      const double c = mesh_.point(v)[ax];
      a = std::min(a, c);
      b = std::max(b, c);
    }
  };
  for (const Boundary_quad& q : out.quads) {
    if (q.other_hex >= 0) continue;
    for (int ax = 0; ax < 3; ++ax) {
      double a, b;
      extent(q, ax, a, b);
      if (b - a >= tol) continue;
      if (a - lo[ax] <= 100 * tol) side_lo[ax] = std::min(side_lo[ax], a);
      if (hi[ax] - b <= 100 * tol) side_hi[ax] = std::max(side_hi[ax], b);
    }
  }
  for (std::size_t i = 0; i < out.quads.size(); ++i) {
    const Boundary_quad& q = out.quads[i];
    if (q.other_hex >= 0) continue;
    for (int ax = 0; ax < 3 && quad_side_[i] == no_box_side; ++ax) {
      bool on_lo = true, on_hi = true;
      for (Index v : q.vertices) {
        const double c = mesh_.point(v)[ax];
        on_lo = on_lo && std::abs(c - side_lo[ax]) < tol;
        on_hi = on_hi && std::abs(c - side_hi[ax]) < tol;
      }
      if (on_lo) quad_side_[i] = 2 * ax;
      else if (on_hi) quad_side_[i] = 2 * ax + 1;
    }
  }
}

void Boundary_decomposer::turn_around_edge(Dart_const_handle d, std::vector<int>& quads) const {
  auto add = [&](Dart_const_handle x) {
    const int q = quad_of(x);
    if (q >= 0 && std::find(quads.begin(), quads.end(), q) == quads.end()) quads.push_back(q);
  };
  // One way round: to the neighbouring face in the volume (beta2), then into
  // the next volume (beta3), until back at d or out of the mesh.
  Dart_const_handle x = d;
  bool open = false;
  for (;;) {
    add(x);
    Dart_const_handle y = lcc_.beta<2>(x);
    add(y);
    if (lcc_.is_free<3>(y)) { open = true; break; }
    x = lcc_.beta<3>(y);
    if (x == d) break;
  }
  if (!open || lcc_.is_free<3>(d)) return;
  // The edge is on the skin: the other way round from d.
  x = lcc_.beta<3>(d);
  for (;;) {
    add(x);
    Dart_const_handle y = lcc_.beta<2>(x);
    add(y);
    if (lcc_.is_free<3>(y)) break;
    x = lcc_.beta<3>(y);
  }
}

void Boundary_decomposer::collect_edges(Boundary_data& out) {
  const std::uint64_t nv = mesh_.number_of_vertices() + 1;
  std::unordered_map<std::uint64_t, int> edge_index;
  edge_index.reserve(out.quads.size() * 3);
  for (std::size_t qi = 0; qi < out.quads.size(); ++qi) {
    // The face's own darts, in beta1 order; dart j runs from cycle vertex j.
    Dart_const_handle d = quad_dart_[qi];
    for (int j = 0; j < 4; ++j, d = lcc_.beta<1>(d)) {
      const Index u = mesh_.vertex_id(d), w = mesh_.vertex_id(lcc_.beta<1>(d));
      const Index a = std::min(u, w), b = std::max(u, w);
      const std::uint64_t key = static_cast<std::uint64_t>(a) * nv + static_cast<std::uint64_t>(b);
      if (edge_index.emplace(key, static_cast<int>(edges_.size())).second) {
        Boundary_edge e;
        e.a = a; e.b = b;
        turn_around_edge(d, e.quads);
        edges_.push_back(std::move(e));
      }
    }
  }
}

void Boundary_decomposer::build_patches(Boundary_data& out, Decomposition_report& report) {
  Union_find uf(out.quads.size());
  auto other_material = [&](const Boundary_quad& q) {
    return q.other_hex < 0 ? -1 : mesh_.material(mesh_.hex_dart(q.other_hex));
  };
  std::vector<int> mat(out.quads.size()), other(out.quads.size());
  for (std::size_t i = 0; i < out.quads.size(); ++i) {
    mat[i] = mesh_.material(mesh_.hex_dart(out.quads[i].hex));
    other[i] = other_material(out.quads[i]);
  }
  const double cos_feature = std::cos(options_.feature_angle * M_PI / 180.0);
  for (Boundary_edge& e : edges_) {
    if (e.quads.size() > 2) ++report.non_manifold_edges;
    if (e.quads.size() != 2) continue;
    const int p = e.quads[0], q = e.quads[1];
    if (mat[p] != mat[q] || other[p] != other[q] || quad_side_[p] != quad_side_[q]) continue;
    if (options_.feature_angle > 0 && other[p] < 0) {
      const auto np = area_vector(mesh_, out.quads[p]), nq = area_vector(mesh_, out.quads[q]);
      const double lp = std::sqrt(np[0] * np[0] + np[1] * np[1] + np[2] * np[2]);
      const double lq = std::sqrt(nq[0] * nq[0] + nq[1] * nq[1] + nq[2] * nq[2]);
      const double c = (np[0] * nq[0] + np[1] * nq[1] + np[2] * nq[2]) / std::max(lp * lq, 1e-300);
      if (c < cos_feature) { e.crease = true; ++report.feature_edges; continue; }
    }
    uf.unite(p, q);
  }
  std::vector<int> patch_of_root(out.quads.size(), -1);
  for (std::size_t i = 0; i < out.quads.size(); ++i) {
    const int r = uf.find(static_cast<int>(i));
    if (patch_of_root[r] < 0) {
      patch_of_root[r] = static_cast<int>(out.patches.size());
      Patch p;
      p.material = mat[i];
      p.other_material = other[i];
      p.box_side = quad_side_[i];
      out.patches.push_back(p);
    }
    out.quads[i].patch = patch_of_root[r];
    ++out.patches[out.quads[i].patch].quads;
  }
  for (Boundary_edge& e : edges_) {
    for (int q : e.quads) e.patches.push_back(out.quads[q].patch);
    std::sort(e.patches.begin(), e.patches.end());
    e.patches.erase(std::unique(e.patches.begin(), e.patches.end()), e.patches.end());
    e.curve = e.crease || e.quads.size() != 2 || e.patches.size() != 1;
  }
  report.patches = out.patches.size();
}

void Boundary_decomposer::classify_vertices(Boundary_data& out, Decomposition_report& report) {
  const std::size_t nv = mesh_.number_of_vertices();
  out.vertex_class.assign(nv, Vertex_class::interior);
  out.vertex_curve.assign(nv, -1);
  out.vertex_patch.assign(nv, -1);
  // Incidence lists (CSR): vertex -> quads, vertex -> edges.
  std::vector<int> qstart(nv + 1, 0), estart(nv + 1, 0);
  for (const Boundary_quad& q : out.quads)
    for (Index v : q.vertices) ++qstart[static_cast<std::size_t>(v) + 1];
  for (const Boundary_edge& e : edges_) { ++estart[static_cast<std::size_t>(e.a) + 1]; ++estart[static_cast<std::size_t>(e.b) + 1]; }
  for (std::size_t v = 0; v < nv; ++v) { qstart[v + 1] += qstart[v]; estart[v + 1] += estart[v]; }
  std::vector<int> vq(static_cast<std::size_t>(qstart[nv])), ve(static_cast<std::size_t>(estart[nv]));
  {
    std::vector<int> qf(qstart.begin(), qstart.end() - 1), ef(estart.begin(), estart.end() - 1);
    for (std::size_t i = 0; i < out.quads.size(); ++i)
      for (Index v : out.quads[i].vertices) vq[static_cast<std::size_t>(qf[static_cast<std::size_t>(v)]++)] = static_cast<int>(i);
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      ve[static_cast<std::size_t>(ef[static_cast<std::size_t>(edges_[i].a)]++)] = static_cast<int>(i);
      ve[static_cast<std::size_t>(ef[static_cast<std::size_t>(edges_[i].b)]++)] = static_cast<int>(i);
    }
  }
  std::vector<int> patches, curve_edges;
  for (std::size_t v = 0; v < nv; ++v) {
    if (qstart[v] == qstart[v + 1]) continue;  // interior
    patches.clear();
    for (int i = qstart[v]; i < qstart[v + 1]; ++i) patches.push_back(out.quads[static_cast<std::size_t>(vq[static_cast<std::size_t>(i)])].patch);
    std::sort(patches.begin(), patches.end());
    patches.erase(std::unique(patches.begin(), patches.end()), patches.end());
    curve_edges.clear();
    for (int i = estart[v]; i < estart[v + 1]; ++i)
      if (edges_[static_cast<std::size_t>(ve[static_cast<std::size_t>(i)])].curve) curve_edges.push_back(ve[static_cast<std::size_t>(i)]);
    Vertex_class c = Vertex_class::fixed;
    if (curve_edges.empty()) {
      // One patch, and its quads around v form a single fan.
      if (patches.size() == 1) {
        const int n = qstart[v + 1] - qstart[v];
        Union_find fan(static_cast<std::size_t>(n));
        auto local = [&](int q) {
          for (int i = 0; i < n; ++i) if (vq[static_cast<std::size_t>(qstart[v] + i)] == q) return i;
          return -1;
        };
        for (int i = estart[v]; i < estart[v + 1]; ++i) {
          const Boundary_edge& e = edges_[static_cast<std::size_t>(ve[static_cast<std::size_t>(i)])];
          if (e.quads.size() == 2) fan.unite(local(e.quads[0]), local(e.quads[1]));
        }
        int roots = 0;
        for (int i = 0; i < n; ++i) roots += fan.find(i) == i;
        if (roots == 1) { c = Vertex_class::surface; out.vertex_patch[v] = patches[0]; }
      }
    } else if (curve_edges.size() == 2) {
      const auto& e0 = edges_[static_cast<std::size_t>(curve_edges[0])].patches;
      const auto& e1 = edges_[static_cast<std::size_t>(curve_edges[1])].patches;
      if (e0 == e1 && e0 == patches) c = Vertex_class::curve;
    }
    out.vertex_class[v] = c;
  }
  (void)report;
}

void Boundary_decomposer::trace_curves(Boundary_data& out, Decomposition_report& report) {
  const std::size_t nv = mesh_.number_of_vertices();
  // Curve edges per vertex, sorted by the other end for determinism.
  std::vector<std::vector<int>> at(nv);
  for (std::size_t i = 0; i < edges_.size(); ++i)
    if (edges_[i].curve) {
      at[static_cast<std::size_t>(edges_[i].a)].push_back(static_cast<int>(i));
      at[static_cast<std::size_t>(edges_[i].b)].push_back(static_cast<int>(i));
    }
  auto other_end = [&](int e, Index v) { return edges_[static_cast<std::size_t>(e)].a == v ? edges_[static_cast<std::size_t>(e)].b : edges_[static_cast<std::size_t>(e)].a; };
  for (std::size_t v = 0; v < nv; ++v)
    std::sort(at[v].begin(), at[v].end(), [&](int x, int y) { return other_end(x, static_cast<Index>(v)) < other_end(y, static_cast<Index>(v)); });
  std::vector<char> used(edges_.size(), 0);
  auto walk = [&](Index start, int first_edge) {
    Curve c;
    c.vertices.push_back(start);
    c.patches = edges_[static_cast<std::size_t>(first_edge)].patches;
    Index v = start;
    int e = first_edge;
    for (;;) {
      used[static_cast<std::size_t>(e)] = 1;
      v = other_end(e, v);
      c.vertices.push_back(v);
      if (out.vertex_class[static_cast<std::size_t>(v)] != Vertex_class::curve) break;
      int next = -1;
      for (int f : at[static_cast<std::size_t>(v)]) if (!used[static_cast<std::size_t>(f)]) next = f;
      if (next < 0) break;  // back at the start of a closed loop
      e = next;
    }
    c.closed = c.vertices.front() == c.vertices.back() &&
               out.vertex_class[static_cast<std::size_t>(c.vertices.front())] == Vertex_class::curve;
    const int id = static_cast<int>(out.curves.size());
    for (std::size_t i = 0; i < c.vertices.size(); ++i) {
      const std::size_t u = static_cast<std::size_t>(c.vertices[i]);
      if (out.vertex_class[u] == Vertex_class::curve) out.vertex_curve[u] = id;
    }
    if (c.closed) ++report.closed_curves;
    out.curves.push_back(std::move(c));
  };
  for (std::size_t v = 0; v < nv; ++v)
    if (out.vertex_class[v] == Vertex_class::fixed)
      for (int e : at[v]) if (!used[static_cast<std::size_t>(e)]) walk(static_cast<Index>(v), e);
  for (std::size_t v = 0; v < nv; ++v)  // loops without a fixed vertex
    if (out.vertex_class[v] == Vertex_class::curve)
      for (int e : at[v]) if (!used[static_cast<std::size_t>(e)]) walk(static_cast<Index>(v), e);
  report.curves = out.curves.size();
}

void Boundary_decomposer::run(Boundary_data& out, Decomposition_report& report) {
  out = Boundary_data();
  quad_of_dart_.clear(); quad_dart_.clear(); edges_.clear();
  quad_of_dart_.reserve(mesh_.number_of_hexes() / 2 + 16);
  collect_quads(out, report);
  find_box_sides(out);
  collect_edges(out);
  build_patches(out, report);
  classify_vertices(out, report);
  trace_curves(out, report);
  report.fixed = out.count(Vertex_class::fixed);
  report.curve = out.count(Vertex_class::curve);
  report.surface = out.count(Vertex_class::surface);
  report.interior = out.count(Vertex_class::interior);
}

} // namespace internal

Decomposition_report decompose_boundary(const Segmented_hex_mesh& mesh, Boundary_data& boundary,
                                        const Decomposition_options& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Decomposition_report report;
  if (!(options.box_tolerance >= 0) || !(options.feature_angle >= 0) || options.feature_angle > 180) {
    report.status = Status::invalid_input;
    report.message = "decompose_boundary: box_tolerance must be >= 0 and feature_angle in [0, 180]";
    return report;
  }
  try {
    internal::Boundary_decomposer(mesh, options).run(boundary, report);
  } catch (const Input_error& e) {
    boundary = Boundary_data();
    report = Decomposition_report();
    report.status = Status::invalid_input;
    report.message = e.what();
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

} // namespace hexflow
