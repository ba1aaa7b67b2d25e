#ifndef HEXFLOW_GENERATORS_H
#define HEXFLOW_GENERATORS_H

/// \file generators.h
/// Test and demo data: structured grids whose cells get a material from a
/// function (the paper's 8-material cube, Voronoi polycrystals, nested
/// spheres), and seeded vertex perturbation. Deterministic on every platform
/// (own random generator, no std distributions).

#include <hexflow/Hex_mesh_data.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace hexflow {

/// Material of the grid cell (i, j, k) whose centre is `centre`; a negative
/// value leaves the cell empty (a void: no hex).
using Material_function = std::function<int(const Point_3d& centre, Index i, Index j, Index k)>;

/// An nx x ny x nz grid of hexes of size `spacing` starting at `origin`,
/// cells in x-fastest order, each with `material(centre, i, j, k)`. Vertices
/// not used by any hex (around voids) are not created.
Hex_mesh_data make_grid(Index nx, Index ny, Index nz, const Material_function& material,
                        const Point_3d& spacing = {{1, 1, 1}}, const Point_3d& origin = {{0, 0, 0}});

/// The paper's Fig. 1: the cube [0, n]^3 (n even, unit cells) made of eight
/// materials 0..7, one per octant (material = 4*(z >= n/2) + 2*(y >= n/2) + (x >= n/2)).
Hex_mesh_data make_eight_material_cube(Index n);

/// A voxel polycrystal on the cube [0, n]^3 (unit cells): `grains` seeds
/// drawn uniformly from `seed`, material of a cell = index of its nearest seed
/// (0-based). The seeds are returned in `seeds` if not null.
Hex_mesh_data make_voronoi_polycrystal(Index n, int grains, std::uint64_t seed,
                                       std::vector<Point_3d>* seeds = nullptr);

/// Concentric spheres centred in the cube [0, n]^3 (unit cells) with radii
/// `radii` (absolute, increasing): a cell whose centre is inside k spheres gets
/// material k (0 outside all of them). With `void_outside`, cells outside the
/// largest sphere are left empty (a staircase ball).
Hex_mesh_data make_nested_spheres(Index n, const std::vector<double>& radii, bool void_outside = false);

/// Moves every vertex by a random vector of length <= `amplitude` (uniform in
/// the ball), reproducibly from `seed`. Vertices on a side of the bounding
/// box move only within that side's plane (box corners and edges stay on
/// them), so the domain box is kept.
void perturb_vertices(Hex_mesh_data& mesh, double amplitude, std::uint64_t seed);

/// Moves every interface vertex of a voxel polycrystal onto the true grain
/// boundary of the Voronoi diagram of `seeds` (material g = seed g): a vertex
/// between grains G = {g0, g1, ...} goes to the point nearest to it on all
/// bisector planes of (g0, gi) (a plane, a triple line or a quadruple point),
/// vertices on the bounding box staying on their box sides. Moves longer
/// than `max_move` are skipped. Then `noise` (uniform in a ball, from `seed`)
/// is added to the moved vertices. This makes inputs like the paper's octree
/// meshes: bumpy interfaces and many inverted corners. Returns the number of
/// vertices moved.
std::size_t snap_to_voronoi_interfaces(Hex_mesh_data& mesh, const std::vector<Point_3d>& seeds, double noise,
                                       std::uint64_t seed, double max_move = 1.0);

/// The input of `hexflow demo` (n 31, grains 52, seed 1) and of `hexflow
/// generate snapped` at any size: `make_voronoi_polycrystal(n, grains, seed)`
/// with its interface vertices snapped onto the grain boundaries,
/// `snap_to_voronoi_interfaces(mesh, seeds, noise, 2, max_move)` (the noise's
/// stream is seed 2 whatever `seed` is). The seeds are returned in `seeds`
/// if not null.
Hex_mesh_data make_snapped_polycrystal(Index n, int grains, std::uint64_t seed, double noise = 0.05,
                                       double max_move = 0.75, std::vector<Point_3d>* seeds = nullptr);

/// The deterministic generator used above (splitmix64).
class Random {
public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

private:
  std::uint64_t state_;
};

} // namespace hexflow

#endif
