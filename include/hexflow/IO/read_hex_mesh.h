#ifndef HEXFLOW_IO_READ_HEX_MESH_H
#define HEXFLOW_IO_READ_HEX_MESH_H

/// \file IO/read_hex_mesh.h
/// Reading a segmented hex mesh from a file; the format is chosen by the
/// file extension.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/Status.h>

#include <string>
#include <vector>

namespace hexflow {

/// Options of `read_hex_mesh()` and `write_hex_mesh()`.
struct IO_options {
  /// VTK: name of the integer CELL_DATA array holding the material id, for
  /// reading and writing. On reading, when it is absent, the first present of
  /// `MaterialId`, `material_id`, `Material`, `mat`, `CellEntityIds`,
  /// `gmsh:physical`, `medit:ref`, `block_id` is used; with none, every
  /// material is 0 (and a warning says so). Default: "material".
  std::string material_array = "material";
  /// VTK legacy writing: BINARY instead of ASCII. Default: false.
  bool binary = false;
  /// Gmsh writing: 22 for MSH 2.2, 41 for MSH 4.1. Default: 41.
  int gmsh_version = 41;
};

/// What a read or write did.
struct IO_report {
  Status status = Status::success;   ///< success, io_error (cannot open) or invalid_input (malformed)
  std::string message;               ///< "FILE:LINE: what is wrong" when not success
  std::string file;                  ///< the file
  long line = 0;                     ///< 1-based line of the problem (0: not known / binary offset)
  std::vector<std::string> warnings; ///< e.g. skipped lower-dimensional cells, no material array
  bool ok() const { return status == Status::success; }
};

/// Reads `filename` into `mesh` (cleared first; on failure left empty).
///
/// Formats, by extension (case-insensitive; another extension is
/// invalid_input):
/// - `.vtk`: VTK legacy UNSTRUCTURED_GRID, ASCII or BINARY, file versions
///   2.0-4.2 (CELLS count/ids) and 5.1 (OFFSETS/CONNECTIVITY); cell type 12,
///   and 11 (voxel), reordered into a hexahedron. Materials from a CELL_DATA
///   SCALARS or FIELD array (see `IO_options::material_array`); a real array
///   must hold integers. METADATA blocks and every other array are skipped.
///   POINTS declared `float` are rounded to single precision, as VTK reads them.
/// - `.mesh`: MEDIT (Hexahedra, ref = material); a file starting with
///   "MFEM mesh v1.x" is read as MFEM (attribute = material, geometry 5 = hex;
///   curved (`nodes`) and non-conforming meshes are refused).
/// - `.msh`: Gmsh 2.2 and 4.1 ASCII (binary is refused); material = physical
///   tag of the volume, else its elementary (entity) tag; a volume physical
///   group named "hexflow:material=M" (as `write_hex_mesh()` writes) gives
///   material M. Hexes are returned in increasing element-tag order.
/// - `.inp`: Abaqus: *NODE, *ELEMENT of the C3D8 family (C3D8, C3D8R, ...;
///   records may continue over lines); material from the element set of the
///   *ELEMENT line or of *ELSET sets named `EB<m>` (`EBm<m>` for -m), as
///   automesh and `write_hex_mesh()` write them; other set names are numbered
///   1, 2, ... (with a warning). Other keywords are skipped.
/// - `.vtu`: VTK XML UnstructuredGrid, one piece; DataArrays ascii, binary
///   (base64, UInt32/UInt64 headers, zlib) or appended (raw, base64); cell
///   types 12 and 11; materials as for `.vtk`.
/// - `.e`, `.exo`, `.ex2`: Exodus II (when built with libexodusii; otherwise
///   invalid_input "not built in"): HEX/HEX8 blocks, material = block id, or
///   M for a block named "hexflow:material=M"; the element number map
///   restores the written order.
/// Segmentations (labelled images) are read by `read_segmentation()`.
/// Lower-dimensional cells (points, lines, triangles, quads, and their
/// higher-order kinds) are skipped with a warning; other volume cells
/// (tetrahedra, prisms, pyramids, higher-order hexahedra) are an error.
/// Vertex indices are checked against the vertex count, and every count in a
/// header against the size of the file before anything is allocated for it.
/// Topology (shared faces, orientation) is checked later, by
/// `build_segmented_hex_mesh()`.
IO_report read_hex_mesh(const std::string& filename, Hex_mesh_data& mesh,
                        const IO_options& options = IO_options());

} // namespace hexflow

#endif
