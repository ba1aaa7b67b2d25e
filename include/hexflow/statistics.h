#ifndef HEXFLOW_STATISTICS_H
#define HEXFLOW_STATISTICS_H

/// \file statistics.h
/// Quality statistics in the form of the paper's Tables 1-3, for the whole
/// mesh and per material, and their JSON and text renderings.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>

#include <map>
#include <string>
#include <vector>

namespace hexflow {

/// Counts of values per bin, as the paper's tables: `negative` counts v < 0;
/// bin k counts edges[k] <= v < edges[k+1], the last bin closed
/// (v <= edges.back() + 1e-12, as hexeval's `hist`).
struct Histogram {
  std::vector<double> edges;          ///< e.g. {0, 0.2, 0.6, 1.0}
  std::size_t negative = 0;
  std::vector<std::size_t> counts;    ///< edges.size() - 1 bins
};

/// The histogram of `values` over `edges` (at least two, increasing), with
/// the rule above: bin k counts edges[k] <= v < edges[k+1] and the last bin
/// edges[n-2] <= v <= edges[n-1] + 1e-12 (as hexeval).
Histogram histogram(const std::vector<double>& values, const std::vector<double>& edges);

/// Statistics of a set of corner (scaled) Jacobians.
struct Jacobian_statistics {
  std::size_t corners = 0;   ///< number of corners measured
  double min = 0, max = 0, mean = 0;  ///< of the scaled Jacobian (0 when no corners)
  std::size_t negative = 0;  ///< corners with a negative Jacobian
  Histogram bins;            ///< hexes: Table 3's {0, 0.2, 0.6, 1}; quads: Table 2's {0, 0.2, ..., 1}
  Histogram fine_bins;       ///< {0, 0.2, 0.4, 0.6, 0.8, 1}
  double condition_min = 0, condition_max = 0;  ///< hex corners only: finite min, max (may be inf)
  std::size_t elements_with_negative_corner = 0;
};

/// Statistics of one material.
struct Material_statistics {
  int material = 0;
  std::size_t hexes = 0;
  Jacobian_statistics hex;
  double volume = 0;            ///< exact trilinear volume
  std::size_t boundary_quads = 0;  ///< boundary quads with this material on one side
  Jacobian_statistics quad;     ///< corners of those quads
  double boundary_area = 0;
};

/// Statistics of a whole segmented mesh.
struct Mesh_statistics {
  std::size_t vertices = 0, hexes = 0;
  std::vector<int> materials;   ///< sorted
  Jacobian_statistics hex;
  Jacobian_statistics quad;
  double volume = 0;
  std::map<int, double> volume_by_material;
  double boundary_area = 0;
  std::size_t boundary_quads = 0, patches = 0, curves = 0, fixed_vertices = 0;
  std::size_t interior_vertices = 0, surface_vertices = 0, curve_vertices = 0;
  std::vector<Material_statistics> per_material;  ///< in `materials` order
};

/// Computes all statistics of `mesh` whose boundary is `boundary`. The
/// corner metrics and volumes are computed in parallel (TBB), the sums in
/// hex and quad order: the same figures for any number of threads.
Mesh_statistics compute_statistics(const Hex_mesh_data& mesh, const Boundary_data& boundary);

/// JSON object with (at least) the keys `vertices`, `hexes`, `materials`,
/// `hex.scaled_jacobian.{min,max,mean}`, `hex.negative_corners`, `hex.bins`,
/// `hex.condition.{min,max}`, `quad.scaled_jacobian.{min,max}`,
/// `quad.negative_corners`, `quad.bins`, `volume`, `volume_by_material`,
/// `boundary.{quads,patches,curves,fixed_vertices,area}`,
/// `vertex_classes.{fixed,curve,surface,interior}`, `per_material`.
/// Infinite values are written as the string "inf".
std::string to_json(const Mesh_statistics& s, int indent = 2);

/// Plain-text tables in the layout of the paper's Tables 2 and 3.
std::string to_text(const Mesh_statistics& s);

} // namespace hexflow

#endif
