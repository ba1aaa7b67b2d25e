// Quad surface meshes with patch ids: a VTK legacy reader (ASCII/BINARY,
// CELLS or OFFSETS/CONNECTIVITY layouts) on the shared tokenizer, and a
// writer on write_vtk_cells (atomic).

#include <hexflow/IO/internal/Tokenizer.h>
#include <hexflow/IO/read_quad_surface.h>
#include <hexflow/IO/write_quad_surface.h>
#include <hexflow/IO/write_vtk_cells.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <new>

namespace hexflow {
namespace {

using internal::iequals;
using internal::Tokenizer;

bool read_file(const std::string& filename, std::string& content, std::string& error) {
  errno = 0;
  std::FILE* f = std::fopen(filename.c_str(), "rb");
  if (!f) {
    error = "cannot open file" + (errno ? std::string(": ") + std::strerror(errno) : std::string());
    return false;
  }
  content.clear();
  char chunk[1 << 16];
  bool ok = true;
  for (;;) {
    const std::size_t n = std::fread(chunk, 1, sizeof chunk, f);
    content.append(chunk, n);
    if (n < sizeof chunk) {
      ok = !std::ferror(f);
      break;
    }
  }
  if (!ok) error = "cannot read file";
  std::fclose(f);
  return ok;
}

/// VTK data types: byte size (0 = unknown) and whether real.
struct Type_info {
  std::size_t size = 0;
  bool real = false, is_signed = true;
};

Type_info type_of(std::string_view t) {
  struct Entry {
    const char* name;
    std::size_t size;
    bool real, is_signed;
  };
  static const Entry entries[] = {
      {"char", 1, false, true},           {"signed_char", 1, false, true},      {"unsigned_char", 1, false, false},
      {"short", 2, false, true},          {"unsigned_short", 2, false, false},  {"int", 4, false, true},
      {"unsigned_int", 4, false, false},  {"long", 8, false, true},             {"unsigned_long", 8, false, false},
      {"vtkIdType", 4, false, true},      {"float", 4, true, true},             {"double", 8, true, true},
      {"vtktypeint8", 1, false, true},    {"vtktypeuint8", 1, false, false},    {"vtktypeint16", 2, false, true},
      {"vtktypeuint16", 2, false, false}, {"vtktypeint32", 4, false, true},     {"vtktypeuint32", 4, false, false},
      {"vtktypeint64", 8, false, true},   {"vtktypeuint64", 8, false, false},   {"vtktypefloat32", 4, true, true},
      {"vtktypefloat64", 8, true, true}};
  for (const Entry& e : entries)
    if (iequals(t, e.name)) return {e.size, e.real, e.is_signed};
  return {};
}

double load(const char* p, const Type_info& t) {
  unsigned char b[8];
  std::memcpy(b, p, t.size);
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  if (first == 1) std::reverse(b, b + t.size);  // big-endian file on a little-endian machine
  if (t.real) {
    if (t.size == 4) { float f; std::memcpy(&f, b, 4); return f; }
    double d; std::memcpy(&d, b, 8); return d;
  }
  switch (t.size) {
    case 1: return t.is_signed ? static_cast<double>(static_cast<std::int8_t>(b[0])) : static_cast<double>(b[0]);
    case 2: {
      std::uint16_t u; std::memcpy(&u, b, 2);
      return t.is_signed ? static_cast<double>(static_cast<std::int16_t>(u)) : static_cast<double>(u);
    }
    case 4: {
      std::uint32_t u; std::memcpy(&u, b, 4);
      return t.is_signed ? static_cast<double>(static_cast<std::int32_t>(u)) : static_cast<double>(u);
    }
    default: {
      std::uint64_t u; std::memcpy(&u, b, 8);
      return t.is_signed ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
    }
  }
}

class Reader {
public:
  Reader(Tokenizer& tok, const Quad_surface_IO_options& o, Quad_surface_IO_report& r) : tok_(tok), o_(o), r_(r) {}

  void read(Quad_surface& s) {
    header();
    while (!tok_.at_end()) {
      const std::string_view kw = tok_.next("a section keyword");
      if (iequals(kw, "POINTS")) points(s);
      else if (iequals(kw, "CELLS")) cells(s);
      else if (iequals(kw, "CELL_TYPES")) cell_types();
      else if (iequals(kw, "CELL_DATA")) section(true, s);
      else if (iequals(kw, "POINT_DATA")) section(false, s);
      else if (iequals(kw, "SCALARS") && in_section_) scalars();
      else if (iequals(kw, "FIELD") && in_section_) field();
      else if ((iequals(kw, "VECTORS") || iequals(kw, "NORMALS")) && in_section_) skip_attribute(3);
      else if (iequals(kw, "TENSORS") && in_section_) skip_attribute(9);
      else if (iequals(kw, "METADATA")) skip_metadata_block();
      else tok_.fail("unexpected keyword " + internal::quoted(kw));
    }
    if (!have_points_) tok_.fail_at(tok_.last_line(), "no POINTS section");
    if (have_cells_ && types_.size() != offsets_.size() - 1) tok_.fail_at(tok_.last_line(), "CELLS without CELL_TYPES");
    build(s);
  }

private:
  void header() {
    if (tok_.remaining() == 0) tok_.fail_eof("'# vtk DataFile Version x.y'");
    const std::string_view first = tok_.rest_of_line();
    if (!internal::istarts_with(first, "# vtk DataFile Version"))
      tok_.fail("not a VTK legacy file: the first line must be '# vtk DataFile Version x.y'");
    if (tok_.remaining() == 0) tok_.fail_eof("a title line");
    tok_.rest_of_line();
    const std::string_view f = tok_.next("ASCII or BINARY");
    if (iequals(f, "BINARY")) binary_ = true;
    else if (!iequals(f, "ASCII")) tok_.fail_expected(f, "ASCII or BINARY");
    tok_.expect("DATASET");
    const std::string_view d = tok_.next("a dataset type");
    if (!iequals(d, "UNSTRUCTURED_GRID")) tok_.fail("unsupported dataset type " + internal::quoted(d));
  }

  Type_info type(std::string_view t) {
    const Type_info ti = type_of(t);
    if (ti.size == 0) tok_.fail("unsupported VTK data type " + internal::quoted(t));
    return ti;
  }

  /// n values of type t as doubles.
  std::vector<double> values(std::int64_t n, const Type_info& t, const char* what) {
    tok_.check_count(n, what, binary_ ? t.size : 2);
    std::vector<double> v(static_cast<std::size_t>(n));
    if (binary_) {
      const char* p = tok_.binary_block(static_cast<std::size_t>(n) * t.size, what);
      for (std::size_t i = 0; i < v.size(); ++i, p += t.size) v[i] = load(p, t);
    } else {
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = tok_.next_real(what);
    }
    return v;
  }

  std::vector<std::int64_t> integers(std::int64_t n, const Type_info& t, const char* what) {
    const std::vector<double> v = values(n, t, what);
    std::vector<std::int64_t> r(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!(std::floor(v[i]) == v[i]) || std::fabs(v[i]) > 9e15)
        tok_.fail(std::string(what) + ": value " + std::to_string(i) + " is not an integer");
      r[i] = static_cast<std::int64_t>(v[i]);
    }
    return r;
  }

  void points(Quad_surface& s) {
    if (have_points_) tok_.fail("a second POINTS section");
    have_points_ = true;
    const std::int64_t n = tok_.next_int("the number of points");
    const Type_info t = type(tok_.next("the POINTS data type"));
    tok_.check_count(n, "POINTS count", 3 * (binary_ ? t.size : 2));
    const std::vector<double> v = values(3 * n, t, "POINTS values");
    s.points.resize(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < s.points.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const double x = v[3 * i + static_cast<std::size_t>(k)];
        if (!std::isfinite(x)) tok_.fail("point " + std::to_string(i) + ": coordinate is not finite");
        s.points[i][static_cast<std::size_t>(k)] = x;
      }
  }

  void cells(const Quad_surface& s) {
    if (!have_points_) tok_.fail("CELLS before POINTS");
    if (have_cells_) tok_.fail("a second CELLS section");
    have_cells_ = true;
    const std::int64_t a = tok_.next_int("the number of cells");
    const std::int64_t b = tok_.next_int("the CELLS size");
    const bool v5 = binary_ ? tok_.next_line_starts_with("OFFSETS") : iequals(tok_.peek(), "OFFSETS");
    if (v5) {
      tok_.expect("OFFSETS");
      const Type_info to = type(tok_.next("the OFFSETS data type"));
      offsets_ = integers(a, to, "OFFSETS values");
      if (offsets_.empty()) offsets_.push_back(0);
      tok_.expect("CONNECTIVITY");
      const Type_info tc = type(tok_.next("the CONNECTIVITY data type"));
      connectivity_ = integers(b, tc, "CONNECTIVITY values");
      if (offsets_.front() != 0 || offsets_.back() != b) tok_.fail("OFFSETS do not span the CONNECTIVITY array");
      for (std::size_t c = 0; c + 1 < offsets_.size(); ++c)
        if (offsets_[c + 1] < offsets_[c]) tok_.fail("OFFSETS decrease at cell " + std::to_string(c));
    } else {
      tok_.check_count(a, "CELLS count", binary_ ? 4 : 2);
      const std::vector<std::int64_t> raw = integers(b, type("int"), "CELLS values");
      offsets_.assign(1, 0);
      std::size_t i = 0;
      for (std::int64_t c = 0; c < a; ++c) {
        if (i >= raw.size()) tok_.fail("CELLS size " + std::to_string(b) + " is too small for " + std::to_string(a) + " cells");
        const std::int64_t k = raw[i++];
        if (k < 0 || i + static_cast<std::size_t>(k) > raw.size())
          tok_.fail("cell " + std::to_string(c) + ": vertex count " + std::to_string(k) + " overruns the CELLS size");
        connectivity_.insert(connectivity_.end(), raw.begin() + static_cast<std::ptrdiff_t>(i),
                             raw.begin() + static_cast<std::ptrdiff_t>(i) + k);
        i += static_cast<std::size_t>(k);
        offsets_.push_back(static_cast<std::int64_t>(connectivity_.size()));
      }
      if (i != raw.size()) tok_.fail("CELLS size " + std::to_string(b) + " differs from its cells' values");
    }
    for (std::size_t j = 0; j < connectivity_.size(); ++j)
      if (connectivity_[j] < 0 || static_cast<std::size_t>(connectivity_[j]) >= s.points.size())
        tok_.fail("vertex index " + std::to_string(connectivity_[j]) + " out of range [0, " +
                  std::to_string(s.points.size()) + ")");
  }

  void cell_types() {
    if (!have_cells_) tok_.fail("CELL_TYPES before CELLS");
    const std::int64_t n = tok_.next_int("the number of cell types");
    if (n != static_cast<std::int64_t>(offsets_.size()) - 1)
      tok_.fail("CELL_TYPES count " + std::to_string(n) + " differs from the " + std::to_string(offsets_.size() - 1) +
                " cells of CELLS");
    types_ = integers(n, type("int"), "CELL_TYPES values");
    for (std::size_t c = 0; c < types_.size(); ++c) {
      const std::int64_t t = types_[c], k = offsets_[c + 1] - offsets_[c];
      if (t == 9) {
        if (k != 4) tok_.fail("cell " + std::to_string(c) + " is a quad with " + std::to_string(k) + " vertices");
      } else if (t == 1 || t == 2 || t == 3 || t == 4) {
        ++r_.skipped_cells;
      } else if (t >= 10 && t <= 16) {
        ++r_.volume_cells;
      } else {
        tok_.fail("cell " + std::to_string(c) + " has VTK type " + std::to_string(t) +
                  ": a quad surface has quads (9), and optionally vertex and line cells");
      }
    }
    if (r_.volume_cells > 0)
      tok_.fail(std::to_string(r_.volume_cells) + " volume cells (a volume mesh, not a quad surface)");
  }

  void section(bool cell, const Quad_surface& s) {
    const std::int64_t n = tok_.next_int("the data count");
    const std::int64_t want = cell ? static_cast<std::int64_t>(types_.size()) : static_cast<std::int64_t>(s.points.size());
    if (n != want) tok_.fail("data count " + std::to_string(n) + " differs from " + std::to_string(want));
    in_section_ = true;
    cell_section_ = cell;
    count_ = n;
  }

  void keep(const std::string& name, std::vector<double> v) {
    if (cell_section_) arrays_[name] = std::move(v);
  }

  void scalars() {
    const std::string name = std::string(tok_.next("the SCALARS name"));
    const Type_info t = type(tok_.next("the SCALARS data type"));
    std::int64_t ncomp = 1, dummy;
    if (internal::parse_int(tok_.peek_on_line(), dummy)) ncomp = tok_.next_int("the SCALARS component count");
    const bool table = binary_ ? tok_.next_line_starts_with("LOOKUP_TABLE") : iequals(tok_.peek(), "LOOKUP_TABLE");
    if (table) {
      tok_.next("LOOKUP_TABLE");
      tok_.next("the lookup table name");
    }
    std::vector<double> v = values(ncomp * count_, t, "SCALARS values");
    if (ncomp == 1) keep(name, std::move(v));
  }

  void field() {
    tok_.next("the FIELD name");
    const std::int64_t k = tok_.next_int("the number of FIELD arrays");
    for (std::int64_t i = 0; i < k; ++i) {
      const std::string name = std::string(tok_.next("a FIELD array name"));
      const std::int64_t ncomp = tok_.next_int("the component count");
      const std::int64_t ntuples = tok_.next_int("the tuple count");
      const Type_info t = type(tok_.next("the data type"));
      std::vector<double> v = values(ncomp * ntuples, t, "FIELD values");
      if (ncomp == 1 && ntuples == count_) keep(name, std::move(v));
    }
  }

  void skip_attribute(std::int64_t ncomp) {
    tok_.next("the array name");
    const Type_info t = type(tok_.next("the data type"));
    values(ncomp * count_, t, "attribute values");
  }

  void skip_metadata_block() {
    tok_.skip_rest_of_line();
    while (tok_.remaining() > 0) {
      const std::string_view l = tok_.rest_of_line();
      if (l.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
  }

  const std::vector<double>* array(const std::vector<std::string>& names) const {
    for (const std::string& n : names) {
      auto it = arrays_.find(n);
      if (it != arrays_.end()) return &it->second;
    }
    return nullptr;
  }

  void build(Quad_surface& s) {
    const std::vector<double>* patch = array({o_.patch_array, "patch", "PatchId", "CellEntityIds", "gmsh:physical"});
    const std::vector<double>* material = array({"material"});
    const std::vector<double>* other = array({"other_material"});
    if (!patch && !types_.empty()) r_.warnings.push_back("no patch id cell array ('" + o_.patch_array +
                                                         "' or a fallback name): every quad is in patch 0");
    std::map<int, std::pair<int, int>> materials;
    auto as_int = [&](double x, const char* what, std::size_t c) {
      if (!(std::floor(x) == x) || x < INT32_MIN || x > INT32_MAX)
        tok_.fail_at(tok_.last_line(), std::string(what) + " of cell " + std::to_string(c) + " is not a 32-bit integer");
      return static_cast<int>(x);
    };
    for (std::size_t c = 0; c < types_.size(); ++c) {
      if (types_[c] != 9) continue;
      Boundary_quad q;
      for (int j = 0; j < 4; ++j) q.vertices[static_cast<std::size_t>(j)] = connectivity_[static_cast<std::size_t>(offsets_[c]) + static_cast<std::size_t>(j)];
      q.patch = patch ? as_int((*patch)[c], "the patch id", c) : 0;
      if (q.patch < 0) tok_.fail_at(tok_.last_line(), "cell " + std::to_string(c) + ": negative patch id " + std::to_string(q.patch));
      const int m0 = material ? as_int((*material)[c], "the material", c) : 0;
      const int m1 = other ? as_int((*other)[c], "the other material", c) : -1;
      materials.emplace(q.patch, std::make_pair(m0, m1));
      s.quads.push_back(q);
    }
    if (r_.skipped_cells > 0)
      r_.warnings.push_back("skipped " + std::to_string(r_.skipped_cells) + " vertex and line cells");
    int max_patch = -1;
    for (const Boundary_quad& q : s.quads) max_patch = std::max(max_patch, q.patch);
    s.patches.assign(static_cast<std::size_t>(max_patch + 1), Patch());
    for (Patch& p : s.patches) { p.material = 0; p.other_material = -1; }
    for (const auto& kv : materials) {
      s.patches[static_cast<std::size_t>(kv.first)].material = kv.second.first;
      s.patches[static_cast<std::size_t>(kv.first)].other_material = kv.second.second;
    }
    for (const Boundary_quad& q : s.quads) ++s.patches[static_cast<std::size_t>(q.patch)].quads;
  }

  Tokenizer& tok_;
  const Quad_surface_IO_options& o_;
  Quad_surface_IO_report& r_;
  bool binary_ = false, have_points_ = false, have_cells_ = false;
  bool in_section_ = false, cell_section_ = false;
  std::int64_t count_ = 0;
  std::vector<std::int64_t> offsets_{0}, connectivity_, types_;
  std::map<std::string, std::vector<double>> arrays_;
};

} // namespace

Quad_surface_IO_report read_quad_surface(const std::string& filename, Quad_surface& surface,
                                         const Quad_surface_IO_options& options) {
  surface = Quad_surface();
  Quad_surface_IO_report r;
  r.file = filename;
  const std::size_t dot = filename.find_last_of('.');
  if (dot == std::string::npos || !iequals(filename.substr(dot), ".vtk")) {
    r.status = Status::invalid_input;
    r.message = filename + ": a quad surface is read from a .vtk file";
    return r;
  }
  std::string content, error;
  if (!read_file(filename, content, error)) {
    r.status = Status::io_error;
    r.message = filename + ": " + error;
    return r;
  }
  try {
    Tokenizer tok(filename, content);
    Quad_surface s;
    Reader(tok, options, r).read(s);
    surface = std::move(s);
  } catch (const Input_error& e) {
    r.status = Status::invalid_input;
    r.message = e.what();
    r.line = e.line();
  } catch (const std::bad_alloc&) {
    r.status = Status::io_error;
    r.message = filename + ": out of memory while reading";
  } catch (const std::exception& e) {
    r.status = Status::invalid_input;
    r.message = filename + ": " + e.what();
  }
  return r;
}

IO_report write_quad_surface(const std::string& filename, const Quad_surface& s, bool binary) {
  std::vector<Index> new_id(s.points.size(), -1);
  for (std::size_t i = 0; i < s.quads.size(); ++i)
    for (Index v : s.quads[i].vertices)
      if (v < 0 || static_cast<std::size_t>(v) >= s.points.size()) {
        IO_report r;
        r.status = Status::invalid_input;
        r.file = filename;
        r.message = filename + ": quad " + std::to_string(i) + ": vertex index " + std::to_string(v) + " out of range";
        return r;
      } else {
        new_id[static_cast<std::size_t>(v)] = 0;
      }
  Vtk_cells cells;
  std::vector<int> ids, classes;
  const bool classified = s.vertex_class.size() == s.points.size();
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (new_id[v] == 0) {
      new_id[v] = static_cast<Index>(cells.points.size());
      cells.points.push_back(s.points[v]);
      ids.push_back(static_cast<int>(v));
      if (classified) classes.push_back(static_cast<int>(s.vertex_class[v]));
    }
  std::vector<int> patch, material, other;
  for (const Boundary_quad& q : s.quads) {
    cells.add_cell(9, {new_id[q.vertices[0]], new_id[q.vertices[1]], new_id[q.vertices[2]], new_id[q.vertices[3]]});
    patch.push_back(q.patch);
    const bool known = q.patch >= 0 && static_cast<std::size_t>(q.patch) < s.patches.size();
    material.push_back(known ? s.patches[static_cast<std::size_t>(q.patch)].material : 0);
    other.push_back(known ? s.patches[static_cast<std::size_t>(q.patch)].other_material : -1);
  }
  cells.cell_int_data = {{"patch_id", patch}, {"material", material}, {"other_material", other}};
  cells.point_int_data = {{"vertex_id", ids}};
  if (classified) cells.point_int_data.push_back({"vertex_class", classes});
  return write_vtk_cells(filename, cells, binary);
}

} // namespace hexflow
