// Pillowing of segmented hex meshes (Algorithm 1 of the paper).
//
// Done by computing the new connectivity and rebuilding the LCC: the
// combinatorial map supplies the face adjacency (3-sewing) and the boundary
// decomposition; the new hexes, the reconnected shrink-set hexes and the
// copied vertices are computed on flat arrays; the map is then rebuilt by
// `build_segmented_hex_mesh`, which re-validates conformity. CGAL 5.5 has no
// hex-preserving insertion operation (its `insert_cell_*` turn neighbouring
// hexes into 7-faced volumes), and a rebuild is linear and proves the result
// valid by construction of the checks it already has.

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/doublets.h>
#include <hexflow/internal/Region_pillower.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/internal/lcc_hex_darts.h>
#include <hexflow/pillow.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>

namespace hexflow {
namespace internal {

namespace {

/// A unit normal along a coordinate axis (to rounding): a voxel staircase's face.
bool axis_aligned(const Point_3d& n) { return std::max({std::fabs(n[0]), std::fabs(n[1]), std::fabs(n[2])}) > 0.999; }

struct Dsu {
  std::vector<int> p;
  explicit Dsu(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int i) { while (p[i] != i) { p[i] = p[p[i]]; i = p[i]; } return i; }
  void unite(int a, int b) { a = find(a); b = find(b); if (a != b) p[std::max(a, b)] = std::min(a, b); }
};

/// The test of `Lcc::is_volume_combinatorial_hexahedron` (CGAL 5.5), without
/// its 15 marking orbit traversals (`belong_to_same_cell<2,1>`): the six faces
/// reached from `d1` the same way must be closed beta1 cycles of 4 darts,
/// pairwise distinct, and 2-sewn as in a hexahedron.
bool is_combinatorial_hexahedron(const Lcc& lcc, Dart_const_handle d1) {
  const Dart_const_handle null = lcc.null_dart_handle;
  Dart_const_handle f[6];
  f[0] = d1;
  f[1] = lcc.beta(d1, 1, 1, 2);
  f[2] = lcc.beta(f[1], 1, 1, 2);
  f[3] = lcc.beta(f[2], 1, 1, 2);
  f[4] = lcc.beta(d1, 0, 2);
  f[5] = lcc.beta(f[3], 1, 2);
  for (Dart_const_handle x : f)
    if (x == null) return false;
  Dart_const_handle cycle[6][4];
  for (int i = 0; i < 6; ++i) {
    Dart_const_handle cur = f[i];
    int n = 0;
    do {
      if (n == 4 || cur == null) return false;
      cycle[i][n++] = cur;
      cur = lcc.beta(cur, 1);
    } while (cur != f[i]);
    if (n != 4) return false;
  }
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j)
      for (int k = 0; k < 4; ++k)
        if (cycle[i][k] == f[j]) return false;
  const Dart_const_handle d2 = f[1], d3 = f[2], d4 = f[3], d5 = f[4], d6 = f[5];
  return lcc.beta(d1, 2) == lcc.beta(d4, 1, 1) && lcc.beta(d1, 1, 2) == lcc.beta(d6, 0) &&
         lcc.beta(d3, 1, 2) == lcc.beta(d6, 1) && lcc.beta(d3, 0, 2) == lcc.beta(d5, 1, 1) &&
         lcc.beta(d6, 1, 1, 2) == lcc.beta(d2, 1) && lcc.beta(d5, 0, 2) == lcc.beta(d4, 0) &&
         lcc.beta(d5, 1, 2) == lcc.beta(d2, 0);
}

std::uint64_t edge_key(Index a, Index b, std::uint64_t n) {
  if (a > b) std::swap(a, b);
  return static_cast<std::uint64_t>(a) * n + static_cast<std::uint64_t>(b);
}

} // namespace

/// The machinery of `pillow()`.
class Hex_pillower {
public:
  Hex_pillower(const Segmented_hex_mesh& mesh, const Pillow_parameters& p) : mesh_(mesh), par_(p) {}

  /// Checks the map; fills the arrays and the face adjacency.
  void prepare() {
    const Lcc& lcc = mesh_.lcc();
    for (std::size_t h = 0; h < mesh_.number_of_hexes(); ++h)
      if (!is_combinatorial_hexahedron(lcc, mesh_.hex_dart(static_cast<Index>(h))))
        throw Input_error("hex " + std::to_string(h) + ": the volume is not a combinatorial hexahedron");
    data_ = to_hex_mesh_data(mesh_);
    const std::size_t nh = data_.hexes.size();
    nbr_.assign(nh, {{-1, -1, -1, -1, -1, -1}});
    const auto& t = lcc_hex_tables();
    // Face adjacency from the map: the dart of VTK face f of hex h runs along
    // the face's own beta1 cycle, hence the edge (f[1] -> f[0]) when cycles run inward.
    std::unordered_map<std::uint64_t, Index> free_faces;
    for (std::size_t h = 0; h < nh; ++h) {
      Dart_const_handle d1 = mesh_.hex_dart(static_cast<Index>(h));  // checked above
      const auto darts = hex_darts(lcc, d1);
      const Index id = mesh_.hex_id(d1);
      for (int f = 0; f < 6; ++f) {
        const auto& fc = hex_faces[f];
        const int k = t.faces_inward ? t.dart_of_edge[fc[1]][fc[0]] : t.dart_of_edge[fc[0]][fc[1]];
        Dart_const_handle d = darts[k];
        if (!lcc.is_free<3>(d)) {
          nbr_[static_cast<std::size_t>(id)][f] = mesh_.hex_id(lcc.beta<3>(d));
          continue;
        }
        // Conformity: a 3-free face must not coincide with another one.
        std::array<Index, 4> key;
        for (int c = 0; c < 4; ++c) key[c] = data_.hexes[static_cast<std::size_t>(id)][fc[c]];
        std::sort(key.begin(), key.end());
        std::uint64_t hsh = 1469598103934665603ULL;
        for (Index v : key) hsh = (hsh ^ static_cast<std::uint64_t>(v)) * 1099511628211ULL;
        auto [it, inserted] = free_faces.emplace(hsh, 6 * id + f);
        if (!inserted) {
          const Index g = it->second;
          std::array<Index, 4> other;
          for (int c = 0; c < 4; ++c) other[c] = data_.hexes[static_cast<std::size_t>(g / 6)][hex_faces[g % 6][c]];
          std::sort(other.begin(), other.end());
          if (other == key)
            throw Input_error("hexes " + std::to_string(g / 6) + " and " + std::to_string(id) +
                              " have a face with the same vertices that is not shared (not 3-sewn): the mesh is "
                              "non-conforming");
        }
      }
    }
    // Components: hexes of one material connected through shared faces.
    Dsu dsu(nh);
    for (std::size_t h = 0; h < nh; ++h)
      for (Index g : nbr_[h])
        if (g >= 0 && data_.materials[static_cast<std::size_t>(g)] == data_.materials[h]) dsu.unite(static_cast<int>(h), static_cast<int>(g));
    component_.assign(nh, -1);
    std::vector<int> id_of_root(nh, -1);
    for (std::size_t h = 0; h < nh; ++h) {
      const int r = dsu.find(static_cast<int>(h));
      if (id_of_root[static_cast<std::size_t>(r)] < 0) id_of_root[static_cast<std::size_t>(r)] = components_++;
      component_[h] = id_of_root[static_cast<std::size_t>(r)];
    }
    label_ = component_;
    labels_ = components_;
    split_.assign(nh, 0);
  }

  /// Region mode (`pillow_regions()`): the regions are `labels` (-1: none)
  /// instead of the material components, faces on the outer skin are not
  /// layer faces, and copies of the boundary vertices of `before` are placed
  /// on the boundary; a cluster whose slide enters one of its layer quads by
  /// less than `min_slide_entry` (cosine with the inward normal) stays out.
  void set_regions(std::vector<int> labels, const Boundary_data& before, double min_slide_entry,
                   bool off_diagonal_slides) {
    if (labels.size() != data_.hexes.size()) throw Input_error("pillow: one region label per hex is needed");
    region_mode_ = true;
    min_slide_entry_ = min_slide_entry;
    off_diagonal_slides_ = off_diagonal_slides;
    label_ = std::move(labels);
    labels_ = 0;
    for (int l : label_) labels_ = std::max(labels_, l + 1);
    before_ = &before;
  }

  /// Whether face f of shrink-set hex h is on the layer.
  bool layer_face(std::size_t h, int f) const {
    const Index g = nbr_[h][f];
    if (g < 0) return !region_mode_;
    return !in_s_[static_cast<std::size_t>(g)] || label_[static_cast<std::size_t>(g)] != label_[h];
  }

  std::size_t components() const { return static_cast<std::size_t>(components_); }
  /// Number of region labels (components in Algorithm 1).
  int labels() const { return labels_; }

  /// The components to pillow.
  std::vector<char> select(const Doublet_counts& doublets) const {
    std::vector<char> sel(components(), 0);
    if (par_.selection == Pillow_selection::all) {
      std::fill(sel.begin(), sel.end(), 1);
    } else if (par_.selection == Pillow_selection::with_doublets) {
      for (Index h : doublets.doublet_hexes) sel[static_cast<std::size_t>(component_[static_cast<std::size_t>(h)])] = 1;
    } else {
      for (std::size_t h = 0; h < data_.hexes.size(); ++h)
        if (std::find(par_.materials.begin(), par_.materials.end(), data_.materials[h]) != par_.materials.end())
          sel[static_cast<std::size_t>(component_[h])] = 1;
    }
    return sel;
  }

  /// Shrink set: hexes of selected components, minus those around edges where
  /// more than two outer-layer quads meet. Returns the outer layer as
  /// (hex, local face) pairs.
  std::vector<std::pair<Index, int>> shrink_set(const std::vector<char>& selected, Pillow_report& report) {
    const std::size_t nh = data_.hexes.size();
    in_s_.assign(nh, 0);
    for (std::size_t h = 0; h < nh; ++h)
      in_s_[h] = (region_mode_ ? label_[h] >= 0 : selected[static_cast<std::size_t>(component_[h])] != 0) &&
                 !(h < forced_out_.size() && forced_out_[h]);
    const std::uint64_t nv = data_.points.size() + 1;
    std::vector<std::pair<Index, int>> layer;
    for (int round = 0;; ++round) {
      layer.clear();
      for (std::size_t h = 0; h < nh; ++h) {
        if (!in_s_[h]) continue;
        for (int f = 0; f < 6; ++f)
          // Faces towards another component (region) are on both layers.
          if (layer_face(h, f)) layer.emplace_back(static_cast<Index>(h), f);
      }
      // Edges of the layer with more than two layer quads (per component).
      std::unordered_map<std::uint64_t, int> count;
      count.reserve(layer.size() * 3);
      auto layer_edges = [&](const std::pair<Index, int>& q, auto&& fn) {
        const Hex& hx = data_.hexes[static_cast<std::size_t>(q.first)];
        const auto& fc = hex_faces[q.second];
        for (int k = 0; k < 4; ++k) fn(hx[fc[k]], hx[fc[(k + 1) % 4]]);
      };
      const std::uint64_t nc = static_cast<std::uint64_t>(labels_) + 1;
      for (const auto& q : layer)
        layer_edges(q, [&](Index a, Index b) {
          ++count[edge_key(a, b, nv) * nc + static_cast<std::uint64_t>(label_[static_cast<std::size_t>(q.first)])];
        });
      std::vector<std::uint64_t> candidates;
      for (const auto& [k, c] : count) if (c > 2) candidates.push_back(k);
      std::sort(candidates.begin(), candidates.end());
      // Such an edge is harmless when the copies of its two end vertices
      // already separate its sheets: group its layer quads by the clusters of
      // their hexes at both ends; each group must hold exactly two quads.
      // Where only one end separates them the other end's copy joins two
      // faces through the edge: build() finds that (locked_clusters()), once
      // the saddle splits, which often separate such sheets, are done.
      std::unordered_map<std::uint64_t, std::vector<std::size_t>> quads_at;
      if (!candidates.empty())
        for (std::size_t i = 0; i < layer.size(); ++i)
          layer_edges(layer[i], [&](Index a, Index b) {
            const std::uint64_t k = edge_key(a, b, nv) * nc +
                                    static_cast<std::uint64_t>(label_[static_cast<std::size_t>(layer[i].first)]);
            if (std::binary_search(candidates.begin(), candidates.end(), k)) quads_at[k].push_back(i);
          });
      std::vector<std::uint64_t> bad;
      for (std::uint64_t k : candidates) {
        const std::vector<std::size_t>& qs = quads_at[k];
        const std::uint64_t ek = k / nc;
        const Index a = static_cast<Index>(ek / nv), b = static_cast<Index>(ek % nv);
        std::map<std::pair<int, int>, int> groups;
        for (std::size_t i : qs) {
          const Index h = layer[i].first;
          ++groups[{cluster_of(a, h), cluster_of(b, h)}];
        }
        bool split = true;
        for (const auto& [g, c] : groups) split = split && c == 2;
        if (!split) bad.push_back(k);
      }
      if (bad.empty()) break;
      std::sort(bad.begin(), bad.end());
      // Exclude every hex of the component around each such edge.
      std::size_t removed = 0;
      for (std::size_t h = 0; h < nh; ++h) {
        if (!in_s_[h]) continue;
        const Hex& hx = data_.hexes[h];
        for (const auto& e : hex_edges) {
          const std::uint64_t k = edge_key(hx[e[0]], hx[e[1]], nv) * nc + static_cast<std::uint64_t>(label_[h]);
          if (std::binary_search(bad.begin(), bad.end(), k)) { in_s_[h] = 0; ++removed; break; }
        }
      }
      report.excluded_hexes += removed;
      if (removed == 0 || round > 64) throw Input_error("pillowing: the shrink set could not be made manifold");
    }
    return layer;
  }

  /// Builds the pillowed arrays.
  /// The pillowed arrays; empty, with `unplaceable` filled, when some copy has
  /// no direction that enters every one of its layer quads' hexes (a saddle of
  /// the layer): those clusters must leave the shrink set first.
  Hex_mesh_data build(const std::vector<std::pair<Index, int>>& layer, Pillow_report& report,
                      std::vector<Index>& unplaceable, std::vector<Index>& split) {
    unplaceable.clear();
    split.clear();
    const std::size_t nh = data_.hexes.size();
    // Layer vertices and, per (vertex, shrink-set hex), the cluster of
    // shrink-set hexes around the vertex connected through shrink-set faces.
    std::vector<char> on_layer(data_.points.size(), 0);
    for (const auto& q : layer)
      for (int c : hex_faces[q.second]) on_layer[static_cast<std::size_t>(data_.hexes[static_cast<std::size_t>(q.first)][c])] = 1;
    // vertex -> shrink-set hexes (CSR)
    std::vector<int> start(data_.points.size() + 1, 0);
    for (std::size_t h = 0; h < nh; ++h)
      if (in_s_[h])
        for (Index v : data_.hexes[h]) if (on_layer[static_cast<std::size_t>(v)]) ++start[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < data_.points.size(); ++v) start[v + 1] += start[v];
    std::vector<Index> around(static_cast<std::size_t>(start.back()));
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (std::size_t h = 0; h < nh; ++h)
        if (in_s_[h])
          for (Index v : data_.hexes[h])
            if (on_layer[static_cast<std::size_t>(v)]) around[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<Index>(h);
    }
    // copy_of[(hex, corner)] for shrink-set hexes: the new vertex replacing the corner.
    std::vector<std::array<Index, 8>> copy_of(nh);
    for (auto& a : copy_of) a.fill(-1);
    Hex_mesh_data out;
    out.points = data_.points;
    out.materials = data_.materials;
    out.hexes = data_.hexes;
    struct Copy { Index original; std::vector<Index> hexes; };
    std::vector<Copy> copies;
    for (std::size_t v = 0; v < data_.points.size(); ++v) {
      if (!on_layer[v]) continue;
      const int b = start[v], e = start[v + 1];
      const int n = e - b;
      if (n == 0) continue;  // a layer vertex of excluded hexes only: keeps its place
      Dsu cl(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        const Index h = around[static_cast<std::size_t>(b + i)];
        for (int f = 0; f < 6; ++f) {
          const Index g = nbr_[static_cast<std::size_t>(h)][f];
          if (g < 0 || !in_s_[static_cast<std::size_t>(g)]) continue;
          if (label_[static_cast<std::size_t>(g)] != label_[static_cast<std::size_t>(h)]) continue;
          bool has_v = false;
          for (int c : hex_faces[f]) has_v = has_v || data_.hexes[static_cast<std::size_t>(h)][c] == static_cast<Index>(v);
          if (!has_v) continue;
          for (int j = 0; j < n; ++j) if (around[static_cast<std::size_t>(b + j)] == g) cl.unite(i, j);
        }
      }
      std::vector<Index> new_id(static_cast<std::size_t>(n), -1);
      for (int i = 0; i < n; ++i) {
        const int r = cl.find(i);
        if (new_id[static_cast<std::size_t>(r)] < 0) {
          new_id[static_cast<std::size_t>(r)] = static_cast<Index>(out.points.size());
          out.points.push_back(data_.points[v]);
          copies.push_back({static_cast<Index>(v), {}});
        }
        const Index nid = new_id[static_cast<std::size_t>(r)];
        const Index h = around[static_cast<std::size_t>(b + i)];
        copies[static_cast<std::size_t>(nid) - data_.points.size()].hexes.push_back(h);
        for (int c = 0; c < 8; ++c)
          if (data_.hexes[static_cast<std::size_t>(h)][c] == static_cast<Index>(v)) copy_of[static_cast<std::size_t>(h)][c] = nid;
      }
    }
    // Directions: against the outward normals of the copy's layer quads
    // (the inward normal of the layer); where they cancel, towards the
    // centres of the copy's hexes. Length: `offset` mean edge lengths.
    std::vector<std::vector<Point_3d>> normals(copies.size());
    std::vector<std::vector<Index>> normal_hex(copies.size());  // the hex of each of those layer quads
    // Per copy, the two neighbours at its original of each of its layer
    // quads (the quad's edges at the vertex): its fan of layer quads.
    std::vector<std::vector<std::array<Index, 2>>> fan(copies.size());
    for (const auto& q : layer) {
      const std::size_t h = static_cast<std::size_t>(q.first);
      const auto& fc = hex_faces[q.second];
      for (int k = 0; k < 4; ++k)
        fan[static_cast<std::size_t>(copy_of[h][fc[k]]) - data_.points.size()].push_back(
            {{data_.hexes[h][fc[(k + 3) % 4]], data_.hexes[h][fc[(k + 1) % 4]]}});
      const Point_3d& x0 = data_.points[static_cast<std::size_t>(data_.hexes[h][fc[0]])];
      const Point_3d& x1 = data_.points[static_cast<std::size_t>(data_.hexes[h][fc[1]])];
      const Point_3d& x2 = data_.points[static_cast<std::size_t>(data_.hexes[h][fc[2]])];
      const Point_3d& x3 = data_.points[static_cast<std::size_t>(data_.hexes[h][fc[3]])];
      const double a[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
      const double b[3] = {x3[0] - x1[0], x3[1] - x1[1], x3[2] - x1[2]};
      Point_3d n{{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (l == 0) continue;
      for (double& c : n) c = -c / l;  // inward
      for (int k = 0; k < 4; ++k) {
        const std::size_t c = static_cast<std::size_t>(copy_of[h][fc[k]]) - data_.points.size();
        normals[c].push_back(n);
        normal_hex[c].push_back(static_cast<Index>(h));
      }
    }
    std::vector<double> step(copies.size());
    std::vector<Point_3d> dir(copies.size());
    // Region mode: copies of boundary vertices stay on the boundary. kind 1:
    // on the boundary edge from the vertex to target[i][0], at the fraction
    // step[i]; kind 2: inside the boundary quad (vertex, target 0, 2, 1) at
    // its bilinear point (step[i], step[i]); kind 3: the same quad's point
    // (ratio[i][0] step[i], ratio[i][1] step[i]); kind 0: vertex + step * dir.
    std::vector<int> kind(copies.size(), 0);
    std::vector<std::array<Point_3d, 3>> target(copies.size());
    std::vector<std::array<double, 2>> ratio(copies.size(), {{1, 1}});  // kind 3: the bilinear parameters / step
    std::unordered_map<Index, std::vector<std::size_t>> quads_at_vertex;
    if (region_mode_)
      for (std::size_t qi = 0; qi < before_->quads.size(); ++qi)
        for (Index v : before_->quads[qi].vertices)
          if (on_layer[static_cast<std::size_t>(v)] && before_->vertex_class[static_cast<std::size_t>(v)] != Vertex_class::interior)
            quads_at_vertex[v].push_back(qi);
    for (std::size_t i = 0; i < copies.size(); ++i) {
      const Point_3d& x = data_.points[static_cast<std::size_t>(copies[i].original)];
      Point_3d d{{0, 0, 0}};
      double len = 0, shortest = 1e300;
      int edges = 0;
      for (Index h : copies[i].hexes) {
        const Hex& hx = data_.hexes[static_cast<std::size_t>(h)];
        Point_3d c{{0, 0, 0}};
        for (Index v : hx) for (int k = 0; k < 3; ++k) c[k] += data_.points[static_cast<std::size_t>(v)][k] / 8;
        for (int k = 0; k < 3; ++k) d[k] += c[k] - x[k];
        for (const auto& e : hex_edges) {
          const Index a = hx[e[0]], bb = hx[e[1]];
          if (a != copies[i].original && bb != copies[i].original) continue;
          const Point_3d& p = data_.points[static_cast<std::size_t>(a)];
          const Point_3d& q = data_.points[static_cast<std::size_t>(bb)];
          const double l = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
          len += l;
          shortest = std::min(shortest, l);
          ++edges;
        }
      }
      // The direction that best enters every layer quad of the copy:
      // maximise the smallest dot product with their inward normals over a
      // few candidates (their sum, each normal, each pair's sum, the centre).
      const std::vector<Point_3d>& ns = normals[i];
      std::vector<Point_3d> cand;
      auto add = [&](Point_3d c) {
        const double l = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (l > 1e-12) { for (double& x : c) x /= l; cand.push_back(c); }
      };
      Point_3d sum{{0, 0, 0}};
      for (const Point_3d& n : ns) for (int k = 0; k < 3; ++k) sum[k] += n[k];
      add(sum);
      add(d);
      // The 26 lattice directions: on voxel staircases (axis-aligned normals)
      // they contain the best direction.
      for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
          for (int z = -1; z <= 1; ++z)
            if (x || y || z) add({{double(x), double(y), double(z)}});
      for (std::size_t a = 0; a < ns.size(); ++a) {
        add(ns[a]);
        for (std::size_t b = a + 1; b < ns.size(); ++b) add({{ns[a][0] + ns[b][0], ns[a][1] + ns[b][1], ns[a][2] + ns[b][2]}});
      }
      double best = -2;
      for (const Point_3d& c : cand) {
        double worst = 2;
        for (const Point_3d& n : ns) worst = std::min(worst, c[0] * n[0] + c[1] * n[1] + c[2] * n[2]);
        if (worst > best) { best = worst; dir[i] = c; }
      }
      // Without a direction that at least nearly enters every layer quad
      // (best < -0.1: the layer wraps round the vertex, e.g. two other
      // regions touching there diagonally), the new hexes would stay inverted
      // whatever the later stages do: such clusters leave the shrink set.
      // With `exclude_saddles`, flat staircase saddles (best about 0) too.
      const double needed = par_.exclude_saddles ? 0.2 : -0.1;
      step[i] = par_.offset * (edges > 0 ? len / edges : 0);
      if (region_mode_) {
        // Inside a thin slab (the pillowed layers of Algorithm 1) the mean
        // edge is long against the slab's thickness: stay within half of
        // the shortest edge.
        step[i] = std::min(step[i], 0.5 * shortest);
        if (before_->vertex_class[static_cast<std::size_t>(copies[i].original)] != Vertex_class::interior) {
          // A boundary vertex whose cluster keeps boundary quads that are
          // not layer faces stays on them; one whose boundary quads are all
          // layer faces moves inward as in Algorithm 1.
          double t = step[i];
          const double on_boundary =
              place_on_boundary(copies[i].original, copies[i].hexes, ns, quads_at_vertex, kind[i], target[i], t, ratio[i]);
          if (on_boundary > -2.5) {
            best = on_boundary;
            step[i] = t;
            // A slide that does not enter a layer face (parallel to it, or
            // leaving it) makes that new hex flat or inverted from the start:
            // leave such clusters out (`Pillow_curves_parameters::min_slide_entry`).
            if (best < min_slide_entry_) best = -2;
          }
        }
      }
      // A closed fan of two layer quads (they share both their edges at
      // the vertex) makes the edge from the vertex to its copy an interior
      // edge of only two new hexes, which share two faces: their corners
      // there are flat whatever the placement (a hex doublet inside the
      // mesh). Happens at edges where a material touches itself diagonally.
      if (fan[i].size() <= 2 && closed_fan(fan[i])) best = -2;
      // A saddle at a fixed vertex (Algorithm 1) off a voxel staircase: the
      // vertex never moves and its curves are already smooth there, so the
      // fairing cannot open the flat corners. Each hex whose layer quad the
      // best direction does not enter becomes a region of its own instead:
      // the layer then also runs between it and the rest of its component,
      // and the vertex gets one copy per side. Once per hex (a hex made a
      // region that is still in such a cluster is handled as before). On a
      // staircase (every layer quad at the vertex flat across an axis) the
      // curve fairing turns the curve edges and bends the faces, as at any
      // staircase saddle; split there, the valid first result stops the
      // fairing rounds (measured: interfaces 3-4 times less smoothed).
      if (!region_mode_ && par_.split_fixed_saddles && !ns.empty() && best > -1.5 && best < 0.1 &&
          static_cast<std::size_t>(copies[i].original) < split_vertex_.size() &&
          split_vertex_[static_cast<std::size_t>(copies[i].original)] &&
          !std::all_of(ns.begin(), ns.end(), axis_aligned)) {
        std::size_t added = 0;
        for (std::size_t k = 0; k < ns.size(); ++k) {
          const Index h = normal_hex[i][k];
          if (dir[i][0] * ns[k][0] + dir[i][1] * ns[k][1] + dir[i][2] * ns[k][2] < 0.1 &&
              !split_[static_cast<std::size_t>(h)]) {
            split.push_back(h);
            ++added;
          }
        }
        if (added > 0) continue;
      }
      if (ns.empty() || best < needed)
        unplaceable.insert(unplaceable.end(), copies[i].hexes.begin(), copies[i].hexes.end());
    }
    auto place = [&](std::size_t i) {
      const Point_3d& x = data_.points[static_cast<std::size_t>(copies[i].original)];
      Point_3d& y = out.points[data_.points.size() + i];
      const double t = step[i];
      const auto& tg = target[i];
      if (kind[i] == 1) {
        for (int k = 0; k < 3; ++k) y[k] = x[k] + t * (tg[0][k] - x[k]);
      } else if (kind[i] == 3) {
        const double a = ratio[i][0] * t, c = ratio[i][1] * t;
        for (int k = 0; k < 3; ++k)
          y[k] = (1 - a) * (1 - c) * x[k] + a * (1 - c) * tg[0][k] + a * c * tg[2][k] + (1 - a) * c * tg[1][k];
      } else if (kind[i] == 2) {
        for (int k = 0; k < 3; ++k)
          y[k] = (1 - t) * (1 - t) * x[k] + t * (1 - t) * (tg[0][k] + tg[1][k]) + t * t * tg[2][k];
      } else {
        for (int k = 0; k < 3; ++k) y[k] = x[k] + step[i] * dir[i][k];
      }
    };
    // Reconnect the shrink-set hexes, then one new hex per layer quad:
    // bottom = the copies (inner), top = the layer quad (outer).
    for (std::size_t h = 0; h < nh; ++h)
      if (in_s_[h])
        for (int c = 0; c < 8; ++c)
          if (copy_of[h][c] >= 0) out.hexes[h][c] = copy_of[h][c];
    const std::size_t first_new = out.hexes.size();
    for (const auto& q : layer) {
      const std::size_t h = static_cast<std::size_t>(q.first);
      const auto& fc = hex_faces[q.second];
      Hex nh8;
      for (int k = 0; k < 4; ++k) {
        nh8[k] = copy_of[h][fc[k]];
        nh8[4 + k] = data_.hexes[h][fc[k]];
      }
      // The layer quad is oriented out of h: VTK's bottom face is listed with
      // its normal pointing into the hex, i.e. towards the outer layer.
      out.hexes.push_back(nh8);
      out.materials.push_back(data_.materials[h]);
    }
    // Last, once nothing else is left out or split this round (a split at a
    // saddle often separates the sheets itself).
    if (exclude_locks_ && unplaceable.empty() && split.empty()) locked_clusters(out.hexes, first_new, layer, copy_of, unplaceable);
    if (!unplaceable.empty() || !split.empty()) {
      std::sort(unplaceable.begin(), unplaceable.end());
      unplaceable.erase(std::unique(unplaceable.begin(), unplaceable.end()), unplaceable.end());
      std::sort(split.begin(), split.end());
      split.erase(std::unique(split.begin(), split.end()), split.end());
      return Hex_mesh_data();
    }
    for (std::size_t i = 0; i < copies.size(); ++i) place(i);
    if (region_mode_) {
      // A copy moved inward (not onto the boundary) but beyond the mesh's
      // bounding box is outside the mesh: its new hexes are inverted from
      // the start, and where a thin layer of Algorithm 1 lies along a box
      // side the optimiser only pressed it back onto the side, flat (half
      // the negative corners left on the 1M input). Its offset is halved
      // until it is inside, at most 10 times (tutorial 3).
      const double inf = std::numeric_limits<double>::infinity();
      double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
      for (const Point_3d& x : data_.points)
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], x[k]);
          hi[k] = std::max(hi[k], x[k]);
        }
      double size = 0;
      for (int k = 0; k < 3; ++k) size = std::max(size, hi[k] - lo[k]);
      const double eps = 1e-9 * size;  // the copies on the skin are on a side up to rounding
      auto outside = [&](const Point_3d& y) {
        for (int k = 0; k < 3; ++k)
          if (y[k] < lo[k] - eps || y[k] > hi[k] + eps) return true;
        return false;
      };
      for (std::size_t i = 0; i < copies.size(); ++i)
        for (int k = 0; kind[i] == 0 && k < 10 && outside(out.points[data_.points.size() + i]); ++k) {
          step[i] *= 0.5;
          place(i);
        }
    }
    // Keep the inserted and the reconnected hexes valid: halve the offset at
    // the copies of any hex whose corners lose their sign. Only hexes with a
    // copy among their corners change (the shrink-set hexes touching the
    // layer, and the new ones); the others keep their points, hence their
    // validity. A hex is evaluated again only after one of its copies moved:
    // otherwise it would give the same answer as last time (and a hex that
    // failed always moves its copies).
    const std::size_t nv = data_.points.size();
    auto min_jacobian = [](const Hex_corners& m) { return *std::min_element(m.jacobian.begin(), m.jacobian.end()); };
    std::vector<Index> check;
    std::vector<char> was_valid(nh, 0);
    for (std::size_t h = 0; h < nh; ++h) {
      if (!in_s_[h]) continue;
      const auto& cp = copy_of[h];
      if (std::all_of(cp.begin(), cp.end(), [](Index c) { return c < 0; })) continue;
      check.push_back(static_cast<Index>(h));
      was_valid[h] = min_jacobian(hex_corner_metrics(hex_points(data_, static_cast<Index>(h)))) > 0;
    }
    for (std::size_t h = first_new; h < out.hexes.size(); ++h) check.push_back(static_cast<Index>(h));
    // Move stamps: moved_at[copy] = the stamp of its last move, evaluated_at[k]
    // = the stamp when check[k] was last evaluated (0: never).
    std::uint64_t stamp = 1;
    std::vector<std::uint64_t> moved_at(copies.size(), 0), evaluated_at(check.size(), 0);
    // For the new hexes: their worst scaled Jacobian and number of
    // non-positive corners at that evaluation.
    std::vector<double> new_worst(out.hexes.size() - first_new, 1);
    std::vector<int> new_nonpositive(out.hexes.size() - first_new, 0);
    auto current = [&](std::size_t k) {
      if (evaluated_at[k] == 0) return false;
      for (Index v : out.hexes[static_cast<std::size_t>(check[k])])
        if (v >= static_cast<Index>(nv) && moved_at[static_cast<std::size_t>(v) - nv] >= evaluated_at[k]) return false;
      return true;
    };
    std::vector<char> reduced(copies.size(), 0);
    const std::vector<double> step0 = step;  // the offsets before this halving (Pillow_parameters::min_offset_fraction)
    for (int round = 0; round < 6; ++round) {
      bool changed = false;
      for (std::size_t k = 0; k < check.size(); ++k) {
        const std::size_t hu = static_cast<std::size_t>(check[k]);
        // New hexes inherit the validity of the hex they were cut from.
        const bool must = hu < nh ? was_valid[hu] : was_valid[static_cast<std::size_t>(layer[hu - first_new].first)];
        if (!must) continue;
        if (current(k)) continue;  // evaluated since its copies last moved, and valid then
        const Hex_corners m = hex_corner_metrics(hex_points(out, check[k]));
        evaluated_at[k] = ++stamp;
        if (hu >= first_new) {
          new_worst[hu - first_new] = *std::min_element(m.scaled_jacobian.begin(), m.scaled_jacobian.end());
          int np = 0;
          for (double j : m.jacobian) np += j <= 0;
          new_nonpositive[hu - first_new] = np;
        }
        if (min_jacobian(m) > 0) continue;
        for (Index v : out.hexes[hu])
          if (v >= static_cast<Index>(nv)) {
            const std::size_t i = static_cast<std::size_t>(v) - nv;
            if (!(0.5 * step[i] >= par_.min_offset_fraction * step0[i])) continue;  // at its floor: stays
            step[i] *= 0.5;
            place(i);
            moved_at[i] = ++stamp;
            reduced[i] = 1;
            changed = true;
          }
      }
      if (!changed) break;
    }
    report.offset_reductions = static_cast<std::size_t>(std::count(reduced.begin(), reduced.end(), 1));
    report.outer_layer_quads = layer.size();
    report.new_hexes = out.hexes.size() - first_new;
    report.new_vertices = copies.size();
    double worst = 1;
    const std::size_t first_new_check = check.size() - (out.hexes.size() - first_new);
    for (std::size_t h = first_new; h < out.hexes.size(); ++h) {
      const std::size_t i = h - first_new;
      if (!current(first_new_check + i)) {
        const Hex_corners m = hex_corner_metrics(hex_points(out, static_cast<Index>(h)));
        new_worst[i] = *std::min_element(m.scaled_jacobian.begin(), m.scaled_jacobian.end());
        new_nonpositive[i] = 0;
        for (double j : m.jacobian) new_nonpositive[i] += j <= 0;
      }
      worst = std::min(worst, new_worst[i]);
      report.new_nonpositive_corners += static_cast<std::size_t>(new_nonpositive[i]);
    }
    report.min_scaled_jacobian_new_hexes = worst;
    return out;
  }

  const Hex_mesh_data& data() const { return data_; }

  /// Hands over the arrays of the input mesh and frees the rest.
  Hex_mesh_data release() {
    std::vector<std::array<Index, 6>>().swap(nbr_);
    std::vector<int>().swap(component_);
    std::vector<int>().swap(label_);
    std::vector<char>().swap(in_s_);
    std::vector<char>().swap(forced_out_);
    std::vector<char>().swap(split_);
    std::vector<char>().swap(split_vertex_);
    return std::move(data_);
  }

  /// Refuses (`Input_error`) a decomposition handed in with
  /// `use_given_boundary` that cannot be the current one of the mesh: its
  /// per-vertex arrays must have one entry per vertex, its patch ids must
  /// exist, and its quads must be the mesh's boundary faces (outer skin and
  /// faces between two materials), each exactly once, with the right hexes.
  void check_boundary(const Boundary_data& b) const {
    const std::size_t nv = data_.points.size(), nh = data_.hexes.size();
    auto refuse = [](const std::string& why) {
      throw Input_error("pillow: use_given_boundary: the boundary handed in is not the decomposition of this mesh (" +
                        why + ")");
    };
    if (b.vertex_class.size() != nv || b.vertex_curve.size() != nv || b.vertex_patch.size() != nv)
      refuse(std::to_string(b.vertex_class.size()) + " vertex classes for " + std::to_string(nv) + " vertices");
    std::size_t faces = 0;
    for (std::size_t h = 0; h < nh; ++h)
      for (Index g : nbr_[h])
        faces += g < 0 || (data_.materials[static_cast<std::size_t>(g)] != data_.materials[h] && static_cast<std::size_t>(g) > h);
    if (b.quads.size() != faces)
      refuse(std::to_string(b.quads.size()) + " quads, the mesh has " + std::to_string(faces) + " boundary faces");
    auto local_face = [&](Index h, const std::array<Index, 4>& key, Index other) {
      for (int f = 0; f < 6; ++f) {
        if (nbr_[static_cast<std::size_t>(h)][f] != other) continue;
        std::array<Index, 4> k;
        for (int c = 0; c < 4; ++c) k[c] = data_.hexes[static_cast<std::size_t>(h)][hex_faces[f][c]];
        std::sort(k.begin(), k.end());
        if (k == key) return f;
      }
      return -1;
    };
    std::vector<char> seen(6 * nh, 0);
    for (std::size_t i = 0; i < b.quads.size(); ++i) {
      const Boundary_quad& q = b.quads[i];
      const std::string which = "quad " + std::to_string(i);
      if (q.hex < 0 || static_cast<std::size_t>(q.hex) >= nh || q.other_hex >= static_cast<Index>(nh))
        refuse(which + ": no such hex");
      if (q.patch < 0 || static_cast<std::size_t>(q.patch) >= b.patches.size()) refuse(which + ": no such patch");
      if (q.other_hex >= 0 && data_.materials[static_cast<std::size_t>(q.hex)] == data_.materials[static_cast<std::size_t>(q.other_hex)])
        refuse(which + ": not between two materials");
      std::array<Index, 4> key = q.vertices;
      std::sort(key.begin(), key.end());
      const int f = local_face(q.hex, key, q.other_hex);
      if (f < 0) refuse(which + ": not a face of hex " + std::to_string(q.hex) + " towards its other hex");
      if (seen[6 * static_cast<std::size_t>(q.hex) + static_cast<std::size_t>(f)]++) refuse(which + ": listed twice");
      if (q.other_hex >= 0) {
        const int g = local_face(q.other_hex, key, q.hex);
        if (g < 0 || seen[6 * static_cast<std::size_t>(q.other_hex) + static_cast<std::size_t>(g)]++) refuse(which + ": listed twice");
      }
    }
  }

  /// Algorithm 1 (`Pillow_parameters::split_fixed_saddles`): the fixed
  /// vertices of the decomposition before pillowing.
  void set_split_vertices(const Boundary_data& b) {
    split_vertex_.assign(data_.points.size(), 0);
    for (std::size_t v = 0; v < b.vertex_class.size() && v < split_vertex_.size(); ++v)
      split_vertex_[v] = b.vertex_class[v] == Vertex_class::fixed;
  }

  /// Makes each of `hexes` a region of its own (a new label) from now on.
  void split(const std::vector<Index>& hexes) {
    for (Index h : hexes) {
      split_[static_cast<std::size_t>(h)] = 1;
      label_[static_cast<std::size_t>(h)] = labels_++;
    }
  }

  /// Leaves `hexes` out of the shrink set from now on.
  void force_out(const std::vector<Index>& hexes) {
    forced_out_.resize(data_.hexes.size(), 0);
    for (Index h : hexes) forced_out_[static_cast<std::size_t>(h)] = 1;
  }

  /// Whether build() leaves out the clusters of locked corner pairs (see
  /// locked_clusters()). The caller turns it off after a few rounds, so that
  /// a cascade cannot stop the pillowing.
  void set_exclude_locks(bool on) { exclude_locks_ = on; }

private:
  /// The shrink-set hexes at a *locked corner pair* of the mesh build()
  /// would make, appended to `unplaceable`. A corner pair (v; a, b) is a
  /// vertex with two of its edge neighbours; in a conforming hex mesh it is
  /// the corner of one face, so of at most two hexes. When more hexes share
  /// it, two faces share the edges va and vb: in the link of v (the sphere of
  /// directions round v) two arcs join a and b, which with straight edges is
  /// possible only for a, v, b collinear, so the corner of every such hex at
  /// v is flat, wherever the vertices go (measured on the snapped demo input:
  /// 25 such pairs after Algorithm 1, 29 of the 101 negative hex corners of
  /// the pipeline's output and 71 more flat ones). It comes from layers that
  /// meet round saddles. Only pairs with a new vertex count: the input's own
  /// are left as they are.
  /// `hexes`: the new mesh's connectivity, the new hexes from `first_new` on.
  void locked_clusters(const std::vector<Hex>& hexes, std::size_t first_new, const std::vector<std::pair<Index, int>>& layer,
                       const std::vector<std::array<Index, 8>>& copy_of, std::vector<Index>& unplaceable) const {
    const Index nv = static_cast<Index>(data_.points.size());
    // The hexes with a copy among their corners (the reconnected shrink-set
    // hexes, then the new ones), each with the shrink-set hex it comes from.
    std::vector<std::size_t> xs;
    std::vector<Index> owner;
    for (std::size_t h = 0; h < first_new; ++h)
      if (in_s_[h] && std::any_of(copy_of[h].begin(), copy_of[h].end(), [](Index c) { return c >= 0; })) {
        xs.push_back(h);
        owner.push_back(static_cast<Index>(h));
      }
    for (std::size_t k = 0; k < layer.size(); ++k) {
      xs.push_back(first_new + k);
      owner.push_back(layer[k].first);
    }
    // vertex -> corners (8 k + c) of those hexes
    Index n = nv;
    for (std::size_t g : xs)
      for (Index v : hexes[g]) n = std::max(n, v + 1);
    std::vector<std::size_t> first(static_cast<std::size_t>(n) + 1, 0);
    for (std::size_t g : xs)
      for (Index v : hexes[g]) ++first[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v) first[v + 1] += first[v];
    std::vector<std::size_t> at(first.back());
    {
      std::vector<std::size_t> fill(first.begin(), first.end() - 1);
      for (std::size_t k = 0; k < xs.size(); ++k)
        for (std::size_t c = 0; c < 8; ++c) at[fill[static_cast<std::size_t>(hexes[xs[k]][c])]++] = 8 * k + c;
    }
    // Per vertex: its corner pairs, sorted; a pair with a new vertex held by
    // more than two hexes is locked.
    struct Pair { Index a, b; std::size_t hex; };
    std::vector<Pair> pairs;
    for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v) {
      pairs.clear();
      for (std::size_t i = first[v]; i < first[v + 1]; ++i) {
        const Hex& x = hexes[xs[at[i] / 8]];
        const auto& nb = corner_neighbors[at[i] % 8];
        for (std::size_t p = 0; p < 3; ++p)
          for (std::size_t q = p + 1; q < 3; ++q) {
            Index a = x[static_cast<std::size_t>(nb[p])], b = x[static_cast<std::size_t>(nb[q])];
            if (a > b) std::swap(a, b);
            if (static_cast<Index>(v) >= nv || b >= nv) pairs.push_back({a, b, at[i] / 8});
          }
      }
      std::sort(pairs.begin(), pairs.end(), [](const Pair& p, const Pair& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; });
      for (std::size_t i = 0; i < pairs.size();) {
        std::size_t j = i + 1;
        while (j < pairs.size() && pairs[j].a == pairs[i].a && pairs[j].b == pairs[i].b) ++j;
        if (j - i > 2)
          for (std::size_t k = i; k < j; ++k) unplaceable.push_back(owner[pairs[k].hex]);
        i = j;
      }
    }
  }

  /// True when every neighbour in `fan` (the two edge neighbours at a vertex
  /// of each of its layer quads) is shared by exactly two of the quads: the
  /// layer closes round the vertex.
  static bool closed_fan(const std::vector<std::array<Index, 2>>& fan) {
    if (fan.empty()) return false;
    std::map<Index, int> seen;
    for (const auto& e : fan) { ++seen[e[0]]; ++seen[e[1]]; }
    for (const auto& [v, c] : seen) if (c != 2) return false;
    return true;
  }

  /// Region mode: where the copy of boundary vertex `v` for the cluster
  /// `hexes` goes. Its fan is the boundary quads at v of the cluster's hexes
  /// (not layer faces: the patch's own quads between the two sides of a
  /// slab, or its skin quads). Candidates: the fan's inner edges at v (each
  /// shared by two fan quads), and the bilinear point (t, t) of each fan
  /// quad seen from v; the one whose direction best enters the layer quads
  /// at v (largest smallest dot product with their inward `normals`) wins.
  /// With `off_diagonal_slides`, off voxel staircases (some layer normal not along an axis), also the
  /// bilinear points (t, k t) and (k t, t) of each fan quad, k = 0.1, 0.25,
  /// 0.5, 0.75: where the side faces are tilted, a slide nearer one of the
  /// quad's edges enters them when the diagonal does not. Returns that score
  /// (-2: no candidate; -3: no fan, the copy is placed as in Algorithm 1),
  /// sets kind (1 edge, 2 quad diagonal, 3 quad off the diagonal, with the
  /// two bilinear parameters `ratio` times t), target and the fraction
  /// t = offset.
  double place_on_boundary(Index v, const std::vector<Index>& hexes, const std::vector<Point_3d>& normals,
                           const std::unordered_map<Index, std::vector<std::size_t>>& quads_at_vertex, int& kind,
                           std::array<Point_3d, 3>& target, double& t, std::array<double, 2>& ratio) const {
    kind = 0;
    t = std::min(par_.offset, 0.5);
    const auto it = quads_at_vertex.find(v);
    if (it == quads_at_vertex.end()) return -3;
    auto in_cluster = [&](Index h) { return h >= 0 && std::find(hexes.begin(), hexes.end(), h) != hexes.end(); };
    std::vector<std::array<Index, 4>> fan;  // rotated so that v comes first
    for (std::size_t qi : it->second) {
      const Boundary_quad& q = before_->quads[qi];
      if (!in_cluster(q.hex) && !in_cluster(q.other_hex)) continue;
      // Only the quads that stay: not layer faces (a quad towards a hex
      // outside the region is one; the skin is not).
      const Index h = in_cluster(q.hex) ? q.hex : q.other_hex;
      const Index g = h == q.hex ? q.other_hex : q.hex;
      if (g >= 0 && (!in_s_[static_cast<std::size_t>(g)] ||
                     label_[static_cast<std::size_t>(g)] != label_[static_cast<std::size_t>(h)]))
        continue;
      int k = 0;
      while (q.vertices[static_cast<std::size_t>(k)] != v) ++k;
      fan.push_back({{q.vertices[static_cast<std::size_t>(k)], q.vertices[static_cast<std::size_t>((k + 1) % 4)],
                      q.vertices[static_cast<std::size_t>((k + 2) % 4)], q.vertices[static_cast<std::size_t>((k + 3) % 4)]}});
    }
    const Point_3d& x = data_.points[static_cast<std::size_t>(v)];
    auto score = [&](const Point_3d& y) {
      Point_3d c{{y[0] - x[0], y[1] - x[1], y[2] - x[2]}};
      const double l = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      if (!(l > 1e-300)) return -2.0;
      double worst = 2;
      for (const Point_3d& n : normals) worst = std::min(worst, (c[0] * n[0] + c[1] * n[1] + c[2] * n[2]) / l);
      return worst;
    };
    if (fan.empty()) return -3;  // no quad stays: placed as in Algorithm 1
    double best = -2;
    for (std::size_t a = 0; a < fan.size(); ++a) {
      for (Index n : {fan[a][1], fan[a][3]}) {
        int shared = 0;
        for (const auto& q : fan) shared += q[1] == n || q[3] == n;
        if (shared < 2) continue;
        const Point_3d& y = data_.points[static_cast<std::size_t>(n)];
        const double s = score(y);
        if (s > best) { best = s; kind = 1; target[0] = y; }
      }
    }
    for (const auto& q : fan) {
      const Point_3d& p1 = data_.points[static_cast<std::size_t>(q[1])];
      const Point_3d& p2 = data_.points[static_cast<std::size_t>(q[2])];
      const Point_3d& p3 = data_.points[static_cast<std::size_t>(q[3])];
      Point_3d y;
      for (int k = 0; k < 3; ++k) y[k] = (1 - t) * (1 - t) * x[k] + t * (1 - t) * (p1[k] + p3[k]) + t * t * p2[k];
      const double s = score(y);
      // A fan inner edge wins ties: the split then follows the mesh lines.
      if (s > best + 1e-9) { best = s; kind = 2; target[0] = p1; target[1] = p3; target[2] = p2; }
    }
    // On a staircase the diagonal is the best slide, and more placed slides
    // there measured worse (one of twelve voxel polycrystals fell back to
    // its input, tutorial 3).
    if (!off_diagonal_slides_ || std::all_of(normals.begin(), normals.end(), axis_aligned)) return best;
    for (const auto& q : fan) {
      const Point_3d& p1 = data_.points[static_cast<std::size_t>(q[1])];
      const Point_3d& p2 = data_.points[static_cast<std::size_t>(q[2])];
      const Point_3d& p3 = data_.points[static_cast<std::size_t>(q[3])];
      for (double k : {0.1, 0.25, 0.5, 0.75})
        for (int side = 0; side < 2; ++side) {
          const double a = side ? 1 : k, c = side ? k : 1;  // bilinear parameters / t
          Point_3d y;
          for (int j = 0; j < 3; ++j)
            y[j] = (1 - a * t) * (1 - c * t) * x[j] + a * t * (1 - c * t) * p1[j] + a * t * c * t * p2[j] +
                   (1 - a * t) * c * t * p3[j];
          const double s = score(y);
          if (s > best + 1e-9) {
            best = s;
            kind = 3;
            target[0] = p1; target[1] = p3; target[2] = p2;
            ratio = {{a, c}};
          }
        }
    }
    return best;
  }

  /// Label of the cluster of shrink-set hex `h` around vertex `v`: the
  /// smallest hex id among the shrink-set hexes of its component that are
  /// connected to it around v through shrink-set faces containing v.
  int cluster_of(Index v, Index h) const {
    std::vector<Index> seen{h}, stack{h};
    while (!stack.empty()) {
      const Index x = stack.back();
      stack.pop_back();
      for (int f = 0; f < 6; ++f) {
        const Index g = nbr_[static_cast<std::size_t>(x)][f];
        if (g < 0 || !in_s_[static_cast<std::size_t>(g)] ||
            label_[static_cast<std::size_t>(g)] != label_[static_cast<std::size_t>(h)])
          continue;
        bool has_v = false;
        for (int c : hex_faces[f]) has_v = has_v || data_.hexes[static_cast<std::size_t>(x)][c] == v;
        if (!has_v || std::find(seen.begin(), seen.end(), g) != seen.end()) continue;
        seen.push_back(g);
        stack.push_back(g);
      }
    }
    return static_cast<int>(*std::min_element(seen.begin(), seen.end()));
  }

  const Segmented_hex_mesh& mesh_;
  Pillow_parameters par_;
  Hex_mesh_data data_;
  std::vector<std::array<Index, 6>> nbr_;  ///< neighbour hex across each VTK face, -1 on the skin
  std::vector<int> component_;
  int components_ = 0;
  std::vector<int> label_;  ///< region of each hex: its component, or the labels of set_regions()
  int labels_ = 0;
  bool region_mode_ = false;
  bool exclude_locks_ = true;  ///< see set_exclude_locks()
  double min_slide_entry_ = 0.01;  ///< region mode: see set_regions()
  bool off_diagonal_slides_ = true;  ///< region mode: see place_on_boundary()
  const Boundary_data* before_ = nullptr;  ///< region mode: the decomposition before pillowing
  std::vector<char> in_s_;
  std::vector<char> forced_out_;
  std::vector<char> split_vertex_;     ///< Algorithm 1: fixed vertices where saddles are split
  std::vector<char> split_;            ///< hexes made regions of their own at fixed-vertex saddles
};

/// The common part of `pillow()` and `pillow_regions()` after the regions
/// are known: prepares (checks the map), decomposes or checks the given
/// boundary, lets `regions` set the labels, finds the shrink set, builds the
/// layer (leaving unplaceable clusters out), rebuilds the map and decomposes
/// it. `regions` receives the arrays, the decomposition before and the
/// doublet counts; it returns the selected components (Algorithm 1) and may
/// call `set_regions()` (region mode).
Pillow_report run_pillower(
    Segmented_hex_mesh& mesh, Boundary_data& boundary, const Pillow_parameters& par,
    const std::function<std::vector<char>(Hex_pillower&, const Boundary_data&, const Doublet_counts&, Pillow_report&)>& regions) {
  const auto t0 = std::chrono::steady_clock::now();
  Pillow_report report;
  auto finish = [&]() {
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
  };
  if (!(par.offset > 0 && par.offset <= 0.5)) {
    report.status = Status::invalid_input;
    report.message = "pillow: offset must be in (0, 0.5], got " + std::to_string(par.offset);
    return finish();
  }
  if (!(par.min_offset_fraction >= 0 && par.min_offset_fraction <= 1)) {
    report.status = Status::invalid_input;
    report.message = "pillow: min_offset_fraction must be in [0, 1], got " + std::to_string(par.min_offset_fraction);
    return finish();
  }
  try {
    Hex_pillower p(mesh, par);
    p.prepare();
    // The decomposition before pillowing: the caller's (checked), or a new one.
    Boundary_data computed;
    if (par.use_given_boundary) {
      p.check_boundary(boundary);
    } else {
      const Decomposition_report dr = decompose_boundary(mesh, computed, par.decomposition);
      if (!dr.ok()) throw Input_error(dr.message);
    }
    const Boundary_data& before = par.use_given_boundary ? boundary : computed;
    const Doublet_counts d0 = count_doublets(mesh.number_of_hexes(), before);
    report.hex_doublets_before = d0.hexes_with_two_faces_on_one_patch;
    report.quad_doublets_before = d0.quads_with_two_curve_edges;
    report.components = p.components();
    if (par.split_fixed_saddles) p.set_split_vertices(before);
    const std::vector<char> selected = regions(p, before, d0, report);
    std::vector<std::pair<Index, int>> layer = p.shrink_set(selected, report);
    report.outer_layer_quads = layer.size();
    // Nothing inserted: `boundary` gets the decomposition of the unchanged mesh.
    auto unchanged = [&]() {
      report.hex_doublets_after = report.hex_doublets_before;
      report.quad_doublets_after = report.quad_doublets_before;
      if (!par.dry_run && !par.use_given_boundary) boundary = std::move(computed);
      return finish();
    };
    if (par.dry_run || layer.empty()) return unchanged();
    Hex_mesh_data pillowed;
    for (int round = 0;; ++round) {
      std::vector<Index> unplaceable, split;
      p.set_exclude_locks(round < 8);  // then the locks that are left stay
      pillowed = p.build(layer, report, unplaceable, split);
      if (unplaceable.empty() && split.empty()) break;
      if (round == 16) throw Input_error("pillowing: the layer could not be placed around saddle vertices");
      report.split_hexes += split.size();
      p.split(split);
      report.excluded_hexes += unplaceable.size();
      p.force_out(unplaceable);
      layer = p.shrink_set(selected, report);
      if (layer.empty()) break;
    }
    if (layer.empty()) return unchanged();
    const std::map<int, double> v0 = material_volumes(p.data()), v1 = material_volumes(pillowed);
    for (const auto& [m, v] : v0)
      report.max_volume_change = std::max(report.max_volume_change, std::abs(v1.at(m) - v) / std::max(std::abs(v), 1e-300));
    // The new map is built in place of the old one, which
    // `build_segmented_hex_mesh` clears first: only one map is alive at a
    // time. Should the rebuild (or the decomposition of the result) fail, the
    // input is rebuilt from its own arrays.
    Hex_mesh_data original = p.release();
    computed = Boundary_data();
    auto restore = [&](Status status, const std::string& why) {
      const bool back = build_segmented_hex_mesh(original, mesh).ok();
      report.status = status;
      report.message = "pillow: " + why +
                       (back ? "; the mesh is unchanged (rebuilt from its arrays)" : "; the input could not be rebuilt");
      return finish();
    };
    const Build_report br = build_segmented_hex_mesh(pillowed, mesh);
    if (!br.ok()) return restore(Status::solver_failed, "the pillowed mesh is not valid (" + br.message + ")");
    pillowed = Hex_mesh_data();
    Boundary_data after;
    const Decomposition_report da = decompose_boundary(mesh, after, par.decomposition);
    if (!da.ok()) return restore(Status::invalid_input, "the pillowed mesh could not be decomposed (" + da.message + ")");
    const Doublet_counts d1 = count_doublets(mesh.number_of_hexes(), after);
    report.hex_doublets_after = d1.hexes_with_two_faces_on_one_patch;
    report.quad_doublets_after = d1.quads_with_two_curve_edges;
    boundary = std::move(after);
  } catch (const Input_error& e) {
    report.status = Status::invalid_input;
    report.message = e.what();
  }
  return finish();
}

Pillow_report pillow_regions(Segmented_hex_mesh& mesh, Boundary_data& boundary, const Region_pillowing& setup) {
  if (!setup.regions) {
    Pillow_report r;
    r.status = Status::invalid_input;
    r.message = "pillow_regions: no region labelling given";
    return r;
  }
  return run_pillower(mesh, boundary, setup.parameters,
                      [&](Hex_pillower& p, const Boundary_data& before, const Doublet_counts&, Pillow_report& report) {
                        std::vector<int> labels = setup.regions(p.data(), before);
                        p.set_regions(std::move(labels), before, setup.min_slide_entry, setup.off_diagonal_slides);
                        report.components_pillowed = static_cast<std::size_t>(p.labels());
                        return std::vector<char>();
                      });
}

} // namespace internal

Pillow_report pillow(Segmented_hex_mesh& mesh, Boundary_data& boundary, const Pillow_parameters& par) {
  return internal::run_pillower(
      mesh, boundary, par,
      [](internal::Hex_pillower& p, const Boundary_data&, const Doublet_counts& d0, Pillow_report& report) {
        std::vector<char> selected = p.select(d0);
        report.components_pillowed = static_cast<std::size_t>(std::count(selected.begin(), selected.end(), 1));
        return selected;
      });
}

} // namespace hexflow
