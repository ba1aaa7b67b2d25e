// Pillowing benchmark: the 1M-hex, 50-grain Voronoi grid of the foundation
// benchmark, pillowed (every component with doublets). Target: under 30 s.
//
//   bench_pillow [N] [GRAINS]      (defaults 100 50)

#include "bench_common.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/pillow.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  using namespace hexflow;
  const long n = argc > 1 ? std::atol(argv[1]) : 100;
  const int grains = argc > 2 ? std::atoi(argv[2]) : 50;
  hexflow_bench::Stage_timer t;
  t.start();
  Hex_mesh_data data = make_voronoi_polycrystal(n, grains, 1);
  t.stop("generate");
  Segmented_hex_mesh mesh;
  t.start();
  if (!build_segmented_hex_mesh(data, mesh).ok()) return EXIT_FAILURE;
  t.stop("build LCC");
  data = Hex_mesh_data();
  Boundary_data boundary;
  t.start();
  Pillow_parameters dry;
  dry.dry_run = true;
  const Pillow_report d = pillow(mesh, boundary, dry);
  t.stop("pillow --dry-run (count doublets)");
  t.start();
  const Pillow_report r = pillow(mesh, boundary);
  const double s = t.stop("pillow (layer, rebuild, decompose)");
  if (!r.ok()) { std::fprintf(stderr, "%s\n", r.message.c_str()); return EXIT_FAILURE; }
  std::printf("\ndoublets %zu -> %zu (dry run counted %zu); %zu of %zu components; %zu new hexes, %zu new vertices\n",
              r.hex_doublets_before, r.hex_doublets_after, d.hex_doublets_before, r.components_pillowed, r.components,
              r.new_hexes, r.new_vertices);
  std::printf("worst new corner %.4f, flat/inverted new corners %zu, volume change %.2e; pillow %.2f s (target 30 s)\n",
              r.min_scaled_jacobian_new_hexes, r.new_nonpositive_corners, r.max_volume_change, s);
  return EXIT_SUCCESS;
}
