#ifndef HEXFLOW_FAIRING_PARAMETERS_H
#define HEXFLOW_FAIRING_PARAMETERS_H

/// \file fairing_parameters.h
/// Every parameter of the boundary fairing operations (paper Sec. 4.2-4.5,
/// 5.1) with its default, in one place. `fair_curves()`,
/// `regularize_boundary()`, `smooth_surface_patches()` and
/// `improve_surface()` take these structs; doc/tutorials/03_boundary_fairing.md
/// lists the same defaults (a test compares them).
///
/// Scale invariance: every length-dependent quantity is relative to the
/// local edge length l_i (the mean length of the edges at vertex i in its
/// patch, or on its curve), so a surface scaled by s evolves to the same
/// result scaled by s: time steps are factors of l_i^2 (second-order flows)
/// or l_i^4 (fourth-order flows), the E3 weight is divided by h^2.

#include <string>

namespace hexflow {

/// The four surface flows of the paper's Sec. 4.4.
enum class Surface_flow {
  mcf,   ///< mean curvature flow, Eq. (10): dx/dt = 2 H (the mean curvature vector); shrinks
  amcf,  ///< averaged mean curvature flow, Eq. (11): dx/dt = (H - h) n, h the patch's area-weighted mean H
  sdf,   ///< surface diffusion flow, Eq. (12): dx/dt = -2 (Laplace-Beltrami of H) n; keeps volume and features
  wf     ///< Willmore flow, Eq. (13): dx/dt = -(Laplace-Beltrami of H + 2H(H^2 - K)) n; keeps spheres
};

inline const char* to_string(Surface_flow f) {
  switch (f) {
    case Surface_flow::mcf: return "mcf";
    case Surface_flow::amcf: return "amcf";
    case Surface_flow::sdf: return "sdf";
    case Surface_flow::wf: return "wf";
  }
  return "unknown";
}

/// "mcf", "amcf", "sdf" or "wf" (lower case); false for anything else.
inline bool parse_surface_flow(const std::string& s, Surface_flow& f) {
  if (s == "mcf") f = Surface_flow::mcf;
  else if (s == "amcf") f = Surface_flow::amcf;
  else if (s == "sdf") f = Surface_flow::sdf;
  else if (s == "wf") f = Surface_flow::wf;
  else return false;
  return true;
}

/// 2 for MCF and AMCF, 4 for SDF and WF: the power of the local edge length
/// in the time step.
inline int flow_order(Surface_flow f) { return f == Surface_flow::sdf || f == Surface_flow::wf ? 4 : 2; }

/// How the local quadric (Sec. 4.4) is fitted.
enum class Quadric_fit_method {
  qr,               ///< Eigen's ColPivHouseholderQR on the (2n+1) x 6 system, with a rank check
  normal_equations  ///< LDLT of the 6 x 6 normal equations (faster, squares the condition number)
};

/// The discrete geometry of Sec. 4.4 (`discrete_geometry.h`).
struct Geometry_parameters {
  /// Least-squares method of the quadric fit. Default: qr.
  Quadric_fit_method fit_method = Quadric_fit_method::qr;
  /// true: the fitted quadric passes through x_i (the constant term is x_i,
  /// the other five are fitted to the 2 n_i ring vertices); false: the
  /// paper's plain least squares over all 2 n_i + 1 points. The plain fit
  /// gives the checkerboard mode of a regular grid a positive Laplacian
  /// (+8/3 per l^2: MCF and AMCF amplify it and break down on a staircase
  /// within about 2 l^2 of time), the interpolating one a negative one
  /// (-1.6 per l^2, damped); both are second-order accurate. Default: true.
  bool interpolate_vertex = true;
  /// A fit is rank deficient when a pivot of its (scaled) system is below
  /// this fraction of the largest one; it is then redone over the 2-ring, and
  /// if still deficient with the basis {1, u, v} (normal only, zero
  /// curvature). A border vertex of a plane grid, whose six points lie on two
  /// lines, must fail this test even when the grid is slightly curved.
  /// Default: 1e-3.
  double rank_tolerance = 1e-3;
};

/// Guards on every vertex move of the fairing operations.
struct Move_parameters {
  /// With a hex mesh attached: a move that would turn a positive corner
  /// Jacobian of an adjacent hex non-positive (exact sign, quality.h) is
  /// halved up to this many times, then refused. Default: 3.
  int halvings = 3;
  /// A single step moves a vertex by at most this fraction of its local edge
  /// length l_i (longer moves are shortened and counted as clamped; a stable
  /// time step never needs it). Default: 0.25.
  double max_move_fraction = 0.25;
  /// A move that is non-finite or longer than 10 l_i (before the clamp
  /// above) is refused for that vertex alone and counted as an outlier (one
  /// degenerate vertex, e.g. a fold-like corner of a thin pillow quad whose
  /// fit has a huge curvature, must not end the run). The run has diverged
  /// (solver_failed, every point restored) when one step refuses more than
  /// this fraction of its moves so, or the whole run more than this fraction
  /// of the moves of its largest step. Default: 0.01.
  double max_outlier_fraction = 0.01;
  /// Guard every move on the boundary quads: a move that would turn a
  /// positive quad corner Jacobian (with the patch vertex normal, as
  /// `quad_corner_metrics()`) at the vertex or in its rings non-positive is
  /// halved up to `halvings` times, then refused. The flows (curve diffusion
  /// and the surface flows) count these in the report's
  /// flow_quad_shortened_moves / flow_quad_refused_moves; the regularization
  /// is guarded when this and `Regularization_parameters::keep_quad_corners_positive`
  /// are both true (counted in quad_shortened_moves / quad_refused_moves).
  /// Default: true.
  bool keep_quad_corners_positive = true;
  /// A boundary quad whose two edges at a vertex both lie on curves (a
  /// doublet the curve pillowing did not remove) goes flat there when the
  /// curve straightens: a move that would open such a corner's angle beyond
  /// this many degrees, and wider than it was, is halved up to `halvings`
  /// times, then refused. 180: no such guard. Default: 180.
  double max_doublet_angle = 180;
};

/// Curve diffusion flow, Eq. (2)-(5) (`fair_curves.h`).
struct Curve_fairing_parameters {
  /// Explicit Euler steps. Default: 1.
  int steps = 1;
  /// Time step factor c: tau_i = c s_i^4, s_i the mean of the two edges at
  /// curve vertex i (Eq. 4). Default: 0.02.
  double time_step = 0.02;
  Move_parameters moves;
};

/// Tangential regularization: curves by Eq. (6)-(8), patches by Eq. (16)-(18)
/// (`regularize.h`).
struct Regularization_parameters {
  /// Explicit Euler iterations of the L2 gradient flows. Default: 20.
  int iterations = 20;
  /// Time step of the patch flow (18), dimensionless (the gradient of (16) is
  /// a length). Default: 0.1.
  double time_step = 0.1;
  /// Time step of the curve flow (8), dimensionless. Default: 0.25.
  double curve_time_step = 0.25;
  /// Weight lambda1 of E2 (diagonals of length sqrt(2) h) in Eq. (16). Default: 0.5.
  double lambda1 = 0.5;
  /// Weight of E3 (equal corner Jacobians) in Eq. (16): lambda2 = this / h^2,
  /// so that the energy stays scale invariant. Default: 0.5.
  double lambda2 = 0.5;
  /// Remark 1: false uses one h per patch (sqrt of its mean quad area), true
  /// the local h_i (sqrt of the mean area of the quads at vertex i); either is
  /// recomputed at every iteration. Default: false.
  bool local_h = false;
  /// Regularize the curves (Eq. 8). Default: true.
  bool curves = true;
  /// Regularize the patches (Eq. 18). Default: true.
  bool patches = true;
  /// Guard the tangential moves (curves and patches) on the quads: a move
  /// that would turn a positive quad corner Jacobian (with the patch normal,
  /// as `quad_corner_metrics()`) at the vertex or in its rings non-positive
  /// is halved up to `moves.halvings` times, then refused; counted in the
  /// report's quad_shortened_moves / quad_refused_moves (off when
  /// `moves.keep_quad_corners_positive` is false, too). Default: true.
  bool keep_quad_corners_positive = true;
  Move_parameters moves;
};

/// One of the four surface flows, explicit Euler (`smooth_surface_patches.h`).
struct Surface_smoothing_parameters {
  /// The flow (SDF is the paper's choice, Sec. 5.1). Default: sdf.
  Surface_flow flow = Surface_flow::sdf;
  /// Explicit Euler steps. Default: 1.
  int steps = 1;
  /// Time step factor c: tau_i = c l_i^2 (MCF, AMCF) or c l_i^4 (SDF, WF); 0
  /// takes the flow's default `default_time_step(flow)`. Default: 0.
  double time_step = 0;
  /// Willmore flow only: the cubic term 2H(H^2 - K) of Eq. (13) is applied
  /// where its magnitude is at most 2 m^3 / l_i^3 (its value at |H| l_i = m,
  /// K = 0; m this limit) and dropped beyond (the vertex then moves by
  /// Laplace-Beltrami of H alone, half the SDF speed), counted in the report's
  /// willmore_limited_moves. Reason: a one-ring quadric fit does not resolve
  /// curvatures near 1/l_i, and for |H| l_i above about 1.6 with K ~ 0 (a
  /// one-voxel staircase fin) the cubic term grows faster than the damping,
  /// whatever the time step: the fin runs away along its normal (measured:
  /// clipping the term to the bound instead still let fins grow, one grain
  /// of the 16^3/30-grain polycrystal by 18 %). The term vanishes on a
  /// sphere (H^2 = K), and on a resolved surface it is far below the bound.
  /// 0 or less: no limit (the paper's flow). Default: 0.5.
  double willmore_curvature_limit = 0.5;
  Geometry_parameters geometry;
  Move_parameters moves;
};

/// The default time step factor of each flow (stable on the staircase ball
/// and the cube sphere with margin; see the tutorial's stability table).
/// MCF 0.05, AMCF 0.1 (times l^2), SDF 0.01, WF 0.01 (times l^4).
inline double default_time_step(Surface_flow f) {
  switch (f) {
    case Surface_flow::mcf: return 0.05;
    case Surface_flow::amcf: return 0.1;
    case Surface_flow::sdf: return 0.01;
    case Surface_flow::wf: return 0.01;
  }
  return 0;
}

/// The whole boundary improvement of `improve_surface()` (Sec. 5.1-5.2):
/// regularize, then `steps` times: one curve diffusion step and one surface
/// flow step, regularizing again every `regularize_every` steps.
struct Improve_surface_parameters {
  /// Surface flow steps (Sec. 5.1: 400). Default: 400.
  int steps = 400;
  /// Regularize again after every this many steps (Sec. 5.1: 100; 0: never).
  /// Default: 100.
  int regularize_every = 100;
  /// Iterations of the first regularization, before any flow step. Default: 50.
  int initial_regularization_iterations = 50;
  /// Fair the curves (one curve diffusion step per surface step). Default: true.
  bool fair_curves = true;
  /// Run the surface flow (false: only the curve steps and the
  /// regularizations run, `steps` times). Default: true.
  bool fair_surfaces = true;
  /// With a hex mesh attached (`improve_surface(surface, hex_mesh, ...)`):
  /// after the first regularization and after every this many steps, the
  /// interior vertices of the hex mesh follow the boundary. Each moves
  /// toward its start plus the boundary's displacement so far, extended
  /// inward: a vertex next to the boundary (a pillow copy) takes the mean
  /// displacement of its boundary neighbours whole, the deeper ones
  /// `interior_follow_passes` Jacobi sweeps of it. The moves are guarded as
  /// the boundary's are (halved, then refused, when a positive hex corner
  /// would turn non-positive); the vertices of the hexes at a fixed vertex
  /// stay. Without it the thin pillow layer behind the boundary does not
  /// move and the guard stops the boundary where it would cross it: on
  /// perturbed and voxel polycrystals most of the staircase stayed (tutorial
  /// 4). `improve_segmented_hex_mesh()` uses it only when its input has no
  /// inverted hex corner (on snapped, tangled inputs it left more inverted
  /// corners at the end). 0: never. Default: 10.
  int interior_follow_every = 10;
  /// Jacobi sweeps of that extension; at least 1. Default: 10.
  int interior_follow_passes = 10;
  /// Record the area and the volume after every step. Default: true.
  bool record_history = true;
  /// The surface flow and its time step (`smoothing.steps` is ignored: the
  /// number of steps is `steps`; use `fair_surfaces` to switch the flow off).
  Surface_smoothing_parameters smoothing;
  /// The regularization after every `regularize_every` steps
  /// (`regularization.iterations` each time).
  Regularization_parameters regularization;
  /// The curve diffusion (`curves.steps` is ignored).
  Curve_fairing_parameters curves;
};

} // namespace hexflow

#endif
