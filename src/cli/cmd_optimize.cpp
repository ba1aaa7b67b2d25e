// hexflow optimize IN -o OUT: the interior optimisation alone (untangle,
// global optimisation, threshold pass), boundary vertices sliding on their
// patch or curve unless --fix-boundary. Table 3 before and after.

#include "cli.h"

#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/optimize_hex_mesh.h>
#include <hexflow/statistics.h>

#include <cstdio>
#include <iostream>

namespace hexflow {
namespace cli {

namespace {

std::string row(const char* name, const Mesh_statistics& s) {
  const Jacobian_statistics& h = s.hex;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-8s %9zu %9zu %9.4f %9.4f %9zu %9zu %9zu %9zu %9.4f %9.4g %9.4f %9zu\n", name,
                s.vertices, s.hexes, h.min, h.max, h.negative, h.bins.counts.size() > 0 ? h.bins.counts[0] : 0,
                h.bins.counts.size() > 1 ? h.bins.counts[1] : 0, h.bins.counts.size() > 2 ? h.bins.counts[2] : 0,
                h.condition_min, h.condition_max, s.quad.min, s.quad.negative);
  return buf;
}

int run_optimize(int argc, char** argv) {
  std::vector<std::string> valued = load_valued_options();
  for (const char* o : {"-o", "--target-sj", "--report", "--min-quad-sj", "--min-edge-fraction", "--volume-tolerance", "--laplacian-passes", "--quad-threshold", "--block-lps", "--target-cond", "--junction-radius", "--kink-radius", "--release-radius", "--gmsh-version"}) valued.push_back(o);
  std::vector<std::string> flags = load_flag_options();
  for (const char* f : {"--no-untangle", "--no-optimize", "--no-threshold", "--no-block-slides", "--fix-boundary", "--binary"}) flags.push_back(f);
  Arguments args(argc, argv, 2, valued, flags);
  if (args.positional().size() != 1) throw Usage_error("optimize takes one mesh file");
  if (!args.has("-o")) throw Usage_error("optimize needs an output file: -o OUT");
  Hex_optimization_parameters p;
  p.target = args.number("--target-sj", p.target);
  if (!(p.target >= -1 && p.target <= 1)) throw Usage_error("--target-sj must be between -1 and 1");
  p.untangle = !args.has("--no-untangle");
  p.optimize = !args.has("--no-optimize");
  p.threshold = !args.has("--no-threshold");
  if (args.has("--fix-boundary")) p.motion.boundary = Boundary_motion::fixed;
  p.motion.min_quad_scaled_jacobian = args.number("--min-quad-sj", p.motion.min_quad_scaled_jacobian);
  p.motion.min_edge_fraction = args.number("--min-edge-fraction", p.motion.min_edge_fraction);
  p.motion.volume_tolerance = args.number("--volume-tolerance", p.motion.volume_tolerance);
  const long passes = args.integer("--laplacian-passes", p.local.laplacian_passes);
  if (passes < 0 || passes > 100000) throw Usage_error("--laplacian-passes must be >= 0");
  p.local.laplacian_passes = static_cast<int>(passes);
  p.threshold_pass.quad_threshold = args.number("--quad-threshold", p.threshold_pass.quad_threshold);
  if (!(p.threshold_pass.quad_threshold >= -1 && p.threshold_pass.quad_threshold <= 1))
    throw Usage_error("--quad-threshold must be between -1 and 1");
  const long block_lps = args.integer("--block-lps", p.threshold_pass.cluster_lps);
  if (block_lps < 0 || block_lps > 1000000) throw Usage_error("--block-lps must be in [0, 1000000]");
  p.threshold_pass.cluster_lps = static_cast<int>(block_lps);
  if (args.has("--no-block-slides")) p.threshold_pass.cluster_sliding = false;
  p.threshold_pass.condition_target = args.number("--target-cond", p.threshold_pass.condition_target);
  if (!(p.threshold_pass.condition_target == 0 || p.threshold_pass.condition_target >= 1))
    throw Usage_error("--target-cond must be 0 (no condition moves) or >= 1");
  motion_options(args, p.motion);

  const IO_options io = write_options(args);  // checked before the work
  std::unique_ptr<Loaded_mesh> m = load_mesh(args.positional()[0], args);
  for (const auto& w : m->warnings) std::cerr << "warning: " << w << "\n";
  const Hex_optimization_report r = optimize_hex_mesh(m->data, m->boundary, p);
  if (r.status == Status::invalid_input) throw Bad_input(m->name + ": " + r.message);

  std::cout << m->name << ": boundary " << to_string(p.motion.boundary) << ", target scaled Jacobian " << p.target
            << "\n\n";
  std::cout << "Hexahedra: scaled Jacobian of the 8 corners (Table 3); boundary quads (Table 2)\n";
  std::cout << "mesh      vertices     hexes     worst      best  negative   0.0-0.2   0.2-0.6   0.6-1.0  "
               "cond min  cond max  quad min  quad neg\n";
  std::cout << row("before", r.before) << row("after", r.after) << "\n";
  for (const auto& s : r.stages)
    std::printf("%-18s %-19s %8.3f s  inverted %zu -> %zu, min SJ %.4f -> %.4f, moves %zu (LPs %zu, block moves %zu, block slides %zu, junction moves %zu, kink moves %zu, release moves %zu, condition moves %zu)\n",
                s.stage.c_str(), to_string(s.status), s.seconds, s.before.non_positive, s.after.non_positive,
                s.before.min_scaled_jacobian, s.after.min_scaled_jacobian, s.moves_accepted, s.lps_solved,
                s.cluster_moves, s.cluster_slides, s.junction_moves, s.kink_moves, s.release_moves, s.condition_moves);
  std::printf("largest material volume change: %.4f %%\n", 100 * r.max_relative_volume_change);
  std::printf("status: %s%s%s\n", to_string(r.status), r.message.empty() ? "" : ": ", r.message.c_str());
  std::fflush(stdout);

  if (args.has("--report")) {
    write_text_file(args.value("--report"), to_json(r) + "\n");
  }
  if (r.status == Status::solver_failed) throw Bad_input(r.message);
  const IO_report w = write_hex_mesh(args.value("-o"), m->data, io);
  if (!w.ok()) throw Bad_input(w.message);
  return r.status == Status::success ? exit_ok : exit_target_missed;
}

const Register registered({"optimize", run_optimize,
    "  optimize IN -o OUT               untangle (LP) + global optimisation + threshold pass of the hexes;\n"
    "                                   boundary vertices slide on their patch/curve [--fix-boundary]\n"
    "                                   [--target-sj 0.2] [--no-untangle] [--no-optimize] [--no-threshold]\n"
    "                                   [--report r.json] [--min-quad-sj 0.2] [--min-edge-fraction 0.1]\n"
    "                                   [--volume-tolerance 0.004] [--laplacian-passes 10]\n"
    "                                   [--quad-threshold 0.2] (boundary-quad corners raised first)\n"
    "                                   [--block-lps 400] (block moves after the thresholds, 0: none)\n"
    "                                   [--no-block-slides] (block moves of interior vertices only; by default\n"
    "                                   the hex's sliding boundary vertices move with them where those alone\n"
    "                                   stop)\n"
    "                                   [--target-cond 100] (corners above it get moves lowering their\n"
    "                                   condition number, 0: none)\n"
    "                                   [--junction-radius 0.3] (fixed vertices move that far, 0: never)\n"
    "                                   [--kink-radius 0.3] (curve vertices at flat quad doublets move that\n"
    "                                   far off their curve, 0: never) [--release-radius 0.3] (interface\n"
    "                                   vertices with a hex corner below 0.2 move that far off their patch,\n"
    "                                   0: never)\n"
    "                                   [--binary];\n"
    "                                   exit 3 when the target is missed (the best mesh is still written)\n",
    40});

} // namespace
} // namespace cli
} // namespace hexflow
