#ifndef HEXFLOW_IMPROVE_JACOBIANS_H
#define HEXFLOW_IMPROVE_JACOBIANS_H

/// \file improve_jacobians.h
/// The further improvement of the paper's Sec. 4.6.3: raise every corner
/// whose scaled Jacobian is below a threshold by moving its movable vertices
/// (its own and its three edge neighbours) along the gradient of that
/// corner's scaled Jacobian, raising the threshold stepwise up to a target
/// (default 0.2, where the paper stops at 0.1); then max-min LP moves for the
/// corners still below it. Parameters and defaults: `Threshold_parameters`
/// in optimization_parameters.h.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/optimization_report.h>

namespace hexflow {

/// Improves `mesh` in place. A move is kept only when it lowers the deficit
/// (sum of tau - SJ over the moved vertex's dependent corners below tau),
/// does not lower their minimum and inverts none of them; sliding boundary
/// moves also keep every material volume within the tolerance. Returns
/// invalid_input (mesh untouched) as `untangle()`; success when every corner
/// reaches `target`; target_not_reached otherwise (the improvements are kept).
Optimization_report improve_jacobians(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                      const Threshold_parameters& parameters = Threshold_parameters());

} // namespace hexflow

#endif
