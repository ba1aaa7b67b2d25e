// Quality statistics of a segmented hex mesh in the form of the paper's
// Tables 1-3, whole mesh and per material (with the same rules as hexeval).

#include <hexflow/quality.h>
#include <hexflow/statistics.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace hexflow {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// Table 3's bins for hex corners, Table 1/2's for quads and as fine bins.
const std::vector<double> hex_edges = {0.0, 0.2, 0.6, 1.0};
const std::vector<double> fine_edges = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};

// Neumaier-compensated sum: means and volumes of millions of terms stay
// within a few ulps of the exact sum.
class Sum {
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

Histogram empty_histogram(const std::vector<double>& edges) {
  assert(edges.size() >= 2);
  Histogram h;
  h.edges = edges;
  h.counts.assign(edges.size() - 1, 0);
  return h;
}

void count(Histogram& h, double v) {
  if (v < 0) ++h.negative;
  const std::size_t last = h.counts.size() - 1;
  for (std::size_t k = 0; k < last; ++k)
    if (v >= h.edges[k] && v < h.edges[k + 1]) {
      ++h.counts[k];
      return;
    }
  if (v >= h.edges[last] && v <= h.edges[last + 1] + 1e-12) ++h.counts[last];
}

// Accumulates the corners of elements into Jacobian_statistics.
class Jacobian_accumulator {
public:
  explicit Jacobian_accumulator(const std::vector<double>& bin_edges) {
    s_.bins = empty_histogram(bin_edges);
    s_.fine_bins = empty_histogram(fine_edges);
    s_.min = infinity;
    s_.max = -infinity;
    s_.condition_min = infinity;
    s_.condition_max = -infinity;
  }

  void add(const Hex_corners& c) { add(c.scaled_jacobian, c.condition.data()); }
  void add(const Quad_corners& c) { add(c.scaled_jacobian, nullptr); }

  Jacobian_statistics result() const {
    Jacobian_statistics r = s_;
    if (r.corners == 0) {
      r.min = r.max = r.mean = 0;
    } else {
      r.mean = sum_.value() / static_cast<double>(r.corners);
    }
    if (!has_condition_ || r.corners == 0) r.condition_min = r.condition_max = 0;  // quads, or nothing
    return r;
  }

private:
  // One element's corners; `condition` is null for quads.
  template <std::size_t N>
  void add(const std::array<double, N>& scaled, const double* condition) {
    double element_min = infinity;
    for (std::size_t i = 0; i < N; ++i) {
      const double v = scaled[i];
      element_min = std::min(element_min, v);
      s_.min = std::min(s_.min, v);
      s_.max = std::max(s_.max, v);
      sum_.add(v);
      if (v < 0) ++s_.negative;
      count(s_.bins, v);
      count(s_.fine_bins, v);
      if (condition) {
        const double c = condition[i];
        if (std::isfinite(c)) s_.condition_min = std::min(s_.condition_min, c);
        s_.condition_max = std::max(s_.condition_max, c);
      }
    }
    s_.corners += N;
    if (element_min < 0) ++s_.elements_with_negative_corner;
    has_condition_ = has_condition_ || condition != nullptr;
  }

  Jacobian_statistics s_;
  Sum sum_;
  bool has_condition_ = false;
};

} // namespace

Histogram histogram(const std::vector<double>& values, const std::vector<double>& edges) {
  Histogram h = empty_histogram(edges);
  for (double v : values) count(h, v);
  return h;
}

Mesh_statistics compute_statistics(const Hex_mesh_data& mesh, const Boundary_data& boundary) {
  assert(mesh.materials.size() == mesh.hexes.size());
  Mesh_statistics s;
  s.hexes = mesh.hexes.size();

  std::vector<char> used(mesh.points.size(), 0);
  for (const Hex& h : mesh.hexes)
    for (Index v : h) used[v] = 1;
  s.vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));

  s.materials = mesh.materials;
  std::sort(s.materials.begin(), s.materials.end());
  s.materials.erase(std::unique(s.materials.begin(), s.materials.end()), s.materials.end());
  const auto material_index = [&](int m) {
    return static_cast<std::size_t>(std::lower_bound(s.materials.begin(), s.materials.end(), m) -
                                    s.materials.begin());
  };
  const std::size_t nm = s.materials.size();

  // Hexahedra.
  Jacobian_accumulator hex_all(hex_edges);
  std::vector<Jacobian_accumulator> hex_by(nm, Jacobian_accumulator(hex_edges));
  std::vector<Sum> volume_by(nm);
  std::vector<std::size_t> hexes_by(nm, 0);
  Sum volume;
  // The corner metrics and volumes in parallel, a chunk at a time; the sums
  // are then taken in hex order (the same figures for any number of threads).
  struct Hex_values {
    Hex_corners c;
    double volume;
  };
  const std::size_t nh = mesh.hexes.size();
  constexpr std::size_t chunk = std::size_t(1) << 15;
  std::vector<Hex_values> values(std::min(nh, chunk));
  for (std::size_t first = 0; first < nh; first += chunk) {
    const std::size_t last = std::min(nh, first + chunk);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(first, last, 256), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t h = r.begin(); h != r.end(); ++h) {
        const std::array<Point_3d, 8> x = hex_points(mesh, static_cast<Index>(h));
        values[h - first] = {hex_corner_metrics(x), hex_volume(x)};
      }
    });
    for (std::size_t h = first; h < last; ++h) {
      const Hex_values& hv = values[h - first];
      const std::size_t m = material_index(mesh.materials[h]);
      hex_all.add(hv.c);
      hex_by[m].add(hv.c);
      volume.add(hv.volume);
      volume_by[m].add(hv.volume);
      ++hexes_by[m];
    }
  }
  s.hex = hex_all.result();
  s.volume = volume.value();

  // Boundary quads: each counts for the material on either side.
  const std::vector<Quad_corners> qc = quad_corner_metrics(mesh.points, boundary.quads);
  Jacobian_accumulator quad_all(fine_edges);
  std::vector<Jacobian_accumulator> quad_by(nm, Jacobian_accumulator(fine_edges));
  std::vector<Sum> area_by(nm);
  std::vector<std::size_t> quads_by(nm, 0);
  Sum area;
  for (std::size_t i = 0; i < boundary.quads.size(); ++i) {
    const Boundary_quad& q = boundary.quads[i];
    const auto& p = mesh.points;
    const double a = quad_area(p[q.vertices[0]], p[q.vertices[1]], p[q.vertices[2]], p[q.vertices[3]]);
    quad_all.add(qc[i]);
    area.add(a);
    assert(q.hex >= 0 && static_cast<std::size_t>(q.hex) < mesh.hexes.size());
    const std::size_t m0 = material_index(mesh.materials[q.hex]);
    std::size_t m1 = m0;
    if (q.other_hex >= 0) {
      assert(static_cast<std::size_t>(q.other_hex) < mesh.hexes.size());
      m1 = material_index(mesh.materials[q.other_hex]);
    }
    for (std::size_t m : {m0, m1}) {
      quad_by[m].add(qc[i]);
      area_by[m].add(a);
      ++quads_by[m];
      if (m1 == m0) break;
    }
  }
  s.quad = quad_all.result();
  s.boundary_area = area.value();
  s.boundary_quads = boundary.quads.size();

  s.patches = boundary.patches.size();
  s.curves = boundary.curves.size();
  s.fixed_vertices = boundary.count(Vertex_class::fixed);
  s.curve_vertices = boundary.count(Vertex_class::curve);
  s.surface_vertices = boundary.count(Vertex_class::surface);
  s.interior_vertices = boundary.count(Vertex_class::interior);

  s.per_material.resize(nm);
  for (std::size_t m = 0; m < nm; ++m) {
    Material_statistics& r = s.per_material[m];
    r.material = s.materials[m];
    r.hexes = hexes_by[m];
    r.hex = hex_by[m].result();
    r.volume = volume_by[m].value();
    r.boundary_quads = quads_by[m];
    r.quad = quad_by[m].result();
    r.boundary_area = area_by[m].value();
    s.volume_by_material[r.material] = r.volume;
  }
  return s;
}

} // namespace hexflow
