#ifndef HEXFLOW_INTERNAL_SURFACE_FAIRER_H
#define HEXFLOW_INTERNAL_SURFACE_FAIRER_H

/// \file internal/Surface_fairer.h
/// The stateful machinery behind `fair_curves()`, `regularize_boundary()`,
/// `smooth_surface_patches()` and `improve_surface()`: the surface's
/// topology as compressed arrays (vertex-quad incidences, one "slot" per
/// (patch, vertex) pair with its ring within the patch, the ordered rings of
/// the surface vertices, vertex-hex incidences of an attached hex mesh), the
/// guarded vertex move, and one step of each flow. No Eigen in this header.

#include <hexflow/Quad_surface.h>
#include <hexflow/fairing_parameters.h>
#include <hexflow/fairing_report.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hexflow {
namespace internal {

class Quadric_fitter;

/// The sign of the hex corner Jacobian det(xa - xi, xb - xi, xc - xi) > 0,
/// exactly as `hex_corner_metric(xi, xa, xb, xc).jacobian > 0` but without
/// the metric: the determinant with a static filter, the exact predicate
/// only when the filter cannot decide.
bool hex_corner_positive(const Point_3d& xi, const Point_3d& xa, const Point_3d& xb, const Point_3d& xc);

class Surface_fairer {
public:
  /// `hex` may be null. Nothing is checked or built here: call `prepare()`.
  Surface_fairer(Quad_surface& surface, Hex_mesh_data* hex, Fairing_report& report);
  ~Surface_fairer();

  /// Checks the surface (and that the hex mesh's points agree with it on the
  /// surface's vertices) and builds the topology. Sets report.status to
  /// invalid_input and returns false when refused.
  bool prepare();

  /// One regularization iteration (curves, then patches).
  void regularize_iteration(const Regularization_parameters& p);
  /// One curve diffusion step.
  void curve_diffusion_step(const Curve_fairing_parameters& p);
  /// One step of the surface flow.
  void flow_step(const Surface_smoothing_parameters& p);

  /// With a hex mesh attached: every interior vertex of it (not on the
  /// surface) moves toward its start plus the harmonic extension of the
  /// surface's displacement since `prepare()` (`passes` Jacobi sweeps from
  /// zero), guarded as a surface move is (halved up to `halvings` times,
  /// refused when a positive hex corner would turn non-positive). Gives
  /// the pillow layers room to follow the faired boundary. A vertex next to
  /// the surface takes the mean displacement of its surface neighbours
  /// whole (the thin layer keeps its thickness); the vertices of the hexes
  /// at fixed vertices stay. Counted in the report's interior_moves /
  /// interior_refused_moves.
  void follow_interior(int passes, int halvings);

  /// Appends the current area and volume to the report's histories.
  void record_history();
  /// True when a step produced a non-finite position (then `restore()`).
  bool failed() const { return failed_; }
  /// The first vertex whose move diverged (-1 if none).
  Index failed_vertex() const { return failed_vertex_; }
  /// Puts every point (and the hex mesh's) back where `prepare()` found them.
  void restore();
  /// Sets max_displacement in the report.
  void finish();

private:
  struct Slot_geometry;
  struct Fit_context;
  struct Fit_contexts;

  void build_topology();
  void build_slot_ring(std::size_t slot);
  double local_length(Index v, int patch) const;
  /// Applies displacement `d` to vertex v with the guards (outlier refusal,
  /// clamp, attached hexes, and with `quad_guard` the quad corners); returns
  /// false if refused. `flow`: a curve or surface flow move (counted in the
  /// report's flow_quad_* counters), else a regularization move.
  bool move(Index v, Point_3d d, double ell, const Move_parameters& mp, bool quad_guard, bool flow);
  /// The Jacobians of every quad corner that depends on x_v (fixed order).
  void quad_corner_signs(Index v, std::vector<double>& out);
  /// No positive corner turns non-positive at `target`; quad_before_ (the
  /// corners at the current position) is filled only when some corner at
  /// `target` is not positive, once per move (`have_before`).
  bool quad_move_ok(Index v, const Point_3d& target, bool& have_before);
  /// Bracket the moves of one step: a step with more than
  /// max_outlier_fraction outlier moves has diverged.
  void begin_step();
  /// After begin_step(), for a step whose moves (vertex, longest distance
  /// it can move) are known in advance (the flows and the regularization):
  /// marks the vertices whose move cannot fold a positive quad corner
  /// (`quad`) or turn a positive corner of an attached hex non-positive,
  /// whatever the step's other moves do (bounds from the start positions);
  /// move() then skips those exact checks (counted in quad_certified_moves,
  /// hex_certified_moves). Results are the same as with every check done.
  void certify_moves(const std::vector<std::pair<Index, double>>& lengths, bool quad);
  void certify_quad_corners();
  /// A fresh cert_stamp_value_ (the stamps reset when it wraps).
  void next_cert_stamp();
  /// watch_first_ / watch_ from the slots' rings.
  void build_watch();
  /// The largest r of 8, 4, 2, 1 times dl such that every quad corner at w
  /// stays positive when each point of its rings moves by at most r; -1: none.
  double quad_corners_radius(std::size_t w, double dl) const;
  void certify_hex_corners();  // of certify_moves()' moving vertices
  /// masks[k], bit i set: corner i of hex h stays positive when each of its
  /// points moves by at most (8, 4, 2, 1)[k] times dl.
  void hex_safe_corners(std::size_t h, double dl, unsigned char* masks) const;
  unsigned char hex_mask_for(std::size_t h) const;
  void refresh_hex(std::size_t h);
  void end_step(const Move_parameters& mp);
  bool hex_move_ok(Index v, const Point_3d& target);
  /// No doublet corner involving v (Move_parameters::max_doublet_angle)
  /// opens beyond max_angle (radians) and wider than before at `target`.
  bool doublet_move_ok(Index v, const Point_3d& target, double max_angle) const;
  /// The fit at slot s (patch-local ring, 2-ring fallback, planar fallback).
  /// `gauss` = false: K is not computed (left 0), for MCF.
  void fit_slot(std::size_t s, const Geometry_parameters& gp, bool weights, Slot_geometry& out, Fit_context& ctx,
                bool gauss = true);
  Point_3d area_normal(Index v, int patch) const;
  void slot_frame(std::size_t slot, Point_3d& normal, double& ell) const;
  Point_3d volume_gradient(Index v, int patch) const;
  void patch_regularization(const Regularization_parameters& p);
  void curve_regularization(const Regularization_parameters& p);

  Quad_surface& s_;
  Hex_mesh_data* hex_;
  Fairing_report& report_;
  bool failed_ = false;
  Index failed_vertex_ = -1;
  std::vector<Point_3d> start_points_, start_hex_points_;
  std::map<int, double> history_volumes_;  ///< per-material volumes at the first record_history()

  // vertex -> quads (all patches)
  std::vector<std::size_t> vq_first_, vq_;
  // slots: one per (vertex, patch of one of its quads); slots of a vertex are consecutive
  std::vector<std::size_t> vs_first_;        // vertex -> first slot
  std::vector<Index> slot_vertex_;
  std::vector<int> slot_patch_;
  // ring of a slot: the other vertices of its quads in its patch, as slot ids;
  // for surface vertices ordered: n edge neighbours (counter-clockwise), then the n opposite vertices
  std::vector<std::size_t> ring_first_, ring_;
  std::vector<char> ordered_;                // slot ring is an ordered disk (surface vertices)
  std::vector<std::size_t> surface_slots_;   // slots of the surface vertices, in vertex order
  std::vector<char> patch_has_surface_;
  // vertex -> (hex << 3 | corner) of the attached mesh
  std::vector<std::size_t> vh_first_, vh_;
  // doublet corners: (a, v, b) of a quad whose edges v-a and v-b are both
  // curve edges; vertex -> the doublets it is a, v or b of
  std::vector<std::array<Index, 3>> doublets_;
  std::vector<std::size_t> vd_first_, vd_;

  std::unique_ptr<Fit_contexts> fit_contexts_;  // flow_step(): one fitter and scratch per thread
  // flow_step()'s per-slot arrays, kept between steps
  std::vector<double> step_H_, step_K_, step_L_, step_W_, step_ells_;
  std::vector<Point_3d> step_N_, step_Hv_, step_d_;
  std::vector<char> step_need_, step_bad_;
  std::vector<std::size_t> step_w_first_;
  std::vector<double> quad_before_, quad_after_;
  // The step's certificates, one entry per vertex. They are kept sized and
  // reset entry by entry (the entries the last step wrote), so a step costs
  // what its moving vertices and their rings cost, not the whole surface:
  // a curve step moves a few thousand of the demo's 110,000 vertices.
  bool cert_quad_on_ = false, cert_hex_on_ = false;  // the certificates below hold for this step
  std::vector<char> cert_;                   // certified for the quad corners (0 off the moving vertices)
  std::vector<double> cert_delta_;           // the step's move bound of each vertex (0 when it does not move)
  std::vector<char> cert_safe_;              // the corners at w safe (1 unless bounded this step)
  std::vector<char> cert_hex_;               // certified for the hex corners (0 off the moving vertices)
  std::vector<std::size_t> cert_moving_;     // this step: the vertices with cert_delta_ != 0, once each
  std::vector<std::size_t> cert_bounded_;    // this step: the vertices whose quad bound was looked at
  std::vector<unsigned> cert_stamp_;         // == cert_stamp_value_: in cert_moving_ / cert_bounded_
  unsigned cert_stamp_value_ = 0;
  // vertex u -> the vertices whose quad bound reads u's move bound: u and
  // every vertex with u in the ring of one of its slots (built once)
  std::vector<std::size_t> watch_first_, watch_;
  std::vector<std::pair<Index, double>> cert_lengths_;
  std::vector<unsigned> hex_stamp_;  // == stamp_: listed in cert_hexes_ this step (then: in cert_refresh_ this round)
  unsigned stamp_ = 0;
  std::vector<std::size_t> cert_hexes_, cert_vertices_;  // this step: the hexes at a moving vertex, the moving vertices
  // certify_hex_corners()' rounds: the vertices still pending, where each
  // stopped (index into vh_), the stale hex each asks for, the hexes to evaluate
  std::vector<std::size_t> cert_pending_, cert_cursor_, cert_request_, cert_refresh_;
  std::vector<unsigned char> hex_safe_;       // this step: the certified corners of each hex in cert_hexes_
  std::vector<double> hex_rho_, hex_dl_;      // kept hex certificate: base radius; this step's largest move at h
  std::vector<double> hex_ref_;               // 8 per hex: move_sum_ of its points when the masks were computed
  std::vector<double> hex_reach_;             // this step: how far a point of h can be from where the masks were computed
  std::vector<unsigned char> hex_masks_;      // 4 per hex: safe corners at 8, 4, 2, 1 times hex_rho_
  std::vector<char> hex_fresh_;               // the masks were computed at this step
  std::vector<double> move_sum_;              // vertex: sum of the lengths of its applied moves
  std::vector<unsigned char> box_axes_;       // vertex: bit k set when it is on a box side normal to axis k
  std::vector<double> quad_rho_;               // kept quad certificate of each vertex (radius < 0: none)
  std::vector<double> quad_ref_self_, quad_ref_;  // move_sum_ of the vertex / of each ring_ entry when it was computed
  std::vector<std::vector<Index>> interior_nb_;  // follow_interior(): hex-edge neighbours (empty: not interior)
  std::vector<char> interior_pinned_;            // follow_interior(): in a hex at a fixed vertex, stays
  std::vector<unsigned> hex_hint_;          // 1 + (incidence << 2 | corner) that last refused a move of v, 0: none
  std::size_t step_attempts_ = 0, step_outliers_ = 0, run_outliers_ = 0, max_attempts_ = 0;
  Index step_first_outlier_ = -1;
};

} // namespace internal
} // namespace hexflow

#endif
