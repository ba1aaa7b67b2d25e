#ifndef HEXFLOW_DISCRETE_GEOMETRY_H
#define HEXFLOW_DISCRETE_GEOMETRY_H

/// \file discrete_geometry.h
/// The discrete differential geometry of the paper's Sec. 4.4 at the
/// vertices of a quad surface: a local quadric fitted over the first ring.
///
/// For vertex x_i with quad valence n_i, the fitted points are x_i and its
/// 2 n_i ring vertices (the n_i edge neighbours and the n_i vertices opposite
/// it in its quads), all within one patch. They are projected on the plane
/// through x_i orthogonal to the area-weighted normal (the local coordinates
/// q_k = (u, v), divided by the local edge length for conditioning), and
/// x(u, v) = sum_l c_l B_l(u, v) with B = {1, u, v, u^2/2, uv, v^2/2} is
/// fitted in the least-squares sense, C = B^+ (6 x (2n_i + 1)). From
/// x_u = c_1, x_v = c_2, x_uu = c_3, x_uv = c_4, x_vv = c_5 come the metric
/// g_ab, the second form b_ab = <x_ab, n> and g_abc = <x_a, x_bc>, and with
/// the paper's coefficients
///   g^D_u, g^D_v (Christoffel terms), g^D_uu = g22/g, g^D_uv = -2 g12/g, g^D_vv = g11/g,
///   g^B_u, g^B_v (the same with b for g), g^B_uu = b22/g, g^B_uv = -2 b12/g, g^B_vv = b11/g,
/// the weights w^D_ij = sum_l g^D_l C(l, j) (Laplace-Beltrami) and
/// w^B_ij = sum_l g^B_l C(l, j) (Giaquinta-Hildebrandt), so that
///   H(x_i) = 1/2 sum_j w^D_ij x_ij   (mean curvature vector),
///   K(x_i) n = 1/2 sum_j w^B_ij x_ij.
///
/// Signs: n is the unit normal x_u x x_v oriented like the quads (out of the
/// patch's `material` side). The mean curvature vector does not depend on
/// that choice; the scalar H = -<H, n> is positive on a sphere whose quads
/// face outwards (H = 1/r, K = 1/r^2); K = <K n, n> does not depend on the
/// orientation.
///
/// Rank deficiency (valence-3 vertices on a circle, vertices at a patch's
/// border): see `Geometry_parameters::rank_tolerance`.

#include <hexflow/Quad_surface.h>
#include <hexflow/fairing_parameters.h>

#include <vector>

namespace hexflow {

/// How a fit was obtained.
enum class Fit_kind {
  first_ring,   ///< the 6-term quadric over the first ring
  second_ring,  ///< the first ring was rank deficient: the 6-term quadric over the 2-ring
  planar,       ///< still deficient: {1, u, v} only (normal; zero curvature and weights)
  failed        ///< fewer than 3 points or a degenerate normal: nothing computed
};

/// The geometry at one vertex within one patch.
struct Vertex_geometry {
  Index vertex = -1;
  int patch = -1;
  Fit_kind kind = Fit_kind::failed;
  int rank = 0;                    ///< numerical rank of the fitted system
  Point_3d normal{};               ///< unit, oriented like the quads
  Point_3d mean_curvature_vector{};  ///< H = 1/2 (Laplace-Beltrami of x)
  double mean_curvature = 0;       ///< H = -<H, n> (1/r on an outward sphere)
  double gaussian_curvature = 0;   ///< K (1/r^2 on a sphere)
  /// The fitted vertices: `ring[0]` is the vertex, then its ring (2-ring for
  /// `second_ring`), with one weight of each kind per entry.
  std::vector<Index> ring;
  std::vector<double> laplace_weights;  ///< w^D (sum to zero)
  std::vector<double> gh_weights;       ///< w^B (Giaquinta-Hildebrandt)
  double area = 0;                 ///< A_i: one quarter of the area of the vertex's quads in the patch
};

/// The geometry at vertex `v` within `patch` (the quads of that patch around
/// `v`; for a curve or fixed vertex only one side of it). `surface` must
/// satisfy `check_quad_surface()` (precondition).
Vertex_geometry vertex_geometry(const Quad_surface& surface, Index v, int patch,
                                const Geometry_parameters& parameters = Geometry_parameters());

/// The geometry at every surface vertex (class `surface`), in vertex order.
std::vector<Vertex_geometry> compute_discrete_geometry(const Quad_surface& surface,
                                                       const Geometry_parameters& parameters =
                                                           Geometry_parameters());

} // namespace hexflow

#endif
