// Gmsh MSH 2.2 and 4.1 ASCII reader and writer.
//
// Material convention (see write_hex_mesh.h): a hex's material is the
// physical tag of its volume, or its elementary (entity) tag without one.
// Gmsh tags must be positive, so the writer stores material m as physical and
// entity tag m + s, with s = 0 when every material is >= 1, else
// s = 1 - min(material); each physical group is named "hexflow:material=m",
// and the reader maps a volume physical tag so named back to m.

#include <hexflow/IO/internal/formats.h>
#include <hexflow/internal/hex_ordering.h>

#include <algorithm>
#include <limits>
#include <map>

namespace hexflow {
namespace internal {
namespace {

constexpr std::string_view material_name_prefix = "hexflow:material=";
constexpr int gmsh_hexahedron = 5;

struct Gmsh_type {
  int nodes = 0; ///< 0: unknown type
  int dim = 0;
  const char* name = "";
};

Gmsh_type gmsh_type(std::int64_t t) {
  switch (t) {
    case 1: return {2, 1, "a line"};
    case 2: return {3, 2, "a triangle"};
    case 3: return {4, 2, "a quadrangle"};
    case 4: return {4, 3, "a tetrahedron"};
    case 5: return {8, 3, "a hexahedron"};
    case 6: return {6, 3, "a prism"};
    case 7: return {5, 3, "a pyramid"};
    case 8: return {3, 1, "a second-order line"};
    case 9: return {6, 2, "a second-order triangle"};
    case 10: return {9, 2, "a second-order quadrangle"};
    case 11: return {10, 3, "a second-order tetrahedron"};
    case 12: return {27, 3, "a second-order hexahedron (27 nodes)"};
    case 13: return {18, 3, "a second-order prism"};
    case 14: return {14, 3, "a second-order pyramid"};
    case 15: return {1, 0, "a point"};
    case 16: return {8, 2, "a second-order quadrangle (8 nodes)"};
    case 17: return {20, 3, "a second-order hexahedron (20 nodes)"};
    case 18: return {15, 3, "a second-order prism (15 nodes)"};
    case 19: return {13, 3, "a second-order pyramid (13 nodes)"};
    case 20: return {9, 2, "a third-order triangle (9 nodes)"};
    case 21: return {10, 2, "a third-order triangle"};
    case 22: return {12, 2, "a fourth-order triangle (12 nodes)"};
    case 23: return {15, 2, "a fourth-order triangle"};
    case 24: return {15, 2, "a fifth-order triangle (15 nodes)"};
    case 25: return {21, 2, "a fifth-order triangle"};
    case 26: return {4, 1, "a third-order line"};
    case 27: return {5, 1, "a fourth-order line"};
    case 28: return {6, 1, "a fifth-order line"};
    case 29: return {20, 3, "a third-order tetrahedron"};
    case 30: return {35, 3, "a fourth-order tetrahedron"};
    case 31: return {56, 3, "a fifth-order tetrahedron"};
    case 92: return {64, 3, "a third-order hexahedron"};
    case 93: return {125, 3, "a fourth-order hexahedron"};
    default: return {};
  }
}

class Gmsh_reader {
public:
  Gmsh_reader(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings)
      : tok_(tok), mesh_(mesh), warnings_(warnings) {}

  void read();

private:
  void read_format();
  void read_physical_names();
  void read_entities();
  void read_nodes_2();
  void read_nodes_4();
  void read_elements_2();
  void read_elements_4();
  void skip_section(std::string_view name);
  void end_of(std::string_view end_keyword, const std::string& hint);
  /// The type `t` of `element` ("element 12", "element block 3"): an error
  /// unless it is known and a hexahedron or of lower dimension.
  template <class D>
  Gmsh_type element_type(std::int64_t t, const D& element);
  void add_hex(std::int64_t element_tag, std::int64_t material, bool physical);

  Tokenizer& tok_;
  Hex_mesh_data& mesh_;
  Warnings& warnings_;
  int major_ = 0;
  bool nodes_seen_ = false, elements_seen_ = false;
  Tag_map nodes_{0};
  std::unordered_map<std::int64_t, std::int64_t> volume_physical_; // 4.1: volume entity -> first physical tag
  std::unordered_map<std::int64_t, int> named_material_;           // physical tag -> material, from names
  std::vector<std::int64_t> element_tags_;
  std::vector<char> material_is_physical_;
  std::unordered_map<int, std::int64_t> skipped_;
};

void Gmsh_reader::read() {
  read_format();
  while (!tok_.at_end()) {
    const std::string_view kw = tok_.next("a $Section");
    if (kw == "$PhysicalNames") {
      read_physical_names();
    } else if (kw == "$Entities" && major_ == 4) {
      read_entities();
    } else if (kw == "$Nodes") {
      if (nodes_seen_) tok_.fail("a second $Nodes section");
      nodes_seen_ = true;
      major_ == 2 ? read_nodes_2() : read_nodes_4();
    } else if (kw == "$Elements") {
      if (!nodes_seen_) tok_.fail("$Elements before $Nodes");
      if (elements_seen_) tok_.fail("a second $Elements section");
      elements_seen_ = true;
      major_ == 2 ? read_elements_2() : read_elements_4();
    } else if (kw.size() > 1 && kw[0] == '$' && kw.substr(0, 4) != "$End") {
      skip_section(kw.substr(1));
    } else {
      tok_.fail_expected(kw, "a $Section");
    }
  }
  if (!nodes_seen_) tok_.fail_at(tok_.last_line(), "no $Nodes section");
  if (!elements_seen_) tok_.fail_at(tok_.last_line(), "no $Elements section");
  for (std::size_t h = 0; h < mesh_.materials.size(); ++h) {
    if (!material_is_physical_[h]) continue;
    auto it = named_material_.find(mesh_.materials[h]);
    if (it != named_material_.end()) mesh_.materials[h] = it->second;
  }
  order_hexes_by_tag(mesh_, element_tags_);
  const std::string w = skipped_cells_warning(skipped_, "Gmsh type");
  if (!w.empty()) warnings_.push_back(w);
}

void Gmsh_reader::read_format() {
  const std::string_view first = tok_.next("$MeshFormat");
  if (first == "$NOD" || first == "$NOE")
    tok_.fail("Gmsh MSH 1 files are not supported (use MSH 2.2 or 4.1)");
  if (first != "$MeshFormat") tok_.fail_expected(first, "$MeshFormat");
  const std::string_view version = tok_.next("the MSH version");
  const std::int64_t file_type = tok_.next_int("the MSH file type (0: ASCII)");
  tok_.next_int("the MSH data size");
  if (file_type == 1) tok_.fail("binary Gmsh files are not supported (save as ASCII MSH 2.2 or 4.1)");
  if (file_type != 0) tok_.fail("unknown MSH file type " + std::to_string(file_type));
  if (version == "2" || version == "2.0" || version == "2.1" || version == "2.2")
    major_ = 2;
  else if (version == "4.1")
    major_ = 4;
  else if (version == "4" || version == "4.0")
    tok_.fail("MSH 4.0 is not supported (use MSH 4.1 or 2.2)");
  else
    tok_.fail("unsupported MSH version " + quoted(version) + " (expected 2.2 or 4.1)");
  end_of("$EndMeshFormat", "");
}

void Gmsh_reader::end_of(std::string_view end_keyword, const std::string& hint) {
  const std::string_view t = tok_.next(end_keyword);
  if (t != end_keyword) tok_.fail_expected(t, std::string(end_keyword) + hint);
}

void Gmsh_reader::skip_section(std::string_view name) {
  const std::string end = "$End" + std::string(name);
  for (;;) {
    const std::string_view t = tok_.next(end);
    if (t == end) return;
  }
}

void Gmsh_reader::read_physical_names() {
  const std::int64_t n = tok_.next_count("$PhysicalNames count", 6);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t dim = tok_.next_int("the dimension of a physical name");
    const std::int64_t tag = tok_.next_int("the tag of a physical name");
    std::string_view name = trim(tok_.rest_of_line());
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
    if (dim == 3 && name.substr(0, material_name_prefix.size()) == material_name_prefix) {
      std::int64_t m;
      if (parse_int(name.substr(material_name_prefix.size()), m)) named_material_[tag] = to_material(tok_, m);
    }
  }
  end_of("$EndPhysicalNames", " (more names than announced?)");
}

void Gmsh_reader::read_entities() {
  std::int64_t counts[4];
  static const char* const kinds[4] = {"point", "curve", "surface", "volume"};
  for (int d = 0; d < 4; ++d)
    counts[d] = tok_.next_count(std::string("number of ") + kinds[d] + " entities", 8);
  for (int d = 0; d < 4; ++d)
    for (std::int64_t i = 0; i < counts[d]; ++i) {
      auto what = [&] {
        return std::string("the ") + kinds[d] + " entity " + std::to_string(i) + " ($Entities)";
      };
      const std::int64_t tag = tok_.next_int(what);
      for (int k = 0; k < (d == 0 ? 3 : 6); ++k) tok_.next_real(what);
      const std::int64_t nphys = tok_.next_count("number of physical tags", 2);
      for (std::int64_t p = 0; p < nphys; ++p) {
        const std::int64_t phys = tok_.next_int(what);
        if (d == 3 && p == 0) volume_physical_[tag] = phys;
      }
      if (d > 0) {
        const std::int64_t nb = tok_.next_count("number of bounding entities", 2);
        for (std::int64_t b = 0; b < nb; ++b) tok_.next_int(what);
      }
    }
  end_of("$EndEntities", " (more entities than announced?)");
}

void Gmsh_reader::read_nodes_2() {
  const std::int64_t n = tok_.next_count("$Nodes count", 8);
  nodes_ = Tag_map(n);
  mesh_.points.resize(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t tag = tok_.next_int(
        [&] { return "the tag of node " + std::to_string(i) + " ($Nodes " + std::to_string(n) + ")"; });
    if (!nodes_.insert(tag, i)) tok_.fail("node tag " + std::to_string(tag) + " appears twice");
    for (std::size_t k = 0; k < 3; ++k)
      mesh_.points[static_cast<std::size_t>(i)][k] =
          tok_.next_real([&] { return "a coordinate of node " + std::to_string(tag); });
  }
  end_of("$EndNodes", " after " + std::to_string(n) + " nodes (more nodes than the count?)");
}

void Gmsh_reader::read_nodes_4() {
  const std::int64_t blocks = tok_.next_count("number of node blocks", 8);
  const std::int64_t n = tok_.next_count("$Nodes count", 8);
  tok_.next_int("the minimum node tag");
  tok_.next_int("the maximum node tag");
  nodes_ = Tag_map(n);
  mesh_.points.resize(static_cast<std::size_t>(n));
  std::int64_t done = 0;
  for (std::int64_t b = 0; b < blocks; ++b) {
    auto what = [&] {
      return "the header of node block " + std::to_string(b) + " (of " + std::to_string(blocks) + ")";
    };
    const std::int64_t dim = tok_.next_int(what);
    tok_.next_int(what);
    const std::int64_t parametric = tok_.next_int(what);
    const std::int64_t count = tok_.next_count("node block size", 8);
    if (done + count > n)
      tok_.fail("node block " + std::to_string(b) + " brings the node count past the " + std::to_string(n) +
                " of the $Nodes header");
    for (std::int64_t j = 0; j < count; ++j) {
      const std::int64_t tag = tok_.next_int([&] { return "a node tag of node block " + std::to_string(b); });
      if (!nodes_.insert(tag, done + j)) tok_.fail("node tag " + std::to_string(tag) + " appears twice");
    }
    const int extra = parametric ? static_cast<int>(std::clamp<std::int64_t>(dim, 0, 3)) : 0;
    for (std::int64_t j = 0; j < count; ++j) {
      Point_3d& p = mesh_.points[static_cast<std::size_t>(done + j)];
      for (std::size_t k = 0; k < 3; ++k)
        p[k] = tok_.next_real([&] { return "a coordinate in node block " + std::to_string(b); });
      for (int k = 0; k < extra; ++k) tok_.next_real("a parametric coordinate");
    }
    done += count;
  }
  if (done != n)
    tok_.fail("the node blocks hold " + std::to_string(done) + " nodes, the $Nodes header announced " +
              std::to_string(n));
  end_of("$EndNodes", " after " + std::to_string(blocks) + " node blocks (more blocks than announced?)");
}

template <class D>
Gmsh_type Gmsh_reader::element_type(std::int64_t t, const D& element) {
  const Gmsh_type type = gmsh_type(t);
  if (type.nodes == 0) tok_.fail(describe(element) + ": unknown Gmsh element type " + std::to_string(t));
  if (type.dim == 3 && t != gmsh_hexahedron)
    tok_.fail(describe(element) + " is " + type.name + " (Gmsh type " + std::to_string(t) +
              "): only linear hexahedra (5) are supported");
  return type;
}

void Gmsh_reader::add_hex(std::int64_t element_tag, std::int64_t material, bool physical) {
  Hex h;
  for (std::size_t j = 0; j < 8; ++j) {
    const std::int64_t node = tok_.next_int(
        [&] { return "node " + std::to_string(j) + " of element " + std::to_string(element_tag); });
    const Index v = nodes_.find(node);
    if (v < 0)
      tok_.fail("element " + std::to_string(element_tag) + ": node tag " + std::to_string(node) +
                " does not exist");
    h[static_cast<std::size_t>(gmsh_from_vtk[j])] = v;
  }
  mesh_.hexes.push_back(h);
  mesh_.materials.push_back(to_material(tok_, material));
  material_is_physical_.push_back(physical);
  element_tags_.push_back(element_tag);
}

void Gmsh_reader::read_elements_2() {
  const std::int64_t n = tok_.next_count("$Elements count", 8);
  mesh_.hexes.reserve(static_cast<std::size_t>(n));
  for (std::int64_t e = 0; e < n; ++e) {
    const std::int64_t tag = tok_.next_int(
        [&] { return "the tag of element " + std::to_string(e) + " ($Elements " + std::to_string(n) + ")"; });
    const std::int64_t t = tok_.next_int([&] { return "the type of element " + std::to_string(tag); });
    const Gmsh_type type = element_type(t, [&] { return "element " + std::to_string(tag); });
    const std::int64_t ntags = tok_.next_count("number of element tags", 2);
    std::int64_t physical = 0, elementary = 0;
    for (std::int64_t k = 0; k < ntags; ++k) {
      const std::int64_t value = tok_.next_int([&] { return "a tag of element " + std::to_string(tag); });
      if (k == 0) physical = value;
      if (k == 1) elementary = value;
    }
    if (type.dim == 3) {
      add_hex(tag, physical != 0 ? physical : elementary, physical != 0);
    } else {
      ++skipped_[static_cast<int>(t)];
      for (int k = 0; k < type.nodes; ++k)
        tok_.next_int([&] { return "a node of element " + std::to_string(tag); });
    }
  }
  end_of("$EndElements", " after " + std::to_string(n) + " elements (more elements than the count?)");
}

void Gmsh_reader::read_elements_4() {
  const std::int64_t blocks = tok_.next_count("number of element blocks", 8);
  const std::int64_t n = tok_.next_count("$Elements count", 8);
  tok_.next_int("the minimum element tag");
  tok_.next_int("the maximum element tag");
  mesh_.hexes.reserve(static_cast<std::size_t>(n));
  std::int64_t done = 0;
  for (std::int64_t b = 0; b < blocks; ++b) {
    auto what = [&] {
      return "the header of element block " + std::to_string(b) + " (of " + std::to_string(blocks) + ")";
    };
    tok_.next_int(what);
    const std::int64_t entity = tok_.next_int(what);
    const std::int64_t t = tok_.next_int(what);
    const std::int64_t count = tok_.next_count("element block size", 8);
    if (done + count > n)
      tok_.fail("element block " + std::to_string(b) + " brings the element count past the " +
                std::to_string(n) + " of the $Elements header");
    const Gmsh_type type = element_type(
        t, [&] { return "element block " + std::to_string(b) + " (entity " + std::to_string(entity) + ")"; });
    if (type.dim == 3) {
      auto it = volume_physical_.find(entity);
      const bool physical = it != volume_physical_.end();
      const std::int64_t material = physical ? it->second : entity;
      for (std::int64_t j = 0; j < count; ++j)
        add_hex(tok_.next_int([&] { return "an element tag of element block " + std::to_string(b); }),
                material, physical);
    } else {
      skipped_[static_cast<int>(t)] += count;
      for (std::int64_t j = 0; j < count * (1 + type.nodes); ++j)
        tok_.next_int([&] { return "a value of element block " + std::to_string(b); });
    }
    done += count;
  }
  if (done != n)
    tok_.fail("the element blocks hold " + std::to_string(done) +
              " elements, the $Elements header announced " + std::to_string(n));
  end_of("$EndElements",
         " after " + std::to_string(blocks) + " element blocks (more blocks than announced?)");
}

/// The materials in increasing order and the shift s making every tag m + s >= 1.
void material_tags(const Hex_mesh_data& mesh, std::vector<int>& materials, std::int64_t& shift) {
  materials = mesh.materials;
  std::sort(materials.begin(), materials.end());
  materials.erase(std::unique(materials.begin(), materials.end()), materials.end());
  shift =
      (materials.empty() || materials.front() >= 1) ? 0 : 1 - static_cast<std::int64_t>(materials.front());
}

void write_physical_names(Output& out, const std::vector<int>& materials, std::int64_t shift) {
  out.text("$PhysicalNames\n");
  out.integer(static_cast<std::int64_t>(materials.size()));
  out.put('\n');
  for (int m : materials) {
    out.text("3 ");
    out.integer(m + shift);
    out.text(" \"");
    out.text(material_name_prefix);
    out.integer(m);
    out.text("\"\n");
  }
  out.text("$EndPhysicalNames\n");
}

void write_point(Output& out, const Point_3d& p) {
  out.real(p[0]);
  out.put(' ');
  out.real(p[1]);
  out.put(' ');
  out.real(p[2]);
  out.put('\n');
}

void write_hex_nodes(Output& out, const Hex& h) {
  for (std::size_t j = 0; j < 8; ++j) {
    out.put(' ');
    out.integer(h[static_cast<std::size_t>(gmsh_from_vtk[j])] + 1);
  }
  out.put('\n');
}

void write_gmsh_22(Output& out, const Hex_mesh_data& mesh) {
  std::vector<int> materials;
  std::int64_t shift;
  material_tags(mesh, materials, shift);
  out.text("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
  write_physical_names(out, materials, shift);
  out.text("$Nodes\n");
  out.integer(static_cast<std::int64_t>(mesh.points.size()));
  out.put('\n');
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    out.integer(static_cast<std::int64_t>(i) + 1);
    out.put(' ');
    write_point(out, mesh.points[i]);
  }
  out.text("$EndNodes\n$Elements\n");
  out.integer(static_cast<std::int64_t>(mesh.hexes.size()));
  out.put('\n');
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    const std::int64_t tag = mesh.materials[h] + shift;
    out.integer(static_cast<std::int64_t>(h) + 1);
    out.text(" 5 2 ");
    out.integer(tag);
    out.put(' ');
    out.integer(tag);
    write_hex_nodes(out, mesh.hexes[h]);
  }
  out.text("$EndElements\n");
}

void write_gmsh_41(Output& out, const Hex_mesh_data& mesh) {
  std::vector<int> materials;
  std::int64_t shift;
  material_tags(mesh, materials, shift);
  // Hexes of each material, and the bounding box of each volume entity.
  std::map<int, std::vector<std::size_t>> by_material;
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) by_material[mesh.materials[h]].push_back(h);

  out.text("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
  write_physical_names(out, materials, shift);
  out.text("$Entities\n0 0 0 ");
  // With no hex, one entity without a physical group carries the nodes.
  const bool bare = materials.empty();
  out.integer(bare ? 1 : static_cast<std::int64_t>(materials.size()));
  out.put('\n');
  auto write_box = [&](const std::vector<std::size_t>* hexes) {
    Point_3d lo{0, 0, 0}, hi{0, 0, 0};
    bool first = true;
    auto add = [&](const Point_3d& p) {
      for (std::size_t k = 0; k < 3; ++k) {
        lo[k] = first ? p[k] : std::min(lo[k], p[k]);
        hi[k] = first ? p[k] : std::max(hi[k], p[k]);
      }
      first = false;
    };
    if (hexes)
      for (std::size_t h : *hexes)
        for (Index v : mesh.hexes[h]) add(mesh.points[static_cast<std::size_t>(v)]);
    else
      for (const Point_3d& p : mesh.points) add(p);
    for (double x : lo) {
      out.put(' ');
      out.real(x);
    }
    for (double x : hi) {
      out.put(' ');
      out.real(x);
    }
  };
  if (bare) {
    out.put('1');
    write_box(nullptr);
    out.text(" 0 0\n");
  }
  for (const auto& [m, hexes] : by_material) {
    out.integer(m + shift);
    write_box(&hexes);
    out.text(" 1 ");
    out.integer(m + shift);
    out.text(" 0\n");
  }
  out.text("$EndEntities\n$Nodes\n");
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  if (n == 0) {
    out.text("0 0 0 0\n");
  } else {
    out.text("1 ");
    out.integer(n);
    out.text(" 1 ");
    out.integer(n);
    out.text("\n3 ");
    out.integer(bare ? 1 : materials.front() + shift);
    out.text(" 0 ");
    out.integer(n);
    out.put('\n');
    for (std::int64_t i = 1; i <= n; ++i) {
      out.integer(i);
      out.put('\n');
    }
    for (const Point_3d& p : mesh.points) write_point(out, p);
  }
  out.text("$EndNodes\n$Elements\n");
  const std::int64_t nh = static_cast<std::int64_t>(mesh.hexes.size());
  out.integer(static_cast<std::int64_t>(by_material.size()));
  out.put(' ');
  out.integer(nh);
  out.text(nh ? " 1 " : " 0 ");
  out.integer(nh);
  out.put('\n');
  for (const auto& [m, hexes] : by_material) {
    out.text("3 ");
    out.integer(m + shift);
    out.text(" 5 ");
    out.integer(static_cast<std::int64_t>(hexes.size()));
    out.put('\n');
    for (std::size_t h : hexes) {
      out.integer(static_cast<std::int64_t>(h) + 1);
      write_hex_nodes(out, mesh.hexes[h]);
    }
  }
  out.text("$EndElements\n");
}

} // namespace

void read_gmsh(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings) {
  Gmsh_reader(tok, mesh, warnings).read();
}

void check_gmsh_writable(const Hex_mesh_data& mesh) {
  if (mesh.materials.empty()) return;
  const auto [lo, hi] = std::minmax_element(mesh.materials.begin(), mesh.materials.end());
  const std::int64_t shift = *lo >= 1 ? 0 : 1 - static_cast<std::int64_t>(*lo);
  if (*hi + shift > std::numeric_limits<int>::max())
    throw Input_error("materials from " + std::to_string(*lo) + " to " + std::to_string(*hi) +
                      " cannot all be shifted to positive Gmsh tags");
}

void write_gmsh(Output& out, const Hex_mesh_data& mesh, const IO_options& options) {
  if (options.gmsh_version == 22)
    write_gmsh_22(out, mesh);
  else
    write_gmsh_41(out, mesh);
}

} // namespace internal
} // namespace hexflow
