#ifndef HEXFLOW_BOUNDARY_DATA_H
#define HEXFLOW_BOUNDARY_DATA_H

/// \file Boundary_data.h
/// The non-manifold boundary of a segmented hex mesh, split into surface
/// patches and curves, as flat arrays (no CGAL). Produced by
/// `decompose_boundary()` (boundary_decomposition.h); read by the quality
/// statistics and by the flows.

#include <hexflow/Hex_mesh_data.h>

#include <array>
#include <cstdint>
#include <vector>

namespace hexflow {

/// The four vertex kinds of the paper's Sec. 3.1.
enum class Vertex_class : std::uint8_t {
  interior = 0,  ///< inside one material component: on no boundary quad
  surface = 1,   ///< manifold vertex inside one surface patch
  curve = 2,     ///< on exactly one boundary curve, not at its end
  fixed = 3      ///< curve end point, junction of 3+ curve edges, other non-manifold vertex
};

inline const char* to_string(Vertex_class c) {
  switch (c) {
    case Vertex_class::interior: return "interior";
    case Vertex_class::surface: return "surface";
    case Vertex_class::curve: return "curve";
    case Vertex_class::fixed: return "fixed";
  }
  return "unknown";
}

/// A face on the outer skin or between two different materials.
struct Boundary_quad {
  /// Vertex indices, oriented so that the right-hand normal points out of
  /// `hex` (into `other_hex`, or out of the mesh).
  std::array<Index, 4> vertices{};
  Index hex = -1;        ///< the hex the quad is oriented from: for an interface the one of lower material
  Index other_hex = -1;  ///< the hex on the other side; -1 on the outer skin
  int patch = -1;        ///< index into Boundary_data::patches
};

/// Sides of the axis-aligned bounding box of the outer skin.
enum Box_side : int { no_box_side = -1, x_min = 0, x_max = 1, y_min = 2, y_max = 3, z_min = 4, z_max = 5 };

/// A surface patch: a connected set of boundary quads with one material pair.
struct Patch {
  int material = 0;         ///< material of the quads' `hex` side (the lower one on interfaces)
  int other_material = -1;  ///< material on the other side; -1 outside the mesh
  int box_side = no_box_side;  ///< for the outer skin: the bounding-box side it lies on, if any
  std::size_t quads = 0;    ///< number of quads in the patch
};

/// A boundary curve: a maximal chain of curve edges, split at fixed vertices.
struct Curve {
  std::vector<Index> vertices;  ///< in order; first and last are fixed unless `closed`
  bool closed = false;          ///< a loop with no fixed vertex (then front() is repeated at back())
  std::vector<int> patches;     ///< the patches that meet along it, sorted
};

/// The decomposition of the whole boundary.
struct Boundary_data {
  std::vector<Boundary_quad> quads;
  std::vector<Patch> patches;
  std::vector<Curve> curves;
  std::vector<Vertex_class> vertex_class;  ///< one per mesh vertex
  std::vector<int> vertex_curve;           ///< curve id of each curve vertex, -1 otherwise
  std::vector<int> vertex_patch;           ///< patch id of each surface vertex, -1 otherwise

  std::size_t count(Vertex_class c) const {
    std::size_t n = 0;
    for (Vertex_class v : vertex_class) n += (v == c);
    return n;
  }
};

} // namespace hexflow

#endif
