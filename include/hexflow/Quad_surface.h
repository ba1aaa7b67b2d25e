#ifndef HEXFLOW_QUAD_SURFACE_H
#define HEXFLOW_QUAD_SURFACE_H

/// \file Quad_surface.h
/// The boundary quad mesh the fairing stages work on (paper Sec. 4.2-4.5), as
/// flat arrays: points by vertex id, oriented quads with their patch, one
/// vertex class per vertex and the curves. Built from a segmented hex mesh
/// and its decomposition (`make_quad_surface()`: the vertex ids are the hex
/// mesh's, so that moved points can be written straight back), or from bare
/// quads with patch ids (a file, a generator: `classify_quad_surface()`
/// derives the classes and curves with the rules of `decompose_boundary()`).
/// No CGAL, no Eigen in this header.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/Status.h>

#include <string>
#include <vector>

namespace hexflow {

/// A quad surface with its patches and curves.
///
/// Invariants (checked by every fairing operation at its entry, which
/// refuses the surface with `Status::invalid_input` otherwise):
/// `vertex_class`, `vertex_curve` and `vertex_patch` have one entry per
/// point; every quad has four distinct vertex indices in range and a patch
/// in `[0, patches.size())`; the quads of one patch are consistently
/// oriented (right-hand normal out of the patch's `material` side); curves
/// are chains of curve vertices ended by fixed vertices (or closed loops).
/// Points that are on no quad are `Vertex_class::interior` and never move.
/// The vertices of a quad whose patch lies on a side of the bounding box
/// (`Patch::box_side`) never move along that side's axis, in every fairing
/// operation: the box's sides stay planes and its corners stay put.
struct Quad_surface {
  std::vector<Point_3d> points;        ///< by vertex id (the hex mesh's ids when built from one)
  std::vector<Boundary_quad> quads;    ///< vertices and patch; `hex`/`other_hex` are -1 when not from a hex mesh
  std::vector<Patch> patches;          ///< material pair of each patch (material -1: unknown side)
  std::vector<Curve> curves;           ///< as in `Boundary_data`
  std::vector<Vertex_class> vertex_class;  ///< one per point
  std::vector<int> vertex_curve;       ///< curve of each curve vertex, -1 otherwise
  std::vector<int> vertex_patch;       ///< patch of each surface vertex, -1 otherwise

  std::size_t number_of_vertices() const { return points.size(); }
  std::size_t number_of_quads() const { return quads.size(); }
  std::size_t count(Vertex_class c) const {
    std::size_t n = 0;
    for (Vertex_class v : vertex_class) n += (v == c);
    return n;
  }
};

/// What building or classifying a surface found.
struct Surface_build_report {
  Status status = Status::success;
  std::string message;          ///< "quad 12: ..." when refused
  std::size_t quads = 0, patches = 0, curves = 0, closed_curves = 0;
  std::size_t fixed = 0, curve = 0, surface = 0;  ///< vertex classes (the rest is interior)
  std::size_t non_manifold_edges = 0;  ///< edges with 3 or more quads
  std::size_t border_edges = 0;        ///< edges with one quad (an open surface)
  bool ok() const { return status == Status::success; }
};

/// The boundary of a decomposed hex mesh as a quad surface: all of
/// `mesh.points` (same ids), `boundary.quads`, `patches`, `curves` and vertex
/// classes copied. Refused (invalid_input, `surface` cleared) when the sizes
/// of `boundary` do not match `mesh` or a quad has an index out of range.
Surface_build_report make_quad_surface(const Hex_mesh_data& mesh, const Boundary_data& boundary,
                                       Quad_surface& surface);

/// Options of `classify_quad_surface()`.
struct Surface_classification_options {
  /// Vertices made fixed in addition to those the rules find (e.g. the
  /// corners of an open patch, so that its border curves keep them). Default: none.
  std::vector<Index> fixed_vertices;
};

/// Fills `vertex_class`, `vertex_curve`, `vertex_patch` and `curves` of
/// `surface` from its points, quads and patch ids (and adds `patches`
/// entries, material 0 inside / -1 outside, when there are fewer than the
/// largest patch id + 1). The rules of `decompose_boundary()` on the quads
/// alone:
/// - curve edges: edges with other than two quads, or whose two quads are in
///   different patches;
/// - fixed vertices: one or three or more curve edges, two curve edges whose
///   quads' patch sets differ, quads in patches other than those of its curve
///   edges, or (with no curve edge) quads forming more than one fan; plus
///   `options.fixed_vertices`;
/// - curves: maximal chains of curve edges through curve vertices, split at
///   fixed vertices; chains without a fixed vertex are closed.
/// Deterministic: curves start at fixed vertices in increasing id, then the
/// remaining loops at their smallest vertex. Refused (invalid_input, the
/// classification left empty) for a bad index, a repeated vertex in a quad,
/// a negative patch id or a non-finite coordinate of a quad vertex.
Surface_build_report classify_quad_surface(Quad_surface& surface,
                                           const Surface_classification_options& options =
                                               Surface_classification_options());

/// Checks the invariants listed at `Quad_surface`; empty string when they
/// hold, else the first problem ("quad 12: vertex 7 repeated").
std::string check_quad_surface(const Quad_surface& surface);

} // namespace hexflow

#endif
