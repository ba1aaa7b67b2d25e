#ifndef HEXFLOW_IO_WRITE_HEX_MESH_H
#define HEXFLOW_IO_WRITE_HEX_MESH_H

/// \file IO/write_hex_mesh.h
/// Writing a segmented hex mesh; the format is chosen by the file extension
/// (`.vtk`, `.mesh` (MEDIT), `.msh`), as in `read_hex_mesh()`.

#include <hexflow/IO/read_hex_mesh.h>

namespace hexflow {

/// Writes `mesh` to `filename`. The file is written to a temporary file in
/// the same folder and renamed into place at the end, so that a failed write
/// never leaves a half-written output. Material ids are kept (VTK: CELL_DATA
/// array `options.material_array`; MEDIT: hex ref; Gmsh: physical and
/// elementary tag of the volume).
IO_report write_hex_mesh(const std::string& filename, const Hex_mesh_data& mesh,
                         const IO_options& options = IO_options());

} // namespace hexflow

#endif
