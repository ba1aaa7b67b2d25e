#ifndef HEXFLOW_IO_READ_QUAD_SURFACE_H
#define HEXFLOW_IO_READ_QUAD_SURFACE_H

/// \file IO/read_quad_surface.h
/// Reading a quad surface mesh with a patch id per quad (VTK legacy
/// UNSTRUCTURED_GRID), e.g. one written by `write_quad_surface()` or
/// `hexflow boundary`.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/Quad_surface.h>

#include <string>

namespace hexflow {

/// Options of `read_quad_surface()`.
struct Quad_surface_IO_options {
  /// Integer CELL_DATA array holding the patch id of each quad. When absent,
  /// the first present of `patch`, `PatchId`, `CellEntityIds`, `gmsh:physical`
  /// is used; with none every quad is in patch 0 (and a warning says so).
  /// Default: "patch_id".
  std::string patch_array = "patch_id";
};

/// `IO_report` plus what the reader saw.
struct Quad_surface_IO_report : IO_report {
  std::size_t volume_cells = 0;  ///< hexahedra/voxels/tetrahedra...: the file is a volume mesh (refused)
  std::size_t skipped_cells = 0; ///< vertex and line cells skipped (curves, fixed vertices of `hexflow boundary`)
};

/// Reads `filename` (`.vtk`: legacy ASCII or BINARY, versions 2.0-5.1) into
/// `surface` (cleared first; left empty on failure): the points as numbered
/// in the file, the quads (VTK type 9) with their patch ids, and `patches`
/// with the materials of the integer cell arrays `material` and
/// `other_material` when present (else 0 inside, -1 outside). Vertex and
/// line cells are skipped with a warning; triangles, polygons and volume
/// cells are refused (`volume_cells` counts the latter, so that a caller can
/// try `read_hex_mesh()` instead). The classification is not read: call
/// `classify_quad_surface()` (the fairing module) on the result.
Quad_surface_IO_report read_quad_surface(const std::string& filename, Quad_surface& surface,
                                         const Quad_surface_IO_options& options = Quad_surface_IO_options());

} // namespace hexflow

#endif
