#ifndef HEXFLOW_FAIR_CURVES_H
#define HEXFLOW_FAIR_CURVES_H

/// \file fair_curves.h
/// Curve fairing by the curve diffusion flow (paper Sec. 4.2, Eq. 2-5).
///
/// Every curve [x_0 ... x_n] of the surface evolves by
///   dx_i/dt = -[(Laplacian of kappa_i) . n_i] n_i,   kappa_i = (t_{i+1} - t_i) / s_i,
/// with t_i the unit edge vectors, s_i the mean of the two edges at x_i and
/// n_i = kappa_i / |kappa_i|, in explicit Euler steps; kappa_0 = kappa_n = 0
/// and the end points (fixed vertices) never move. Closed curves have no end
/// points. Where a curve is straight (kappa_i = 0) there is no principal
/// normal: the part of the Laplacian of kappa across the curve is used.
/// Only curve vertices move.

#include <hexflow/Quad_surface.h>
#include <hexflow/fairing_parameters.h>
#include <hexflow/fairing_report.h>

namespace hexflow {

/// `parameters.steps` explicit steps of the curve diffusion flow on every
/// curve of `surface`. Refused (invalid_input, nothing moved) when
/// `check_quad_surface()` fails or a parameter is out of range (negative
/// steps or time step).
Fairing_report fair_curves(Quad_surface& surface,
                           const Curve_fairing_parameters& parameters = Curve_fairing_parameters());

/// The same, keeping the hexes of `hex_mesh` (whose points are the surface's
/// by vertex id) from inverting: see `Move_parameters::halvings`. The moved
/// points are written to both.
Fairing_report fair_curves(Quad_surface& surface, Hex_mesh_data& hex_mesh,
                           const Curve_fairing_parameters& parameters = Curve_fairing_parameters());

} // namespace hexflow

#endif
