// VTK legacy UNSTRUCTURED_GRID reader: ASCII and BINARY (big-endian), the
// legacy CELLS layout (versions 2.0-4.2) and the OFFSETS/CONNECTIVITY layout
// (5.1), METADATA blocks, SCALARS/FIELD material arrays.

#include <hexflow/IO/internal/formats.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <cmath>
#include <cstring>

namespace hexflow {
namespace internal {

std::string vtk_decode_name(std::string_view s) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string r;
  r.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
      r += static_cast<char>(hex(s[i + 1]) * 16 + hex(s[i + 2]));
      i += 2;
    } else {
      r += s[i];
    }
  }
  return r;
}

std::string vtk_encode_name(std::string_view s) {
  static const char digits[] = "0123456789ABCDEF";
  std::string r;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c <= ' ' || c == '%' || c >= 127) {
      r += '%';
      r += digits[c >> 4];
      r += digits[c & 15];
    } else {
      r += ch;
    }
  }
  return r.empty() ? std::string("unnamed") : r;
}

namespace {

enum class Vtk_type { bit, int8, uint8, int16, uint16, int32, uint32, int64, uint64, float32, float64 };

struct Type_name {
  const char* name;
  Vtk_type type;
};

// vtkIdType is written as a 32-bit int by VTK's legacy writer.
constexpr std::array<Type_name, 23> type_names = {{
    {"bit", Vtk_type::bit},
    {"unsigned_char", Vtk_type::uint8},
    {"char", Vtk_type::int8},
    {"signed_char", Vtk_type::int8},
    {"short", Vtk_type::int16},
    {"unsigned_short", Vtk_type::uint16},
    {"int", Vtk_type::int32},
    {"unsigned_int", Vtk_type::uint32},
    {"long", Vtk_type::int64},
    {"unsigned_long", Vtk_type::uint64},
    {"vtkIdType", Vtk_type::int32},
    {"float", Vtk_type::float32},
    {"double", Vtk_type::float64},
    {"vtktypeint8", Vtk_type::int8},
    {"vtktypeuint8", Vtk_type::uint8},
    {"vtktypeint16", Vtk_type::int16},
    {"vtktypeuint16", Vtk_type::uint16},
    {"vtktypeint32", Vtk_type::int32},
    {"vtktypeuint32", Vtk_type::uint32},
    {"vtktypeint64", Vtk_type::int64},
    {"vtktypeuint64", Vtk_type::uint64},
    {"vtktypefloat32", Vtk_type::float32},
    {"vtktypefloat64", Vtk_type::float64},
}};

std::size_t size_of(Vtk_type t) {
  switch (t) {
    case Vtk_type::bit: return 0;
    case Vtk_type::int8:
    case Vtk_type::uint8: return 1;
    case Vtk_type::int16:
    case Vtk_type::uint16: return 2;
    case Vtk_type::int32:
    case Vtk_type::uint32:
    case Vtk_type::float32: return 4;
    case Vtk_type::int64:
    case Vtk_type::uint64:
    case Vtk_type::float64: return 8;
  }
  return 0;
}

bool is_real(Vtk_type t) { return t == Vtk_type::float32 || t == Vtk_type::float64; }

template <class T>
T load_big_endian(const char* p) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  if (first == 1)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

/// The value at `p` (big-endian, of type `t`, not bit) as a double.
double load_real(const char* p, Vtk_type t) {
  switch (t) {
    case Vtk_type::int8: return static_cast<std::int8_t>(*p);
    case Vtk_type::uint8: return static_cast<std::uint8_t>(*p);
    case Vtk_type::int16: return load_big_endian<std::int16_t>(p);
    case Vtk_type::uint16: return load_big_endian<std::uint16_t>(p);
    case Vtk_type::int32: return load_big_endian<std::int32_t>(p);
    case Vtk_type::uint32: return load_big_endian<std::uint32_t>(p);
    case Vtk_type::int64: return static_cast<double>(load_big_endian<std::int64_t>(p));
    case Vtk_type::uint64: return static_cast<double>(load_big_endian<std::uint64_t>(p));
    case Vtk_type::float32: return load_big_endian<float>(p);
    case Vtk_type::float64: return load_big_endian<double>(p);
    case Vtk_type::bit: break;
  }
  return 0;
}

/// The value at `p` as an integer; false if it is not one (a non-integral
/// real, or an unsigned 64-bit value beyond int64).
bool load_int(const char* p, Vtk_type t, std::int64_t& v) {
  switch (t) {
    case Vtk_type::int8: v = static_cast<std::int8_t>(*p); return true;
    case Vtk_type::uint8: v = static_cast<std::uint8_t>(*p); return true;
    case Vtk_type::int16: v = load_big_endian<std::int16_t>(p); return true;
    case Vtk_type::uint16: v = load_big_endian<std::uint16_t>(p); return true;
    case Vtk_type::int32: v = load_big_endian<std::int32_t>(p); return true;
    case Vtk_type::uint32: v = load_big_endian<std::uint32_t>(p); return true;
    case Vtk_type::int64: v = load_big_endian<std::int64_t>(p); return true;
    case Vtk_type::uint64: {
      const std::uint64_t u = load_big_endian<std::uint64_t>(p);
      if (u > static_cast<std::uint64_t>(INT64_MAX)) return false;
      v = static_cast<std::int64_t>(u);
      return true;
    }
    case Vtk_type::float32:
    case Vtk_type::float64: {
      const double d = load_real(p, t);
      if (!(std::isfinite(d) && std::floor(d) == d && std::fabs(d) < 9.2e18)) return false;
      v = static_cast<std::int64_t>(d);
      return true;
    }
    case Vtk_type::bit: break;
  }
  return false;
}

bool is_integral(double d, std::int64_t& v) {
  if (!(std::floor(d) == d && std::fabs(d) < 9.2e18)) return false;
  v = static_cast<std::int64_t>(d);
  return true;
}

const char* vtk_cell_name(std::int64_t type) {
  switch (type) {
    case 10: return "a tetrahedron";
    case 13: return "a wedge";
    case 14: return "a pyramid";
    case 15: return "a pentagonal prism";
    case 16: return "a hexagonal prism";
    case 24: return "a quadratic tetrahedron";
    case 25: return "a quadratic hexahedron";
    case 26: return "a quadratic wedge";
    case 27: return "a quadratic pyramid";
    case 29: return "a triquadratic hexahedron";
    case 42: return "a polyhedron";
    case 71: return "a Lagrange tetrahedron";
    case 72: return "a Lagrange hexahedron";
    case 73: return "a Lagrange wedge";
    case 74: return "a Lagrange pyramid";
    case 78: return "a Bezier tetrahedron";
    case 79: return "a Bezier hexahedron";
    default: return "a cell";
  }
}

/// Cell types of dimension 0, 1 or 2 (linear and higher-order), skipped.
bool is_lower_dimensional(std::int64_t type) {
  // Empty and linear 0D-2D cells; quadratic edge, triangle, quads; cubic line,
  // quadratic polygon; higher-order, Lagrange and Bezier curves and surfaces.
  static constexpr int types[] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  21, 22, 23, 28, 30,
                                  34, 35, 36, 60, 61, 62, 63, 68, 69, 70, 75, 76, 77};
  return std::find(std::begin(types), std::end(types), type) != std::end(types);
}

constexpr int vtk_hexahedron = 12;
constexpr int vtk_voxel = 11;
/// VTK voxel (x fastest, then y, then z) to hexahedron ordering.
constexpr std::array<int, 8> hex_from_voxel = {{0, 1, 3, 2, 4, 5, 7, 6}};

/// Fallback material array names, in priority order (see IO_options).
constexpr std::array<const char*, 8> fallback_names = {{"MaterialId", "material_id", "Material", "mat",
                                                        "CellEntityIds", "gmsh:physical", "medit:ref",
                                                        "block_id"}};

class Vtk_reader {
public:
  Vtk_reader(Tokenizer& tok, const IO_options& options, Warnings& warnings)
      : tok_(tok), options_(options), warnings_(warnings) {}

  void read(Hex_mesh_data& mesh);

private:
  enum class Section { none, cell_data, point_data };

  void read_header();
  void read_points(Hex_mesh_data& mesh);
  void read_cells(const Hex_mesh_data& mesh);
  void read_cell_types(Hex_mesh_data& mesh);
  void read_section_start(Section s, const Hex_mesh_data& mesh);
  bool read_attribute(std::string_view keyword);
  void read_field(bool in_cell_data);
  void skip_metadata();
  void skip_metadata_block();
  void read_array(const std::string& name, std::string_view type_token, std::int64_t ncomp,
                  std::int64_t ntuples, bool in_cell_data, const char* kind);

  Vtk_type parse_type(std::string_view token);
  /// Number of bytes per value at least (for count checks).
  std::size_t min_bytes(Vtk_type t) const { return binary_ ? std::max<std::size_t>(size_of(t), 1) : 2; }
  /// Reads n integers (integral values for real types): f(i, value).
  template <class D, class F>
  void for_each_int(std::int64_t n, Vtk_type t, const D& what, F&& f);
  template <class D>
  void read_ints(std::int64_t n, Vtk_type t, std::vector<std::int64_t>& out, const D& what);
  void skip_values(std::int64_t n, Vtk_type t, const char* what);
  int priority(const std::string& name) const;

  Tokenizer& tok_;
  const IO_options& options_;
  Warnings& warnings_;
  bool binary_ = false;

  bool points_seen_ = false;
  bool cells_seen_ = false;
  bool types_seen_ = false;
  std::int64_t number_of_cells_ = 0;
  std::vector<std::int64_t> offsets_; // cells+1, into connectivity_
  std::vector<Index> connectivity_;
  std::vector<std::int64_t> hex_cells_; // the file cell of each hex

  Section section_ = Section::none;
  std::int64_t section_count_ = 0;

  int best_priority_ = 1000; // 0: options.material_array, 1..: fallbacks
  std::string best_name_;
  long best_line_ = 0;
  std::vector<std::int64_t> best_values_; // one per file cell
};

void Vtk_reader::read(Hex_mesh_data& mesh) {
  read_header();
  while (!tok_.at_end()) {
    const std::string_view kw = tok_.next("a section keyword");
    if (iequals(kw, "POINTS")) {
      read_points(mesh);
    } else if (iequals(kw, "CELLS")) {
      read_cells(mesh);
    } else if (iequals(kw, "CELL_TYPES")) {
      read_cell_types(mesh);
    } else if (iequals(kw, "CELL_DATA")) {
      read_section_start(Section::cell_data, mesh);
    } else if (iequals(kw, "POINT_DATA")) {
      read_section_start(Section::point_data, mesh);
    } else if (iequals(kw, "FIELD")) {
      read_field(section_ == Section::cell_data);
    } else if (iequals(kw, "METADATA")) {
      skip_metadata_block();
    } else if (section_ != Section::none && read_attribute(kw)) {
      // done
    } else {
      tok_.fail_not_keyword(kw, "a VTK keyword");
    }
  }
  if (!points_seen_) tok_.fail_at(tok_.last_line(), "no POINTS section");
  if (cells_seen_ && !types_seen_) tok_.fail_at(tok_.last_line(), "CELLS without CELL_TYPES");

  mesh.materials.assign(mesh.hexes.size(), 0);
  if (best_priority_ < 1000) {
    for (std::size_t h = 0; h < hex_cells_.size(); ++h) {
      const std::int64_t v = best_values_[static_cast<std::size_t>(hex_cells_[h])];
      if (v < INT32_MIN || v > INT32_MAX)
        tok_.fail_at(best_line_, "material array '" + best_name_ + "': value " + std::to_string(v) +
                                     " of cell " + std::to_string(hex_cells_[h]) + " does not fit in an int");
      mesh.materials[h] = static_cast<int>(v);
    }
  } else if (!mesh.hexes.empty()) {
    warnings_.push_back("no material cell array ('" + options_.material_array +
                        "' or a fallback name): every material is 0");
  }
}

void Vtk_reader::read_header() {
  if (tok_.remaining() == 0) tok_.fail_eof("'# vtk DataFile Version x.y'");
  const std::string_view first = tok_.rest_of_line();
  constexpr std::string_view magic = "# vtk DataFile Version";
  if (!istarts_with(first, magic))
    tok_.fail("not a VTK legacy file: the first line must be '# vtk DataFile Version x.y', found " +
              quoted(first));
  // The version (2.0 to 5.1) is not needed: the CELLS layout shows in the data.

  if (tok_.remaining() == 0) tok_.fail_eof("a title line");
  tok_.rest_of_line(); // title
  if (tok_.at_end()) tok_.fail_eof("ASCII or BINARY");
  const std::string_view format = tok_.next("ASCII or BINARY");
  if (iequals(format, "BINARY"))
    binary_ = true;
  else if (!iequals(format, "ASCII"))
    tok_.fail_expected(format, "ASCII or BINARY");
  tok_.expect("DATASET");
  const std::string_view dataset = tok_.next("a dataset type");
  if (!iequals(dataset, "UNSTRUCTURED_GRID"))
    tok_.fail("unsupported dataset type " + quoted(dataset) + " (only UNSTRUCTURED_GRID is read)");
}

Vtk_type Vtk_reader::parse_type(std::string_view token) {
  for (const Type_name& t : type_names)
    if (iequals(token, t.name)) return t.type;
  if (iequals(token, "string") || iequals(token, "utf8_string") || iequals(token, "variant"))
    tok_.fail("VTK " + std::string(token) + " arrays are not supported");
  tok_.fail("unknown VTK data type " + quoted(token));
}

template <class D, class F>
void Vtk_reader::for_each_int(std::int64_t n, Vtk_type t, const D& what, F&& f) {
  if (t == Vtk_type::bit) tok_.fail("bit arrays cannot be read as " + describe(what));
  if (binary_) {
    const std::size_t sz = size_of(t);
    const char* p = tok_.binary_block(static_cast<std::size_t>(n) * sz, what);
    for (std::int64_t i = 0; i < n; ++i, p += sz) {
      std::int64_t v;
      if (!load_int(p, t, v))
        tok_.fail(describe(what) + ": value " + std::to_string(i) + " (binary, " +
                  std::to_string(load_real(p, t)) + ") is not an integer");
      f(i, v);
    }
  } else if (is_real(t)) {
    for (std::int64_t i = 0; i < n; ++i) {
      std::int64_t v;
      if (!is_integral(tok_.next_real(what), v))
        tok_.fail(describe(what) + ": value " + std::to_string(i) + " (" + std::string(tok_.last_token()) +
                  ") is not an integer");
      f(i, v);
    }
  } else {
    for (std::int64_t i = 0; i < n; ++i) f(i, tok_.next_int(what));
  }
}

template <class D>
void Vtk_reader::read_ints(std::int64_t n, Vtk_type t, std::vector<std::int64_t>& out, const D& what) {
  out.resize(static_cast<std::size_t>(n));
  for_each_int(n, t, what, [&](std::int64_t i, std::int64_t v) { out[static_cast<std::size_t>(i)] = v; });
}

void Vtk_reader::skip_values(std::int64_t n, Vtk_type t, const char* what) {
  if (binary_) {
    const std::size_t bytes =
        t == Vtk_type::bit ? static_cast<std::size_t>((n + 7) / 8) : static_cast<std::size_t>(n) * size_of(t);
    tok_.binary_block(bytes, what);
    return;
  }
  for (std::int64_t i = 0; i < n; ++i) {
    const std::string_view v = tok_.next(what);
    double d;
    if (!parse_real(v, d)) tok_.fail_expected(v, std::string("a number (") + what + ")");
  }
}

void Vtk_reader::read_points(Hex_mesh_data& mesh) {
  if (points_seen_) tok_.fail("a second POINTS section");
  points_seen_ = true;
  const std::int64_t n = tok_.next_int("the number of points");
  const Vtk_type t = parse_type(tok_.next("the POINTS data type"));
  if (t == Vtk_type::bit) tok_.fail("bit POINTS are not supported");
  tok_.check_count(n, "POINTS count", 3 * min_bytes(t));
  mesh.points.resize(static_cast<std::size_t>(n));
  static const char* const axis[3] = {"x", "y", "z"};
  if (binary_) {
    const std::size_t sz = size_of(t);
    const char* p = tok_.binary_block(static_cast<std::size_t>(n) * 3 * sz, "POINTS data");
    for (std::int64_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k, p += sz) {
        const double x = load_real(p, t);
        if (!std::isfinite(x))
          tok_.fail("point " + std::to_string(i) + ": coordinate is not finite (binary)");
        mesh.points[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = x;
      }
  } else {
    for (std::int64_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        mesh.points[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = tok_.next_real([&] {
          return std::string(axis[k]) + " coordinate of point " + std::to_string(i) + " (POINTS " +
                 std::to_string(n) + ")";
        });
    // Points declared `float` are single precision, whatever digits the text
    // carries: read them as VTK (and meshio) do, so measurements agree.
    if (t == Vtk_type::float32)
      for (Point_3d& x : mesh.points)
        for (double& c : x) c = static_cast<double>(static_cast<float>(c));
  }
  skip_metadata();
}

void Vtk_reader::read_cells(const Hex_mesh_data& mesh) {
  if (!points_seen_) tok_.fail("CELLS before POINTS");
  if (cells_seen_) tok_.fail("a second CELLS section");
  cells_seen_ = true;
  const std::size_t nv = mesh.points.size();
  const std::int64_t a = tok_.next_int("the number of cells");
  const std::int64_t b = tok_.next_int("the CELLS size");
  const long header_line = tok_.line();
  const bool new_layout = binary_ ? tok_.next_line_starts_with("OFFSETS") : iequals(tok_.peek(), "OFFSETS");

  if (new_layout) {
    // 5.1: CELLS <offsets> <connectivity>, then the two arrays.
    tok_.check_count(a, "CELLS offsets count", 0);
    tok_.check_count(b, "CELLS connectivity size", 0);
    tok_.expect("OFFSETS");
    const Vtk_type to = parse_type(tok_.next("the OFFSETS data type"));
    tok_.check_count(a, "OFFSETS count", min_bytes(to));
    read_ints(a, to, offsets_, "OFFSETS values");
    const long offsets_line = tok_.line();
    skip_metadata();
    tok_.expect("CONNECTIVITY");
    const Vtk_type tc = parse_type(tok_.next("the CONNECTIVITY data type"));
    tok_.check_count(b, "CONNECTIVITY size", min_bytes(tc));
    if (a == 0) offsets_.push_back(0);
    number_of_cells_ = static_cast<std::int64_t>(offsets_.size()) - 1;
    if (offsets_.front() != 0) tok_.fail_at(offsets_line, "OFFSETS must start with 0");
    for (std::size_t c = 0; c + 1 < offsets_.size(); ++c)
      if (offsets_[c + 1] < offsets_[c])
        tok_.fail_at(offsets_line, "OFFSETS decrease at cell " + std::to_string(c));
    if (offsets_.back() != b)
      tok_.fail_at(offsets_line, "the last OFFSETS value " + std::to_string(offsets_.back()) +
                                     " differs from the CONNECTIVITY size " + std::to_string(b));
    connectivity_.resize(static_cast<std::size_t>(b));
    std::size_t c = 0; // the cell of connectivity entry j
    for_each_int(b, tc, "CONNECTIVITY values", [&](std::int64_t j, std::int64_t v) {
      while (offsets_[c + 1] <= j) ++c;
      check_vertex_index(tok_, v, nv, static_cast<std::int64_t>(c), "cell");
      connectivity_[static_cast<std::size_t>(j)] = v;
    });
  } else {
    // Legacy: CELLS <n> <size>, then per cell "k i0 .. ik-1".
    tok_.check_count(a, "CELLS count", binary_ ? 4 : 2);
    tok_.check_count(b, "CELLS size", binary_ ? 4 : 2);
    if (b < a)
      tok_.fail("CELLS size " + std::to_string(b) + " is smaller than the cell count " + std::to_string(a));
    number_of_cells_ = a;
    offsets_.resize(static_cast<std::size_t>(a) + 1);
    offsets_[0] = 0;
    connectivity_.resize(static_cast<std::size_t>(b - a));
    std::int64_t used = 0; // values consumed, of b
    if (binary_) {
      const char* p = tok_.binary_block(static_cast<std::size_t>(b) * 4, "CELLS data");
      for (std::int64_t c = 0; c < a; ++c) {
        const std::int64_t k = load_big_endian<std::int32_t>(p);
        p += 4;
        if (k < 0 || k > b || used + 1 + k + (a - c - 1) > b) // each later cell needs its count
          tok_.fail("cell " + std::to_string(c) + ": vertex count " + std::to_string(k) +
                    " overruns the CELLS size " + std::to_string(b) + " (binary)");
        std::int64_t& o = offsets_[static_cast<std::size_t>(c) + 1];
        o = offsets_[static_cast<std::size_t>(c)] + k;
        for (std::int64_t j = offsets_[static_cast<std::size_t>(c)]; j < o; ++j, p += 4) {
          const Index v = load_big_endian<std::int32_t>(p);
          check_vertex_index(tok_, v, nv, c, "cell");
          connectivity_[static_cast<std::size_t>(j)] = v;
        }
        used += 1 + k;
      }
    } else {
      for (std::int64_t c = 0; c < a; ++c) {
        const std::int64_t k = tok_.next_int([&] {
          return "the vertex count of cell " + std::to_string(c) + " (CELLS " + std::to_string(a) + ")";
        });
        if (k < 0 || k > b || used + 1 + k + (a - c - 1) > b) // each later cell needs its count
          tok_.fail("cell " + std::to_string(c) + ": vertex count " + std::to_string(k) +
                    " overruns the CELLS size " + std::to_string(b));
        std::int64_t& o = offsets_[static_cast<std::size_t>(c) + 1];
        o = offsets_[static_cast<std::size_t>(c)] + k;
        for (std::int64_t j = offsets_[static_cast<std::size_t>(c)]; j < o; ++j) {
          const Index v = tok_.next_int([&] {
            return "vertex " + std::to_string(j - offsets_[static_cast<std::size_t>(c)]) + " of cell " +
                   std::to_string(c);
          });
          check_vertex_index(tok_, v, nv, c, "cell");
          connectivity_[static_cast<std::size_t>(j)] = v;
        }
        used += 1 + k;
      }
    }
    if (used != b)
      tok_.fail_at(header_line, "CELLS size " + std::to_string(b) + " differs from the " +
                                    std::to_string(used) + " values of its " + std::to_string(a) + " cells");
  }
  skip_metadata();
}

void Vtk_reader::read_cell_types(Hex_mesh_data& mesh) {
  if (!cells_seen_) tok_.fail("CELL_TYPES before CELLS");
  if (types_seen_) tok_.fail("a second CELL_TYPES section");
  types_seen_ = true;
  const std::int64_t n = tok_.next_int("the number of cell types");
  if (n != number_of_cells_)
    tok_.fail("CELL_TYPES count " + std::to_string(n) + " differs from the " +
              std::to_string(number_of_cells_) + " cells of CELLS");
  std::unordered_map<int, std::int64_t> skipped;
  const char* p = nullptr;
  if (binary_) p = tok_.binary_block(static_cast<std::size_t>(n) * 4, "CELL_TYPES data");
  mesh.hexes.reserve(static_cast<std::size_t>(n));
  hex_cells_.reserve(static_cast<std::size_t>(n));
  for (std::int64_t c = 0; c < n; ++c) {
    std::int64_t type;
    if (binary_) {
      type = load_big_endian<std::int32_t>(p);
      p += 4;
    } else {
      type = tok_.next_int([&] {
        return "the type of cell " + std::to_string(c) + " (CELL_TYPES " + std::to_string(n) + ")";
      });
    }
    const std::size_t cs = static_cast<std::size_t>(c);
    const std::int64_t k = offsets_[cs + 1] - offsets_[cs];
    if (type == vtk_hexahedron || type == vtk_voxel) {
      if (k != 8)
        tok_.fail("cell " + std::to_string(c) + " is a " + (type == vtk_voxel ? "voxel" : "hexahedron") +
                  " (VTK type " + std::to_string(type) + ") with " + std::to_string(k) +
                  " vertices instead of 8");
      const Index* v = connectivity_.data() + offsets_[cs];
      Hex h;
      for (std::size_t i = 0; i < 8; ++i) h[i] = type == vtk_voxel ? v[hex_from_voxel[i]] : v[i];
      mesh.hexes.push_back(h);
      hex_cells_.push_back(c);
    } else if (is_lower_dimensional(type)) {
      ++skipped[static_cast<int>(type)];
    } else {
      tok_.fail("cell " + std::to_string(c) + " is " + vtk_cell_name(type) + " (VTK type " +
                std::to_string(type) + "): only hexahedra (12) and voxels (11) are supported");
    }
  }
  const std::string w = skipped_cells_warning(skipped, "VTK type");
  if (!w.empty()) warnings_.push_back(w);
  std::vector<std::int64_t>().swap(offsets_);
  std::vector<Index>().swap(connectivity_);
  skip_metadata();
}

void Vtk_reader::read_section_start(Section s, const Hex_mesh_data& mesh) {
  const bool cell = s == Section::cell_data;
  const std::int64_t n = tok_.next_int(cell ? "the CELL_DATA count" : "the POINT_DATA count");
  if (cell) {
    if (!cells_seen_) tok_.fail("CELL_DATA before CELLS");
    if (n != number_of_cells_)
      tok_.fail("CELL_DATA count " + std::to_string(n) + " differs from the " +
                std::to_string(number_of_cells_) + " cells of CELLS");
  } else {
    if (n != static_cast<std::int64_t>(mesh.points.size()))
      tok_.fail("POINT_DATA count " + std::to_string(n) + " differs from the " +
                std::to_string(mesh.points.size()) + " points of POINTS");
  }
  section_ = s;
  section_count_ = n;
}

int Vtk_reader::priority(const std::string& name) const {
  if (name == options_.material_array) return 0;
  for (std::size_t i = 0; i < fallback_names.size(); ++i)
    if (name == fallback_names[i]) return static_cast<int>(i) + 1;
  return 1000;
}

void Vtk_reader::read_array(const std::string& name, std::string_view type_token, std::int64_t ncomp,
                            std::int64_t ntuples, bool in_cell_data, const char* kind) {
  const Vtk_type t = parse_type(type_token);
  if (ncomp < 1)
    tok_.fail(std::string(kind) + " '" + name + "': number of components " + std::to_string(ncomp) +
              " is not positive");
  const long line = tok_.line();
  const int prio = in_cell_data ? priority(name) : 1000;
  if (prio < best_priority_) {
    if (ncomp != 1) {
      if (prio == 0)
        tok_.fail("material array '" + name + "' has " + std::to_string(ncomp) + " components instead of 1");
      warnings_.push_back(tok_.file() + ":" + std::to_string(line) + ": cell array '" + name + "' has " +
                          std::to_string(ncomp) + " components: not used as material");
    } else if (ntuples != number_of_cells_) {
      tok_.fail("material array '" + name + "' has " + std::to_string(ntuples) + " values for " +
                std::to_string(number_of_cells_) + " cells");
    } else {
      tok_.check_count(ntuples, std::string(kind) + " '" + name + "' size", min_bytes(t));
      read_ints(ntuples, t, best_values_, [&] { return "a value of material array '" + name + "'"; });
      best_priority_ = prio;
      best_name_ = name;
      best_line_ = line;
      return;
    }
  }
  tok_.check_count(ncomp, std::string(kind) + " '" + name + "' components", 1);
  tok_.check_count(ntuples, std::string(kind) + " '" + name + "' size",
                   static_cast<std::size_t>(ncomp) * min_bytes(t));
  skip_values(ncomp * ntuples, t, kind);
}

bool Vtk_reader::read_attribute(std::string_view keyword) {
  const bool cell = section_ == Section::cell_data;
  const std::int64_t n = section_count_;
  if (iequals(keyword, "SCALARS")) {
    const std::string name = vtk_decode_name(tok_.next("the SCALARS name"));
    const std::string_view type = tok_.next("the SCALARS data type");
    std::int64_t ncomp = 1;
    std::int64_t v;
    if (parse_int(tok_.peek_on_line(), v)) ncomp = tok_.next_int("the SCALARS component count");
    const bool has_table =
        binary_ ? tok_.next_line_starts_with("LOOKUP_TABLE") : iequals(tok_.peek(), "LOOKUP_TABLE");
    if (has_table) {
      tok_.next("LOOKUP_TABLE");
      tok_.next("the lookup table name");
    }
    read_array(name, type, ncomp, n, cell, "SCALARS");
  } else if (iequals(keyword, "VECTORS") || iequals(keyword, "NORMALS") || iequals(keyword, "TENSORS") ||
             iequals(keyword, "TENSORS6") || iequals(keyword, "GLOBAL_IDS") ||
             iequals(keyword, "PEDIGREE_IDS")) {
    const std::string name = vtk_decode_name(tok_.next("the array name"));
    const std::string_view type = tok_.next("the data type");
    const std::int64_t ncomp = iequals(keyword, "TENSORS6")                                   ? 6
                               : iequals(keyword, "TENSORS")                                  ? 9
                               : (iequals(keyword, "VECTORS") || iequals(keyword, "NORMALS")) ? 3
                                                                                              : 1;
    read_array(name, type, ncomp, n, false, "attribute");
  } else if (iequals(keyword, "TEXTURE_COORDINATES")) {
    const std::string name = vtk_decode_name(tok_.next("the array name"));
    const std::int64_t dim = tok_.next_int("the texture dimension");
    const std::string_view type = tok_.next("the data type");
    read_array(name, type, dim, n, false, "TEXTURE_COORDINATES");
  } else if (iequals(keyword, "COLOR_SCALARS")) {
    const std::string name = vtk_decode_name(tok_.next("the array name"));
    const std::int64_t ncomp = tok_.next_int("the number of color components");
    read_array(name, binary_ ? "unsigned_char" : "float", ncomp, n, false, "COLOR_SCALARS");
  } else if (iequals(keyword, "LOOKUP_TABLE")) {
    const std::string name = vtk_decode_name(tok_.next("the lookup table name"));
    const std::int64_t size = tok_.next_int("the lookup table size");
    read_array(name, binary_ ? "unsigned_char" : "float", 4, size, false, "LOOKUP_TABLE");
  } else {
    return false;
  }
  skip_metadata();
  return true;
}

void Vtk_reader::read_field(bool in_cell_data) {
  tok_.next("the FIELD name");
  const std::int64_t k = tok_.next_int("the number of FIELD arrays");
  tok_.check_count(k, "FIELD array count", 8);
  for (std::int64_t i = 0; i < k; ++i) {
    const std::string_view raw = tok_.next([&] { return "the name of FIELD array " + std::to_string(i); });
    if (iequals(raw, "NULL_ARRAY")) continue;
    const std::string name = vtk_decode_name(raw);
    const std::int64_t ncomp =
        tok_.next_int([&] { return "the component count of FIELD array '" + name + "'"; });
    const std::int64_t ntuples =
        tok_.next_int([&] { return "the tuple count of FIELD array '" + name + "'"; });
    const std::string_view type = tok_.next([&] { return "the data type of FIELD array '" + name + "'"; });
    read_array(name, type, ncomp, ntuples, in_cell_data, "FIELD array");
    skip_metadata();
  }
}

void Vtk_reader::skip_metadata() {
  if (!iequals(tok_.peek(), "METADATA")) return;
  tok_.next("METADATA");
  skip_metadata_block();
}

void Vtk_reader::skip_metadata_block() {
  tok_.skip_rest_of_line();
  // The block ends at the first blank line (or at the end of the file).
  while (tok_.remaining() > 0) {
    const std::string_view l = tok_.rest_of_line();
    if (l.find_first_not_of(" \t\r") == std::string_view::npos) break;
  }
}

} // namespace

void read_vtk(Tokenizer& tok, const IO_options& options, Hex_mesh_data& mesh, Warnings& warnings) {
  Vtk_reader(tok, options, warnings).read(mesh);
}

} // namespace internal
} // namespace hexflow
