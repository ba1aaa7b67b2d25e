#ifndef HEXFLOW_IO_WRITE_QUAD_SURFACE_H
#define HEXFLOW_IO_WRITE_QUAD_SURFACE_H

/// \file IO/write_quad_surface.h
/// Writing a quad surface as VTK legacy, readable by `read_quad_surface()`
/// and ParaView.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/Quad_surface.h>

#include <string>

namespace hexflow {

/// Writes the quads of `surface` to `filename` (VTK legacy 4.2 layout,
/// ASCII or BINARY), atomically (write_vtk_cells). Only the vertices of quads
/// are written, renumbered in increasing id; the point array `vertex_id`
/// keeps the surface's ids and, when the surface is classified,
/// `vertex_class` (0 interior .. 3 fixed) its classes. Cell arrays:
/// `patch_id`, `material`, `other_material`. invalid_input for a quad with a
/// vertex out of range, io_error when the file cannot be written.
IO_report write_quad_surface(const std::string& filename, const Quad_surface& surface, bool binary = false);

} // namespace hexflow

#endif
