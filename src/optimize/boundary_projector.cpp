// Projection of sliding boundary vertices onto the reference interface.

#include <hexflow/internal/Boundary_projector.h>

#include "vec3.h"

#include <algorithm>
#include <limits>

namespace hexflow {
namespace internal {

using namespace opt;

namespace {

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5). Every result is a + s (b - a) + t (c - a) in one of its
// forms, so a coordinate shared by a, b and c is reproduced exactly.
Point_3d closest_on_triangle(const Point_3d& p, const Point_3d& a, const Point_3d& b, const Point_3d& c) {
  const Point_3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Point_3d bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return a + v * ab;
  }
  const Point_3d cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return b + w * (c - b);
  }
  const double denom = va + vb + vc;
  if (!(denom > 0)) return a;  // degenerate triangle
  const double v = vb / denom, w = vc / denom;
  return a + (v * ab + w * ac);
}

// Closest point of segment (a, b) to p.
Point_3d closest_on_segment(const Point_3d& p, const Point_3d& a, const Point_3d& b) {
  const Point_3d ab = b - a;
  const double l2 = dot(ab, ab);
  if (!(l2 > 0)) return a;
  double t = dot(p - a, ab) / l2;
  t = std::min(1.0, std::max(0.0, t));
  if (t == 0) return a;
  if (t == 1) return b;
  return a + t * ab;
}

// Midpoint exact in every coordinate where a and b agree.
Point_3d midpoint(const Point_3d& a, const Point_3d& b) {
  return {{0.5 * a[0] + 0.5 * b[0], 0.5 * a[1] + 0.5 * b[1], 0.5 * a[2] + 0.5 * b[2]}};
}

} // namespace

std::string Boundary_projector::check(const Boundary_data& b, std::size_t n) {
  const Index nv = static_cast<Index>(n);
  if (b.vertex_class.size() != n) return "boundary: vertex_class has " + std::to_string(b.vertex_class.size()) +
                                         " entries for " + std::to_string(n) + " vertices";
  if (b.vertex_patch.size() != n) return "boundary: vertex_patch has the wrong size";
  if (b.vertex_curve.size() != n) return "boundary: vertex_curve has the wrong size";
  std::vector<char> has_quad(n, 0);
  for (std::size_t q = 0; q < b.quads.size(); ++q) {
    const Boundary_quad& bq = b.quads[q];
    if (bq.patch < 0 || static_cast<std::size_t>(bq.patch) >= b.patches.size())
      return "boundary quad " + std::to_string(q) + ": patch index out of range";
    for (Index v : bq.vertices) {
      if (v < 0 || v >= nv) return "boundary quad " + std::to_string(q) + ": vertex index out of range";
      if (b.vertex_class[v] == Vertex_class::surface && b.vertex_patch[v] == bq.patch) has_quad[v] = 1;
    }
  }
  std::vector<int> seen(n, 0);
  for (std::size_t c = 0; c < b.curves.size(); ++c)
    for (Index v : b.curves[c].vertices) {
      if (v < 0 || v >= nv) return "curve " + std::to_string(c) + ": vertex index out of range";
      if (b.vertex_curve[v] == static_cast<int>(c)) seen[v] = 1;
    }
  for (Index v = 0; v < nv; ++v) {
    const Vertex_class k = b.vertex_class[v];
    if (static_cast<int>(k) > 3) return "vertex " + std::to_string(v) + ": unknown vertex class";
    if (k == Vertex_class::surface) {
      const int p = b.vertex_patch[v];
      if (p < 0 || static_cast<std::size_t>(p) >= b.patches.size())
        return "vertex " + std::to_string(v) + ": surface vertex with patch index out of range";
      if (!has_quad[v]) return "vertex " + std::to_string(v) + ": surface vertex on no quad of its patch";
    } else if (k == Vertex_class::curve) {
      const int c = b.vertex_curve[v];
      if (c < 0 || static_cast<std::size_t>(c) >= b.curves.size())
        return "vertex " + std::to_string(v) + ": curve vertex with curve index out of range";
      if (!seen[v]) return "vertex " + std::to_string(v) + ": curve vertex not on its curve";
      const Curve& cv = b.curves[c];
      if (cv.vertices.size() < 2) return "curve " + std::to_string(c) + ": fewer than two vertices";
      if (!cv.closed && (cv.vertices.front() == v || cv.vertices.back() == v))
        return "vertex " + std::to_string(v) + ": curve vertex at the end of an open curve";
    }
  }
  return std::string();
}

Boundary_projector::Boundary_projector(const Boundary_data& b, const std::vector<Point_3d>& reference)
    : boundary_(b), reference_(reference) {
  const std::size_t n = reference.size();
  vq_offset_.assign(n + 1, 0);
  for (const Boundary_quad& q : b.quads)
    for (Index v : q.vertices) ++vq_offset_[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < n; ++i) vq_offset_[i + 1] += vq_offset_[i];
  vq_.resize(vq_offset_[n]);
  std::vector<std::size_t> fill(vq_offset_.begin(), vq_offset_.end() - 1);
  for (std::size_t q = 0; q < b.quads.size(); ++q)
    for (Index v : b.quads[q].vertices) vq_[fill[static_cast<std::size_t>(v)]++] = static_cast<int>(q);

  foot_.assign(n, -1);
  curve_position_.assign(n, -1);
  for (std::size_t v = 0; v < n; ++v) {
    if (b.vertex_class[v] != Vertex_class::surface) continue;
    for (std::size_t k = vq_offset_[v]; k < vq_offset_[v + 1]; ++k)
      if (b.quads[vq_[k]].patch == b.vertex_patch[v]) {
        foot_[v] = vq_[k];
        break;
      }
  }
  for (std::size_t c = 0; c < b.curves.size(); ++c) {
    const auto& vs = b.curves[c].vertices;
    for (std::size_t i = 0; i < vs.size(); ++i) {
      const Index v = vs[i];
      if (b.vertex_class[v] != Vertex_class::curve || b.vertex_curve[v] != static_cast<int>(c)) continue;
      if (curve_position_[v] >= 0) continue;  // a closed curve repeats its first vertex at the end
      curve_position_[v] = static_cast<int>(i);
      foot_[v] = static_cast<int>(i + 1 < vs.size() ? i : i - 1);
    }
  }
}

double Boundary_projector::quad_distance2(int q, const Point_3d& p, Point_3d& foot) const {
  const auto& v = boundary_.quads[q].vertices;
  const Point_3d& x0 = reference_[v[0]];
  const Point_3d& x1 = reference_[v[1]];
  const Point_3d& x2 = reference_[v[2]];
  const Point_3d& x3 = reference_[v[3]];
  const Point_3d c = midpoint(midpoint(x0, x1), midpoint(x2, x3));  // the bilinear centre
  double best = std::numeric_limits<double>::infinity();
  const Point_3d* corner[4] = {&x0, &x1, &x2, &x3};
  for (int i = 0; i < 4; ++i) {
    const Point_3d f = closest_on_triangle(p, c, *corner[i], *corner[(i + 1) % 4]);
    const Point_3d d = f - p;
    const double d2 = dot(d, d);
    if (d2 < best) {
      best = d2;
      foot = f;
    }
  }
  return best;
}

Point_3d Boundary_projector::project_surface(Index v, const Point_3d& p, int& foot) const {
  const int patch = boundary_.vertex_patch[v];
  int q = foot_[v];
  Point_3d best_point;
  double best = quad_distance2(q, p, best_point);
  for (int step = 0; step < 256; ++step) {
    int next = -1;
    for (Index w : boundary_.quads[q].vertices)
      for (std::size_t k = vq_offset_[w]; k < vq_offset_[w + 1]; ++k) {
        const int q2 = vq_[k];
        if (q2 == q || boundary_.quads[q2].patch != patch) continue;
        Point_3d f;
        const double d2 = quad_distance2(q2, p, f);
        if (d2 < best) {
          best = d2;
          best_point = f;
          next = q2;
        }
      }
    if (next < 0) break;
    q = next;
  }
  foot = q;
  return best_point;
}

Point_3d Boundary_projector::project_curve(Index v, const Point_3d& p, int& foot) const {
  const Curve& c = boundary_.curves[boundary_.vertex_curve[v]];
  const auto& vs = c.vertices;
  const int segments = static_cast<int>(vs.size()) - 1;
  auto seg_point = [&](int s, double& d2) {
    const Point_3d f = closest_on_segment(p, reference_[vs[s]], reference_[vs[s + 1]]);
    const Point_3d d = f - p;
    d2 = dot(d, d);
    return f;
  };
  int s = foot_[v];
  double best;
  Point_3d best_point = seg_point(s, best);
  for (int step = 0; step < segments; ++step) {
    int next = -1;
    for (int ds : {-1, 1}) {
      int s2 = s + ds;
      if (s2 < 0 || s2 >= segments) {
        if (!c.closed) continue;
        s2 = (s2 + segments) % segments;
      }
      double d2;
      const Point_3d f = seg_point(s2, d2);
      if (d2 < best) {
        best = d2;
        best_point = f;
        next = s2;
      }
    }
    if (next < 0) break;
    s = next;
  }
  foot = s;
  return best_point;
}

Point_3d Boundary_projector::surface_normal(Index v, const std::vector<Point_3d>& points) const {
  const int patch = boundary_.vertex_patch[v];
  Point_3d n{{0, 0, 0}};
  for (std::size_t k = vq_offset_[v]; k < vq_offset_[v + 1]; ++k) {
    const Boundary_quad& q = boundary_.quads[vq_[k]];
    if (q.patch != patch) continue;
    const auto& x = q.vertices;
    n += cross(points[x[2]] - points[x[0]], points[x[3]] - points[x[1]]);
  }
  if (norm(n) == 0 && foot_[v] >= 0) {
    const auto& x = boundary_.quads[foot_[v]].vertices;
    n = cross(reference_[x[2]] - reference_[x[0]], reference_[x[3]] - reference_[x[1]]);
  }
  return normalized(n);
}

double Boundary_projector::quad_corner(int q, int j, const std::vector<Point_3d>& points) const {
  const Boundary_quad& quad = boundary_.quads[static_cast<std::size_t>(q)];
  const Index w = quad.vertices[j];
  Point_3d n{{0, 0, 0}};
  for (std::size_t i = vq_offset_[w]; i < vq_offset_[w + 1]; ++i) {
    const Boundary_quad& o = boundary_.quads[vq_[i]];
    if (o.patch != quad.patch) continue;
    n += cross(points[o.vertices[2]] - points[o.vertices[0]], points[o.vertices[3]] - points[o.vertices[1]]);
  }
  const Point_3d a = points[quad.vertices[(j + 1) % 4]] - points[w];
  const Point_3d b = points[quad.vertices[(j + 3) % 4]] - points[w];
  const double la = norm(a), lb = norm(b), ln = norm(n);
  return la > 0 && lb > 0 && ln > 0 ? dot(cross(a, b), n) / (la * lb * ln) : -1.0;
}

void Boundary_projector::quad_values(Index v, const std::vector<Point_3d>& points, std::vector<double>& values) const {
  // Every corner whose value depends on x_v: the corners at the vertices of
  // the quads at v, of every quad there (a corner's normal sums the quads of
  // its patch at its vertex, so moving v turns corners of quads without v).
  thread_local std::vector<Index> around;
  around.clear();
  for (std::size_t k = vq_offset_[v]; k < vq_offset_[v + 1]; ++k)
    for (Index w : boundary_.quads[vq_[k]].vertices) around.push_back(w);
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  values.clear();
  for (Index w : around)
    for (std::size_t i = vq_offset_[w]; i < vq_offset_[w + 1]; ++i) {
      const Boundary_quad& o = boundary_.quads[vq_[i]];
      int j = 0;
      while (o.vertices[j] != w) ++j;
      values.push_back(quad_corner(vq_[i], j, points));
    }
}

double Boundary_projector::quad_min(Index v, const std::vector<Point_3d>& points) const {
  thread_local std::vector<double> values;
  quad_values(v, points, values);
  double m = std::numeric_limits<double>::infinity();
  for (double x : values) m = std::min(m, x);
  return m;
}

Point_3d Boundary_projector::curve_tangent(Index v, const std::vector<Point_3d>& points) const {
  const Curve& c = boundary_.curves[boundary_.vertex_curve[v]];
  const auto& vs = c.vertices;
  const int i = curve_position_[v];
  const int n = static_cast<int>(vs.size());
  const Index prev = i > 0 ? vs[i - 1] : vs[n - 2];  // i == 0 only on a closed curve
  const Index next = i + 1 < n ? vs[i + 1] : vs[1];
  return normalized(points[next] - points[prev]);
}

} // namespace internal
} // namespace hexflow
