// Quad pillowing of a classified Quad_surface (paper Sec. 4.1, Fig. 2): a
// front over pillow_quad_patches() that keeps the patches' materials, the
// hex ids of the existing quads and the fixed vertices, and classifies the
// pillowed surface again.

#include <hexflow/improve_surface.h>

#include <algorithm>
#include <map>

namespace hexflow {
namespace {

/// Pillowing a fan at a non-manifold edge (four quads at one edge, two of
/// them in one patch: voxel grains touching across an edge) gives a vertex
/// with only two quads of its patch that share both of its edges there: a
/// doublet in the paper's first sense (two quads sharing two edges), with
/// corners of opposite sign at that vertex whatever the positions. The two
/// quads lie on each other (a fold); they are replaced by the one quad of
/// their union, which drops the vertex from that patch. Repeated until none
/// is left; returns how many pairs were merged.
std::size_t merge_folded_pairs(Patched_quad_mesh& m, std::size_t first_new) {
  std::size_t merged = 0;
  for (bool again = true; again;) {
    again = false;
    std::map<std::pair<Index, int>, std::vector<std::size_t>> at;  // (vertex, patch) -> quads
    for (std::size_t i = first_new; i < m.quads.size(); ++i)
      for (Index v : m.quads[i]) at[{v, m.patch[i]}];
    for (std::size_t i = 0; i < m.quads.size(); ++i)
      for (Index v : m.quads[i]) {
        auto it = at.find({v, m.patch[i]});
        if (it != at.end()) it->second.push_back(i);
      }
    std::vector<char> dead(m.quads.size(), 0);
    std::vector<std::array<Index, 4>> added;
    std::vector<int> added_patch;
    for (const auto& [key, qs] : at) {
      if (qs.size() != 2 || dead[qs[0]] || dead[qs[1]]) continue;
      const Index v = key.first;
      const auto& a = m.quads[qs[0]];
      const auto& b = m.quads[qs[1]];
      const int ja = static_cast<int>(std::find(a.begin(), a.end(), v) - a.begin());
      const int jb = static_cast<int>(std::find(b.begin(), b.end(), v) - b.begin());
      // a = (v, p, x, q), b must be (v, q, y, p): both edges of v shared.
      const Index p = a[(ja + 1) % 4], x = a[(ja + 2) % 4], q = a[(ja + 3) % 4];
      const Index bq = b[(jb + 1) % 4], y = b[(jb + 2) % 4], bp = b[(jb + 3) % 4];
      if (bq != q || bp != p || x == y) continue;
      // The union's border: p -> x -> q (from a), q -> y -> p (from b).
      added.push_back({{p, x, q, y}});
      added_patch.push_back(key.second);
      dead[qs[0]] = dead[qs[1]] = 1;
      ++merged;
      again = true;
    }
    if (!again) break;
    std::size_t kept_old = 0;
    for (std::size_t i = 0; i < first_new; ++i) kept_old += !dead[i];
    first_new = kept_old;
    Patched_quad_mesh out;
    out.points = std::move(m.points);
    for (std::size_t i = 0; i < m.quads.size(); ++i)
      if (!dead[i]) {
        out.quads.push_back(m.quads[i]);
        out.patch.push_back(m.patch[i]);
      }
    for (std::size_t k = 0; k < added.size(); ++k) {
      out.quads.push_back(added[k]);
      out.patch.push_back(added_patch[k]);
    }
    m = std::move(out);
  }
  return merged;
}

} // namespace

Quad_pillow_report pillow_quad_surface(Quad_surface& surface, const Quad_pillow_parameters& parameters) {
  Quad_pillow_report r;
  const std::string bad = check_quad_surface(surface);
  if (!bad.empty()) {
    r.status = Status::invalid_input;
    r.message = "pillow_quad_surface: " + bad;
    return r;
  }
  Patched_quad_mesh m;
  m.points = surface.points;
  m.quads.reserve(surface.quads.size());
  m.patch.reserve(surface.quads.size());
  for (const Boundary_quad& q : surface.quads) {
    m.quads.push_back(q.vertices);
    m.patch.push_back(q.patch);
  }
  r = pillow_quad_patches(m, parameters);
  if (!r.ok() || parameters.dry_run || r.new_quads == 0) return r;
  // Only the quads cut from the original ones keep their hex ids: mark
  // them before merging reorders the list.
  std::map<std::array<Index, 4>, std::pair<Index, Index>> hex_of;
  for (std::size_t i = 0; i < surface.quads.size(); ++i)
    hex_of[m.quads[i]] = {surface.quads[i].hex, surface.quads[i].other_hex};
  const std::size_t merged = merge_folded_pairs(m, surface.quads.size());
  if (merged > 0) {
    r.new_quads -= merged;  // two quads out, one in, per pair
    r.message = std::to_string(merged) + " folded quad pairs (two quads sharing two edges) merged";
    const auto curves = quad_curve_edges(m);
    r.doublets_after = 0;
    for (const auto& q : m.quads) {
      int c = 0;
      for (int k = 0; k < 4; ++k) {
        const Index a = std::min(q[k], q[(k + 1) % 4]), b = std::max(q[k], q[(k + 1) % 4]);
        c += std::binary_search(curves.begin(), curves.end(), std::make_pair(a, b));
      }
      r.doublets_after += c >= 2;
    }
  }

  Quad_surface out;
  out.points = std::move(m.points);
  out.patches = surface.patches;
  out.quads.resize(m.quads.size());
  for (std::size_t i = 0; i < m.quads.size(); ++i) {
    Boundary_quad& q = out.quads[i];
    q.vertices = m.quads[i];
    q.patch = m.patch[i];
    const auto h = hex_of.find(m.quads[i]);  // a kept (possibly shrunk) quad: same hexes
    if (h != hex_of.end()) {
      q.hex = h->second.first;
      q.other_hex = h->second.second;
    }
  }
  Surface_classification_options options;
  for (std::size_t v = 0; v < surface.vertex_class.size(); ++v)
    if (surface.vertex_class[v] == Vertex_class::fixed) options.fixed_vertices.push_back(static_cast<Index>(v));
  const Surface_build_report c = classify_quad_surface(out, options);
  if (!c.ok()) {
    r.status = Status::invalid_input;
    r.message = "pillow_quad_surface: the pillowed surface was refused: " + c.message;
    return r;
  }
  surface = std::move(out);
  return r;
}

} // namespace hexflow
