#ifndef HEXFLOW_IO_WRITE_HEX_MESH_H
#define HEXFLOW_IO_WRITE_HEX_MESH_H

/// \file IO/write_hex_mesh.h
/// Writing a segmented hex mesh; the format is chosen by the file extension
/// (`.vtk`, `.vtu`, `.mesh` (MEDIT), `.msh`, `.inp`, `.e`/`.exo`), as in `read_hex_mesh()`.

#include <hexflow/IO/read_hex_mesh.h>

namespace hexflow {

/// Writes `mesh` to `filename`. The file is written to a temporary file in
/// the same folder and renamed into place at the end, so that a failed write
/// never leaves a half-written output nor touches an existing file.
/// Coordinates are written as the shortest text that reads back exactly.
///
/// Formats: `.vtk` VTK legacy (version 4.2 layout; ASCII, or BINARY when
/// `options.binary`); `.mesh` MEDIT (MeshVersionFormatted 2, vertex ref 0);
/// `.msh` Gmsh MSH 4.1 (or 2.2 when `options.gmsh_version == 22`); `.inp`
/// Abaqus (C3D8, one *ELEMENT block and element set `EB<m>` per material,
/// `EBm<m>` for -m, element id = hex index + 1); `.vtu` VTK XML (ASCII, or
/// appended raw when `options.binary`); `.e`/`.exo` Exodus II (one HEX8
/// block per material, id m + s as for Gmsh, named "hexflow:material=m",
/// element number map = hex index + 1; written to a temporary and renamed).
///
/// Material ids are kept. VTK: CELL_DATA array `options.material_array`
/// (int). MEDIT: hex ref. Gmsh: physical and elementary tag of the volume,
/// one volume entity per material (4.1: the hexes grouped by material, with
/// element tag = hex index + 1, so `read_hex_mesh()` restores their order).
/// Gmsh tags must be positive: material m is written as tag m + s, where
/// s = 0 when every material is >= 1 and s = 1 - min(material) otherwise;
/// each physical group is named "hexflow:material=m" in $PhysicalNames, from
/// which `read_hex_mesh()` gets m back (other tools see the shifted tags).
///
/// Status: invalid_input for an unknown extension or a bad mesh (not one
/// material per hex, a vertex index out of range, a non-finite coordinate);
/// io_error when the file cannot be created, written or renamed.
IO_report write_hex_mesh(const std::string& filename, const Hex_mesh_data& mesh,
                         const IO_options& options = IO_options());

} // namespace hexflow

#endif
