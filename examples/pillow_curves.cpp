// Curve pillowing of a segmented hex mesh: after Algorithm 1 (pillow()), a
// sheet of hexes is inserted along the curves of every boundary patch that
// has quads with two or more edges on curves, so that none is left.
//
//   example_pillow_curves [MESH [OUT]]
//
// Without MESH: a 6x6x5 box of three materials (a diagonal staircase between
// materials 0 and 1, a slab of material 2 on top).

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/pillow.h>
#include <hexflow/pillow_curves.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  using namespace hexflow;
  Hex_mesh_data data;
  if (argc > 1) {
    const IO_report io = read_hex_mesh(argv[1], data);
    if (!io.ok()) { std::cerr << io.message << "\n"; return EXIT_FAILURE; }
  } else {
    data = make_grid(6, 6, 5, [](const Point_3d& c, Index i, Index j, Index) { return c[2] > 3 ? 2 : i + j >= 6 ? 1 : 0; });
  }
  Segmented_hex_mesh mesh;
  const Build_report built = build_segmented_hex_mesh(data, mesh);
  if (!built.ok()) { std::cerr << built.message << "\n"; return EXIT_FAILURE; }

  // [snippet:pillow_curves]
  Boundary_data boundary;
  Pillow_parameters hexes;                     // Algorithm 1 first: every hex keeps
  hexes.selection = Pillow_selection::all;     // at most one boundary face
  const Pillow_report p = pillow(mesh, boundary, hexes);
  if (!p.ok()) { std::cerr << p.message << "\n"; return EXIT_FAILURE; }

  Pillow_curves_parameters curves;             // patches with quad doublets, offset 0.25
  curves.use_given_boundary = true;            // `boundary` is the pillowed mesh's
  const Pillow_curves_report r = pillow_curves(mesh, boundary, curves);
  if (!r.ok()) { std::cerr << r.message << "\n"; return EXIT_FAILURE; }

  std::cout << "boundary quads with 2+ curve edges: " << r.quad_doublets_before << " -> " << r.quad_doublets_after
            << "\n"
            << r.patches_pillowed << " of " << r.patches << " patches pillowed, " << r.new_hexes
            << " hexes inserted, " << r.new_vertices << " vertices added\n"
            << "worst corner of the new hexes: " << r.min_scaled_jacobian_new_hexes
            << ", flat or inverted new corners: " << r.new_nonpositive_corners
            << ", largest volume change of a material: " << r.max_volume_change << "\n";
  // [/snippet]

  if (argc > 2) {
    const IO_report w = write_hex_mesh(argv[2], to_hex_mesh_data(mesh));
    if (!w.ok()) { std::cerr << w.message << "\n"; return EXIT_FAILURE; }
  }
  if (argc == 1 && (r.quad_doublets_before == 0 || r.quad_doublets_after != 0 || r.new_nonpositive_corners != 0 ||
                    r.max_volume_change > 1e-12)) {
    std::cerr << "unexpected curve pillowing result on the default box\n";
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
