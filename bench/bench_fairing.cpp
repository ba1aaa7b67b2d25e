// Fairing benchmark (issue 4): a staircase ball of about 100k boundary quads
// made directly from voxels (radius 73), 400 SDF steps regularized every 100
// (Sec. 5.1), the time per step of each flow, the cost of one quadric fit
// (QR against the normal equations, with their accuracy on a sphere), and
// with `--table` the paper's Table 1 on the ball (all four flows, 400 steps
// each) and on a Voronoi polycrystal's boundary, pillowed first as
// `hexflow improve-surface` does (`--no-pillow`: as it is).
// `--flows-only` runs only the per-step timing of the four flows (for
// profiling).
//
//   bench_fairing [RADIUS] [--table] [--poly N GRAINS] [--no-pillow] [--flows-only] [--flow NAME] [--steps N]
//                                                        (defaults 73, off, 40 30, all flows, 20)
// `--flow NAME` (mcf, amcf, sdf, wf) times only that flow in the per-step
// stage (for profiling one flow); `--steps N` times N steps instead of 20.

#include "bench_common.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/discrete_geometry.h>
#include <hexflow/generators.h>
#include <hexflow/improve_surface.h>
#include <hexflow/regularize.h>
#include <hexflow/smooth_surface_patches.h>
#include <hexflow/surface_generators.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <ctime>

using namespace hexflow;

namespace {

/// CPU time of the process: the machine is shared, wall times are inflated.
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// FNV-1a hash of the points' bytes: equal hashes say two runs gave bit-identical positions.
unsigned long long point_hash(const Quad_surface& s) {
  unsigned long long h = 1469598103934665603ull;
  for (const Point_3d& p : s.points) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(p.data());
    for (std::size_t i = 0; i < sizeof(double) * 3; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  return h;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void table(const char* name, const Quad_surface& input, const Improve_surface_parameters& base) {
  std::vector<std::pair<std::string, Surface_statistics>> rows;
  std::printf("\nTable 1 on %s (%zu quads): %d steps, regularized every %d\n", name, input.quads.size(), base.steps,
              base.regularize_every);
  bool first = true;
  for (Surface_flow f : {Surface_flow::mcf, Surface_flow::amcf, Surface_flow::sdf, Surface_flow::wf}) {
    Quad_surface s = input;
    Improve_surface_parameters p = base;
    p.smoothing.flow = f;
    const Fairing_report r = improve_surface(s, p);
    if (first) {
      rows.push_back({"Original", r.before});
      rows.push_back({"Regularized", r.regularized});
      first = false;
    }
    if (!r.ok()) {
      std::printf("%s: %s: %s\n", to_string(f), to_string(r.status), r.message.c_str());
      continue;
    }
    double worst_material = 0;  // largest relative volume change of a material
    for (const auto& kv : r.after.volume_by_material) {
      const double v0 = r.regularized.volume_by_material.at(kv.first);
      worst_material = std::max(worst_material, std::fabs(kv.second - v0) / std::fabs(v0));
    }
    std::printf("%-5s %.1f s (flow %.2f ms/step), largest material volume change %.3f %%\n", to_string(f), r.seconds,
                1e3 * r.seconds_flow / std::max(1, r.flow_steps), 100 * worst_material);
    rows.push_back({to_string(f), r.after});
  }
  std::printf("%s", to_text(rows, 1).c_str());
}

} // namespace

int main(int argc, char** argv) {
  double radius = 73;
  bool with_table = false, pillow = true, flows_only = false, one_flow = false;
  Surface_flow only_flow = Surface_flow::sdf;
  int timed_steps = 20;
  long poly_n = 40;
  int poly_grains = 30;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--table") == 0) with_table = true;
    else if (std::strcmp(argv[i], "--no-pillow") == 0) pillow = false;
    else if (std::strcmp(argv[i], "--flows-only") == 0) flows_only = true;
    else if (std::strcmp(argv[i], "--flow") == 0 && i + 1 < argc) {
      if (!parse_surface_flow(argv[++i], only_flow)) { std::fprintf(stderr, "unknown flow %s\n", argv[i]); return EXIT_FAILURE; }
      one_flow = true;
    }
    else if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc) timed_steps = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--poly") == 0 && i + 2 < argc) { poly_n = std::atol(argv[++i]); poly_grains = std::atoi(argv[++i]); }
    else radius = std::atof(argv[i]);
  }
  hexflow_bench::Stage_timer t;

  t.start();
  const Index n = static_cast<Index>(std::ceil(2 * radius)) + 4;
  const Quad_surface ball = make_voxel_ball_surface(n, radius);
  t.stop("voxel ball surface");
  std::printf("ball radius %g: %zu quads, %zu vertices\n", radius, ball.quads.size(), ball.count(Vertex_class::surface));

  // The run: 400 SDF steps, regularized every 100.
  if (!flows_only) {
    Quad_surface s = ball;
    Improve_surface_parameters p;
    t.start();
    const double c0 = cpu_seconds();
    const Fairing_report r = improve_surface(s, p);
    const double cpu = cpu_seconds() - c0;
    t.stop("improve_surface SDF 400/100");
    std::printf("  CPU %.1f s = %.1f ms per step (all stages)\n", cpu, 1e3 * cpu / std::max(1, r.flow_steps));
    std::printf("  status %s; regularization %.2f s, flow %.2f s = %.1f ms/step, statistics %.2f s; volume %+.3f %%, "
                "worst quad SJ %.4f -> %.4f, negative %zu\n",
                to_string(r.status), r.seconds_regularization, r.seconds_flow, 1e3 * r.seconds_flow / std::max(1, r.flow_steps),
                r.seconds_statistics, 100 * (r.after.volume - r.regularized.volume) / r.regularized.volume,
                r.before.jacobian.min, r.after.jacobian.min, r.after.jacobian.negative);
  }

  // Time per step of each flow (20 steps after the same regularization).
  {
    Quad_surface reg = ball;
    Regularization_parameters rp;
    rp.iterations = 50;
    t.start();
    const Fairing_report rr = regularize_boundary(reg, rp);
    t.stop("regularize 50 iterations");
    std::printf("  %.1f ms/iteration\n", 1e3 * rr.seconds_regularization / 50);
    // The flow step alone: improve_surface() with only the flow (no
    // regularization, no curve step, no history), 20 steps against 0 steps,
    // so that the preparation and the before/after statistics cancel out
    // of the CPU time.
    // Each flow with the flow quad guard (the default) and without it.
    for (bool guard : {true, false})
    for (Surface_flow f : {Surface_flow::mcf, Surface_flow::amcf, Surface_flow::sdf, Surface_flow::wf}) {
      if (one_flow && f != only_flow) continue;
      Improve_surface_parameters p;
      p.smoothing.flow = f;
      p.smoothing.moves.keep_quad_corners_positive = guard;
      p.initial_regularization_iterations = 0;
      p.regularize_every = 0;
      p.fair_curves = false;
      p.record_history = false;
      double cpu[2] = {0, 0}, wall = 0;
      std::size_t certified = 0, moves = 0;
      unsigned long long hash = 0;
      for (int run = 0; run < 2; ++run) {
        Quad_surface s = reg;
        p.steps = run == 0 ? 0 : timed_steps;
        const double c0 = cpu_seconds();
        const Fairing_report r = improve_surface(s, p);
        cpu[run] = cpu_seconds() - c0;
        if (run == 1) {
          wall = r.seconds_flow;
          certified = r.quad_certified_moves;
          moves = r.moves;
          hash = point_hash(s);
        }
      }
      const double per_step = (cpu[1] - cpu[0]) / timed_steps;
      std::printf("  %-5s %-8s %6.1f ms/step wall, %6.1f ms/step CPU (%zu vertices: %.2f us/vertex); quad check skipped "
                  "(certified) for %.1f %% of the moves; points hash %016llx\n",
                  to_string(f), guard ? "guarded" : "unguard", 1e3 * wall / timed_steps, 1e3 * per_step,
                  reg.count(Vertex_class::surface),
                  1e6 * per_step / static_cast<double>(reg.count(Vertex_class::surface)),
                  100.0 * static_cast<double>(certified) / static_cast<double>(std::max<std::size_t>(moves, 1)), hash);
    }
  }

  if (flows_only) return EXIT_SUCCESS;

  // One fit: QR against the normal equations, cost and accuracy (cube sphere, 16 x 16 per face).
  {
    const Quad_surface sphere = make_cube_sphere(64, 1.0);
    for (Quadric_fit_method m : {Quadric_fit_method::qr, Quadric_fit_method::normal_equations})
      for (bool interpolate : {true, false}) {
        Geometry_parameters gp;
        gp.fit_method = m;
        gp.interpolate_vertex = interpolate;
        const double c0 = cpu_seconds();
        const std::vector<Vertex_geometry> g = compute_discrete_geometry(sphere, gp);
        const double sec = cpu_seconds() - c0;
        double eh = 0;
        for (const Vertex_geometry& v : g) eh = std::max(eh, std::fabs(v.mean_curvature - 1));
        std::printf("  fit %-16s %-13s %.2f us/vertex CPU (public API: ring gathering, both weights, allocation), max |H r - 1| = %.2e\n",
                    m == Quadric_fit_method::qr ? "QR" : "normal equations", interpolate ? "interpolating" : "plain LS",
                    1e6 * sec / static_cast<double>(g.size()), eh);
      }
  }

  if (!with_table) return EXIT_SUCCESS;
  table("the staircase ball", ball, Improve_surface_parameters());

  // A Voronoi polycrystal's boundary (interfaces and skin), from the hex mesh.
  {
    t.start();
    Hex_mesh_data data = make_voronoi_polycrystal(poly_n, poly_grains, 1);
    Segmented_hex_mesh mesh;
    if (!build_segmented_hex_mesh(data, mesh).ok()) return EXIT_FAILURE;
    Boundary_data boundary;
    if (!decompose_boundary(mesh, boundary).ok()) return EXIT_FAILURE;
    Quad_surface s;
    if (!make_quad_surface(to_hex_mesh_data(mesh), boundary, s).ok()) return EXIT_FAILURE;
    t.stop("polycrystal: build, decompose");
    std::printf("polycrystal %ld^3, %d grains: %zu quads, %zu patches, %zu curves\n", poly_n, poly_grains,
                s.quads.size(), s.patches.size(), s.curves.size());
    if (pillow) {
      const Quad_pillow_report pr = pillow_quad_surface(s);
      if (!pr.ok()) return EXIT_FAILURE;
      std::printf("pillowed: quad doublets %zu -> %zu, %zu patches, +%zu vertices, +%zu quads (%zu quads), "
                  "worst new quad SJ %.4f, %.3f s\n",
                  pr.doublets_before, pr.doublets_after, pr.patches_pillowed, pr.new_vertices, pr.new_quads,
                  s.quads.size(), pr.min_scaled_jacobian_new_quads, pr.seconds);
    }
    table("the polycrystal boundary", s, Improve_surface_parameters());
  }
  return EXIT_SUCCESS;
}
