#ifndef HEXFLOW_INTERNAL_BOUNDARY_PROJECTOR_H
#define HEXFLOW_INTERNAL_BOUNDARY_PROJECTOR_H

/// \file internal/Boundary_projector.h
/// Keeps sliding boundary vertices on the reference interface: a surface
/// vertex is projected onto the nearest reference quad of its patch (each
/// quad as four triangles around its bilinear centre), a curve vertex onto
/// the nearest segment of its reference polyline. The nearest element is
/// found by walking from the vertex's previous foot (quads sharing a vertex
/// with it in the same patch; the segments before and after), which is exact
/// for the short moves of the optimisation.
///
/// A point computed on a planar reference quad is exactly on its plane when
/// the plane is axis-aligned (every coordinate formed as a + s (b - a) with
/// a and b equal in that coordinate), so box sides are kept bit-exactly.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>

#include <string>
#include <vector>

namespace hexflow {
namespace internal {

class Boundary_projector {
public:
  /// `reference` are the positions that define the interface (same size as
  /// the mesh's points). Precondition: `check()` returned an empty string.
  Boundary_projector(const Boundary_data& boundary, const std::vector<Point_3d>& reference);

  /// Empty when the boundary data are consistent with `vertices` points:
  /// sizes, quad vertex and patch indices, a quad of its patch at every
  /// surface vertex, every curve vertex on its curve and not at an open
  /// curve's end; otherwise what is wrong.
  static std::string check(const Boundary_data& boundary, std::size_t vertices);

  /// Projection of `p` for surface vertex `v`; `foot` receives the quad of
  /// the foot point (to `commit` when the move is kept).
  Point_3d project_surface(Index v, const Point_3d& p, int& foot) const;
  /// Projection of `p` for curve vertex `v`; `foot` receives the segment.
  Point_3d project_curve(Index v, const Point_3d& p, int& foot) const;
  void commit(Index v, int foot) { foot_[static_cast<std::size_t>(v)] = foot; }
  /// The reference position of `v`.
  const Point_3d& reference(Index v) const { return reference_[static_cast<std::size_t>(v)]; }

  /// Unit normal of surface vertex `v` at `points`: the normalised sum of the
  /// area vectors of its quads in its patch (falls back to the reference
  /// foot quad's when that sum vanishes; zero if both vanish).
  Point_3d surface_normal(Index v, const std::vector<Point_3d>& points) const;
  /// Unit tangent of curve vertex `v` at `points`: from its previous to its
  /// next vertex on the curve (zero if they coincide).
  Point_3d curve_tangent(Index v, const std::vector<Point_3d>& points) const;

  /// Smallest scaled corner Jacobian det(a/|a|, b/|b|, n_j) (quality.h) of
  /// every boundary-quad corner that depends on the position of `v`: the
  /// corners at each vertex of the quads at v, of every quad there (n_j, the
  /// normalised sum of the area vectors of the quads of the same patch at
  /// that corner, moves with v too), at `points` (+infinity when v is on no
  /// boundary quad; -1 for a degenerate corner).
  double quad_min(Index v, const std::vector<Point_3d>& points) const;
  /// The corners of quad_min() one by one, always in the same order for v.
  void quad_values(Index v, const std::vector<Point_3d>& points, std::vector<double>& values) const;
  /// The scaled Jacobian of corner `j` of boundary quad `q` at `points`, as
  /// in quad_min().
  double quad_corner(int q, int j, const std::vector<Point_3d>& points) const;
  /// The boundary quads at `v` (indices into the boundary's quads).
  const int* quads_begin(Index v) const { return vq_.data() + vq_offset_[static_cast<std::size_t>(v)]; }
  const int* quads_end(Index v) const { return vq_.data() + vq_offset_[static_cast<std::size_t>(v) + 1]; }

private:
  double quad_distance2(int q, const Point_3d& p, Point_3d& foot) const;

  const Boundary_data& boundary_;
  std::vector<Point_3d> reference_;       // copy of the reference positions
  std::vector<std::size_t> vq_offset_;    // vertex -> boundary quads (CSR)
  std::vector<int> vq_;
  std::vector<int> foot_;                 // per vertex: quad (surface) or segment (curve), -1 otherwise
  std::vector<int> curve_position_;       // per curve vertex: its index in its curve's vertex list
};

} // namespace internal
} // namespace hexflow

#endif
