#ifndef HEXFLOW_PILLOW_QUAD_PATCHES_H
#define HEXFLOW_PILLOW_QUAD_PATCHES_H

/// \file pillow_quad_patches.h
/// Pillowing of boundary quad meshes (paper Sec. 4.1, Fig. 2): one layer of
/// quads is inserted inside each selected surface patch along its curves, so
/// that no quad keeps two or more edges on boundary curves. Flat arrays only.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/Status.h>

#include <array>
#include <string>
#include <vector>

namespace hexflow {

/// A quad surface split into patches: the boundary quad mesh of a segmented
/// hex mesh, or a quad mesh read from a file with a patch id per quad.
struct Patched_quad_mesh {
  std::vector<Point_3d> points;
  std::vector<std::array<Index, 4>> quads;  ///< consistently oriented within each patch
  std::vector<int> patch;                   ///< one patch id per quad
};

/// Parameters of `pillow_quad_patches()`; every default is written here.
struct Quad_pillow_parameters {
  /// Pillow every patch (true), or only the patches containing a quad with two
  /// or more edges on curves (false, default).
  bool all_patches = false;
  /// A quad whose two curve edges meet at an angle below this (degrees) is
  /// left out of the shrink set (Fig. 2b): pillowing it would split an
  /// already sharp corner. Default: 60, so that the 90-degree corners of
  /// voxel staircases and of a domain box are pillowed.
  double small_angle = 60;
  /// Inward offset of the layer, as a fraction of the mean length of the
  /// shrink-set quad edges at each vertex. Default: 0.25. In (0, 0.5].
  double offset = 0.25;
  /// Only count; the mesh is not changed. Default: false.
  bool dry_run = false;
};

/// What `pillow_quad_patches()` did.
struct Quad_pillow_report {
  Status status = Status::success;
  std::string message;
  std::size_t doublets_before = 0;   ///< quads with 2+ edges on curves
  std::size_t doublets_after = 0;
  std::size_t patches_pillowed = 0;
  std::size_t excluded_quads = 0;    ///< left out for a small angle
  std::size_t layer_edges = 0;       ///< = quads inserted
  std::size_t new_vertices = 0;
  std::size_t new_quads = 0;
  std::size_t offset_reductions = 0;
  double min_scaled_jacobian_new_quads = 1;  ///< with the normal of each new quad
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// The curve edges of a patched quad mesh: edges with other than two quads,
/// or whose two quads lie in different patches. Sorted pairs (a < b).
std::vector<std::pair<Index, Index>> quad_curve_edges(const Patched_quad_mesh& mesh);

/// Pillows the selected patches of `mesh` in place: each shrink set (the
/// patch minus its small-angle quads) is shrunk by one copy of every layer
/// vertex per fan of shrink-set quads around it, moved into the fan by
/// `offset`, and the gap is filled with one quad per layer edge, of the same
/// patch. The original vertices do not move: the curves and the surface are
/// kept. Offsets that would invert a new quad are halved (up to 6 times).
Quad_pillow_report pillow_quad_patches(Patched_quad_mesh& mesh,
                                       const Quad_pillow_parameters& parameters = Quad_pillow_parameters());

} // namespace hexflow

#endif
