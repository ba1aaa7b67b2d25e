#ifndef HEXFLOW_INTERNAL_VOLUME_RESTORER_H
#define HEXFLOW_INTERNAL_VOLUME_RESTORER_H

/// \file internal/Volume_restorer.h
/// The volume restoration stage of `improve_segmented_hex_mesh()`: after the
/// boundary has been faired, every movable patch is offset along its vertex
/// normals by one distance delta_P so that each material gets its input
/// volume back. The deficits d_m = V_m(input) - V_m(now) are linear in the
/// offsets (to first order): d = J delta with J[m][P] = +A_P when m is the
/// patch's `material`, -A_P when m is its `other_material` (A_P: the area the
/// surface vertices of P carry). The offsets of least weighted norm sum A_P
/// delta_P^2 are delta = W^-1 J^T (J W^-1 J^T)^+ d; the step is repeated with
/// the exact volumes a few times. Curve and fixed vertices stay put, patches on
/// a side of the bounding box too (they must stay planar). A vertex move that
/// would turn a positive hex corner non-positive is halved, then dropped.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>

#include <cstddef>
#include <map>

namespace hexflow {
namespace internal {

struct Volume_restoration_report {
  double max_relative_change_before = 0;  ///< against the target volumes
  double max_relative_change_after = 0;
  int iterations = 0;
  std::size_t moves_refused = 0;          ///< vertex moves dropped to keep hex corners valid
  std::size_t patches_moved = 0;
};

/// Moves the surface vertices of `mesh` towards material volumes `target`.
/// Iterates until every material is within `tolerance` (relative) of its
/// target or `max_iterations` are done. An offset is clamped to
/// `max_offset_fraction` of the patch's mean edge length per iteration.
Volume_restoration_report restore_material_volumes(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                                   const std::map<int, double>& target, double tolerance = 1e-4,
                                                   int max_iterations = 4, double max_offset_fraction = 0.25);

} // namespace internal
} // namespace hexflow

#endif
