// Pillowing benchmark: the 1M-hex, 50-grain Voronoi grid of the foundation
// benchmark, pillowed (every component with doublets). Target: under 30 s.
//
//   bench_pillow [N] [GRAINS] [--fresh]      (defaults 100 50)
//
// By default the boundary is decomposed once, as a pipeline has it from its
// earlier stages, and handed to pillow() with `use_given_boundary`. With
// --fresh, pillow() gets an empty boundary and decomposes it itself (the
// default parameters), as before.

#include "bench_common.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/pillow.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  using namespace hexflow;
  long n = 100;
  int grains = 50;
  bool fresh = false;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--fresh") == 0) fresh = true;
    else if (positional++ == 0) n = std::atol(argv[i]);
    else grains = std::atoi(argv[i]);
  }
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
  Pillow_parameters par;
  if (!fresh) {
    t.start();
    if (!decompose_boundary(mesh, boundary, par.decomposition).ok()) return EXIT_FAILURE;
    t.stop("boundary decomposition");
    par.use_given_boundary = true;
  }
  t.start();
  Pillow_parameters dry = par;
  dry.dry_run = true;
  const Pillow_report d = pillow(mesh, boundary, dry);
  t.stop("pillow --dry-run (count doublets)");
  if (!d.ok()) { std::fprintf(stderr, "%s\n", d.message.c_str()); return EXIT_FAILURE; }
  t.start();
  const Pillow_report r = pillow(mesh, boundary, par);
  const double s = t.stop(fresh ? "pillow (decomposing first)" : "pillow (layer, rebuild, decompose)");
  if (!r.ok()) { std::fprintf(stderr, "%s\n", r.message.c_str()); return EXIT_FAILURE; }
  std::printf("\ndoublets %zu -> %zu (dry run counted %zu); %zu of %zu components; %zu new hexes, %zu new vertices\n",
              r.hex_doublets_before, r.hex_doublets_after, d.hex_doublets_before, r.components_pillowed, r.components,
              r.new_hexes, r.new_vertices);
  std::printf("worst new corner %.4f, flat/inverted new corners %zu, %zu offsets halved, volume change %.2e; "
              "pillow %.2f s wall (target 30 s)\n",
              r.min_scaled_jacobian_new_hexes, r.new_nonpositive_corners, r.offset_reductions, r.max_volume_change, s);
  return EXIT_SUCCESS;
}
