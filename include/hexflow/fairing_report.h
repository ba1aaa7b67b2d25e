#ifndef HEXFLOW_FAIRING_REPORT_H
#define HEXFLOW_FAIRING_REPORT_H

/// \file fairing_report.h
/// The report every fairing operation returns (`fair_curves()`,
/// `regularize_boundary()`, `smooth_surface_patches()`, `improve_surface()`).

#include <hexflow/Status.h>
#include <hexflow/surface_statistics.h>

#include <string>
#include <vector>

namespace hexflow {

struct Fairing_report {
  /// success; invalid_input (the surface or the attached hex mesh was
  /// refused, nothing moved: `message` says why); solver_failed (a step
  /// diverged: more than `Move_parameters::max_outlier_fraction` of its
  /// moves, or of the largest step's moves over the whole run, were
  /// non-finite or longer than 10 local edge lengths; every point
  /// was restored to where the operation started). Fewer such outlier moves
  /// are refused one by one and counted in `outlier_moves`.
  Status status = Status::success;
  std::string message;
  std::string operation;           ///< "fair_curves", "regularize_boundary", ...

  int flow_steps = 0;              ///< surface flow steps done
  int curve_steps = 0;             ///< curve diffusion steps done
  int regularization_iterations = 0;  ///< tangential iterations done (all passes)
  int regularization_passes = 0;

  double seconds = 0;              ///< whole operation
  double seconds_regularization = 0, seconds_curves = 0, seconds_flow = 0, seconds_statistics = 0;

  Surface_statistics before;       ///< the input
  Surface_statistics regularized;  ///< improve_surface(): after the first regularization
  Surface_statistics after;        ///< the result

  double max_displacement = 0;     ///< largest distance of a surface vertex (not interior) from its start
  std::size_t moves = 0;           ///< vertex moves applied (whole or shortened)
  std::size_t shortened_moves = 0; ///< halved to keep the attached hexes positive
  std::size_t refused_moves = 0;   ///< dropped: every halving still inverted a hex corner
  std::size_t clamped_moves = 0;   ///< longer than `max_move_fraction` l_i, shortened
  std::size_t outlier_moves = 0;   ///< non-finite or longer than 10 l_i: refused for that vertex
  std::size_t willmore_limited_moves = 0;  ///< WF moves whose cubic term was clipped (`Surface_smoothing_parameters::willmore_curvature_limit`)
  std::size_t quad_shortened_moves = 0;  ///< regularization moves halved to keep the quad corners positive
  std::size_t quad_refused_moves = 0;    ///< regularization moves refused: every halving still folded a quad corner
  std::size_t flow_quad_shortened_moves = 0;  ///< flow moves (curves, surfaces) halved to keep the quad corners positive
  std::size_t flow_quad_refused_moves = 0;    ///< flow moves refused: every halving still folded a quad corner
  std::size_t doublet_shortened_moves = 0;  ///< halved to keep a doublet corner within `Move_parameters::max_doublet_angle`
  std::size_t doublet_refused_moves = 0;    ///< refused: every halving still opened a doublet corner beyond it
  std::size_t quad_certified_moves = 0;  ///< guarded moves (flows and regularization) whose quad check a per-step bound made unnecessary
  std::size_t hex_certified_moves = 0;   ///< moves whose attached-hex check a per-step bound made unnecessary
  std::size_t interior_moves = 0;          ///< hex-interior vertex moves of `Improve_surface_parameters::interior_follow_every`
  std::size_t interior_refused_moves = 0;  ///< of those: refused (every halving still turned a hex corner non-positive)
  std::size_t wider_ring_fits = 0; ///< quadric fits redone over the 2-ring (rank deficient 1-ring)
  std::size_t planar_fits = 0;     ///< fits left with the basis {1, u, v}

  /// Area (and total enclosed volume) before the first step and after every
  /// step of the surface flow (`flow_steps + 1` entries when recorded).
  std::vector<double> area_history, volume_history;
  /// Alongside them: the largest relative change of one material's enclosed
  /// volume from the first entry, max_m |V_m - V_m(first)| / |V_m(first)|
  /// (0 at the first entry). On a box with fixed sides the total volume stays
  /// flat while the grains exchange volume: this curve shows the exchange.
  std::vector<double> material_volume_change_history;

  bool ok() const { return status == Status::success; }
};

/// JSON object with every field above (statistics as `to_json(Surface_statistics)`).
std::string to_json(const Fairing_report& r, int indent = 2);

} // namespace hexflow

#endif
