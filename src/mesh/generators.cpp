// Structured test and demo meshes.

#include <hexflow/generators.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <set>

namespace hexflow {

Hex_mesh_data make_grid(Index nx, Index ny, Index nz, const Material_function& material,
                        const Point_3d& spacing, const Point_3d& origin) {
  if (nx < 1 || ny < 1 || nz < 1) throw std::invalid_argument("make_grid: every dimension must be >= 1");
  Hex_mesh_data m;
  const Index px = nx + 1, py = ny + 1, pz = nz + 1;
  auto pid = [&](Index i, Index j, Index k) { return i + px * (j + py * k); };
  std::vector<Index> id(static_cast<std::size_t>(px * py * pz), -1);
  m.hexes.reserve(static_cast<std::size_t>(nx * ny * nz));
  m.materials.reserve(static_cast<std::size_t>(nx * ny * nz));
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j)
      for (Index i = 0; i < nx; ++i) {
        const Point_3d c = {{origin[0] + (static_cast<double>(i) + 0.5) * spacing[0],
                             origin[1] + (static_cast<double>(j) + 0.5) * spacing[1],
                             origin[2] + (static_cast<double>(k) + 0.5) * spacing[2]}};
        const int mat = material(c, i, j, k);
        if (mat < 0) continue;
        const Index g[8] = {pid(i, j, k),         pid(i + 1, j, k),         pid(i + 1, j + 1, k),
                            pid(i, j + 1, k),     pid(i, j, k + 1),         pid(i + 1, j, k + 1),
                            pid(i + 1, j + 1, k + 1), pid(i, j + 1, k + 1)};
        Hex h;
        for (int c8 = 0; c8 < 8; ++c8) {
          Index& v = id[static_cast<std::size_t>(g[c8])];
          if (v < 0) {
            v = static_cast<Index>(m.points.size());
            const Index gi = g[c8] % px, gj = (g[c8] / px) % py, gk = g[c8] / (px * py);
            m.points.push_back({{origin[0] + static_cast<double>(gi) * spacing[0],
                                 origin[1] + static_cast<double>(gj) * spacing[1],
                                 origin[2] + static_cast<double>(gk) * spacing[2]}});
          }
          h[c8] = v;
        }
        m.hexes.push_back(h);
        m.materials.push_back(mat);
      }
  return m;
}

Hex_mesh_data make_eight_material_cube(Index n) {
  if (n < 2 || n % 2 != 0) throw std::invalid_argument("make_eight_material_cube: n must be even and >= 2");
  const double half = static_cast<double>(n) / 2;
  return make_grid(n, n, n, [half](const Point_3d& c, Index, Index, Index) {
    return 4 * (c[2] > half) + 2 * (c[1] > half) + (c[0] > half);
  });
}

Hex_mesh_data make_voronoi_polycrystal(Index n, int grains, std::uint64_t seed, std::vector<Point_3d>* seeds_out) {
  if (grains < 1) throw std::invalid_argument("make_voronoi_polycrystal: grains must be >= 1");
  Random rng(seed);
  std::vector<Point_3d> seeds(static_cast<std::size_t>(grains));
  const double L = static_cast<double>(n);
  for (Point_3d& s : seeds) s = {{rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)}};
  if (seeds_out) *seeds_out = seeds;
  return make_grid(n, n, n, [&seeds](const Point_3d& c, Index, Index, Index) {
    int best = 0;
    double bd = HUGE_VAL;
    for (std::size_t g = 0; g < seeds.size(); ++g) {
      const double dx = c[0] - seeds[g][0], dy = c[1] - seeds[g][1], dz = c[2] - seeds[g][2];
      const double d = dx * dx + dy * dy + dz * dz;
      if (d < bd) { bd = d; best = static_cast<int>(g); }
    }
    return best;
  });
}

Hex_mesh_data make_nested_spheres(Index n, const std::vector<double>& radii, bool void_outside) {
  if (radii.empty()) throw std::invalid_argument("make_nested_spheres: no radius");
  const double h = static_cast<double>(n) / 2;
  return make_grid(n, n, n, [&](const Point_3d& c, Index, Index, Index) {
    const double r = std::sqrt((c[0] - h) * (c[0] - h) + (c[1] - h) * (c[1] - h) + (c[2] - h) * (c[2] - h));
    int inside = 0;
    for (double R : radii) inside += r < R;
    if (void_outside && inside == 0) return -1;
    return inside;
  });
}

void perturb_vertices(Hex_mesh_data& mesh, double amplitude, std::uint64_t seed) {
  if (mesh.points.empty()) return;
  Point_3d lo = mesh.points[0], hi = mesh.points[0];
  for (const Point_3d& p : mesh.points)
    for (int i = 0; i < 3; ++i) { lo[i] = std::min(lo[i], p[i]); hi[i] = std::max(hi[i], p[i]); }
  const double tol = 1e-9 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  Random rng(seed);
  for (Point_3d& p : mesh.points) {
    double d[3];
    do {  // uniform in the unit ball
      for (double& x : d) x = rng.uniform(-1, 1);
    } while (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 1);
    for (int i = 0; i < 3; ++i) {
      const bool on_side = std::abs(p[i] - lo[i]) < tol || std::abs(p[i] - hi[i]) < tol;
      if (!on_side) p[i] += amplitude * d[i];
    }
  }
}

Hex_mesh_data make_snapped_polycrystal(Index n, int grains, std::uint64_t seed, double noise, double max_move,
                                       std::vector<Point_3d>* seeds) {
  std::vector<Point_3d> own;
  std::vector<Point_3d>& s = seeds ? *seeds : own;
  Hex_mesh_data mesh = make_voronoi_polycrystal(n, grains, seed, &s);
  snap_to_voronoi_interfaces(mesh, s, noise, 2, max_move);
  return mesh;
}

std::size_t snap_to_voronoi_interfaces(Hex_mesh_data& mesh, const std::vector<Point_3d>& seeds, double noise,
                                       std::uint64_t seed, double max_move) {
  if (mesh.points.empty()) return 0;
  // Materials around each vertex.
  std::vector<std::vector<int>> around(mesh.points.size());
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    for (Index v : mesh.hexes[h]) {
      auto& a = around[static_cast<std::size_t>(v)];
      if (std::find(a.begin(), a.end(), mesh.materials[h]) == a.end()) a.push_back(mesh.materials[h]);
    }
  Point_3d lo = mesh.points[0], hi = mesh.points[0];
  for (const Point_3d& p : mesh.points)
    for (int i = 0; i < 3; ++i) { lo[i] = std::min(lo[i], p[i]); hi[i] = std::max(hi[i], p[i]); }
  const double tol = 1e-9 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  Random rng(seed);
  std::size_t moved = 0;
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    std::vector<int> g = around[v];
    if (g.size() < 2) continue;
    std::sort(g.begin(), g.end());
    for (int m : g) if (m < 0 || static_cast<std::size_t>(m) >= seeds.size()) throw std::invalid_argument("snap_to_voronoi_interfaces: material without a seed");
    // Constraints n_i . x = c_i: bisector planes and box sides.
    std::vector<std::array<double, 4>> planes;
    const Point_3d& s0 = seeds[static_cast<std::size_t>(g[0])];
    for (std::size_t i = 1; i < g.size(); ++i) {
      const Point_3d& si = seeds[static_cast<std::size_t>(g[i])];
      const double n[3] = {si[0] - s0[0], si[1] - s0[1], si[2] - s0[2]};
      const double c = 0.5 * (n[0] * (si[0] + s0[0]) + n[1] * (si[1] + s0[1]) + n[2] * (si[2] + s0[2]));
      planes.push_back({{n[0], n[1], n[2], c}});
    }
    const Point_3d x0 = mesh.points[v];
    for (int a = 0; a < 3; ++a)
      if (std::abs(x0[a] - lo[a]) < tol || std::abs(x0[a] - hi[a]) < tol) {
        std::array<double, 4> p{{0, 0, 0, x0[a]}};
        p[static_cast<std::size_t>(a)] = 1;
        planes.push_back(p);
      }
    // Nearest point on the planes: x = x0 - N^T (N N^T)^+ (N x0 - c), with a
    // small Gram-Schmidt so that dependent planes are dropped.
    std::vector<std::array<double, 4>> basis;
    for (auto p : planes) {
      for (const auto& b : basis) {
        const double d = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
        for (int k = 0; k < 4; ++k) p[static_cast<std::size_t>(k)] -= d * b[static_cast<std::size_t>(k)];
      }
      const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      if (l < 1e-9) continue;
      for (double& c : p) c /= l;
      basis.push_back(p);
      if (basis.size() == 3) break;
    }
    Point_3d x = x0;
    for (const auto& b : basis) {
      const double r = b[0] * x[0] + b[1] * x[1] + b[2] * x[2] - b[3];
      for (int k = 0; k < 3; ++k) x[static_cast<std::size_t>(k)] -= r * b[static_cast<std::size_t>(k)];
    }
    const double d = std::sqrt((x[0] - x0[0]) * (x[0] - x0[0]) + (x[1] - x0[1]) * (x[1] - x0[1]) + (x[2] - x0[2]) * (x[2] - x0[2]));
    if (d > max_move) continue;
    double e[3];
    do { for (double& t : e) t = rng.uniform(-1, 1); } while (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > 1);
    for (int k = 0; k < 3; ++k) {
      const bool on_side = std::abs(x0[k] - lo[k]) < tol || std::abs(x0[k] - hi[k]) < tol;
      x[static_cast<std::size_t>(k)] += on_side ? 0 : noise * e[k];
    }
    mesh.points[v] = x;
    ++moved;
  }
  return moved;
}

} // namespace hexflow
