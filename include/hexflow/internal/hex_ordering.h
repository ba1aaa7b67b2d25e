#ifndef HEXFLOW_INTERNAL_HEX_ORDERING_H
#define HEXFLOW_INTERNAL_HEX_ORDERING_H

/// \file internal/hex_ordering.h
/// The one hexahedron vertex ordering of hexflow (VTK's, see
/// `Hex_mesh_data.h`) and the tables that go with it. Every converter to or
/// from another ordering lives here.

#include <array>

namespace hexflow {
namespace internal {

/// Corner table: for corner i, its three edge neighbours (e1, e2, e3) in the
/// order that makes det(x_e1 - x_i, x_e2 - x_i, x_e3 - x_i) > 0 for a
/// positively oriented hexahedron (the same table as the paper's Fig. 7 and
/// as hexeval).
constexpr std::array<std::array<int, 3>, 8> corner_neighbors = {{
    {{1, 3, 4}}, {{2, 0, 5}}, {{3, 1, 6}}, {{0, 2, 7}},
    {{7, 5, 0}}, {{4, 6, 1}}, {{5, 7, 2}}, {{6, 4, 3}}}};

/// The six faces, each listed so that its right-hand normal points out of a
/// positively oriented hexahedron.
constexpr std::array<std::array<int, 4>, 6> hex_faces = {{
    {{0, 3, 2, 1}}, {{4, 5, 6, 7}}, {{0, 1, 5, 4}},
    {{1, 2, 6, 5}}, {{2, 3, 7, 6}}, {{3, 0, 4, 7}}}};

/// The twelve edges.
constexpr std::array<std::array<int, 2>, 12> hex_edges = {{
    {{0, 1}}, {{1, 2}}, {{2, 3}}, {{3, 0}},
    {{4, 5}}, {{5, 6}}, {{6, 7}}, {{7, 4}},
    {{0, 4}}, {{1, 5}}, {{2, 6}}, {{3, 7}}}};

/// The corner diagonally opposite corner i in the hexahedron.
constexpr std::array<int, 8> opposite_corner = {{6, 7, 4, 5, 2, 3, 0, 1}};

/// Parametric coordinates (u, v, w) in {0,1}^3 of each corner.
constexpr std::array<std::array<int, 3>, 8> corner_uvw = {{
    {{0, 0, 0}}, {{1, 0, 0}}, {{1, 1, 0}}, {{0, 1, 0}},
    {{0, 0, 1}}, {{1, 0, 1}}, {{1, 1, 1}}, {{0, 1, 1}}}};

/// The mirror image of an ordering: swapping the bottom and top faces turns a
/// negatively oriented hexahedron into a positively oriented one.
constexpr std::array<int, 8> reorient_permutation = {{4, 5, 6, 7, 0, 1, 2, 3}};

/// Position in VTK order of each vertex of CGAL's `make_hexahedron(h0..h7)`
/// (Linear_cell_complex_base.h draws 0-1-2-3 at the bottom, 5 above 0,
/// 6 above 1, 7 above 2, 4 above 3).
constexpr std::array<int, 8> cgal_from_vtk = {{0, 1, 2, 3, 7, 4, 5, 6}};

/// Gmsh and MEDIT use the VTK ordering for linear hexahedra.
constexpr std::array<int, 8> gmsh_from_vtk = {{0, 1, 2, 3, 4, 5, 6, 7}};

} // namespace internal
} // namespace hexflow

#endif
