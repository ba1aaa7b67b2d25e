// hexflow improve IN -o OUT, and hexflow demo [DIR]: the whole pipeline.

#include "cli.h"

#include <hexflow/IO/read_segmentation.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/improve_segmented_hex_mesh.h>
#include <hexflow/internal/json_writer.h>
#include <hexflow/quality.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace hexflow {
namespace cli {
namespace {

namespace fs = std::filesystem;

/// Stage names on stderr, with the time since the start, when stderr is a
/// terminal and --quiet is not given.
struct Progress {
  bool on;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  explicit Progress(bool enabled) : on(enabled && ::isatty(2)) {}
  void operator()(const std::string& stage) const {
    if (!on) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\r[%7.1f s] %-24s", s, stage.c_str());
    std::fflush(stderr);
  }
  void done() const { if (on) std::fprintf(stderr, "\r%50s\r", ""); }
};

Surface_flow parse_flow(const std::string& s) {
  if (s == "sdf") return Surface_flow::sdf;
  if (s == "mcf") return Surface_flow::mcf;
  if (s == "amcf") return Surface_flow::amcf;
  if (s == "wf") return Surface_flow::wf;
  throw Usage_error("--flow must be sdf, mcf, amcf or wf");
}

const std::vector<std::string>& improve_valued() {
  static std::vector<std::string> v = [] {
    std::vector<std::string> o = load_valued_options();
    for (const char* x : {"-o", "--report", "--flow", "--target-sj", "--target-cond", "--target-distance", "--target-mean-distance", "--target-smoothing", "--steps", "--optimization-rounds", "--later-round-flow-rings", "--curve-retries", "--block-lps", "--junction-radius", "--kink-radius", "--release-radius", "--doublet-angle", "--min-offset-fraction", "--fairing-rounds", "--extra-fairing-rounds", "--fairing-round-steps", "--fairing-round-max-distance", "--fairing-round-smoothing-floor", "--fairing-round-revert-fraction", "--polish-passes", "--polish-block-rings", "--interior-follow-every", "--plot", "--downsample", "--dtype", "--array", "--gmsh-version"})
      o.push_back(x);
    for (const auto& x : curve_pillowing_valued_options()) o.push_back(x);
    return o;
  }();
  return v;
}
const std::vector<std::string>& improve_flags() {
  static std::vector<std::string> v = [] {
    std::vector<std::string> o = load_flag_options();
    for (const char* x : {"--no-pillow", "--no-pillow-curves", "--no-fair-curves", "--no-fair-surfaces", "--no-untangle", "--no-optimize",
                          "--no-threshold", "--no-restore-volumes", "--no-fairing-guard", "--pillow-curves-first", "--no-fallback", "--no-polish", "--no-block-slides", "--no-block-slides-in-rounds", "--no-condition-moves", "--quiet", "--binary"})
      o.push_back(x);
    for (const auto& x : curve_pillowing_flag_options()) o.push_back(x);
    return o;
  }();
  return v;
}

Improve_parameters parameters_from(const Arguments& args) {
  Improve_parameters p;
  p.decomposition.split_box_sides = !args.has("--no-box-sides");
  p.decomposition.feature_angle = args.number("--feature-angle", 0);
  p.pillowing.decomposition = p.decomposition;
  p.curve_pillowing.decomposition = p.decomposition;  // the fairing rounds fair on its decomposition
  p.pillow = !args.has("--no-pillow");
  p.pillow_curves = !args.has("--no-pillow-curves");
  curve_pillowing_options(args, p.curve_pillowing);
  p.fair_curves = !args.has("--no-fair-curves");
  p.fair_surfaces = !args.has("--no-fair-surfaces");
  p.untangle = !args.has("--no-untangle");
  p.optimize = !args.has("--no-optimize");
  p.threshold = !args.has("--no-threshold");
  p.restore_volumes = !args.has("--no-restore-volumes");
  p.fallback = !args.has("--no-fallback");
  p.polish = !args.has("--no-polish");
  p.polish_passes = static_cast<int>(args.integer("--polish-passes", p.polish_passes));
  if (p.polish_passes < 1 || p.polish_passes > 100) throw Usage_error("--polish-passes must be in [1, 100]");
  p.polish_cluster_rings = static_cast<int>(args.integer("--polish-block-rings", p.polish_cluster_rings));
  if (p.polish_cluster_rings < 0 || p.polish_cluster_rings > 3) throw Usage_error("--polish-block-rings must be in [0, 3]");
  if (args.has("--no-block-slides")) p.optimization.threshold_pass.cluster_sliding = false;
  if (args.has("--no-block-slides-in-rounds")) p.block_slides_in_rounds = false;
  p.fairing_hex_guard = !args.has("--no-fairing-guard");
  p.pillow_curves_first = args.has("--pillow-curves-first");
  p.optimization_rounds = static_cast<int>(args.integer("--optimization-rounds", p.optimization_rounds));
  if (p.optimization_rounds < 1 || p.optimization_rounds > 100) throw Usage_error("--optimization-rounds must be in [1, 100]");
  p.later_round_flow_rings = static_cast<int>(args.integer("--later-round-flow-rings", p.later_round_flow_rings));
  if (p.later_round_flow_rings < -1 || p.later_round_flow_rings > 100)
    throw Usage_error("--later-round-flow-rings must be in [-1, 100]");
  p.curve_retries = static_cast<int>(args.integer("--curve-retries", p.curve_retries));
  if (p.curve_retries < 0 || p.curve_retries > 100) throw Usage_error("--curve-retries must be in [0, 100]");
  const long block_lps = args.integer("--block-lps", p.optimization.threshold_pass.cluster_lps);
  if (block_lps < 0 || block_lps > 1000000) throw Usage_error("--block-lps must be in [0, 1000000]");
  p.optimization.threshold_pass.cluster_lps = static_cast<int>(block_lps);
  if (args.has("--no-condition-moves")) p.optimization.threshold_pass.condition_sweeps = 0;
  motion_options(args, p.optimization.motion);
  p.pillowing.min_offset_fraction = min_offset_fraction_option(args, p.pillowing.min_offset_fraction);
  p.curve_pillowing.min_offset_fraction = p.pillowing.min_offset_fraction;
  p.fairing_doublet_angle = args.number("--doublet-angle", p.fairing_doublet_angle);
  if (!(p.fairing_doublet_angle >= 90 && p.fairing_doublet_angle <= 180))
    throw Usage_error("--doublet-angle must be in [90, 180] degrees");
  p.fairing_rounds = static_cast<int>(args.integer("--fairing-rounds", p.fairing_rounds));
  if (p.fairing_rounds < 1 || p.fairing_rounds > 100) throw Usage_error("--fairing-rounds must be in [1, 100]");
  p.extra_fairing_rounds = static_cast<int>(args.integer("--extra-fairing-rounds", p.extra_fairing_rounds));
  if (p.extra_fairing_rounds < 0 || p.extra_fairing_rounds > 100)
    throw Usage_error("--extra-fairing-rounds must be in [0, 100]");
  p.fairing_round_steps = static_cast<int>(args.integer("--fairing-round-steps", p.fairing_round_steps));
  if (p.fairing_round_steps < 0) throw Usage_error("--fairing-round-steps must be >= 0");
  p.fairing_round_max_distance = args.number("--fairing-round-max-distance", p.fairing_round_max_distance);
  if (!(p.fairing_round_max_distance >= 0) || !std::isfinite(p.fairing_round_max_distance))
    throw Usage_error("--fairing-round-max-distance must be a number >= 0 (mean edge lengths)");
  p.fairing_round_smoothing_floor = args.number("--fairing-round-smoothing-floor", p.fairing_round_smoothing_floor);
  if (!(p.fairing_round_smoothing_floor >= 0 && p.fairing_round_smoothing_floor <= 1))
    throw Usage_error("--fairing-round-smoothing-floor must be in [0, 1]");
  p.fairing_round_revert_fraction = args.number("--fairing-round-revert-fraction", p.fairing_round_revert_fraction);
  if (!(p.fairing_round_revert_fraction >= 0 && p.fairing_round_revert_fraction <= 1))
    throw Usage_error("--fairing-round-revert-fraction must be in [0, 1]");
  p.fairing.interior_follow_every = static_cast<int>(args.integer("--interior-follow-every", p.fairing.interior_follow_every));
  if (p.fairing.interior_follow_every < 0) throw Usage_error("--interior-follow-every must be >= 0 (0: the interior stays while the boundary is faired)");
  if (args.has("--flow")) p.fairing.smoothing.flow = parse_flow(args.value("--flow"));
  p.fairing.steps = static_cast<int>(args.integer("--steps", p.fairing.steps));
  if (p.fairing.steps < 0) throw Usage_error("--steps must be >= 0");
  p.target_condition_number = args.number("--target-cond", p.target_condition_number);
  if (!(p.target_condition_number >= 1)) throw Usage_error("--target-cond must be >= 1");
  p.target_boundary_distance = args.number("--target-distance", p.target_boundary_distance);
  if (!(p.target_boundary_distance > 0)) throw Usage_error("--target-distance must be > 0 (mean input edge lengths)");
  p.target_mean_boundary_distance = args.number("--target-mean-distance", p.target_mean_boundary_distance);
  if (!(p.target_mean_boundary_distance > 0))
    throw Usage_error("--target-mean-distance must be > 0 (mean input edge lengths)");
  p.target_smoothing = args.number("--target-smoothing", p.target_smoothing);
  if (!(p.target_smoothing >= 1)) throw Usage_error("--target-smoothing must be >= 1 (1: none)");
  p.target_scaled_jacobian = args.number("--target-sj", p.target_scaled_jacobian);
  if (!(p.target_scaled_jacobian > -1 && p.target_scaled_jacobian < 1)) throw Usage_error("--target-sj must be in (-1, 1)");
  return p;
}

void json_stats(internal::Json_writer& j, const Mesh_statistics& s) {
  j.begin_object();
  j.member("vertices", s.vertices);
  j.member("hexes", s.hexes);
  j.member("hex_min_scaled_jacobian", s.hex.min);
  j.member("hex_negative_corners", s.hex.negative);
  j.key("hex_bins").begin_array();
  j.value(s.hex.bins.negative);
  for (std::size_t c : s.hex.bins.counts) j.value(c);
  j.end_array();
  j.member("condition_max", s.hex.condition_max);
  j.member("quad_min_scaled_jacobian", s.quad.min);
  j.member("quad_negative_corners", s.quad.negative);
  j.member("boundary_quads", s.boundary_quads);
  j.end_object();
}

std::string report_json(const std::string& input, const Improve_report& r) {
  internal::Json_writer j;
  j.begin_object();
  j.member("input", input);
  j.member("status", to_string(r.status));
  j.member("message", r.message);
  j.member("fallback", r.fallback);
  j.member("fallback_reason", r.fallback_reason);
  j.member("fairing_round_reverted_to", r.fairing_round_reverted_to);
  j.member("seconds", r.seconds);
  j.key("stages").begin_array();
  for (const Stage_report& s : r.stages) {
    j.begin_object();
    j.member("name", s.name);
    j.member("ran", s.ran);
    j.member("status", to_string(s.status));
    j.member("message", s.message);
    j.member("seconds", s.seconds);
    j.member("hexes", s.hexes_after);
    j.member("min_scaled_jacobian", s.min_scaled_jacobian_after);
    j.member("negative_corners", s.negative_corners_after);
    j.member("max_volume_change", s.max_volume_change_after);
    j.end_object();
  }
  j.end_array();
  j.key("before");
  json_stats(j, r.before);
  j.key("after");
  json_stats(j, r.after);
  j.key("guarantees").begin_object();
  j.member("same_materials", r.same_materials);
  j.member("same_components", r.same_components);
  j.member("conforming", r.conforming);
  j.member("no_more_negative_corners", r.no_more_negative_corners);
  j.member("max_volume_change", r.max_volume_change);
  j.member("max_boundary_move_h", r.max_boundary_move);
  j.member("mean_boundary_move_h", r.mean_boundary_move);
  j.member("max_distance_to_input_interface_h", r.max_boundary_distance);
  j.member("mean_distance_to_input_interface_h", r.mean_boundary_distance);
  j.member("staircase_input", r.staircase_input);
  j.member("interface_dihedral_before_deg", r.interface_dihedral_before);
  j.member("interface_dihedral_after_deg", r.interface_dihedral_after);
  j.member("boundary_dihedral_before_deg", r.boundary_dihedral_before);
  j.member("boundary_dihedral_after_deg", r.boundary_dihedral_after);
  j.member("boundary_dihedral_area_weighted_before_deg", r.boundary_dihedral_area_weighted_before);
  j.member("boundary_dihedral_area_weighted_after_deg", r.boundary_dihedral_area_weighted_after);
  j.end_object();
  j.end_object();
  return j.str();
}

/// The paper's Table 3 layout, one row before and one after.
std::string comparison(const Improve_report& r) {
  std::ostringstream o;
  o << std::fixed;
  o << "                     vertices    hexes    worst     best  negative   0.0-0.2   0.2-0.6   0.6-1.0  cond max\n";
  auto row = [&](const char* name, const Mesh_statistics& s) {
    o << std::left << std::setw(18) << name << std::right << std::setw(11) << s.vertices << std::setw(9) << s.hexes
      << std::setprecision(4) << std::setw(9) << s.hex.min << std::setw(9) << s.hex.max << std::setw(10)
      << s.hex.bins.negative;
    for (std::size_t c : s.hex.bins.counts) o << std::setw(10) << c;
    std::ostringstream c;
    if (s.hex.condition_max < 1e6) c << std::fixed << std::setprecision(1) << s.hex.condition_max;
    else c << std::scientific << std::setprecision(1) << s.hex.condition_max;
    o << std::setw(10) << c.str() << "\n";
  };
  row("original", r.before);
  row("improved", r.after);
  o << std::setprecision(4) << "boundary quads: worst corner " << r.before.quad.min << " -> " << r.after.quad.min
    << ", negative " << r.before.quad.negative << " -> " << r.after.quad.negative << "\n";
  o << "stages:";
  for (const Stage_report& s : r.stages)
    if (s.ran)
      o << "\n  " << std::left << std::setw(18) << s.name << std::right << std::setprecision(1) << std::setw(7) << s.seconds
        << " s   worst " << std::setprecision(4) << std::setw(7) << s.min_scaled_jacobian_after << "   negative "
        << std::setw(6) << s.negative_corners_after << "   volume change " << std::setprecision(3)
        << 100 * s.max_volume_change_after << " %";
  o << "\nmaterials " << (r.same_materials ? "kept" : "CHANGED") << ", components " << (r.same_components ? "kept" : "CHANGED")
    << ", largest volume change " << std::setprecision(3) << 100 * r.max_volume_change << " %\n"
    << "boundary vertices to the input interface: max " << r.max_boundary_distance << " h, mean "
    << r.mean_boundary_distance << " h (h: mean input edge); interface dihedral angle "
    << std::setprecision(1) << r.interface_dihedral_before << " -> " << r.interface_dihedral_after << " deg\n";
  o << "status: " << to_string(r.status) << (r.message.empty() ? "" : " (" + r.message + ")") << "\n";
  return o.str();
}

/// SVG histogram of the corner scaled Jacobians before and after.
void write_histogram_svg(const std::string& path, const Hex_mesh_data& before, const Hex_mesh_data& after) {
  const int bins = 40;
  auto histogram = [&](const Hex_mesh_data& d) {
    std::vector<double> h(bins, 0);
    double n = 0;
    for (const Hex_corners& c : hex_corner_metrics(d))
      for (double s : c.scaled_jacobian) {
        const int b = std::min(bins - 1, std::max(0, static_cast<int>((s + 1) / 2 * bins)));
        h[static_cast<std::size_t>(b)] += 1;
        n += 1;
      }
    for (double& x : h) x = n > 0 ? x / n : 0;
    return h;
  };
  const auto h0 = histogram(before), h1 = histogram(after);
  double top = 1e-9;
  for (double x : h0) top = std::max(top, x);
  for (double x : h1) top = std::max(top, x);
  const double W = 640, H = 320, L = 50, B = 40, w = (W - L - 10) / bins;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif' font-size='12'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n";
  for (int b = 0; b < bins; ++b) {
    const double x = L + b * w;
    const double y0 = (H - B) * (1 - h0[static_cast<std::size_t>(b)] / top), y1 = (H - B) * (1 - h1[static_cast<std::size_t>(b)] / top);
    s << "<rect x='" << x << "' y='" << y0 << "' width='" << w * 0.45 << "' height='" << (H - B - y0)
      << "' fill='#d62728'/>\n<rect x='" << x + w * 0.5 << "' y='" << y1 << "' width='" << w * 0.45 << "' height='"
      << (H - B - y1) << "' fill='#1f77b4'/>\n";
  }
  for (double t : {-1.0, -0.5, 0.0, 0.5, 1.0})
    s << "<text x='" << L + (t + 1) / 2 * bins * w - 8 << "' y='" << H - B + 16 << "'>" << t << "</text>\n";
  s << "<text x='" << L << "' y='" << H - 5 << "'>corner scaled Jacobian (fraction of corners per bin; red: original, blue: improved)</text>\n</svg>\n";
  write_text_file(path, s.str());
}

/// The boundary's total area and enclosed volume during fairing, each relative
/// to its value before the first step (in %), and the largest change of one
/// material's volume (in %), against the step (Fig. 10-like).
std::string fairing_curves_svg(const Improve_report& r) {
  const double W = 800, H = 420, L = 80, R = 260, T = 40, B = 55;
  struct Series { const char* name; const char* colour; std::vector<double> y; };
  std::vector<Series> series = {{"area", "#1f77b4", {}},
                                 {"enclosed volume (all materials)", "#d62728", {}},
                                 {"largest material volume change", "#2ca02c", {}}};
  const std::vector<double>* h[3] = {&r.fairing_area_history, &r.fairing_volume_history,
                                     &r.fairing_material_volume_change_history};
  double lo = 0, hi = 0;
  std::size_t steps = 1;
  for (int k = 0; k < 3; ++k) {
    const std::vector<double>& v = *h[k];
    for (double x : v) {
      // the third series is a relative change already
      const double y = k == 2 ? 100 * x : v.front() != 0 ? 100 * (x - v.front()) / std::fabs(v.front()) : 0;
      series[static_cast<std::size_t>(k)].y.push_back(y);
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    if (v.size() > 1) steps = std::max(steps, v.size() - 1);
  }
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  const double pw = W - L - R, ph = H - T - B;
  auto X = [&](double i) { return L + pw * i / static_cast<double>(steps); };
  auto Y = [&](double y) { return T + ph * (1 - (y - lo) / (hi - lo)); };
  auto nice = [](double range) {
    const double raw = range / 5, mag = std::pow(10.0, std::floor(std::log10(raw))), f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
  };
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  o << "<text x='" << L + pw / 2 << "' y='22' text-anchor='middle' font-size='14'>Boundary area and enclosed volume "
       "during fairing (change from the start, %)</text>\n";
  o << "<rect x='" << L << "' y='" << T << "' width='" << pw << "' height='" << ph << "' fill='none' stroke='#444'/>\n";
  const double sx = nice(static_cast<double>(steps));
  for (double i = 0; i <= static_cast<double>(steps) + 1e-9; i += sx)
    o << "<text x='" << X(i) << "' y='" << T + ph + 18 << "' text-anchor='middle'>" << i << "</text>\n";
  const double sy = nice(hi - lo);
  for (double y = std::ceil(lo / sy) * sy; y <= hi; y += sy)
    o << "<line x1='" << L << "' y1='" << Y(y) << "' x2='" << L + pw << "' y2='" << Y(y) << "' stroke='#ddd'/><text x='"
      << L - 6 << "' y='" << Y(y) + 4 << "' text-anchor='end'>" << (std::fabs(y) < 1e-12 ? 0.0 : y) << "</text>\n";
  o << "<text x='" << L + pw / 2 << "' y='" << H - 12 << "' text-anchor='middle'>flow step</text>\n";
  // Where each kept fairing round starts (after the optimiser and the volume restoration).
  for (std::size_t k = 0; k < r.fairing_round_starts.size(); ++k) {
    const double x = X(static_cast<double>(r.fairing_round_starts[k]));
    o << "<line x1='" << x << "' y1='" << T << "' x2='" << x << "' y2='" << T + ph
      << "' stroke='#888' stroke-dasharray='4,3'/><text x='" << x + 3 << "' y='" << T + 12 + 14 * static_cast<double>(k % 2)
      << "' font-size='10' fill='#555'>round " << k + 2 << "</text>\n";
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    o << "<polyline fill='none' stroke='" << series[k].colour << "' stroke-width='1.8' points='";
    for (std::size_t i = 0; i < series[k].y.size(); ++i) o << X(static_cast<double>(i)) << "," << Y(series[k].y[i]) << " ";
    const double ly = T + 20 + 20 * static_cast<double>(k);
    o << "'/>\n<line x1='" << L + pw + 12 << "' y1='" << ly << "' x2='" << L + pw + 40 << "' y2='" << ly
      << "' stroke='" << series[k].colour << "' stroke-width='2'/><text x='" << L + pw + 46 << "' y='" << ly + 4
      << "'>" << series[k].name << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

int run_pipeline(std::unique_ptr<Loaded_mesh> m, const Arguments& args, const std::string& out_mesh,
                 const std::string& report_path, const std::string& plot_dir) {
  Improve_parameters p = parameters_from(args);
  Progress progress(!args.has("--quiet"));
  p.on_stage = [&](const std::string& s) { progress(s); };
  const Hex_mesh_data before = m->data;
  const Improve_report r = improve_segmented_hex_mesh(m->mesh, m->boundary, p);
  progress.done();
  std::cout << m->name << "\n" << comparison(r);
  if (r.status == Status::invalid_input || r.status == Status::solver_failed) throw Bad_input(r.message);
  const Hex_mesh_data after = to_hex_mesh_data(m->mesh);
  const IO_report w = write_hex_mesh(out_mesh, after, write_options(args));
  if (!w.ok()) throw Bad_input(w.message);
  std::cout << "-> " << out_mesh << "\n";
  if (!report_path.empty()) {
    write_text_file(report_path, report_json(m->name, r) + "\n");
  }
  if (!plot_dir.empty()) {
    fs::create_directories(plot_dir);
    write_histogram_svg((fs::path(plot_dir) / "scaled_jacobian_histogram.svg").string(), before, after);
    if (!r.fairing_area_history.empty()) {
      const std::string path = (fs::path(plot_dir) / "fairing_area_volume.svg").string();
      write_text_file(path, fairing_curves_svg(r));
    }
  }
  return r.status == Status::success ? exit_ok : exit_target_missed;
}

int run_improve(int argc, char** argv) {
  Multi multi;
  std::vector<char*> rest = extract_multi(argc, argv, multi);
  Arguments args(static_cast<int>(rest.size()), rest.data(), 2, improve_valued(), improve_flags());
  if (args.positional().size() != 1) throw Usage_error("improve takes one mesh or segmentation file");
  if (!args.has("-o")) throw Usage_error("improve needs an output file: -o OUT");
  const std::string in = args.positional()[0];
  // A segmentation is meshed first (one hex per voxel), then improved.
  auto m = is_segmentation_file(in) ? load_arrays(segmentation_to_mesh_data(in, multi, args, &std::cout), in, args)
                                    : load_mesh(in, args);
  for (const auto& w : m->warnings) std::cerr << "warning: " << w << "\n";
  return run_pipeline(std::move(m), args, args.value("-o"), args.value("--report"), args.value("--plot"));
}

int run_demo(int argc, char** argv) {
  Arguments args(argc, argv, 2, improve_valued(), improve_flags());
  if (args.positional().size() > 1) throw Usage_error("demo takes at most one folder");
  const fs::path dir = args.positional().empty() ? fs::path("hexflow-demo") : fs::path(args.positional()[0]);
  (void)parameters_from(args);  // bad values are usage errors before anything is written
  fs::create_directories(dir);
  std::vector<Point_3d> seeds;
  Hex_mesh_data input = make_snapped_polycrystal(31, 52, 1, 0.05, 0.75, &seeds);
  const IO_report w = write_hex_mesh((dir / "input.vtk").string(), input);
  if (!w.ok()) throw Bad_input(w.message);
  {
    internal::Json_writer j;  // the true grain boundaries, for hexeval.py truth
    j.begin_object();
    j.member("kind", "voronoi");
    j.key("seeds").begin_array();
    for (const Point_3d& s : seeds) { j.begin_array(); for (double c : s) j.value(c); j.end_array(); }
    j.end_array();
    j.end_object();
    write_text_file((dir / "truth.json").string(), j.str() + "\n");
  }
  std::cout << "demo: a 52-grain Voronoi polycrystal on a 31^3 grid, interface vertices snapped onto the true grain\n"
               "boundaries with noise 0.05 (like the paper's octree meshes) -> "
            << (dir / "input.vtk").string() << "\n";
  auto m = load_arrays(std::move(input), (dir / "input.vtk").string(), args);
  const int rc = run_pipeline(std::move(m), args, (dir / "output.vtk").string(), (dir / "report.json").string(),
                              (dir / "plots").string());
  // The demo shows the method: once its files are written it exits 0, and
  // the status line above says whether the targets were reached (`improve`
  // exits 3 when they are not).
  std::cout << "files: " << dir.string() << "/{input.vtk, output.vtk, report.json, truth.json, plots/}\n";
  return rc == exit_target_missed ? exit_ok : rc;
}

const Register improve_registered({"improve", run_improve,
    "  improve MESH -o OUT               the whole method: pillow, fair curves and surfaces (SDF), untangle,\n"
    "                                   optimise, lift corners to --target-sj 0.2 (targets also: condition\n"
    "                                   numbers <= --target-cond 100, boundary within --target-distance 1\n"
    "                                   and on average --target-mean-distance 0.3 mean edges of the input\n"
    "                                   interface, a voxel staircase --target-smoothing 3 times smoother);\n"
    "                                   [--flow sdf|mcf|amcf|wf]\n"
    "                                   [--steps 400] [--no-pillow] [--no-pillow-curves] [--no-fair-curves]\n"
    "                                   [--no-fair-surfaces] [--no-fairing-guard] [--pillow-curves-first]\n"
    "                                   [--no-restore-volumes] [--optimization-rounds 2]\n"
    "                                   [--later-round-flow-rings 2] (rounds 2+: the global flow within that many\n"
    "                                   rings of the corners below the target, -1: everywhere) [--fairing-rounds 4]\n"
    "                                   [--extra-fairing-rounds 2] (more while inverted corners are left and fall)\n"
    "                                   [--fairing-round-steps 25] [--fairing-round-max-distance 1]\n"
    "                                   [--fairing-round-smoothing-floor 0.25] [--fairing-round-revert-fraction 0.5]\n"
    "                                   (an earlier round's mesh when the last's worst corner is below that\n"
    "                                   fraction of its, 0: never) [--no-polish] (no last optimisation of a\n"
    "                                   result that misses the corner targets) [--polish-passes 4] (its passes\n"
    "                                   at most: the threshold pass alone, then with the global flow, ...)\n"
    "                                   [--polish-block-rings 1] (its block moves: the vertices of the hexes\n"
    "                                   within that many rings of a low hex, 0: the hex's own)\n"
    "                                   [--interior-follow-every 10] [--doublet-angle 150] (valid inputs: the\n"
    "                                   fairing opens no doublet corner wider, 180: off)\n"
    "                                   [--min-offset-fraction 0.125] (pillow copies stay that far out, 0: no floor)\n"
    "                                   [--no-fallback] [--min-slide-entry 0.01] [--small-angle 60]\n"
    "                                   [--flat-angle 170] [--no-off-diagonal-slides] [--curve-retries 3]\n"
    "                                   (curve pillowing)\n"
    "                                   [--no-untangle] [--no-optimize] [--no-threshold] [--block-lps 400]\n"
    "                                   (block moves of the threshold pass, 0: none) [--no-block-slides]\n"
    "                                   (block moves of interior vertices only; by default the hex's boundary\n"
    "                                   vertices slide with them where those alone stop)\n"
    "                                   [--no-block-slides-in-rounds] (such slides in the polish only)\n"
    "                                   [--junction-radius 0.3]\n"
    "                                   (fixed vertices move within it, 0: never) [--kink-radius 0.3]\n"
    "                                   (curve vertices at flat quad doublets move that far off their curve,\n"
    "                                   0: never) [--release-radius 0.3] (interface vertices with a hex\n"
    "                                   corner below 0.2 move that far off their patch, 0: never)\n"
    "                                   [--no-condition-moves] (no moves lowering the condition numbers\n"
    "                                   above --target-cond) [--report r.json]\n"
    "                                   [--plot DIR] [--quiet]; exit 3 when the target is not reached.\n"
    "                                   MESH may be a segmentation (options of `mesh`)\n",
    40});
const Register demo_registered({"demo", run_demo,
    "  demo [DIR]                        the embedded default: a 52-grain snapped polycrystal (31^3) through\n"
    "                                   the pipeline; input, output, report and plots in DIR (hexflow-demo);\n"
    "                                   exit 0 once written, the status line tells whether targets were met\n",
    5});

} // namespace
} // namespace cli
} // namespace hexflow
