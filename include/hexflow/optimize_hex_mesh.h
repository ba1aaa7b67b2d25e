#ifndef HEXFLOW_OPTIMIZE_HEX_MESH_H
#define HEXFLOW_OPTIMIZE_HEX_MESH_H

/// \file optimize_hex_mesh.h
/// The interior optimisation of the paper's Sec. 4.6 in a row, as
/// Mesquite's wrappers do it (assess, improve, assess): statistics, local
/// untangling (`untangle()`), global optimisation (`optimize_interior()`),
/// untangling again when inverted corners are left, the threshold pass
/// (`improve_jacobians()`), statistics. What `hexflow optimize` runs.
/// Parameters and defaults: `Hex_optimization_parameters` in
/// optimization_parameters.h.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/optimization_report.h>

namespace hexflow {

/// Optimises `mesh` in place. Every stage shares one reference interface
/// (`parameters.motion.reference_points`, by default the positions at
/// entry), so sliding vertices stay on the input interface across stages.
/// Of the meshes after each stage the best one is kept (fewest inverted or
/// flat hex corners, then fewest inverted boundary-quad corners, then the
/// highest minimum scaled Jacobian): the result never has more inverted hex
/// corners than the input. Returns invalid_input (mesh
/// untouched); success when no corner is inverted and every corner reaches
/// `target`; target_not_reached otherwise; solver_failed when a stage's
/// solver failed (the input positions are restored).
Hex_optimization_report optimize_hex_mesh(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                          const Hex_optimization_parameters& parameters =
                                              Hex_optimization_parameters());

} // namespace hexflow

#endif
