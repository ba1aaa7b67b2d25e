// Shared pieces of the optimisation tests (no CGAL here: one TU builds the map).
#ifndef HEXFLOW_TEST_OPTIMIZE_HELPERS_H
#define HEXFLOW_TEST_OPTIMIZE_HELPERS_H

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>

#include <cstdint>

namespace hexflow_test {

/// The boundary decomposition of `mesh` (built into an LCC, decomposed with
/// the default options); REQUIREs success.
hexflow::Boundary_data boundary_of(const hexflow::Hex_mesh_data& mesh);

/// Moves every interior vertex of `boundary` by a random vector of length <= a.
void perturb_interior(hexflow::Hex_mesh_data& mesh, const hexflow::Boundary_data& boundary, double a,
                      std::uint64_t seed);

/// The snapped 10^3 polycrystal of the junction, kink and release tests (6
/// grains, seed 3, its interface vertices snapped onto the grain boundaries
/// with noise 0.05).
hexflow::Hex_mesh_data snapped_polycrystal_10();

/// Number of corners with a Jacobian <= 0 (exact sign).
std::size_t non_positive_corners(const hexflow::Hex_mesh_data& mesh);
/// Smallest corner scaled Jacobian.
double min_scaled_jacobian(const hexflow::Hex_mesh_data& mesh);

} // namespace hexflow_test

#endif
