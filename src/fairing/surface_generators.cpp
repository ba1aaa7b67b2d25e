// Analytic and voxel quad surfaces for tests, examples and benchmarks.

#include <hexflow/internal/hex_ordering.h>
#include <hexflow/surface_generators.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

namespace hexflow {
namespace {

constexpr double pi = 3.14159265358979323846;

void finish(Quad_surface& s, const Surface_classification_options& o = Surface_classification_options()) {
  Patch p;
  p.material = 0;
  p.other_material = -1;
  p.quads = s.quads.size();
  s.patches.assign(1, p);
  const Surface_build_report r = classify_quad_surface(s, o);
  if (!r.ok()) throw std::logic_error("surface generator: " + r.message);
}

void add_quad(Quad_surface& s, Index a, Index b, Index c, Index d) {
  Boundary_quad q;
  q.vertices = {{a, b, c, d}};
  q.patch = 0;
  s.quads.push_back(q);
}

} // namespace

Quad_surface make_cube_sphere(int n, double radius, const Point_3d& centre) {
  if (n < 1 || !(radius > 0)) throw std::invalid_argument("make_cube_sphere: n >= 1 and radius > 0");
  Quad_surface s;
  // Vertices are identified by their integer cube coordinates (in [-n, n],
  // two per axis step), so that the faces share their edges exactly.
  std::map<std::tuple<int, int, int>, Index> ids;
  auto vertex = [&](int X, int Y, int Z) {
    auto key = std::make_tuple(X, Y, Z);
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    // Equiangular: tan of the angle on each axis of the face.
    const int c[3] = {X, Y, Z};
    double p[3];
    for (int k = 0; k < 3; ++k) {
      const bool on_face = c[k] == n || c[k] == -n;
      p[k] = on_face ? (c[k] > 0 ? 1.0 : -1.0) : std::tan(0.25 * pi * static_cast<double>(c[k]) / n);
    }
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    const Index id = static_cast<Index>(s.points.size());
    s.points.push_back({{centre[0] + radius * p[0] / l, centre[1] + radius * p[1] / l, centre[2] + radius * p[2] / l}});
    ids[key] = id;
    return id;
  };
  // Face of axis `a` at sign `sg`: (u, v) along the two other axes, ordered
  // so that the quads face outwards.
  for (int a = 0; a < 3; ++a)
    for (int sg = -1; sg <= 1; sg += 2) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int ii, int jj) {
            int q[3];
            q[a] = sg * n;
            q[b] = -n + 2 * ii;
            q[c] = -n + 2 * jj;
            return vertex(q[0], q[1], q[2]);
          };
          // e_b x e_c = e_a: counter-clockwise in (b, c) faces +a.
          if (sg > 0)
            add_quad(s, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
          else
            add_quad(s, at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
        }
    }
  finish(s);
  return s;
}

Quad_surface make_cylinder(int around, int along, double radius, double length) {
  if (around < 3 || along < 1 || !(radius > 0) || !(length > 0))
    throw std::invalid_argument("make_cylinder: around >= 3, along >= 1, radius and length > 0");
  Quad_surface s;
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double t = 2 * pi * i / around;
      s.points.push_back({{radius * std::cos(t), radius * std::sin(t), length * j / along}});
    }
  auto id = [&](int i, int j) { return static_cast<Index>(j * around + (i % around)); };
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) add_quad(s, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  finish(s);
  return s;
}

Quad_surface make_height_field(int nx, int ny, double spacing, const std::function<double(double, double)>& height) {
  if (nx < 1 || ny < 1 || !(spacing > 0)) throw std::invalid_argument("make_height_field: nx, ny >= 1, spacing > 0");
  Quad_surface s;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = spacing * i, y = spacing * j;
      s.points.push_back({{x, y, height(x, y)}});
    }
  auto id = [&](int i, int j) { return static_cast<Index>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) add_quad(s, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  Surface_classification_options o;
  o.fixed_vertices = {id(0, 0), id(nx, 0), id(nx, ny), id(0, ny)};
  finish(s, o);
  return s;
}

Quad_surface make_voxel_ball_surface(Index n, double radius) {
  if (n < 1 || !(radius > 0)) throw std::invalid_argument("make_voxel_ball_surface: n >= 1 and radius > 0");
  const double h = static_cast<double>(n) / 2;
  auto inside = [&](Index i, Index j, Index k) {
    if (i < 0 || j < 0 || k < 0 || i >= n || j >= n || k >= n) return false;
    const double x = static_cast<double>(i) + 0.5 - h, y = static_cast<double>(j) + 0.5 - h,
                 z = static_cast<double>(k) + 0.5 - h;
    return std::sqrt(x * x + y * y + z * z) < radius;  // as make_nested_spheres
  };
  Quad_surface s;
  const Index p = n + 1;
  std::unordered_map<Index, Index> ids;
  std::vector<Index> grid_of;  // grid index of each created vertex
  // Neighbour offset of each face of internal::hex_faces (outward normal).
  const int off[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  struct Face {
    Index g[4];
  };
  std::vector<Face> faces;
  for (Index k = 0; k < n; ++k)
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) {
        if (!inside(i, j, k)) continue;
        for (int f = 0; f < 6; ++f) {
          if (inside(i + off[f][0], j + off[f][1], k + off[f][2])) continue;
          Face face;
          for (int c = 0; c < 4; ++c) {
            const auto& uvw = internal::corner_uvw[static_cast<std::size_t>(internal::hex_faces[static_cast<std::size_t>(f)][static_cast<std::size_t>(c)])];
            face.g[c] = (i + uvw[0]) + p * ((j + uvw[1]) + p * (k + uvw[2]));
          }
          faces.push_back(face);
        }
      }
  // Vertices numbered in grid order.
  for (const Face& f : faces)
    for (Index g : f.g) ids.emplace(g, 0);
  grid_of.reserve(ids.size());
  for (const auto& kv : ids) grid_of.push_back(kv.first);
  std::sort(grid_of.begin(), grid_of.end());
  for (std::size_t v = 0; v < grid_of.size(); ++v) {
    ids[grid_of[v]] = static_cast<Index>(v);
    const Index g = grid_of[v];
    s.points.push_back({{static_cast<double>(g % p), static_cast<double>((g / p) % p), static_cast<double>(g / (p * p))}});
  }
  s.quads.reserve(faces.size());
  for (const Face& f : faces) add_quad(s, ids[f.g[0]], ids[f.g[1]], ids[f.g[2]], ids[f.g[3]]);
  finish(s);
  return s;
}

} // namespace hexflow
