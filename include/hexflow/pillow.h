#ifndef HEXFLOW_PILLOW_H
#define HEXFLOW_PILLOW_H

/// \file pillow.h
/// Pillowing of segmented hex meshes (paper Sec. 4.1, Algorithm 1): one layer
/// of hexes is inserted inside each selected material component along its
/// boundary, so that no hex keeps two or more faces on one boundary patch.
/// The common boundary between components is not changed.

#include <hexflow/Boundary_data.h>
#include <hexflow/Status.h>
#include <hexflow/boundary_decomposition.h>

#include <string>
#include <vector>

namespace hexflow {

class Segmented_hex_mesh;

/// Which material components `pillow()` works on.
enum class Pillow_selection {
  with_doublets,  ///< components containing a hex with two or more faces on one patch (default)
  all,            ///< every component
  materials       ///< the components of the materials listed in `Pillow_parameters::materials`
};

/// Parameters of `pillow()`; every default is written here.
struct Pillow_parameters {
  /// Components to pillow. Default: `Pillow_selection::with_doublets`.
  Pillow_selection selection = Pillow_selection::with_doublets;
  /// With `Pillow_selection::materials`: the materials whose components are pillowed.
  std::vector<int> materials;
  /// Inward offset of the pillowed layer, as a fraction of the mean length of
  /// the shrink-set hex edges at each vertex. Default: 0.25. Must be in (0, 0.5].
  double offset = 0.25;
  /// A copy whose new hexes would not be valid has its offset halved (once
  /// per such hex, in up to 6 passes), but never below this fraction of the
  /// offset it started with: nearer its original it only makes a collapsed
  /// edge, which the scaled Jacobian does not see and no later stage opens
  /// (condition numbers up to 1e9 on valid polycrystals; tutorial 3). The
  /// hex is left to the untangling instead. In [0, 1]; 0: no floor (as
  /// before 2026-12-24). Default: 0.125.
  double min_offset_fraction = 0.125;
  /// At a *saddle* of the layer — a vertex whose layer quads face opposite
  /// ways, as on every voxel staircase of a diagonal interface — no single
  /// copy can make all new hexes there valid while the faces are planar
  /// (their corners at the vertex need the copy on both sides); the later
  /// surface fairing removes the conflict. false (default): pillow there
  /// anyway with the best direction (maximising the smallest dot product with
  /// the quads' inward normals): no doublet is left, and the few flat or
  /// inverted corners are counted in `new_nonpositive_corners` for the
  /// untangling stages. true: leave the hexes of such clusters out of the
  /// shrink set, so that every new hex is valid, at the price of keeping
  /// doublets there. In both cases a cluster whose best direction still
  /// makes an angle of more than ~96 degrees with one of its quads' inward
  /// normals (smallest dot product < -0.1: the layer wraps round the vertex,
  /// as where two other regions touch diagonally) is left out: those corners
  /// could never be repaired.
  bool exclude_saddles = false;
  /// A saddle at a *fixed* vertex (where curves meet) off a voxel staircase
  /// is different: the vertex never moves and its curves are already smooth
  /// there, so the fairing cannot remove the conflict, and the corners there
  /// stay flat (about 65 of the demo's 159 negative hex corners before this
  /// option). true (default): every hex of such a cluster (best smallest dot
  /// product below 0.1) whose layer quad at the vertex the best direction
  /// does not enter (dot product below 0.1) becomes a region of its own, so
  /// that the layer also runs between it and the rest of its component and
  /// the vertex gets a copy on each side; the clusters are then formed
  /// again. Each hex is split at most once; what is left is handled as
  /// above. Not where every layer quad at the vertex is flat across an axis
  /// (a voxel staircase), which the fairing resolves as any staircase saddle.
  /// Counted in `Pillow_report::split_hexes`. false: handled as above.
  bool split_fixed_saddles = true;
  /// Only count doublets and the layer that would be inserted; the mesh is
  /// not changed. Default: false.
  bool dry_run = false;
  /// How the boundary is decomposed into patches (before and after). Default: the defaults.
  Decomposition_options decomposition;
  /// false (default): the boundary is decomposed afresh before pillowing;
  /// what `boundary` holds on entry is ignored. true: `boundary` already is
  /// the current decomposition of `mesh`, made with `decomposition` (by
  /// `decompose_boundary()`, or left by an earlier `pillow()`), and is used as
  /// it is, saving one decomposition (about 3 s per million hexes). The
  /// results are then the same as with false. That the mesh was not changed
  /// since and the options are the same is the caller's promise; a
  /// `boundary` whose vertex count, patch ids or quads (the mesh's skin and
  /// interface faces, each once, with their hexes) do not fit the mesh is
  /// refused with `invalid_input`, the mesh and `boundary` untouched.
  bool use_given_boundary = false;
};

/// What `pillow()` did.
struct Pillow_report {
  Status status = Status::success;
  std::string message;
  std::size_t hex_doublets_before = 0;   ///< hexes with 2+ faces on one patch
  std::size_t hex_doublets_after = 0;
  std::size_t quad_doublets_before = 0;  ///< boundary quads with 2+ edges on curves (unchanged by hex pillowing)
  std::size_t quad_doublets_after = 0;
  std::size_t components = 0;            ///< material components of the mesh
  std::size_t components_pillowed = 0;
  std::size_t excluded_hexes = 0;        ///< left out of the shrink set (around non-manifold layer edges)
  std::size_t split_hexes = 0;           ///< made regions of their own at fixed-vertex saddles (`split_fixed_saddles`)
  std::size_t outer_layer_quads = 0;     ///< quads of the outer layer = hexes inserted
  std::size_t new_vertices = 0;
  std::size_t new_hexes = 0;
  std::size_t offset_reductions = 0;     ///< vertices whose offset was shortened to keep new hexes valid
  double min_scaled_jacobian_new_hexes = 1;  ///< worst corner of the inserted hexes
  std::size_t new_nonpositive_corners = 0;   ///< corners of inserted hexes with Jacobian <= 0 (saddles)
  double max_volume_change = 0;          ///< largest relative change of a material's volume
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// Pillows `mesh` and updates `boundary` (its decomposition, recomputed with
/// `parameters.decomposition`).
///
/// For each selected component (a face-connected set of hexes of one
/// material), Algorithm 1 of the paper:
/// 1. the shrink set is the whole component, minus the hexes around edges
///    where the shrink set's boundary is non-manifold (more than two of its
///    quads meet; Fig. 4c), repeated until there are none; the outer layer is
///    the shrink set's boundary: all its faces on the component boundary (the
///    interfaces and the outer skin), and its faces towards excluded hexes;
/// 2. every outer-layer vertex gets a copy moved inward (towards the centres
///    of its shrink-set hexes) by `offset` local edge lengths — one copy for
///    each face-connected cluster of shrink-set hexes around it, so that
///    components touching themselves at a vertex stay conforming; the
///    shrink-set hexes are reconnected to the copies and the gap is filled
///    with one new hex per outer-layer quad, of the component's material
///    (saddle vertices: see `Pillow_parameters::exclude_saddles`);
/// 3. the map is rebuilt from the new connectivity and validated, and the
///    boundary decomposed again. Where a hex that was valid (or a new hex
///    cut from one) gets a non-positive corner, the offsets of its copies
///    are halved; up to 6 passes over those hexes, a copy halved once for
///    each of its hexes that still fails in a pass (so on tangled inputs
///    some copies end very close to their vertex: 465 of the demo input's
///    29,218 within 0.001 edge lengths). The old map is
///    freed before the new one is built (one map in memory at a time), so
///    every handle into `mesh` is invalid afterwards. Should the rebuild fail
///    (`solver_failed`; not seen in practice), `mesh` is rebuilt from its own
///    arrays: the same vertices, hexes and materials, new handles.
/// The outer layer's own vertices do not move, so the interfaces, the skin
/// and every material's volume are unchanged (up to rounding).
///
/// Refused with `invalid_input`, the mesh untouched: a volume that is not a
/// combinatorial hexahedron, two 3-free faces with the same vertices
/// (non-conforming), bad parameters, a `boundary` that does not fit the mesh
/// (with `use_given_boundary`). (`Lcc::is_valid()` is not called: it
/// costs seconds on large meshes; the maps built by hexflow are valid, and
/// the tests check it.)
Pillow_report pillow(Segmented_hex_mesh& mesh, Boundary_data& boundary,
                     const Pillow_parameters& parameters = Pillow_parameters());

} // namespace hexflow

#endif
