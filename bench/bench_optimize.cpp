// Interior optimisation of a Voronoi polycrystal: untangle (Eq. 19), global
// optimisation (Eq. 20-22), untangle again, threshold pass (Sec. 4.6.3);
// time and peak memory per stage.
//
//   bench_optimize [N [GRAINS]] [--interior A] [--boundary B] [--snap NOISE] [--seed S] [--laplacian P]
//
// Default: N 31, GRAINS 52 (29,791 hexes), --boundary 0.3 --interior 0.6.
// `bench_optimize 100 50` is the 1M-hex case.
//
// Perturbed input (default): every vertex is first moved by up to B edge
// lengths (`perturb_vertices`: the box sides stay planar), which makes the
// interfaces bumpy; that perturbed interface is the reference the boundary
// vertices slide on. The interior vertices (those of no interface or skin)
// are then moved by up to A more.
// Snapped input (--snap NOISE): the interface vertices are snapped onto the
// true grain boundaries with NOISE (`snap_to_voronoi_interfaces`, the demo's
// input, like the paper's octree meshes); no other perturbation. Without
// pillowing many of its inverted corners cannot be opened by moving vertices.
// --laplacian P: the untangler's pre-smoothing passes (0: the LP alone).

#include "bench_common.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/improve_jacobians.h>
#include <hexflow/optimize_interior.h>
#include <hexflow/statistics.h>
#include <hexflow/untangle.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace hexflow;

namespace {
void line(const char* what, const Optimization_report& r) {
  std::printf("    %-18s %-18s %.3f s, inverted %zu -> %zu, min SJ %.4f -> %.4f, LPs %zu, moves %zu accepted / %zu refused"
              " (%zu volume), max |dV|/V %.4f %%\n",
              what, to_string(r.status), r.seconds, r.before.non_positive, r.after.non_positive, r.before.min_scaled_jacobian,
              r.after.min_scaled_jacobian, r.lps_solved, r.moves_accepted, r.moves_refused, r.moves_refused_volume,
              100 * r.max_relative_volume_change);
}
} // namespace

int main(int argc, char** argv) {
  Index n = 31;
  int grains = 52;
  double amplitude = 0.6, boundary_amplitude = 0.3, snap = -1;
  std::uint64_t seed = 1;
  int laplacian_passes = Untangle_parameters().laplacian_passes;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--interior" && has_value) amplitude = std::atof(argv[++i]);
    else if (a == "--boundary" && has_value) boundary_amplitude = std::atof(argv[++i]);
    else if (a == "--snap" && has_value) snap = std::atof(argv[++i]);
    else if (a == "--seed" && has_value) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--laplacian" && has_value) laplacian_passes = std::atoi(argv[++i]);
    else if (a[0] != '-' && positional == 0) { n = std::atol(a.c_str()); ++positional; }
    else if (a[0] != '-' && positional == 1) { grains = std::atoi(a.c_str()); ++positional; }
    else { std::fprintf(stderr, "unknown argument %s\n", a.c_str()); return EXIT_FAILURE; }
  }
  if (snap >= 0)
    std::printf("bench_optimize: %ld^3 grid, %d grains, interface vertices snapped onto the Voronoi boundaries with "
                "noise %.2f, seed %llu, %d Laplacian passes\n",
                static_cast<long>(n), grains, snap, static_cast<unsigned long long>(seed), laplacian_passes);
  else
    std::printf("bench_optimize: %ld^3 grid, %d grains, all vertices moved by up to %.2f, interior ones by %.2f "
                "more, seed %llu, %d Laplacian passes\n",
                static_cast<long>(n), grains, boundary_amplitude, amplitude, static_cast<unsigned long long>(seed),
                laplacian_passes);

  hexflow_bench::Stage_timer timer;
  timer.start();
  std::vector<Point_3d> seeds;
  Hex_mesh_data data = make_voronoi_polycrystal(n, grains, seed, &seeds);
  timer.stop("generate (Voronoi)");

  timer.start();
  Boundary_data boundary;
  {
    Segmented_hex_mesh mesh;
    const Build_report b = build_segmented_hex_mesh(data, mesh);
    if (!b.ok()) { std::fprintf(stderr, "%s\n", b.message.c_str()); return EXIT_FAILURE; }
    const Decomposition_report d = decompose_boundary(mesh, boundary);
    if (!d.ok()) { std::fprintf(stderr, "%s\n", d.message.c_str()); return EXIT_FAILURE; }
  }
  timer.stop("build LCC + decompose (then freed)");

  timer.start();
  if (snap >= 0) {
    snap_to_voronoi_interfaces(data, seeds, snap, seed + 10);
  } else {
    perturb_vertices(data, boundary_amplitude, seed + 10);
    Random random(seed + 100);
    for (std::size_t v = 0; v < data.points.size(); ++v) {
      double x, y, z;
      do {
        x = random.uniform(-1, 1);
        y = random.uniform(-1, 1);
        z = random.uniform(-1, 1);
      } while (x * x + y * y + z * z > 1);
      if (boundary.vertex_class[v] != Vertex_class::interior) continue;
      data.points[v] = {{data.points[v][0] + amplitude * x, data.points[v][1] + amplitude * y,
                         data.points[v][2] + amplitude * z}};
    }
  }
  timer.stop(snap >= 0 ? "snap interfaces" : "perturb");

  timer.start();
  const Mesh_statistics before = compute_statistics(data, boundary);
  timer.stop("statistics before");
  std::printf("    %zu hexes, %zu vertices (%zu interior, %zu surface, %zu curve, %zu fixed), %zu negative corners "
              "of %zu, min SJ %.4f\n",
              before.hexes, before.vertices, before.interior_vertices, before.surface_vertices, before.curve_vertices,
              before.fixed_vertices, before.hex.negative, before.hex.corners, before.hex.min);

  const std::vector<Point_3d> input = data.points;
  Motion_parameters motion;
  motion.reference_points = &input;

  Untangle_parameters up;
  up.motion = motion;
  up.laplacian_passes = laplacian_passes;
  timer.start();
  const Optimization_report u1 = untangle(data, boundary, up);
  timer.stop("untangle (LP, Eq. 19)");
  line("untangle", u1);

  timer.start();
  const Optimization_report g = optimize_interior(data, boundary);
  timer.stop("global optimisation (Eq. 20-22)");
  line("optimize_interior", g);
  std::printf("    energy %.6g -> %.6g in %zu iterations\n", g.energy_before, g.energy_after, g.sweeps);

  if (g.after.non_positive > 0) {
    timer.start();
    const Optimization_report u2 = untangle(data, boundary, up);
    timer.stop("untangle again");
    line("untangle", u2);
  }

  Threshold_parameters tp;
  tp.motion = motion;
  timer.start();
  const Optimization_report t = improve_jacobians(data, boundary, tp);
  timer.stop("threshold pass (Sec. 4.6.3)");
  line("improve_jacobians", t);

  timer.start();
  const Mesh_statistics after = compute_statistics(data, boundary);
  timer.stop("statistics after");
  std::printf("total %.2f s\n", timer.total());
  std::printf("\nTable 3        worst      negative   0.0-0.2   0.2-0.6   0.6-1.0   cond max   quad min\n");
  for (const auto* s : {&before, &after})
    std::printf("%-10s %9.4f %13zu %9zu %9zu %9zu %10.4g %10.4f\n", s == &before ? "before" : "after", s->hex.min,
                s->hex.negative, s->hex.bins.counts[0], s->hex.bins.counts[1], s->hex.bins.counts[2],
                s->hex.condition_max, s->quad.min);
  double worst = 0;
  for (const auto& e : before.volume_by_material) {
    const double rel = std::fabs(after.volume_by_material.at(e.first) - e.second) / e.second;
    worst = std::max(worst, rel);
  }
  std::printf("largest material volume change: %.4f %%\n", 100 * worst);
  return EXIT_SUCCESS;
}
