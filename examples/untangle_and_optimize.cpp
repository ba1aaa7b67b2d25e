// Interior optimisation of a hex mesh (paper Sec. 4.6): local untangling by
// linear programs (Eq. 19), global optimisation (Eq. 20-22) and the
// threshold pass (Sec. 4.6.3), boundary vertices sliding on their patch or
// curve. Prints Table 3 before and after.
//
//   example_untangle_and_optimize [MESH [OUT]]
//
// Without MESH: the paper's Fig. 1 cube (8 materials, 12^3 hexes) with its
// vertices perturbed by up to 0.45 edge lengths (36 inverted corners).

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/optimize_hex_mesh.h>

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
    data = make_eight_material_cube(12);
    perturb_vertices(data, 0.45, /*seed=*/1);
  }
  // [snippet:boundary]
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) { std::cerr << built.message << "\n"; return EXIT_FAILURE; }
  data = to_hex_mesh_data(mesh);  // vertex ids as in the map (unused vertices dropped)
  Boundary_data boundary;
  const Decomposition_report dec = decompose_boundary(mesh, boundary);
  if (!dec.ok()) { std::cerr << dec.message << "\n"; return EXIT_FAILURE; }
  // [/snippet]

  // [snippet:optimize]
  Hex_optimization_parameters p;  // defaults: optimization_parameters.h
  p.target = 0.2;                 // every corner's scaled Jacobian >= 0.2
  p.motion.boundary = Boundary_motion::slide;  // surface and curve vertices slide
  p.motion.junction_radius = 0.3;  // fixed vertices move within 0.3 l_v (0: never)
  p.motion.doublet_kink_radius = 0.3;  // curve vertices at flat quad doublets: 0.3 l_v off the curve
  p.motion.surface_release_radius = 0.3;  // interface vertices with a corner below 0.2: 0.3 l_v off the patch
  p.threshold_pass.condition_target = 100;  // corners above it get condition moves (0: none)
  const Hex_optimization_report r = optimize_hex_mesh(data, boundary, p);
  if (r.status == Status::invalid_input) { std::cerr << r.message << "\n"; return EXIT_FAILURE; }

  for (const Optimization_report& s : r.stages)
    std::printf("%-18s %-18s inverted %zu -> %zu, min SJ %.4f -> %.4f, %zu LPs, %.3f s\n", s.stage.c_str(),
                to_string(s.status), s.before.non_positive, s.after.non_positive, s.before.min_scaled_jacobian,
                s.after.min_scaled_jacobian, s.lps_solved, s.seconds);
  std::printf("negative corners %zu -> %zu, min SJ %.4f -> %.4f, max condition %.4g -> %.4g, "
              "largest volume change %.4f %%: %s\n",
              r.before.hex.negative, r.after.hex.negative, r.before.hex.min, r.after.hex.min,
              r.before.hex.condition_max, r.after.hex.condition_max, 100 * r.max_relative_volume_change,
              to_string(r.status));
  // [/snippet]

  if (argc > 2) {
    const IO_report w = write_hex_mesh(argv[2], data);
    if (!w.ok()) { std::cerr << w.message << "\n"; return EXIT_FAILURE; }
  }
  // The default input must come out untangled, above the target, with its volumes.
  if (argc == 1 && (r.status != Status::success || r.after.hex.negative != 0 || r.max_relative_volume_change > 0.005)) {
    std::cerr << "unexpected result for the default mesh\n";
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
