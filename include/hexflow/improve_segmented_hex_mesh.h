#ifndef HEXFLOW_IMPROVE_SEGMENTED_HEX_MESH_H
#define HEXFLOW_IMPROVE_SEGMENTED_HEX_MESH_H

/// \file improve_segmented_hex_mesh.h
/// The whole method of the paper in one call: decompose, pillow, fair curves
/// and surfaces, untangle, optimise, lift bad corners, measure. Each stage can
/// be switched off; the report lists each stage's status, time and the
/// statistics before and after it.

#include <hexflow/boundary_decomposition.h>
#include <hexflow/fairing_parameters.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/pillow.h>
#include <hexflow/pillow_curves.h>
#include <hexflow/statistics.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace hexflow {

class Segmented_hex_mesh;

/// Parameters of `improve_segmented_hex_mesh()`; every default is written
/// here or in the stage's own parameter struct.
struct Improve_parameters {
  Decomposition_options decomposition;   ///< how the boundary is split (defaults)
  bool pillow = true;                    ///< stage 1: pillowing (Algorithm 1). Default: on
  Pillow_parameters pillowing;           ///< its parameters (components with doublets)
  bool fair_curves = true;               ///< stage 2: curve diffusion + regularization. Default: on
  bool fair_surfaces = true;             ///< stage 3: surface flow (SDF) + regularization. Default: on
  /// Their parameters (400 steps, regularize every 100). Its
  /// `interior_follow_every` is used only when the input has no inverted
  /// hex corner (voxel staircases, perturbed or smooth meshes): on snapped,
  /// tangled polycrystals the interior following left more inverted corners
  /// at the end (1M hexes: 479 / 593 negative hex / quad corners instead of
  /// 293 / 236; tutorial 4).
  Improve_surface_parameters fairing;
  /// true (default): the surface flows run with the hex mesh attached, and
  /// no move turns a valid hex corner invalid (improve_surface with a hex
  /// mesh). false: the boundary is faired alone, as in the paper, the
  /// interior vertices follow it (`interior_follow_passes` Jacobi sweeps of
  /// the boundary displacement) and the untangling repairs what inverted.
  bool fairing_hex_guard = true;
  /// Default: 10.
  int interior_follow_passes = 10;
  /// On an input without inverted hex corners, every fairing (the first and
  /// the rounds) keeps the boundary quads' doublet corners (two edges at a
  /// vertex on curves, quad doublets the curve pillowing did not remove)
  /// within this angle in degrees, or no wider than they were: the curve
  /// flow straightens a curve through such a corner and flattens its quad
  /// and hexes there (`Move_parameters::max_doublet_angle`; the fairing
  /// parameters' own value is used on tangled inputs). In [90, 180]; 180:
  /// no such guard. With it, the curve sheet's keep rule gives a rough mesh
  /// some leeway (`pillow_curves`). Default: 150, by measurement (tutorials
  /// 4 and 7): on the 36 generated valid inputs 15 instead of 6 reach every
  /// target (judged without the condition number; with it, 10 instead of
  /// 3), 285 instead of 1,192 hex corners below 0.2, the worst corner
  /// 0.148 instead of 0.077 on average, the interfaces 4.46 instead of 4.31
  /// times smoother; of ../shared/data, neper's n5-hex misses the target
  /// (0.157). On snapped, tangled polycrystals it left more corners below
  /// 0.2 (twelve 12^3 ones: 4,966 instead of 3,095) and on the demo a worse
  /// worst corner (-0.104 instead of -0.032), so it is not used there.
  double fairing_doublet_angle = 150;
  /// Stage 3b, after fairing: offset each patch along its normals by the
  /// least-norm distances that give every material its input volume back
  /// (curve, fixed and box-side vertices stay). Default: on.
  bool restore_volumes = true;
  /// Its goal: every material within this relative change of its input
  /// volume (at most 4 Newton steps). Default: 1e-4.
  double volume_tolerance = 1e-4;
  /// Stage 4b, after the optimiser: curve pillowing (`pillow_curves()`), a
  /// sheet along the curves of every patch with boundary quads that have two
  /// or more edges on curves (flat corners no vertex motion can open), then
  /// stages 4-6 once more on the result. The result is kept only if it has
  /// no more negative hex corners, nor hex and boundary-quad corners
  /// together, and no worse worst hex corner than before the stage
  /// (otherwise the stage's message says "not kept"); with the doublet
  /// guard on (`fairing_doublet_angle`), a sheet that removes doublets from a
  /// valid mesh less than three times smoother than the input may lower its
  /// worst corner to `fairing_round_smoothing_floor` times where it was (or
  /// the target, if lower). Runs only when
  /// `pillow` is on too (it needs the pillowed mesh). Default: on, by
  /// measurement on the demo input (31^3, 52 snapped grains): 253 instead
  /// of 277 negative hex corners, 172 instead of 231 negative boundary-quad
  /// corners, the same worst corner and volume change, at the price of 1.7x
  /// the hexes and 20-60 s more. Earlier in the pipeline it made the result
  /// worse (see `doc/tutorials/03_pillowing.md`).
  bool pillow_curves = true;
  /// When the curve sheet is not kept, try it again up to this many times,
  /// each time without the hexes round its bad corners: the hexes of the
  /// mesh before the stage that share a vertex with a hex next to the sheet
  /// (one with a new vertex) that has an inverted corner, or, on a mesh
  /// without inverted hex corners, a corner below the worst one before the
  /// stage (by more than 1e-6), or with a boundary quad with an inverted
  /// corner (`Pillow_curves_parameters::excluded_hexes`). Each try costs a
  /// curve pillowing and an optimisation. Before that (and whatever this
  /// number), a sheet left with more negative hex corners, or hex and
  /// boundary-quad corners together, than the mesh without it is optimised
  /// once more and kept if it then passes (doc/tutorials/07_pipeline.md,
  /// "A curve sheet tried again"). Default: 3 (0: keep or drop the whole
  /// sheet, as before 2026-12-23).
  int curve_retries = 3;
  /// Curve pillowing right after Algorithm 1 instead (stage 1b), as the
  /// paper pillows the quad doublets before any fairing (Sec. 4.1); no keep
  /// rule then, nor a second optimisation. Meant with `fairing_hex_guard` =
  /// false, the paper's order: with the guard on, the thin hexes of the new
  /// sheet block the guarded fairing (809 negative hex corners on the demo).
  /// Measured on the demo, unguarded: 319 negative hex corners (289 with the
  /// stage after the optimiser), 113 negative quad corners (172), interface
  /// dihedral angle 3.7 degrees (5.1), in about half the time; see
  /// doc/tutorials/07_pipeline.md. Default: false.
  bool pillow_curves_first = false;
  /// Its parameters (patches with quad doublets, offset 0.25). Its
  /// `off_diagonal_slides` is used only when the input is not a voxel
  /// staircase (some input boundary quad off the axes; tutorial 3).
  Pillow_curves_parameters curve_pillowing;
  bool untangle = true;                  ///< stage 4: local max-min LP. Default: on
  bool optimize = true;                  ///< stage 5: global energy (20). Default: on
  bool threshold = true;                 ///< stage 6: lift corners below the target. Default: on
  Hex_optimization_parameters optimization;  ///< parameters of stages 4-6
  /// Stages 4-6 (`optimize_hex_mesh()`) are run up to this many times in a
  /// row, while a round lowers the number of inverted or flat corners or
  /// raises the worst corner; every round slides on the interface the first
  /// started from. The same after curve pillowing and in the fairing rounds.
  /// Default: 2 (measured on 153 inputs, 2026-12-24: 85 met every target
  /// with 1, 102 with 2, in 5 % more time; tutorial 7).
  int optimization_rounds = 2;
  /// In rounds 2 and later the global flow (stage 5) moves only the interior
  /// vertices within this many vertex rings of a hex with a corner below the
  /// target (`Global_optimization_parameters::active_rings`, set for those
  /// rounds over `optimization.global`'s); -1: every interior vertex, as in
  /// the first round. In [-1, 100]. Default: 2
  /// (measured on the same 153 inputs: every interior vertex gave 99 in 13 %
  /// more time; the 1M-hex bench 496 s against 435 s; tutorial 7).
  int later_round_flow_rings = 2;
  /// The fairing (stages 2-3b) and the optimiser (stages 4-6) are run up to
  /// this many times: rounds 2 and later fair the boundary of the optimised
  /// mesh again (with its curve sheet), restore the volumes and optimise, as
  /// the optimiser made room that the hex guard refused the first time. A
  /// round is kept when
  /// - it leaves no more negative hex corners, nor hex and boundary-quad
  ///   corners together;
  /// - when there were none, its worst hex corner is no lower than before
  ///   (by more than 1e-6), or than the target; while the boundary's mean
  ///   dihedral angle is above a third of the input's (the issue's
  ///   threefold smoothing not reached), a round that lowers that angle may
  ///   take a worst corner below the target down to
  ///   `fairing_round_smoothing_floor` times where it was;
  /// - every boundary vertex stays within `fairing_round_max_distance` of
  ///   the input interface (or no farther than before the round), and every
  ///   material within `volume_tolerance_target` of its input volume (or no
  ///   farther than before the round);
  /// - and it lowers the negative corners or the mean dihedral angle of the
  ///   boundary.
  /// The rounds stop at the first one not kept. A round whose fairing or
  /// optimiser fails is not kept either (its stage says solver_failed; the
  /// run goes on with the mesh before it). Only with fairing on.
  /// Default: 4, by measurement on the demo input (31^3, 52 snapped grains;
  /// 1 round / 4 rounds): 247 / 188 negative hex corners, 177 / 124 negative
  /// boundary-quad corners, interface dihedral angle 17.3 -> 11.6 / 5.1
  /// degrees (the threefold), boundary distance max 0.31 / 0.45 h,
  /// at 2.2x the time (doc/tutorials/07_pipeline.md).
  int fairing_rounds = 4;
  /// Up to this many more rounds after `fairing_rounds`, each only while the
  /// mesh still has negative hex or boundary-quad corners and the round
  /// before lowered them (kept by the same rule). In [0, 100]. Default: 2, by
  /// measurement on the demo input (2026-12-23): 4 rounds left 2 / 1 negative
  /// hex / quad corners, 5 left 0 / 2, 6 left none (dihedral angle 5.6 -> 5.1
  /// degrees, about 10 s more); inputs that are valid after 4 rounds, or
  /// whose fourth round lowered nothing, pay nothing.
  int extra_fairing_rounds = 2;
  /// Flow steps of the fairing in rounds 2 and later (`fairing.steps` is the
  /// first round's). Default: 25.
  int fairing_round_steps = 25;
  /// In mean input edge lengths. Default: 1 (the limit).
  double fairing_round_max_distance = 1.0;
  /// See `fairing_rounds`: the fraction of a valid mesh's worst hex corner,
  /// when below the target, that a smoothing round may lower it to while the
  /// interfaces are less than three times smoother than the input's (a mesh
  /// that meets the target keeps meeting it). 1: never lower. In [0, 1].
  /// Default: 0.25, by measurement on
  /// 36 generated valid polycrystals (tutorial 7): without it, 3 of them
  /// ended less than three times smoother (a voxel one at 2.75), 1 with it.
  double fairing_round_smoothing_floor = 0.25;
  /// Those trades compound, round after round. After the rounds, when the
  /// last kept round left no inverted hex corner and a worst hex corner
  /// below the target and below this fraction of an earlier kept round's
  /// (round 1: the mesh before round 2), the mesh of the earlier round with
  /// the best worst corner is handed back instead
  /// (`Improve_report::fairing_round_reverted_to`; the last round's stage
  /// says so). Only a round without inverted hex corners, with no more
  /// negative hex and quad corners together than the last, no farther from
  /// the volume target, within the distance limit and, where the last round
  /// reached a third of the input's dihedral angle, reaching it too. 0:
  /// never. In [0, 1]. Default: 0.5, by measurement (tutorial 7): on the
  /// demo 0.091 instead of 0.031 (dihedral angle 9.6 instead of 7.1
  /// degrees).
  double fairing_round_revert_fraction = 0.5;
  /// Stage 7b, after the fairing rounds (and the handing back): when the mesh
  /// misses the corner targets (an inverted hex or boundary-quad corner, or a
  /// worst hex corner below the target), stages 4-6 once more
  /// (`optimization_rounds` rounds, every round's global flow within
  /// `later_round_flow_rings` rings of the corners below the target) on it,
  /// sliding on its own interface. The result is kept when it leaves no more negative hex corners, nor hex and
  /// quad corners together, has fewer of them or a higher worst hex corner
  /// (without a lower one, when there were no inverted hex corners), every
  /// material within `volume_tolerance_target` of its input volume (or no
  /// farther than before) and the boundary within
  /// `fairing_round_max_distance` of the input interface (or no farther than
  /// before); otherwise the stage's message says "not kept". Its stage is in
  /// every report (`ran` false when the targets were met). Default: on, by
  /// measurement on 153 inputs (2026-12-24, tutorial 7, "The polish"): 105
  /// instead of 102 meet every target; the demo's worst corner 0.091 ->
  /// 0.110 for 1 s more.
  bool polish = true;
  /// Passes of the polish, at most. The odd ones run untangling and the
  /// threshold pass alone (`optimize` off: without the global flow), the even
  /// ones stages 4-6 as above, with the flow round the low corners; each
  /// starts from the last kept pass's mesh and is kept by the rule above. The
  /// polish ends when the targets are met or two passes in a row are not
  /// kept (a third would start from the same mesh as the first of them). The
  /// global flow, even round the low corners, undoes part of what the
  /// threshold pass alone reaches (snapped 12^3 seed 9: 0.163 with it, 0.196
  /// without), and on other meshes it is what gains. 1: the threshold pass
  /// alone. At least 1. Default: 4, by measurement on 152 inputs (2026-12-24
  /// night, tutorial 7, "The polish"): 117 instead of 115 meet every target
  /// (none lost), 116 with 2 passes, the same 117 with 8.
  int polish_passes = 4;
  /// `Threshold_parameters::cluster_rings` of the polish's block moves: the
  /// interior (and sliding) vertices of the hexes within this many vertex
  /// rings of a hex below the target move together (the optimisations before
  /// keep `optimization.threshold_pass.cluster_rings`, default 0: the hex's
  /// own vertices). In [0, 3]. Default: 1, by measurement on 152 inputs
  /// (2026-12-24 night, tutorial 7, "Polish passes"): 125 instead of 117
  /// meet every target (none lost), 122 with 1 in the threshold passes alone,
  /// 122 with 2 there (the demo's worst corner 0.135 with 1 there, 0.107
  /// with the default, as with 0).
  int polish_cluster_rings = 1;
  /// The block moves of the threshold pass may move the hex's sliding
  /// boundary vertices too, where its interior ones stop
  /// (`Threshold_parameters::cluster_sliding`, on by default in
  /// `optimization.threshold_pass`; tutorial 5, "Block slides"). The polish
  /// uses that setting; the optimisations before it (stages 4-6, after curve
  /// pillowing, in each fairing round) use it while this is true, and move
  /// interior vertices alone in their blocks otherwise. Default: true, by
  /// measurement on 152 inputs (2026-12-24, tutorial 7, "Block slides"):
  /// 115 meet every target, 108 with the slides in the polish alone (none
  /// lost), 104 without slides (19 won and 8 lost against that; the demo's
  /// worst corner 0.102 instead of 0.110 without slides, its interfaces
  /// smoother: 7.3 instead of 9.7 degrees).
  bool block_slides_in_rounds = true;
  /// Quality target: every hex corner scaled Jacobian at least this. Default: 0.2.
  double target_scaled_jacobian = 0.2;
  /// Volume target: every material within this relative change of its input
  /// volume. Default: 0.005 (0.5 %).
  double volume_tolerance_target = 0.005;
  /// Quality target: every hex corner's condition number (|A|_F |A^-1|_F / 3)
  /// at most this. The scaled Jacobian does not see a corner with a
  /// collapsed edge (a pillow copy left next to its original): its
  /// condition number does. The optimiser's threshold pass lowers the
  /// corners above it (`Threshold_parameters::condition_target`, set to this
  /// value; `optimization.threshold_pass.condition_sweeps` = 0 turns those
  /// moves off). Default: 100 (the target).
  double target_condition_number = 100;
  /// Distance targets: every boundary vertex of the result within
  /// `target_boundary_distance`, and their mean within
  /// `target_mean_boundary_distance`, of the input interface
  /// (`Improve_report::max_boundary_distance`, in mean input edge lengths).
  /// Defaults: 1 and 0.3 (the issue's). Both > 0.
  double target_boundary_distance = 1.0;
  double target_mean_boundary_distance = 0.3;
  /// Smoothing target, on a voxel staircase input (every boundary quad flat
  /// across an axis; `Improve_report::staircase_input`) when the call fairs
  /// the boundary: the mean dihedral angle of the boundary off the box sides
  /// (`boundary_dihedral_after`) at most `1 / target_smoothing` of the
  /// input's. Checked against the parameters of the call, so a fallback
  /// without fairing misses it. Default: 3 (the threefold). At least
  /// 1 (1: any result meets it).
  double target_smoothing = 3;
  /// When the run faired the boundary and its result fails a guarantee (the
  /// input would be kept), changes a material's volume by more than
  /// `fallback_volume_change`, or misses the corner targets (worst hex
  /// corner, no negative hex or quad corner) that the input met, or meets
  /// them with a lower worst hex corner than the input's, or, for an input
  /// without inverted hex corners that misses the targets, lowers the worst
  /// hex corner below the input's and the target (by more than 1e-6) with
  /// no fewer negative hex and quad corners, in each case without
  /// making the boundary smoother (`Improve_report::
  /// boundary_dihedral_area_weighted_*` lowered by less than 10 %; a
  /// smoothed voxel staircase is smoother): run
  /// again, first (when the run as asked had the interior follow the
  /// guarded fairing: `fairing.interior_follow_every` > 0, no inverted hex
  /// corner in the input) without the interior following the fairing
  /// (`interior_follow_every` 0: the guard then keeps the boundary nearer
  /// the input), then without fairing (`fair_curves` and `fair_surfaces`
  /// off), then, if `pillow` is on, without fairing and pillowing;
  /// hand back the first result that keeps the guarantees and those limits
  /// (its report names the fallback and why the run as asked was not used;
  /// a run without fairing never counts as smoother: there a lower mean
  /// dihedral angle only means more flat quads in the mean). When
  /// none does, the first fallback that meets the targets with a lower worst
  /// corner, or, when the run as asked was refused, the first fallback that
  /// keeps the guarantees, but never one worse than an input without
  /// inverted hex corners in the sense above; otherwise the run as asked stands. Inverted or poor corners
  /// alone do not start a fallback. Default: on.
  bool fallback = true;
  /// The volume change that starts a fallback: above the volume target, as a
  /// fallback drops the smoothing of every interface for one material's
  /// loss (a voxel sphere of radius 6 loses 0.9 % and keeps its smoothing,
  /// status target_not_reached). Default: 0.01 (1 %).
  double fallback_volume_change = 0.01;
  /// Called at the start of each stage with its name (for progress display). Default: none.
  std::function<void(const std::string&)> on_stage;
};

/// One stage of the pipeline.
struct Stage_report {
  std::string name;
  Status status = Status::success;
  bool ran = false;
  std::string message;
  double seconds = 0;
  double min_scaled_jacobian_after = 0;  ///< hex corners
  std::size_t negative_corners_after = 0;
  std::size_t hexes_after = 0;
  /// Largest relative change of a material's volume after the stage, against the input.
  double max_volume_change_after = 0;
};

/// What `improve_segmented_hex_mesh()` did.
struct Improve_report {
  Status status = Status::success;  ///< success, target_not_reached, invalid_input, solver_failed
  std::string message;
  std::vector<Stage_report> stages;
  Mesh_statistics before, after;
  /// Guarantees checked before the mesh is handed back.
  bool same_materials = true, same_components = true, conforming = true;
  /// No more negative hex corners than the input, and no more negative hex
  /// and boundary-quad corners together.
  bool no_more_negative_corners = true;
  std::map<int, double> volume_change;     ///< relative, per material
  double max_volume_change = 0;
  double max_boundary_move = 0;            ///< displacement of the input's boundary vertices, in mean edge lengths of the input
  double mean_boundary_move = 0;
  /// Distance of every boundary vertex of the result to the input interface
  /// (the input's boundary quads of the same material pair,
  /// `interface_distance()`), in mean hex edge lengths of the input.
  double max_boundary_distance = 0;
  double mean_boundary_distance = 0;
  /// The input is a voxel staircase: every boundary quad flat across an axis
  /// (Improve_parameters::target_smoothing applies).
  bool staircase_input = false;
  /// Mean angle (degrees) between the normals of neighbouring boundary quads
  /// of one interface patch (skin patches left out: box sides are flat), before
  /// and after (`patch_dihedral_angles()`): how bumpy the interfaces are.
  double interface_dihedral_before = 0, interface_dihedral_after = 0;
  /// The same over every patch off the bounding box's sides: the interfaces
  /// and a curved outer skin (a single material's staircase).
  double boundary_dihedral_before = 0, boundary_dihedral_after = 0;
  /// The same with each pair of quads weighted by their area
  /// (`Dihedral_report::patch_area_weighted_mean`): the thin quads of a curve
  /// sheet dilute the plain mean without any smoothing (Mesquite's
  /// par_untangle_smoothed: 24.5 -> 18.7 degrees with the sheet, 23.5 -> 22.0
  /// weighted), so the fallback's "smoother" is judged on these.
  double boundary_dihedral_area_weighted_before = 0, boundary_dihedral_area_weighted_after = 0;
  /// Total area and enclosed volume of the boundary after every fairing step
  /// (`Fairing_report::area_history`, `volume_history`), and the largest
  /// relative volume change of one material (`material_volume_change_history`);
  /// empty when fairing was off.
  /// The first fairing's steps come first, then those of each kept fairing
  /// round (`fairing_rounds`), starting at the indices in
  /// `fairing_round_starts`. A round starts from the optimised mesh with its
  /// volumes restored, so the curves jump there, and the material volume
  /// change of a round is measured from its own start.
  std::vector<double> fairing_area_history, fairing_volume_history, fairing_material_volume_change_history;
  std::vector<std::size_t> fairing_round_starts;
  /// 0: the last kept fairing round's mesh is handed back (or there were no
  /// rounds); otherwise the round whose mesh is (1: the mesh before round
  /// 2; `Improve_parameters::fairing_round_revert_fraction`). The histories
  /// then end with that round.
  int fairing_round_reverted_to = 0;
  /// Empty when the run as asked is the result; otherwise the fallback that
  /// was used ("without the interior following the fairing", "without
  /// fairing", "without fairing and pillowing") and why
  /// the run as asked was not (`Improve_parameters::fallback`). `stages`
  /// then are the fallback's, `seconds` the time of every run.
  std::string fallback, fallback_reason;
  double seconds = 0;
  bool ok() const { return status == Status::success; }
};

/// Improves `mesh` in place. The guarantees (same materials, same number of
/// connected components per material, conforming, never more negative hex
/// corners than the input nor more negative hex and boundary-quad corners
/// together) are checked before the mesh is changed: if one
/// fails (and no fallback, `Improve_parameters::fallback`, keeps them), the
/// mesh is left as it was and the status is `solver_failed`. If
/// the targets (worst corner, no negative hex or quad corner, volumes) are
/// not reached the status is `target_not_reached` and
/// the best mesh found is kept. `boundary` receives the decomposition of the
/// result.
Improve_report improve_segmented_hex_mesh(Segmented_hex_mesh& mesh, Boundary_data& boundary,
                                          const Improve_parameters& parameters = Improve_parameters());

} // namespace hexflow

#endif
