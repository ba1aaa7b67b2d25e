// The machinery of the fairing operations: topology, guarded moves, and one
// step of each flow (curve diffusion Eq. 2-5, curve regularization Eq. 6-8,
// surface flows Eq. 10-13, patch regularization Eq. 16-18).

#include <hexflow/internal/Quadric_fit.h>
#include <hexflow/internal/Surface_fairer.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace hexflow {
namespace internal {
namespace {

using P = Point_3d;
inline P operator+(const P& a, const P& b) { return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}}; }
inline P operator-(const P& a, const P& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
inline P operator*(double s, const P& a) { return {{s * a[0], s * a[1], s * a[2]}}; }
inline double dot(const P& a, const P& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline P cross(const P& a, const P& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
inline double norm(const P& a) { return std::sqrt(dot(a, a)); }
inline bool finite(const P& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

/// Unit tangent at the middle of three points of the quadratic through them
/// (parametrised by chord length).
P quadratic_tangent(const P& xm, const P& x0, const P& xp) {
  const double d0 = norm(x0 - xm), d1 = norm(xp - x0);
  if (!(d0 > 0) || !(d1 > 0)) return P{};
  const double am = -d1 / (d0 * (d0 + d1)), a0 = (d1 - d0) / (d0 * d1), ap = d0 / (d1 * (d0 + d1));
  const P t = am * xm + a0 * x0 + ap * xp;
  const double l = norm(t);
  return l > 0 ? (1.0 / l) * t : P{};
}

} // namespace

bool hex_corner_positive(const Point_3d& xi, const Point_3d& xa, const Point_3d& xb, const Point_3d& xc) {
  const P e1 = xa - xi, e2 = xb - xi, e3 = xc - xi;
  const double det = dot(e1, cross(e2, e3));
  double m = 0;
  for (const P* e : {&e1, &e2, &e3})
    for (double c : *e) m = std::max(m, std::fabs(c));
  // The static filter of hex_corner_metric() (src/quality/metrics.cpp):
  // beyond 1e-13 m^3 the rounded determinant has the exact sign. NaN, an
  // infinite or a vanishing edge fail the test and take the exact path.
  if (std::fabs(det) > 1e-13 * m * m * m) return det > 0;
  return hex_corner_metric(xi, xa, xb, xc).jacobian > 0;
}

/// The longest distance move() can move a vertex by for displacement d (the
/// clamp; an outlier is refused: 0).
static double move_bound(const Point_3d& d, double ell, const Move_parameters& mp) {
  const double len = norm(d);
  if (!finite(d) || !std::isfinite(len) || (ell > 0 && len > 10 * ell)) return 0;
  const double cap = mp.max_move_fraction * ell;
  return cap > 0 ? std::min(len, cap) : len;
}

struct Surface_fairer::Slot_geometry {
  Quadric_fit_result fit;
  double ell = 0;  // the local edge length l_i
  std::vector<std::size_t> wide_ring;  // the 2-ring (slot ids) of a second_ring fit
};

/// One thread's fitter and scratch for fit_slot(), and its counts (added
/// to the report after each step's fits).
struct Surface_fairer::Fit_context {
  Quadric_fitter fitter;
  std::vector<const Point_3d*> gather;
  std::vector<double> w;  // the weights of the last fit
  Slot_geometry g;
  std::size_t wider_ring_fits = 0, planar_fits = 0;
};

struct Surface_fairer::Fit_contexts {
  tbb::enumerable_thread_specific<Fit_context> per_thread;
};

Surface_fairer::Surface_fairer(Quad_surface& surface, Hex_mesh_data* hex, Fairing_report& report)
    : s_(surface), hex_(hex), report_(report), fit_contexts_(new Fit_contexts) {}

Surface_fairer::~Surface_fairer() = default;

bool Surface_fairer::prepare() {
  std::string m = check_quad_surface(s_);
  if (m.empty() && hex_) {
    if (hex_->points.size() != s_.points.size())
      m = "the attached hex mesh has " + std::to_string(hex_->points.size()) + " points, the surface " +
          std::to_string(s_.points.size());
    for (std::size_t h = 0; m.empty() && h < hex_->hexes.size(); ++h)
      for (Index v : hex_->hexes[h])
        if (v < 0 || static_cast<std::size_t>(v) >= hex_->points.size()) {
          m = "hex " + std::to_string(h) + ": vertex index " + std::to_string(v) + " out of range";
          break;
        }
    for (std::size_t i = 0; m.empty() && i < s_.quads.size(); ++i)
      for (Index v : s_.quads[i].vertices)
        if (hex_->points[v] != s_.points[v]) {
          m = "vertex " + std::to_string(v) + ": the attached hex mesh and the surface disagree on its position";
          break;
        }
  }
  if (!m.empty()) {
    report_.status = Status::invalid_input;
    report_.message = m;
    return false;
  }
  start_points_ = s_.points;
  if (hex_) start_hex_points_ = hex_->points;
  build_topology();
  return true;
}

void Surface_fairer::build_topology() {
  const std::size_t nv = s_.points.size(), nq = s_.quads.size();
  vq_first_.assign(nv + 1, 0);
  for (const Boundary_quad& q : s_.quads)
    for (Index v : q.vertices) ++vq_first_[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < nv; ++v) vq_first_[v + 1] += vq_first_[v];
  vq_.assign(4 * nq, 0);
  {
    std::vector<std::size_t> fill(vq_first_.begin(), vq_first_.end() - 1);
    for (std::size_t i = 0; i < nq; ++i)
      for (Index v : s_.quads[i].vertices) vq_[fill[static_cast<std::size_t>(v)]++] = i;
  }
  // Slots.
  vs_first_.assign(nv + 1, 0);
  slot_vertex_.clear();
  slot_patch_.clear();
  std::vector<int> ps;
  for (std::size_t v = 0; v < nv; ++v) {
    vs_first_[v] = slot_vertex_.size();
    ps.clear();
    for (std::size_t k = vq_first_[v]; k < vq_first_[v + 1]; ++k) ps.push_back(s_.quads[vq_[k]].patch);
    std::sort(ps.begin(), ps.end());
    ps.erase(std::unique(ps.begin(), ps.end()), ps.end());
    for (int p : ps) {
      slot_vertex_.push_back(static_cast<Index>(v));
      slot_patch_.push_back(p);
    }
  }
  vs_first_[nv] = slot_vertex_.size();
  const std::size_t ns = slot_vertex_.size();
  ring_first_.assign(1, 0);
  ring_.clear();
  ordered_.assign(ns, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    build_slot_ring(s);
    ring_first_.push_back(ring_.size());
  }
  surface_slots_.clear();
  patch_has_surface_.assign(s_.patches.size(), 0);
  for (std::size_t v = 0; v < nv; ++v)
    if (s_.vertex_class[v] == Vertex_class::surface && vs_first_[v + 1] == vs_first_[v] + 1) {
      surface_slots_.push_back(vs_first_[v]);
      patch_has_surface_[static_cast<std::size_t>(slot_patch_[vs_first_[v]])] = 1;
    }
  // Vertex -> (hex, corner) of the attached mesh.
  vh_first_.clear();
  vh_.clear();
  hex_hint_.assign(hex_ ? nv : 0, 0);
  move_sum_.assign(nv, 0.0);
  // Box sides stay planes: a vertex of a box-side quad never moves along
  // that side's axis (the flows' round-off, amplified over hundreds of
  // steps, would take planar curves off their plane, and with them the
  // box's corners once the sides are no longer found).
  box_axes_.assign(nv, 0);
  for (const Boundary_quad& q : s_.quads) {
    const int side = s_.patches[static_cast<std::size_t>(q.patch)].box_side;
    if (side < 0) continue;
    for (Index v : q.vertices) box_axes_[static_cast<std::size_t>(v)] |= static_cast<unsigned char>(1u << (side / 2));
  }
  // Doublet corners.
  {
    auto key = [](Index x, Index y) { return std::make_pair(std::min(x, y), std::max(x, y)); };
    std::vector<std::pair<Index, Index>> ce;
    for (const Curve& c : s_.curves)
      for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i) ce.push_back(key(c.vertices[i], c.vertices[i + 1]));
    std::sort(ce.begin(), ce.end());
    auto on_curve = [&](Index x, Index y) { return std::binary_search(ce.begin(), ce.end(), key(x, y)); };
    doublets_.clear();
    for (const Boundary_quad& q : s_.quads)
      for (int k = 0; k < 4; ++k) {
        const Index v = q.vertices[k], a = q.vertices[(k + 3) % 4], b = q.vertices[(k + 1) % 4];
        if (on_curve(v, a) && on_curve(v, b)) doublets_.push_back({{a, v, b}});
      }
    vd_first_.assign(nv + 1, 0);
    for (const auto& d : doublets_)
      for (Index x : d) ++vd_first_[static_cast<std::size_t>(x) + 1];
    for (std::size_t v = 0; v < nv; ++v) vd_first_[v + 1] += vd_first_[v];
    vd_.assign(vd_first_[nv], 0);
    std::vector<std::size_t> fill(vd_first_.begin(), vd_first_.end() - 1);
    for (std::size_t i = 0; i < doublets_.size(); ++i)
      for (Index x : doublets_[i]) vd_[fill[static_cast<std::size_t>(x)]++] = i;
  }
  quad_rho_.assign(nv, -1.0);
  watch_first_.clear();  // built from these rings when first needed
  quad_ref_self_.assign(nv, 0.0);
  quad_ref_.assign(ring_.size(), 0.0);
  if (hex_) {
    vh_first_.assign(nv + 1, 0);
    for (const Hex& h : hex_->hexes)
      for (Index v : h) ++vh_first_[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < nv; ++v) vh_first_[v + 1] += vh_first_[v];
    vh_.assign(vh_first_[nv], 0);
    std::vector<std::size_t> fill(vh_first_.begin(), vh_first_.end() - 1);
    for (std::size_t h = 0; h < hex_->hexes.size(); ++h)
      for (std::size_t c = 0; c < 8; ++c) vh_[fill[static_cast<std::size_t>(hex_->hexes[h][c])]++] = (h << 3) | c;
  }
}

void Surface_fairer::build_slot_ring(std::size_t s) {
  const Index v = slot_vertex_[s];
  const int p = slot_patch_[s];
  struct Corner {
    Index a, b, c;  // next, opposite, previous vertex of the quad seen from v
  };
  std::vector<Corner> cs;
  for (std::size_t k = vq_first_[static_cast<std::size_t>(v)]; k < vq_first_[static_cast<std::size_t>(v) + 1]; ++k) {
    const Boundary_quad& q = s_.quads[vq_[k]];
    if (q.patch != p) continue;
    for (int j = 0; j < 4; ++j)
      if (q.vertices[j] == v) cs.push_back({q.vertices[(j + 1) % 4], q.vertices[(j + 2) % 4], q.vertices[(j + 3) % 4]});
  }
  auto slot_of = [&](Index x) {
    for (std::size_t t = vs_first_[static_cast<std::size_t>(x)]; t < vs_first_[static_cast<std::size_t>(x) + 1]; ++t)
      if (slot_patch_[t] == p) return t;
    return std::size_t(-1);  // cannot happen: x is on a quad of p
  };
  std::vector<Index> ring;
  bool ordered = false;
  if (s_.vertex_class[static_cast<std::size_t>(v)] == Vertex_class::surface && cs.size() >= 3) {
    // Chain the quads around v: the next quad starts where this one ends.
    std::vector<char> used(cs.size(), 0);
    std::vector<std::size_t> order{0};
    used[0] = 1;
    for (std::size_t n = 1; n < cs.size(); ++n) {
      const Index want = cs[order.back()].c;
      std::size_t next = cs.size();
      for (std::size_t k = 0; k < cs.size(); ++k)
        if (!used[k] && cs[k].a == want) { next = k; break; }
      if (next == cs.size()) break;
      used[next] = 1;
      order.push_back(next);
    }
    if (order.size() == cs.size() && cs[order.back()].c == cs[order.front()].a) {
      ordered = true;
      for (std::size_t k : order) ring.push_back(cs[k].a);
      for (std::size_t k : order) ring.push_back(cs[k].b);
    }
  }
  if (!ordered) {
    for (const Corner& c : cs)
      for (Index x : {c.a, c.b, c.c})
        if (std::find(ring.begin(), ring.end(), x) == ring.end()) ring.push_back(x);
  }
  ordered_[s] = ordered;
  for (Index x : ring) ring_.push_back(slot_of(x));
}

Point_3d Surface_fairer::volume_gradient(Index v, int patch) const {
  // dV/dx_v = sum over the quads at v of the integral of phi_v x_s x x_t
  // (2 x 2 Gauss, exact for the bilinear quad).
  static const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  P sum{};
  for (std::size_t k = vq_first_[static_cast<std::size_t>(v)]; k < vq_first_[static_cast<std::size_t>(v) + 1]; ++k) {
    const Boundary_quad& q = s_.quads[vq_[k]];
    if (q.patch != patch) continue;
    int j = 0;
    while (q.vertices[j] != v) ++j;
    const P& x0 = s_.points[q.vertices[0]];
    const P& x1 = s_.points[q.vertices[1]];
    const P& x2 = s_.points[q.vertices[2]];
    const P& x3 = s_.points[q.vertices[3]];
    for (double a : g)
      for (double b : g) {
        const P xs = (1 - b) * (x1 - x0) + b * (x2 - x3), xt = (1 - a) * (x3 - x0) + a * (x2 - x1);
        const double phi = j == 0 ? (1 - a) * (1 - b) : j == 1 ? a * (1 - b) : j == 2 ? a * b : (1 - a) * b;
        sum = sum + (0.25 * phi) * cross(xs, xt);
      }
  }
  return sum;
}

Point_3d Surface_fairer::area_normal(Index v, int patch) const {
  P sum{};
  for (std::size_t k = vq_first_[static_cast<std::size_t>(v)]; k < vq_first_[static_cast<std::size_t>(v) + 1]; ++k) {
    const Boundary_quad& q = s_.quads[vq_[k]];
    if (q.patch != patch) continue;
    const auto& x = s_.points;
    sum = sum + cross(x[q.vertices[2]] - x[q.vertices[0]], x[q.vertices[3]] - x[q.vertices[1]]);
  }
  const double l = norm(sum);
  return l > 0 ? (1.0 / l) * sum : P{};
}

double Surface_fairer::local_length(Index v, int patch) const {
  double sum = 0;
  int n = 0;
  for (std::size_t k = vq_first_[static_cast<std::size_t>(v)]; k < vq_first_[static_cast<std::size_t>(v) + 1]; ++k) {
    const Boundary_quad& q = s_.quads[vq_[k]];
    if (q.patch != patch) continue;
    for (int j = 0; j < 4; ++j)
      if (q.vertices[j] == v) {
        sum += norm(s_.points[q.vertices[(j + 1) % 4]] - s_.points[v]) +
               norm(s_.points[q.vertices[(j + 3) % 4]] - s_.points[v]);
        n += 2;
      }
  }
  return n > 0 ? sum / n : 0;
}

bool Surface_fairer::hex_move_ok(Index v, const Point_3d& target) {
  // Only the sign of each corner Jacobian that depends on x_v (the corner at
  // v and at its three hex-edge neighbours) is needed: `hex_corner_positive()`
  // decides it from the determinant alone when the static filter certifies
  // it, with hex_corner_metric()'s exact sign otherwise. The old corner is
  // evaluated only when the new one is not positive. The answer is "no
  // positive corner turns non-positive", whatever the order of the corners:
  // the corner that refused v's last move (hex_hint_) is tried first, since
  // a refused move is usually retried shorter and in the next steps.
  const auto& hx = hex_->points;
  const std::size_t k0 = vh_first_[static_cast<std::size_t>(v)], k1 = vh_first_[static_cast<std::size_t>(v) + 1];
  auto fails = [&](std::size_t k, int j) {  // corner j (0: at v, 1-3: its neighbours) of incidence k
    const std::size_t h = vh_[k] >> 3, c = vh_[k] & 7;
    const Hex& hv = hex_->hexes[h];
    auto at = [&](int i) -> const P& {
      return static_cast<std::size_t>(i) == c ? target : hx[static_cast<std::size_t>(hv[static_cast<std::size_t>(i)])];
    };
    auto old_at = [&](int i) -> const P& { return hx[static_cast<std::size_t>(hv[static_cast<std::size_t>(i)])]; };
    const int i = j == 0 ? static_cast<int>(c) : corner_neighbors[c][static_cast<std::size_t>(j - 1)];
    const auto& nb = corner_neighbors[static_cast<std::size_t>(i)];
    if (hex_corner_positive(at(i), at(nb[0]), at(nb[1]), at(nb[2]))) return false;
    return hex_corner_positive(old_at(i), old_at(nb[0]), old_at(nb[1]), old_at(nb[2]));  // positive turned non-positive
  };
  const unsigned hint = hex_hint_[static_cast<std::size_t>(v)];
  if (hint != 0) {
    const std::size_t k = k0 + ((hint - 1) >> 2);
    if (k < k1 && fails(k, static_cast<int>((hint - 1) & 3))) return false;
  }
  for (std::size_t k = k0; k < k1; ++k)
    for (int j = 0; j < 4; ++j)
      if (fails(k, j)) {
        hex_hint_[static_cast<std::size_t>(v)] = static_cast<unsigned>(((k - k0) << 2) + static_cast<std::size_t>(j)) + 1;
        return false;
      }
  return true;
}

void Surface_fairer::quad_corner_signs(Index v, std::vector<double>& out) {
  // Every corner whose Jacobian depends on x_v: the corners of the quads at
  // the vertices of v's quads (their edges or their patch normal contain x_v),
  // in each patch of v. The value has the sign of the Jacobian with the patch
  // normal (the normal is left unnormalised: only the sign is compared), or
  // is -1 where an edge or the normal vanishes (as quad_corner_metrics()).
  out.clear();
  const auto& x = s_.points;
  P c[32];
  for (std::size_t t = vs_first_[static_cast<std::size_t>(v)]; t < vs_first_[static_cast<std::size_t>(v) + 1]; ++t) {
    const int patch = slot_patch_[t];
    for (std::size_t k = ring_first_[t]; k <= ring_first_[t + 1]; ++k) {
      const Index w = k == ring_first_[t + 1] ? v : slot_vertex_[ring_[k]];
      // A vertex certified safe for this step (certify_quad_corners()): no
      // configuration of the step can fold its corners, skip them (before
      // and after alike, so that the lists stay aligned).
      if (cert_quad_on_ && cert_safe_[static_cast<std::size_t>(w)]) continue;
      const P& xw = x[static_cast<std::size_t>(w)];
      P n{};
      std::size_t m = 0;
      for (std::size_t j = vq_first_[static_cast<std::size_t>(w)]; j < vq_first_[static_cast<std::size_t>(w) + 1]; ++j) {
        const auto& q = s_.quads[vq_[j]];
        if (q.patch != patch) continue;
        const auto& qv = q.vertices;
        n = n + cross(x[qv[2]] - x[qv[0]], x[qv[3]] - x[qv[1]]);
        int i = 0;
        while (qv[i] != w) ++i;
        const P e1 = x[qv[(i + 1) % 4]] - xw, e3 = x[qv[(i + 3) % 4]] - xw;
        const bool valid = dot(e1, e1) > 0 && dot(e3, e3) > 0;
        const P cr = valid ? cross(e1, e3) : P{};
        if (m < 32) c[m] = cr;
        ++m;
        if (!valid) c[std::min<std::size_t>(m, 32) - 1] = P{{std::nan(""), 0, 0}};
      }
      const bool nz = dot(n, n) > 0;
      for (std::size_t i = 0; i < std::min<std::size_t>(m, 32); ++i) {
        const double d = dot(c[i], n);
        out.push_back(nz && std::isfinite(d) ? d : -1.0);
      }
    }
  }
}

bool Surface_fairer::quad_move_ok(Index v, const Point_3d& target, bool& have_before) {
  P& x = s_.points[static_cast<std::size_t>(v)];
  const P old = x;
  x = target;
  quad_corner_signs(v, quad_after_);
  x = old;
  bool all_positive = true;
  for (double a : quad_after_) all_positive = all_positive && a > 0;
  if (all_positive) return true;  // the common case: the corners before are not needed
  if (!have_before) {
    quad_corner_signs(v, quad_before_);
    have_before = true;
  }
  for (std::size_t i = 0; i < quad_after_.size(); ++i)
    if (quad_before_[i] > 0 && !(quad_after_[i] > 0)) return false;
  return true;
}

void Surface_fairer::certify_moves(const std::vector<std::pair<Index, double>>& lengths, bool quad) {
  const std::size_t nv = s_.points.size();
  if (cert_delta_.size() != nv) {
    cert_delta_.assign(nv, 0.0);
    cert_.assign(nv, 0);
    cert_safe_.assign(nv, 1);
    cert_hex_.assign(nv, 0);
    cert_stamp_.assign(nv, 0);
    cert_stamp_value_ = 0;
    cert_moving_.clear();
    cert_bounded_.clear();
  }
  // The entries the last certified step wrote, back to their defaults (its
  // hex-certified vertices are among its moving ones).
  for (const std::size_t v : cert_moving_) {
    cert_delta_[v] = 0;
    cert_[v] = 0;
    cert_hex_[v] = 0;
  }
  for (const std::size_t w : cert_bounded_) cert_safe_[w] = 1;
  cert_moving_.clear();
  cert_bounded_.clear();
  for (const auto& l : lengths) cert_delta_[static_cast<std::size_t>(l.first)] += l.second;  // (a vertex listed twice moves by at most the sum)
  // The bounds are lengths (>= 0, or not finite): a vertex's sum is 0 only
  // when it does not move.
  next_cert_stamp();
  for (const auto& l : lengths) {
    const std::size_t v = static_cast<std::size_t>(l.first);
    if (cert_delta_[v] != 0 && cert_stamp_[v] != cert_stamp_value_) {
      cert_stamp_[v] = cert_stamp_value_;
      cert_moving_.push_back(v);
    }
  }
  if (quad) certify_quad_corners();
  if (hex_) certify_hex_corners();
}

void Surface_fairer::hex_safe_corners(std::size_t h, double dl, unsigned char* masks) const {
  // Corner i of hex h, J = e1 . (e2 x e3) with e_k = x_{n_k} - x_i: with
  // each of its four points moved by at most r, |de_k| <= d = 2 r, and
  // expanding the determinant
  //   |J' - J| <= d (|e2||e3| + |e1||e3| + |e1||e2|) + d^2 (|e1| + |e2| + |e3|) + d^3.
  // J larger than (an upper bound of) that, with a relative margin of 1e-9
  // far above the rounding of J and of the bound, keeps the exact sign
  // positive. masks[k]: the corners that pass for r = 8, 4, 2, 1 times dl
  // (k = 0..3).
  static const double ladder[4] = {8, 4, 2, 1};
  const Hex& hv = hex_->hexes[h];
  const auto& x = hex_->points;
  for (int k = 0; k < 4; ++k) masks[k] = 0;
  if (!std::isfinite(dl)) return;
  for (int i = 0; i < 8; ++i) {
    const auto& nb = corner_neighbors[static_cast<std::size_t>(i)];
    const P& xi = x[static_cast<std::size_t>(hv[static_cast<std::size_t>(i)])];
    const P e1 = x[static_cast<std::size_t>(hv[static_cast<std::size_t>(nb[0])])] - xi;
    const P e2 = x[static_cast<std::size_t>(hv[static_cast<std::size_t>(nb[1])])] - xi;
    const P e3 = x[static_cast<std::size_t>(hv[static_cast<std::size_t>(nb[2])])] - xi;
    const double J = dot(e1, cross(e2, e3));
    // With Q = |e1|^2 + |e2|^2 + |e3|^2: the sum of the pairwise products
    // is at most Q, |e1| + |e2| + |e3| at most sqrt(3 Q), |e1||e2||e3| at
    // most Q^(3/2) (one square root instead of three).
    const double Q = dot(e1, e1) + dot(e2, e2) + dot(e3, e3);
    if (!(J > 2 * dl * Q)) continue;
    const double sq = std::sqrt(Q);
    for (int k = 3; k >= 0; --k) {  // from the smallest r up: once one fails, the larger fail too
      const double d = 2 * ladder[k] * dl;
      const double bound = d * Q + d * d * std::sqrt(3.0) * sq + d * d * d;
      if (!(J > bound * (1 + 1e-9) + 1e-9 * Q * sq)) break;
      masks[k] = static_cast<unsigned char>(masks[k] | (1u << i));
    }
  }
}

void Surface_fairer::refresh_hex(std::size_t h) {
  // The masks at the current positions for this step's largest move near h.
  const Hex& hv = hex_->hexes[h];
  hex_safe_corners(h, hex_dl_[h], &hex_masks_[4 * h]);
  hex_rho_[h] = hex_dl_[h];
  double reach = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    const std::size_t ui = static_cast<std::size_t>(hv[i]);
    hex_ref_[8 * h + i] = move_sum_[ui];
    reach = std::max(reach, cert_delta_[ui]);
  }
  hex_reach_[h] = reach;
  hex_fresh_[h] = 1;
}

unsigned char Surface_fairer::hex_mask_for(std::size_t h) const {
  // The corners of h certified for this step: the mask of the smallest
  // kept radius that covers how far its points can be from where the masks
  // were computed (none beyond 8 times).
  static const double ladder[4] = {8, 4, 2, 1};
  const double reach = hex_reach_[h], rho = hex_rho_[h];
  if (!(rho > 0)) return 0;
  for (int k = 3; k >= 0; --k)
    if (reach <= ladder[k] * rho) return hex_masks_[4 * h + static_cast<std::size_t>(k)];
  return 0;
}

void Surface_fairer::certify_hex_corners() {
  // A vertex v is certified when every hex corner that depends on x_v (the
  // corner at v and at its three hex-edge neighbours, in each hex at v) is
  // safe by hex_safe_corners(): then hex_move_ok() would accept v's move
  // (and every halving of it) in any configuration the step can reach, so
  // move() skips it. Each hex near a moving vertex is bounded once per step,
  // in parallel: a hex's bound depends on its own points and on the step's
  // move bounds only (the certificates only spare exact checks: the moves
  // are the same either way).
  const std::size_t nh = hex_->hexes.size();
  if (hex_stamp_.size() != nh) {
    hex_stamp_.assign(nh, 0);
    hex_safe_.assign(nh, 0);
    hex_fresh_.assign(nh, 0);
    hex_rho_.assign(nh, -1.0);
    hex_dl_.assign(nh, 0.0);
    hex_reach_.assign(nh, 0.0);
    hex_ref_.assign(8 * nh, 0.0);
    hex_masks_.assign(4 * nh, 0);
    stamp_ = 0;
  }
  ++stamp_;
  // The moving vertices (certify_moves(): once each; a zero or refused move
  // checks nothing) and their hexes (once each).
  cert_vertices_.clear();
  cert_hexes_.clear();
  for (const std::size_t v : cert_moving_) {
    const double d = cert_delta_[v];
    if (!(d > 0 && std::isfinite(d))) continue;
    cert_vertices_.push_back(v);
    for (std::size_t k = vh_first_[v]; k < vh_first_[v + 1]; ++k) {
      const std::size_t h = vh_[k] >> 3;
      if (hex_stamp_[h] == stamp_) continue;
      hex_stamp_[h] = stamp_;
      cert_hexes_.push_back(h);
    }
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cert_hexes_.size(), 512),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t h = cert_hexes_[i];
      const Hex& hv = hex_->hexes[h];
      // dl: this step's largest move in h; reach: how far a point of h can
      // be from where the kept masks were computed.
      double dl = 0, reach = 0;
      for (std::size_t j = 0; j < 8; ++j) {
        const std::size_t u = static_cast<std::size_t>(hv[j]);
        dl = std::max(dl, cert_delta_[u]);
        reach = std::max(reach, move_sum_[u] - hex_ref_[8 * h + j] + cert_delta_[u]);
      }
      // Kept between steps as the quad bound is (certify_quad_corners()):
      // hex_masks_[h][k] holds for configurations within ladder[k] *
      // hex_rho_[h] of the positions they were computed at; evaluated again
      // when the kept masks no longer certify what is needed.
      hex_fresh_[h] = 0;
      hex_reach_[h] = reach;
      hex_dl_[h] = dl;
      if (!(hex_rho_[h] > 0 && reach <= 8 * hex_rho_[h])) refresh_hex(h);
      hex_safe_[h] = hex_mask_for(h);
    }
  });
  // Then the vertices, each hex's stale bound evaluated at this step only
  // when a vertex still being certified needs it (a vertex stops at its
  // first hex that fails: most stale bounds are never needed). In rounds,
  // each in parallel: every vertex still pending walks its hexes from where
  // it stopped to the first whose mask does not cover it; a fresh one
  // decides "not certified", a stale one is evaluated at this step before
  // the next round (each hex once, in parallel), its mask then the union of
  // the kept and the fresh one (each covers every configuration of the step,
  // so the union does). A round reads only the masks at its start: the same
  // certificates for any number of threads. (cert_hex_ is 0 off this step's
  // moving vertices: certify_moves().)
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  cert_pending_.assign(cert_vertices_.begin(), cert_vertices_.end());
  cert_cursor_.resize(cert_pending_.size());
  for (std::size_t i = 0; i < cert_pending_.size(); ++i) cert_cursor_[i] = vh_first_[cert_pending_[i]];
  while (!cert_pending_.empty()) {
    cert_request_.assign(cert_pending_.size(), none);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cert_pending_.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const std::size_t v = cert_pending_[i];
        std::size_t k = cert_cursor_[i];
        for (; k < vh_first_[v + 1]; ++k) {
          const std::size_t h = vh_[k] >> 3, c = vh_[k] & 7;
          const auto& nb = corner_neighbors[c];
          const unsigned need = (1u << c) | (1u << nb[0]) | (1u << nb[1]) | (1u << nb[2]);
          if ((hex_safe_[h] & need) == need) continue;
          if (!hex_fresh_[h]) cert_request_[i] = h;  // a stale bound: evaluate it, then look again
          break;                                     // (a fresh one: not certified)
        }
        if (k == vh_first_[v + 1]) cert_hex_[v] = 1;
        cert_cursor_[i] = k;
      }
    });
    ++stamp_;
    cert_refresh_.clear();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < cert_pending_.size(); ++i) {
      const std::size_t h = cert_request_[i];
      if (h == none) continue;
      cert_pending_[kept] = cert_pending_[i];
      cert_cursor_[kept++] = cert_cursor_[i];
      if (hex_stamp_[h] == stamp_) continue;
      hex_stamp_[h] = stamp_;
      cert_refresh_.push_back(h);
    }
    cert_pending_.resize(kept);
    cert_cursor_.resize(kept);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cert_refresh_.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const std::size_t h = cert_refresh_[i];
        const unsigned char kept_mask = hex_safe_[h];
        refresh_hex(h);
        hex_safe_[h] = static_cast<unsigned char>(kept_mask | hex_mask_for(h));
      }
    });
  }
  cert_hex_on_ = true;
}

double Surface_fairer::quad_corners_radius(std::size_t w, double dl) const {
  // The bound of certify_quad_corners() for every corner at w, each point of
  // w's rings moved by at most r, for r = 8, 4, 2, 1 times dl: the largest r
  // at which every corner passes, or -1 when none does.
  static const double ladder[4] = {8, 4, 2, 1};
  int level = 0;  // the largest ladder entry still passing for all corners so far
  const auto& x = s_.points;
  const P& xw = x[w];
  for (std::size_t t = vs_first_[w]; t < vs_first_[w + 1]; ++t) {
    const int patch = slot_patch_[t];
    P n{};
    double diag = 0;
    int kq = 0;
    for (std::size_t j = vq_first_[w]; j < vq_first_[w + 1]; ++j) {
      const auto& qv = s_.quads[vq_[j]].vertices;
      if (s_.quads[vq_[j]].patch != patch) continue;
      const P a = x[qv[2]] - x[qv[0]], b = x[qv[3]] - x[qv[1]];
      n = n + cross(a, b);
      diag += norm(a) + norm(b);
      ++kq;
    }
    const double nl = norm(n);
    if (!(nl > 0) || !std::isfinite(nl)) return -1;
    const P nh = (1.0 / nl) * n;
    for (std::size_t j = vq_first_[w]; j < vq_first_[w + 1]; ++j) {
      const auto& qv = s_.quads[vq_[j]].vertices;
      if (s_.quads[vq_[j]].patch != patch) continue;
      int i = 0;
      while (static_cast<std::size_t>(qv[i]) != w) ++i;
      const P e1 = x[qv[(i + 1) % 4]] - xw, e3 = x[qv[(i + 3) % 4]] - xw;
      const P c = cross(e1, e3);
      const double J = dot(c, nh), cl = norm(c);
      const double cperp = std::sqrt(std::max(0.0, cl * cl - J * J));
      const double el = norm(e1) + norm(e3);
      while (level < 4) {
        const double r = ladder[level] * dl;
        const double eps = std::min(2.0, 2 * (2 * r * diag + 4 * kq * r * r) / nl);
        const double bound = 2 * r * el + 4 * r * r + cperp * eps + 0.5 * cl * eps * eps;
        if (J > bound * (1 + 1e-9) + 1e-9 * cl) break;
        ++level;
      }
      if (level == 4) return -1;
    }
  }
  return ladder[level] * dl;
}

void Surface_fairer::certify_quad_corners() {
  // A sufficient condition, from the step's start positions, under which no
  // move of this step can fold a quad corner near v, so that move() may skip
  // the exact check there. Every vertex moves at most once per step, by at
  // most delta_u (its move, clamped as move() clamps it; halvings only
  // shorten it). A corner at w, J = c . n^ with c = e1 x e3 and n^ the unit
  // slot normal (n: a sum of k quad area vectors with diagonals d1, d2),
  // depends only on the points of w's ring; with each moved by at most delta
  // (delta_1(w): the largest delta_u over w and its ring):
  //   |dc| <= 2 delta (|e1| + |e3|) + 4 delta^2,
  //   |dn| <= sum 2 delta (|d1| + |d2|) + 4 k delta^2,  eps = |dn^| <= 2 |dn| / |n|,
  //   |c . dn^| <= |c_perp| eps + |c| eps^2 / 2   (c_perp: c without its n^ part;
  //   a unit vector turned by eps loses 1 - cos <= eps^2 / 2 along itself),
  // so J stays positive when J > |dc| + |c_perp| eps + |c| eps^2 / 2 (with a
  // relative margin of 1e-9 for rounding). w is safe when every corner at w
  // passes at delta_1(w); v is certified when v and every vertex of its ring
  // are safe.
  //
  // The bound is kept between steps: w's corners were shown safe for every
  // configuration within rho_w of the positions at some earlier step T_w;
  // every vertex u has since moved by at most the sum of its applied move
  // lengths (move_sum_, counted in move()) minus that sum at T_w, so this
  // step's configurations are within rho_w while the largest such
  // difference plus delta_u over w and its ring stays below rho_w. Otherwise the
  // bound is evaluated again at the current positions, for 8, 4, 2 and 1
  // times this step's delta (the largest passing is kept: it lasts for a
  // few steps).
  // Each w writes only its own bound (and the ring entries of its own
  // slots), so the vertices are bounded in parallel. Only a w with a moving
  // vertex among itself and its rings can need it (dl > 0 below): those are
  // found from the moving vertices (watch_), and every other w keeps
  // cert_safe_ = 1 (certify_moves()).
  if (watch_first_.empty()) build_watch();
  next_cert_stamp();
  for (const std::size_t u : cert_moving_)
    for (std::size_t k = watch_first_[u]; k < watch_first_[u + 1]; ++k) {
      const std::size_t w = watch_[k];
      if (cert_stamp_[w] == cert_stamp_value_) continue;
      cert_stamp_[w] = cert_stamp_value_;
      cert_bounded_.push_back(w);
    }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cert_bounded_.size(), 512), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t w = cert_bounded_[i];
      // dl: this step's largest move near w; reach: how far a point near w
      // can be from where the kept bound was computed.
      double dl = cert_delta_[w], reach = move_sum_[w] - quad_ref_self_[w] + cert_delta_[w];
      for (std::size_t t = vs_first_[w]; t < vs_first_[w + 1]; ++t)
        for (std::size_t k = ring_first_[t]; k < ring_first_[t + 1]; ++k) {
          const std::size_t u = static_cast<std::size_t>(slot_vertex_[ring_[k]]);
          dl = std::max(dl, cert_delta_[u]);
          reach = std::max(reach, move_sum_[u] - quad_ref_[k] + cert_delta_[u]);
        }
      if (dl == 0) continue;  // nothing near w moves: its corners cannot change
      if (quad_rho_[w] >= 0 && reach <= quad_rho_[w]) continue;  // still within the kept bound
      const double rho = std::isfinite(dl) ? quad_corners_radius(w, dl) : -1;
      quad_rho_[w] = rho;
      quad_ref_self_[w] = move_sum_[w];
      for (std::size_t t = vs_first_[w]; t < vs_first_[w + 1]; ++t)
        for (std::size_t k = ring_first_[t]; k < ring_first_[t + 1]; ++k)
          quad_ref_[k] = move_sum_[static_cast<std::size_t>(slot_vertex_[ring_[k]])];
      cert_safe_[w] = rho >= dl;
    }
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cert_moving_.size(), 2048), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t v = cert_moving_[i];
      bool ok = cert_safe_[v];
      for (std::size_t t = vs_first_[v]; ok && t < vs_first_[v + 1]; ++t)
        for (std::size_t k = ring_first_[t]; ok && k < ring_first_[t + 1]; ++k)
          ok = cert_safe_[static_cast<std::size_t>(slot_vertex_[ring_[k]])];
      cert_[v] = ok;
    }
  });
  cert_quad_on_ = true;
}

void Surface_fairer::next_cert_stamp() {
  if (++cert_stamp_value_ == 0) {  // wrapped: no stale entry may equal the new value
    std::fill(cert_stamp_.begin(), cert_stamp_.end(), 0u);
    cert_stamp_value_ = 1;
  }
}

void Surface_fairer::build_watch() {
  // u -> u itself and every w that has u in the ring of one of its slots (a
  // w listed more than once is found once by the stamps).
  const std::size_t nv = s_.points.size();
  watch_first_.assign(nv + 2, 0);
  auto each = [&](auto&& f) {
    for (std::size_t w = 0; w < nv; ++w) {
      f(w, w);
      for (std::size_t t = vs_first_[w]; t < vs_first_[w + 1]; ++t)
        for (std::size_t k = ring_first_[t]; k < ring_first_[t + 1]; ++k)
          f(static_cast<std::size_t>(slot_vertex_[ring_[k]]), w);
    }
  };
  each([&](std::size_t u, std::size_t) { ++watch_first_[u + 2]; });
  for (std::size_t u = 0; u < nv; ++u) watch_first_[u + 2] += watch_first_[u + 1];
  watch_.assign(watch_first_[nv + 1], 0);
  each([&](std::size_t u, std::size_t w) { watch_[watch_first_[u + 1]++] = w; });
  watch_first_.pop_back();
}

void Surface_fairer::begin_step() {
  cert_quad_on_ = false;
  cert_hex_on_ = false;
  step_attempts_ = 0;
  step_outliers_ = 0;
  step_first_outlier_ = -1;
}

void Surface_fairer::end_step(const Move_parameters& mp) {
  // Diverged: too many outliers in this step, or in the whole run so far
  // (a runaway that the clamp keeps below 10 l_i per step but that keeps
  // producing outliers, e.g. Willmore flow on a staircase fin).
  run_outliers_ += step_outliers_;
  max_attempts_ = std::max(max_attempts_, step_attempts_);
  const double allowed = mp.max_outlier_fraction;
  if (step_outliers_ > 0 && (static_cast<double>(step_outliers_) > allowed * static_cast<double>(step_attempts_) ||
                             static_cast<double>(run_outliers_) > allowed * static_cast<double>(max_attempts_))) {
    failed_ = true;
    if (failed_vertex_ < 0) failed_vertex_ = step_first_outlier_;
  }
}

bool Surface_fairer::move(Index v, Point_3d d, double ell, const Move_parameters& mp, bool quad_guard, bool flow) {
  ++step_attempts_;
  double len = norm(d);
  if (!finite(d) || !std::isfinite(len) || (ell > 0 && len > 10 * ell)) {
    // No stable step moves a vertex that far: an outlier (a degenerate fit)
    // refused for this vertex; end_step() decides whether the step diverged.
    ++step_outliers_;
    ++report_.outlier_moves;
    if (step_first_outlier_ < 0) step_first_outlier_ = v;
    return false;
  }
  if (const unsigned char axes = box_axes_[static_cast<std::size_t>(v)]) {
    for (int k = 0; k < 3; ++k)
      if (axes & (1u << k)) d[k] = 0;
    len = norm(d);
  }
  if (len == 0) return true;
  const double cap = mp.max_move_fraction * ell;
  double applied = len;  // the length of the move as applied (for the kept certificates)
  if (cap > 0 && len > cap) {
    d = (cap / len) * d;
    applied = cap;
    ++report_.clamped_moves;
  }
  P& x = s_.points[static_cast<std::size_t>(v)];
  if (quad_guard && cert_quad_on_ && cert_[static_cast<std::size_t>(v)]) {
    quad_guard = false;  // certified for this step: no corner near v can fold
    ++report_.quad_certified_moves;
  }
  bool hex_guard = hex_ != nullptr;
  if (hex_guard && cert_hex_on_ && cert_hex_[static_cast<std::size_t>(v)]) {
    hex_guard = false;  // certified for this step: no hex corner at v can turn non-positive
    ++report_.hex_certified_moves;
  }
  const double max_doublet = mp.max_doublet_angle * (M_PI / 180);
  const bool doublet_guard = max_doublet < M_PI && vd_first_[static_cast<std::size_t>(v) + 1] > vd_first_[static_cast<std::size_t>(v)];
  if (!hex_guard && !quad_guard && !doublet_guard) {
    x = x + d;
    if (hex_) hex_->points[static_cast<std::size_t>(v)] = x;
    move_sum_[static_cast<std::size_t>(v)] += applied * (1 + 1e-12);
    ++report_.moves;
    return true;
  }
  bool hex_failed = false, quad_failed = false, doublet_failed = false, have_before = false;
  for (int k = 0; k <= mp.halvings; ++k) {
    const P target = x + d;
    const bool doublet_ok = !doublet_guard || doublet_move_ok(v, target, max_doublet);
    const bool hex_ok = doublet_ok && (!hex_guard || hex_move_ok(v, target));
    const bool quad_ok = hex_ok && (!quad_guard || quad_move_ok(v, target, have_before));
    if (hex_ok && quad_ok) {
      x = target;
      if (hex_) hex_->points[static_cast<std::size_t>(v)] = target;
      move_sum_[static_cast<std::size_t>(v)] += applied * (1 + 1e-12);
      ++report_.moves;
      if (hex_failed) ++report_.shortened_moves;
      else if (quad_failed) ++(flow ? report_.flow_quad_shortened_moves : report_.quad_shortened_moves);
      else if (doublet_failed) ++report_.doublet_shortened_moves;
      return true;
    }
    if (!doublet_ok) doublet_failed = true;
    else if (!hex_ok) hex_failed = true;
    else quad_failed = true;
    d = 0.5 * d;
    applied *= 0.5;
  }
  if (hex_failed) ++report_.refused_moves;
  else if (quad_failed) ++(flow ? report_.flow_quad_refused_moves : report_.quad_refused_moves);
  else ++report_.doublet_refused_moves;
  return false;
}

bool Surface_fairer::doublet_move_ok(Index v, const Point_3d& target, double max_angle) const {
  auto angle = [](const P& a, const P& x, const P& b) {
    const P e = a - x, f = b - x;
    return std::atan2(norm(cross(e, f)), dot(e, f));
  };
  for (std::size_t k = vd_first_[static_cast<std::size_t>(v)]; k < vd_first_[static_cast<std::size_t>(v) + 1]; ++k) {
    const auto& d = doublets_[vd_[k]];
    auto at = [&](Index x) -> const P& { return x == v ? target : s_.points[static_cast<std::size_t>(x)]; };
    const double after = angle(at(d[0]), at(d[1]), at(d[2]));
    if (!(after > max_angle)) continue;
    const P& a = s_.points[static_cast<std::size_t>(d[0])];
    const P& x = s_.points[static_cast<std::size_t>(d[1])];
    const P& b = s_.points[static_cast<std::size_t>(d[2])];
    if (after > angle(a, x, b)) return false;
  }
  return true;
}

void Surface_fairer::slot_frame(std::size_t s, Point_3d& normal, double& ell) const {
  // One pass over the slot's quads: the area-weighted normal and the mean
  // length of the edges at the vertex.
  const Index v = slot_vertex_[s];
  const int patch = slot_patch_[s];
  const auto& x = s_.points;
  P sum{};
  double len = 0;
  int n = 0;
  for (std::size_t k = vq_first_[static_cast<std::size_t>(v)]; k < vq_first_[static_cast<std::size_t>(v) + 1]; ++k) {
    const Boundary_quad& q = s_.quads[vq_[k]];
    if (q.patch != patch) continue;
    const auto& qv = q.vertices;
    sum = sum + cross(x[qv[2]] - x[qv[0]], x[qv[3]] - x[qv[1]]);
    for (int j = 0; j < 4; ++j)
      if (qv[j] == v) {
        len += norm(x[qv[(j + 1) % 4]] - x[v]) + norm(x[qv[(j + 3) % 4]] - x[v]);
        n += 2;
      }
  }
  const double l = norm(sum);
  normal = l > 0 ? (1.0 / l) * sum : P{};
  ell = n > 0 ? len / n : 0;
}

/// The frame of an ordered ring gathered as g[0] = x, g[1..nn] the edge
/// neighbours, g[nn+1..2nn] the opposite vertices (the same as slot_frame()
/// up to the order of the sums): quad k is (x, nb_k, opp_k, nb_k+1), its
/// area vector (opp_k - x) x (nb_k+1 - nb_k); every edge neighbour is on two
/// of the quads, so the mean edge length is the mean of |nb_k - x|.
static void ring_frame(const Point_3d* const* g, std::size_t nn, Point_3d& normal, double& ell) {
  const P& xv = *g[0];
  P sum{};
  double len = 0;
  for (std::size_t k = 0; k < nn; ++k) {
    const P& a = *g[1 + k];
    sum = sum + cross(*g[1 + nn + k] - xv, *g[1 + (k + 1) % nn] - a);
    len += norm(a - xv);
  }
  const double l = norm(sum);
  normal = l > 0 ? (1.0 / l) * sum : P{};
  ell = nn > 0 ? len / static_cast<double>(nn) : 0;
}

void Surface_fairer::fit_slot(std::size_t s, const Geometry_parameters& gp, bool weights, Slot_geometry& out,
                              Fit_context& ctx, bool gauss) {
  std::vector<const Point_3d*>& gather = ctx.gather;
  std::vector<double>& weights_out = ctx.w;
  const Index v = slot_vertex_[s];
  out.wide_ring.clear();
  P n0p;
  double ell;
  const std::size_t r0 = ring_first_[s], r1 = ring_first_[s + 1];
  const int m = static_cast<int>(r1 - r0) + 1;
  gather.assign(1, &s_.points[static_cast<std::size_t>(v)]);
  for (std::size_t k = r0; k < r1; ++k) gather.push_back(&s_.points[static_cast<std::size_t>(slot_vertex_[ring_[k]])]);
  if (ordered_[s]) {
    ring_frame(gather.data(), (r1 - r0) / 2, n0p, ell);
  } else {
    slot_frame(s, n0p, ell);
  }
  out.ell = ell;
  const Vec3 n0 = to_vec(n0p);
  if (n0.squaredNorm() == 0 || !(ell > 0)) {
    out.fit = Quadric_fit_result();
    return;
  }
  weights_out.assign(static_cast<std::size_t>(m), 0.0);
  if (ctx.fitter.fit(gather.data(), m, n0, ell, 6, gp, out.fit, weights ? weights_out.data() : nullptr, nullptr,
                   gauss || weights))
    return;
  // Rank deficient: the 2-ring within the patch.
  std::vector<std::size_t>& wide = out.wide_ring;
  for (std::size_t k = r0; k < r1; ++k) {
    const std::size_t t = ring_[k];
    if (std::find(wide.begin(), wide.end(), t) == wide.end()) wide.push_back(t);
  }
  for (std::size_t k = r0; k < r1; ++k) {
    const std::size_t t = ring_[k];
    for (std::size_t j = ring_first_[t]; j < ring_first_[t + 1]; ++j) {
      const std::size_t u = ring_[j];
      if (u != s && std::find(wide.begin(), wide.end(), u) == wide.end()) wide.push_back(u);
    }
  }
  gather.assign(1, &s_.points[static_cast<std::size_t>(v)]);
  for (std::size_t t : wide) gather.push_back(&s_.points[static_cast<std::size_t>(slot_vertex_[t])]);
  const int m2 = static_cast<int>(gather.size());
  weights_out.assign(static_cast<std::size_t>(m2), 0.0);
  if (ctx.fitter.fit(gather.data(), m2, n0, ell, 6, gp, out.fit, weights ? weights_out.data() : nullptr, nullptr,
                   gauss || weights)) {
    out.fit.kind = Fit_kind::second_ring;
    ++ctx.wider_ring_fits;
    return;
  }
  wide.clear();
  ++ctx.planar_fits;
  gather.resize(static_cast<std::size_t>(m));
  for (std::size_t k = r0; k < r1; ++k) gather[k - r0 + 1] = &s_.points[static_cast<std::size_t>(slot_vertex_[ring_[k]])];
  weights_out.assign(static_cast<std::size_t>(m), 0.0);
  if (!ctx.fitter.fit(gather.data(), m, n0, ell, 3, gp, out.fit, nullptr, nullptr)) {
    out.fit = Quadric_fit_result();
    out.fit.normal = n0;
  }
}

void Surface_fairer::flow_step(const Surface_smoothing_parameters& p) {
  const Surface_flow f = p.flow;
  const bool fourth = flow_order(f) == 4;
  const double c = p.time_step > 0 ? p.time_step : default_time_step(f);
  const std::size_t ns = slot_vertex_.size();

  // Geometry of the surface vertices (the fits), then for the fourth-order
  // flows H at the curve and fixed vertices of their rings: the mean H of
  // their surface neighbours in the patch (dH/dnu = 0 across the border:
  // keeps a constant H, e.g. a sphere cap, constant; one-sided fits there
  // were measured to feed an undamped oscillation on a noisy plane).
  // Per-step arrays are members, reused from step to step (no allocation
  // and no fresh pages per step).
  std::vector<char>& need = step_need_;
  need.assign(fourth ? ns : 0, 0);
  for (std::size_t s : surface_slots_) {
    if (fourth) {
      need[s] = 1;
      for (std::size_t k = ring_first_[s]; k < ring_first_[s + 1]; ++k) need[ring_[k]] = 1;
    }
  }
  // Only the surface slots' entries are written and read, except H at the
  // border slots of the fourth-order flows (set below): no reset needed for
  // N, Hv, K and L; H and bad are reset.
  std::vector<double>& H = step_H_;
  std::vector<double>& K = step_K_;
  std::vector<double>& L = step_L_;
  std::vector<P>& N = step_N_;
  std::vector<P>& Hv = step_Hv_;
  std::vector<char>& bad = step_bad_;
  H.assign(ns, 0);
  bad.assign(ns, 0);
  K.resize(ns);
  L.resize(ns);
  N.resize(ns);
  Hv.resize(ns);
  std::vector<double>& W = step_W_;         // weights of the surface slots: self + ring
  std::vector<std::size_t>& w_first = step_w_first_;
  std::vector<std::vector<std::size_t>> wide(fourth ? ns : 0);
  std::vector<std::vector<double>> wide_w(fourth ? ns : 0);
  if (fourth) {
    w_first.assign(ns + 1, 0);
    for (std::size_t s = 0; s < ns; ++s)
      w_first[s + 1] = w_first[s] + (s_.vertex_class[static_cast<std::size_t>(slot_vertex_[s])] == Vertex_class::surface
                                         ? ring_first_[s + 1] - ring_first_[s] + 1
                                         : 0);
    W.assign(w_first[ns], 0.0);
  }
  const bool gauss = f != Surface_flow::mcf;  // MCF needs only the mean curvature vector
  auto store = [&](std::size_t s, double ell, const Quadric_fit_result& fit) {
    L[s] = ell;
    H[s] = fit.H;
    K[s] = fit.K;
    N[s] = to_point(fit.normal);
    Hv[s] = to_point(fit.mean_curvature_vector);
    bad[s] = fit.kind == Fit_kind::planar || fit.kind == Fit_kind::failed;
  };
  // The fits run in parallel over blocks of slots, each thread with its own
  // fitter and scratch (Fit_context): every fit depends only on the step's
  // start positions and writes only its own slot's entries, so the result
  // is the same for any number of threads.
  constexpr int lanes = Quadric_fitter::batch_lanes;
  constexpr int max_m = 13;  // the largest batchable ring + 1
  auto fit_range = [&](std::size_t first, std::size_t last) {
    Fit_context& ctx = fit_contexts_->per_thread.local();
    Slot_geometry& g = ctx.g;
    auto fit_one = [&](std::size_t s) {
      fit_slot(s, p.geometry, fourth, g, ctx, gauss);
      store(s, g.ell, g.fit);
      if (fourth) {
        if (g.fit.kind == Fit_kind::second_ring) {
          wide[s] = g.wide_ring;
          wide_w[s] = ctx.w;
        } else if (g.fit.kind == Fit_kind::first_ring) {
          std::copy(ctx.w.begin(), ctx.w.end(), W.begin() + static_cast<std::ptrdiff_t>(w_first[s]));
        }
      }
    };
    // The first-ring fits of the common ring shapes run batch_lanes at a
    // time (Quadric_fitter::fit_batch(): the same bits as one by one, in
    // less time). A fit that fails in the batch (rank deficient) is redone
    // by fit_slot(), which then takes the wider ring as before.
    std::size_t bucket[max_m + 1][lanes];
    int fill[max_m + 1] = {0};
    auto run_batch = [&](int m) {
      const int n = fill[m];
      fill[m] = 0;
      const Point_3d* pts[lanes][max_m];
      const Point_3d* const* pp[lanes];
      Vec3 n0[lanes];
      double ell[lanes];
      double* wD[lanes];
      std::size_t slot[lanes];
      int k = 0;
      for (int i = 0; i < n; ++i) {
        const std::size_t s = bucket[m][i];
        const std::size_t r0 = ring_first_[s];
        pts[k][0] = &s_.points[static_cast<std::size_t>(slot_vertex_[s])];
        for (int j = 1; j < m; ++j) pts[k][j] = &s_.points[static_cast<std::size_t>(slot_vertex_[ring_[r0 + static_cast<std::size_t>(j) - 1]])];
        P n0p;
        ring_frame(pts[k], static_cast<std::size_t>(m - 1) / 2, n0p, ell[k]);
        n0[k] = to_vec(n0p);
        if (n0[k].squaredNorm() == 0 || !(ell[k] > 0)) {  // no frame: fit_slot() gives the failed fit
          fit_one(s);
          continue;
        }
        pp[k] = pts[k];
        wD[k] = fourth ? W.data() + w_first[s] : nullptr;
        slot[k] = s;
        ++k;
      }
      if (k == 0) return;
      Quadric_fit_result res[lanes];
      bool ok[lanes];
      ctx.fitter.fit_batch(k, pp, m, n0, ell, p.geometry, res, ok, fourth ? wD : nullptr, nullptr, gauss || fourth);
      for (int i = 0; i < k; ++i) {
        if (ok[i]) store(slot[i], ell[i], res[i]);
        else fit_one(slot[i]);
      }
    };
    for (std::size_t i = first; i < last; ++i) {
      const std::size_t s = surface_slots_[i];
      const int m = static_cast<int>(ring_first_[s + 1] - ring_first_[s]) + 1;
      if (!ordered_[s] || m > max_m || !Quadric_fitter::batchable(m, 6, p.geometry)) {
        fit_one(s);
        continue;
      }
      bucket[m][fill[m]++] = s;
      if (fill[m] == lanes) run_batch(m);
    }
    for (int m = 0; m <= max_m; ++m)
      if (fill[m] > 0) run_batch(m);
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, surface_slots_.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& r) { fit_range(r.begin(), r.end()); });
  for (Fit_context& ctx : fit_contexts_->per_thread) {
    report_.wider_ring_fits += ctx.wider_ring_fits;
    report_.planar_fits += ctx.planar_fits;
    ctx.wider_ring_fits = ctx.planar_fits = 0;
  }
  if (fourth)
    for (std::size_t s = 0; s < ns; ++s)
      if (need[s] && s_.vertex_class[static_cast<std::size_t>(slot_vertex_[s])] != Vertex_class::surface) {
        double sum = 0;
        int n = 0;
        for (std::size_t k = ring_first_[s]; k < ring_first_[s + 1]; ++k) {
          const std::size_t t = ring_[k];
          if (s_.vertex_class[static_cast<std::size_t>(slot_vertex_[t])] == Vertex_class::surface && !bad[t]) {
            sum += H[t];
            ++n;
          }
        }
        H[s] = n ? sum / n : 0;
      }

  // AMCF: the area-weighted mean H of each patch's surface vertices.
  std::vector<double> hbar(s_.patches.size(), 0);
  if (f == Surface_flow::amcf) {
    std::vector<double> A(ns, 0);
    std::vector<double> num(s_.patches.size(), 0), den(s_.patches.size(), 0);
    for (std::size_t s : surface_slots_) {
      const Index v = slot_vertex_[s];
      // The vertex's share of the area as n_i . dV/dx_i (the bilinear
      // quads' exact volume gradient): h then keeps the discrete volume to
      // first order (the quarter ring area overstates it at staircase corners).
      const double a = std::max(0.0, dot(N[s], volume_gradient(v, slot_patch_[s])));
      A[s] = a;
      num[static_cast<std::size_t>(slot_patch_[s])] += H[s] * a;
      den[static_cast<std::size_t>(slot_patch_[s])] += a;
    }
    for (std::size_t i = 0; i < hbar.size(); ++i) hbar[i] = den[i] > 0 ? num[i] / den[i] : 0;
  }

  // Velocities of the surface vertices, then the moves.
  std::vector<P>& d = step_d_;
  std::vector<double>& ells = step_ells_;
  d.resize(surface_slots_.size());
  ells.resize(surface_slots_.size());
  for (std::size_t i = 0; i < surface_slots_.size(); ++i) {
    const std::size_t s = surface_slots_[i];
    const double ell = L[s];
    ells[i] = ell;
    const double tau = fourth ? c * ell * ell * ell * ell : c * ell * ell;
    P vel{};
    double lapH = 0;
    if (fourth && !bad[s]) {
      if (!wide[s].empty()) {
        lapH = wide_w[s][0] * H[s];
        for (std::size_t k = 0; k < wide[s].size(); ++k) lapH += wide_w[s][k + 1] * H[wide[s][k]];
      } else {
        const double* w = W.data() + w_first[s];
        lapH = w[0] * H[s];
        for (std::size_t k = ring_first_[s]; k < ring_first_[s + 1]; ++k) lapH += w[k - ring_first_[s] + 1] * H[ring_[k]];
      }
    }
    switch (f) {
      case Surface_flow::mcf: vel = 2.0 * Hv[s]; break;
      case Surface_flow::amcf: vel = -(H[s] - hbar[static_cast<std::size_t>(slot_patch_[s])]) * N[s]; break;
      case Surface_flow::sdf: vel = (2.0 * lapH) * N[s]; break;
      case Surface_flow::wf: {
        // The cubic term only where the fit resolves it
        // (willmore_curvature_limit m): beyond 2 m^3 / l_i^3 it is dropped,
        // so an unresolved fin gets no force that outgrows the damping.
        double cubic = 2.0 * H[s] * (H[s] * H[s] - K[s]);
        const double m = p.willmore_curvature_limit;
        if (m > 0 && ell > 0 && !bad[s] && std::fabs(cubic) > 2.0 * m * m * m / (ell * ell * ell)) {
          cubic = 0;
          ++report_.willmore_limited_moves;
        }
        vel = (lapH + cubic) * N[s];
        break;
      }
    }
    if (bad[s]) vel = P{};
    d[i] = tau * vel;
  }
  begin_step();
  if (p.moves.keep_quad_corners_positive || hex_) {
    cert_lengths_.clear();
    for (std::size_t i = 0; i < surface_slots_.size(); ++i)
      cert_lengths_.push_back({slot_vertex_[surface_slots_[i]], move_bound(d[i], ells[i], p.moves)});
    certify_moves(cert_lengths_, p.moves.keep_quad_corners_positive);
  }
  for (std::size_t i = 0; i < surface_slots_.size(); ++i)
    move(slot_vertex_[surface_slots_[i]], d[i], ells[i], p.moves, p.moves.keep_quad_corners_positive, true);
  end_step(p.moves);
  ++report_.flow_steps;
}

namespace {

/// Indexing of a curve's distinct vertices 0..n-1: edge k joins k and k+1
/// (mod n when closed); vertex i has the incoming edge `in(i)` and the
/// outgoing edge i; free vertices are all (closed) or 1..n-2 (open).
struct Curve_index {
  std::size_t n;
  bool closed;
  Curve_index(const Curve& c) : n(c.closed ? c.vertices.size() - 1 : c.vertices.size()), closed(c.closed) {}
  std::size_t edges() const { return closed ? n : n - 1; }
  std::size_t prev(std::size_t i) const { return closed ? (i + n - 1) % n : i - 1; }
  std::size_t next(std::size_t i) const { return closed ? (i + 1) % n : i + 1; }
  std::size_t in(std::size_t i) const { return prev(i); }  // edge prev(i) joins prev(i) and i
  std::size_t first_free() const { return closed ? 0 : 1; }
  std::size_t end_free() const { return closed ? n : n - 1; }
};

} // namespace

void Surface_fairer::curve_diffusion_step(const Curve_fairing_parameters& p) {
  std::vector<std::pair<Index, P>> moves;
  std::vector<double> ells;
  std::vector<std::size_t> moved;  // of a closed curve: the indices of its moving vertices
  for (const Curve& cv : s_.curves) {
    const Curve_index ci(cv);
    if (ci.n < 3) continue;
    auto X = [&](std::size_t i) -> const P& { return s_.points[static_cast<std::size_t>(cv.vertices[i])]; };
    std::vector<P> t(ci.n, P{});
    std::vector<double> L(ci.n, 0);
    for (std::size_t e = 0; e < ci.edges(); ++e) {
      const P d = X(ci.next(e)) - X(e);
      L[e] = norm(d);
      t[e] = L[e] > 0 ? (1.0 / L[e]) * d : P{};
    }
    // Eq. (3)-(4): kappa_i = (t_{i+1} - t_i) / s_i; zero at the fixed ends.
    std::vector<P> kappa(ci.n, P{});
    std::vector<double> si(ci.n, 0);
    for (std::size_t i = ci.first_free(); i < ci.end_free(); ++i) {
      si[i] = 0.5 * (L[ci.in(i)] + L[i]);
      if (si[i] > 0) kappa[i] = (1.0 / si[i]) * (t[i] - t[ci.in(i)]);
    }
    for (std::size_t i = ci.first_free(); i < ci.end_free(); ++i) {
      const double Lm = L[ci.in(i)], Lp = L[i];
      if (!(Lm > 0) || !(Lp > 0) || !(si[i] > 0)) continue;
      // The discrete Laplacian of kappa (Sec. 4.2).
      const P lap = (1.0 / si[i]) * ((1.0 / Lp) * (kappa[ci.next(i)] - kappa[i]) -
                                     (1.0 / Lm) * (kappa[i] - kappa[ci.prev(i)]));
      const double kn = norm(kappa[i]);
      P vel;
      if (kn * si[i] > 1e-9) {
        const P nrm = (1.0 / kn) * kappa[i];
        vel = -dot(lap, nrm) * nrm;  // Eq. (2)
      } else {  // straight here, no principal normal: the part of the Laplacian across the curve
        P T = t[ci.in(i)] + t[i];
        const double tl = norm(T);
        if (tl > 0) T = (1.0 / tl) * T;
        vel = -1.0 * (lap - dot(lap, T) * T);
      }
      const double tau = p.time_step * si[i] * si[i] * si[i] * si[i];
      moves.push_back({cv.vertices[i], tau * vel});
      ells.push_back(si[i]);
      if (cv.closed) moved.push_back(i);
    }
    // A closed curve keeps its (vector) area to first order: the continuous
    // flow preserves the area of a closed plane curve, but on a coarse loop
    // the discrete Laplacian pulls every vertex inwards (a 4-vertex square
    // shrank to a point, automesh's spheres_radius_5). The moves are
    // projected off the area's gradient g_i = (x_{i+1} - x_{i-1}) x N / 2.
    if (cv.closed && !moved.empty()) {
      P area{};
      for (std::size_t i = 0; i < ci.n; ++i) area = area + 0.5 * cross(X(i), X(ci.next(i)));
      const double a = norm(area);
      if (a > 0) {
        const P N = (1.0 / a) * area;
        const std::size_t first = moves.size() - moved.size();
        double dg = 0, gg = 0;
        std::vector<P> g(moved.size());
        for (std::size_t k = 0; k < moved.size(); ++k) {
          g[k] = 0.5 * cross(X(ci.next(moved[k])) - X(ci.prev(moved[k])), N);
          dg += dot(moves[first + k].second, g[k]);
          gg += dot(g[k], g[k]);
        }
        if (gg > 0)
          for (std::size_t k = 0; k < moved.size(); ++k) moves[first + k].second = moves[first + k].second - (dg / gg) * g[k];
      }
      moved.clear();
    }
  }
  begin_step();
  if (p.moves.keep_quad_corners_positive || hex_) {
    cert_lengths_.clear();
    for (std::size_t k = 0; k < moves.size(); ++k)
      cert_lengths_.push_back({moves[k].first, move_bound(moves[k].second, ells[k], p.moves)});
    certify_moves(cert_lengths_, p.moves.keep_quad_corners_positive);
  }
  for (std::size_t k = 0; k < moves.size(); ++k)
    move(moves[k].first, moves[k].second, ells[k], p.moves, p.moves.keep_quad_corners_positive, true);
  end_step(p.moves);
  ++report_.curve_steps;
}

void Surface_fairer::curve_regularization(const Regularization_parameters& p) {
  std::vector<std::pair<Index, P>> moves;
  std::vector<double> ells;
  for (const Curve& cv : s_.curves) {
    const Curve_index ci(cv);
    if (ci.n < 3) continue;
    auto X = [&](std::size_t i) -> const P& { return s_.points[static_cast<std::size_t>(cv.vertices[i])]; };
    double h = 0;  // Eq. (6): the mean edge length of the curve
    for (std::size_t e = 0; e < ci.edges(); ++e) h += norm(X(ci.next(e)) - X(e));
    h /= static_cast<double>(ci.edges());
    for (std::size_t i = ci.first_free(); i < ci.end_free(); ++i) {
      const std::size_t im = ci.prev(i), ip = ci.next(i);
      const P e = quadratic_tangent(X(im), X(i), X(ip));
      const P dp = X(i) - X(ip), dm = X(i) - X(im);
      const double lp = norm(dp), lm = norm(dm);
      if (!(lp > 0) || !(lm > 0)) continue;
      const double delta = (lp - h) * dot(e, dp) / lp + (lm - h) * dot(e, dm) / lm;  // delta(E, e_i), Eq. (8)
      moves.push_back({cv.vertices[i], (-p.curve_time_step * delta) * e});
      ells.push_back(0.5 * (lp + lm));
    }
  }
  const bool quad = p.keep_quad_corners_positive && p.moves.keep_quad_corners_positive;
  begin_step();
  if (quad || hex_) {  // the moves are known in advance here too: certify them
    cert_lengths_.clear();
    for (std::size_t k = 0; k < moves.size(); ++k)
      cert_lengths_.push_back({moves[k].first, move_bound(moves[k].second, ells[k], p.moves)});
    certify_moves(cert_lengths_, quad);
  }
  for (std::size_t k = 0; k < moves.size(); ++k) move(moves[k].first, moves[k].second, ells[k], p.moves, quad, false);
  end_step(p.moves);
}

void Surface_fairer::patch_regularization(const Regularization_parameters& p) {
  // h per patch: sqrt of the mean quad area (Eq. 16), or local (Remark 1).
  // The areas in parallel, then summed in quad order; the moves' directions
  // in parallel too (each slot writes its own), then the moves in order.
  std::vector<double> qarea(s_.quads.size());
  std::vector<double> parea(s_.patches.size(), 0);
  std::vector<std::size_t> pcount(s_.patches.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s_.quads.size(), 2048), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const auto& q = s_.quads[i].vertices;
      qarea[i] = quad_area(s_.points[q[0]], s_.points[q[1]], s_.points[q[2]], s_.points[q[3]]);
    }
  });
  for (std::size_t i = 0; i < s_.quads.size(); ++i) {
    parea[static_cast<std::size_t>(s_.quads[i].patch)] += qarea[i];
    ++pcount[static_cast<std::size_t>(s_.quads[i].patch)];
  }
  const double sqrt2 = std::sqrt(2.0);
  std::vector<P> d(surface_slots_.size(), P{});
  std::vector<double> ells(surface_slots_.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, surface_slots_.size(), 512),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<double> dets;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t s = surface_slots_[i];
      if (!ordered_[s]) continue;
      const Index v = slot_vertex_[s];
      const int patch = slot_patch_[s];
      const P x = s_.points[static_cast<std::size_t>(v)];
      const P n = area_normal(v, patch);
      if (dot(n, n) == 0) continue;
      const std::size_t r0 = ring_first_[s], nn = (ring_first_[s + 1] - r0) / 2;
      double h;
      if (p.local_h) {
        double a = 0;
        int k = 0;
        for (std::size_t j = vq_first_[static_cast<std::size_t>(v)]; j < vq_first_[static_cast<std::size_t>(v) + 1]; ++j)
          if (s_.quads[vq_[j]].patch == patch) { a += qarea[vq_[j]]; ++k; }
        h = std::sqrt(a / k);
      } else {
        h = std::sqrt(parea[static_cast<std::size_t>(patch)] / static_cast<double>(pcount[static_cast<std::size_t>(patch)]));
      }
      if (!(h > 0)) continue;
      auto nb = [&](std::size_t j) -> const P& { return s_.points[static_cast<std::size_t>(slot_vertex_[ring_[r0 + j]])]; };
      auto opp = [&](std::size_t j) -> const P& { return s_.points[static_cast<std::size_t>(slot_vertex_[ring_[r0 + nn + j]])]; };
      P grad{};
      double J = 0;
      dets.resize(nn);
      for (std::size_t j = 0; j < nn; ++j) {
        dets[j] = dot(cross(nb(j) - x, nb((j + 1) % nn) - x), n);
        J += dets[j];
      }
      J /= static_cast<double>(nn);
      const double lambda2 = p.lambda2 / (h * h);
      double ell = 0;
      for (std::size_t j = 0; j < nn; ++j) {
        const P e = x - nb(j), g = x - opp(j);
        const double le = norm(e), lg = norm(g);
        ell += le;
        if (le > 0) grad = grad + ((le - h) / le) * e;
        if (lg > 0) grad = grad + (p.lambda1 * (lg - sqrt2 * h) / lg) * g;
        grad = grad + (lambda2 * (dets[j] - J)) * cross(nb(j) - nb((j + 1) % nn), n);
      }
      ells[i] = ell / static_cast<double>(nn);
      const P tangential = grad - dot(grad, n) * n;  // Eq. (18): both tangent directions
      d[i] = (-p.time_step) * tangential;
    }
  });
  const bool quad = p.keep_quad_corners_positive && p.moves.keep_quad_corners_positive;
  begin_step();
  if (quad || hex_) {  // the moves are known in advance here too: certify them
    cert_lengths_.clear();
    for (std::size_t i = 0; i < surface_slots_.size(); ++i)
      if (ells[i] > 0) cert_lengths_.push_back({slot_vertex_[surface_slots_[i]], move_bound(d[i], ells[i], p.moves)});
    certify_moves(cert_lengths_, quad);
  }
  for (std::size_t i = 0; i < surface_slots_.size(); ++i)
    if (ells[i] > 0) move(slot_vertex_[surface_slots_[i]], d[i], ells[i], p.moves, quad, false);
  end_step(p.moves);
}

void Surface_fairer::regularize_iteration(const Regularization_parameters& p) {
  if (p.curves) curve_regularization(p);
  if (p.patches) patch_regularization(p);
  ++report_.regularization_iterations;
}

void Surface_fairer::record_history() {
  report_.area_history.push_back(surface_area(s_));
  const std::map<int, double> volumes = enclosed_volumes(s_);
  double v = 0, change = 0;
  for (const auto& kv : volumes) v += kv.second;
  if (report_.material_volume_change_history.empty()) history_volumes_ = volumes;
  for (const auto& kv : history_volumes_) {
    const auto it = volumes.find(kv.first);
    const double now = it != volumes.end() ? it->second : 0.0;
    if (kv.second != 0) change = std::max(change, std::fabs(now - kv.second) / std::fabs(kv.second));
  }
  report_.volume_history.push_back(v);
  report_.material_volume_change_history.push_back(change);
}

void Surface_fairer::follow_interior(int passes, int halvings) {
  if (!hex_ || passes <= 0) return;
  const std::size_t n = hex_->points.size();
  if (interior_nb_.size() != n) {
    interior_nb_.assign(n, {});
    interior_pinned_.assign(n, 0);
    auto is = [&](std::size_t v, Vertex_class c) { return v < s_.vertex_class.size() && s_.vertex_class[v] == c; };
    for (const Hex& h : hex_->hexes) {
      for (const auto& e : hex_edges) {
        const std::size_t a = static_cast<std::size_t>(h[e[0]]), b = static_cast<std::size_t>(h[e[1]]);
        if (is(a, Vertex_class::interior)) interior_nb_[a].push_back(h[e[1]]);
        if (is(b, Vertex_class::interior)) interior_nb_[b].push_back(h[e[0]]);
      }
      // The hexes at a fixed vertex (which never moves) keep their interior
      // vertices: there the guard holds the curves' ends as without the
      // following (measured: on the demo 98 / 95 negative hex / quad corners
      // at the end with it, 108 / 91 when they follow too).
      if (std::any_of(h.begin(), h.end(), [&](Index u) { return is(static_cast<std::size_t>(u), Vertex_class::fixed); }))
        for (Index u : h) interior_pinned_[static_cast<std::size_t>(u)] = 1;
    }
    for (auto& l : interior_nb_) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
  }
  // The displacement of every surface vertex since prepare(), extended into
  // the interior by Jacobi sweeps from zero (as the pipeline's unguarded
  // carry of the interior; the interior vertices' own moves do not enter it,
  // so a refused move is tried again toward the same target next time).
  // An interior vertex next to the surface (a pillow copy) takes the mean
  // displacement of its surface neighbours whole, so that the thin layer
  // behind the boundary keeps its thickness; the Jacobi sweeps start behind it.
  std::vector<P> disp(n, P{}), next(n, P{});
  std::vector<char> known(n, 0);  // 1: surface, 2: next to it (set before the sweeps)
  for (std::size_t v = 0; v < n; ++v)
    if (interior_nb_[v].empty()) {
      disp[v] = hex_->points[v] - start_hex_points_[v];
      known[v] = 1;
    }
  for (std::size_t v = 0; v < n; ++v) {
    if (known[v]) continue;
    P m{};
    int k = 0;
    for (Index u : interior_nb_[v])
      if (interior_nb_[static_cast<std::size_t>(u)].empty()) {
        m = m + disp[static_cast<std::size_t>(u)];
        ++k;
      }
    if (k > 0) {
      disp[v] = (1.0 / k) * m;  // reads only surface entries, which stay as they are
      known[v] = 2;
    }
  }
  next = disp;
  for (int pass = 0; pass < passes; ++pass) {
    // A Jacobi sweep: each entry from the last sweep's, in parallel.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t v = r.begin(); v != r.end(); ++v) {
        const auto& nb = interior_nb_[v];
        if (known[v]) continue;
        P m{};
        for (Index u : nb) m = m + disp[static_cast<std::size_t>(u)];
        next[v] = (1.0 / static_cast<double>(nb.size())) * m;
      }
    });
    disp.swap(next);
    for (std::size_t v = 0; v < n; ++v)
      if (known[v]) next[v] = disp[v];
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (interior_nb_[v].empty() || interior_pinned_[v]) continue;
    P d = (start_hex_points_[v] + disp[v]) - hex_->points[v];
    double len = norm(d);
    if (!(len > 0) || !std::isfinite(len)) continue;
    bool done = false;
    for (int k = 0; k <= halvings && !done; ++k, d = 0.5 * d, len *= 0.5) {
      const P target = hex_->points[v] + d;
      if (!hex_move_ok(static_cast<Index>(v), target)) continue;
      hex_->points[v] = target;
      if (v < s_.points.size()) s_.points[v] = target;  // the surface's copy of the vertex, unused by its quads
      move_sum_[v] += len * (1 + 1e-12);  // keeps the hex certificates sound
      ++report_.interior_moves;
      done = true;
    }
    if (!done) ++report_.interior_refused_moves;
  }
}

void Surface_fairer::restore() {
  s_.points = start_points_;
  if (hex_) hex_->points = start_hex_points_;
  // The kept certificates are for the positions before the restore.
  std::fill(quad_rho_.begin(), quad_rho_.end(), -1.0);
  std::fill(hex_rho_.begin(), hex_rho_.end(), -1.0);
}

void Surface_fairer::finish() {
  double m = 0;
  for (std::size_t v = 0; v < s_.points.size() && v < start_points_.size(); ++v)
    if (s_.vertex_class[v] != Vertex_class::interior) m = std::max(m, norm(s_.points[v] - start_points_[v]));
  report_.max_displacement = m;
}

} // namespace internal
} // namespace hexflow
