#ifndef HEXFLOW_INTERNAL_LCC_HEX_DARTS_H
#define HEXFLOW_INTERNAL_LCC_HEX_DARTS_H

/// \file internal/lcc_hex_darts.h
/// The 24 darts of a combinatorial hexahedron and their relation to the VTK
/// corner numbering. A hexahedron made by `Lcc::make_hexahedron` is walked
/// the same way as CGAL's `is_volume_combinatorial_hexahedron`: faces
/// d1..d6, each followed by beta1 three times. Dart 4*f+k is the k-th dart
/// of face f. The tables are read off a probe hexahedron once.

#include <hexflow/Segmented_hex_mesh.h>

#include <array>

namespace hexflow {
namespace internal {

/// Access to the private handle arrays of a mesh, for the builder and the
/// editing operations.
struct Mesh_access {
  static std::vector<Dart_handle>& hexes(Segmented_hex_mesh& m) { return m.hexes_; }
  static std::vector<Vertex_handle>& vertices(Segmented_hex_mesh& m) { return m.vertices_; }
  static std::vector<std::pair<Index, Vertex_handle>>& pinch_copies(Segmented_hex_mesh& m) { return m.pinch_copies_; }
};

/// Union-find over 0..n-1 with path halving (union by smaller root).
class Dsu_array {
public:
  explicit Dsu_array(std::size_t n) : p_(n) { for (std::size_t i = 0; i < n; ++i) p_[i] = static_cast<std::int64_t>(i); }
  std::int64_t find(std::int64_t i) {
    while (p_[static_cast<std::size_t>(i)] != i) {
      p_[static_cast<std::size_t>(i)] = p_[static_cast<std::size_t>(p_[static_cast<std::size_t>(i)])];
      i = p_[static_cast<std::size_t>(i)];
    }
    return i;
  }
  void unite(std::size_t a, std::size_t b) {
    std::int64_t x = find(static_cast<std::int64_t>(a)), y = find(static_cast<std::int64_t>(b));
    if (x != y) p_[static_cast<std::size_t>(std::max(x, y))] = std::min(x, y);
  }

private:
  std::vector<std::int64_t> p_;
};

/// The 24 darts of the hexahedron of dart `d1`.
template <class Map, class Handle>
std::array<Handle, 24> hex_darts(Map& lcc, Handle d1) {
  std::array<Handle, 24> out;
  Handle f[6];
  f[0] = d1;
  f[1] = lcc.beta(d1, 1, 1, 2);
  f[2] = lcc.beta(f[1], 1, 1, 2);
  f[3] = lcc.beta(f[2], 1, 1, 2);
  f[4] = lcc.beta(d1, 0, 2);
  f[5] = lcc.beta(f[3], 1, 2);
  for (int i = 0; i < 6; ++i) {
    Handle d = f[i];
    for (int k = 0; k < 4; ++k) { out[4 * i + k] = d; d = lcc.beta(d, 1); }
  }
  return out;
}

/// Tables relating the 24 darts to VTK corners.
struct Lcc_hex_tables {
  std::array<int, 24> corner;                     ///< VTK corner of the origin of dart k
  std::array<std::array<int, 8>, 8> dart_of_edge; ///< dart going from corner u to corner v, -1 if no edge
  std::array<int, 8> cgal_corner_handle_order;    ///< VTK corner passed as h_i to make_hexahedron
  bool faces_inward;  ///< the beta1 cycle of a face turns clockwise seen from outside
};
const Lcc_hex_tables& lcc_hex_tables();

/// Creates a hexahedron on the vertex handles `v` (VTK order) and returns its
/// first dart.
Dart_handle make_hex(Lcc& lcc, const std::array<Vertex_handle, 8>& v);

} // namespace internal
} // namespace hexflow

#endif
