// Exodus II (.e, .exo) through Debian's libexodusii (the 6.02 API): one
// element block (HEX8) per material. Exodus HEX8 node order equals VTK's.

#include <hexflow/IO/internal/ecosystem.h>
#include <hexflow/IO/internal/formats.h>

#include <cstdio>
#include <map>

#ifdef HEXFLOW_HAVE_EXODUS
#include <exodusII.h>
#include <unistd.h>
#endif

namespace hexflow {
namespace internal {

namespace {
IO_report failure(const std::string& file, Status s, const std::string& m) {
  IO_report r;
  r.status = s;
  r.file = file;
  r.message = file + ": " + m;
  return r;
}
} // namespace

#ifndef HEXFLOW_HAVE_EXODUS

IO_report read_exodus(const std::string& file, Hex_mesh_data&) {
  return failure(file, Status::invalid_input, "Exodus II support is not built in (install libexodusii-dev and reconfigure)");
}
IO_report write_exodus(const std::string& file, const Hex_mesh_data&) {
  return failure(file, Status::invalid_input, "Exodus II support is not built in (install libexodusii-dev and reconfigure)");
}

#else

IO_report read_exodus(const std::string& file, Hex_mesh_data& mesh) {
  mesh.clear();
  ex_opts(0);  // no messages on stderr, no abort: errors come back as codes
  int comp_ws = 8, io_ws = 0;
  float version = 0;
  {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (!f) return failure(file, Status::io_error, "cannot open file");
    std::fclose(f);
  }
  const int exo = ex_open(file.c_str(), EX_READ, &comp_ws, &io_ws, &version);
  if (exo < 0) return failure(file, Status::invalid_input, "not an Exodus II file (cannot be opened as one)");
  IO_report r;
  r.file = file;
  auto fail = [&](const std::string& m) {
    ex_close(exo);
    mesh.clear();
    return failure(file, Status::invalid_input, m);
  };
  char title[MAX_LINE_LENGTH + 1];
  int dim = 0, nn = 0, ne = 0, nb = 0, nns = 0, nss = 0;
  if (ex_get_init(exo, title, &dim, &nn, &ne, &nb, &nns, &nss) < 0) return fail("cannot read the Exodus header");
  if (dim < 1 || dim > 3 || nn < 0 || ne < 0 || nb < 0) return fail("bad Exodus header");
  std::vector<double> x(static_cast<std::size_t>(nn)), y(x.size()), z(x.size(), 0.0);
  if (nn > 0 && ex_get_coord(exo, x.data(), dim > 1 ? y.data() : nullptr, dim > 2 ? z.data() : nullptr) < 0)
    return fail("cannot read the coordinates");
  mesh.points.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) mesh.points[i] = {{x[i], dim > 1 ? y[i] : 0.0, z[i]}};
  std::vector<int> ids(static_cast<std::size_t>(nb));
  if (nb > 0 && ex_get_elem_blk_ids(exo, ids.data()) < 0) return fail("cannot read the element block ids");
  // Names written by write_exodus ("hexflow:material=M") give the material back.
  std::vector<std::vector<char>> name_store(static_cast<std::size_t>(nb), std::vector<char>(MAX_STR_LENGTH + 1, '\0'));
  std::vector<char*> names(static_cast<std::size_t>(nb));
  for (int b = 0; b < nb; ++b) names[static_cast<std::size_t>(b)] = name_store[static_cast<std::size_t>(b)].data();
  const bool have_names = nb > 0 && ex_get_names(exo, EX_ELEM_BLOCK, names.data()) >= 0;
  std::int64_t skipped = 0;
  std::map<std::string, std::int64_t> skipped_types;
  std::vector<int> conn;
  for (int b = 0; b < nb; ++b) {
    char type[MAX_STR_LENGTH + 1] = {0};
    int n_in_block = 0, npe = 0, nattr = 0;
    if (ex_get_elem_block(exo, ids[static_cast<std::size_t>(b)], type, &n_in_block, &npe, &nattr) < 0)
      return fail("cannot read element block " + std::to_string(ids[static_cast<std::size_t>(b)]));
    std::string t(type);
    for (char& c : t) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const bool hex = t.compare(0, 3, "HEX") == 0;
    if (!hex) {
      if (t.compare(0, 3, "TET") == 0 || t.compare(0, 5, "WEDGE") == 0 || t.compare(0, 3, "PYR") == 0)
        return fail("element block " + std::to_string(ids[static_cast<std::size_t>(b)]) + ": unsupported volume elements " + t + " (only hexahedra)");
      skipped += n_in_block;
      skipped_types[t] += n_in_block;
      continue;
    }
    if (npe != 8) return fail("element block " + std::to_string(ids[static_cast<std::size_t>(b)]) + ": " + t + " with " +
                              std::to_string(npe) + " nodes per element (only linear HEX8)");
    conn.resize(static_cast<std::size_t>(n_in_block) * 8);
    if (n_in_block > 0 && ex_get_elem_conn(exo, ids[static_cast<std::size_t>(b)], conn.data()) < 0)
      return fail("cannot read the connectivity of block " + std::to_string(ids[static_cast<std::size_t>(b)]));
    int material = ids[static_cast<std::size_t>(b)];
    if (have_names) {
      const std::string nm(names[static_cast<std::size_t>(b)]);
      std::int64_t m;
      if (nm.compare(0, 17, "hexflow:material=") == 0 && parse_int(nm.substr(17), m) && m >= INT32_MIN && m <= INT32_MAX)
        material = static_cast<int>(m);
    }
    for (int e = 0; e < n_in_block; ++e) {
      Hex h;
      for (int k = 0; k < 8; ++k) {
        const int v = conn[static_cast<std::size_t>(8 * e + k)];
        if (v < 1 || v > nn)
          return fail("block " + std::to_string(ids[static_cast<std::size_t>(b)]) + ", element " + std::to_string(e + 1) +
                      ": node " + std::to_string(v) + " out of range [1, " + std::to_string(nn) + "]");
        h[static_cast<std::size_t>(k)] = v - 1;
      }
      mesh.hexes.push_back(h);
      mesh.materials.push_back(material);
    }
  }
  // The element number map restores the written order when it is a permutation.
  if (skipped == 0 && ne == static_cast<int>(mesh.hexes.size()) && ne > 0) {
    std::vector<int> map(static_cast<std::size_t>(ne));
    if (ex_get_elem_num_map(exo, map.data()) >= 0) {
      std::vector<std::int64_t> tags(map.begin(), map.end());
      order_hexes_by_tag(mesh, tags);
    }
  }
  ex_close(exo);
  std::vector<std::pair<std::string, std::int64_t>> sk;
  for (const auto& [type, n] : skipped_types) sk.emplace_back(type, n);
  const std::string w = skipped_cells_warning(sk);
  if (!w.empty()) r.warnings.push_back(w);
  return r;
}

IO_report write_exodus(const std::string& file, const Hex_mesh_data& mesh) {
  ex_opts(0);
  if (mesh.points.size() > static_cast<std::size_t>(INT32_MAX) || mesh.hexes.size() > static_cast<std::size_t>(INT32_MAX))
    return failure(file, Status::invalid_input, "too many vertices or hexes for the 32-bit Exodus API");
  // Written under a temporary name in the same folder, renamed at the end (as
  // write_atomically() does for the text formats: the library opens files by name).
  static int counter = 0;
  const std::string tmp = file + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  int comp_ws = 8, io_ws = 8;
  const int exo = ex_create(tmp.c_str(), EX_CLOBBER, &comp_ws, &io_ws);
  if (exo < 0) return failure(file, Status::io_error, "cannot create file");
  auto fail = [&](const std::string& m) {
    ex_close(exo);
    std::remove(tmp.c_str());
    return failure(file, Status::io_error, m);
  };
  std::map<int, std::vector<std::size_t>> by_material;
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) by_material[mesh.materials[h]].push_back(h);
  // Block ids must be positive: material m gets id m + s (s = 0 when every
  // material is >= 1), and the block is named "hexflow:material=m".
  const int min_m = by_material.empty() ? 1 : by_material.begin()->first;
  const std::int64_t shift = min_m >= 1 ? 0 : 1 - static_cast<std::int64_t>(min_m);
  if (!by_material.empty() && by_material.rbegin()->first + shift > INT32_MAX)
    return fail("materials span more than the int range of Exodus block ids");
  const std::int64_t np = static_cast<std::int64_t>(mesh.points.size()), ne = static_cast<std::int64_t>(mesh.hexes.size());
  if (ex_put_init(exo, "hexflow", 3, np, ne, static_cast<std::int64_t>(by_material.size()), 0, 0) < 0)
    return fail("cannot write the Exodus header");
  std::vector<double> x(mesh.points.size()), y(x.size()), z(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) { x[i] = mesh.points[i][0]; y[i] = mesh.points[i][1]; z[i] = mesh.points[i][2]; }
  if (np > 0 && ex_put_coord(exo, x.data(), y.data(), z.data()) < 0) return fail("cannot write the coordinates");
  std::vector<int> map;
  map.reserve(mesh.hexes.size());
  std::vector<std::string> names;
  std::vector<int> conn;
  for (const auto& [m, hexes] : by_material) {
    const int id = static_cast<int>(m + shift);
    if (ex_put_elem_block(exo, id, "HEX8", static_cast<std::int64_t>(hexes.size()), 8, 0) < 0)
      return fail("cannot write element block " + std::to_string(id));
    conn.clear();
    for (std::size_t h : hexes) {
      for (Index v : mesh.hexes[h]) conn.push_back(static_cast<int>(v + 1));
      map.push_back(static_cast<int>(h + 1));
    }
    if (ex_put_elem_conn(exo, id, conn.data()) < 0) return fail("cannot write the connectivity of block " + std::to_string(id));
    names.push_back("hexflow:material=" + std::to_string(m));
  }
  if (!names.empty()) {
    std::vector<char*> p;
    for (std::string& s : names) p.push_back(&s[0]);
    if (ex_put_names(exo, EX_ELEM_BLOCK, p.data()) < 0) return fail("cannot write the block names");
  }
  if (ne > 0 && ex_put_elem_num_map(exo, map.data()) < 0) return fail("cannot write the element number map");
  if (ex_close(exo) < 0) {
    std::remove(tmp.c_str());
    return failure(file, Status::io_error, "cannot finish writing the file");
  }
  if (std::rename(tmp.c_str(), file.c_str()) != 0) {
    std::remove(tmp.c_str());
    return failure(file, Status::io_error, "cannot rename the temporary file into place");
  }
  IO_report r;
  r.file = file;
  return r;
}

#endif

} // namespace internal
} // namespace hexflow
