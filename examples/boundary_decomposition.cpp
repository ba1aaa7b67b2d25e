// The non-manifold boundary of a segmented hex mesh split into surface
// patches and curves, with every vertex classified fixed, curve, surface or
// interior (paper, Sec. 3.1; the cube of its Fig. 1 by default).
//
//   example_boundary_decomposition [MESH]

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  using namespace hexflow;
  Hex_mesh_data data;
  if (argc > 1) {
    const IO_report io = read_hex_mesh(argv[1], data);
    if (!io.ok()) { std::cerr << io.message << "\n"; return EXIT_FAILURE; }
  } else {
    data = make_eight_material_cube(6);  // Fig. 1: 8 materials on a 6^3 grid
  }
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) { std::cerr << built.message << "\n"; return EXIT_FAILURE; }

  // [snippet:decompose]
  Decomposition_options options;  // box sides split, no feature angle
  Boundary_data boundary;
  const Decomposition_report r = decompose_boundary(mesh, boundary, options);
  if (!r.ok()) { std::cerr << r.message << "\n"; return EXIT_FAILURE; }

  std::cout << r.boundary_quads << " boundary quads (" << r.skin_quads << " on the skin, " << r.interface_quads
            << " on interfaces)\n"
            << r.patches << " patches, " << r.curves << " curves (" << r.closed_curves << " closed), "
            << r.non_manifold_edges << " non-manifold edges\n"
            << "vertices: " << r.fixed << " fixed, " << r.curve << " curve, " << r.surface << " surface, "
            << r.interior << " interior\n";
  for (std::size_t c = 0; c < boundary.curves.size() && c < 5; ++c) {
    const Curve& cv = boundary.curves[c];
    std::cout << "curve " << c << ": " << cv.vertices.size() - 1 << " edges between patches";
    for (int p : cv.patches) std::cout << " " << p;
    std::cout << (cv.closed ? " (closed)\n" : "\n");
  }
  // [/snippet]

  if (argc == 1 && (r.patches != 36 || r.curves != 54 || r.fixed != 27)) {
    std::cerr << "the Fig. 1 cube must have 36 patches, 54 curves and 27 fixed vertices\n";
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
