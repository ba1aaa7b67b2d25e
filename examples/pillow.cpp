// Pillowing a segmented hex mesh (paper Sec. 4.1, Algorithm 1): a layer of
// hexes is inserted inside each material component that has doublets (hexes
// with two or more faces on one boundary patch), so that none is left.
//
//   example_pillow [MESH [OUT]]
//
// Without MESH: a staircase sphere (radius 5) in a 14^3 box.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/pillow.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  using namespace hexflow;
  Hex_mesh_data data;
  if (argc > 1) {
    const IO_report io = read_hex_mesh(argv[1], data);
    if (!io.ok()) { std::cerr << io.message << "\n"; return EXIT_FAILURE; }
  } else {
    data = make_nested_spheres(14, {5.0});
  }
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) { std::cerr << built.message << "\n"; return EXIT_FAILURE; }

  // [snippet:pillow]
  Boundary_data boundary;            // filled with the decomposition of the pillowed mesh
  Pillow_parameters parameters;      // components with doublets, offset 0.25 edge lengths
  const Pillow_report r = pillow(mesh, boundary, parameters);
  if (!r.ok()) { std::cerr << r.message << "\n"; return EXIT_FAILURE; }

  std::cout << "hexes with 2+ faces on one patch: " << r.hex_doublets_before << " -> " << r.hex_doublets_after
            << "\n"
            << r.components_pillowed << " of " << r.components << " components pillowed, " << r.new_hexes
            << " hexes inserted (one per outer-layer quad: " << r.outer_layer_quads << "), " << r.new_vertices
            << " vertices added\n"
            << "worst corner of the new hexes: " << r.min_scaled_jacobian_new_hexes
            << ", largest volume change of a material: " << r.max_volume_change << "\n";
  // [/snippet]

  if (argc > 2) {
    const IO_report w = write_hex_mesh(argv[2], to_hex_mesh_data(mesh));
    if (!w.ok()) { std::cerr << w.message << "\n"; return EXIT_FAILURE; }
  }
  if (argc == 1 && (r.hex_doublets_before == 0 || r.hex_doublets_after != 0 || r.new_hexes != r.outer_layer_quads ||
                    r.max_volume_change > 1e-12 || r.min_scaled_jacobian_new_hexes <= 0)) {
    std::cerr << "unexpected pillowing result on the default sphere\n";
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
