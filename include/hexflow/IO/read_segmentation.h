#ifndef HEXFLOW_IO_READ_SEGMENTATION_H
#define HEXFLOW_IO_READ_SEGMENTATION_H

/// \file IO/read_segmentation.h
/// Reading a segmentation: a labelled voxel image (grains, tissues, phases),
/// the usual start of a hexahedral mesh (see `mesh_segmentation()`).

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/IO/read_hex_mesh.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hexflow {

/// A labelled voxel image: `labels[i + nx * (j + ny * k)]` is the label of
/// voxel (i, j, k) (x fastest). Voxel (i, j, k) is the box
/// [origin + (i, j, k) * voxel_size, origin + (i + 1, j + 1, k + 1) * voxel_size]
/// (origin = the outer corner of the first voxel, not its centre).
struct Label_image {
  Index nx = 0, ny = 0, nz = 0;
  Point_3d voxel_size = {{1, 1, 1}};
  Point_3d origin = {{0, 0, 0}};
  std::vector<int> labels;

  std::size_t size() const { return static_cast<std::size_t>(nx * ny * nz); }
  int at(Index i, Index j, Index k) const { return labels[static_cast<std::size_t>(i + nx * (j + ny * k))]; }
};

/// Options of `read_segmentation()`.
struct Segmentation_options {
  /// Dimensions (nx, ny, nz) of `.spn` and raw files (required there). For
  /// the other formats, when not all zero, they must equal the file's own.
  std::array<Index, 3> dims = {{0, 0, 0}};
  /// Raw files: the voxel type: uint8, int8, uint16, int16, uint32, int32,
  /// uint64, int64 (little-endian; append "be" for big-endian, e.g.
  /// "uint16be"), or a NumPy descr such as "<u2", ">i4", "|u1".
  std::string dtype = "uint8";
  /// `.vti`/`.vtu`-like files: name of the label array. When empty, the first
  /// present of "material", "MaterialId", "Spin", "labels" ... is used, else
  /// the first integer array of CellData, else of PointData.
  std::string array_name;
  /// Refuse images with more voxels than this (checked before any allocation;
  /// 2^31 voxels = 8 GiB of labels). Default 2^31.
  std::uint64_t max_voxels = std::uint64_t(1) << 31;
};

/// Reads a segmentation from `filename` into `image` (cleared first; left
/// empty on failure). Formats by extension (case-insensitive):
/// - `.npy` NumPy, format versions 1.0, 2.0 and 3.0; integer dtypes
///   (|u1 |i1 <u2 <i2 <u4 <i4 <u8 <i8 and their big-endian `>` forms, also
///   bool); C or Fortran order. The array axes are (x, y, z), as automesh
///   and DAMASK use them: element [i][j][k] is voxel (i, j, k). A 2-D array
///   is one layer (nz = 1), a 1-D array one row.
/// - `.spn` text: one label per voxel (whitespace-separated, usually one per
///   line), x fastest; dimensions from `options.dims`.
/// - `.raw` (or `.bin`, `.dat`): bare voxels, x fastest, type
///   `options.dtype`, dimensions `options.dims`; the file size must match.
/// - `.nrrd` (attached) and `.nhdr` (detached, `data file:` relative to the
///   header): 3-D (or 2-D) integer samples, encodings raw, gzip and ascii,
///   `endian`, `byte skip` (>= 0, or -1 for raw), `line skip`; voxel size
///   from `spacings` or the lengths of `space directions`; origin from
///   `space origin` (the centre of the first sample: the voxel corner is
///   half a voxel before it).
/// - `.vti` VTK XML ImageData, one piece: DataArray formats ascii, binary
///   (base64, header UInt32 or UInt64, with or without vtkZLibDataCompressor)
///   and appended (raw or base64). Cell data: one label per cell = voxel.
///   Point data: one label per grid point, each point becomes a voxel
///   centred on it (so the image has one voxel more per axis than cells).
///   A Direction other than the identity is ignored with a warning.
/// - `.tesr` Neper raster (ASCII data; 3-D): voxel ids, voxel size, origin.
/// Every label must fit in an int. Errors name the file and the line (text)
/// or byte offset (binary) of the problem: dimensions that do not match the
/// data, an unsupported type, truncated data, a label outside the int
/// range, and sizes above `max_voxels` (refused before allocating).
IO_report read_segmentation(const std::string& filename, Label_image& image,
                            const Segmentation_options& options = Segmentation_options());

/// True when the extension of `filename` is one `read_segmentation()` reads.
bool is_segmentation_file(const std::string& filename);

} // namespace hexflow

#endif
