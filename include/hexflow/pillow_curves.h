#ifndef HEXFLOW_PILLOW_CURVES_H
#define HEXFLOW_PILLOW_CURVES_H

/// \file pillow_curves.h
/// Curve pillowing of segmented hex meshes: the hex-mesh analogue of the
/// quad-patch pillowing of the paper's Fig. 2 (`pillow_quad_patches()`). A
/// sheet of hexes is inserted along the curves of each selected boundary
/// patch, so that no boundary quad keeps two or more edges on curves (a
/// "quad doublet": on a straight curve its corner between the two curve edges
/// is flat, and no motion of the curve vertices can open it). Meant to run
/// after `pillow()` (Algorithm 1); the boundary surfaces are not changed.

#include <hexflow/Boundary_data.h>
#include <hexflow/Status.h>
#include <hexflow/boundary_decomposition.h>

#include <string>
#include <vector>

namespace hexflow {

class Segmented_hex_mesh;

/// Parameters of `pillow_curves()`; every default is written here.
struct Pillow_curves_parameters {
  /// Offset of the new sheet. For a copy of a boundary vertex: the fraction
  /// of the boundary edge (or of the boundary quad's diagonal, in bilinear
  /// coordinates) it moves along; for an interior copy: the fraction of the
  /// mean region-hex edge at the vertex, but at most half the shortest one.
  /// Default: 0.25. Must be in (0, 0.5].
  double offset = 0.25;
  /// As `Pillow_parameters::min_offset_fraction`. Default: 0.125.
  double min_offset_fraction = 0.125;
  /// Patches pillowed: false (default) the patches that contain a quad
  /// doublet; true every patch.
  bool all_patches = false;
  /// A quad whose two curve edges meet at an angle below this (degrees) is
  /// left out with its hexes, as in `Quad_pillow_parameters::small_angle`:
  /// a real corner of the patch; unless two of its curve edges also meet at
  /// an angle above `flat_angle` (a flat corner, which inverts as the curves
  /// are faired and which only the sheet opens; tutorial 3). The sheet would
  /// split such a corner in two. Default: 60 (70-90 met every target on a
  /// few more inputs, but left more doublets and rougher interfaces, and 80
  /// took the 1M-hex input to a condition number of 798 instead of 120;
  /// tutorial 3, "Small and flat corners"). In [0, 180].
  double small_angle = 60;
  /// See `small_angle`: two curve edges of a quad meeting above this angle
  /// (degrees) make a flat corner, and the quad is pillowed even when it has
  /// a small one. Default: 170. In [0, 180]. Until 2026-12-24 it was
  /// max(180 - small_angle, small_angle), 120 with the defaults. That
  /// pillowed patches of one quad between two curves that meet at both ends
  /// at a small angle (corners of about 30, 150, 30 and 150 degrees): the
  /// sheet split each small corner in two, and the fairing narrowed the
  /// halves to about 10 and 20 degrees, the demo's worst hex corners.
  /// Measured through the whole pipeline (tutorial 3, "Small and flat
  /// corners"): on the demo worst hex corner 0.046 -> 0.080, largest
  /// condition number 183 -> 87; on the 1M-hex bench input 0.033 -> 0.055
  /// and 690 -> 120.
  double flat_angle = 170;
  /// A copy of a boundary vertex slides along the boundary, away from the
  /// curve. Its cluster is left out when the slide enters one of the
  /// cluster's layer quads at the vertex by less than this: the cosine
  /// between the slide and the quad's inward normal (0: parallel to it, the
  /// new hex there flat; below 0: inverted from the start). Default: 0.01,
  /// just above parallel: exactly parallel slides are common on voxel
  /// staircases. Measured through the whole pipeline against the earlier
  /// 0.1 (tutorial 3): on the demo 786 instead of 1,060 quad doublets left
  /// by the stage, and 115 / 116 instead of 120 / 130 negative hex / quad
  /// corners at the end. In [-0.1, 1]; a copy is never placed with a
  /// direction below -0.1.
  double min_slide_entry = 0.01;
  /// A boundary copy inside a boundary quad goes to its bilinear point
  /// (offset, offset), on the quad's diagonal from the vertex, or, when true
  /// and some layer normal at the vertex is off the coordinate axes, to
  /// (offset, k offset) or (k offset, offset), k = 0.1, 0.25, 0.5 or 0.75,
  /// whichever enters the layer quads best: where the slab's side faces are
  /// tilted, a slide nearer one of the quad's edges enters them when the
  /// diagonal does not. Default: true. `improve_segmented_hex_mesh()` uses
  /// it only when the input is not a voxel staircase (tutorial 3: on the
  /// demo it took the doublets the stage leaves from 786 to 486 and the
  /// negative hex / quad corners at the end from 115 / 116 to 112 / 108;
  /// on staircases, where the stage runs on the already faired mesh, it made
  /// three of twelve small voxel polycrystals end less smooth, one falling
  /// back to its input).
  bool off_diagonal_slides = true;
  /// Hexes (indices into the mesh's `to_hex_mesh_data()` order) left out of
  /// every slab, as if they had faces on two patches: no sheet runs through
  /// them. Default: none. An index outside the mesh is refused with
  /// `invalid_input`.
  std::vector<Index> excluded_hexes;
  /// Only count the doublets and the sheet that would be inserted; the mesh
  /// is not changed. Default: false.
  bool dry_run = false;
  /// How the boundary is decomposed into patches (before and after). Default: the defaults.
  Decomposition_options decomposition;
  /// As `Pillow_parameters::use_given_boundary`: true uses `boundary` as the
  /// current decomposition (checked to fit the mesh; refused with
  /// `invalid_input` otherwise) instead of decomposing afresh. Default: false.
  bool use_given_boundary = false;
};

/// What `pillow_curves()` did.
struct Pillow_curves_report {
  Status status = Status::success;
  std::string message;
  std::size_t quad_doublets_before = 0;  ///< boundary quads with 2+ edges on curves
  std::size_t quad_doublets_after = 0;
  std::size_t hex_doublets_before = 0;   ///< hexes with 2+ faces on one patch
  std::size_t hex_doublets_after = 0;
  std::size_t patches = 0;               ///< patches of the decomposition before
  std::size_t patches_pillowed = 0;      ///< selected patches (regions)
  std::size_t small_angle_quads = 0;     ///< quads left out for a small angle between their curve edges
  std::size_t unassigned_hexes = 0;      ///< hexes of selected patches left out: faces on two or more patches
  std::size_t excluded_hexes = 0;        ///< left out to keep the sheet manifold and placeable
  std::size_t layer_quads = 0;           ///< faces of the sheet = hexes inserted
  std::size_t new_vertices = 0;
  std::size_t new_hexes = 0;
  std::size_t offset_reductions = 0;     ///< copies whose offset was halved to keep new hexes valid
  double min_scaled_jacobian_new_hexes = 1;  ///< worst corner of the inserted hexes
  std::size_t new_nonpositive_corners = 0;   ///< corners of inserted hexes with Jacobian <= 0
  double max_volume_change = 0;          ///< largest relative change of a material's volume
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// Curve-pillows `mesh` and updates `boundary` (recomputed with
/// `parameters.decomposition`).
///
/// Each selected patch P (one containing a quad doublet) makes one region:
/// its *slab*, the hexes with a face on P — on an interface between
/// materials A and B the A-hexes and the B-hexes of P's quads (two-sided), on
/// the outer skin the inner hexes (one-sided). Left out: the hexes of quads
/// whose two curve edges meet at less than `small_angle` (real corners), of
/// hexes with faces on two or more patches (as at the edges of a component
/// `pillow()` left alone: run it with `Pillow_selection::all` to cover every
/// component), and, iteratively, those around
/// edges where the sheet would be non-manifold, and the clusters round a
/// vertex where the sheet would close with only two quads (where a grain
/// touches itself diagonally: the edge from the vertex to its copy would have
/// two hexes sharing two faces, flat whatever the placement). One layer is inserted inside
/// every region along its faces towards hexes outside it (other regions'
/// hexes included), except its faces on the outer skin, where the sheet
/// ends; P's own quads are inside the two-sided slab and get none. At a
/// curve vertex v of P the slab's layer faces are the side faces through
/// the curve edges, so its copy v' (one per face-connected cluster of region
/// hexes, shared by the A and the B side) moves along P away from the
/// curve: the new quads (v, w, w', v') of P have one curve edge and the old
/// doublet quads no longer touch the curve. New hexes get the material of the
/// hex they were cut from. Copies of boundary vertices are placed on the
/// boundary quads of their cluster that get no layer (on a boundary edge,
/// or at a bilinear point of such a quad; a cluster whose best slide still
/// enters a layer face by less than `min_slide_entry` is left out; a copy whose boundary quads all get a layer moves inward as in
/// `pillow()`), the original vertices do not move: the interfaces, the skin and the
/// material volumes are kept exactly where the boundary quads are planar (on
/// non-planar quads the change is second order; `max_volume_change` reports
/// it). Offsets that would make a new or reconnected hex corner non-positive
/// (of a hex valid before) are halved, up to 6 times; what is left is
/// counted in `new_nonpositive_corners`. Every handle into `mesh` is invalid
/// afterwards (the map is rebuilt, as in `pillow()`).
///
/// Refused with `invalid_input`, the mesh and `boundary` untouched: bad
/// parameters, a volume that is not a combinatorial hexahedron, a
/// non-conforming mesh, a given `boundary` that does not fit.
Pillow_curves_report pillow_curves(Segmented_hex_mesh& mesh, Boundary_data& boundary,
                                   const Pillow_curves_parameters& parameters = Pillow_curves_parameters());

} // namespace hexflow

#endif
