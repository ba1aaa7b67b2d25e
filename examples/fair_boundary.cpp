// Boundary fairing (paper Sec. 4.2-4.5, 5.1): a staircase ball, the boundary
// of a voxel ball, is regularized and smoothed by the surface diffusion flow;
// its volume is kept and its quads become near-square.
//
//   example_fair_boundary [SURFACE.vtk]
//
// Without an argument: the voxel ball of radius 10 (1896 quads), 100 steps
// regularized every 50; with one: a quad surface with a patch_id cell array
// (e.g. written by `hexflow improve-surface --steps 0`), the default 400/100.

#include <hexflow/IO/read_quad_surface.h>
#include <hexflow/IO/write_quad_surface.h>
#include <hexflow/discrete_geometry.h>
#include <hexflow/improve_surface.h>
#include <hexflow/surface_generators.h>
#include <hexflow/surface_statistics.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  using namespace hexflow;
  // [snippet:surface]
  Quad_surface surface;
  if (argc > 1) {
    const Quad_surface_IO_report io = read_quad_surface(argv[1], surface);
    if (!io.ok()) { std::cerr << io.message << "\n"; return EXIT_FAILURE; }
    const Surface_build_report c = classify_quad_surface(surface);  // patches -> curves, vertex classes
    if (!c.ok()) { std::cerr << c.message << "\n"; return EXIT_FAILURE; }
  } else {
    surface = make_voxel_ball_surface(24, 10.0);  // the cells of [0, 24]^3 within 10 of its centre
  }
  // [/snippet]

  // [snippet:geometry]
  // Mean and Gaussian curvature from the local quadric fits (Sec. 4.4).
  double h_min = HUGE_VAL, h_max = -HUGE_VAL;
  for (const Vertex_geometry& g : compute_discrete_geometry(surface)) {
    h_min = std::min(h_min, g.mean_curvature);
    h_max = std::max(h_max, g.mean_curvature);
  }
  std::cout << "mean curvature H in [" << h_min << ", " << h_max << "]\n";
  // [/snippet]

  // [snippet:improve]
  Improve_surface_parameters parameters;  // SDF, 400 steps, regularized every 100
  if (argc == 1) {
    parameters.steps = 100;
    parameters.regularize_every = 50;
  }
  const Fairing_report r = improve_surface(surface, parameters);
  if (!r.ok()) { std::cerr << r.message << "\n"; return EXIT_FAILURE; }

  std::cout << to_text({{"Original", r.before}, {"Regularized", r.regularized}, {"SDF", r.after}}, 1);
  std::cout << r.flow_steps << " steps in " << r.seconds << " s, largest move " << r.max_displacement
            << ", area " << r.area_history.front() << " -> " << r.area_history.back() << "\n";
  // [/snippet]

  if (argc > 2 && !write_quad_surface(argv[2], surface).ok()) return EXIT_FAILURE;

  // The default ball must keep its volume within 0.3 % and end with no
  // negative quad Jacobian.
  if (argc == 1) {
    const double change = std::fabs(r.after.volume - r.regularized.volume) / r.regularized.volume;
    if (change > 0.003 || r.after.jacobian.negative > 0 || r.regularized.jacobian.negative > 0 ||
        r.after.jacobian.min < 0.5) {
      std::cerr << "unexpected result for the default ball: volume change " << change << ", worst scaled Jacobian "
                << r.after.jacobian.min << "\n";
      return EXIT_FAILURE;
    }
  }
  return EXIT_SUCCESS;
}
