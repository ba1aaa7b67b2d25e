// Quality statistics of a segmented hex mesh, in the form of the paper's
// Tables 2 and 3: per-corner scaled Jacobians of hexes (8 per hex) and of
// boundary quads (4 per quad), condition numbers, volume per material.
//
//   example_quality_statistics [MESH]
//
// Without MESH: the paper's Fig. 1 cube (8 materials, 8^3 hexes) with its
// vertices perturbed by up to 0.5 edge lengths.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/statistics.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  using namespace hexflow;
  // [snippet:load]
  Hex_mesh_data data;
  if (argc > 1) {
    const IO_report io = read_hex_mesh(argv[1], data);  // .vtk, .mesh or .msh
    if (!io.ok()) { std::cerr << io.message << "\n"; return EXIT_FAILURE; }
  } else {
    data = make_eight_material_cube(8);
    perturb_vertices(data, 0.5, /*seed=*/1);
  }
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) { std::cerr << built.message << "\n"; return EXIT_FAILURE; }
  // [/snippet]

  // [snippet:statistics]
  Boundary_data boundary;
  const Decomposition_report dec = decompose_boundary(mesh, boundary);
  if (!dec.ok()) { std::cerr << dec.message << "\n"; return EXIT_FAILURE; }

  const Mesh_statistics s = compute_statistics(to_hex_mesh_data(mesh), boundary);
  std::cout << to_text(s);
  std::cout << "worst hex corner: " << s.hex.min << ", negative corners: " << s.hex.negative << " of "
            << s.hex.corners << "\n";
  // [/snippet]

  // The perturbed default must show inverted corners and keep its volume.
  if (argc == 1) {
    if (s.hex.negative == 0 || s.materials.size() != 8 || std::abs(s.volume - 512.0) > 1e-9) {
      std::cerr << "unexpected statistics for the default mesh\n";
      return EXIT_FAILURE;
    }
  }
  return EXIT_SUCCESS;
}
