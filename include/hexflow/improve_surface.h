#ifndef HEXFLOW_IMPROVE_SURFACE_H
#define HEXFLOW_IMPROVE_SURFACE_H

/// \file improve_surface.h
/// The boundary quad-mesh improvement of the paper's Sec. 5.1-5.2: regularize
/// the curves and patches (`initial_regularization_iterations`), then
/// `steps` times one curve diffusion step (if `fair_curves`) and one step of
/// the surface flow, regularizing again (`regularization.iterations`) after
/// every `regularize_every` steps (400 steps, every 100, as in Sec. 5.1).
/// The report holds the statistics of the input, of the regularized surface
/// and of the result (Table 1's rows), the per-stage times and the area and
/// volume after every step (Fig. 10). `improve_surface()` never changes the
/// number of vertices (callers rely on the vertex ids): pillowing (Sec. 4.1,
/// `pillow_quad_surface()` below) is a separate step that `hexflow
/// improve-surface` runs first on quad-mesh-only input.

#include <hexflow/Quad_surface.h>
#include <hexflow/fairing_parameters.h>
#include <hexflow/fairing_report.h>
#include <hexflow/pillow_quad_patches.h>

namespace hexflow {

/// Improves `surface` in place. Refused (invalid_input, nothing moved) when
/// `check_quad_surface()` fails or a parameter is out of range;
/// solver_failed (every point restored) if a step diverges.
Fairing_report improve_surface(Quad_surface& surface,
                               const Improve_surface_parameters& parameters = Improve_surface_parameters());

/// The same with an attached hex mesh (the one the surface was made from,
/// same vertex ids): no move turns a positive hex corner Jacobian
/// non-positive (`Move_parameters::halvings`; the report counts shortened and
/// refused moves), and the moved points are written to `hex_mesh` too.
Fairing_report improve_surface(Quad_surface& surface, Hex_mesh_data& hex_mesh,
                               const Improve_surface_parameters& parameters = Improve_surface_parameters());

/// Pillows the patches of a classified quad surface (`pillow_quad_patches()`:
/// one layer of quads inside each patch that has a quad with two or more
/// edges on curves) and classifies the result again. The existing vertices
/// keep their ids and positions, new vertices are appended (as surface
/// vertices), and new quads get the patch of the quad they were cut from
/// (`hex` and `other_hex` -1; the shrunk quads keep theirs). Every
/// vertex that was fixed stays fixed. For a quad surface alone: a hex mesh
/// attached to `surface` no longer matches it afterwards. Refused
/// (invalid_input, `surface` unchanged) when `check_quad_surface()` fails or
/// the pillowing refuses.
Quad_pillow_report pillow_quad_surface(Quad_surface& surface,
                                       const Quad_pillow_parameters& parameters = Quad_pillow_parameters());

} // namespace hexflow

#endif
