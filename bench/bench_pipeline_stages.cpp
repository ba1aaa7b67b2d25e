// The pipeline's "optimize interior", "pillow curves" and "check" stages alone, on the input
// the pipeline hands them: a snapped Voronoi polycrystal (the demo's input by
// default) decomposed, pillowed, faired with the hex guard and volume-restored
// as improve_segmented_hex_mesh() does with its defaults.
//
//   bench_pipeline_stages [N [GRAINS]] [--cache FILE] [--out FILE] [--mesh-out MESH] [--repeat R] [--threads T]
//                         [--no-curves] [--volume-tolerance T]
//
// --cache FILE: the state before "optimize interior" (points, hexes,
// materials, the boundary decomposition, the input volumes) is read from FILE
// when it exists and written to it otherwise, so that repeated runs skip the
// 20 s of fairing and every run starts from the same input (the fairing code
// changes under other work). --out FILE: the optimised points, raw doubles, to
// compare two builds bit for bit (`cmp`). --mesh-out MESH: the result as a mesh file
// (any format write_hex_mesh() knows), for an independent check. --repeat R: the stages R times (min
// reported). --threads T: at most T threads for the library's parallel loops
// (tbb::global_control; default: all cores). --volume-tolerance T: the
// optimiser's volume guard (Motion_parameters::volume_tolerance) instead of
// the pipeline's.
//
// "pillow curves" is timed in its parts as improve.cpp runs it: the map
// rebuilt from the optimised arrays, pillow_curves() (reusing the
// decomposition), the arrays taken back, the optimiser once more, and the two
// compute_statistics() of its keep rule; the result is kept or dropped by
// that rule. --no-curves skips it.
//
// "check" repeats the pipeline's guarantee work on the result: the rebuilt
// map, its decomposition, compute_statistics(), material volumes,
// interface_distance() and patch_dihedral_angles() before and after.

#include "bench_common.h"

#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/Quad_surface.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/improve_segmented_hex_mesh.h>
#include <hexflow/improve_surface.h>
#include <hexflow/interface_metrics.h>
#include <hexflow/internal/Volume_restorer.h>
#include <hexflow/optimize_hex_mesh.h>
#include <hexflow/pillow.h>
#include <hexflow/pillow_curves.h>
#include <hexflow/quality.h>
#include <hexflow/statistics.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <memory>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace hexflow;

namespace {

struct State {
  Hex_mesh_data input;     // the pipeline's input arrays (for the check's before figures)
  Boundary_data b0;        // its decomposition
  Hex_mesh_data data;      // the arrays before "optimize interior"
  Boundary_data bw;        // their decomposition (from pillowing)
  std::map<int, double> input_volumes;
};

template <class T> void put(std::ofstream& o, const T& x) { o.write(reinterpret_cast<const char*>(&x), sizeof(T)); }
template <class T> void get(std::ifstream& i, T& x) { i.read(reinterpret_cast<char*>(&x), sizeof(T)); }
template <class T> void put_vec(std::ofstream& o, const std::vector<T>& v) {
  put(o, static_cast<std::uint64_t>(v.size()));
  if (!v.empty()) o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T> void get_vec(std::ifstream& i, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(i, n);
  v.resize(n);
  if (n) i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

void put_mesh(std::ofstream& o, const Hex_mesh_data& d) {
  put_vec(o, d.points);
  put_vec(o, d.hexes);
  put_vec(o, d.materials);
}
void get_mesh(std::ifstream& i, Hex_mesh_data& d) {
  get_vec(i, d.points);
  get_vec(i, d.hexes);
  get_vec(i, d.materials);
}
void put_boundary(std::ofstream& o, const Boundary_data& b) {
  put_vec(o, b.quads);
  put_vec(o, b.patches);
  put(o, static_cast<std::uint64_t>(b.curves.size()));
  for (const Curve& c : b.curves) {
    put_vec(o, c.vertices);
    put(o, static_cast<char>(c.closed));
    put_vec(o, c.patches);
  }
  put_vec(o, b.vertex_class);
  put_vec(o, b.vertex_curve);
  put_vec(o, b.vertex_patch);
}
void get_boundary(std::ifstream& i, Boundary_data& b) {
  get_vec(i, b.quads);
  get_vec(i, b.patches);
  std::uint64_t n = 0;
  get(i, n);
  b.curves.resize(n);
  for (Curve& c : b.curves) {
    get_vec(i, c.vertices);
    char closed = 0;
    get(i, closed);
    c.closed = closed != 0;
    get_vec(i, c.patches);
  }
  get_vec(i, b.vertex_class);
  get_vec(i, b.vertex_curve);
  get_vec(i, b.vertex_patch);
}

bool load(const std::string& file, State& s) {
  std::ifstream i(file, std::ios::binary);
  if (!i) return false;
  get_mesh(i, s.input);
  get_boundary(i, s.b0);
  get_mesh(i, s.data);
  get_boundary(i, s.bw);
  std::uint64_t n = 0;
  get(i, n);
  for (std::uint64_t k = 0; k < n; ++k) {
    int m;
    double v;
    get(i, m);
    get(i, v);
    s.input_volumes[m] = v;
  }
  return static_cast<bool>(i);
}

void save(const std::string& file, const State& s) {
  std::ofstream o(file, std::ios::binary);
  put_mesh(o, s.input);
  put_boundary(o, s.b0);
  put_mesh(o, s.data);
  put_boundary(o, s.bw);
  put(o, static_cast<std::uint64_t>(s.input_volumes.size()));
  for (const auto& e : s.input_volumes) {
    put(o, e.first);
    put(o, e.second);
  }
}

// The pipeline's stages before "optimize interior", as improve.cpp runs them
// with the default parameters (hex-guarded fairing).
bool prepare(int n, int grains, State& s) {
  std::vector<Point_3d> seeds;
  Hex_mesh_data gen = make_voronoi_polycrystal(n, grains, 1, &seeds);
  snap_to_voronoi_interfaces(gen, seeds, 0.05, 2, 0.75);
  Segmented_hex_mesh mesh;
  if (!build_segmented_hex_mesh(gen, mesh).ok()) return false;
  const Improve_parameters par;
  if (!decompose_boundary(mesh, s.b0, par.decomposition).ok()) return false;
  s.input = to_hex_mesh_data(mesh);
  s.input_volumes = material_volumes(s.input);
  s.bw = s.b0;
  Pillow_parameters pp = par.pillowing;
  pp.use_given_boundary = true;
  if (!pillow(mesh, s.bw, pp).ok()) return false;
  s.data = to_hex_mesh_data(mesh);
  Quad_surface surface;
  if (!make_quad_surface(s.data, s.bw, surface).ok()) return false;
  Improve_surface_parameters f = par.fairing;
  improve_surface(surface, s.data, f);
  internal::restore_material_volumes(s.data, s.bw, s.input_volumes, par.volume_tolerance);
  return true;
}

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::uint64_t hash_points(const std::vector<Point_3d>& p) {
  std::uint64_t h = 1469598103934665603ull;
  for (const Point_3d& x : p)
    for (double c : x) {
      std::uint64_t b;
      std::memcpy(&b, &c, 8);
      h = (h ^ b) * 1099511628211ull;
    }
  return h;
}

} // namespace

int main(int argc, char** argv) {
  int n = 31, grains = 52, repeat = 1, threads = 0;
  double volume_tolerance = -1;  // --volume-tolerance T: the optimiser's guard (default: the pipeline's)
  bool curves = true;
  std::string cache, out, mesh_out;
  std::vector<int> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cache" && i + 1 < argc) cache = argv[++i];
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--mesh-out" && i + 1 < argc) mesh_out = argv[++i];
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc) threads = std::max(1, std::atoi(argv[++i]));
    else if (a == "--volume-tolerance" && i + 1 < argc) volume_tolerance = std::atof(argv[++i]);
    else if (a == "--no-curves") curves = false;
    else if (a[0] != '-') positional.push_back(std::atoi(argv[i]));
    else { std::fprintf(stderr, "unknown argument %s\n", a.c_str()); return EXIT_FAILURE; }
  }
  if (positional.size() > 0) n = positional[0];
  if (positional.size() > 1) grains = positional[1];

  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  State s;
  if (cache.empty() || !load(cache, s)) {
    std::printf("preparing the input (decompose, pillow, fair, restore volumes): %d^3, %d grains\n", n, grains);
    if (!prepare(n, grains, s)) {
      std::printf("preparation failed\n");
      return EXIT_FAILURE;
    }
    if (!cache.empty()) save(cache, s);
  } else {
    std::printf("input read from %s\n", cache.c_str());
  }
  std::printf("%zu hexes, %zu vertices before optimize interior\n", s.data.hexes.size(), s.data.points.size());

  double best_opt_cpu = 1e300, best_opt_wall = 1e300, best_check_cpu = 1e300, best_check_wall = 1e300;
  double best_curves_cpu = 1e300, best_curves_wall = 1e300;
  Hex_mesh_data result;
  for (int rep = 0; rep < repeat; ++rep) {
    result = s.data;
    const Improve_parameters par;
    Hex_optimization_parameters o = par.optimization;
    o.target = par.target_scaled_jacobian;
    o.motion.reference_volumes = s.input_volumes;
    if (volume_tolerance >= 0) o.motion.volume_tolerance = volume_tolerance;
    double w0 = wall_now(), c0 = cpu_now();
    const Hex_optimization_report orp = optimize_hex_mesh(result, s.bw, o);
    const double ow = wall_now() - w0, oc = cpu_now() - c0;
    best_opt_cpu = std::min(best_opt_cpu, oc);
    best_opt_wall = std::min(best_opt_wall, ow);
    std::printf("optimize interior: %.3f s wall, %.3f s CPU, status %s (statistics %.3f s)\n", ow, oc,
                to_string(orp.status), orp.seconds_statistics);
    for (const Optimization_report& st : orp.stages)
      std::printf("  %-18s %7.3f s  sweeps %4d  LPs %7zu  skipped %7zu  failures %zu  visited %8zu  accepted %8zu  refused %8zu (volume %zu)"
                  "  inverted %zu -> %zu  min %.6f -> %.6f\n",
                  st.stage.c_str(), st.seconds, st.sweeps, st.lps_solved, st.lps_skipped, st.lp_failures, st.vertices_visited,
                  st.moves_accepted, st.moves_refused, st.moves_refused_volume, st.before.non_positive, st.after.non_positive,
                  st.before.min_scaled_jacobian, st.after.min_scaled_jacobian);
    std::printf("  result: inverted %zu, below target %zu, min SJ %.9f, mean SJ %.9f, max |dV| %.6g, points hash %016llx\n",
                orp.corners_after.non_positive, orp.corners_after.below_target, orp.corners_after.min_scaled_jacobian,
                orp.corners_after.mean_scaled_jacobian, orp.max_relative_volume_change,
                static_cast<unsigned long long>(hash_points(result.points)));

    // pillow curves
    Boundary_data bw = s.bw;
    if (curves) {
      w0 = wall_now();
      c0 = cpu_now();
      double t = wall_now();
      const Mesh_statistics before = compute_statistics(result, bw);
      const double t_stats_before = wall_now() - t;
      t = wall_now();
      Segmented_hex_mesh curved;
      if (!build_segmented_hex_mesh(result, curved).ok()) {
        std::printf("pillow curves: the optimised mesh could not be rebuilt\n");
        return EXIT_FAILURE;
      }
      const double t_build = wall_now() - t;
      Pillow_curves_parameters cp = par.curve_pillowing;
      cp.use_given_boundary = true;
      Boundary_data bc = bw;
      t = wall_now();
      const Pillow_curves_report cr = pillow_curves(curved, bc, cp);
      const double t_pillow = wall_now() - t;
      t = wall_now();
      Hex_mesh_data pillowed = to_hex_mesh_data(curved);
      const double t_arrays = wall_now() - t;
      t = wall_now();
      const Hex_optimization_report again = optimize_hex_mesh(pillowed, bc, o);
      const double t_again = wall_now() - t;
      t = wall_now();
      const Mesh_statistics after = compute_statistics(pillowed, bc);
      const double t_stats_after = wall_now() - t;
      const bool kept = cr.ok() && cr.new_hexes > 0 && after.hex.negative <= before.hex.negative &&
                        after.hex.negative + after.quad.negative <= before.hex.negative + before.quad.negative &&
                        after.hex.min >= before.hex.min;
      if (kept) {
        result = std::move(pillowed);
        bw = std::move(bc);
      }
      const double cw = wall_now() - w0, cc = cpu_now() - c0;
      best_curves_cpu = std::min(best_curves_cpu, cc);
      best_curves_wall = std::min(best_curves_wall, cw);
      std::printf("pillow curves: %.3f s wall, %.3f s CPU: statistics before %.3f, build %.3f, pillow_curves %.3f, "
                  "arrays %.3f, optimise again %.3f, statistics after %.3f (wall)\n",
                  cw, cc, t_stats_before, t_build, t_pillow, t_arrays, t_again, t_stats_after);
      for (const Optimization_report& st : again.stages)
        std::printf("  %-18s %7.3f s  sweeps %4d  LPs %7zu  skipped %7zu  accepted %8zu  inverted %zu -> %zu\n",
                    st.stage.c_str(), st.seconds, st.sweeps, st.lps_solved, st.lps_skipped, st.moves_accepted,
                    st.before.non_positive, st.after.non_positive);
      std::printf("  pillow_curves: %zu of %zu patches, %zu small-angle quads left out, %zu hexes on two or more patches "
                  "left out, %zu hexes excluded for the sheet, %zu offsets halved, %zu flat or inverted new corners\n",
                  cr.patches_pillowed, cr.patches, cr.small_angle_quads, cr.unassigned_hexes, cr.excluded_hexes,
                  cr.offset_reductions, cr.new_nonpositive_corners);
      std::printf("  %zu -> %zu quad doublets, %zu hexes inserted; negative hex corners %zu -> %zu, quad %zu -> %zu, "
                  "worst %.6f -> %.6f: %s\n",
                  cr.quad_doublets_before, cr.quad_doublets_after, cr.new_hexes, before.hex.negative, after.hex.negative,
                  before.quad.negative, after.quad.negative, before.hex.min, after.hex.min, kept ? "kept" : "dropped");
    }

    if (!mesh_out.empty() && rep == 0) {
      const IO_report w = write_hex_mesh(mesh_out, result);
      std::printf("result written to %s%s%s\n", mesh_out.c_str(), w.ok() ? "" : ": ", w.message.c_str());
    }

    // check
    w0 = wall_now();
    c0 = cpu_now();
    double t = cpu_now();
    Segmented_hex_mesh rebuilt;
    const bool built = build_segmented_hex_mesh(result, rebuilt).ok();
    std::printf("  check: build %.3f s", cpu_now() - t);
    t = cpu_now();
    Boundary_data br;
    const bool decomposed = built && decompose_boundary(rebuilt, br, par.decomposition).ok();
    std::printf(", decompose %.3f s", cpu_now() - t);
    t = cpu_now();
    const Mesh_statistics st = compute_statistics(result, br);
    std::printf(", statistics %.3f s", cpu_now() - t);
    t = cpu_now();
    const auto v1 = material_volumes(result);
    std::printf(", volumes %.3f s", cpu_now() - t);
    t = cpu_now();
    const Interface_distance_report id = interface_distance(s.input, s.b0, result, br);
    std::printf(", distance %.3f s", cpu_now() - t);
    t = cpu_now();
    const Dihedral_report d0 = patch_dihedral_angles(s.input, s.b0);
    const Dihedral_report d1 = patch_dihedral_angles(result, br);
    std::printf(", dihedral %.3f s\n", cpu_now() - t);
    const double cw = wall_now() - w0, cc = cpu_now() - c0;
    best_check_cpu = std::min(best_check_cpu, cc);
    best_check_wall = std::min(best_check_wall, cw);
    std::printf("check: %.3f s wall, %.3f s CPU (built %d, decomposed %d)\n", cw, cc, built, decomposed);
    std::printf("  hex negative %zu min %.9f mean %.9f; quad negative %zu min %.9f; distance max %.9g mean %.9g;"
                " dihedral patches %zu first %.9g; volumes %zu\n",
                st.hex.negative, st.hex.min, st.hex.mean, st.quad.negative, st.quad.min, id.relative_max, id.relative_mean,
                d1.patch_mean.size(), d1.patch_mean.empty() ? 0.0 : d1.patch_mean[0], v1.size());
    (void)d0;
  }
  std::printf("min over %d: optimize interior %.3f s wall / %.3f s CPU, check %.3f s wall / %.3f s CPU\n", repeat,
              best_opt_wall, best_opt_cpu, best_check_wall, best_check_cpu);
  if (curves)
    std::printf("min over %d: pillow curves %.3f s wall / %.3f s CPU\n", repeat, best_curves_wall, best_curves_cpu);
  if (!out.empty()) {
    std::ofstream o(out, std::ios::binary);
    o.write(reinterpret_cast<const char*>(result.points.data()),
            static_cast<std::streamsize>(result.points.size() * sizeof(Point_3d)));
  }
  return 0;
}
