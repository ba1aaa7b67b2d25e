// Foundation benchmark: a generated 100^3 grid (1M hexes) with 50 Voronoi
// grains: write and load it (VTK BINARY), build the LCC, compute the
// statistics and the boundary decomposition. Target on 2 cores: every stage
// under 20 s and under 3 GB.
//
//   bench_foundation [N] [GRAINS]      (defaults 100 50)

#include "bench_common.h"

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/statistics.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

int main(int argc, char** argv) {
  using namespace hexflow;
  const long n = argc > 1 ? std::atol(argv[1]) : 100;
  const int grains = argc > 2 ? std::atoi(argv[2]) : 50;
  const std::string file =
      (std::filesystem::temp_directory_path() / ("hexflow_bench_" + std::to_string(n) + ".vtk")).string();
  hexflow_bench::Stage_timer t;

  t.start();
  Hex_mesh_data generated = make_voronoi_polycrystal(n, grains, 1);
  perturb_vertices(generated, 0.2, 2);
  t.stop("generate (Voronoi, perturbed)");

  IO_options io;
  io.binary = true;
  t.start();
  if (!write_hex_mesh(file, generated, io).ok()) { std::fprintf(stderr, "write failed\n"); return EXIT_FAILURE; }
  t.stop("write VTK binary");
  generated = Hex_mesh_data();

  Hex_mesh_data data;
  t.start();
  const IO_report r = read_hex_mesh(file, data);
  t.stop("load VTK binary");
  if (!r.ok()) { std::fprintf(stderr, "%s\n", r.message.c_str()); return EXIT_FAILURE; }
  std::filesystem::remove(file);

  Segmented_hex_mesh mesh;
  t.start();
  const Build_report b = build_segmented_hex_mesh(data, mesh);
  t.stop("build LCC (validate, hash, sew)");
  if (!b.ok()) { std::fprintf(stderr, "%s\n", b.message.c_str()); return EXIT_FAILURE; }

  Boundary_data boundary;
  t.start();
  const Decomposition_report d = decompose_boundary(mesh, boundary);
  t.stop("boundary decomposition");

  t.start();
  const Mesh_statistics s = compute_statistics(data, boundary);
  t.stop("statistics (hex + quad corners)");

  t.start();
  const Hex_mesh_data back = to_hex_mesh_data(mesh);
  t.stop("snapshot LCC -> arrays");

  std::printf("\n%zu hexes, %zu vertices, %zu materials; %zu boundary quads, %zu patches, %zu curves, %zu fixed\n",
              s.hexes, s.vertices, s.materials.size(), d.boundary_quads, d.patches, d.curves, d.fixed);
  std::printf("min scaled Jacobian %.4f, negative corners %zu; total %.2f s\n", s.hex.min, s.hex.negative, t.total());
  return back.hexes.size() == data.hexes.size() ? EXIT_SUCCESS : EXIT_FAILURE;
}
