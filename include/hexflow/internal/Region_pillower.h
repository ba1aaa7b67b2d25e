#ifndef HEXFLOW_INTERNAL_REGION_PILLOWER_H
#define HEXFLOW_INTERNAL_REGION_PILLOWER_H

/// \file Region_pillower.h
/// The engine shared by `pillow()` (Algorithm 1) and `pillow_curves()`: one
/// layer of hexes is inserted inside each *region* (a set of hexes with one
/// label) along the region's boundary faces. Algorithm 1 labels the hexes by
/// material component; `pillow_curves()` labels the two-sided slab of hexes
/// along each selected boundary patch. The engine itself lives in
/// src/core/pillow.cpp (copy placement, offset halving, saddle handling,
/// rebuild of the map, re-decomposition).

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/pillow.h>

#include <functional>
#include <vector>

namespace hexflow {

class Segmented_hex_mesh;

namespace internal {

/// How `pillow_regions()` labels and pillows.
struct Region_pillowing {
  /// Offset, dry run, decomposition options and `use_given_boundary` are
  /// used as in `pillow()`; the selection fields are ignored.
  Pillow_parameters parameters;
  /// The region of every hex (-1: in no region, never shrunk), from the
  /// mesh's arrays and the decomposition before pillowing. Called once.
  std::function<std::vector<int>(const Hex_mesh_data& data, const Boundary_data& before)> regions;
  /// A copy of a boundary vertex slides along the boundary; its cluster
  /// leaves the region when the slide enters one of the cluster's layer
  /// quads at the vertex by less than this (the cosine between the slide and
  /// the quad's inward normal). As `Pillow_curves_parameters::min_slide_entry`.
  double min_slide_entry = 0.01;
  /// As `Pillow_curves_parameters::off_diagonal_slides`.
  bool off_diagonal_slides = true;
};

/// Inserts a layer inside every region along its faces towards hexes outside
/// the region (other regions included), except the faces on the outer skin
/// (where the sheet ends). Copies of boundary vertices are placed on the
/// boundary quads of their cluster that are not layer faces (along a
/// boundary edge, or inside such a quad at its bilinear point), so the
/// boundary and every material's volume are kept exactly where the boundary
/// quads are planar; a copy with no such quad moves inward as in
/// `pillow()`; a cluster whose slide does not enter every layer quad at the
/// vertex by `min_slide_entry` leaves the region. Other copies are placed as
/// in `pillow()`, at most half the shortest region edge at the vertex from
/// it. A cluster whose layer quads close round its vertex with only two
/// quads leaves the region (the two new hexes there would share two faces). `boundary` is updated as in `pillow()`. Throws nothing: errors are in
/// the report (`invalid_input`, mesh untouched).
Pillow_report pillow_regions(Segmented_hex_mesh& mesh, Boundary_data& boundary, const Region_pillowing& setup);

} // namespace internal
} // namespace hexflow

#endif
