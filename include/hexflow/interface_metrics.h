#ifndef HEXFLOW_INTERFACE_METRICS_H
#define HEXFLOW_INTERFACE_METRICS_H

/// \file interface_metrics.h
/// Two measures of how a processed mesh's boundary relates to its input
/// boundary: the distance of every boundary vertex to the input interface
/// (fidelity: "every boundary vertex within one mean edge length of the
/// input interface, mean displacement under 0.3 of it") and the dihedral
/// angles between neighbouring boundary quads of one patch (smoothness: a
/// voxel staircase has 90 degrees at each step, a flat patch 0). Flat arrays
/// only, no CGAL in this header; needs only `Boundary_data` (plain data).

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/Status.h>

#include <string>
#include <vector>

namespace hexflow {

/// Parameters of `interface_distance()`; every default is written here.
struct Interface_distance_parameters {
  /// true (default): a boundary vertex of `mesh` is measured only to the
  /// reference quads whose material pair (Patch::material,
  /// Patch::other_material; the outer skin is (m, -1)) is one of the material
  /// pairs of the boundary quads of `mesh` incident to the vertex. A surface
  /// vertex thus has one pair, a vertex on a curve between grains a, b, c has
  /// {(a,b), (a,c), (b,c)} (and the skin pairs where the curve meets the
  /// outer skin). This is what a displacement means: a vertex that slid from
  /// the a|b interface towards the nearby a|c one is far from where it
  /// belongs even when it lies close to some other interface. The box side of
  /// a skin patch is not part of the pair (a skin vertex may slide along the
  /// skin across a box edge only on the same material's skin). A vertex none
  /// of whose pairs occurs in the reference is measured to the whole
  /// reference boundary and counted in `Interface_distance_report::unmatched`.
  /// false: every vertex is measured to the whole reference boundary (all
  /// skin and interface quads).
  bool same_material_pair = true;
  /// Where not null, receives the distance of every vertex of `mesh`
  /// (resized to the number of its vertices; 0 for interior vertices, which
  /// are not measured). Default: nullptr.
  std::vector<double>* vertex_distances = nullptr;
};

/// What `interface_distance()` measured.
struct Interface_distance_report {
  Status status = Status::success;
  std::string message;
  std::size_t vertices = 0;        ///< boundary vertices of `mesh` measured (vertex class not interior)
  std::size_t reference_quads = 0; ///< boundary quads of the reference = 4 x triangles searched
  std::size_t unmatched = 0;       ///< vertices measured to the whole reference (no common material pair)
  double max = 0;                  ///< largest distance (0 when no vertex)
  double mean = 0;                 ///< mean distance over the measured vertices (0 when none)
  Index max_vertex = -1;           ///< a vertex of `mesh` at distance `max` (the lowest index); -1 when none
  /// Mean length of the hex edges of `reference`: the mean over the 12 edges
  /// of every hex (an edge shared by k hexes counts k times).
  double reference_edge_length = 0;
  double relative_max = 0;         ///< max / reference_edge_length
  double relative_mean = 0;        ///< mean / reference_edge_length
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// The Euclidean distance of every boundary vertex of `mesh` (every vertex
/// whose `boundary.vertex_class` is not interior) to the reference interface:
/// the union of the boundary quads (outer skin and interfaces) of
/// `reference_boundary`, restricted by `p.same_material_pair`.
///
/// Each reference quad (x0, x1, x2, x3) is the surface of the four triangles
/// (x_j, x_{j+1}, c) around its centroid c = (x0 + x1 + x2 + x3) / 4. It is
/// the quad itself when the quad is planar; otherwise it has the bilinear
/// quad's four straight edges and passes through its centre (the bilinear
/// point at (1/2, 1/2)), without the bias of either diagonal split. The
/// point-triangle distances are exact closest-point computations (Voronoi
/// regions of the triangle; a degenerate triangle falls back to its edges)
/// in double precision, searched through a bounding volume hierarchy (one per
/// material pair), so a vertex of the reference is at distance exactly 0
/// and the cost is O((V + Q) log Q) for V vertices and Q reference quads.
///
/// The two meshes need not have the same vertices or connectivity (a
/// pillowed or refined mesh against its input is fine). `relative_max` and
/// `relative_mean` are invariant under a uniform scaling of both meshes.
///
/// Status: `invalid_input` (nothing measured) when a boundary's
/// `vertex_class` does not have one entry per vertex of its mesh, a quad
/// names a vertex or patch out of range, the reference has no hexes or no
/// boundary quads, or a coordinate is not finite.
Interface_distance_report interface_distance(const Hex_mesh_data& reference, const Boundary_data& reference_boundary,
                                             const Hex_mesh_data& mesh, const Boundary_data& boundary,
                                             const Interface_distance_parameters& p = {});

/// What `patch_dihedral_angles()` measured. Angles in degrees.
struct Dihedral_report {
  Status status = Status::success;
  std::string message;
  std::size_t count = 0;     ///< quad pairs measured
  std::size_t degenerate = 0; ///< pairs skipped because a quad normal vanished (zero diagonal cross product)
  double mean = 0;           ///< mean angle over the pairs (0 when none)
  double max = 0;            ///< largest angle (0 when none)
  std::vector<double> patch_mean;        ///< mean angle per patch (index = patch id; 0 when it has no pair)
  std::vector<std::size_t> patch_count;  ///< pairs per patch
  /// The same means with each pair weighted by the area of its two quads
  /// (|(x2 - x0) x (x3 - x1)| / 2 each): a sheet of thin new quads (curve
  /// pillowing) dilutes the plain mean with near-zero angles, much less
  /// this one. `patch_area` is each patch's total weight.
  double area_weighted_mean = 0;
  std::vector<double> patch_area_weighted_mean;
  std::vector<double> patch_area;
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// The dihedral angles of every pair of boundary quads of one patch that
/// share an edge which is not a curve edge: the edge (a pair of vertex ids)
/// carries exactly these two boundary quads, both have the same `patch`, and
/// it is not two consecutive vertices of a `boundary.curves` chain (which
/// excludes feature-angle creases). The angle is that between the unit quad
/// normals n = (x2 - x0) x (x3 - x1) / |...| (the quads of a patch are
/// oriented alike, so a flat patch gives 0 and every step edge of a voxel
/// staircase 90), acos of their clamped dot product.
///
/// Status: `invalid_input` when a quad names a vertex or patch out of range.
Dihedral_report patch_dihedral_angles(const Hex_mesh_data& mesh, const Boundary_data& boundary);

} // namespace hexflow

#endif
