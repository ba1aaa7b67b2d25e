// MEDIT ASCII .mesh reader and writer: Vertices and Hexahedra (ref =
// material); other sections are skipped, other volume elements refused.

#include <hexflow/IO/internal/formats.h>

#include <array>

namespace hexflow {
namespace internal {
namespace {

enum class Kind { skip, lower, volume };

struct Section_info {
  const char* name;
  int values; ///< numbers per record
  Kind kind;
};

// Record sizes for a 3D mesh (each element: its vertices then a ref).
constexpr std::array<Section_info, 28> sections = {{
    {"Edges", 3, Kind::lower},
    {"Triangles", 4, Kind::lower},
    {"Quadrilaterals", 5, Kind::lower},
    {"EdgesP2", 4, Kind::lower},
    {"TrianglesP2", 7, Kind::lower},
    {"QuadrilateralsQ2", 10, Kind::lower},
    {"Tetrahedra", 5, Kind::volume},
    {"Prisms", 7, Kind::volume},
    {"Pyramids", 6, Kind::volume},
    {"TetrahedraP2", 11, Kind::volume},
    {"HexahedraQ2", 28, Kind::volume},
    {"Corners", 1, Kind::skip},
    {"Ridges", 1, Kind::skip},
    {"RequiredVertices", 1, Kind::skip},
    {"RequiredEdges", 1, Kind::skip},
    {"RequiredTriangles", 1, Kind::skip},
    {"RequiredQuadrilaterals", 1, Kind::skip},
    {"RequiredTetrahedra", 1, Kind::skip},
    {"RequiredHexahedra", 1, Kind::skip},
    {"Normals", 3, Kind::skip},
    {"Tangents", 3, Kind::skip},
    {"NormalAtVertices", 2, Kind::skip},
    {"NormalAtTriangleVertices", 3, Kind::skip},
    {"NormalAtQuadrilateralVertices", 3, Kind::skip},
    {"TangentAtVertices", 2, Kind::skip},
    {"TangentAtEdgeVertices", 3, Kind::skip},
    {"Crack", 2, Kind::skip},
    {"Equivalences", 2, Kind::skip},
}};

bool starts_like_keyword(std::string_view t) {
  return !t.empty() && ((t[0] >= 'A' && t[0] <= 'Z') || (t[0] >= 'a' && t[0] <= 'z'));
}

} // namespace

void read_medit(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings) {
  tok.expect("MeshVersionFormatted");
  const std::int64_t version = tok.next_int("the MEDIT version");
  if (version < 1 || version > 4) tok.fail("unsupported MEDIT version " + std::to_string(version));
  bool dimension_seen = false;
  bool vertices_seen = false;
  std::vector<std::pair<std::string, std::int64_t>> skipped;

  while (!tok.at_end()) {
    const std::string_view kw = tok.next("a MEDIT keyword");
    if (iequals(kw, "End")) break;
    if (iequals(kw, "Dimension")) {
      const std::int64_t d = tok.next_int("the dimension");
      if (d != 3) tok.fail("Dimension " + std::to_string(d) + ": only 3D meshes are supported");
      dimension_seen = true;
    } else if (iequals(kw, "Vertices")) {
      if (!dimension_seen) tok.fail("Vertices before Dimension");
      if (vertices_seen) tok.fail("a second Vertices section");
      vertices_seen = true;
      const std::int64_t n = tok.next_count("Vertices count", 8);
      mesh.points.resize(static_cast<std::size_t>(n));
      static const char* const axis[3] = {"x", "y", "z"};
      for (std::int64_t i = 0; i < n; ++i) {
        Point_3d& p = mesh.points[static_cast<std::size_t>(i)];
        for (int k = 0; k < 3; ++k)
          p[static_cast<std::size_t>(k)] = tok.next_real([&] {
            return std::string(axis[k]) + " coordinate of vertex " + std::to_string(i + 1) + " (Vertices " +
                   std::to_string(n) + ")";
          });
        tok.next_int([&] { return "the ref of vertex " + std::to_string(i + 1); });
      }
    } else if (iequals(kw, "Hexahedra")) {
      if (!vertices_seen) tok.fail("Hexahedra before Vertices");
      const std::int64_t n = tok.next_count("Hexahedra count", 18);
      const std::size_t nv = mesh.points.size();
      const std::size_t first = mesh.hexes.size();
      mesh.hexes.resize(first + static_cast<std::size_t>(n));
      mesh.materials.resize(first + static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) {
        Hex& h = mesh.hexes[first + static_cast<std::size_t>(i)];
        for (std::size_t j = 0; j < 8; ++j) {
          const std::int64_t v = tok.next_int([&] {
            return "vertex " + std::to_string(j + 1) + " of hexahedron " + std::to_string(i + 1) +
                   " (Hexahedra " + std::to_string(n) + ")";
          });
          // MEDIT numbers vertices from 1.
          if (v < 1 || static_cast<std::uint64_t>(v) > nv)
            tok.fail("hexahedron " + std::to_string(i + 1) + ": vertex " + std::to_string(v) +
                     " out of range [1, " + std::to_string(nv) + "]");
          h[j] = v - 1;
        }
        mesh.materials[first + static_cast<std::size_t>(i)] =
            to_material(tok, tok.next_int([&] { return "the ref of hexahedron " + std::to_string(i + 1); }));
      }
    } else if (iequals(kw, "Identifier") || iequals(kw, "Geometry")) {
      // A quoted string, possibly with blanks.
      std::string_view t = tok.next("a quoted string");
      while (t.size() >= 1 && t.front() == '"' && (t.size() == 1 || t.back() != '"')) {
        t = tok.next("the end of a quoted string");
        if (!t.empty() && t.back() == '"') break;
      }
    } else {
      const Section_info* info = nullptr;
      for (const Section_info& s : sections)
        if (iequals(kw, s.name)) info = &s;
      if (info == nullptr && !starts_like_keyword(kw)) tok.fail_not_keyword(kw, "a MEDIT keyword");
      if (info != nullptr && info->kind == Kind::volume)
        tok.fail(std::string(info->name) + " are not supported: only hexahedral meshes are read");
      const std::string name = info ? info->name : std::string(kw);
      const std::int64_t n =
          tok.next_count(name + " count", info ? 2 * static_cast<std::size_t>(info->values) : 2);
      if (info != nullptr) {
        for (std::int64_t i = 0; i < n * info->values; ++i) {
          const std::string_view t = tok.next(
              [&] { return "a value of " + name + " record " + std::to_string(i / info->values + 1); });
          double d;
          if (!parse_real(t, d))
            tok.fail_expected(t, "a number in " + name + " record " + std::to_string(i / info->values + 1) +
                                     " (" + name + " " + std::to_string(n) + ")");
        }
        if (info->kind == Kind::lower) skipped.emplace_back(name, n);
      } else {
        // Unknown section: its records are numbers up to the next keyword.
        double d;
        while (!tok.at_end() && parse_real(tok.peek(), d)) tok.next_token();
        warnings.push_back(tok.file() + ": skipped unknown MEDIT section '" + name + "'");
      }
    }
  }
  if (!dimension_seen) tok.fail_at(tok.last_line(), "no Dimension");
  const std::string w = skipped_cells_warning(skipped);
  if (!w.empty()) warnings.push_back(w);
}

void write_medit(Output& out, const Hex_mesh_data& mesh) {
  out.text("MeshVersionFormatted 2\n\nDimension 3\n\nVertices\n");
  out.integer(static_cast<std::int64_t>(mesh.points.size()));
  out.put('\n');
  for (const Point_3d& p : mesh.points) {
    for (double x : p) {
      out.real(x);
      out.put(' ');
    }
    out.text("0\n");
  }
  out.text("\nHexahedra\n");
  out.integer(static_cast<std::int64_t>(mesh.hexes.size()));
  out.put('\n');
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    for (Index v : mesh.hexes[h]) {
      out.integer(v + 1);
      out.put(' ');
    }
    out.integer(mesh.materials[h]);
    out.put('\n');
  }
  out.text("\nEnd\n");
}

} // namespace internal
} // namespace hexflow
