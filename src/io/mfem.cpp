// MFEM mesh v1.0-v1.3 reader (linear, conforming): elements of geometry 5
// (cube) with attribute = material; boundary and attribute sets skipped.

#include <hexflow/IO/internal/formats.h>

namespace hexflow {
namespace internal {
namespace {

// MFEM geometry types (mesh/geom.hpp): vertex count and name.
constexpr int geometry_vertices[8] = {1, 2, 3, 4, 4, 8, 6, 5};
constexpr const char* geometry_names[8] = {"points",        "segments", "triangles", "squares",
                                           "a tetrahedron", "a cube",   "a prism",   "a pyramid"};
constexpr int mfem_cube = 5;

int geometry_of(Tokenizer& tok, std::int64_t g) {
  if (g < 0 || g > 7) tok.fail("unknown MFEM geometry type " + std::to_string(g));
  return static_cast<int>(g);
}

} // namespace

void read_mfem(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings) {
  tok.expect("MFEM");
  const std::string_view header = trim(tok.rest_of_line());
  if (!(header == "mesh v1.0" || header == "mesh v1.1" || header == "mesh v1.2" || header == "mesh v1.3"))
    tok.fail("unsupported MFEM format 'MFEM " + std::string(header) +
             "' (expected 'MFEM mesh v1.0' to 'v1.3')");

  bool dimension_seen = false, elements_seen = false, vertices_seen = false;
  // Vertices come last: indices are checked at the end, located by these.
  std::vector<long> hex_lines;
  std::vector<std::int64_t> hex_elements;
  std::unordered_map<int, std::int64_t> skipped;

  while (!tok.at_end()) {
    const std::string_view kw = tok.next("an MFEM section");
    if (kw == "dimension") {
      const std::int64_t d = tok.next_int("the dimension");
      if (d != 3) tok.fail("dimension " + std::to_string(d) + ": only 3D meshes are supported");
      dimension_seen = true;
    } else if (kw == "elements") {
      if (!dimension_seen) tok.fail("elements before dimension");
      if (elements_seen) tok.fail("a second elements section");
      elements_seen = true;
      const std::int64_t n = tok.next_count("elements count", 6);
      mesh.hexes.reserve(static_cast<std::size_t>(n));
      mesh.materials.reserve(static_cast<std::size_t>(n));
      hex_lines.reserve(static_cast<std::size_t>(n));
      for (std::int64_t e = 0; e < n; ++e) {
        const std::int64_t attribute = tok.next_int([&] {
          return "the attribute of element " + std::to_string(e) + " (elements " + std::to_string(n) + ")";
        });
        const long line = tok.line();
        const int g =
            geometry_of(tok, tok.next_int([&] { return "the geometry of element " + std::to_string(e); }));
        if (g == mfem_cube) {
          Hex h;
          for (std::size_t j = 0; j < 8; ++j)
            h[j] = tok.next_int(
                [&] { return "vertex " + std::to_string(j) + " of element " + std::to_string(e); });
          mesh.hexes.push_back(h);
          mesh.materials.push_back(to_material(tok, attribute));
          hex_lines.push_back(line);
          hex_elements.push_back(e);
        } else if (g >= 4) {
          tok.fail("element " + std::to_string(e) + " is " + geometry_names[g] + " (MFEM geometry " +
                   std::to_string(g) + "): only hexahedra (5) are supported");
        } else {
          ++skipped[g];
          for (int j = 0; j < geometry_vertices[g]; ++j)
            tok.next_int([&] { return "a vertex of element " + std::to_string(e); });
        }
      }
    } else if (kw == "boundary") {
      const std::int64_t n = tok.next_count("boundary count", 6);
      for (std::int64_t b = 0; b < n; ++b) {
        tok.next_int([&] {
          return "the attribute of boundary element " + std::to_string(b) + " (boundary " +
                 std::to_string(n) + ")";
        });
        const int g = geometry_of(
            tok, tok.next_int([&] { return "the geometry of boundary element " + std::to_string(b); }));
        for (int j = 0; j < geometry_vertices[g]; ++j)
          tok.next_int([&] { return "a vertex of boundary element " + std::to_string(b); });
      }
    } else if (kw == "vertices") {
      if (vertices_seen) tok.fail("a second vertices section");
      vertices_seen = true;
      const std::int64_t n = tok.next_int("the vertex count");
      if (tok.peek() == "nodes") {
        tok.next_token();
        tok.fail("curved MFEM meshes are not supported (vertices followed by nodes)");
      }
      const std::int64_t sdim = tok.next_int("the space dimension of the vertices");
      if (sdim != 3) tok.fail("vertex space dimension " + std::to_string(sdim) + ": only 3 is supported");
      tok.check_count(n, "vertex count", 6);
      mesh.points.resize(static_cast<std::size_t>(n));
      static const char* const axis[3] = {"x", "y", "z"};
      for (std::int64_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k)
          mesh.points[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = tok.next_real([&] {
            return std::string(axis[k]) + " coordinate of vertex " + std::to_string(i) + " (vertices " +
                   std::to_string(n) + ")";
          });
    } else if (kw == "nodes") {
      tok.fail("curved MFEM meshes are not supported (nodes section)");
    } else if (kw == "attribute_sets" || kw == "bdr_attribute_sets") {
      // Lines '"name" k a1 .. ak' whose names may hold blanks.
      const std::int64_t n = tok.next_count(std::string(kw) + " count", 2);
      tok.skip_lines(n, std::string("a line of ") + std::string(kw));
    } else if (kw == "vertex_parents" || kw == "coarse_elements") {
      tok.fail("non-conforming MFEM meshes (" + std::string(kw) + ") are not supported");
    } else if (kw == "mfem_serial_mesh_end" || kw == "mfem_mesh_end") {
      break;
    } else {
      tok.fail_not_keyword(kw, "an MFEM section");
    }
  }
  if (!elements_seen) tok.fail_at(tok.last_line(), "no elements section");
  if (!vertices_seen) tok.fail_at(tok.last_line(), "no vertices section");
  const std::size_t nv = mesh.points.size();
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    for (Index v : mesh.hexes[h])
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        tok.fail_at(hex_lines[h], "element " + std::to_string(hex_elements[h]) + ": vertex index " +
                                      std::to_string(v) + " out of range [0, " + std::to_string(nv) + ")");
  std::vector<std::pair<std::string, std::int64_t>> named;
  for (int g = 0; g < 4; ++g)
    if (skipped.count(g)) named.emplace_back(geometry_names[g], skipped[g]);
  const std::string w = skipped_cells_warning(named);
  if (!w.empty()) warnings.push_back(w);
}

} // namespace internal
} // namespace hexflow
