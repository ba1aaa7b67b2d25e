#ifndef HEXFLOW_MESH_SEGMENTATION_H
#define HEXFLOW_MESH_SEGMENTATION_H

/// \file mesh_segmentation.h
/// From a labelled voxel image to a conforming multi-material hex mesh: one
/// hex per (kept) voxel, vertices shared between neighbouring voxels,
/// material = label.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/IO/read_segmentation.h>
#include <hexflow/Status.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hexflow {

/// Parameters of `mesh_segmentation()`.
struct Segmentation_mesh_parameters {
  /// Labels whose voxels get no hex (voids, e.g. the background 0). The
  /// holes they leave are bounded by the faces of the kept hexes.
  std::vector<int> remove;
  /// Downsampling factor k >= 1: each block of k x k x k voxels becomes one
  /// hex whose material is the most frequent label of the block (majority
  /// vote; ties go to the smallest label; removed labels vote like the others,
  /// so a block that is mostly void stays void). Blocks at the upper ends may
  /// be partial (ceil(n / k) blocks per axis); the hex keeps the size of a
  /// full block, so the mesh may extend up to k - 1 voxels beyond the image.
  int downsample = 1;
  /// When set (non-zero), replace the image's voxel size / origin.
  Point_3d voxel_size = {{0, 0, 0}};
  bool override_origin = false;
  Point_3d origin = {{0, 0, 0}};
  /// Refuse to build a mesh needing more memory than this (bytes; estimated
  /// before any allocation from the number of kept voxels). Default 16 GiB.
  std::uint64_t max_bytes = std::uint64_t(16) << 30;
};

/// What `mesh_segmentation()` did.
struct Segmentation_mesh_report {
  Status status = Status::success;  ///< success or invalid_input
  std::string message;
  Index voxels = 0;                 ///< voxels of the image
  Index hexes = 0;                  ///< hexes created
  Index vertices = 0;               ///< vertices created
  Index removed_voxels = 0;         ///< voxels (after downsampling: blocks) left void
  std::vector<std::pair<int, Index>> materials;  ///< (label, hex count), increasing label
  bool ok() const { return status == Status::success; }
};

/// Builds the voxel mesh of `image` into `mesh` (cleared first). Hexes are
/// in x-fastest voxel order; vertices are numbered in order of first use.
/// Hex (i, j, k) has the corners (i, j, k), (i+1, j, k), (i+1, j+1, k),
/// (i, j+1, k), then the same at k+1 (VTK order, positive orientation for
/// positive voxel sizes).
Segmentation_mesh_report mesh_segmentation(const Label_image& image, Hex_mesh_data& mesh,
                                           const Segmentation_mesh_parameters& parameters =
                                               Segmentation_mesh_parameters());

} // namespace hexflow

#endif
