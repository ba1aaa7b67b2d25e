#ifndef HEXFLOW_REGULARIZE_H
#define HEXFLOW_REGULARIZE_H

/// \file regularize.h
/// Tangential regularization of the curves (paper Sec. 4.3, Eq. 6-8) and of
/// the surface patches (Sec. 4.5, Eq. 16-18): vertices move along their
/// tangents only, so the shape is kept to first order while the edges even
/// out and the quads become near-square.
///
/// Curves: E(C) = 1/2 sum (|x_i - x_{i-1}| - h)^2, h the curve's mean edge
/// length; each inner vertex moves along the unit tangent e_i of the
/// quadratic through x_{i-1}, x_i, x_{i+1} (Eq. 8).
///
/// Patches: E(S) = 1/2 sum_i (E1 + lambda1 E2 + lambda2 E3) with
///   E1 = sum_j (|x_ij - x_i| - h)^2                 (edges of length h),
///   E2 = sum_j (|x_i'j - x_i| - sqrt(2) h)^2         (diagonals to the opposite vertices;
///                                                    the paper's Eq. 17 misprints x_ij here),
///   E3 = sum_j (det(x_ij - x_i, x_i(j+1) - x_i, n_i) - J_i)^2  (equal corner Jacobians),
/// h = sqrt(mean quad area of the patch) (or local, Remark 1), J_i the mean
/// of the dets at x_i; the first variation of the paper (with J_i and n_i
/// held) projected on the tangent plane of the area-weighted normal n_i
/// drives explicit Euler steps (Eq. 18). Only surface vertices with a disk
/// ring move; curve vertices only by the curve part, fixed vertices never.

#include <hexflow/Quad_surface.h>
#include <hexflow/fairing_parameters.h>
#include <hexflow/fairing_report.h>

namespace hexflow {

/// `parameters.iterations` iterations, each one curve step (if
/// `parameters.curves`) then one patch step (if `parameters.patches`).
/// Refused (invalid_input, nothing moved) when `check_quad_surface()` fails
/// or a parameter is out of range.
Fairing_report regularize_boundary(Quad_surface& surface,
                                   const Regularization_parameters& parameters = Regularization_parameters());

/// The same with an attached hex mesh whose hexes must not invert
/// (`Move_parameters::halvings`).
Fairing_report regularize_boundary(Quad_surface& surface, Hex_mesh_data& hex_mesh,
                                   const Regularization_parameters& parameters = Regularization_parameters());

} // namespace hexflow

#endif
