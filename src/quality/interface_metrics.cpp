// Interface measures (interface_metrics.h): distance of the boundary
// vertices of a mesh to a reference boundary (exact point-triangle
// distances through a bounding volume hierarchy of the reference quads, one
// per material pair) and dihedral angles between neighbouring quads of one
// patch.

#include <hexflow/interface_metrics.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>

namespace hexflow {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr double pi = 3.14159265358979323846;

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
inline double squared_length(const Point_3d& a) { return dot(a, a); }
inline bool is_finite(const Point_3d& a) { return std::isfinite(a[0] + a[1] + a[2]); }

// Neumaier-compensated sum (means over millions of terms).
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

// Squared distance from p to the segment [a, b] (a point when a == b).
double squared_distance_to_segment(const Point_3d& p, const Point_3d& a, const Point_3d& b) {
  const Point_3d ab = b - a, ap = p - a;
  const double l2 = squared_length(ab);
  if (!(l2 > 0)) return squared_length(ap);
  const double t = std::min(1.0, std::max(0.0, dot(ap, ab) / l2));
  return squared_length(p - (a + t * ab));
}

// Squared distance from p to the closest point of the triangle (a, b, c):
// the Voronoi-region walk of Ericson, Real-Time Collision Detection 5.1.5.
// A degenerate triangle (zero normal) is the union of its edges.
double squared_distance_to_triangle(const Point_3d& p, const Point_3d& a, const Point_3d& b, const Point_3d& c) {
  const Point_3d ab = b - a, ac = c - a, ap = p - a;
  const Point_3d n = cross(ab, ac);
  if (n[0] == 0 && n[1] == 0 && n[2] == 0) {
    return std::min({squared_distance_to_segment(p, a, b), squared_distance_to_segment(p, b, c),
                     squared_distance_to_segment(p, c, a)});
  }
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return squared_length(ap);  // vertex a
  const Point_3d bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return squared_length(bp);  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return squared_length(p - (a + (d1 / (d1 - d3)) * ab));  // edge ab
  const Point_3d cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return squared_length(cp);  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return squared_length(p - (a + (d2 / (d2 - d6)) * ac));  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)  // edge bc
    return squared_length(p - (b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b)));
  const double sum = va + vb + vc;
  if (!(sum > 0))  // rounding on a nearly degenerate triangle: its edges
    return std::min({squared_distance_to_segment(p, a, b), squared_distance_to_segment(p, b, c),
                     squared_distance_to_segment(p, c, a)});
  // Inside the face: the projection onto the plane.
  const double v = vb / sum, w = vc / sum;
  return squared_length(p - (a + v * ab + w * ac));
}

// A reference quad as the four triangles (x_j, x_{j+1}, c) around its centroid.
struct Quad_prim {
  std::array<Point_3d, 4> x;
  Point_3d c;
};

double squared_distance_to_quad(const Point_3d& p, const Quad_prim& q) {
  double best = infinity;
  for (int j = 0; j < 4; ++j) best = std::min(best, squared_distance_to_triangle(p, q.x[j], q.x[(j + 1) % 4], q.c));
  return best;
}

struct Box {
  Point_3d lo{{infinity, infinity, infinity}}, hi{{-infinity, -infinity, -infinity}};
  void add(const Point_3d& p) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  void add(const Box& b) {
    add(b.lo);
    add(b.hi);
  }
  double squared_distance(const Point_3d& p) const {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      const double e = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0.0);
      d += e * e;
    }
    return d;
  }
};

// A bounding volume hierarchy over quads: median split of the centroids on
// the longest axis, leaves of at most `leaf_size` quads.
class Quad_bvh {
public:
  explicit Quad_bvh(std::vector<Quad_prim> prims) : prims_(std::move(prims)) {
    if (prims_.empty()) return;
    nodes_.reserve(2 * prims_.size() / leaf_size + 2);
    std::vector<Box> boxes(prims_.size());
    for (std::size_t i = 0; i < prims_.size(); ++i)
      for (const Point_3d& x : prims_[i].x) boxes[i].add(x);
    std::vector<std::uint32_t> order(prims_.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
    build(order, boxes);
    std::vector<Quad_prim> sorted;
    sorted.reserve(prims_.size());
    for (std::uint32_t i : order) sorted.push_back(prims_[i]);
    prims_.swap(sorted);
  }

  bool empty() const { return prims_.empty(); }

  // Lowers `best` (a squared distance) to the squared distance from p to
  // the nearest quad if that is smaller.
  void nearest(const Point_3d& p, double& best) const {
    if (nodes_.empty()) return;
    std::uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (n.box.squared_distance(p) >= best) continue;
      if (n.count > 0) {
        for (std::uint32_t i = n.first; i < n.first + n.count; ++i) best = std::min(best, squared_distance_to_quad(p, prims_[i]));
        continue;
      }
      const std::uint32_t l = n.first, r = n.first + 1;  // children are adjacent
      const double dl = nodes_[l].box.squared_distance(p), dr = nodes_[r].box.squared_distance(p);
      // Push the farther child first so that the nearer one is visited first.
      if (dl <= dr) {
        if (dr < best) stack[top++] = r;
        if (dl < best) stack[top++] = l;
      } else {
        if (dl < best) stack[top++] = l;
        if (dr < best) stack[top++] = r;
      }
    }
  }

private:
  static constexpr std::uint32_t leaf_size = 4;
  struct Node {
    Box box;
    std::uint32_t first = 0;  ///< leaf: first primitive; inner: index of the left child (right = left + 1)
    std::uint32_t count = 0;  ///< primitives in a leaf, 0 for an inner node
  };

  void build(std::vector<std::uint32_t>& order, const std::vector<Box>& boxes) {
    struct Task {
      std::uint32_t node, begin, end;
    };
    nodes_.push_back(Node());
    std::vector<Task> tasks{{0, 0, static_cast<std::uint32_t>(order.size())}};
    while (!tasks.empty()) {
      const Task t = tasks.back();
      tasks.pop_back();
      Box box, centres;
      for (std::uint32_t i = t.begin; i < t.end; ++i) {
        box.add(boxes[order[i]]);
        centres.add(prims_[order[i]].c);
      }
      nodes_[t.node].box = box;
      if (t.end - t.begin <= leaf_size) {
        nodes_[t.node].first = t.begin;
        nodes_[t.node].count = t.end - t.begin;
        continue;
      }
      int axis = 0;
      for (int k = 1; k < 3; ++k)
        if (centres.hi[k] - centres.lo[k] > centres.hi[axis] - centres.lo[axis]) axis = k;
      const std::uint32_t mid = t.begin + (t.end - t.begin) / 2;
      std::nth_element(order.begin() + t.begin, order.begin() + mid, order.begin() + t.end,
                       [&](std::uint32_t a, std::uint32_t b) { return prims_[a].c[axis] < prims_[b].c[axis]; });
      const std::uint32_t left = static_cast<std::uint32_t>(nodes_.size());
      nodes_.push_back(Node());
      nodes_.push_back(Node());
      nodes_[t.node].first = left;
      nodes_[t.node].count = 0;
      tasks.push_back({left, t.begin, mid});
      tasks.push_back({left + 1, mid, t.end});
    }
  }

  std::vector<Quad_prim> prims_;
  std::vector<Node> nodes_;
};

using Material_pair = std::pair<int, int>;

Quad_prim make_prim(const std::vector<Point_3d>& points, const Boundary_quad& q) {
  Quad_prim r;
  for (int j = 0; j < 4; ++j) r.x[j] = points[static_cast<std::size_t>(q.vertices[j])];
  r.c = 0.25 * (((r.x[0] + r.x[1]) + r.x[2]) + r.x[3]);
  return r;
}

// Checks the quads of `b` against `mesh`; an empty string when they are fine.
std::string check_boundary(const char* what, const Hex_mesh_data& mesh, const Boundary_data& b, bool classes) {
  const Index nv = static_cast<Index>(mesh.points.size());
  if (classes && b.vertex_class.size() != mesh.points.size())
    return std::string(what) + ": vertex_class has " + std::to_string(b.vertex_class.size()) + " entries for " +
           std::to_string(mesh.points.size()) + " vertices";
  for (std::size_t i = 0; i < b.quads.size(); ++i) {
    const Boundary_quad& q = b.quads[i];
    for (Index v : q.vertices)
      if (v < 0 || v >= nv) return std::string(what) + ": quad " + std::to_string(i) + " names vertex " + std::to_string(v);
    if (q.patch < 0 || q.patch >= static_cast<int>(b.patches.size()))
      return std::string(what) + ": quad " + std::to_string(i) + " has patch " + std::to_string(q.patch);
  }
  return {};
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

} // namespace

Interface_distance_report interface_distance(const Hex_mesh_data& reference, const Boundary_data& reference_boundary,
                                             const Hex_mesh_data& mesh, const Boundary_data& boundary,
                                             const Interface_distance_parameters& p) {
  const auto t0 = std::chrono::steady_clock::now();
  Interface_distance_report r;
  auto refuse = [&](const std::string& m) {
    r.status = Status::invalid_input;
    r.message = "interface_distance: " + m;
    r.seconds = seconds_since(t0);
    return r;
  };
  std::string bad = check_boundary("reference", reference, reference_boundary, false);
  if (bad.empty()) bad = check_boundary("mesh", mesh, boundary, true);
  if (!bad.empty()) return refuse(bad);
  if (reference.hexes.empty()) return refuse("the reference has no hexes");
  if (reference_boundary.quads.empty()) return refuse("the reference has no boundary quads");

  // Mean hex edge length of the reference (12 edges per hex).
  static const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                   {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const Index nr = static_cast<Index>(reference.points.size());
  Sum edge_sum;
  for (std::size_t h = 0; h < reference.hexes.size(); ++h) {
    const Hex& hex = reference.hexes[h];
    for (Index v : hex)
      if (v < 0 || v >= nr) return refuse("reference hex " + std::to_string(h) + " names vertex " + std::to_string(v));
    for (const auto& e : edges)
      edge_sum.add(std::sqrt(squared_length(reference.points[static_cast<std::size_t>(hex[e[1]])] -
                                            reference.points[static_cast<std::size_t>(hex[e[0]])])));
  }
  r.reference_edge_length = edge_sum.value() / (12.0 * static_cast<double>(reference.hexes.size()));
  if (!std::isfinite(r.reference_edge_length)) return refuse("a reference coordinate is not finite");

  // The reference quads, grouped by material pair.
  const std::size_t nq = reference_boundary.quads.size();
  r.reference_quads = nq;
  auto pair_of = [](const Boundary_data& b, const Boundary_quad& q) {
    const Patch& patch = b.patches[static_cast<std::size_t>(q.patch)];
    return Material_pair(patch.material, patch.other_material);
  };
  std::map<Material_pair, std::vector<Quad_prim>> groups;
  std::vector<Quad_prim> all;
  for (const Boundary_quad& q : reference_boundary.quads) {
    Quad_prim prim = make_prim(reference.points, q);
    if (!is_finite(prim.c)) return refuse("a reference coordinate is not finite");
    if (p.same_material_pair) groups[pair_of(reference_boundary, q)].push_back(prim);
    else all.push_back(prim);
  }
  std::map<Material_pair, Quad_bvh> trees;
  for (auto& g : groups) trees.emplace(g.first, Quad_bvh(std::move(g.second)));
  groups.clear();
  std::unique_ptr<Quad_bvh> whole;  // all reference quads: built when first needed
  auto whole_tree = [&]() -> const Quad_bvh& {
    if (!whole) {
      if (all.empty())
        for (const Boundary_quad& q : reference_boundary.quads) all.push_back(make_prim(reference.points, q));
      whole.reset(new Quad_bvh(std::move(all)));
    }
    return *whole;
  };

  // The quads of `mesh` incident to each vertex (compressed rows).
  const std::size_t nv = mesh.points.size();
  std::vector<std::uint32_t> start(nv + 1, 0), incident;
  if (p.same_material_pair) {
    for (const Boundary_quad& q : boundary.quads)
      for (Index v : q.vertices) ++start[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    incident.resize(start[nv]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < boundary.quads.size(); ++i)
      for (Index v : boundary.quads[i].vertices) incident[fill[static_cast<std::size_t>(v)]++] = static_cast<std::uint32_t>(i);
  }

  if (p.vertex_distances) p.vertex_distances->assign(nv, 0.0);
  for (std::size_t v = 0; v < nv; ++v)
    if (boundary.vertex_class[v] != Vertex_class::interior && !is_finite(mesh.points[v]))
      return refuse("mesh vertex " + std::to_string(v) + " has a non-finite coordinate");
  if (!p.same_material_pair) whole_tree();
  // The squared distances, in parallel (each vertex writes its own slot; the
  // trees are only read). A vertex whose material pairs have no reference
  // quads is searched in the whole reference afterwards (that tree is built
  // on first use, so not under the threads).
  std::vector<double> best2(nv, infinity);
  std::vector<char> unmatched(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<Material_pair> pairs;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (boundary.vertex_class[v] == Vertex_class::interior) continue;
      const Point_3d& x = mesh.points[v];
      double best = infinity;
      if (p.same_material_pair) {
        pairs.clear();
        for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) pairs.push_back(pair_of(boundary, boundary.quads[incident[k]]));
        std::sort(pairs.begin(), pairs.end());
        pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
        bool matched = false;
        for (const Material_pair& mp : pairs) {
          const auto it = trees.find(mp);
          if (it == trees.end()) continue;
          matched = true;
          it->second.nearest(x, best);
        }
        if (!matched) unmatched[v] = 1;
      } else {
        whole->nearest(x, best);
      }
      best2[v] = best;
    }
  });
  Sum sum;  // in vertex order, as before the loop was parallel
  for (std::size_t v = 0; v < nv; ++v) {
    if (boundary.vertex_class[v] == Vertex_class::interior) continue;
    if (unmatched[v]) {
      ++r.unmatched;
      whole_tree().nearest(mesh.points[v], best2[v]);
    }
    const double d = std::sqrt(best2[v]);
    ++r.vertices;
    sum.add(d);
    if (d > r.max || r.max_vertex < 0) {
      r.max = d;
      r.max_vertex = static_cast<Index>(v);
    }
    if (p.vertex_distances) (*p.vertex_distances)[v] = d;
  }
  if (r.vertices > 0) r.mean = sum.value() / static_cast<double>(r.vertices);
  if (r.reference_edge_length > 0) {
    r.relative_max = r.max / r.reference_edge_length;
    r.relative_mean = r.mean / r.reference_edge_length;
  }
  r.seconds = seconds_since(t0);
  return r;
}

Dihedral_report patch_dihedral_angles(const Hex_mesh_data& mesh, const Boundary_data& boundary) {
  const auto t0 = std::chrono::steady_clock::now();
  Dihedral_report r;
  const std::string bad = check_boundary("patch_dihedral_angles", mesh, boundary, false);
  if (!bad.empty()) {
    r.status = Status::invalid_input;
    r.message = bad;
    r.seconds = seconds_since(t0);
    return r;
  }
  const std::size_t nq = boundary.quads.size();
  // Unit normals from the diagonals; zero when they vanish.
  std::vector<Point_3d> normal(nq);
  std::vector<double> area(nq, 0.0);
  for (std::size_t i = 0; i < nq; ++i) {
    const auto& q = boundary.quads[i].vertices;
    auto x = [&](int j) { return mesh.points[static_cast<std::size_t>(q[j])]; };
    const Point_3d n = cross(x(2) - x(0), x(3) - x(1));
    const double l = std::sqrt(squared_length(n));
    normal[i] = l > 0 && std::isfinite(l) ? (1.0 / l) * n : Point_3d{{0, 0, 0}};
    if (l > 0 && std::isfinite(l)) area[i] = 0.5 * l;
  }
  // Curve edges: consecutive vertices of every curve chain.
  using Edge = std::pair<Index, Index>;
  auto key = [](Index a, Index b) { return a < b ? Edge(a, b) : Edge(b, a); };
  std::vector<Edge> curve_edges;
  for (const Curve& c : boundary.curves)
    for (std::size_t k = 0; k + 1 < c.vertices.size(); ++k) curve_edges.push_back(key(c.vertices[k], c.vertices[k + 1]));
  std::sort(curve_edges.begin(), curve_edges.end());
  // Every quad edge with its quad, sorted by edge.
  struct Quad_edge {
    Edge e;
    std::uint32_t quad;
    bool operator<(const Quad_edge& o) const { return e < o.e || (e == o.e && quad < o.quad); }
  };
  std::vector<Quad_edge> qe;
  qe.reserve(4 * nq);
  for (std::size_t i = 0; i < nq; ++i) {
    const auto& q = boundary.quads[i].vertices;
    for (int j = 0; j < 4; ++j) qe.push_back({key(q[j], q[(j + 1) % 4]), static_cast<std::uint32_t>(i)});
  }
  std::sort(qe.begin(), qe.end());

  r.patch_mean.assign(boundary.patches.size(), 0.0);
  r.patch_count.assign(boundary.patches.size(), 0);
  std::vector<Sum> patch_sum(boundary.patches.size()), patch_weighted(boundary.patches.size()),
      patch_weight(boundary.patches.size());
  Sum sum, weighted, weight;
  for (std::size_t k = 0; k < qe.size();) {
    std::size_t end = k + 1;
    while (end < qe.size() && qe[end].e == qe[k].e) ++end;
    if (end - k == 2) {
      const Boundary_quad& a = boundary.quads[qe[k].quad];
      const Boundary_quad& b = boundary.quads[qe[k + 1].quad];
      if (a.patch == b.patch && !std::binary_search(curve_edges.begin(), curve_edges.end(), qe[k].e)) {
        const Point_3d& na = normal[qe[k].quad];
        const Point_3d& nb = normal[qe[k + 1].quad];
        if (squared_length(na) == 0 || squared_length(nb) == 0) {
          ++r.degenerate;
        } else {
          // atan2(|a x b|, a . b): accurate near 0 and 180 degrees, where acos is not.
          const double angle = std::atan2(std::sqrt(squared_length(cross(na, nb))), dot(na, nb)) * (180.0 / pi);
          ++r.count;
          sum.add(angle);
          r.max = std::max(r.max, angle);
          const std::size_t patch = static_cast<std::size_t>(a.patch);
          ++r.patch_count[patch];
          patch_sum[patch].add(angle);
          const double w = area[qe[k].quad] + area[qe[k + 1].quad];
          weighted.add(w * angle);
          weight.add(w);
          patch_weighted[patch].add(w * angle);
          patch_weight[patch].add(w);
        }
      }
    }
    k = end;
  }
  if (r.count > 0) r.mean = sum.value() / static_cast<double>(r.count);
  for (std::size_t i = 0; i < r.patch_mean.size(); ++i)
    if (r.patch_count[i] > 0) r.patch_mean[i] = patch_sum[i].value() / static_cast<double>(r.patch_count[i]);
  if (weight.value() > 0) r.area_weighted_mean = weighted.value() / weight.value();
  r.patch_area_weighted_mean.assign(boundary.patches.size(), 0.0);
  r.patch_area.assign(boundary.patches.size(), 0.0);
  for (std::size_t i = 0; i < r.patch_area.size(); ++i) {
    r.patch_area[i] = patch_weight[i].value();
    if (r.patch_area[i] > 0) r.patch_area_weighted_mean[i] = patch_weighted[i].value() / r.patch_area[i];
  }
  r.seconds = seconds_since(t0);
  return r;
}

} // namespace hexflow
