#ifndef HEXFLOW_OPTIMIZATION_PARAMETERS_H
#define HEXFLOW_OPTIMIZATION_PARAMETERS_H

/// \file optimization_parameters.h
/// Every parameter of the hex interior optimisation (paper Sec. 4.6) with its
/// default, in one place: `untangle()` (untangle.h, Eq. 19),
/// `optimize_interior()` (optimize_interior.h, Eq. 20-22),
/// `improve_jacobians()` (improve_jacobians.h, Sec. 4.6.3) and the three in a
/// row, `optimize_hex_mesh()` (optimize_hex_mesh.h). The tutorial
/// doc/tutorials/05_interior_optimization.md lists the same defaults (a test
/// compares them).
///
/// Scale invariance: every length is relative to the local edge length l_v
/// (the mean length of the hex edges at vertex v) or to h (the cube root of
/// the mean hex volume of a material); every quality measure is a scaled
/// Jacobian. A mesh scaled by s is optimised to the same mesh scaled by s.

#include <hexflow/Hex_mesh_data.h>

#include <map>
#include <vector>

namespace hexflow {

/// How the vertices on the boundary (outer skin and material interfaces) may move.
enum class Boundary_motion {
  fixed,  ///< only interior vertices move
  slide   ///< surface vertices slide in their patch and curve vertices along their curve, each
          ///< projected back onto the *reference* interface; fixed vertices move only within
          ///< Motion_parameters::junction_radius
};

inline const char* to_string(Boundary_motion m) { return m == Boundary_motion::fixed ? "fixed" : "slide"; }

/// What every stage shares: which vertices move and onto what they are kept.
struct Motion_parameters {
  /// Boundary vertices: slide (default) or fixed. Vertices of class `fixed`
  /// move only with `slide`, within `junction_radius`.
  Boundary_motion boundary = Boundary_motion::slide;
  /// The positions that define the interface the sliding vertices are
  /// projected onto (the boundary quads and curves of `Boundary_data` at these
  /// positions) and the reference volume of each material. Same size as the
  /// mesh's points. nullptr (default): the positions at the start of the call.
  /// A pipeline that calls several stages passes the positions it started
  /// from, so that the stages do not drift from the input interface.
  const std::vector<Point_3d>* reference_points = nullptr;
  /// A boundary move is refused when it would take the volume of a material
  /// further than this fraction from its reference volume (the volume of the
  /// reference positions). Interior moves keep every material volume exactly
  /// (the signed trilinear volumes of a material sum to the volume its
  /// boundary quads enclose). Default: 0.004 (0.4 %, inside the 0.5 % target).
  double volume_tolerance = 0.004;
  /// When not empty: the reference volume of each material, instead of the
  /// volume at `reference_points`. A pipeline whose earlier stages (fairing)
  /// moved the interface passes the volumes of its *input* here, so that the
  /// guard measures from the input while the vertices slide on the faired
  /// interface. Every material of the mesh must be present, with a finite
  /// volume. Default: empty.
  std::map<int, double> reference_volumes;
  /// Every move keeps each edge at the moved vertex at least this fraction
  /// of the vertex's local edge length l_v before the move (or no shorter
  /// than it was): the scaled Jacobian alone does not see an edge collapse,
  /// the condition number does. Default: 0.1.
  double min_edge_fraction = 0.1;
  /// A sliding move keeps the smallest scaled corner Jacobian of the boundary
  /// quads at the vertex (quality.h's quad metric, normals within the patch)
  /// at least min(this, its value before the move). Default: 0.2.
  double min_quad_scaled_jacobian = 0.2;
  /// With `slide`, a vertex of class `fixed` (a curve end: a junction of
  /// three or more curve edges, a corner of a patch) moves within a ball of
  /// this fraction of its mean edge length around its reference position,
  /// off the reference interface: in 3D inside the mesh; on the outer skin it
  /// keeps the coordinate of every box side it lies on (in the side's plane,
  /// along a box edge), and at a box corner or on a skin off the box sides it
  /// stays. Such a move is guarded like a sliding one, and no boundary-quad
  /// corner that depends on the vertex and was valid turns non-positive.
  /// Where the curves of a junction meet flat, the hexes there have corners
  /// that no move of the other vertices opens (the demo's last inverted
  /// corners; doc/tutorials/05_interior_optimization.md). 0: fixed vertices
  /// never move. Must be in [0, 1]. Default: 0.3.
  double junction_radius = 0.3;
  /// With `slide`, a curve vertex v at a flat quad doublet corner (a boundary
  /// quad whose two edges at v are both v's curve edges, with its corner at v
  /// below `min_quad_scaled_jacobian` at the start of the call) may leave its
  /// curve: it moves within this fraction of its mean edge length of the
  /// nearest point of its reference curve, in 3D inside the mesh, in a box
  /// side's plane on it (on a box edge or a skin off the box sides it only
  /// slides). Such a move is guarded like a junction's. Along a straight
  /// curve that corner is flat, and sliding cannot open it: the demo's last
  /// inverted corners were there (doc/tutorials/05_interior_optimization.md).
  /// 0: curve vertices only slide. Must be in [0, 1]. Default: 0.3.
  double doublet_kink_radius = 0.3;
  /// With `slide`, a surface vertex of an interface between two materials
  /// (none of its boundary quads on the outer skin) one of whose dependent
  /// hex corners is below `surface_release_below` at the start of the call
  /// may leave its patch: it moves in 3D within this fraction of its mean
  /// edge length of the nearest point of its reference patch. Such a move is
  /// guarded like a junction's. Where a hex has two or three faces on a
  /// smoothed patch (a doublet that pillowing left), or the patch runs flat
  /// through a corner, sliding cannot open that corner: on the demo 1,732
  /// corners stayed below 0.2 (doc/tutorials/05_interior_optimization.md).
  /// 0: surface vertices only slide. Must be in [0, 1]. Default: 0.3.
  double surface_release_radius = 0.3;
  /// See `surface_release_radius`. Must be in [-1, 1]. Default: 0.2.
  double surface_release_below = 0.2;
};

/// Local untangling, Eq. (19): each vertex v one of whose dependent corners
/// has a scaled Jacobian below `threshold` is moved to the solution of
/// max t  s.t.  J_k(x_v + d) / L_k >= t for every corner k whose Jacobian depends on x_v,
/// |d_j| <= r (each coordinate; in the tangent plane or along the curve for a sliding vertex)
/// where L_k is the product of the three edge lengths of corner k at the
/// current positions (so the objective is the linearised scaled Jacobian)
/// and r = `trust_region` l_v. The dependent corners of v are, in every hex at
/// v, the corner at v and the three corners at its edge neighbours (det(e1,
/// e2, e3) is affine in each of its four points). GLPK simplex. The move is
/// checked on the exact scaled Jacobians (halved when refused); when the LP
/// cannot raise the minimum, v steps along the gradient of its star's
/// deficit sum_k max(0, threshold - SJ_k) instead (kept when the deficit
/// falls and the minimum does not). Sweeps visit the worst stars first.
struct Untangle_parameters {
  /// A vertex is relocated when the smallest scaled Jacobian of its dependent
  /// corners is below this. Default: 0.05 (inverted and nearly flat corners).
  double threshold = 0.05;
  /// Half-width r of the box of the move, as a fraction of l_v. Default: 0.5.
  double trust_region = 0.5;
  /// Sweeps over the vertices (index order); the stage stops earlier when a
  /// sweep accepts no move, or after 3 sweeps in a row that neither lower the
  /// number of corners below the threshold nor raise the worst corner (the
  /// same rule for the LP sweeps of the threshold pass). Default: 100.
  int max_sweeps = 100;
  /// A rejected LP move (the exact scaled Jacobians did not improve) is halved
  /// up to this many times. Default: 4.
  int halvings = 4;
  /// Before the LP sweeps: this many plain Laplacian passes (each interior
  /// vertex to the mean of its edge neighbours) over the interior vertices
  /// within `laplacian_rings` hex rings of an inverted or flat corner, kept
  /// only when the mesh then has fewer inverted or flat corners (smooth
  /// first, then untangle locally). 0: none. Default: 10.
  int laplacian_passes = 10;
  /// Default: 2.
  int laplacian_rings = 2;
  /// A move is accepted when the smallest scaled Jacobian of the dependent
  /// corners rises by more than this and no dependent corner becomes
  /// inverted (and a deficit move when the deficit falls by more than this).
  /// Larger values stop the creeping of many tiny gains. Default: 1e-4.
  double min_improvement = 1e-4;
  Motion_parameters motion;
};

/// Global optimisation, Eq. (20)-(22): explicit Euler steps of the L2
/// gradient flow of
/// E = 1/2 sum_i E1(x_i) + lambda sum_i E2(x_i)
/// over the interior vertices (boundary vertices stay where they are), with
/// E1 the squared deviations of the edge, face-diagonal and hex-diagonal
/// distances from h, sqrt(2) h and sqrt(3) h, and E2 the squared deviations
/// of the corner Jacobians at x_i from their mean. h = cube root of the mean
/// hex volume of the vertex's material.
struct Global_optimization_parameters {
  /// Explicit Euler iterations. Default: 20.
  int iterations = 20;
  /// Time step tau: x_i -= tau grad_i / n_i with n_i the number of distance
  /// terms of E1(x_i) (the gradient is a length). Default: 0.5.
  double time_step = 0.5;
  /// lambda = `lambda` / h^4, so that E2 (a volume squared) weighs like E1 (a
  /// length squared) at every scale. Default: 0.5.
  double lambda = 0.5;
  /// A step of vertex i is halved (up to `halvings` times, then dropped) until
  /// no valid dependent corner becomes inverted and the smallest dependent
  /// scaled Jacobian stays >= min(floor, its value before the step).
  /// Default: 0.1.
  double floor = 0.1;
  /// Default: 4.
  int halvings = 4;
  /// Stop when an iteration lowers the energy by less than this fraction.
  /// Default: 1e-4.
  double relative_tolerance = 1e-4;
  /// -1 (default): every interior vertex moves. k >= 0: only the interior
  /// vertices of the hexes within k vertex rings of a hex with a corner
  /// whose scaled Jacobian is below `active_below` (ring 0: those hexes'
  /// own vertices); the flow's stopping rule then uses the energy of the
  /// moving vertices (the report's energy_before and energy_after stay that
  /// of every interior vertex). In [-1, 100].
  int active_rings = -1;
  /// See `active_rings`. Default: 0.2 (the pipeline's target). In [-1, 1].
  double active_below = 0.2;
};

/// The further improvement of Sec. 4.6.3: for thresholds tau_1 < ... <=
/// `target` (`levels` equal steps from `start`), every corner whose scaled
/// Jacobian is below tau is raised by moving each of its four vertices that
/// may move (the corner's vertex and its three edge neighbours; boundary
/// vertices only tangentially when sliding) along the gradient of the
/// corner's scaled Jacobian. A move is kept when it lowers the deficit
/// sum_k max(0, tau - SJ_k) over the vertex's dependent corners and does not
/// lower their minimum. The corners still below min(tau, `lp_threshold`)
/// after `gradient_sweeps` are then treated by max-min LP moves (Eq. 19 with
/// that threshold), which also raise corners at fixed vertices through their
/// neighbours. The LP maximises the worst corner of a star and may lower the
/// others down to it, so it is kept to the worst corners: run against every
/// corner below tau, it raised the count below the target of the demo's
/// optimised mesh from 9,743 to 11,581.
struct Threshold_parameters {
  /// The scaled Jacobian to reach at every corner. Default: 0.2 (the paper
  /// uses 0.1).
  double target = 0.2;
  /// First threshold. Default: 0.05.
  double start = 0.05;
  /// Number of thresholds from `start` to `target`. Default: 4.
  int levels = 4;
  /// Gradient sweeps over the corners below tau, per threshold. Default: 10.
  int gradient_sweeps = 10;
  /// Length of the first gradient trial step, as a fraction of l_v (halved up
  /// to `halvings` times). Default: 0.2.
  double step = 0.2;
  /// Default: 5.
  int halvings = 5;
  /// LP sweeps per threshold after the gradient sweeps (0: none). Default: 30.
  int lp_sweeps = 30;
  /// The LP sweeps of a threshold tau address the corners below
  /// min(tau, lp_threshold) only; 1 gives every corner below tau. Default:
  /// 0.05.
  double lp_threshold = 0.05;
  /// Trust region of those LP moves (fraction of l_v). Default: 0.3.
  double trust_region = 0.3;
  /// Before the thresholds: every boundary-quad corner below this is raised
  /// by moves of the sliding vertices of its quad along its gradient (no hex
  /// corner of the moved vertex's star falls below min(the star's minimum,
  /// `target`), no quad corner at it below min(where they were,
  /// Motion_parameters::min_quad_scaled_jacobian)). Default: 0.2.
  double quad_threshold = 0.2;
  /// Sweeps of those quad moves (0: none). Default: 10.
  int quad_sweeps = 10;
  /// After the thresholds, the hexes whose worst corner is still below the
  /// target but positive (worst first) get block moves: the interior vertices
  /// of the hexes within `cluster_rings` vertex rings of the hex move
  /// together, by a max-min LP over every corner that depends on them (Eq. 19
  /// for several vertices: the corners below the target are raised, the
  /// others kept at it or above), where one vertex at a time is stuck. At
  /// most this many of those LPs per call (0: no block moves). Default: 400.
  int cluster_lps = 400;
  /// 0 (default): the hex's own interior vertices; 1: also those of the
  /// hexes sharing a vertex with it, and so on. In [0, 3].
  int cluster_rings = 0;
  /// LPs per cluster at most (each from where the last one left it). Default: 20.
  int cluster_iterations = 20;
  /// A hex still below the target after the block moves of its interior
  /// vertices (or without any) gets block moves of its interior and sliding
  /// boundary vertices together: each boundary vertex in its own basis (the
  /// tangent plane of its patch, the tangent of its curve, the free axes of
  /// a junction, kink or released vertex; each sign of an axis as it acts
  /// once projected back onto the interface), projected back, the quad rule
  /// and the volume guard of its single moves checked for the whole block;
  /// a move that fails at every halving is solved again in a box 4 and 16
  /// times smaller. false: interior vertices
  /// only (as before 2026-12-24 evening). Default: true (tutorial 5, "Block
  /// slides").
  bool cluster_sliding = true;
  /// Last, every corner whose condition number (|A|_F |A^-1|_F / 3, the
  /// paper's) is above this is lowered by moves of its four vertices along
  /// the gradient of that number (sliding vertices in their tangent plane or
  /// along their curve, projected back). A move is kept when the summed
  /// excess over this of the moved vertex's star falls, no corner of the
  /// star rises above max(its largest, this), no hex corner of it falls
  /// below min(where it was, `target`), and the rules of every move hold. The
  /// scaled Jacobian does not see a corner with a nearly collapsed edge (a
  /// pillow copy next to its original, 1-2 % of an edge): its condition
  /// number does. 0: none; else at least 1. Default: 100 (the issue's
  /// target; `improve_segmented_hex_mesh()` sets it to its
  /// `target_condition_number`).
  double condition_target = 100;
  /// Sweeps of those moves (0: none). Default: 10.
  int condition_sweeps = 10;
  /// Smallest gain (of the deficit for gradient moves, of the star minimum
  /// for LP moves) for a move to be kept. Default: 1e-4.
  double min_improvement = 1e-4;
  Motion_parameters motion;
};

/// `optimize_hex_mesh()`: untangle, global optimisation, untangle again when
/// inverted corners are left, threshold pass.
struct Hex_optimization_parameters {
  bool untangle = true;          ///< run `untangle()`. Default: true.
  bool optimize = true;          ///< run `optimize_interior()`. Default: true.
  bool threshold = true;         ///< run `improve_jacobians()`. Default: true.
  /// Scaled Jacobian every corner should reach (status target_not_reached
  /// otherwise); also `threshold_pass.target`. Default: 0.2.
  double target = 0.2;
  /// Compute `Mesh_statistics` before and after (about 1 s per 1M hexes).
  /// Default: true.
  bool statistics = true;
  /// Shared by the three stages (`reference_points` nullptr: the positions
  /// at the start of `optimize_hex_mesh()`).
  Motion_parameters motion;
  Untangle_parameters local;                 ///< `motion` and nothing else overridden
  Global_optimization_parameters global;
  Threshold_parameters threshold_pass;       ///< `target` and `motion` overridden
};

} // namespace hexflow

#endif
