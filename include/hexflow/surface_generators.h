#ifndef HEXFLOW_SURFACE_GENERATORS_H
#define HEXFLOW_SURFACE_GENERATORS_H

/// \file surface_generators.h
/// Quad surfaces for tests, examples and benchmarks, already classified
/// (`classify_quad_surface()`), quads facing outwards (+z for height fields).
/// Deterministic.

#include <hexflow/Quad_surface.h>

#include <functional>

namespace hexflow {

/// The equiangular cube sphere: each of the 6 faces of a cube split into
/// n x n quads, projected on the sphere of `radius` around `centre` (one
/// patch, closed, no curve; 8 valence-3 vertices, the rest valence 4).
Quad_surface make_cube_sphere(int n, double radius, const Point_3d& centre = {{0, 0, 0}});

/// The open cylinder x^2 + y^2 = radius^2, 0 <= z <= length, with `around`
/// quads around and `along` quads along it (one patch; its two border loops
/// are closed curves).
Quad_surface make_cylinder(int around, int along, double radius, double length);

/// The height field z = height(x, y) on an nx x ny grid of spacing `spacing`
/// starting at the origin (one patch; its border is four curves between the
/// four corners, which are fixed).
Quad_surface make_height_field(int nx, int ny, double spacing, const std::function<double(double, double)>& height);

/// The boundary of the voxel ball of the cells of the grid [0, n]^3 (unit
/// cells) whose centre is closer than `radius` to the grid's centre: the same
/// set of cells as `make_nested_spheres(n, {radius}, true)`, made directly
/// (no hex mesh). One patch (material 0 inside, -1 outside), closed; only the
/// surface vertices are created, numbered in grid order.
Quad_surface make_voxel_ball_surface(Index n, double radius);

} // namespace hexflow

#endif
