#ifndef HEXFLOW_OPTIMIZATION_REPORT_H
#define HEXFLOW_OPTIMIZATION_REPORT_H

/// \file optimization_report.h
/// The reports of the interior optimisation: one `Optimization_report` per
/// stage (`untangle()`, `optimize_interior()`, `improve_jacobians()`), and
/// `Hex_optimization_report` for `optimize_hex_mesh()` (the stages in a row,
/// with the Mesh_statistics before and after: Mesquite's assess, improve,
/// assess).

#include <hexflow/Status.h>
#include <hexflow/statistics.h>

#include <cstddef>
#include <string>
#include <vector>

namespace hexflow {

/// The corners of a mesh in brief (computed by every stage, cheap).
struct Corner_summary {
  std::size_t corners = 0;
  std::size_t negative = 0;        ///< Jacobian < 0 (exact sign, as `Mesh_statistics::hex.negative`)
  std::size_t non_positive = 0;    ///< Jacobian <= 0 or a zero-length edge
  double min_scaled_jacobian = 0;  ///< over all corners (-1 for a zero-length edge)
  double mean_scaled_jacobian = 0;
  std::size_t below_target = 0;    ///< corners with scaled Jacobian < the stage's target (0 if none)
};

/// Volume of one material before and after a stage, and against its
/// reference volume (`Motion_parameters::reference_points`).
struct Material_volume_change {
  int material = 0;
  double reference = 0;  ///< at the reference positions
  double before = 0;     ///< at the start of the stage
  double after = 0;      ///< at its end
  double relative_change() const { return reference != 0 ? (after - reference) / reference : 0; }
};

/// What one stage did.
struct Optimization_report {
  /// success: the stage's goal was met (untangle: no inverted corner left;
  /// optimize_interior: always, when it ran; improve_jacobians: every corner
  /// >= target). target_not_reached: it ran, kept every improvement, and the
  /// goal was missed. solver_failed: every LP failed, or a step gave a
  /// non-finite position; the positions were restored to where the stage
  /// started. invalid_input: refused before anything moved (`message` says why).
  Status status = Status::success;
  std::string message;
  std::string stage;          ///< "untangle", "optimize_interior", "improve_jacobians"
  double seconds = 0;

  Corner_summary before, after;
  std::vector<Material_volume_change> volumes;  ///< sorted by material
  double max_relative_volume_change = 0;        ///< max over materials of |after - reference| / reference

  std::size_t sweeps = 0;           ///< sweeps (untangle, LP part of the threshold pass), iterations (global)
  std::size_t vertices_visited = 0; ///< vertex relocations attempted
  std::size_t lps_solved = 0;       ///< GLPK optima found
  std::size_t lp_failures = 0;      ///< GLPK returned no optimum (the vertex is left where it is)
  /// LPs not solved because a bound showed that no move could gain
  /// `min_improvement` (their answer would have been refused)
  std::size_t lps_skipped = 0;
  std::size_t moves_accepted = 0;
  std::size_t moves_refused = 0;        ///< the exact check refused every halving
  std::size_t moves_refused_volume = 0; ///< a boundary move would exceed the volume tolerance
  std::size_t moves_shortened = 0;      ///< accepted after at least one halving
  std::size_t boundary_moves = 0;       ///< accepted moves of boundary vertices (surface, curve, junction)
  std::size_t junction_moves = 0;       ///< of those, moves of fixed vertices (Motion_parameters::junction_radius)
  std::size_t kink_moves = 0;           ///< of those, moves of curve vertices off their curve (Motion_parameters::doublet_kink_radius)
  std::size_t release_moves = 0;        ///< of those, moves of surface vertices off their patch (Motion_parameters::surface_release_radius)
  double max_displacement = 0;          ///< largest distance of a vertex from where the stage started

  // optimize_interior()
  double energy_before = 0, energy_after = 0;  ///< E of Eq. (20) (0 for the other stages)
  // improve_jacobians()
  std::vector<double> thresholds;   ///< the thresholds used, in order
  std::size_t gradient_moves = 0;   ///< accepted gradient moves of hex corners
  /// accepted moves raising a boundary-quad corner (`Threshold_parameters::
  /// quad_threshold`); the rest of `moves_accepted` are LP moves
  std::size_t quad_moves = 0;
  /// block moves after the thresholds (`Threshold_parameters::cluster_lps`):
  /// clusters visited, their LPs solved (also in `lps_solved`) and the
  /// accepted ones (also in `moves_accepted`)
  std::size_t clusters = 0, cluster_lps = 0, cluster_moves = 0;
  /// Sliding boundary vertices moved by those block moves
  /// (`Threshold_parameters::cluster_sliding`; also in `boundary_moves`).
  std::size_t cluster_slides = 0;
  /// accepted moves lowering a corner's condition number
  /// (`Threshold_parameters::condition_target`; also in `moves_accepted`)
  std::size_t condition_moves = 0;

  bool ok() const { return status == Status::success; }
};

/// The report of `optimize_hex_mesh()`.
struct Hex_optimization_report {
  /// success: no inverted corner and every corner >= target;
  /// target_not_reached: the best mesh found is kept (never more inverted
  /// corners than the input); solver_failed / invalid_input as the stages.
  Status status = Status::success;
  std::string message;
  double target = 0.2;
  double seconds = 0;
  double seconds_statistics = 0;
  Mesh_statistics before, after;   ///< when `statistics` was asked
  Corner_summary corners_before, corners_after;
  std::vector<Optimization_report> stages;  ///< in the order run
  std::vector<Material_volume_change> volumes;  ///< reference = input
  double max_relative_volume_change = 0;
  bool restored_best = false;  ///< a later stage ranked lower (optimize_hex_mesh.h) and the best earlier mesh was restored

  bool ok() const { return status == Status::success; }
};

/// JSON object with every field above.
std::string to_json(const Optimization_report& r, int indent = 2);
std::string to_json(const Hex_optimization_report& r, int indent = 2);

} // namespace hexflow

#endif
