#include <hexflow/doublets.h>

#include <algorithm>
#include <map>

namespace hexflow {

std::vector<std::pair<Index, Index>> curve_edges(const Boundary_data& boundary) {
  std::vector<std::pair<Index, Index>> e;
  for (const Curve& c : boundary.curves)
    for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i)
      e.emplace_back(std::min(c.vertices[i], c.vertices[i + 1]), std::max(c.vertices[i], c.vertices[i + 1]));
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

Doublet_counts count_doublets(std::size_t number_of_hexes, const Boundary_data& boundary) {
  Doublet_counts d;
  // (hex, patch) -> faces; hex -> boundary faces.
  std::vector<std::pair<Index, int>> hp;
  hp.reserve(boundary.quads.size() * 2);
  std::vector<int> faces(number_of_hexes, 0);
  for (const Boundary_quad& q : boundary.quads) {
    for (Index h : {q.hex, q.other_hex}) {
      if (h < 0) continue;
      hp.emplace_back(h, q.patch);
      ++faces[static_cast<std::size_t>(h)];
    }
  }
  std::sort(hp.begin(), hp.end());
  for (std::size_t i = 0; i + 1 < hp.size(); ++i)
    if (hp[i] == hp[i + 1] && (d.doublet_hexes.empty() || d.doublet_hexes.back() != hp[i].first))
      d.doublet_hexes.push_back(hp[i].first);
  d.hexes_with_two_faces_on_one_patch = d.doublet_hexes.size();
  for (int f : faces) d.hexes_with_two_boundary_faces += f >= 2;
  const auto ce = curve_edges(boundary);
  for (const Boundary_quad& q : boundary.quads) {
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      const auto e = std::minmax(q.vertices[k], q.vertices[(k + 1) % 4]);
      n += std::binary_search(ce.begin(), ce.end(), std::pair<Index, Index>(e.first, e.second));
    }
    d.quads_with_two_curve_edges += n >= 2;
  }
  return d;
}

} // namespace hexflow
