#ifndef HEXFLOW_SMOOTH_SURFACE_PATCHES_H
#define HEXFLOW_SMOOTH_SURFACE_PATCHES_H

/// \file smooth_surface_patches.h
/// Surface fairing by one of the four geometric flows of the paper's Sec. 4.4
/// (Eq. 10-13), explicit Euler, on every patch; the curve and fixed vertices
/// stay put (they are the patches' fixed boundary Gamma).
///
/// With the quad-oriented unit normal n, H = 1/2 Laplace-Beltrami(x) the mean
/// curvature vector and H = -<H, n> (positive on an outward sphere):
/// - MCF  (10): dx/dt = 2 H;
/// - AMCF (11): dx/dt = -(H - h) n, h = sum H_i A_i / sum A_i over the patch's
///   surface vertices (A_i a quarter of the area of the quads at x_i);
/// - SDF  (12): dx/dt = 2 (Laplace-Beltrami of H) n;
/// - WF   (13): dx/dt = [Laplace-Beltrami of H + 2 H (H^2 - K)] n.
/// (The paper writes them with its normal n' = -n, H' = -H; the velocities
/// are the same.) H, K, n and the weights w^D come from the local quadric
/// fits (discrete_geometry.h), at each step; the Laplace-Beltrami of H at
/// x_i is sum_j w^D_ij H(x_ij), with H at the curve and fixed vertices of the
/// ring from their one-sided fit within the patch.
///
/// The time step of vertex i is tau_i = c l_i^2 (MCF, AMCF) or c l_i^4 (SDF,
/// WF), l_i its local edge length and c `time_step` (or the flow's
/// `default_time_step()`): scale invariant, and stable for explicit Euler.

#include <hexflow/Quad_surface.h>
#include <hexflow/fairing_parameters.h>
#include <hexflow/fairing_report.h>

namespace hexflow {

/// `parameters.steps` steps of `parameters.flow`; the area and volume after
/// each step are recorded in the report's histories. Refused (invalid_input,
/// nothing moved) when `check_quad_surface()` fails or a parameter is out of
/// range; solver_failed (points restored) if a step diverges to non-finite
/// positions.
Fairing_report smooth_surface_patches(Quad_surface& surface,
                                      const Surface_smoothing_parameters& parameters =
                                          Surface_smoothing_parameters());

/// The same with an attached hex mesh whose hexes must not invert
/// (`Move_parameters::halvings`).
Fairing_report smooth_surface_patches(Quad_surface& surface, Hex_mesh_data& hex_mesh,
                                      const Surface_smoothing_parameters& parameters =
                                          Surface_smoothing_parameters());

} // namespace hexflow

#endif
