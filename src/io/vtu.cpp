// VTK XML UnstructuredGrid (.vtu): written in ASCII, or with raw appended
// data (IO_options::binary); read in every layout Vtk_xml decodes (ascii,
// base64 binary with or without zlib, appended raw or base64).

#include <hexflow/IO/internal/ecosystem.h>
#include <hexflow/IO/internal/formats.h>

#include <cstring>

namespace hexflow {
namespace internal {

void read_vtu(const std::string& file, std::string_view text, const IO_options& options, Hex_mesh_data& mesh,
              std::vector<std::string>& warnings) {
  Vtk_xml x;
  x.parse(file, text);
  const Xml_element& root = x.elements[0];
  if (root.attribute("type") != "UnstructuredGrid")
    x.fail(0, "not a VTK UnstructuredGrid file (type=\"" + root.attribute("type") + "\")");
  const long piece = x.find("Piece");
  if (piece < 0) x.fail(0, "no <Piece>");
  if (x.find("Piece", piece + 1) >= 0) x.fail(x.elements[static_cast<std::size_t>(x.find("Piece", piece + 1))].offset, "several pieces are not supported");
  const Xml_element& pc = x.elements[static_cast<std::size_t>(piece)];
  std::int64_t np, nc;
  if (!parse_int(pc.attribute("NumberOfPoints"), np) || np < 0) x.fail(pc.offset, "bad NumberOfPoints");
  if (!parse_int(pc.attribute("NumberOfCells"), nc) || nc < 0) x.fail(pc.offset, "bad NumberOfCells");
  // Every point takes at least 3 bytes, every cell 3 (even zlib-compressed data
  // cannot be 1000x smaller than this bound in practice: refuse absurd counts).
  const std::uint64_t limit = 1000ull * text.size() + 1000;
  if (static_cast<std::uint64_t>(np) > limit || static_cast<std::uint64_t>(nc) > limit)
    x.fail(pc.offset, "NumberOfPoints/NumberOfCells (" + std::to_string(np) + ", " + std::to_string(nc) +
                          ") are far more than a file of " + std::to_string(text.size()) + " bytes can hold");
  auto section_array = [&](const char* section, const std::string& name, bool required) -> long {
    const long s = x.find(section, piece);
    if (s < 0) {
      if (required) x.fail(pc.offset, std::string("no <") + section + ">");
      return -1;
    }
    for (long i = s + 1; i < static_cast<long>(x.elements.size()) &&
                         x.elements[static_cast<std::size_t>(i)].depth > x.elements[static_cast<std::size_t>(s)].depth; ++i)
      if (x.elements[static_cast<std::size_t>(i)].name == "DataArray" &&
          (name.empty() || x.elements[static_cast<std::size_t>(i)].attribute("Name") == name))
        return i;
    if (required) x.fail(x.elements[static_cast<std::size_t>(s)].offset, std::string("<") + section + "> has no DataArray " + name);
    return -1;
  };
  std::string bytes;
  Scalar_type t;
  // points
  const long pa = section_array("Points", "", true);
  x.data_array(x.elements[static_cast<std::size_t>(pa)], static_cast<std::uint64_t>(np) * 3, bytes, t);
  mesh.points.resize(static_cast<std::size_t>(np));
  for (std::size_t i = 0; i < mesh.points.size(); ++i)
    for (std::size_t a = 0; a < 3; ++a)
      mesh.points[i][a] = scalar_to_double(reinterpret_cast<const unsigned char*>(bytes.data()), 3 * i + a, t);
  // cells
  auto ints = [&](long index, std::uint64_t count, std::vector<std::int64_t>& out) {
    const Xml_element& el = x.elements[static_cast<std::size_t>(index)];
    x.data_array(el, count, bytes, t);
    out.resize(static_cast<std::size_t>(count));
    for (std::size_t i = 0; i < out.size(); ++i)
      if (!scalar_to_int64(reinterpret_cast<const unsigned char*>(bytes.data()), i, t, out[i]))
        x.fail(el.offset, "DataArray '" + el.attribute("Name") + "': value " + std::to_string(i) + " is not an integer");
  };
  std::vector<std::int64_t> offsets, types, conn;
  ints(section_array("Cells", "offsets", true), static_cast<std::uint64_t>(nc), offsets);
  ints(section_array("Cells", "types", true), static_cast<std::uint64_t>(nc), types);
  const std::int64_t nconn = nc == 0 ? 0 : offsets.back();
  if (nconn < 0 || static_cast<std::uint64_t>(nconn) > 64 * limit) x.fail(pc.offset, "bad last cell offset " + std::to_string(nconn));
  ints(section_array("Cells", "connectivity", true), static_cast<std::uint64_t>(nconn), conn);
  // materials
  std::vector<std::int64_t> mat;
  long ma = section_array("CellData", options.material_array, false);
  if (ma < 0)
    for (const char* alt : {"material", "MaterialId", "material_id", "Material", "mat", "CellEntityIds", "gmsh:physical",
                            "medit:ref", "block_id"}) {
      ma = section_array("CellData", alt, false);
      if (ma >= 0) break;
    }
  if (ma >= 0) ints(ma, static_cast<std::uint64_t>(nc), mat);
  else warnings.push_back("no material array in the cell data: every material is 0");
  std::unordered_map<int, std::int64_t> skipped;
  std::int64_t prev = 0;
  for (std::int64_t c = 0; c < nc; ++c) {
    const std::int64_t b = prev, e = offsets[static_cast<std::size_t>(c)];
    prev = e;
    if (e < b || e > nconn) x.fail(pc.offset, "cell " + std::to_string(c) + ": bad offset " + std::to_string(e));
    const std::int64_t type = types[static_cast<std::size_t>(c)];
    if (type == 12 || type == 11) {
      if (e - b != 8) x.fail(pc.offset, "cell " + std::to_string(c) + ": a hexahedron with " + std::to_string(e - b) + " vertices");
      Hex h;
      for (int k = 0; k < 8; ++k) {
        const std::int64_t v = conn[static_cast<std::size_t>(b + k)];
        if (v < 0 || v >= np)
          x.fail(pc.offset, "cell " + std::to_string(c) + ": vertex index " + std::to_string(v) + " out of range [0, " +
                                std::to_string(np) + ")");
        h[static_cast<std::size_t>(k)] = v;
      }
      if (type == 11) { std::swap(h[2], h[3]); std::swap(h[6], h[7]); }
      mesh.hexes.push_back(h);
      int m = 0;
      if (!mat.empty()) {
        const std::int64_t v = mat[static_cast<std::size_t>(c)];
        if (v < INT32_MIN || v > INT32_MAX) x.fail(pc.offset, "cell " + std::to_string(c) + ": material " + std::to_string(v) + " does not fit in an int");
        m = static_cast<int>(v);
      }
      mesh.materials.push_back(m);
    } else if (type == 10 || type == 13 || type == 14 || (type >= 24 && type <= 33) || type == 42) {
      x.fail(pc.offset, "cell " + std::to_string(c) + ": unsupported volume cell of VTK type " + std::to_string(type) + " (only hexahedra)");
    } else {
      ++skipped[static_cast<int>(type)];
    }
  }
  const std::string w = skipped_cells_warning(skipped, "VTK type");
  if (!w.empty()) warnings.push_back(w);
}

void write_vtu(Output& out, const Hex_mesh_data& mesh, const IO_options& options) {
  const bool raw = options.binary;
  const std::size_t np = mesh.points.size(), nc = mesh.hexes.size();
  out.text("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"");
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  out.text(b == 1 ? "LittleEndian" : "BigEndian");
  out.text("\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"");
  out.integer(static_cast<std::int64_t>(np));
  out.text("\" NumberOfCells=\"");
  out.integer(static_cast<std::int64_t>(nc));
  out.text("\">\n");
  std::uint64_t offset = 0;
  auto array = [&](const char* type, const char* name, int components, std::uint64_t bytes) {
    out.text("        <DataArray type=\"");
    out.text(type);
    out.text("\" Name=\"");
    std::string escaped;
    for (char c : std::string(name)) {
      if (c == '"') escaped += "&quot;";
      else if (c == '&') escaped += "&amp;";
      else if (c == '<') escaped += "&lt;";
      else escaped += c;
    }
    out.text(escaped);
    out.text("\"");
    if (components > 1) {
      out.text(" NumberOfComponents=\"");
      out.integer(components);
      out.text("\"");
    }
    if (raw) {
      out.text(" format=\"appended\" offset=\"");
      out.integer(static_cast<std::int64_t>(offset));
      out.text("\"/>\n");
      offset += 8 + bytes;
    } else {
      out.text(" format=\"ascii\">\n");
    }
  };
  auto end_array = [&]() { if (!raw) out.text("\n        </DataArray>\n"); };
  out.text("      <Points>\n");
  array("Float64", "Points", 3, np * 24);
  if (!raw)
    for (std::size_t i = 0; i < np; ++i) {
      out.text(i ? "\n" : "");
      out.real(mesh.points[i][0]); out.put(' ');
      out.real(mesh.points[i][1]); out.put(' ');
      out.real(mesh.points[i][2]);
    }
  end_array();
  out.text("      </Points>\n      <Cells>\n");
  array("Int64", "connectivity", 1, nc * 64);
  if (!raw)
    for (std::size_t h = 0; h < nc; ++h) {
      out.text(h ? "\n" : "");
      for (int k = 0; k < 8; ++k) { if (k) out.put(' '); out.integer(mesh.hexes[h][static_cast<std::size_t>(k)]); }
    }
  end_array();
  array("Int64", "offsets", 1, nc * 8);
  if (!raw)
    for (std::size_t h = 0; h < nc; ++h) { out.put(h % 16 ? ' ' : '\n'); out.integer(static_cast<std::int64_t>(8 * (h + 1))); }
  end_array();
  array("UInt8", "types", 1, nc);
  if (!raw)
    for (std::size_t h = 0; h < nc; ++h) out.text(h % 32 ? " 12" : "\n12");
  end_array();
  out.text("      </Cells>\n      <CellData Scalars=\"");
  out.text(options.material_array);
  out.text("\">\n");
  array("Int32", options.material_array.c_str(), 1, nc * 4);
  if (!raw)
    for (std::size_t h = 0; h < nc; ++h) { out.put(h % 16 ? ' ' : '\n'); out.integer(mesh.materials[h]); }
  end_array();
  out.text("      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n");
  if (raw) {
    out.text("  <AppendedData encoding=\"raw\">\n   _");
    auto native = [&](const void* p, std::size_t n) { out.text(std::string_view(static_cast<const char*>(p), n)); };
    auto header = [&](std::uint64_t n) { native(&n, 8); };
    header(np * 24);
    for (const Point_3d& p : mesh.points) native(p.data(), 24);
    header(nc * 64);
    for (const Hex& h : mesh.hexes) { std::int64_t v[8]; for (int k = 0; k < 8; ++k) v[k] = h[static_cast<std::size_t>(k)]; native(v, 64); }
    header(nc * 8);
    for (std::size_t h = 0; h < nc; ++h) { const std::int64_t v = static_cast<std::int64_t>(8 * (h + 1)); native(&v, 8); }
    header(nc);
    for (std::size_t h = 0; h < nc; ++h) out.put(static_cast<char>(12));
    header(nc * 4);
    for (int m : mesh.materials) { const std::int32_t v = m; native(&v, 4); }
    out.text("\n  </AppendedData>\n");
  }
  out.text("</VTKFile>\n");
}

} // namespace internal
} // namespace hexflow
