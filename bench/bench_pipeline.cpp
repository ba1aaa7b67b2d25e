// The whole pipeline (improve_segmented_hex_mesh) on a snapped Voronoi
// polycrystal: time (wall and CPU) and memory per stage.
//
//   bench_pipeline [N [GRAINS]] [--steps S] [--noise E] [--max-move M]
//
// Default: N 31, GRAINS 52 (29,791 hexes), the input of `hexflow demo`:
// interface vertices snapped onto the true grain boundaries with noise 0.05
// and at most 0.75 edge lengths (snap_to_voronoi_interfaces). `bench_pipeline
// 100 50` is the 1M-hex case. --steps: the flow steps (default: the
// pipeline's 400).
// Issue targets: under 10 s for the demo input, under 5 min for 1M hexes.

#include "bench_common.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/improve_segmented_hex_mesh.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

using namespace hexflow;

int main(int argc, char** argv) {
  int n = 31, grains = 52, steps = -1;
  double noise = 0.05, max_move = 0.75;
  std::vector<int> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--steps" && i + 1 < argc) steps = std::atoi(argv[++i]);
    else if (a == "--noise" && i + 1 < argc) noise = std::atof(argv[++i]);
    else if (a == "--max-move" && i + 1 < argc) max_move = std::atof(argv[++i]);
    else positional.push_back(std::atoi(argv[i]));
  }
  if (positional.size() > 0) n = positional[0];
  if (positional.size() > 1) grains = positional[1];
  std::printf("pipeline on a snapped Voronoi polycrystal: %d^3 hexes, %d grains, noise %g, max move %g\n", n, grains,
              noise, max_move);
  hexflow_bench::Stage_timer timer;

  timer.start();
  Hex_mesh_data data = make_snapped_polycrystal(n, grains, 1, noise, max_move);
  timer.stop("generate + snap");

  timer.start();
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) {
    std::printf("build failed: %s\n", built.message.c_str());
    return 1;
  }
  data = Hex_mesh_data();
  timer.stop("build LCC");

  Improve_parameters p;
  if (steps >= 0) p.fairing.steps = steps;
  // Per stage: wall, CPU and the memory when the next one starts.
  struct Mark { std::string name; std::chrono::steady_clock::time_point t; std::clock_t c; };
  std::vector<Mark> marks;
  auto now_mark = [&](const std::string& s) { marks.push_back({s, std::chrono::steady_clock::now(), std::clock()}); };
  std::vector<double> rss_at, peak_at;
  p.on_stage = [&](const std::string& s) {
    double rss, peak;
    hexflow_bench::memory_mib(rss, peak);
    rss_at.push_back(rss);
    peak_at.push_back(peak);
    now_mark(s);
  };
  Boundary_data boundary;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const Improve_report r = improve_segmented_hex_mesh(mesh, boundary, p);
  now_mark("end");
  double rss, peak;
  hexflow_bench::memory_mib(rss, peak);
  rss_at.push_back(rss);
  peak_at.push_back(peak);
  std::printf("%-34s %10s %10s %12s %12s\n", "pipeline stage", "wall s", "CPU s", "RSS MiB", "peak MiB");
  for (std::size_t i = 0; i + 1 < marks.size(); ++i)
    std::printf("  %-32s %10.3f %10.3f %12.1f %12.1f\n", marks[i].name.c_str(),
                std::chrono::duration<double>(marks[i + 1].t - marks[i].t).count(),
                static_cast<double>(marks[i + 1].c - marks[i].c) / CLOCKS_PER_SEC, rss_at[i + 1], peak_at[i + 1]);
  std::printf("  %-32s %10.3f %10.3f %12.1f %12.1f\n", "pipeline total",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC, rss, peak);
  std::printf("hexes %zu -> %zu, negative hex corners %zu -> %zu, worst %.4f -> %.4f, negative quad corners %zu -> "
              "%zu, largest volume change %.3f %%\nstatus: %s %s\n",
              r.before.hexes, r.after.hexes, r.before.hex.negative, r.after.hex.negative, r.before.hex.min,
              r.after.hex.min, r.before.quad.negative, r.after.quad.negative, 100 * r.max_volume_change,
              to_string(r.status), r.message.c_str());
  return 0;
}
