// The whole pipeline: pillow -> fair curves and surfaces -> untangle ->
// optimise -> threshold pass, with the guarantees checked before the result
// replaces the input.

#include <hexflow/Quad_surface.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/improve_segmented_hex_mesh.h>
#include <hexflow/improve_surface.h>
#include <hexflow/interface_metrics.h>
#include <hexflow/internal/Volume_restorer.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/internal/lcc_hex_darts.h>
#include <hexflow/optimize_hex_mesh.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <set>
#include <sstream>

namespace hexflow {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Connected components (through shared faces) of each material, from the map.
std::map<int, int> components_per_material(const Segmented_hex_mesh& mesh) {
  const Lcc& lcc = mesh.lcc();
  const std::size_t n = mesh.number_of_hexes();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i) {
    while (parent[i] != i) { parent[i] = parent[parent[i]]; i = parent[i]; }
    return i;
  };
  for (std::size_t h = 0; h < n; ++h) {
    Dart_const_handle d1 = mesh.hex_dart(static_cast<Index>(h));
    const auto darts = internal::hex_darts(lcc, d1);
    const std::size_t a = static_cast<std::size_t>(mesh.hex_id(d1));
    for (int f = 0; f < 6; ++f) {
      Dart_const_handle d = darts[4 * f];
      if (lcc.is_free<3>(d)) continue;
      Dart_const_handle o = lcc.beta<3>(d);
      if (mesh.material(o) != mesh.material(d1)) continue;
      const std::size_t ra = find(a), rb = find(static_cast<std::size_t>(mesh.hex_id(o)));
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
  }
  std::map<int, std::set<std::size_t>> roots;
  for (std::size_t h = 0; h < n; ++h) roots[mesh.material(mesh.hex_dart(static_cast<Index>(h)))].insert(find(static_cast<std::size_t>(mesh.hex_id(mesh.hex_dart(static_cast<Index>(h))))));
  std::map<int, int> out;
  for (const auto& [m, r] : roots) out[m] = static_cast<int>(r.size());
  return out;
}

/// Whether two option sets give the same decomposition (every field of
/// Decomposition_options), so that one can be reused for the other.
bool same_decomposition(const Decomposition_options& a, const Decomposition_options& b) {
  return a.split_box_sides == b.split_box_sides && a.box_tolerance == b.box_tolerance &&
         a.feature_angle == b.feature_angle;
}

double max_relative_change(const std::map<int, double>& reference, const std::map<int, double>& now) {
  double c = 0;
  for (const auto& [m, v] : reference) {
    const auto it = now.find(m);
    c = std::max(c, std::abs((it != now.end() ? it->second - v : -v) / std::max(std::abs(v), 1e-300)));
  }
  return c;
}

/// Moves the boundary vertices of `d` to `moved` and every interior vertex by
/// the mean displacement of its edge neighbours, `passes` Jacobi sweeps
/// starting from zero (a discrete harmonic extension, truncated): the pillow
/// layers and the hexes near the interfaces follow the faired boundary.
void carry_interior(Hex_mesh_data& d, const std::vector<Point_3d>& moved, const std::vector<Vertex_class>& cls,
                    int passes) {
  const std::size_t n = d.points.size();
  std::vector<Point_3d> disp(n, Point_3d{{0, 0, 0}});
  std::vector<char> free_v(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    if (v < cls.size() && cls[v] != Vertex_class::interior && v < moved.size()) {
      for (int k = 0; k < 3; ++k) disp[v][k] = moved[v][k] - d.points[v][k];
    } else {
      free_v[v] = 1;
    }
  }
  std::vector<std::vector<Index>> nb(n);
  for (const Hex& h : d.hexes)
    for (const auto& e : internal::hex_edges) {
      nb[static_cast<std::size_t>(h[e[0]])].push_back(h[e[1]]);
      nb[static_cast<std::size_t>(h[e[1]])].push_back(h[e[0]]);
    }
  for (auto& l : nb) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  std::vector<Point_3d> next = disp;
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t v = 0; v < n; ++v) {
      if (!free_v[v] || nb[v].empty()) continue;
      Point_3d m{{0, 0, 0}};
      for (Index u : nb[v])
        for (int k = 0; k < 3; ++k) m[k] += disp[static_cast<std::size_t>(u)][k];
      for (int k = 0; k < 3; ++k) next[v][k] = m[k] / static_cast<double>(nb[v].size());
    }
    disp.swap(next);
    for (std::size_t v = 0; v < n; ++v) if (!free_v[v]) next[v] = disp[v];
  }
  for (std::size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) d.points[v][k] += disp[v][k];
}

void measure(const Hex_mesh_data& d, const std::map<int, double>& input_volumes, Stage_report& s) {
  s.max_volume_change_after = max_relative_change(input_volumes, material_volumes(d));
  // One hex at a time: a per-hex corner vector would be 250 MB at 1M hexes.
  double mn = 1;
  std::size_t neg = 0;
  for (std::size_t h = 0; h < d.hexes.size(); ++h) {
    const Hex_corners c = hex_corner_metrics(hex_points(d, static_cast<Index>(h)));
    for (int k = 0; k < 8; ++k) {
      mn = std::min(mn, c.scaled_jacobian[k]);
      neg += c.jacobian[k] < 0;
    }
  }
  s.min_scaled_jacobian_after = mn;
  s.negative_corners_after = neg;
  s.hexes_after = d.hexes.size();
}

/// Negative hex and boundary-quad corners together.
std::size_t negatives(const Mesh_statistics& s) { return s.hex.negative + s.quad.negative; }

/// Quad-weighted mean dihedral angle over the interface patches, or over
/// every patch off the bounding box's sides (the interfaces and a curved skin).
double mean_over(const Dihedral_report& d, const Boundary_data& b, bool with_skin) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t p = 0; p < d.patch_mean.size() && p < b.patches.size(); ++p)
    if (b.patches[p].other_material >= 0 || (with_skin && b.patches[p].box_side == no_box_side)) {
      sum += d.patch_mean[p] * static_cast<double>(d.patch_count[p]);
      count += d.patch_count[p];
    }
  return count ? sum / static_cast<double>(count) : 0.0;
}

/// The same, each patch's mean weighted by the area of its quad pairs
/// (`Dihedral_report::patch_area_weighted_mean`).
double area_weighted_mean_over(const Dihedral_report& d, const Boundary_data& b, bool with_skin) {
  double sum = 0, weight = 0;
  for (std::size_t p = 0; p < d.patch_area.size() && p < b.patches.size(); ++p)
    if (b.patches[p].other_material >= 0 || (with_skin && b.patches[p].box_side == no_box_side)) {
      sum += d.patch_area_weighted_mean[p] * d.patch_area[p];
      weight += d.patch_area[p];
    }
  return weight > 0 ? sum / weight : 0.0;
}

/// One run of the pipeline. `input_out` (optional) receives the arrays of the
/// input mesh (empty when the run stopped before reading them: invalid input).
// `smoothing_asked`: Improve_parameters::target_smoothing applies (the caller
// fairs the boundary; a fallback without fairing is judged as asked).
Improve_report improve_once(Segmented_hex_mesh& mesh, Boundary_data& boundary, const Improve_parameters& par,
                            Hex_mesh_data* input_out, bool smoothing_asked) {
  const auto t0 = Clock::now();
  Improve_report report;
  Hex_mesh_data input;  // the input's arrays, once decomposed
  auto finish = [&]() {
    report.seconds = since(t0);
    if (input_out) *input_out = std::move(input);
    return report;
  };
  // Refused parameters or input: invalid_input, the mesh untouched.
  auto refuse = [&](const char* message) {
    report.status = Status::invalid_input;
    report.message = message;
    return finish();
  };
  auto stage = [&](const std::string& name) -> Stage_report& {
    if (par.on_stage) par.on_stage(name);
    report.stages.push_back(Stage_report());
    report.stages.back().name = name;
    return report.stages.back();
  };
  if (!(par.target_scaled_jacobian > -1 && par.target_scaled_jacobian < 1))
    return refuse("improve: the target scaled Jacobian must be in (-1, 1)");
  if (!(par.target_condition_number >= 1)) return refuse("improve: target_condition_number must be >= 1");
  if (!(par.target_boundary_distance > 0) || !(par.target_mean_boundary_distance > 0))
    return refuse("improve: target_boundary_distance and target_mean_boundary_distance must be > 0");
  if (!(par.target_smoothing >= 1)) return refuse("improve: target_smoothing must be >= 1");
  if (!(par.fairing_doublet_angle >= 90 && par.fairing_doublet_angle <= 180))
    return refuse("improve: fairing_doublet_angle must be in [90, 180] degrees");
  if (par.fairing_rounds < 1 || par.fairing_rounds > 100) return refuse("improve: fairing_rounds must be in [1, 100]");
  if (par.extra_fairing_rounds < 0 || par.extra_fairing_rounds > 100)
    return refuse("improve: extra_fairing_rounds must be in [0, 100]");
  if (par.fairing_round_steps < 0) return refuse("improve: fairing_round_steps must be >= 0");
  if (!(par.fairing_round_max_distance >= 0))
    return refuse("improve: fairing_round_max_distance must be a number >= 0");
  if (!(par.fairing_round_revert_fraction >= 0 && par.fairing_round_revert_fraction <= 1))
    return refuse("improve: fairing_round_revert_fraction must be in [0, 1]");
  if (par.polish_cluster_rings < 0 || par.polish_cluster_rings > 3)
    return refuse("improve: polish_cluster_rings must be in [0, 3]");
  if (par.polish_passes < 1 || par.polish_passes > 100) return refuse("improve: polish_passes must be in [1, 100]");
  if (!(par.fairing_round_smoothing_floor >= 0 && par.fairing_round_smoothing_floor <= 1))
    return refuse("improve: fairing_round_smoothing_floor must be in [0, 1]");
  if (par.curve_retries < 0 || par.curve_retries > 100) return refuse("improve: curve_retries must be in [0, 100]");
  if (par.optimization_rounds < 1 || par.optimization_rounds > 100)
    return refuse("improve: optimization_rounds must be in [1, 100]");
  if (par.later_round_flow_rings < -1 || par.later_round_flow_rings > 100)
    return refuse("improve: later_round_flow_rings must be in [-1, 100]");
  // Input: decomposition and statistics.
  Boundary_data b0;
  {
    Stage_report& s = stage("decompose");
    const auto ts = Clock::now();
    const Decomposition_report dr = decompose_boundary(mesh, b0, par.decomposition);
    s.ran = true;
    s.seconds = since(ts);
    if (!dr.ok()) {
      s.status = report.status = Status::invalid_input;
      s.message = report.message = dr.message;
      return finish();
    }
  }
  input = to_hex_mesh_data(mesh);
  report.before = compute_statistics(input, b0);
  // A voxel staircase: every boundary quad of the input flat across an axis.
  // Curve pillowing's off-diagonal slides are used only off staircases
  // (Pillow_curves_parameters::off_diagonal_slides, measured in tutorial 3).
  const bool staircase_input = std::all_of(b0.quads.begin(), b0.quads.end(), [&](const Boundary_quad& q) {
    const Point_3d& x0 = input.points[static_cast<std::size_t>(q.vertices[0])];
    const Point_3d& x1 = input.points[static_cast<std::size_t>(q.vertices[1])];
    const Point_3d& x2 = input.points[static_cast<std::size_t>(q.vertices[2])];
    const Point_3d& x3 = input.points[static_cast<std::size_t>(q.vertices[3])];
    const double a[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
    const double b[3] = {x3[0] - x1[0], x3[1] - x1[1], x3[2] - x1[2]};
    const double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    return l > 0 && std::max({std::fabs(n[0]), std::fabs(n[1]), std::fabs(n[2])}) > 0.999 * l;
  });
  report.staircase_input = staircase_input;
  // The interior follows the guarded fairing (Improve_surface_parameters::
  // interior_follow_every) only when the input has no inverted hex corner:
  // on the snapped (tangled) polycrystals it left more inverted corners at
  // the end (tutorial 4), on voxel and perturbed ones none, and far
  // smoother interfaces.
  const bool follow_interior = report.before.hex.negative == 0;
  // The fairing's doublet guard, on inputs without inverted hex corners too.
  const bool doublet_guard = follow_interior && par.fairing_doublet_angle < 180;
  report.after = report.before;  // until a result is accepted: the input is what the caller has
  const std::map<int, int> components_before = components_per_material(mesh);
  const std::map<int, double> input_volumes = material_volumes(input);
  report.stages.back().min_scaled_jacobian_after = report.before.hex.min;
  report.stages.back().negative_corners_after = report.before.hex.negative;
  report.stages.back().hexes_after = input.hexes.size();

  // Work on a copy: the input is replaced only when every guarantee holds.
  Segmented_hex_mesh work;
  if (!build_segmented_hex_mesh(input, work).ok())
    return refuse("improve: the mesh could not be rebuilt from its own arrays");
  Boundary_data bw = b0;
  {
    Stage_report& s = stage("pillow");
    if (par.pillow) {
      const auto ts = Clock::now();
      Pillow_parameters pp = par.pillowing;
      // bw is the decomposition of the same arrays: pillow() need not redo it
      // when it was made with the same options.
      if (same_decomposition(pp.decomposition, par.decomposition)) pp.use_given_boundary = true;
      const Pillow_report pr = pillow(work, bw, pp);
      s.ran = true;
      s.seconds = since(ts);
      s.status = pr.status;
      s.message = std::to_string(pr.hex_doublets_before) + " -> " + std::to_string(pr.hex_doublets_after) +
                  " hexes with 2+ faces on one patch, " + std::to_string(pr.new_hexes) + " hexes inserted, " +
                  std::to_string(pr.split_hexes) + " hexes split at fixed-vertex saddles";
      if (!pr.ok()) {
        report.status = pr.status;
        report.message = "pillow: " + pr.message;
        return finish();
      }
    }
  }
  // Curve pillowing right after Algorithm 1 (the paper's order), or after
  // the optimiser (stage "pillow curves" below, the default).
  const bool curves_first = par.pillow && par.pillow_curves && par.pillow_curves_first;
  auto curve_message = [](const Pillow_curves_report& cr) {
    std::ostringstream m;
    m << cr.quad_doublets_before << " -> " << cr.quad_doublets_after << " boundary quads with 2+ curve edges, "
      << cr.new_hexes << " hexes inserted, " << cr.new_nonpositive_corners << " flat or inverted new corners";
    return m.str();
  };
  if (curves_first) {
    measure(to_hex_mesh_data(work), input_volumes, report.stages.back());  // the pillow stage's figures
    Stage_report& s = stage("pillow curves");
    const auto ts = Clock::now();
    Pillow_curves_parameters cp = par.curve_pillowing;
    if (staircase_input) cp.off_diagonal_slides = false;
    if (same_decomposition(cp.decomposition, par.pillowing.decomposition)) cp.use_given_boundary = true;
    const Pillow_curves_report cr = pillow_curves(work, bw, cp);
    s.ran = true;
    s.seconds = since(ts);
    s.status = cr.status;
    s.message = curve_message(cr);
    if (!cr.ok()) {
      report.status = cr.status;
      report.message = "pillow curves: " + cr.message;
      return finish();
    }
  }
  Hex_mesh_data data = to_hex_mesh_data(work);
  {  // the stages below work on the arrays: free the pillowed map now (the check builds a new one)
    Segmented_hex_mesh empty;
    work.swap(empty);
  }
  measure(data, input_volumes, report.stages.back());

  // Stages 2-3: fair the boundary of `data` (bw's patches and curves).
  struct Fair_result {
    Status status = Status::success;
    std::string message;  // empty on success
    Fairing_report report;
  };
  auto fair = [&](int steps) {
    Fair_result out;
    Quad_surface surface;
    const Surface_build_report sb = make_quad_surface(data, bw, surface);
    if (!sb.ok()) {
      out.status = Status::solver_failed;
      out.message = sb.message;
      return out;
    }
    Improve_surface_parameters f = par.fairing;
    if (!follow_interior) f.interior_follow_every = 0;
    f.steps = steps;
    f.fair_curves = par.fair_curves;
    f.fair_surfaces = par.fair_surfaces;
    if (doublet_guard)
      f.curves.moves.max_doublet_angle = f.regularization.moves.max_doublet_angle = f.smoothing.moves.max_doublet_angle =
          par.fairing_doublet_angle;
    if (par.fairing_hex_guard) {
      out.report = improve_surface(surface, data, f);
    } else {
      // The paper's order: fair the boundary quad mesh alone, then let the
      // interior follow (a harmonic extension of the boundary displacement)
      // and leave the inverted corners to the untangling.
      out.report = improve_surface(surface, f);
      if (out.report.status != Status::invalid_input && out.report.status != Status::solver_failed)
        carry_interior(data, surface.points, surface.vertex_class, par.interior_follow_passes);
    }
    out.status = out.report.status;
    if (out.status == Status::invalid_input || out.status == Status::solver_failed) {
      out.status = Status::solver_failed;
      out.message = out.report.message;
    }
    return out;
  };
  auto fair_message = [](const Fairing_report& fr) {
    return fr.message.empty() ? std::to_string(fr.flow_steps) + " flow steps, " + std::to_string(fr.refused_moves) +
                                    " moves refused"
                              : fr.message;
  };
  // Stage 3b: give every material its input volume back.
  auto restore = [&]() {
    const internal::Volume_restoration_report vr =
        internal::restore_material_volumes(data, bw, input_volumes, par.volume_tolerance);
    std::ostringstream m;
    m << "largest volume change " << 100 * vr.max_relative_change_before << " % -> "
      << 100 * vr.max_relative_change_after << " % (" << vr.iterations << " steps, " << vr.patches_moved
      << " patches offset, " << vr.moves_refused << " vertex moves refused)";
    return m.str();
  };
  const bool fairs = par.fair_curves || par.fair_surfaces;
  {
    Stage_report& s = stage("fair boundary");
    if (fairs) {
      const auto ts = Clock::now();
      const Fair_result fr = fair(par.fairing.steps);
      report.fairing_area_history = fr.report.area_history;
      report.fairing_volume_history = fr.report.volume_history;
      report.fairing_material_volume_change_history = fr.report.material_volume_change_history;
      s.ran = true;
      s.seconds = since(ts);
      s.status = fr.status;
      s.message = fair_message(fr.report);
      if (fr.status == Status::solver_failed) {
        s.message = fr.message;
        report.status = Status::solver_failed;
        report.message = "fair boundary: " + fr.message;
        return finish();
      }
    }
    measure(data, input_volumes, s);
  }

  {
    Stage_report& s = stage("restore volumes");
    if (par.restore_volumes && fairs) {
      const auto ts = Clock::now();
      s.message = restore();
      s.ran = true;
      s.seconds = since(ts);
    }
    measure(data, input_volumes, s);
  }

  auto optimization = [&]() {
    Hex_optimization_parameters o = par.optimization;
    o.untangle = par.untangle;
    o.optimize = par.optimize;
    o.threshold = par.threshold;
    o.target = par.target_scaled_jacobian;
    o.threshold_pass.condition_target = par.target_condition_number;
    o.statistics = false;  // the pipeline measures each stage itself (measure(), compute_statistics)
    // The volume guard measures from the input, the sliding from the faired interface.
    if (o.motion.reference_volumes.empty()) o.motion.reference_volumes = input_volumes;
    return o;
  };
  // optimize_hex_mesh() up to `optimization_rounds` times, while a round
  // lowers the number of inverted or flat corners or raises the worst one
  // (the later rounds' global flow within `later_round_flow_rings` rings of
  // the corners below the target).
  // Every round slides on the interface the first one started from (or on
  // `reference`, when given). Returns the first round's report with the last
  // round's result; `extra` tells what the later rounds did.
  // `local` (the polish): the first round's flow round the low corners too,
  // the block moves over `polish_cluster_rings` rings; with `flow` false,
  // untangling and the threshold pass alone.
  auto optimize_rounds = [&](Hex_mesh_data& d, std::string& extra, const std::vector<Point_3d>* reference = nullptr,
                             bool local = false, bool flow = true) {
    const std::vector<Point_3d> start = d.points;
    Hex_optimization_parameters o = optimization();
    if (!o.motion.reference_points) o.motion.reference_points = reference ? reference : &start;
    // Block moves with sliding boundary vertices in the polish (`local`), in
    // the other optimisations only when asked.
    if (!local && !par.block_slides_in_rounds) o.threshold_pass.cluster_sliding = false;
    if (local) {
      o.global.active_rings = par.later_round_flow_rings;
      o.global.active_below = par.target_scaled_jacobian;
      if (!flow) o.optimize = false;
      o.threshold_pass.cluster_rings = par.polish_cluster_rings;
    }
    Hex_optimization_report first = optimize_hex_mesh(d, bw, o);
    std::ostringstream m;
    Corner_summary last = first.corners_after;
    const bool failed = first.status == Status::invalid_input || first.status == Status::solver_failed;
    for (int round = 2; !failed && round <= par.optimization_rounds; ++round) {
      if (last.non_positive == 0 && last.below_target == 0) break;
      // Later rounds: the global flow round the corners still below the target.
      o.global.active_rings = par.later_round_flow_rings;
      o.global.active_below = par.target_scaled_jacobian;
      const Hex_optimization_report r = optimize_hex_mesh(d, bw, o);
      if (r.status == Status::invalid_input || r.status == Status::solver_failed) {
        first.status = r.status;
        first.message = "round " + std::to_string(round) + ": " + r.message;
        break;
      }
      m << "; round " << round << ": " << r.corners_before.non_positive << " -> " << r.corners_after.non_positive
        << " corners inverted or flat, worst " << r.corners_after.min_scaled_jacobian;
      first.status = r.status;
      first.corners_after = r.corners_after;
      first.message = r.message;
      const bool gained = r.corners_after.non_positive < last.non_positive ||
                          r.corners_after.min_scaled_jacobian > last.min_scaled_jacobian;
      last = r.corners_after;
      if (!gained) break;
    }
    extra = m.str();
    return first;
  };
  // The optimiser's message with the time and counts of its stages.
  auto optimiser_message = [](const Hex_optimization_report& orp) {
    std::ostringstream m;
    m << orp.message;
    for (const Optimization_report& st : orp.stages) {
      m << (m.tellp() > 0 ? "; " : "") << st.stage << " " << st.seconds << " s (" << st.sweeps << " sweeps, "
        << st.lps_solved << " LPs, ";
      if (st.clusters > 0) m << st.cluster_moves << " block moves in " << st.clusters << " hexes, ";
      if (st.cluster_slides > 0) m << st.cluster_slides << " block slides, ";
      if (st.junction_moves > 0) m << st.junction_moves << " junction moves, ";
      if (st.kink_moves > 0) m << st.kink_moves << " kink moves, ";
      if (st.release_moves > 0) m << st.release_moves << " release moves, ";
      if (st.condition_moves > 0) m << st.condition_moves << " condition moves, ";
      m << st.after.negative << " inverted after)";
    }
    return m.str();
  };
  {
    Stage_report& s = stage("optimize interior");
    if (par.untangle || par.optimize || par.threshold) {
      const auto ts = Clock::now();
      std::string rounds;
      const Hex_optimization_report orp = optimize_rounds(data, rounds);
      s.ran = true;
      s.seconds = since(ts);
      s.status = orp.status;
      s.message = optimiser_message(orp) + rounds;
      if (orp.status == Status::invalid_input || orp.status == Status::solver_failed) {
        report.status = Status::solver_failed;
        report.message = "optimize interior: " + orp.message;
        return finish();
      }
    }
    measure(data, input_volumes, s);
  }

  // The input's boundary dihedral angle (the smoothing floor's measure, for
  // the curve sheet's keep rule and the fairing rounds), computed once.
  double input_dihedral_cache = -1;
  auto input_dihedral_angle = [&]() {
    if (input_dihedral_cache < 0) input_dihedral_cache = mean_over(patch_dihedral_angles(input, b0), b0, true);
    return input_dihedral_cache;
  };
  if (!curves_first) {
    // After the optimiser, then the optimiser once more: inserted earlier,
    // the sheet's thin hexes blocked the guarded fairing, or split hexes
    // that were still inverted (measured on the demo input, see
    // doc/tutorials/03_pillowing.md).
    Stage_report& s = stage("pillow curves");
    if (par.pillow && par.pillow_curves) {
      const auto ts = Clock::now();
      // Kept only when it leaves no more negative hex corners, nor hex and
      // boundary-quad corners together, than the optimiser did without it,
      // and, when that left no negative hex corner, no worse worst hex
      // corner (by more than 1e-6: on clean meshes the sheet only makes
      // thinner hexes at the 90-degree corners of the box). On a mesh with
      // inverted corners the count decides: the worst one alone dropped
      // sheets that took the demo from 219 to 141 negative hex corners
      // (worst -0.515 -> -0.602), and from 218 to 131 with the worst equal
      // but for its last digits (-0.62916896121626475 against ...431).
      Hex_mesh_data kept = data;
      Boundary_data kept_boundary = bw;
      const Mesh_statistics before_curves = compute_statistics(data, bw);
      // A sheet not kept for a few bad corners is tried again without the
      // hexes round them (`curve_retries` times): where the rest of it is
      // good, the retry keeps it.
      std::vector<Index> left_out;  // hexes of `kept` out of every slab
      std::ostringstream m;
      for (int attempt = 0;; ++attempt) {
        Pillow_curves_report cr;
        {
          Segmented_hex_mesh curved;
          if (!build_segmented_hex_mesh(data, curved).ok()) {
            s.status = report.status = Status::solver_failed;
            s.message = report.message = "pillow curves: the optimised mesh could not be rebuilt";
            return finish();
          }
          Pillow_curves_parameters cp = par.curve_pillowing;
          if (staircase_input) cp.off_diagonal_slides = false;
          // bw is still the decomposition of `data` (the stages since pillowing
          // move vertices only), made with the pillowing's options: reuse it
          // when they agree.
          if (same_decomposition(cp.decomposition, par.pillowing.decomposition)) cp.use_given_boundary = true;
          cp.excluded_hexes.insert(cp.excluded_hexes.end(), left_out.begin(), left_out.end());
          cr = pillow_curves(curved, bw, cp);
          if (cr.ok() && cr.new_hexes > 0) data = to_hex_mesh_data(curved);
        }
        s.ran = true;
        s.status = cr.status;
        m << (attempt > 0 ? "; again without " + std::to_string(left_out.size()) + " hexes: " : std::string())
          << curve_message(cr);
        if (!cr.ok()) {
          s.seconds = since(ts);
          s.message = m.str();
          report.status = cr.status;
          report.message = "pillow curves: " + cr.message;
          return finish();
        }
        const bool optimises = cr.new_hexes > 0 && (par.untangle || par.optimize || par.threshold);
        const std::vector<Point_3d> sheet_start = optimises ? data.points : std::vector<Point_3d>();
        // Optimises the mesh with the sheet (sliding on the interface the
        // sheet started from); false when the optimiser failed (the stage
        // then ends the run).
        auto optimise_sheet = [&](const char* what) {
          std::string rounds;
          const Hex_optimization_report orp = optimize_rounds(data, rounds, &sheet_start);
          m << "; " << what << ": " << optimiser_message(orp) << rounds;
          if (orp.status == Status::invalid_input || orp.status == Status::solver_failed) {
            s.seconds = since(ts);
            s.message = m.str();
            s.status = report.status = Status::solver_failed;
            report.message = std::string("pillow curves: ") + what + ": " + orp.message;
            return false;
          }
          return true;
        };
        if (optimises && !optimise_sheet("optimised again")) return finish();
        if (cr.new_hexes == 0) break;
        const Mesh_statistics after_curves = compute_statistics(data, bw);
        const bool valid_before = before_curves.hex.negative == 0;
        // With the doublet guard (`fairing_doublet_angle`), a valid mesh
        // without the sheet keeps its curves kinked at the doublets. While
        // its boundary is not three times smoother than the input's, a sheet
        // that removes doublets may then lower the worst hex corner to
        // `fairing_round_smoothing_floor` times where it was (or the target,
        // if lower): the fairing rounds after it straighten those curves.
        const bool smoothing_room = valid_before && doublet_guard && fairs && par.fairing_rounds > 1 &&
                                    cr.quad_doublets_after < cr.quad_doublets_before &&
                                    mean_over(patch_dihedral_angles(kept, kept_boundary), kept_boundary, true) >
                                        input_dihedral_angle() / 3;
        // More negative hex corners, or hex and quad corners together, than without the sheet.
        auto more_negative = [&](const Mesh_statistics& after) {
          return after.hex.negative > before_curves.hex.negative ||
                 after.hex.negative + after.quad.negative > before_curves.hex.negative + before_curves.quad.negative;
        };
        auto keeps = [&](const Mesh_statistics& after) {
          const bool smoothing_sheet =
              smoothing_room && after.hex.min >= par.fairing_round_smoothing_floor *
                                                     std::min(before_curves.hex.min, par.target_scaled_jacobian);
          return !(more_negative(after) ||
                   (valid_before && after.hex.min < before_curves.hex.min - 1e-6 && !smoothing_sheet));
        };
        if (keeps(after_curves)) break;  // kept
        // Not kept for more negative corners: optimised once more first. The
        // first optimisation moved the vertices round the bad corners, and a
        // second one may open them (on the demo, the first sheet's one
        // negative quad corner, -0.308; tried again without the hexes round
        // it, a new sheet and its optimisation cost more, and left two).
        // Sheets refused for their worst corner were not rescued so (measured
        // on 36 + 12 generated inputs and ../shared/data, tutorial 7).
        if (optimises && more_negative(after_curves)) {
          m << std::setprecision(17) << "; " << after_curves.hex.negative << " negative hex and "
            << after_curves.quad.negative << " negative quad corners, worst hex corner " << after_curves.hex.min
            << std::setprecision(6);
          const Hex_mesh_data once = data;
          if (!optimise_sheet("optimised once more")) return finish();
          const Mesh_statistics twice = compute_statistics(data, bw);
          if (keeps(twice)) break;  // kept
          data = once;  // the bad corners below are those of the first optimisation
          m << "; no better";
        }
        m << std::setprecision(17) << "; not kept: " << after_curves.hex.negative << " negative hex and "
          << after_curves.quad.negative << " negative quad corners, worst hex corner " << after_curves.hex.min
          << ", against " << before_curves.hex.negative << ", " << before_curves.quad.negative << " and "
          << before_curves.hex.min << " without it" << std::setprecision(6);
        // The bad corners next to the sheet: inverted ones, and on a mesh
        // that had none, those below its worst corner. Every hex of `kept`
        // at one of their hexes' input vertices leaves the slabs.
        const std::size_t n0 = kept.points.size();
        const double floor = valid_before ? before_curves.hex.min - 1e-6 : 0.0;
        std::vector<char> near(n0, 0);
        std::size_t bad = 0;
        for (std::size_t h = 0; h < data.hexes.size(); ++h) {
          const Hex& hx = data.hexes[h];
          if (std::none_of(hx.begin(), hx.end(), [&](Index v) { return static_cast<std::size_t>(v) >= n0; })) continue;
          const Hex_corners c = hex_corner_metrics(hex_points(data, static_cast<Index>(h)));
          if (std::none_of(c.scaled_jacobian.begin(), c.scaled_jacobian.end(), [&](double x) { return x < floor; }))
            continue;
          ++bad;
          for (Index v : hx)
            if (static_cast<std::size_t>(v) < n0) near[static_cast<std::size_t>(v)] = 1;
        }
        const std::vector<Quad_corners> qc = quad_corner_metrics(data.points, bw.quads);
        for (std::size_t i = 0; i < bw.quads.size(); ++i) {
          const Boundary_quad& q = bw.quads[i];
          if (std::none_of(q.vertices.begin(), q.vertices.end(), [&](Index v) { return static_cast<std::size_t>(v) >= n0; }) ||
              std::none_of(qc[i].scaled_jacobian.begin(), qc[i].scaled_jacobian.end(), [](double x) { return x < 0; }))
            continue;
          ++bad;
          for (Index v : q.vertices)
            if (static_cast<std::size_t>(v) < n0) near[static_cast<std::size_t>(v)] = 1;
        }
        const std::size_t before_size = left_out.size();
        for (std::size_t h = 0; h < kept.hexes.size(); ++h)
          if (std::any_of(kept.hexes[h].begin(), kept.hexes[h].end(), [&](Index v) { return near[static_cast<std::size_t>(v)] != 0; }))
            left_out.push_back(static_cast<Index>(h));
        std::sort(left_out.begin(), left_out.end());
        left_out.erase(std::unique(left_out.begin(), left_out.end()), left_out.end());
        data = kept;
        bw = kept_boundary;
        if (attempt >= par.curve_retries || bad == 0 || left_out.size() == before_size) break;
      }
      s.seconds = since(ts);
      s.message = m.str();
    }
    measure(data, input_volumes, s);
  }

  // Fairing rounds 2..n: fair the boundary again, restore the volumes and
  // optimise, on the optimised mesh (with its curve sheet): the optimiser
  // made room that the guarded fairing refused the first time. A round is
  // kept only when it leaves no more negative hex corners, nor hex and
  // boundary-quad corners together, no worse worst hex corner below the
  // target when there were none, keeps the boundary within
  // `fairing_round_max_distance` of the input interface (or no farther than
  // before the round) and every material within the volume target (or no
  // farther from it than before), and lowers the negative corners or the
  // boundary's mean dihedral angle; the rounds stop at the first round not
  // kept, or failed.
  // The figures a round is judged by, of the current mesh (the "after" of
  // a kept round is the "before" of the next).
  struct Round_figures {
    Mesh_statistics statistics;
    double dihedral = 0;
    Interface_distance_report distance;
    double volume_change = 0;  // largest relative change of a material's volume against the input
  };
  auto measure_round = [&]() {
    Round_figures f;
    f.statistics = compute_statistics(data, bw);
    f.volume_change = max_relative_change(input_volumes, material_volumes(data));
    f.dihedral = mean_over(patch_dihedral_angles(data, bw), bw, true);
    f.distance = interface_distance(input, b0, data, bw);
    return f;
  };
  Round_figures round_figures;
  const int last_round = par.fairing_rounds + par.extra_fairing_rounds;
  bool last_round_lowered = false;  // the last kept round lowered the negative hex + quad corners
  if (fairs && last_round > 1) round_figures = measure_round();
  // The input's boundary dihedral angle, measured as the rounds' (for the
  // smoothing floor).
  const double input_dihedral = fairs && last_round > 1 ? input_dihedral_angle() : 0.0;
  // The meshes of the kept rounds (round 1: the mesh before round 2) with
  // their figures and where their fairing histories end, for the revert
  // after the rounds (`fairing_round_revert_fraction`). The rounds move
  // vertices only, so their points say it all.
  struct Round_state {
    int round = 1;
    std::vector<Point_3d> points;
    Round_figures figures;
    std::size_t history = 0, starts = 0;
  };
  std::vector<Round_state> round_states;
  const bool may_revert = fairs && last_round > 1 && par.fairing_round_revert_fraction > 0;
  if (may_revert)
    round_states.push_back({1, data.points, round_figures, report.fairing_area_history.size(),
                            report.fairing_round_starts.size()});
  for (int round = 2; fairs && round <= last_round; ++round) {
    // The extra rounds run only while negative corners are left and the
    // round before lowered them.
    if (round > par.fairing_rounds &&
        (round_figures.statistics.hex.negative + round_figures.statistics.quad.negative == 0 || !last_round_lowered))
      break;
    Stage_report& s = stage("fairing round " + std::to_string(round));
    const auto ts = Clock::now();
    s.ran = true;
    const Round_figures was = round_figures;
    const Mesh_statistics& before = was.statistics;
    const double dihedral_before = was.dihedral;
    const Interface_distance_report& distance_before = was.distance;
    Hex_mesh_data kept = data;
    std::ostringstream m;
    bool ok = true;  // false: the round's fairing or optimiser failed; it is dropped
    const Fair_result fr = fair(par.fairing_round_steps);
    m << "fair: " << (fr.status == Status::solver_failed ? fr.message : fair_message(fr.report));
    if (fr.status == Status::solver_failed) ok = false;
    if (ok && par.restore_volumes) m << "; restore: " << restore();
    if (ok && (par.untangle || par.optimize || par.threshold)) {
      std::string more;
      const Hex_optimization_report orp = optimize_rounds(data, more);
      m << "; optimise: " << optimiser_message(orp) << more;
      if (orp.status == Status::invalid_input || orp.status == Status::solver_failed) ok = false;
    }
    bool keep = ok;
    Round_figures now_figures;
    if (ok) {
      now_figures = measure_round();
      const Mesh_statistics& after = now_figures.statistics;
      const double dihedral_after = now_figures.dihedral;
      const Interface_distance_report& distance_after = now_figures.distance;
      const double limit = std::max(par.fairing_round_max_distance,
                                    distance_before.ok() ? distance_before.relative_max : 0.0);
      // Without inverted corners the worst corner counts: it may fall to
      // the target, not below it (nor below where it was, by more than 1e-6
      // as for the curve pillowing: a flat worst corner of 6e-7 against
      // 1e-9 stopped a voxel polycrystal's rounds at 22.7 degrees).
      const bool valid_before = before.hex.negative == 0 && before.quad.negative == 0;
      const double worst_floor = std::min(before.hex.min, par.target_scaled_jacobian);
      // Until the boundary is three times smoother than the input's, a
      // smoothing round may lower the worst corner of a valid mesh that
      // misses the target to a fraction of it (fairing_round_smoothing_floor);
      // one that meets the target keeps meeting it.
      const bool unsmooth = before.hex.min < par.target_scaled_jacobian && dihedral_before > input_dihedral / 3 &&
                            dihedral_after < dihedral_before;
      const bool no_worse = after.hex.negative <= before.hex.negative &&
                            after.hex.negative + after.quad.negative <= before.hex.negative + before.quad.negative &&
                            (!valid_before || after.hex.min >= worst_floor - 1e-6 ||
                             (unsmooth && after.hex.min >= par.fairing_round_smoothing_floor * worst_floor)) &&
                            (!distance_after.ok() || distance_after.relative_max <= limit) &&
                            now_figures.volume_change <= std::max(par.volume_tolerance_target, was.volume_change);
      const bool gained = after.hex.negative + after.quad.negative < before.hex.negative + before.quad.negative ||
                          dihedral_after < dihedral_before;
      keep = no_worse && gained;
      m << "; " << before.hex.negative << " -> " << after.hex.negative << " negative hex corners, "
        << before.quad.negative << " -> " << after.quad.negative << " negative quad corners, worst hex corner "
        << before.hex.min << " -> " << after.hex.min << ", boundary dihedral " << dihedral_before << " -> "
        << dihedral_after << " deg, distance to the input interface max "
        << (distance_before.ok() ? distance_before.relative_max : 0.0) << " -> "
        << (distance_after.ok() ? distance_after.relative_max : 0.0) << " h";
    }
    if (!keep) {
      m << "; not kept";
      data = std::move(kept);
    } else {
      const Mesh_statistics& was_stats = round_figures.statistics;
      last_round_lowered = now_figures.statistics.hex.negative + now_figures.statistics.quad.negative <
                           was_stats.hex.negative + was_stats.quad.negative;
      round_figures = std::move(now_figures);
      // The kept round's fairing continues the histories.
      report.fairing_round_starts.push_back(report.fairing_area_history.size());
      auto append = [](std::vector<double>& to, const std::vector<double>& from) {
        to.insert(to.end(), from.begin(), from.end());
      };
      append(report.fairing_area_history, fr.report.area_history);
      append(report.fairing_volume_history, fr.report.volume_history);
      append(report.fairing_material_volume_change_history, fr.report.material_volume_change_history);
      if (may_revert)
        round_states.push_back({round, data.points, round_figures, report.fairing_area_history.size(),
                                report.fairing_round_starts.size()});
    }
    // A failed round is dropped (the mesh as before it), the run goes on.
    s.status = ok ? Status::success : Status::solver_failed;
    s.message = m.str();
    s.seconds = since(ts);
    measure(data, input_volumes, s);
    if (!keep) break;
  }

  // The revert: the rounds may trade the worst corner for smoothness
  // (`fairing_round_smoothing_floor`), and those trades compound (on the
  // demo 0.091 after round 2, 0.031 after round 4, for 9.6 -> 7.1 degrees).
  // When the last kept round's mesh has no inverted hex corner, misses the
  // target and its worst hex corner is below `fairing_round_revert_fraction`
  // of an earlier kept round's, the earlier round with the best worst corner
  // is handed back, among those with no more negative hex corners, nor hex
  // and quad corners together, no farther from the volume target and the
  // distance limit, and as smooth as a third of the input's where the last
  // one is (the threefold smoothing).
  if (may_revert && round_states.size() > 1) {
    const Round_state& last = round_states.back();
    const Mesh_statistics& ls = last.figures.statistics;
    const double limit = std::max(par.fairing_round_max_distance,
                                  last.figures.distance.ok() ? last.figures.distance.relative_max : 0.0);
    const Round_state* best = nullptr;
    if (ls.hex.negative == 0 && ls.hex.min < par.target_scaled_jacobian)
      for (std::size_t i = 0; i + 1 < round_states.size(); ++i) {
        const Round_figures& f = round_states[i].figures;
        const Mesh_statistics& st = f.statistics;
        const bool eligible =
            st.hex.negative == 0 && st.hex.negative + st.quad.negative <= ls.hex.negative + ls.quad.negative &&
            ls.hex.min < par.fairing_round_revert_fraction * st.hex.min &&
            f.volume_change <= std::max(par.volume_tolerance_target, last.figures.volume_change) &&
            (!f.distance.ok() || f.distance.relative_max <= limit) &&
            (last.figures.dihedral > input_dihedral / 3 || f.dihedral <= input_dihedral / 3);
        if (eligible && (!best || st.hex.min > best->figures.statistics.hex.min)) best = &round_states[i];
      }
    if (best) {
      std::ostringstream m;
      m << "; the mesh " << (best->round == 1 ? std::string("before round 2")
                                              : "of round " + std::to_string(best->round))
        << " is handed back: worst hex corner " << best->figures.statistics.hex.min << " against " << ls.hex.min
        << " after round " << last.round << ", boundary dihedral " << best->figures.dihedral << " against "
        << last.figures.dihedral << " deg";
      for (auto it = report.stages.rbegin(); it != report.stages.rend(); ++it)
        if (it->name.rfind("fairing round", 0) == 0) {
          it->message += m.str();
          break;
        }
      data.points = best->points;
      round_figures = best->figures;
      report.fairing_round_reverted_to = best->round;
      report.fairing_round_starts.resize(best->starts);
      report.fairing_area_history.resize(best->history);
      report.fairing_volume_history.resize(best->history);
      report.fairing_material_volume_change_history.resize(best->history);
    }
  }

  // The polish: the optimiser once more on the final mesh when it misses the
  // corner targets. The rounds' optimisers slide on the interface each round
  // started from, and their later rounds' flow stays round the low corners;
  // a fresh call on the result still gains. Its flow stays round the low
  // corners too (the demo's worst corner 0.091 -> 0.110; with the flow
  // everywhere 0.119 in twice the time, and 35 s for nothing on the 1M-hex
  // input). Kept only when it leaves no more negative hex corners, nor hex
  // and quad corners together, lowers them or raises the worst hex corner
  // (without lowering it, on a mesh without inverted hex corners), keeps
  // every material within the volume target (or no farther than before) and
  // the boundary within `fairing_round_max_distance` of the input interface
  // (or no farther than before). In up to `polish_passes` passes, the odd
  // ones without the global flow (it undoes part of what the threshold pass
  // alone reaches; on other meshes it is what gains), each from the last
  // kept one's mesh, until the targets are met or two in a row are not kept.
  // Its block moves take the interior vertices of the hexes round the seed
  // hex too (`polish_cluster_rings`).
  {
    Stage_report& s = stage("polish");
    const bool optimises = par.untangle || par.optimize || par.threshold;
    if (par.polish && optimises) {
      const auto ts = Clock::now();
      // The figures of the mesh as it is: the rounds' own, when they ran.
      Round_figures was = fairs && last_round > 1 ? round_figures : measure_round();
      std::ostringstream m;
      bool failed = false;
      int not_kept_in_a_row = 0;
      for (int pass = 1; pass <= par.polish_passes && !failed && not_kept_in_a_row < 2; ++pass) {
        const Mesh_statistics before = was.statistics;
        const bool missed = before.hex.negative > 0 || before.quad.negative > 0 ||
                            before.hex.min < par.target_scaled_jacobian;
        if (!missed) break;
        s.ran = true;
        const bool flow = pass % 2 == 0;
        Hex_mesh_data kept = data;
        std::string more;
        const Hex_optimization_report orp = optimize_rounds(data, more, nullptr, true, flow);
        m << (pass > 1 ? "; " : "") << "pass " << pass << (flow ? " (with the flow): " : " (threshold pass): ");
        m << optimiser_message(orp) << more;
        failed = orp.status == Status::invalid_input || orp.status == Status::solver_failed;
        bool keep = !failed;
        Round_figures now;
        if (keep) {
          now = measure_round();
          const Mesh_statistics& after = now.statistics;
          const double limit =
              std::max(par.fairing_round_max_distance, was.distance.ok() ? was.distance.relative_max : 0.0);
          const bool no_worse = after.hex.negative <= before.hex.negative && negatives(after) <= negatives(before) &&
                                now.volume_change <= std::max(par.volume_tolerance_target, was.volume_change) &&
                                (!now.distance.ok() || now.distance.relative_max <= limit);
          const bool higher = after.hex.min > before.hex.min;
          const bool fewer = negatives(after) < negatives(before) &&
                             (before.hex.negative > 0 || after.hex.min >= before.hex.min - 1e-6);
          keep = no_worse && (higher || fewer);
          m << "; " << before.hex.negative << " -> " << after.hex.negative << " negative hex corners, "
            << before.quad.negative << " -> " << after.quad.negative << " negative quad corners, worst hex corner "
            << before.hex.min << " -> " << after.hex.min;
        }
        if (!keep) {
          m << "; not kept";
          data = std::move(kept);
          ++not_kept_in_a_row;
        } else {
          was = now;
          not_kept_in_a_row = 0;
        }
      }
      s.status = failed ? Status::solver_failed : Status::success;
      s.message = m.str();
      s.seconds = since(ts);
    }
    measure(data, input_volumes, s);
  }

  // Guarantees, before anything is handed back.
  Stage_report& check = stage("check");
  const auto tc = Clock::now();
  Segmented_hex_mesh result;
  const Build_report rb = build_segmented_hex_mesh(data, result);
  report.conforming = rb.ok();
  Boundary_data br;
  if (report.conforming) {
    const Decomposition_report dr = decompose_boundary(result, br, par.decomposition);
    report.conforming = dr.ok();
  }
  if (!report.conforming) {
    check.status = report.status = Status::solver_failed;
    check.message = report.message = "the improved mesh is not valid (" + rb.message + "); the input is kept";
    return finish();
  }
  report.after = compute_statistics(data, br);
  report.same_materials = report.after.materials == report.before.materials;
  report.same_components = components_per_material(result) == components_before;
  // Hex corners alone, and hex and boundary-quad corners together.
  report.no_more_negative_corners =
      report.after.hex.negative <= report.before.hex.negative &&
      report.after.hex.negative + report.after.quad.negative <= report.before.hex.negative + report.before.quad.negative;
  const auto& v0 = input_volumes;
  const auto v1 = material_volumes(data);
  for (const auto& [m, v] : v0) {
    const double c = (v1.count(m) ? v1.at(m) - v : -v) / std::max(std::abs(v), 1e-300);
    report.volume_change[m] = c;
    report.max_volume_change = std::max(report.max_volume_change, std::abs(c));
  }
  // Boundary vertices: how far they moved, in mean input edge lengths.
  {
    double len = 0;
    std::size_t n = 0;
    for (const Hex& h : input.hexes)
      for (int c : {1, 3, 4}) {
        const Point_3d& a = input.points[static_cast<std::size_t>(h[0])];
        const Point_3d& b = input.points[static_cast<std::size_t>(h[c])];
        len += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
        ++n;
      }
    const double h = n ? len / static_cast<double>(n) : 1;
    double sum = 0;
    std::size_t count = 0;
    for (std::size_t v = 0; v < input.points.size() && v < b0.vertex_class.size(); ++v) {
      if (b0.vertex_class[v] == Vertex_class::interior) continue;
      const Point_3d& a = input.points[v];
      const Point_3d& b = data.points[v];  // pillowing keeps the ids of the input vertices
      const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])) / h;
      report.max_boundary_move = std::max(report.max_boundary_move, d);
      sum += d;
      ++count;
    }
    report.mean_boundary_move = count ? sum / static_cast<double>(count) : 0;
  }
  {
    const Interface_distance_report id = interface_distance(input, b0, data, br);
    if (id.ok()) {
      report.max_boundary_distance = id.relative_max;
      report.mean_boundary_distance = id.relative_mean;
    }
    const Dihedral_report d0 = patch_dihedral_angles(input, b0), d1 = patch_dihedral_angles(data, br);
    report.interface_dihedral_before = mean_over(d0, b0, false);
    report.interface_dihedral_after = mean_over(d1, br, false);
    report.boundary_dihedral_before = mean_over(d0, b0, true);
    report.boundary_dihedral_after = mean_over(d1, br, true);
    report.boundary_dihedral_area_weighted_before = area_weighted_mean_over(d0, b0, true);
    report.boundary_dihedral_area_weighted_after = area_weighted_mean_over(d1, br, true);
  }
  check.ran = true;
  check.seconds = since(tc);
  measure(data, input_volumes, check);
  if (!report.same_materials || !report.same_components || !report.no_more_negative_corners) {
    check.status = report.status = Status::solver_failed;
    std::vector<std::string> failed;
    if (!report.same_materials) failed.push_back("materials changed");
    if (!report.same_components) failed.push_back("components changed");
    if (!report.no_more_negative_corners) failed.push_back("more negative hex or quad corners than the input");
    std::string list;
    for (const std::string& f : failed) list += (list.empty() ? "" : ", ") + f;
    report.message = "a guarantee failed (" + list + "); the input is kept";
    check.message = report.message;
    // The input is kept: the report describes it (no change); the check
    // stage holds the rejected result's numbers.
    report.after = report.before;
    for (auto& e : report.volume_change) e.second = 0;
    report.max_volume_change = report.max_boundary_move = report.mean_boundary_move = 0;
    report.max_boundary_distance = report.mean_boundary_distance = 0;
    report.interface_dihedral_after = report.interface_dihedral_before;
    report.boundary_dihedral_after = report.boundary_dihedral_before;
    report.boundary_dihedral_area_weighted_after = report.boundary_dihedral_area_weighted_before;
    return finish();
  }
  mesh.swap(result);
  boundary = std::move(br);
  const double target_volume = par.volume_tolerance_target;
  const bool smoothing_applies =
      smoothing_asked && report.staircase_input && report.boundary_dihedral_before > 0;
  const bool smooth_enough =
      !smoothing_applies || report.boundary_dihedral_after * par.target_smoothing <= report.boundary_dihedral_before;
  const bool reached = report.after.hex.min >= par.target_scaled_jacobian && report.after.hex.negative == 0 &&
                       report.after.quad.negative == 0 && report.max_volume_change <= target_volume &&
                       report.after.hex.condition_max <= par.target_condition_number &&
                       report.max_boundary_distance <= par.target_boundary_distance &&
                       report.mean_boundary_distance <= par.target_mean_boundary_distance && smooth_enough;
  if (!reached) {
    std::ostringstream c;
    c << report.after.hex.condition_max << " (target " << par.target_condition_number << "), boundary to the input "
      << "interface max " << report.max_boundary_distance << " h (target " << par.target_boundary_distance << "), mean "
      << report.mean_boundary_distance << " h (target " << par.target_mean_boundary_distance << ")";
    if (smoothing_applies)
      c << ", boundary dihedral angle " << report.boundary_dihedral_before << " -> " << report.boundary_dihedral_after
        << " deg (target: " << par.target_smoothing << " times smoother, a voxel staircase)";
    report.status = Status::target_not_reached;
    report.message = "target not reached: worst hex corner " + std::to_string(report.after.hex.min) + " (target " +
                     std::to_string(par.target_scaled_jacobian) + "), " + std::to_string(report.after.hex.negative) +
                     " negative hex corners, " + std::to_string(report.after.quad.negative) +
                     " negative quad corners, largest volume change " + std::to_string(100 * report.max_volume_change) +
                     " % (target " + std::to_string(100 * target_volume) + " %), largest condition number " + c.str();
  }
  return finish();
}

} // namespace

Improve_report improve_segmented_hex_mesh(Segmented_hex_mesh& mesh, Boundary_data& boundary,
                                          const Improve_parameters& par) {
  if (!(par.fallback_volume_change >= 0 && par.fallback_volume_change <= 1)) {
    Improve_report r;
    r.status = Status::invalid_input;
    r.message = "improve: fallback_volume_change must be in [0, 1]";
    return r;
  }
  const bool may_fall_back = par.fallback && (par.fair_curves || par.fair_surfaces);
  Hex_mesh_data input;
  auto fairs = [](const Improve_parameters& q) { return q.fair_curves || q.fair_surfaces; };
  Improve_report first = improve_once(mesh, boundary, par, may_fall_back ? &input : nullptr, fairs(par));
  const double volume_limit = par.fallback_volume_change;
  auto refused = [](const Improve_report& r) { return r.status == Status::solver_failed; };
  // The corner targets: the worst hex corner, no negative hex or quad corner.
  const double sj_target = par.target_scaled_jacobian;
  auto corners_met = [sj_target](const Mesh_statistics& s) {
    return s.hex.min >= sj_target && s.hex.negative == 0 && s.quad.negative == 0;
  };
  // An input that met the corner targets must still meet them without a
  // lower worst hex corner, unless the fairing made its interfaces smoother
  // (a voxel staircase has perfect cubes: smoothing it must cost corner
  // quality; an already smooth boundary has nothing to gain).
  const bool input_met = first.status != Status::invalid_input && corners_met(first.before);
  // strict: an input that met the corner targets must not lose worst-corner
  // quality either; lenient (for a fallback when no run is strictly
  // acceptable): meeting the targets is enough.
  // `faired`: the run faired the boundary. Without fairing a lower mean
  // dihedral angle is no smoothing, only more flat quads in the mean (the
  // curve pillowing's): on automesh's sparse.inp the run without fairing
  // went from 54.0 to 3.0 degrees with every quad where it was, and was
  // taken over the untouched input (worst hex corner 0.10 instead of 1).
  auto smoother = [](const Improve_report& r, bool faired) {
    return faired && r.boundary_dihedral_area_weighted_after < 0.9 * r.boundary_dihedral_area_weighted_before;
  };
  // A valid input (no inverted hex corner) that misses the targets, as a
  // voxel grid with voids whose only flaw is boundary-quad corners at
  // non-manifold vertices (perfect cubes, -0.577): a result is worse than
  // it when its worst hex corner fell below the input's and the target (by
  // more than 1e-6), with no fewer negative hex and quad corners and no
  // smoother boundary. Such results were handed back: on 8 of 30 hashed
  // 5^3 grids a worst hex corner 1 -> 0.00-0.02 with the same negative quad
  // corners (tutorial 7).
  const bool input_valid = first.status != Status::invalid_input && first.before.hex.negative == 0;
  auto worse_than_input = [&](const Improve_report& r, bool faired) {
    return input_valid && !input_met && !smoother(r, faired) && negatives(r.after) >= negatives(r.before) &&
           r.after.hex.min < std::min(r.before.hex.min, sj_target) - 1e-6;
  };
  auto acceptable = [&](const Improve_report& r, bool faired, bool strict = true) {
    if (!(r.status == Status::success || r.status == Status::target_not_reached) || r.max_volume_change > volume_limit)
      return false;
    if (!input_met) return !worse_than_input(r, faired);
    return (corners_met(r.after) && (!strict || r.after.hex.min >= r.before.hex.min)) || smoother(r, faired);
  };
  if (!may_fall_back || first.status == Status::invalid_input || acceptable(first, fairs(par))) return first;
  // The mesh holds the input (refused) or the run's result (volume target
  // missed); the fallbacks run on copies of the input.
  std::ostringstream why;
  if (refused(first)) why << first.message;
  else if (worse_than_input(first, fairs(par)))
    why << "the input has no inverted hex corner, its result a lower worst hex corner (" << first.before.hex.min
        << " -> " << first.after.hex.min << "), no fewer negative hex and quad corners (" << negatives(first.before)
        << " -> " << negatives(first.after) << ") and a boundary that is not smoother (mean dihedral angle "
        << first.boundary_dihedral_area_weighted_before << " -> " << first.boundary_dihedral_area_weighted_after
        << " deg, area-weighted)";
  else if (first.max_volume_change > volume_limit)
    why << "largest volume change " << 100 * first.max_volume_change << " % (fallback above " << 100 * volume_limit
        << " %)";
  else
    why << "the input met the corner targets, its result " << (corners_met(first.after) ? "meets them with a lower worst hex corner" : "misses them")
        << " (worst hex corner " << first.before.hex.min << " -> " << first.after.hex.min
        << ", negative quad corners " << first.before.quad.negative << " -> " << first.after.quad.negative
        << ") and its boundary is not smoother (mean dihedral angle " << first.boundary_dihedral_area_weighted_before
        << " -> " << first.boundary_dihedral_area_weighted_after << " deg, area-weighted)";
  Improve_parameters p = par;
  p.fallback = false;
  std::vector<std::pair<std::string, Improve_parameters>> tries;
  if (par.fairing.interior_follow_every > 0 && par.fairing_hex_guard && first.status != Status::invalid_input &&
      first.before.hex.negative == 0) {  // the run as asked had the interior follow the fairing
    // First the fairing whose interior stays put (the guard then holds the
    // boundary closer to the input).
    p.fairing.interior_follow_every = 0;
    tries.emplace_back("without the interior following the fairing", p);
  }
  p.fair_curves = p.fair_surfaces = false;
  tries.emplace_back("without fairing", p);
  if (par.pillow) {
    p.pillow = false;
    tries.emplace_back("without fairing and pillowing", p);
  }
  double seconds = first.seconds;
  Improve_report chosen;
  Segmented_hex_mesh chosen_mesh;
  Boundary_data chosen_boundary;
  bool have = false;
  for (auto& t : tries) {
    Segmented_hex_mesh m;
    if (!build_segmented_hex_mesh(input, m).ok()) break;  // it was built once: cannot happen
    Boundary_data b;
    Improve_report r = improve_once(m, b, t.second, nullptr, fairs(par));
    seconds += r.seconds;
    const bool faired = fairs(t.second);
    // A fallback worse than a valid input is never taken, not even when
    // the run as asked was refused: the last one (the optimiser alone) is
    // at least the input there.
    const bool take = !worse_than_input(r, faired) &&
                      (acceptable(r, faired) || (!have && (refused(first) || acceptable(r, faired, false)) &&
                                                 !refused(r) && r.status != Status::invalid_input));
    if (take) {
      r.fallback = t.first;
      r.fallback_reason = why.str();
      chosen = std::move(r);
      chosen_mesh.swap(m);
      chosen_boundary = std::move(b);
      have = true;
      if (acceptable(chosen, faired)) break;
    }
  }
  if (!have) {
    first.seconds = seconds;
    return first;
  }
  mesh.swap(chosen_mesh);
  boundary = std::move(chosen_boundary);
  chosen.message = "fallback " + chosen.fallback + " (the run as asked was not used: " + chosen.fallback_reason + ")" +
                   (chosen.message.empty() ? "" : "; " + chosen.message);
  chosen.seconds = seconds;
  return chosen;
}

} // namespace hexflow
