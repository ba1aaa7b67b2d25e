#ifndef HEXFLOW_INTERNAL_BOUNDARY_DECOMPOSER_H
#define HEXFLOW_INTERNAL_BOUNDARY_DECOMPOSER_H

/// \file internal/Boundary_decomposer.h
/// The machinery behind `decompose_boundary()`.

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace hexflow {
namespace internal {

/// A boundary edge and the boundary quads around it.
struct Boundary_edge {
  Index a = -1, b = -1;          ///< vertex ids, a < b
  std::vector<int> quads;        ///< boundary quads incident to the edge, in turning order
  std::vector<int> patches;      ///< sorted distinct patches of those quads
  bool crease = false;           ///< split by the feature angle
  bool curve = false;            ///< a curve edge
};

class Boundary_decomposer {
public:
  Boundary_decomposer(const Segmented_hex_mesh& mesh, const Decomposition_options& options)
      : mesh_(mesh), lcc_(mesh.lcc()), options_(options) {}

  /// Runs every step; throws Input_error on a map that is not a hex mesh.
  void run(Boundary_data& out, Decomposition_report& report);

  /// The boundary edges found by the last run (for the operations that need
  /// them, e.g. pillowing's non-manifold edges).
  const std::vector<Boundary_edge>& edges() const { return edges_; }

private:
  void collect_quads(Boundary_data& out, Decomposition_report& report);
  void find_box_sides(Boundary_data& out);
  void collect_edges(Boundary_data& out);
  void build_patches(Boundary_data& out, Decomposition_report& report);
  void classify_vertices(Boundary_data& out, Decomposition_report& report);
  void trace_curves(Boundary_data& out, Decomposition_report& report);

  int quad_of(Dart_const_handle d) const {
    auto it = quad_of_dart_.find(&*d);
    return it == quad_of_dart_.end() ? -1 : it->second;
  }
  void turn_around_edge(Dart_const_handle d, std::vector<int>& quads) const;

  const Segmented_hex_mesh& mesh_;
  const Lcc& lcc_;
  Decomposition_options options_;
  std::unordered_map<const void*, int> quad_of_dart_;  ///< darts of boundary faces, both sides
  std::vector<Dart_const_handle> quad_dart_;           ///< a dart of each quad (its own side)
  std::vector<int> quad_side_;                         ///< box side of each skin quad
  std::vector<Boundary_edge> edges_;
};

} // namespace internal
} // namespace hexflow

#endif
