#ifndef HEXFLOW_IO_WRITE_VTK_CELLS_H
#define HEXFLOW_IO_WRITE_VTK_CELLS_H

/// \file IO/write_vtk_cells.h
/// A general VTK legacy unstructured-grid writer for mixed cells with named
/// data arrays: used for boundary meshes (quads and curve lines) for ParaView.

#include <hexflow/IO/read_hex_mesh.h>

#include <string>
#include <utility>
#include <vector>

namespace hexflow {

/// Mixed cells with data.
struct Vtk_cells {
  std::vector<Point_3d> points;
  std::vector<int> cell_types;     ///< VTK cell type per cell (1 vertex, 3 line, 9 quad, 12 hex, ...)
  std::vector<Index> offsets;      ///< size cells+1: cell c uses connectivity[offsets[c] .. offsets[c+1])
  std::vector<Index> connectivity;
  std::vector<std::pair<std::string, std::vector<int>>> cell_int_data;      ///< one value per cell
  std::vector<std::pair<std::string, std::vector<double>>> cell_real_data;  ///< one value per cell
  std::vector<std::pair<std::string, std::vector<int>>> point_int_data;     ///< one value per point
  std::vector<std::pair<std::string, std::vector<double>>> point_real_data; ///< one value per point

  void add_cell(int vtk_type, std::initializer_list<Index> ids) {
    if (offsets.empty()) offsets.push_back(0);
    cell_types.push_back(vtk_type);
    connectivity.insert(connectivity.end(), ids.begin(), ids.end());
    offsets.push_back(static_cast<Index>(connectivity.size()));
  }
};

/// Writes `cells` as VTK legacy (version 4.2 layout) to `filename`, atomically
/// (temporary file + rename). Checks sizes of every array first (offsets,
/// vertex indices, data arrays: invalid_input, and nothing is written).
/// Int arrays are written as `int`, real ones as `double`, each as SCALARS.
IO_report write_vtk_cells(const std::string& filename, const Vtk_cells& cells, bool binary = false);

} // namespace hexflow

#endif
