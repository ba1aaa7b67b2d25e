// Interface metrics benchmark: a 100^3 Voronoi polycrystal (1M hexes, 50
// grains) as the reference, a copy with every vertex perturbed by up to 0.2
// as the mesh; the distance of the copy's boundary vertices to the
// reference interface (per material pair and against the whole boundary),
// the self-distance, and the patch dihedral angles of both. Target: seconds,
// not minutes, per measure on 1M hexes.
//
//   bench_interface_metrics [N] [GRAINS] [AMPLITUDE]      (defaults 100 50 0.2)

#include "bench_common.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/interface_metrics.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  using namespace hexflow;
  const long n = argc > 1 ? std::atol(argv[1]) : 100;
  const int grains = argc > 2 ? std::atoi(argv[2]) : 50;
  const double amplitude = argc > 3 ? std::atof(argv[3]) : 0.2;
  hexflow_bench::Stage_timer t;

  t.start();
  const Hex_mesh_data generated = make_voronoi_polycrystal(n, grains, 1);
  t.stop("generate (Voronoi)");

  Hex_mesh_data reference;
  Boundary_data boundary;
  {
    Segmented_hex_mesh mesh;
    t.start();
    const Build_report b = build_segmented_hex_mesh(generated, mesh);
    if (!b.ok()) { std::fprintf(stderr, "%s\n", b.message.c_str()); return EXIT_FAILURE; }
    const Decomposition_report d = decompose_boundary(mesh, boundary);
    if (!d.ok()) { std::fprintf(stderr, "%s\n", d.message.c_str()); return EXIT_FAILURE; }
    reference = to_hex_mesh_data(mesh);
    t.stop("build LCC + decompose");
  }
  // perturb_vertices keeps the box sides, so the decomposition (topology and
  // box sides) of the perturbed copy is the reference's.
  Hex_mesh_data perturbed = reference;
  perturb_vertices(perturbed, amplitude, 2);

  t.start();
  const Interface_distance_report same = interface_distance(reference, boundary, perturbed, boundary);
  t.stop("interface_distance (material pair)");
  Interface_distance_parameters any;
  any.same_material_pair = false;
  t.start();
  const Interface_distance_report all = interface_distance(reference, boundary, perturbed, boundary, any);
  t.stop("interface_distance (whole boundary)");
  t.start();
  const Interface_distance_report self = interface_distance(reference, boundary, reference, boundary);
  t.stop("interface_distance (self)");
  t.start();
  const Dihedral_report dr = patch_dihedral_angles(reference, boundary);
  t.stop("patch_dihedral_angles (reference)");
  t.start();
  const Dihedral_report dp = patch_dihedral_angles(perturbed, boundary);
  t.stop("patch_dihedral_angles (perturbed)");
  if (!same.ok() || !all.ok() || !self.ok() || !dr.ok() || !dp.ok()) {
    std::fprintf(stderr, "a measure failed: %s%s\n", same.message.c_str(), dr.message.c_str());
    return EXIT_FAILURE;
  }

  std::printf("\n%zu hexes, %zu boundary quads, %zu boundary vertices, %zu patches; mean edge %.4f\n",
              reference.hexes.size(), boundary.quads.size(), same.vertices, boundary.patches.size(),
              same.reference_edge_length);
  std::printf("perturbed by %.2f: material pair  max %.4f mean %.4f (relative %.4f / %.4f), %zu unmatched\n",
              amplitude, same.max, same.mean, same.relative_max, same.relative_mean, same.unmatched);
  std::printf("perturbed by %.2f: whole boundary max %.4f mean %.4f\n", amplitude, all.max, all.mean);
  std::printf("self: max %.3g mean %.3g\n", self.max, self.mean);
  std::printf("dihedral: reference mean %.3f max %.3f (%zu pairs); perturbed mean %.3f max %.3f\n", dr.mean, dr.max,
              dr.count, dp.mean, dp.max);
  return self.max == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
