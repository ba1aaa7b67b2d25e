#ifndef HEXFLOW_BOUNDARY_DECOMPOSITION_H
#define HEXFLOW_BOUNDARY_DECOMPOSITION_H

/// \file boundary_decomposition.h
/// Splits the non-manifold boundary of a segmented hex mesh (faces on the
/// outer skin and faces between two materials) into surface patches and
/// curves, and classifies every vertex as fixed, curve, surface or interior
/// (paper, Sec. 3.1).

#include <hexflow/Boundary_data.h>
#include <hexflow/Status.h>

#include <string>
#include <vector>

namespace hexflow {

class Segmented_hex_mesh;

/// Options of `decompose_boundary()`.
struct Decomposition_options {
  /// Outer-skin faces lying on one side of the axis-aligned bounding box of
  /// the skin (all four vertices within `box_tolerance` of the plane) form a
  /// patch of their own per side, so that the box's edges are curves and its
  /// corners fixed (paper Sec. 5.2: a segmentation's domain box). Default: true.
  bool split_box_sides = true;
  /// Tolerance of the box-side test, relative to the box diagonal. Default: 1e-6.
  /// A side's plane is the outermost skin quad flat across the axis (within
  /// the tolerance) when it lies within 100 tolerances of the bounding box,
  /// so that a vertex a little outside takes only its own quads off the side.
  double box_tolerance = 1e-6;
  /// Feature angle in degrees: two outer-skin quads of one patch whose normals
  /// differ by more than this are separated by a curve (for CAD-like parts).
  /// 0 (default) = off: the steps of a voxel staircase are not features.
  double feature_angle = 0;
};

/// What `decompose_boundary()` found.
struct Decomposition_report {
  Status status = Status::success;
  std::string message;
  std::size_t boundary_quads = 0, skin_quads = 0, interface_quads = 0;
  std::size_t patches = 0, curves = 0, closed_curves = 0;
  std::size_t fixed = 0, curve = 0, surface = 0, interior = 0;  ///< vertex classes
  std::size_t non_manifold_edges = 0;  ///< boundary edges with 3+ boundary quads
  std::size_t feature_edges = 0;       ///< skin edges split by the feature angle
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// Decomposes the boundary of `mesh` into `boundary` (overwritten).
///
/// - Boundary quads: faces that are 3-free in the map (outer skin) or whose
///   3-neighbour volume has another material (interfaces), each once, oriented
///   out of its lower-material hex (the only hex on the skin).
/// - Patches: connected sets of boundary quads with the same material pair
///   (outside = -1) and box side, connected across edges that carry exactly
///   two boundary quads (found by turning around the edge in the map,
///   alternating beta2 and beta3).
/// - Curve edges: boundary edges with other than two boundary quads, or whose
///   two quads lie in different patches, or split by the feature angle.
/// - Fixed vertices: vertices with one or three or more curve edges, with two
///   curve edges that separate different sets of patches, or whose quads touch
///   patches other than those of their curve edges, or (without curve edges)
///   whose quads form more than one fan (non-manifold).
/// - Curves: maximal chains of curve edges through curve vertices, split at
///   fixed vertices; chains without a fixed vertex are closed curves.
/// Deterministic: ids follow the hex order of the mesh.
Decomposition_report decompose_boundary(const Segmented_hex_mesh& mesh, Boundary_data& boundary,
                                        const Decomposition_options& options = Decomposition_options());

} // namespace hexflow

#endif
