// The mesh kernel: building the LCC from flat arrays and converting it back.

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/internal/lcc_hex_darts.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <set>
#include <unordered_map>
#include <sstream>

namespace hexflow {
namespace internal {

Dart_handle make_hex(Lcc& lcc, const std::array<Vertex_handle, 8>& v) {
  const auto& o = lcc_hex_tables().cgal_corner_handle_order;
  return lcc.make_hexahedron(v[o[0]], v[o[1]], v[o[2]], v[o[3]], v[o[4]], v[o[5]], v[o[6]], v[o[7]]);
}

namespace {

Lcc_hex_tables compute_tables() {
  Lcc_hex_tables t;
  for (int i = 0; i < 8; ++i) t.cgal_corner_handle_order[i] = cgal_from_vtk[i];
  // A probe: the unit cube, vertex info = VTK corner.
  Lcc lcc;
  std::array<Vertex_handle, 8> v;
  for (int c = 0; c < 8; ++c) {
    v[c] = lcc.create_vertex_attribute(
        Kernel::Point_3(corner_uvw[c][0], corner_uvw[c][1], corner_uvw[c][2]));
    lcc.info_of_attribute<0>(v[c]) = c;
  }
  const auto& o = t.cgal_corner_handle_order;
  Dart_handle d1 = lcc.make_hexahedron(v[o[0]], v[o[1]], v[o[2]], v[o[3]], v[o[4]], v[o[5]], v[o[6]], v[o[7]]);
  auto darts = hex_darts(lcc, d1);
  for (auto& row : t.dart_of_edge) row.fill(-1);
  for (int k = 0; k < 24; ++k) {
    t.corner[k] = static_cast<int>(lcc.info<0>(darts[k]));
    int target = static_cast<int>(lcc.info<0>(lcc.beta(darts[k], 1)));
    t.dart_of_edge[t.corner[k]][target] = k;
  }
  // Orientation of the face cycles: face 0's beta1 cycle against the outward
  // normal (face centre minus cube centre).
  const int a = t.corner[0], b = t.corner[1], c = t.corner[2];
  double e1[3], e2[3], n[3], out[3];
  for (int i = 0; i < 3; ++i) {
    e1[i] = corner_uvw[b][i] - corner_uvw[a][i];
    e2[i] = corner_uvw[c][i] - corner_uvw[b][i];
    out[i] = 0;
    for (int k = 0; k < 4; ++k) out[i] += corner_uvw[t.corner[k]][i] / 4.0;
    out[i] -= 0.5;
  }
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  t.faces_inward = n[0] * out[0] + n[1] * out[1] + n[2] * out[2] < 0;
  return t;
}

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

using Face_key = std::array<Index, 4>;

Face_key face_vertices(const std::vector<Hex>& hexes, std::size_t face) {
  const Hex& h = hexes[face / 6];
  const auto& f = hex_faces[face % 6];
  return {{h[f[0]], h[f[1]], h[f[2]], h[f[3]]}};
}

Face_key sorted(Face_key k) {
  std::sort(k.begin(), k.end());
  return k;
}

/// Whether cycle b is cycle a reversed (up to rotation): a consistently
/// oriented neighbour sees the shared face the other way round.
int cycle_relation(const Face_key& a, const Face_key& b) {
  int s = -1;
  for (int i = 0; i < 4; ++i) if (b[i] == a[0]) s = i;
  if (s < 0) return 0;
  bool same = true, reversed = true;
  for (int k = 0; k < 4; ++k) {
    same = same && b[(s + k) % 4] == a[k];
    reversed = reversed && b[(s + 4 - k) % 4] == a[k];
  }
  return reversed ? -1 : (same ? 1 : 0);  // -1 consistent, 1 same orientation, 0 not a common face
}

std::string face_text(const Face_key& k) {
  std::ostringstream s;
  s << "(" << k[0] << " " << k[1] << " " << k[2] << " " << k[3] << ")";
  return s.str();
}

/// Pairs the faces of all hexes: partner[f] = the face glued to face f
/// (6*hex + local face), or -1 on the skin. Open addressing on a hash of the
/// sorted vertex indices: expected linear time.
/// A shared face seen with the same orientation from both hexes.
struct Orientation_conflict {
  std::size_t hex_a, hex_b;
  Face_key face;
};

std::vector<std::int64_t> pair_faces(const std::vector<Hex>& hexes, std::size_t& interior_faces,
                                     std::vector<Orientation_conflict>& conflicts) {
  interior_faces = 0;
  conflicts.clear();
  const std::size_t nf = hexes.size() * 6;
  std::size_t cap = 16;
  while (cap < 2 * nf) cap <<= 1;
  std::vector<std::int64_t> table(cap, -1);
  std::vector<std::int64_t> partner(nf, -1);
  for (std::size_t f = 0; f < nf; ++f) {
    const Face_key key = sorted(face_vertices(hexes, f));
    std::uint64_t hsh = mix(mix(mix(mix(static_cast<std::uint64_t>(key[0])) ^ static_cast<std::uint64_t>(key[1])) ^
                                static_cast<std::uint64_t>(key[2])) ^ static_cast<std::uint64_t>(key[3]));
    std::size_t slot = hsh & (cap - 1);
    for (;; slot = (slot + 1) & (cap - 1)) {
      const std::int64_t g = table[slot];
      if (g < 0) { table[slot] = static_cast<std::int64_t>(f); break; }
      if (sorted(face_vertices(hexes, static_cast<std::size_t>(g))) != key) continue;
      const std::size_t gu = static_cast<std::size_t>(g);
      if (gu / 6 == f / 6)
        throw Input_error("hex " + std::to_string(f / 6) + ": two of its faces have the same vertices " +
                          face_text(key));
      if (partner[gu] >= 0) {
        throw Input_error("hex " + std::to_string(f / 6) + ": face " + face_text(key) +
                          " is shared by three or more hexes (" + std::to_string(gu / 6) + ", " +
                          std::to_string(static_cast<std::size_t>(partner[gu]) / 6) + ", " +
                          std::to_string(f / 6) + "): the mesh is non-conforming");
      }
      const int rel = cycle_relation(face_vertices(hexes, gu), face_vertices(hexes, f));
      if (rel == 0)
        throw Input_error("hex " + std::to_string(f / 6) + ": shares the vertices " + face_text(key) +
                          " with hex " + std::to_string(gu / 6) +
                          " but not as a common face: the mesh is non-conforming");
      if (rel == 1) conflicts.push_back({gu / 6, f / 6, key});
      partner[gu] = static_cast<std::int64_t>(f);
      partner[f] = g;
      ++interior_faces;
      break;
    }
  }
  return partner;
}

} // namespace

const Lcc_hex_tables& lcc_hex_tables() {
  static const Lcc_hex_tables tables = compute_tables();
  return tables;
}

} // namespace internal

namespace {

/// Validates and normalises the arrays: range, repeats, finiteness, ordering;
/// drops unused vertices. Throws Input_error naming the element.
Hex_mesh_data validated(const Hex_mesh_data& in, Build_report& report, std::vector<bool>& all_negative_hexes) {
  all_negative_hexes.clear();
  if (in.materials.size() != in.hexes.size())
    throw Input_error("the mesh has " + std::to_string(in.hexes.size()) + " hexes but " +
                      std::to_string(in.materials.size()) + " material ids");
  const Index nv = static_cast<Index>(in.points.size());
  std::vector<Index> new_id(in.points.size(), -1);
  for (std::size_t h = 0; h < in.hexes.size(); ++h) {
    const Hex& hx = in.hexes[h];
    for (int c = 0; c < 8; ++c) {
      if (hx[c] < 0 || hx[c] >= nv) {
        report.element = static_cast<Index>(h);
        throw Input_error("hex " + std::to_string(h) + ": corner " + std::to_string(c) + " has vertex index " +
                          std::to_string(hx[c]) + ", out of range (" + std::to_string(nv) + " vertices)");
      }
      for (int d = 0; d < c; ++d)
        if (hx[d] == hx[c]) {
          report.element = static_cast<Index>(h);
          throw Input_error("hex " + std::to_string(h) + ": vertex " + std::to_string(hx[c]) +
                            " is repeated (corners " + std::to_string(d) + " and " + std::to_string(c) + ")");
        }
      new_id[static_cast<std::size_t>(hx[c])] = 0;
    }
  }
  Hex_mesh_data out;
  out.points.reserve(in.points.size());
  for (std::size_t v = 0; v < in.points.size(); ++v) {
    if (new_id[v] < 0) { ++report.unused_vertices_dropped; continue; }
    const Point_3d& p = in.points[v];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      report.element = static_cast<Index>(v);
      throw Input_error("vertex " + std::to_string(v) + ": coordinate is " +
                        (std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2]) ? "NaN" : "infinite"));
    }
    new_id[v] = static_cast<Index>(out.points.size());
    out.points.push_back(p);
  }
  out.materials = in.materials;
  out.hexes.resize(in.hexes.size());
  for (std::size_t h = 0; h < in.hexes.size(); ++h) {
    Hex hx;
    for (int c = 0; c < 8; ++c) hx[c] = new_id[static_cast<std::size_t>(in.hexes[h][c])];
    std::array<Point_3d, 8> x;
    for (int c = 0; c < 8; ++c) x[c] = out.points[static_cast<std::size_t>(hx[c])];
    const Hex_corners m = hex_corner_metrics(x);
    bool all_negative = true;
    for (double j : m.jacobian) all_negative = all_negative && j < 0;
    all_negative_hexes.push_back(all_negative);
    out.hexes[h] = hx;
  }
  if (report.unused_vertices_dropped > 0)
    report.warnings.push_back(std::to_string(report.unused_vertices_dropped) + " unused vertices dropped");
  return out;
}

void reorient(Hex& h) {
  Hex r;
  for (int c = 0; c < 8; ++c) r[c] = h[internal::reorient_permutation[c]];
  h = r;
}

std::string mirrored_message(std::size_t h, const std::string& why) {
  return "hex " + std::to_string(h) + ": all eight corner Jacobians are negative and " + why +
         ": wrong vertex ordering (mirrored; the option to reorient inverted hexes fixes it)";
}

/// Pairs the faces and settles orientation. A hex with all eight corners
/// negative is *mis-ordered* (mirrored) when a neighbour that is not
/// all-negative sees a shared face with the same orientation, or when its
/// whole connected component is all-negative; otherwise it is a genuinely
/// inverted (tangled) element of a consistently ordered mesh and is kept, as
/// the untangling stages need it. Mis-ordered hexes are refused, or
/// reoriented on request. Two neighbours with the same face orientation and
/// no all-negative culprit are refused.
std::vector<std::int64_t> pair_and_orient(Hex_mesh_data& d, std::vector<bool>& neg, const Build_options& options,
                                          Build_report& report) {
  std::vector<internal::Orientation_conflict> conflicts;
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<std::int64_t> partner = internal::pair_faces(d.hexes, report.interior_faces, conflicts);
    std::vector<std::size_t> flip;
    for (const auto& c : conflicts) {
      const bool na = neg[c.hex_a], nb = neg[c.hex_b];
      if (na == nb) {
        report.element = static_cast<Index>(c.hex_b);
        throw Input_error("hex " + std::to_string(c.hex_b) + ": face " + internal::face_text(c.face) +
                          " has the same orientation as in its neighbour hex " + std::to_string(c.hex_a) +
                          ": inconsistent vertex ordering (one of them is mirrored)");
      }
      const std::size_t bad = na ? c.hex_a : c.hex_b;
      if (!options.reorient_inverted_hexes) {
        report.element = static_cast<Index>(bad);
        throw Input_error(mirrored_message(bad, "its face " + internal::face_text(c.face) +
                                                    " is oriented as in its neighbour hex " +
                                                    std::to_string(na ? c.hex_b : c.hex_a)));
      }
      flip.push_back(bad);
    }
    if (flip.empty()) {
      // Components (through shared faces) made only of all-negative hexes are mirrored as a whole.
      std::vector<int> comp(d.hexes.size(), -1);
      std::vector<std::size_t> stack, members;
      for (std::size_t h = 0; h < d.hexes.size(); ++h) {
        if (comp[h] >= 0) continue;
        bool all = true;
        members.clear();
        stack.assign(1, h);
        comp[h] = 1;
        while (!stack.empty()) {
          const std::size_t x = stack.back();
          stack.pop_back();
          members.push_back(x);
          all = all && neg[x];
          for (int f = 0; f < 6; ++f) {
            const std::int64_t g = partner[6 * x + static_cast<std::size_t>(f)];
            if (g >= 0 && comp[static_cast<std::size_t>(g) / 6] < 0) {
              comp[static_cast<std::size_t>(g) / 6] = 1;
              stack.push_back(static_cast<std::size_t>(g) / 6);
            }
          }
        }
        if (!all) continue;
        const std::size_t first = *std::min_element(members.begin(), members.end());
        if (!options.reorient_inverted_hexes) {
          report.element = static_cast<Index>(first);
          throw Input_error(mirrored_message(first, members.size() == 1
                                                        ? std::string("it has no neighbour")
                                                        : "so are all " + std::to_string(members.size()) +
                                                              " hexes of its connected component"));
        }
        flip.insert(flip.end(), members.begin(), members.end());
      }
    }
    if (flip.empty()) return partner;
    std::sort(flip.begin(), flip.end());
    flip.erase(std::unique(flip.begin(), flip.end()), flip.end());
    for (std::size_t h : flip) { reorient(d.hexes[h]); neg[h] = false; }
    report.reoriented_hexes += flip.size();
  }
  throw Input_error("the hexes could not be oriented consistently");
}

} // namespace

Build_report build_segmented_hex_mesh(const Hex_mesh_data& data, Segmented_hex_mesh& mesh,
                                      const Build_options& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Build_report report;
  mesh.clear();
  try {
    std::vector<bool> negative;
    Hex_mesh_data d = validated(data, report, negative);
    const std::vector<std::int64_t> partner = pair_and_orient(d, negative, options, report);
    if (report.reoriented_hexes > 0)
      report.warnings.push_back(std::to_string(report.reoriented_hexes) +
                                " mirrored hexes (all corners negative) were reoriented");

    Lcc& lcc = mesh.lcc();
    auto& verts = internal::Mesh_access::vertices(mesh);
    auto& hexes = internal::Mesh_access::hexes(mesh);
    verts.reserve(d.points.size());
    for (std::size_t v = 0; v < d.points.size(); ++v) {
      const Point_3d& p = d.points[v];
      Vertex_handle vh = lcc.create_vertex_attribute(Kernel::Point_3(p[0], p[1], p[2]));
      lcc.info_of_attribute<0>(vh) = static_cast<Index>(v);
      verts.push_back(vh);
    }
    // Around a vertex, the hexes connected through shared faces containing it
    // form one 0-cell of the map. Where hexes touch at a vertex without such
    // faces (a non-manifold vertex, e.g. two diagonal voxels), each group
    // needs a vertex attribute of its own (same point, same id), or the map
    // is invalid.
    const std::size_t nh = d.hexes.size();
    internal::Dsu_array corners(8 * nh);
    for (std::size_t f = 0; f < partner.size(); ++f) {
      const std::int64_t g = partner[f];
      if (g < 0 || static_cast<std::size_t>(g) < f) continue;
      const std::size_t ha = f / 6, hb = static_cast<std::size_t>(g) / 6;
      for (int k = 0; k < 4; ++k) {
        const int ca = internal::hex_faces[f % 6][k];
        const Index v = d.hexes[ha][ca];
        int cb = 0;
        while (d.hexes[hb][cb] != v) ++cb;
        corners.unite(8 * ha + static_cast<std::size_t>(ca), 8 * hb + static_cast<std::size_t>(cb));
      }
    }
    std::vector<std::int64_t> first_root(d.points.size(), -1);
    std::unordered_map<std::int64_t, Vertex_handle> extra;
    auto& pinches = internal::Mesh_access::pinch_copies(mesh);
    hexes.reserve(nh);
    for (std::size_t h = 0; h < nh; ++h) {
      std::array<Vertex_handle, 8> vh;
      for (int c = 0; c < 8; ++c) {
        const std::size_t v = static_cast<std::size_t>(d.hexes[h][c]);
        const std::int64_t r = corners.find(static_cast<std::int64_t>(8 * h + static_cast<std::size_t>(c)));
        if (first_root[v] < 0) first_root[v] = r;
        if (first_root[v] == r) { vh[c] = verts[v]; continue; }
        auto it = extra.find(r);
        if (it == extra.end()) {
          Vertex_handle copy = lcc.create_vertex_attribute(verts[v]->point());
          lcc.info_of_attribute<0>(copy) = static_cast<Index>(v);
          it = extra.emplace(r, copy).first;
          pinches.emplace_back(static_cast<Index>(v), copy);
        }
        vh[c] = it->second;
      }
      Dart_handle d1 = internal::make_hex(lcc, vh);
      lcc.set_attribute<3>(d1, lcc.create_attribute<3>(Volume_info{d.materials[h], static_cast<Index>(h)}));
      hexes.push_back(d1);
    }
    std::sort(pinches.begin(), pinches.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    {
      std::vector<Index> ids;
      for (const auto& p : pinches) ids.push_back(p.first);
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      report.non_manifold_vertices = ids.size();
      if (!ids.empty())
        report.warnings.push_back(std::to_string(ids.size()) +
                                  " non-manifold vertices (hexes touching there without a shared face), e.g. vertex " +
                                  std::to_string(ids.front()));
    }
    // 3-sew each pair of shared faces. The beta1 cycles of faces run against
    // (or along) the VTK outward order; the dart u->v of one hex is glued to
    // the dart v->u of its neighbour.
    const auto& t = internal::lcc_hex_tables();
    for (std::size_t f = 0; f < partner.size(); ++f) {
      const std::int64_t g = partner[f];
      if (g < 0) { ++report.free_faces; continue; }
      if (static_cast<std::size_t>(g) < f) continue;
      const std::size_t ha = f / 6, hb = static_cast<std::size_t>(g) / 6;
      const auto& fc = internal::hex_faces[f % 6];
      const auto da = internal::hex_darts(lcc, hexes[ha]);
      const auto db = internal::hex_darts(lcc, hexes[hb]);
      const Hex& A = d.hexes[ha];
      const Hex& B = d.hexes[hb];
      auto local_b = [&](Index global) {
        for (int c = 0; c < 8; ++c) if (B[c] == global) return c;
        return -1;
      };
      for (int k = 0; k < 4; ++k) {
        int u = fc[k], w = fc[(k + 1) % 4];
        if (t.faces_inward) std::swap(u, w);  // the face's own darts run w->u
        const int dart_a = t.dart_of_edge[u][w];
        const int dart_b = t.dart_of_edge[local_b(A[w])][local_b(A[u])];
        lcc.basic_link_beta_for_involution<3>(da[dart_a], db[dart_b]);
      }
    }
    report.hexes = d.hexes.size();
    report.vertices = d.points.size();
  } catch (const Input_error& e) {
    mesh.clear();
    report.status = Status::invalid_input;
    report.message = e.what();
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

Hex_mesh_data to_hex_mesh_data(const Segmented_hex_mesh& mesh) {
  Hex_mesh_data out;
  const Lcc& lcc = mesh.lcc();
  out.points.reserve(mesh.number_of_vertices());
  for (std::size_t v = 0; v < mesh.number_of_vertices(); ++v) out.points.push_back(mesh.point(static_cast<Index>(v)));
  out.hexes.resize(mesh.number_of_hexes());
  out.materials.resize(mesh.number_of_hexes());
  const auto& t = internal::lcc_hex_tables();
  for (std::size_t h = 0; h < mesh.number_of_hexes(); ++h) {
    Dart_const_handle d1 = mesh.hex_dart(static_cast<Index>(h));
    const auto darts = internal::hex_darts(lcc, d1);
    Hex hx;
    for (int k = 0; k < 24; ++k) hx[t.corner[k]] = mesh.vertex_id(darts[k]);
    const Index id = mesh.hex_id(d1);
    out.hexes[static_cast<std::size_t>(id)] = hx;
    out.materials[static_cast<std::size_t>(id)] = mesh.material(d1);
  }
  return out;
}

std::vector<int> Segmented_hex_mesh::materials() const {
  std::set<int> s;
  for (Dart_handle d : hexes_) s.insert(material(d));
  return {s.begin(), s.end()};
}

} // namespace hexflow
