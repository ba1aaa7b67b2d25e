// hexflow: quality improvement of segmented hexahedral meshes.
#ifndef HEXFLOW_HEX_MESH_DATA_H
#define HEXFLOW_HEX_MESH_DATA_H

/// \file Hex_mesh_data.h
/// The flat-array form of a segmented hexahedral mesh: what files are read
/// into and written from, and what the numerical stages snapshot from the
/// combinatorial map. No CGAL in this header.

#include <array>
#include <cstdint>
#include <vector>

namespace hexflow {

/// Index of a vertex or of a hexahedron in the flat arrays. Signed so that
/// bad input (a negative index in a file) can be reported, not wrapped.
using Index = std::int64_t;

/// A point as three Cartesian coordinates.
using Point_3d = std::array<double, 3>;

/// One hexahedron: eight vertex indices in VTK order (see
/// `internal/hex_ordering.h`):
/// \verbatim
///        7-------6
///       /|      /|
///      4-------5 |      w
///      | 3-----|-2      |  v
///      |/      |/       | /
///      0-------1        +---- u
/// \endverbatim
/// 0-3 is the bottom face, counter-clockwise seen from above (from +w);
/// 4-7 lie above 0-3. A positively oriented hexahedron has a positive
/// Jacobian at every corner.
using Hex = std::array<Index, 8>;

/// A segmented hexahedral mesh as flat arrays.
struct Hex_mesh_data {
  std::vector<Point_3d> points;   ///< vertex coordinates
  std::vector<Hex> hexes;         ///< eight vertex indices per hex, VTK order
  std::vector<int> materials;     ///< one material id per hex (same size as `hexes`)

  std::size_t number_of_vertices() const { return points.size(); }
  std::size_t number_of_hexes() const { return hexes.size(); }
  void clear() { points.clear(); hexes.clear(); materials.clear(); }
};

} // namespace hexflow

#endif
