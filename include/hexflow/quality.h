#ifndef HEXFLOW_QUALITY_H
#define HEXFLOW_QUALITY_H

/// \file quality.h
/// The paper's quality metrics (Sec. 3.2) on flat arrays: per-corner
/// Jacobian, scaled Jacobian and condition number of every hexahedron (8 per
/// hex), per-corner Jacobian of every boundary quad (4 per quad), exact
/// trilinear volumes. No CGAL in this header; the sign of each hex corner
/// Jacobian is decided with `CGAL::orientation` in the implementation.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>

#include <array>
#include <map>
#include <vector>

namespace hexflow {

/// The metrics at the 8 corners of one hexahedron (corner i, edges to its
/// neighbours e1, e2, e3 from `internal::corner_neighbors`).
struct Hex_corners {
  std::array<double, 8> jacobian{};         ///< det(e1, e2, e3); its sign is exact (CGAL::orientation)
  std::array<double, 8> scaled_jacobian{};  ///< det / (|e1||e2||e3|); -1 when an edge has zero length
  std::array<double, 8> condition{};        ///< (1/3)|J|_F |J^-1|_F; +infinity when det = 0
};

/// The metrics of one hexahedron corner.
struct Corner_metrics {
  double jacobian = 0;         ///< det(e1, e2, e3); its sign is exact (CGAL::orientation)
  double scaled_jacobian = 0;  ///< det / (|e1||e2||e3|); -1 when an edge has zero length
  double condition = 0;        ///< (1/3)|J|_F |J^-1|_F; +infinity when det = 0
};

/// Metrics of the hex corner at `xi` whose edge neighbours are `xa`, `xb`,
/// `xc` in the order of `internal::corner_neighbors` (e1 = xa - xi, ...).
/// The sign of the Jacobian is `CGAL::orientation(xi, xa, xb, xc)`; where the
/// floating-point determinant disagrees with it: exactly coplanar points give
/// jacobian = scaled_jacobian = 0, condition = +infinity; an opposite sign is
/// flipped; a floating zero with a non-zero exact sign becomes the smallest
/// denormal of that sign (condition +infinity). A zero-length edge gives
/// jacobian 0, scaled_jacobian -1, condition +infinity; a non-finite
/// coordinate gives jacobian NaN, scaled_jacobian -1, condition +infinity.
Corner_metrics hex_corner_metric(const Point_3d& xi, const Point_3d& xa, const Point_3d& xb,
                                 const Point_3d& xc);

/// Corner metrics of one hexahedron given its eight points in VTK order.
Hex_corners hex_corner_metrics(const std::array<Point_3d, 8>& x);

/// Corner metrics of every hexahedron of `mesh`, in hex order.
std::vector<Hex_corners> hex_corner_metrics(const Hex_mesh_data& mesh);

/// Exact volume of the trilinear hexahedron (2x2x2 Gauss quadrature of det J,
/// exact for trilinear maps). Signed: negative for an inverted hex.
double hex_volume(const std::array<Point_3d, 8>& x);

/// Signed volume of each material: the sum of `hex_volume` over its hexes.
std::map<int, double> material_volumes(const Hex_mesh_data& mesh);

/// The points of hex `h` of `mesh`.
std::array<Point_3d, 8> hex_points(const Hex_mesh_data& mesh, Index h);

/// Unit normal of every (quad, corner) within the quad's patch: the sum of the
/// area vectors (x2 - x0) x (x3 - x1) of the quads of the same patch incident
/// to the vertex, normalised (as hexeval, which groups quads by material pair
/// and box side where we use `Boundary_quad::patch`). Zero where the sum
/// vanishes.
std::vector<std::array<Point_3d, 4>> quad_vertex_normals(const std::vector<Point_3d>& points,
                                                         const std::vector<Boundary_quad>& quads);

/// The 4 corner Jacobians det(x_{j+1} - x_j, x_{j+3} - x_j, n_j) of every
/// boundary quad and their scaled form (edges normalised; -1 when an edge has
/// zero length or the normal vanishes, where hexeval gives 0). No exact sign
/// here: n_j is itself a rounded construction.
struct Quad_corners {
  std::array<double, 4> jacobian{};
  std::array<double, 4> scaled_jacobian{};
};
std::vector<Quad_corners> quad_corner_metrics(const std::vector<Point_3d>& points,
                                              const std::vector<Boundary_quad>& quads);

/// Area of a planar or non-planar quad: |(x2 - x0) x (x3 - x1)| / 2.
double quad_area(const Point_3d& x0, const Point_3d& x1, const Point_3d& x2, const Point_3d& x3);

} // namespace hexflow

#endif
