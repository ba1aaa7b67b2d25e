#ifndef HEXFLOW_UNTANGLE_H
#define HEXFLOW_UNTANGLE_H

/// \file untangle.h
/// Local untangling of a hex mesh (paper Sec. 4.6.1, Eq. 19): every vertex
/// one of whose dependent corners is inverted or below a threshold is moved
/// to the solution of a max-min linear program over those corner Jacobians
/// (GLPK simplex), within a box scaled by its local edge length. Boundary
/// vertices slide on the reference interface (or stay, see
/// `Motion_parameters`); fixed vertices move only within
/// `Motion_parameters::junction_radius`. Parameters and defaults:
/// `Untangle_parameters` in optimization_parameters.h.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/optimization_report.h>

namespace hexflow {

/// Untangles `mesh` in place. `boundary` is its decomposition
/// (`decompose_boundary()`): the vertex classes, and for sliding the patches'
/// quads and the curves. A move is kept only when the smallest scaled
/// Jacobian of the vertex's dependent corners rises and none of them becomes
/// inverted, so no corner is ever inverted that was not, and the minimum of
/// each neighbourhood never drops. Sweeps in vertex order: deterministic.
///
/// Returns invalid_input (mesh untouched) for inconsistent sizes, indices out
/// of range, a vertex repeated in a hex, non-finite coordinates, boundary
/// data that do not match the mesh, or bad parameters; success when no corner
/// is inverted or flat afterwards; target_not_reached otherwise (every
/// improvement kept); solver_failed when every LP failed (positions restored).
Optimization_report untangle(Hex_mesh_data& mesh, const Boundary_data& boundary,
                             const Untangle_parameters& parameters = Untangle_parameters());

} // namespace hexflow

#endif
