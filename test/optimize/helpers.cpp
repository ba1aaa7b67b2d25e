#include "helpers.h"

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/quality.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

namespace hexflow_test {

using namespace hexflow;

Boundary_data boundary_of(const Hex_mesh_data& data) {
  Segmented_hex_mesh mesh;
  const Build_report b = build_segmented_hex_mesh(data, mesh);
  REQUIRE(b.ok());
  REQUIRE(b.unused_vertices_dropped == 0);
  Boundary_data boundary;
  const Decomposition_report d = decompose_boundary(mesh, boundary);
  REQUIRE(d.ok());
  return boundary;
}

void perturb_interior(Hex_mesh_data& mesh, const Boundary_data& boundary, double a, std::uint64_t seed) {
  Random random(seed);
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    // uniform in the ball, drawn for every vertex so that the sequence does not depend on the classes
    double x, y, z;
    do {
      x = random.uniform(-1, 1);
      y = random.uniform(-1, 1);
      z = random.uniform(-1, 1);
    } while (x * x + y * y + z * z > 1);
    if (boundary.vertex_class[v] != Vertex_class::interior) continue;
    mesh.points[v][0] += a * x;
    mesh.points[v][1] += a * y;
    mesh.points[v][2] += a * z;
  }
}

Hex_mesh_data snapped_polycrystal_10() { return make_snapped_polycrystal(10, 6, 3); }

std::size_t non_positive_corners(const Hex_mesh_data& mesh) {
  std::size_t n = 0;
  for (const Hex_corners& c : hex_corner_metrics(mesh))
    for (int k = 0; k < 8; ++k) n += !(c.scaled_jacobian[k] > 0);
  return n;
}

double min_scaled_jacobian(const Hex_mesh_data& mesh) {
  double m = 1;
  for (const Hex_corners& c : hex_corner_metrics(mesh))
    for (int k = 0; k < 8; ++k) m = std::min(m, c.scaled_jacobian[k]);
  return m;
}

} // namespace hexflow_test
