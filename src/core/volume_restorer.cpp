// internal::restore_material_volumes: least-norm patch offsets that give each
// material its target volume back (see internal/Volume_restorer.h).

#include <hexflow/internal/Volume_restorer.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/quality.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hexflow {
namespace internal {
namespace {

double max_relative(const std::map<int, double>& target, const std::map<int, double>& now) {
  double c = 0;
  for (const auto& [m, v] : target) {
    const auto it = now.find(m);
    if (it == now.end() || v == 0) continue;
    c = std::max(c, std::fabs((it->second - v) / v));
  }
  return c;
}

Point_3d sub(const Point_3d& a, const Point_3d& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
Point_3d cross(const Point_3d& a, const Point_3d& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
double norm(const Point_3d& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

} // namespace

Volume_restoration_report restore_material_volumes(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                                   const std::map<int, double>& target, double tolerance,
                                                   int max_iterations, double max_offset_fraction) {
  Volume_restoration_report r;
  const std::size_t n = mesh.points.size();
  const std::size_t np = boundary.patches.size();
  r.max_relative_change_before = r.max_relative_change_after = max_relative(target, material_volumes(mesh));
  if (boundary.vertex_class.size() != n || boundary.vertex_patch.size() != n) return r;

  // Materials (rows) and movable patches (columns).
  std::map<int, int> row;
  for (const auto& e : target) row.emplace(e.first, static_cast<int>(row.size()));
  std::vector<int> column(np, -1);
  int columns = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const Patch& pa = boundary.patches[p];
    if (pa.other_material < 0 && pa.box_side != no_box_side) continue;  // a box side stays planar
    if (!row.count(pa.material) || (pa.other_material >= 0 && !row.count(pa.other_material))) continue;
    column[p] = columns++;
  }
  if (columns == 0) return r;

  // vertex -> hexes (for the validity check)
  std::vector<std::size_t> first(n + 1, 0);
  for (const Hex& h : mesh.hexes)
    for (Index v : h) ++first[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  std::vector<Index> at(first[n]);
  {
    std::vector<std::size_t> fill(first.begin(), first.end() - 1);
    for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
      for (int c = 0; c < 8; ++c) at[fill[static_cast<std::size_t>(mesh.hexes[h][c])]++] = static_cast<Index>(8 * h + c);
  }
  auto corners_ok = [&](Index v, const Point_3d& p) {
    const Point_3d old = mesh.points[static_cast<std::size_t>(v)];
    bool ok = true;
    for (std::size_t i = first[static_cast<std::size_t>(v)]; i < first[static_cast<std::size_t>(v) + 1] && ok; ++i) {
      const Index h = at[i] / 8;
      mesh.points[static_cast<std::size_t>(v)] = old;
      const Hex_corners before = hex_corner_metrics(hex_points(mesh, h));
      mesh.points[static_cast<std::size_t>(v)] = p;
      const Hex_corners after = hex_corner_metrics(hex_points(mesh, h));
      for (int k = 0; k < 8; ++k)
        if (before.jacobian[k] > 0 && !(after.jacobian[k] > 0)) ok = false;
    }
    mesh.points[static_cast<std::size_t>(v)] = old;
    return ok;
  };

  std::vector<char> touched(np, 0);
  for (int it = 0; it < max_iterations; ++it) {
    const std::map<int, double> now = material_volumes(mesh);
    if (max_relative(target, now) <= tolerance) break;
    // Vertex normals (out of the patch's `material`) and carried areas, per surface vertex.
    std::vector<Point_3d> normal(n, Point_3d{{0, 0, 0}});
    std::vector<double> edge(np, 0);
    std::vector<std::size_t> edges(np, 0);
    for (const Boundary_quad& q : boundary.quads) {
      if (q.patch < 0 || column[static_cast<std::size_t>(q.patch)] < 0) continue;
      const Point_3d& x0 = mesh.points[static_cast<std::size_t>(q.vertices[0])];
      const Point_3d& x1 = mesh.points[static_cast<std::size_t>(q.vertices[1])];
      const Point_3d& x2 = mesh.points[static_cast<std::size_t>(q.vertices[2])];
      const Point_3d& x3 = mesh.points[static_cast<std::size_t>(q.vertices[3])];
      const Point_3d a = cross(sub(x2, x0), sub(x3, x1));  // twice the vector area
      for (int k = 0; k < 4; ++k) {
        Point_3d& nv = normal[static_cast<std::size_t>(q.vertices[k])];
        for (int c = 0; c < 3; ++c) nv[c] += a[c] / 8;  // a quarter of the quad's vector area
        edge[static_cast<std::size_t>(q.patch)] +=
            norm(sub(mesh.points[static_cast<std::size_t>(q.vertices[(k + 1) % 4])], mesh.points[static_cast<std::size_t>(q.vertices[k])]));
      }
      edges[static_cast<std::size_t>(q.patch)] += 4;
    }
    // J and the weights A_P (the volume a unit offset of P's surface vertices sweeps).
    std::vector<double> area(static_cast<std::size_t>(columns), 0);
    for (std::size_t v = 0; v < n; ++v) {
      if (boundary.vertex_class[v] != Vertex_class::surface) continue;
      const int p = boundary.vertex_patch[v];
      if (p < 0 || column[static_cast<std::size_t>(p)] < 0) continue;
      area[static_cast<std::size_t>(column[static_cast<std::size_t>(p)])] += norm(normal[v]);
    }
    const int nm = static_cast<int>(row.size());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nm, columns);
    Eigen::VectorXd d(nm), w(columns);
    for (const auto& [m, i] : row) d[i] = target.at(m) - (now.count(m) ? now.at(m) : 0.0);
    for (std::size_t p = 0; p < np; ++p) {
      const int c = column[p];
      if (c < 0) continue;
      const double a = area[static_cast<std::size_t>(c)];
      w[c] = a > 0 ? a : 1;
      J(row.at(boundary.patches[p].material), c) += a;
      if (boundary.patches[p].other_material >= 0) J(row.at(boundary.patches[p].other_material), c) -= a;
    }
    // delta = W^-1 J^T (J W^-1 J^T)^+ d
    const Eigen::MatrixXd JW = J * w.cwiseInverse().asDiagonal();
    const Eigen::MatrixXd M = JW * J.transpose();
    const Eigen::VectorXd y = M.completeOrthogonalDecomposition().solve(d);
    const Eigen::VectorXd delta = JW.transpose() * y;
    // Apply, clamped, keeping every valid hex corner valid.
    std::vector<double> offset(np, 0);
    for (std::size_t p = 0; p < np; ++p) {
      const int c = column[p];
      if (c < 0 || !std::isfinite(delta[c])) continue;
      const double h = edges[p] ? edge[p] / static_cast<double>(edges[p]) : 0;
      offset[p] = std::clamp(delta[c], -max_offset_fraction * h, max_offset_fraction * h);
      if (offset[p] != 0) touched[p] = 1;
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (boundary.vertex_class[v] != Vertex_class::surface) continue;
      const int p = boundary.vertex_patch[v];
      if (p < 0 || offset[static_cast<std::size_t>(p)] == 0) continue;
      const double l = norm(normal[v]);
      if (!(l > 0)) continue;
      double s = offset[static_cast<std::size_t>(p)] / l;
      bool moved = false;
      for (int k = 0; k < 4 && !moved; ++k, s *= 0.5) {
        const Point_3d& x = mesh.points[v];
        const Point_3d to{{x[0] + s * normal[v][0], x[1] + s * normal[v][1], x[2] + s * normal[v][2]}};
        if (corners_ok(static_cast<Index>(v), to)) {
          mesh.points[v] = to;
          moved = true;
        }
      }
      if (!moved) ++r.moves_refused;
    }
    ++r.iterations;
  }
  r.patches_moved = static_cast<std::size_t>(std::count(touched.begin(), touched.end(), 1));
  r.max_relative_change_after = max_relative(target, material_volumes(mesh));
  return r;
}

} // namespace internal
} // namespace hexflow
