#ifndef HEXFLOW_TEST_CORNER_PAIRS_H
#define HEXFLOW_TEST_CORNER_PAIRS_H

// Test helper: locked corner pairs of a hex mesh.

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/internal/hex_ordering.h>

#include <algorithm>
#include <array>
#include <map>

namespace hexflow_test {

/// Corner pairs (v; a, b), a vertex with two of its edge neighbours in one
/// hex, that more than two hexes share. In a conforming mesh a corner pair is
/// the corner of one face, so of at most two hexes; more means two faces share
/// the edges va and vb, and the corners of those hexes at v are flat wherever
/// the vertices go (a, v and b must be collinear).
inline std::size_t locked_corner_pairs(const hexflow::Hex_mesh_data& d) {
  std::map<std::array<hexflow::Index, 3>, int> count;
  for (const hexflow::Hex& h : d.hexes)
    for (std::size_t c = 0; c < 8; ++c) {
      const auto& nb = hexflow::internal::corner_neighbors[c];
      for (std::size_t i = 0; i < 3; ++i)
        for (std::size_t j = i + 1; j < 3; ++j) {
          const hexflow::Index a = h[static_cast<std::size_t>(nb[i])], b = h[static_cast<std::size_t>(nb[j])];
          ++count[{{h[c], std::min(a, b), std::max(a, b)}}];
        }
    }
  std::size_t n = 0;
  for (const auto& e : count) n += e.second > 2;
  return n;
}

} // namespace hexflow_test

#endif
