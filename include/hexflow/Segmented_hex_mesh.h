#ifndef HEXFLOW_SEGMENTED_HEX_MESH_H
#define HEXFLOW_SEGMENTED_HEX_MESH_H

/// \file Segmented_hex_mesh.h
/// The mesh kernel: a segmented hexahedral mesh held in a CGAL linear cell
/// complex (a 3-dimensional combinatorial map embedded in R^3) whose volumes
/// carry a material id, built from flat arrays (`Hex_mesh_data`) by sewing
/// shared faces, and converted back.
///
/// This header includes CGAL's LCC: include it only where the map is needed
/// (each such translation unit costs ~15 s of compile time).

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/Status.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Linear_cell_complex_for_combinatorial_map.h>

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace hexflow {

/// Geometric kernel: exact predicates (used to decide inverted corners).
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// What a volume (a hexahedron) of the map carries.
struct Volume_info {
  int material = 0;  ///< material id
  Index id = -1;     ///< index of the hex in the flat arrays (`to_hex_mesh_data()` order)
};

/// Items of the LCC: a point and an id on every vertex, a `Volume_info` on
/// every volume. No edge or face attributes (memory: 24 darts per hex).
struct Lcc_items {
  template <class Refs>
  struct Dart_wrapper {
    using Vertex_attribute = CGAL::Cell_attribute_with_point<Refs, Index>;  // info: vertex id
    using Volume_attribute = CGAL::Cell_attribute<Refs, Volume_info>;
    using Attributes = std::tuple<Vertex_attribute, void, void, Volume_attribute>;
  };
};

/// The linear cell complex type.
using Lcc = CGAL::Linear_cell_complex_for_combinatorial_map<
    3, 3, CGAL::Linear_cell_complex_traits<3, Kernel>, Lcc_items>;
/// The one alias for dart handles (CGAL 6 renames it `Dart_descriptor`).
using Dart_handle = Lcc::Dart_handle;
using Dart_const_handle = Lcc::Dart_const_handle;
using Vertex_handle = Lcc::Vertex_attribute_handle;

namespace internal { struct Mesh_access; }

/// A segmented hexahedral mesh: the LCC, plus the hex and vertex handles in
/// their flat-array order so that snapshots and output are deterministic.
class Segmented_hex_mesh {
public:
  Segmented_hex_mesh() = default;
  // Not copyable or movable by value: CGAL 5.5's LCC "move" constructor
  // copies (Linear_cell_complex_base(Self&&) passes an lvalue to its base),
  // which would leave the stored dart handles pointing into the old map.
  // Use swap().
  Segmented_hex_mesh(const Segmented_hex_mesh&) = delete;
  Segmented_hex_mesh& operator=(const Segmented_hex_mesh&) = delete;

  /// Exchanges two meshes; every handle stays valid (it now belongs to the other object).
  void swap(Segmented_hex_mesh& other) {
    lcc_.swap(other.lcc_);
    hexes_.swap(other.hexes_);
    vertices_.swap(other.vertices_);
    pinch_copies_.swap(other.pinch_copies_);
  }

  Lcc& lcc() { return lcc_; }
  const Lcc& lcc() const { return lcc_; }

  std::size_t number_of_hexes() const { return hexes_.size(); }
  std::size_t number_of_vertices() const { return vertices_.size(); }

  /// A dart of hex `h`, the one the hex was created from (its 24 darts are
  /// enumerated from it by `internal::hex_darts`).
  Dart_handle hex_dart(Index h) const { return hexes_[static_cast<std::size_t>(h)]; }
  /// The vertex attribute of vertex `v`.
  Vertex_handle vertex(Index v) const { return vertices_[static_cast<std::size_t>(v)]; }

  /// Material of the volume containing dart `d`.
  int material(Dart_const_handle d) const { return lcc_.info<3>(d).material; }
  /// Flat-array index of the volume containing dart `d`.
  Index hex_id(Dart_const_handle d) const { return lcc_.info<3>(d).id; }
  /// Flat-array index of the vertex of dart `d` (the dart's origin).
  Index vertex_id(Dart_const_handle d) const { return lcc_.info<0>(d); }
  /// Sorted list of the material ids present.
  std::vector<int> materials() const;

  /// Position of vertex `v`.
  Point_3d point(Index v) const {
    const auto& p = vertices_[static_cast<std::size_t>(v)]->point();
    return {{p.x(), p.y(), p.z()}};
  }
  /// Moves vertex `v` (numerical stages write their results back with this).
  void set_point(Index v, const Point_3d& p) {
    const Kernel::Point_3 q(p[0], p[1], p[2]);
    vertices_[static_cast<std::size_t>(v)]->point() = q;
    if (pinch_copies_.empty()) return;
    auto it = std::lower_bound(pinch_copies_.begin(), pinch_copies_.end(), v,
                               [](const std::pair<Index, Vertex_handle>& a, Index b) { return a.first < b; });
    for (; it != pinch_copies_.end() && it->first == v; ++it) it->second->point() = q;
  }
  /// Vertices where hexes touch without a shared face are several 0-cells
  /// of the map (one per face-connected group of hexes around them); the
  /// extra vertex attributes, sorted by vertex id.
  const std::vector<std::pair<Index, Vertex_handle>>& pinch_copies() const { return pinch_copies_; }

  void clear() { lcc_.clear(); hexes_.clear(); vertices_.clear(); pinch_copies_.clear(); }

private:
  friend struct internal::Mesh_access;  // the builder and the editing operations
  Lcc lcc_;
  std::vector<Dart_handle> hexes_;
  std::vector<Vertex_handle> vertices_;
  std::vector<std::pair<Index, Vertex_handle>> pinch_copies_;
};

/// Options of `build_segmented_hex_mesh()`.
struct Build_options {
  /// A hex whose eight corner Jacobians are all negative has the wrong vertex
  /// ordering (mirrored). false (default): refuse the mesh, naming the hex.
  /// true: reorient it (swap its bottom and top faces) and report a warning.
  bool reorient_inverted_hexes = false;
};

/// What `build_segmented_hex_mesh()` did.
struct Build_report {
  Status status = Status::success;
  std::string message;               ///< "hex 17: ..." when refused
  Index element = -1;                ///< the offending hex (or vertex), -1 if none
  std::vector<std::string> warnings;
  std::size_t hexes = 0;             ///< hexes in the map
  std::size_t vertices = 0;          ///< vertices in the map (used vertices)
  std::size_t unused_vertices_dropped = 0;
  std::size_t reoriented_hexes = 0;
  std::size_t interior_faces = 0;    ///< faces shared by two hexes (3-sewn)
  std::size_t free_faces = 0;        ///< faces on the outer skin (3-free)
  std::size_t non_manifold_vertices = 0;  ///< vertices where hexes touch without a shared face
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// Builds `mesh` (cleared first) from flat arrays. Shared faces are found
/// with a hash table of sorted face vertex indices (expected linear time) and
/// 3-sewn. Checked first, each a clear error naming the element, leaving
/// `mesh` empty: materials.size() == hexes.size(); vertex index out of range;
/// a vertex repeated in one hex; NaN or infinite coordinates (of used
/// vertices); a face shared by three or more hexes, or two hexes sharing four
/// vertices that do not form a common face (non-conforming); a hex with all
/// eight corners negative (wrong ordering; see `Build_options`); two
/// neighbours with the same face orientation (inconsistent ordering). Unused
/// vertices are dropped (renumbered in their original order) and counted.
Build_report build_segmented_hex_mesh(const Hex_mesh_data& data, Segmented_hex_mesh& mesh,
                                      const Build_options& options = Build_options());

/// The flat arrays of `mesh`: vertices and hexes in their id order, each hex
/// in VTK order, with its material.
Hex_mesh_data to_hex_mesh_data(const Segmented_hex_mesh& mesh);

} // namespace hexflow

#endif
