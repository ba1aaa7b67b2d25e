// Table 1/2 statistics of a quad surface: corner scaled Jacobians, area,
// enclosed volume per material.

#include <hexflow/fairing_report.h>
#include <hexflow/internal/json_writer.h>
#include <hexflow/quality.h>
#include <hexflow/surface_statistics.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace hexflow {
namespace {

const std::vector<double> bin_edges = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};

class Sum {  // Neumaier
public:
  void add(double x) {
    const double t = sum_ + x;
    comp_ += std::fabs(sum_) >= std::fabs(x) ? (sum_ - t) + x : (x - t) + sum_;
    sum_ = t;
  }
  double value() const { return sum_ + comp_; }

private:
  double sum_ = 0, comp_ = 0;
};

using P = Point_3d;
inline P sub(const P& a, const P& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
inline double dot(const P& a, const P& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline P cross(const P& a, const P& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}

/// 3 x the volume flux integral of x . n over the bilinear quad (x relative to `o`).
double flux3(const Quad_surface& s, const Boundary_quad& q, const P& o) {
  const P x0 = sub(s.points[q.vertices[0]], o), x1 = sub(s.points[q.vertices[1]], o),
          x2 = sub(s.points[q.vertices[2]], o), x3 = sub(s.points[q.vertices[3]], o);
  const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  double f = 0;
  for (double a : g)
    for (double b : g) {
      P x, xs, xt;
      for (int k = 0; k < 3; ++k) {
        x[k] = (1 - a) * (1 - b) * x0[k] + a * (1 - b) * x1[k] + a * b * x2[k] + (1 - a) * b * x3[k];
        xs[k] = (1 - b) * (x1[k] - x0[k]) + b * (x2[k] - x3[k]);
        xt[k] = (1 - a) * (x3[k] - x0[k]) + a * (x2[k] - x1[k]);
      }
      f += 0.25 * dot(x, cross(xs, xt));
    }
  return f;
}

P reference_point(const Quad_surface& s) {
  P lo{{HUGE_VAL, HUGE_VAL, HUGE_VAL}}, hi{{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  for (const Boundary_quad& q : s.quads)
    for (Index v : q.vertices)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], s.points[v][k]);
        hi[k] = std::max(hi[k], s.points[v][k]);
      }
  if (s.quads.empty()) return P{};
  return {{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])}};
}

std::set<int> materials_of(const Quad_surface& s) {
  std::set<int> ms;
  for (const Patch& p : s.patches) {
    if (p.material >= 0) ms.insert(p.material);
    if (p.other_material >= 0) ms.insert(p.other_material);
  }
  return ms;
}

// f(i) for every i < n, in parallel, into `out` (the sums over it are then
// formed in order: the same bits for any number of threads).
template <class F>
void per_quad(std::size_t n, std::vector<double>& out, F f) {
  out.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = f(i);
  });
}

std::map<int, double> volumes(const Quad_surface& s) {
  const P o = reference_point(s);
  std::map<int, Sum> sums;
  for (int m : materials_of(s)) sums[m];
  // Each patch's two sums, looked up once.
  std::vector<Sum*> inside(s.patches.size(), nullptr), outside(s.patches.size(), nullptr);
  for (std::size_t i = 0; i < s.patches.size(); ++i) {
    const Patch& p = s.patches[i];
    if (p.material >= 0) inside[i] = &sums[p.material];
    if (p.other_material >= 0 && p.other_material != p.material) outside[i] = &sums[p.other_material];
  }
  std::vector<double> flux;
  per_quad(s.quads.size(), flux, [&](std::size_t i) {
    const std::size_t p = static_cast<std::size_t>(s.quads[i].patch);
    return inside[p] || outside[p] ? flux3(s, s.quads[i], o) / 3.0 : 0.0;
  });
  for (std::size_t i = 0; i < s.quads.size(); ++i) {
    const std::size_t p = static_cast<std::size_t>(s.quads[i].patch);
    if (inside[p]) inside[p]->add(flux[i]);
    if (outside[p]) outside[p]->add(-flux[i]);
  }
  std::map<int, double> r;
  for (auto& kv : sums) r[kv.first] = kv.second.value();
  return r;
}

std::map<int, bool> closedness(const Quad_surface& s) {
  std::map<int, std::vector<std::pair<Index, Index>>> directed;
  for (int m : materials_of(s)) directed[m];
  for (const Boundary_quad& q : s.quads) {
    const Patch& p = s.patches[static_cast<std::size_t>(q.patch)];
    for (int j = 0; j < 4; ++j) {
      const Index a = q.vertices[j], b = q.vertices[(j + 1) % 4];
      if (p.material >= 0) directed[p.material].push_back({a, b});
      if (p.other_material >= 0 && p.other_material != p.material) directed[p.other_material].push_back({b, a});
    }
  }
  std::map<int, bool> r;
  for (auto& kv : directed) {
    std::vector<std::pair<Index, Index>>& e = kv.second;
    std::vector<std::pair<Index, Index>> rev(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) rev[i] = {e[i].second, e[i].first};
    std::sort(e.begin(), e.end());
    std::sort(rev.begin(), rev.end());
    r[kv.first] = !e.empty() && e == rev;
  }
  return r;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string pad(const std::string& s, std::size_t w, bool left = false) {
  if (s.size() >= w) return s;
  return left ? s + std::string(w - s.size(), ' ') : std::string(w - s.size(), ' ') + s;
}

/// Quads with two or more curve edges (edges with other than two quads, or
/// whose two quads lie in different patches).
std::size_t count_quad_doublets(const Quad_surface& s) {
  struct Entry {
    Index a, b;
    int patch;
    std::size_t quad;
  };
  std::vector<Entry> e;
  e.reserve(4 * s.quads.size());
  for (std::size_t i = 0; i < s.quads.size(); ++i)
    for (int k = 0; k < 4; ++k) {
      const Index a = s.quads[i].vertices[k], b = s.quads[i].vertices[(k + 1) % 4];
      e.push_back({std::min(a, b), std::max(a, b), s.quads[i].patch, i});
    }
  std::sort(e.begin(), e.end(), [](const Entry& x, const Entry& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.quad < y.quad;
  });
  std::vector<unsigned char> curve_edges(s.quads.size(), 0);
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i + 1;
    while (j < e.size() && e[j].a == e[i].a && e[j].b == e[i].b) ++j;
    const bool curve = j - i != 2 || e[i].patch != e[i + 1].patch;
    if (curve)
      for (std::size_t k = i; k < j; ++k) curve_edges[e[k].quad] = static_cast<unsigned char>(curve_edges[e[k].quad] + 1);
    i = j;
  }
  return static_cast<std::size_t>(std::count_if(curve_edges.begin(), curve_edges.end(), [](unsigned char c) { return c >= 2; }));
}

void write_statistics(internal::Json_writer& w, const Surface_statistics& s) {
  w.begin_object();
  w.member("vertices", s.vertices);
  w.member("quads", s.quads);
  w.key("scaled_jacobian").begin_object();
  w.member("min", s.jacobian.min).member("max", s.jacobian.max).member("mean", s.jacobian.mean);
  w.end_object();
  w.member("corners", s.jacobian.corners);
  w.member("negative_corners", s.jacobian.negative);
  w.member("quad_doublets", s.quad_doublets);
  w.key("bins").begin_object();
  w.key("edges").array(s.jacobian.fine_bins.edges);
  w.key("counts").array(s.jacobian.fine_bins.counts);
  w.end_object();
  w.member("area", s.area);
  w.member("volume", s.volume);
  w.member("closed", s.closed);
  w.key("volume_by_material").begin_object();
  for (const auto& kv : s.volume_by_material) w.member(std::to_string(kv.first), kv.second);
  w.end_object();
  w.end_object();
}

} // namespace

double surface_area(const Quad_surface& s) {
  std::vector<double> area;
  per_quad(s.quads.size(), area, [&](std::size_t i) {
    const auto& p = s.points;
    const auto& v = s.quads[i].vertices;
    return quad_area(p[v[0]], p[v[1]], p[v[2]], p[v[3]]);
  });
  Sum a;
  for (double x : area) a.add(x);
  return a.value();
}

std::map<int, double> enclosed_volumes(const Quad_surface& s) { return volumes(s); }

Surface_statistics compute_surface_statistics(const Quad_surface& s) {
  Surface_statistics r;
  r.quads = s.quads.size();
  std::vector<char> on(s.points.size(), 0);
  for (const Boundary_quad& q : s.quads)
    for (Index v : q.vertices) on[static_cast<std::size_t>(v)] = 1;
  r.vertices = static_cast<std::size_t>(std::count(on.begin(), on.end(), 1));

  const std::vector<Quad_corners> qc = quad_corner_metrics(s.points, s.quads);
  std::vector<double> values;
  values.reserve(4 * qc.size());
  Jacobian_statistics& j = r.jacobian;
  j.min = qc.empty() ? 0 : std::numeric_limits<double>::infinity();
  j.max = qc.empty() ? 0 : -std::numeric_limits<double>::infinity();
  Sum mean;
  for (const Quad_corners& c : qc) {
    double element_min = HUGE_VAL;
    for (double v : c.scaled_jacobian) {
      values.push_back(v);
      j.min = std::min(j.min, v);
      j.max = std::max(j.max, v);
      mean.add(v);
      element_min = std::min(element_min, v);
    }
    if (element_min < 0) ++j.elements_with_negative_corner;
  }
  j.corners = values.size();
  j.mean = values.empty() ? 0 : mean.value() / static_cast<double>(values.size());
  j.fine_bins = histogram(values, bin_edges);
  j.bins = j.fine_bins;
  j.negative = j.fine_bins.negative;

  r.quad_doublets = count_quad_doublets(s);
  r.area = surface_area(s);
  r.volume_by_material = volumes(s);
  r.closed_by_material = closedness(s);
  Sum vol;
  r.closed = !r.closed_by_material.empty();
  for (const auto& kv : r.volume_by_material) vol.add(kv.second);
  for (const auto& kv : r.closed_by_material) r.closed = r.closed && kv.second;
  r.volume = vol.value();
  return r;
}

std::string to_text(const std::vector<std::pair<std::string, Surface_statistics>>& rows, int reference) {
  std::string out = pad("Mesh", 14, true) + pad("Worst", 9) + pad("Best", 9) + pad("Negative", 10) + pad("Doublets", 10);
  for (int b = 0; b < 5; ++b) out += pad(fmt("%.1f", 0.2 * b) + "-" + fmt("%.1f", 0.2 * (b + 1)), 10);
  out += pad("Area", 15) + pad("Volume", 15) + "\n";
  const double ref = reference >= 0 && static_cast<std::size_t>(reference) < rows.size()
                         ? rows[static_cast<std::size_t>(reference)].second.volume
                         : 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Surface_statistics& s = rows[i].second;
    out += pad(rows[i].first, 14, true) + pad(fmt("%.4f", s.jacobian.min), 9) + pad(fmt("%.4f", s.jacobian.max), 9) +
           pad(std::to_string(s.jacobian.negative), 10) + pad(std::to_string(s.quad_doublets), 10);
    for (std::size_t c : s.jacobian.fine_bins.counts) out += pad(std::to_string(c), 10);
    out += pad(fmt("%.7g", s.area), 15);
    if (s.closed) {
      out += pad(fmt("%.7g", s.volume), 15);
      if (reference >= 0 && static_cast<int>(i) != reference && ref != 0)
        out += " (" + fmt("%+.2f", 100.0 * (s.volume - ref) / ref) + "%)";
    } else {
      out += pad("(open)", 15);
    }
    out += "\n";
  }
  return out;
}

std::string to_json(const Surface_statistics& s, int indent) {
  internal::Json_writer w(indent);
  write_statistics(w, s);
  return w.str();
}

std::string to_json(const Fairing_report& r, int indent) {
  internal::Json_writer w(indent);
  w.begin_object();
  w.member("operation", r.operation);
  w.member("status", to_string(r.status));
  w.member("message", r.message);
  w.member("flow_steps", r.flow_steps);
  w.member("curve_steps", r.curve_steps);
  w.member("regularization_iterations", r.regularization_iterations);
  w.member("regularization_passes", r.regularization_passes);
  w.key("seconds").begin_object();
  w.member("total", r.seconds).member("regularization", r.seconds_regularization);
  w.member("curves", r.seconds_curves).member("flow", r.seconds_flow).member("statistics", r.seconds_statistics);
  w.end_object();
  w.key("before");
  write_statistics(w, r.before);
  w.key("regularized");
  write_statistics(w, r.regularized);
  w.key("after");
  write_statistics(w, r.after);
  w.member("max_displacement", r.max_displacement);
  w.key("moves").begin_object();
  w.member("applied", r.moves).member("shortened", r.shortened_moves).member("refused", r.refused_moves);
  w.member("clamped", r.clamped_moves).member("outliers_refused", r.outlier_moves);
  w.member("willmore_limited", r.willmore_limited_moves);
  w.member("quad_guard_shortened", r.quad_shortened_moves).member("quad_guard_refused", r.quad_refused_moves);
  w.member("flow_quad_guard_shortened", r.flow_quad_shortened_moves)
      .member("flow_quad_guard_refused", r.flow_quad_refused_moves)
      .member("doublet_guard_shortened", r.doublet_shortened_moves)
      .member("doublet_guard_refused", r.doublet_refused_moves)
      .member("quad_guard_certified", r.quad_certified_moves)
      .member("hex_guard_certified", r.hex_certified_moves);
  w.end_object();
  w.key("fits").begin_object();
  w.member("second_ring", r.wider_ring_fits).member("planar", r.planar_fits);
  w.end_object();
  w.key("area_history").array(r.area_history);
  w.key("volume_history").array(r.volume_history);
  w.key("material_volume_change_history").array(r.material_volume_change_history);
  w.end_object();
  return w.str();
}

} // namespace hexflow
