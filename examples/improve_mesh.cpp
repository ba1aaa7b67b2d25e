// The whole method in one call (improve_segmented_hex_mesh.h): decompose,
// pillow, fair the curves and surfaces (SDF), restore the material volumes,
// untangle, optimise, lift the corners below the target, check the
// guarantees. Prints the Table 3-style numbers before and after and each
// stage's time.
//
//   example_improve_mesh [MESH [OUT]]
//
// Without MESH: a 6-grain Voronoi polycrystal on a 12^3 grid whose interface
// vertices were snapped onto the true grain boundaries with noise 0.05 (like
// the paper's octree meshes: bumpy interfaces and inverted corners).
// Exit code: 0 when every guarantee holds (same materials, same components,
// conforming, no more negative corners than the input, every material within
// 0.5 % of its input volume), 1 otherwise.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/improve_segmented_hex_mesh.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  using namespace hexflow;
  Hex_mesh_data data;
  if (argc > 1) {
    const IO_report io = read_hex_mesh(argv[1], data);
    if (!io.ok()) { std::cerr << io.message << "\n"; return EXIT_FAILURE; }
  } else {
    std::vector<Point_3d> seeds;
    data = make_voronoi_polycrystal(12, 6, /*seed=*/1, &seeds);
    snap_to_voronoi_interfaces(data, seeds, /*noise=*/0.05, /*seed=*/2, /*max_move=*/0.75);
  }
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) { std::cerr << built.message << "\n"; return EXIT_FAILURE; }

  // [snippet:improve]
  Improve_parameters p;                   // defaults: improve_segmented_hex_mesh.h
  p.fairing.steps = 400;                  // SDF steps (the paper's 400) ...
  p.fairing.regularize_every = 100;       // ... regularizing every 100
  p.target_scaled_jacobian = 0.2;         // every hex corner's scaled Jacobian >= 0.2
  Boundary_data boundary;                 // receives the decomposition of the result
  const Improve_report r = improve_segmented_hex_mesh(mesh, boundary, p);

  std::printf("%-10s %9s %8s %8s %8s %9s %8s %8s %8s %10s\n", "", "vertices", "hexes", "worst", "best",
              "negative", "0.0-0.2", "0.2-0.6", "0.6-1.0", "cond max");
  for (const auto* s : {&r.before, &r.after}) {
    const Histogram& b = s->hex.bins;  // edges {0, 0.2, 0.6, 1}
    std::printf("%-10s %9zu %8zu %8.4f %8.4f %9zu %8zu %8zu %8zu %10.4g\n", s == &r.before ? "original" : "improved",
                s->vertices, s->hexes, s->hex.min, s->hex.max, s->hex.negative, b.counts[0], b.counts[1],
                b.counts[2], s->hex.condition_max);
  }
  std::printf("boundary quads: worst corner %.4f -> %.4f, negative %zu -> %zu\n", r.before.quad.min,
              r.after.quad.min, r.before.quad.negative, r.after.quad.negative);
  for (const Stage_report& s : r.stages)
    std::printf("  %-18s %s %7.3f s  worst corner %8.4f  negative %5zu  volume change %.3f %%\n", s.name.c_str(),
                s.ran ? "ran    " : "skipped", s.seconds, s.min_scaled_jacobian_after, s.negative_corners_after,
                100 * s.max_volume_change_after);
  std::printf("materials kept %s, components kept %s, conforming %s, largest volume change %.3f %%, "
              "boundary moved max %.3f h, mean %.3f h\nstatus: %s %s\n",
              r.same_materials ? "yes" : "no", r.same_components ? "yes" : "no", r.conforming ? "yes" : "no",
              100 * r.max_volume_change, r.max_boundary_move, r.mean_boundary_move, to_string(r.status),
              r.message.c_str());
  // [/snippet]

  if (argc > 2) {
    const IO_report w = write_hex_mesh(argv[2], to_hex_mesh_data(mesh));
    if (!w.ok()) { std::cerr << w.message << "\n"; return EXIT_FAILURE; }
  }
  const bool guarantees = r.status != Status::solver_failed && r.status != Status::invalid_input &&
                          r.same_materials && r.same_components && r.conforming && r.no_more_negative_corners &&
                          r.max_volume_change <= 0.005;
  // A missed quality target (target_not_reached) is printed above, not an error here.
  if (!guarantees) { std::cerr << "a guarantee failed\n"; return EXIT_FAILURE; }
  return EXIT_SUCCESS;
}
