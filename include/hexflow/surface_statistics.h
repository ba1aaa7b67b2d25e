#ifndef HEXFLOW_SURFACE_STATISTICS_H
#define HEXFLOW_SURFACE_STATISTICS_H

/// \file surface_statistics.h
/// Quality of a quad surface in the form of the paper's Tables 1 and 2: the
/// scaled Jacobian of the 4 corners of every quad (quality.h's
/// `quad_corner_metrics`: normals summed per patch), its worst and best
/// value, the negative count and the bins 0-0.2, ..., 0.8-1.0; the area and
/// the volume enclosed per material.

#include <hexflow/Quad_surface.h>
#include <hexflow/statistics.h>

#include <map>
#include <string>
#include <vector>

namespace hexflow {

/// One row of Table 1/2 plus area and volumes.
struct Surface_statistics {
  std::size_t vertices = 0;        ///< vertices on at least one quad
  std::size_t quads = 0;
  Jacobian_statistics jacobian;    ///< scaled corner Jacobians; `bins` and `fine_bins` are both {0, 0.2, ..., 1}
  /// Quads with two or more edges on curves (the quad doublets of Sec. 4.1,
  /// which quad pillowing removes). Curve edges as in
  /// `classify_quad_surface()`: edges with other than two quads, or whose two
  /// quads lie in different patches.
  std::size_t quad_doublets = 0;
  double area = 0;                 ///< sum of `quad_area()`
  /// Enclosed volume of each material m >= 0: the flux (1/3) of x . n over
  /// the bilinear quads of its patches (+ on the `material` side, - on the
  /// `other_material` side), exact for bilinear quads, so equal to the sum
  /// of the trilinear hex volumes when the surface is a hex mesh's boundary.
  std::map<int, double> volume_by_material;
  std::map<int, bool> closed_by_material;  ///< whether the material's oriented quads form a closed surface
  double volume = 0;               ///< sum of volume_by_material
  bool closed = false;             ///< every material closed (then `volume` is meaningful)
};

/// Computes the statistics of `surface` (points of no quad are ignored).
Surface_statistics compute_surface_statistics(const Quad_surface& surface);

/// Total area of the quads (`quad_area()` each, compensated sum).
double surface_area(const Quad_surface& surface);

/// The enclosed volume of every material, as in `Surface_statistics`.
std::map<int, double> enclosed_volumes(const Quad_surface& surface);

/// A table in the layout of the paper's Table 1: one row per named
/// statistics (worst, best, negative, the five bins, volume and its change
/// relative to `reference` when `reference` >= 0 is the row index), plus the
/// quad doublets after the negative count.
std::string to_text(const std::vector<std::pair<std::string, Surface_statistics>>& rows, int reference = -1);

/// JSON object: vertices, quads, scaled_jacobian {min,max,mean}, negative_corners, quad_doublets,
/// bins {edges, counts}, area, volume, closed, volume_by_material.
std::string to_json(const Surface_statistics& s, int indent = 2);

} // namespace hexflow

#endif
