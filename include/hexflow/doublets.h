#ifndef HEXFLOW_DOUBLETS_H
#define HEXFLOW_DOUBLETS_H

/// \file doublets.h
/// Counting the doublets that pillowing removes (paper Sec. 4.1): hexes with
/// two or more faces on one boundary patch, and boundary quads with two or
/// more edges on boundary curves. Flat arrays only.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>

#include <vector>

namespace hexflow {

/// Doublet counts of a decomposed mesh.
struct Doublet_counts {
  std::size_t hexes_with_two_faces_on_one_patch = 0;
  std::size_t hexes_with_two_boundary_faces = 0;  ///< on any patches (for information)
  std::size_t quads_with_two_curve_edges = 0;
  std::vector<Index> doublet_hexes;               ///< the hexes of the first count, sorted
};

/// Counts the doublets of `boundary` (a decomposition of a mesh with
/// `number_of_hexes` hexes).
Doublet_counts count_doublets(std::size_t number_of_hexes, const Boundary_data& boundary);

/// The curve edges of `boundary` as sorted vertex pairs (a < b), sorted.
std::vector<std::pair<Index, Index>> curve_edges(const Boundary_data& boundary);

} // namespace hexflow

#endif
