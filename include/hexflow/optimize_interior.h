#ifndef HEXFLOW_OPTIMIZE_INTERIOR_H
#define HEXFLOW_OPTIMIZE_INTERIOR_H

/// \file optimize_interior.h
/// Global optimisation of the interior vertices of a hex mesh (paper Sec.
/// 4.6.2, Eq. 20-22): explicit steps of the L2 gradient flow of an energy
/// that asks for edge, face-diagonal and hex-diagonal lengths h, sqrt(2) h,
/// sqrt(3) h (h from the mean hex volume of each material) and for equal
/// corner Jacobians around each vertex. Parameters and defaults:
/// `Global_optimization_parameters` in optimization_parameters.h.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/optimization_report.h>

namespace hexflow {

/// Moves the interior vertices of `mesh` (class `interior` in `boundary`);
/// every other vertex stays bit-identical, and so does every material volume
/// up to rounding. Each vertex's step is halved until none of its valid
/// dependent corners becomes inverted and their smallest scaled Jacobian
/// stays above min(floor, its value before), else dropped: the flow never
/// creates an inverted corner. Returns invalid_input (mesh untouched) as
/// `untangle()`, success otherwise (`energy_before`, `energy_after`).
Optimization_report optimize_interior(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                      const Global_optimization_parameters& parameters =
                                          Global_optimization_parameters());

} // namespace hexflow

#endif
