// read_segmentation(): labelled voxel images from .npy, .spn, raw, NRRD,
// VTK ImageData (.vti) and Neper raster (.tesr) files.

#include <hexflow/IO/internal/ecosystem.h>
#include <hexflow/IO/read_segmentation.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <sys/stat.h>

namespace hexflow {
namespace {

using internal::Scalar_type;

enum class Kind { unknown, npy, spn, raw, nrrd, nhdr, vti, tesr };

std::string lower_extension(const std::string& filename) {
  const std::size_t slash = filename.find_last_of("/\\");
  const std::size_t dot = filename.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::string();
  std::string e = filename.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

Kind kind_of(const std::string& filename) {
  const std::string e = lower_extension(filename);
  if (e == ".npy") return Kind::npy;
  if (e == ".spn") return Kind::spn;
  if (e == ".raw" || e == ".bin" || e == ".dat") return Kind::raw;
  if (e == ".nrrd") return Kind::nrrd;
  if (e == ".nhdr") return Kind::nhdr;
  if (e == ".vti") return Kind::vti;
  if (e == ".tesr") return Kind::tesr;
  return Kind::unknown;
}

std::string folder_of(const std::string& filename) {
  const std::size_t slash = filename.find_last_of("/\\");
  return slash == std::string::npos ? std::string() : filename.substr(0, slash + 1);
}

std::string dims_text(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return std::to_string(a) + " x " + std::to_string(b) + " x " + std::to_string(c);
}

/// Checks the dimensions and the voxel limit; allocates nothing.
std::uint64_t checked_voxels(const std::string& file, long line, std::int64_t nx, std::int64_t ny, std::int64_t nz,
                             const Segmentation_options& o) {
  if (nx < 1 || ny < 1 || nz < 1)
    throw Input_error(file, line, "bad dimensions " + std::to_string(nx) + " x " + std::to_string(ny) + " x " +
                                      std::to_string(nz) + " (each must be >= 1)");
  std::uint64_t n;
  if (!internal::checked_product(static_cast<std::uint64_t>(nx), static_cast<std::uint64_t>(ny),
                                 static_cast<std::uint64_t>(nz), o.max_voxels, n))
    throw Input_error(file, line, "the image " + dims_text(nx, ny, nz) + " has more voxels than the limit of " +
                                      std::to_string(o.max_voxels) + " (refused before allocating; see max_voxels)");
  const auto& d = o.dims;
  if ((d[0] != 0 || d[1] != 0 || d[2] != 0) && (d[0] != nx || d[1] != ny || d[2] != nz))
    throw Input_error(file, line, "the file's dimensions " + dims_text(nx, ny, nz) + " differ from those given, " +
                                      dims_text(d[0], d[1], d[2]));
  return n;
}

void set_dims(Label_image& im, std::int64_t nx, std::int64_t ny, std::int64_t nz) {
  im.nx = nx;
  im.ny = ny;
  im.nz = nz;
}

/// Reorders labels stored with z fastest ([x][y][z] C order) into x fastest.
void c_order_to_x_fastest(Label_image& im) {
  std::vector<int> out(im.labels.size());
  const std::size_t nx = static_cast<std::size_t>(im.nx), ny = static_cast<std::size_t>(im.ny),
                    nz = static_cast<std::size_t>(im.nz);
  std::size_t src = 0;
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t k = 0; k < nz; ++k) out[i + nx * (j + ny * k)] = im.labels[src++];
  im.labels.swap(out);
}

// --- .npy -------------------------------------------------------------------

void read_npy(const std::string& file, const std::string& c, const Segmentation_options& o, Label_image& im) {
  if (c.size() < 10 || std::memcmp(c.data(), "\x93NUMPY", 6) != 0)
    throw Input_error(file, 0, "not a NumPy .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(c[6]);
  std::size_t hlen, hstart;
  const unsigned char* u = reinterpret_cast<const unsigned char*>(c.data());
  if (major == 1) {
    hlen = u[8] | (std::size_t(u[9]) << 8);
    hstart = 10;
  } else if (major == 2 || major == 3) {
    if (c.size() < 12) throw Input_error(file, 0, "truncated .npy header");
    hlen = u[8] | (std::size_t(u[9]) << 8) | (std::size_t(u[10]) << 16) | (std::size_t(u[11]) << 24);
    hstart = 12;
  } else {
    throw Input_error(file, 0, "unsupported .npy format version " + std::to_string(major) + " (expected 1, 2 or 3)");
  }
  if (hstart + hlen > c.size())
    throw Input_error(file, 0, "truncated .npy header (" + std::to_string(hlen) + " bytes announced)");
  const std::string h = c.substr(hstart, hlen);
  auto value_of = [&](const char* key) -> std::string {
    const std::size_t k = h.find(std::string("'") + key + "'");
    if (k == std::string::npos) throw Input_error(file, 0, std::string(".npy header has no '") + key + "': " + h);
    std::size_t p = h.find(':', k);
    if (p == std::string::npos) throw Input_error(file, 0, ".npy header is malformed: " + h);
    ++p;
    while (p < h.size() && h[p] == ' ') ++p;
    std::size_t e = p;
    if (p < h.size() && h[p] == '(') e = h.find(')', p) + 1;
    else if (p < h.size() && (h[p] == '\'' || h[p] == '"')) e = h.find(h[p], p + 1) + 1;
    else while (e < h.size() && h[e] != ',' && h[e] != '}') ++e;
    if (e == 0 || e > h.size()) throw Input_error(file, 0, ".npy header is malformed: " + h);
    return h.substr(p, e - p);
  };
  std::string descr = value_of("descr");
  if (descr.size() < 2 || (descr[0] != '\'' && descr[0] != '"'))
    throw Input_error(file, 0, "unsupported .npy dtype " + descr + " (structured arrays are not labels)");
  descr = descr.substr(1, descr.size() - 2);
  Scalar_type t;
  if (!internal::parse_scalar_type(descr, t) || t.kind == Scalar_type::real)
    throw Input_error(file, 0, "unsupported .npy dtype '" + descr +
                                   "' (expected an integer type: |u1 |i1 |b1 <u2 <i2 <u4 <i4 <u8 <i8, or > forms)");
  const std::string fo = value_of("fortran_order");
  bool fortran;
  if (fo == "True") fortran = true;
  else if (fo == "False") fortran = false;
  else throw Input_error(file, 0, ".npy header: bad fortran_order " + fo);
  std::string shape = value_of("shape");
  std::vector<std::int64_t> dims;
  {
    std::string s = shape.substr(1, shape.size() - 2);
    std::size_t p = 0;
    while (p < s.size()) {
      std::size_t e = s.find(',', p);
      if (e == std::string::npos) e = s.size();
      const std::string_view tok = internal::trim(std::string_view(s).substr(p, e - p));
      if (!tok.empty()) {
        std::int64_t v;
        std::string_view tv = tok;
        if (!tv.empty() && tv.back() == 'L') tv.remove_suffix(1);
        if (!internal::parse_int(tv, v)) throw Input_error(file, 0, ".npy header: bad shape " + shape);
        dims.push_back(v);
      }
      p = e + 1;
    }
  }
  if (dims.empty() || dims.size() > 3)
    throw Input_error(file, 0, ".npy array of " + std::to_string(dims.size()) + " dimensions (shape " + shape +
                                   "): expected 1, 2 or 3");
  while (dims.size() < 3) dims.push_back(1);
  const std::uint64_t n = checked_voxels(file, 0, dims[0], dims[1], dims[2], o);
  const std::size_t data_start = hstart + hlen;
  const std::uint64_t need = n * static_cast<std::uint64_t>(t.size);
  const std::uint64_t have = c.size() - data_start;
  if (have < need)
    throw Input_error(file, 0, "truncated data: shape " + shape + " of " + descr + " needs " + std::to_string(need) +
                                   " bytes after the header, the file has " + std::to_string(have));
  if (have > need)
    throw Input_error(file, 0, "the file has " + std::to_string(have) + " data bytes, shape " + shape + " of " +
                                   descr + " needs " + std::to_string(need) + ": wrong shape for the data size");
  set_dims(im, dims[0], dims[1], dims[2]);
  internal::decode_labels(u + data_start, static_cast<std::size_t>(n), t, im.labels, file, data_start);
  if (!fortran) c_order_to_x_fastest(im);
}

// --- .spn and .tesr text ------------------------------------------------------

void read_text_labels(internal::Tokenizer& tok, std::uint64_t n, std::vector<int>& labels, const char* what) {
  tok.check_count(static_cast<std::int64_t>(n), what, 2);
  labels.resize(static_cast<std::size_t>(n));
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string_view t = tok.next_token();
    if (t.empty())
      tok.fail_at(tok.last_line(), std::string("only ") + std::to_string(i) + " labels, " + std::to_string(n) +
                                       " expected for the given dimensions (wrong dimensions or truncated file)");
    std::int64_t v;
    if (!internal::parse_int(t, v)) tok.fail_expected(t, "an integer label");
    if (v < INT32_MIN || v > INT32_MAX) tok.fail("label " + std::to_string(v) + " is outside the int range");
    labels[static_cast<std::size_t>(i)] = static_cast<int>(v);
  }
}

void read_spn(const std::string& file, const std::string& c, const Segmentation_options& o, Label_image& im) {
  const auto& d = o.dims;
  if (d[0] == 0 && d[1] == 0 && d[2] == 0)
    throw Input_error(file, 0, ".spn files need their dimensions (nx ny nz), e.g. --dims 4 5 3");
  Segmentation_options o2 = o;
  o2.dims = {{0, 0, 0}};
  const std::uint64_t n = checked_voxels(file, 0, d[0], d[1], d[2], o2);
  internal::Tokenizer tok(file, c, '#');
  read_text_labels(tok, n, im.labels, "the label count nx*ny*nz");
  if (!tok.at_end()) {
    tok.next_token();
    tok.fail("more labels than the " + std::to_string(n) + " of the given dimensions " + dims_text(d[0], d[1], d[2]) +
             " (wrong dimensions?)");
  }
  set_dims(im, d[0], d[1], d[2]);
}

void read_tesr(const std::string& file, const std::string& c, const Segmentation_options& o, Label_image& im) {
  internal::Tokenizer tok(file, c);
  tok.expect("***tesr");
  std::int64_t dim = 0, nx = 0, ny = 0, nz = 1;
  std::string encoding;
  for (;;) {
    const std::string_view t = tok.next("a .tesr section");
    if (t == "***end") throw Input_error(file, tok.line(), "no **data section");
    if (t == "**format") {
      tok.next("the format version");
    } else if (t == "**general") {
      dim = tok.next_int("the dimension");
      if (dim != 3 && dim != 2) tok.fail("unsupported dimension " + std::to_string(dim));
      nx = tok.next_int("nx");
      ny = tok.next_int("ny");
      if (dim == 3) nz = tok.next_int("nz");
      im.voxel_size[0] = tok.next_real("the voxel size");
      im.voxel_size[1] = tok.next_real("the voxel size");
      if (dim == 3) im.voxel_size[2] = tok.next_real("the voxel size");
    } else if (t == "*origin") {
      for (int a = 0; a < dim; ++a) im.origin[static_cast<std::size_t>(a)] = tok.next_real("the origin");
    } else if (t == "**data") {
      if (dim == 0) tok.fail("**data before **general");
      std::string_view e = tok.peek();
      if (!e.empty() && (e[0] < '0' || e[0] > '9')) {
        encoding = std::string(tok.next_token());
        if (encoding != "ascii") tok.fail("unsupported .tesr data encoding '" + encoding + "' (only ascii)");
      }
      const std::uint64_t n = checked_voxels(file, tok.line(), nx, ny, nz, o);
      read_text_labels(tok, n, im.labels, "the voxel count");
      set_dims(im, nx, ny, nz);
      return;
    }
    // other sections and their contents are skipped token by token
  }
}

// --- raw ----------------------------------------------------------------------

void read_raw_bytes(const std::string& file, const unsigned char* data, std::uint64_t have, std::uint64_t n,
                    const Scalar_type& t, std::uint64_t offset, Label_image& im, const std::string& dims) {
  const std::uint64_t need = n * static_cast<std::uint64_t>(t.size);
  if (have != need)
    throw Input_error(file, 0, std::string(have < need ? "truncated data: " : "wrong dimensions for the data size: ") +
                                   dims + " voxels of " + t.name() + " need " + std::to_string(need) +
                                   " bytes, the file has " + std::to_string(have));
  internal::decode_labels(data, static_cast<std::size_t>(n), t, im.labels, file, offset);
}

std::uint64_t file_size_or_fail(const std::string& file) {
  struct stat st;
  if (::stat(file.c_str(), &st) != 0) throw Input_error(file, 0, "cannot open file");
  return static_cast<std::uint64_t>(st.st_size);
}

// --- NRRD -----------------------------------------------------------------------

void read_nrrd(const std::string& file, const std::string& c, const Segmentation_options& o, Label_image& im,
               std::vector<std::string>& warnings) {
  if (c.compare(0, 4, "NRRD") != 0) throw Input_error(file, 1, "not a NRRD file (no NRRD000X magic)");
  std::size_t p = 0;
  long line = 0;
  std::string type, encoding = "raw", endian, data_file, space_origin, space_directions, spacings, sizes;
  std::int64_t dimension = 0, byte_skip = 0, line_skip = 0;
  long sizes_line = 0;
  bool header_end = false;
  while (p < c.size()) {
    std::size_t e = c.find('\n', p);
    if (e == std::string::npos) e = c.size();
    std::string_view l(c.data() + p, e - p);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    ++line;
    p = e + 1;
    if (line == 1) continue;
    if (l.empty()) { header_end = true; break; }
    if (l[0] == '#') continue;
    const std::size_t colon = l.find(": ");
    if (l.find(":=") != std::string_view::npos && (colon == std::string_view::npos || l.find(":=") < colon)) continue;
    if (colon == std::string_view::npos) throw Input_error(file, line, "malformed NRRD field " + internal::quoted(l));
    std::string key(l.substr(0, colon));
    for (char& ch : key) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const std::string value(internal::trim(l.substr(colon + 2)));
    auto number = [&](std::int64_t& v) {
      if (!internal::parse_int(value, v)) throw Input_error(file, line, key + ": expected an integer, found " + internal::quoted(value));
    };
    if (key == "type") type = value;
    else if (key == "dimension") number(dimension);
    else if (key == "sizes") { sizes = value; sizes_line = line; }
    else if (key == "encoding") encoding = value;
    else if (key == "endian") endian = value;
    else if (key == "data file" || key == "datafile") data_file = value;
    else if (key == "byte skip" || key == "byteskip") number(byte_skip);
    else if (key == "line skip" || key == "lineskip") number(line_skip);
    else if (key == "space origin") space_origin = value;
    else if (key == "space directions") space_directions = value;
    else if (key == "spacings") spacings = value;
  }
  if (type.empty()) throw Input_error(file, line, "NRRD header without 'type'");
  Scalar_type t;
  if (!internal::parse_scalar_type(type, t) || t.kind == Scalar_type::real)
    throw Input_error(file, 0, "unsupported NRRD type '" + type + "' (expected an integer type)");
  t.big_endian = endian == "big";
  if (dimension < 1 || dimension > 3)
    throw Input_error(file, 0, "unsupported NRRD dimension " + std::to_string(dimension) + " (expected 1 to 3)");
  std::vector<std::int64_t> dims;
  {
    internal::Tokenizer st(file, sizes);
    while (!st.at_end()) {
      std::int64_t v;
      const std::string_view tk = st.next_token();
      if (!internal::parse_int(tk, v)) throw Input_error(file, sizes_line, "sizes: bad value " + internal::quoted(tk));
      dims.push_back(v);
    }
  }
  if (static_cast<std::int64_t>(dims.size()) != dimension)
    throw Input_error(file, sizes_line, "sizes has " + std::to_string(dims.size()) + " values, dimension is " +
                                            std::to_string(dimension));
  while (dims.size() < 3) dims.push_back(1);
  const std::uint64_t n = checked_voxels(file, sizes_line, dims[0], dims[1], dims[2], o);
  // voxel size and origin
  if (!spacings.empty()) {
    internal::Tokenizer st(file, spacings);
    for (std::size_t a = 0; a < static_cast<std::size_t>(dimension) && !st.at_end(); ++a) {
      double v;
      if (internal::parse_real(st.next_token(), v)) im.voxel_size[a] = std::fabs(v);
    }
  }
  if (!space_directions.empty()) {
    std::size_t q = 0;
    for (std::size_t a = 0; a < static_cast<std::size_t>(dimension); ++a) {
      const std::size_t b = space_directions.find('(', q);
      if (b == std::string::npos) break;
      const std::size_t e = space_directions.find(')', b);
      std::string v = space_directions.substr(b + 1, e - b - 1);
      for (char& ch : v) if (ch == ',') ch = ' ';
      internal::Tokenizer st(file, v);
      double s = 0, comp[3] = {0, 0, 0};
      int k = 0;
      while (!st.at_end() && k < 3) {
        double x;
        if (internal::parse_real(st.next_token(), x)) { comp[k] = x; s += x * x; }
        ++k;
      }
      int nonzero = 0;
      for (double x : comp) nonzero += x != 0;
      if (nonzero > 1) warnings.push_back("NRRD space direction " + std::to_string(a + 1) +
                                          " is not axis-aligned: only its length is used as the voxel size");
      if (s > 0) im.voxel_size[a] = std::sqrt(s);
      q = e + 1;
    }
  }
  if (!space_origin.empty()) {
    std::string v = space_origin;
    for (char& ch : v) if (ch == ',' || ch == '(' || ch == ')') ch = ' ';
    internal::Tokenizer st(file, v);
    for (std::size_t a = 0; a < 3 && !st.at_end(); ++a) {
      double x;
      if (internal::parse_real(st.next_token(), x)) im.origin[a] = x - 0.5 * im.voxel_size[a];
    }
  }
  // data
  std::string detached;
  const std::string* src = &c;
  std::size_t start = p;
  std::string where = file;
  if (!data_file.empty()) {
    if (data_file.compare(0, 5, "LIST") == 0 || data_file.find(' ') != std::string::npos)
      throw Input_error(file, 0, "unsupported multi-file NRRD 'data file: " + data_file + "'");
    where = data_file[0] == '/' ? data_file : folder_of(file) + data_file;
    std::string error;
    if (!internal::read_whole_file(where, detached, error)) throw Input_error(where, 0, error);
    src = &detached;
    start = 0;
  } else if (!header_end) {
    throw Input_error(file, line, "NRRD header not followed by a blank line and data (a .nhdr needs 'data file:')");
  }
  for (std::int64_t s = 0; s < line_skip; ++s) {
    const std::size_t e = src->find('\n', start);
    if (e == std::string::npos) throw Input_error(where, 0, "line skip beyond the end of the data");
    start = e + 1;
  }
  const std::uint64_t need = n * static_cast<std::uint64_t>(t.size);
  std::string lower = encoding;
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (lower == "raw") {
    if (byte_skip == -1) {
      if (src->size() - start < need)
        throw Input_error(where, 0, "truncated data: " + std::to_string(need) + " bytes needed");
      start = src->size() - static_cast<std::size_t>(need);
    } else {
      if (byte_skip < 0 || static_cast<std::uint64_t>(byte_skip) > src->size() - start)
        throw Input_error(where, 0, "bad byte skip " + std::to_string(byte_skip));
      start += static_cast<std::size_t>(byte_skip);
    }
    read_raw_bytes(where, reinterpret_cast<const unsigned char*>(src->data() + start), src->size() - start, n, t,
                   start, im, dims_text(dims[0], dims[1], dims[2]));
  } else if (lower == "gzip" || lower == "gz") {
    if (byte_skip < 0) throw Input_error(where, 0, "byte skip -1 is only allowed with raw encoding");
    start += static_cast<std::size_t>(std::min<std::uint64_t>(byte_skip, src->size() - start));
    std::string raw;
    internal::inflate_exactly(where, reinterpret_cast<const unsigned char*>(src->data() + start), src->size() - start,
                              static_cast<std::size_t>(need), raw, true, "gzip data");
    internal::decode_labels(reinterpret_cast<const unsigned char*>(raw.data()), static_cast<std::size_t>(n), t,
                            im.labels, where, 0);
  } else if (lower == "ascii" || lower == "text" || lower == "txt") {
    internal::Tokenizer tok(where, std::string_view(*src).substr(start));
    read_text_labels(tok, n, im.labels, "the sample count");
  } else {
    throw Input_error(file, 0, "unsupported NRRD encoding '" + encoding + "' (expected raw, gzip or ascii)");
  }
  set_dims(im, dims[0], dims[1], dims[2]);
}

// --- VTK ImageData --------------------------------------------------------------

void read_vti(const std::string& file, const std::string& c, const Segmentation_options& o, Label_image& im,
              std::vector<std::string>& warnings) {
  internal::Vtk_xml x;
  x.parse(file, c);
  const long root = x.find("VTKFile");
  if (x.elements[static_cast<std::size_t>(root)].attribute("type") != "ImageData")
    x.fail(0, "not a VTK ImageData file (type=\"" + x.elements[static_cast<std::size_t>(root)].attribute("type") + "\")");
  const long idx = x.find("ImageData");
  if (idx < 0) x.fail(0, "no <ImageData> element");
  const internal::Xml_element& img = x.elements[static_cast<std::size_t>(idx)];
  auto reals = [&](const internal::Xml_element& el, const std::string& key, std::size_t count, double* out, bool required) {
    const std::string v = el.attribute(key);
    if (v.empty()) {
      if (required) x.fail(el.offset, "<" + el.name + "> has no " + key);
      return;
    }
    internal::Tokenizer st(file, v);
    for (std::size_t a = 0; a < count; ++a) {
      const std::string_view tk = st.next_token();
      if (!internal::parse_real(tk, out[a])) x.fail(el.offset, key + ": expected " + std::to_string(count) + " numbers, found '" + v + "'");
    }
  };
  double ext[6];
  reals(img, "WholeExtent", 6, ext, true);
  double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1}, dir[9];
  reals(img, "Origin", 3, origin, false);
  reals(img, "Spacing", 3, spacing, false);
  if (img.has("Direction")) {
    reals(img, "Direction", 9, dir, true);
    const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int a = 0; a < 9; ++a)
      if (dir[a] != id[a]) {
        warnings.push_back("the ImageData Direction is not the identity: it is ignored (axis-aligned voxels)");
        break;
      }
  }
  const long piece = x.find("Piece", idx);
  if (piece < 0) x.fail(img.offset, "no <Piece>");
  if (x.find("Piece", piece + 1) >= 0) x.fail(x.elements[static_cast<std::size_t>(x.find("Piece", piece + 1))].offset,
                                              "several pieces are not supported");
  const internal::Xml_element& pc = x.elements[static_cast<std::size_t>(piece)];
  if (pc.has("Extent")) {
    double pe[6];
    reals(pc, "Extent", 6, pe, true);
    for (int a = 0; a < 6; ++a)
      if (pe[a] != ext[a]) x.fail(pc.offset, "the piece's Extent differs from the WholeExtent (partial pieces are not supported)");
  }
  std::int64_t cells[3];
  for (int a = 0; a < 3; ++a) cells[a] = static_cast<std::int64_t>(ext[2 * a + 1] - ext[2 * a]);
  // choose the array
  struct Candidate { long index; bool cell; };
  std::vector<Candidate> arrays;
  for (const char* section : {"CellData", "PointData"}) {
    const long s = x.find(section, piece);
    if (s < 0) continue;
    for (long i = s + 1; i < static_cast<long>(x.elements.size()) && x.elements[static_cast<std::size_t>(i)].depth > x.elements[static_cast<std::size_t>(s)].depth; ++i)
      if (x.elements[static_cast<std::size_t>(i)].name == "DataArray") arrays.push_back({i, section[0] == 'C'});
  }
  if (arrays.empty()) x.fail(pc.offset, "no CellData or PointData array");
  const Candidate* chosen = nullptr;
  auto name_of = [&](const Candidate& cd) { return x.elements[static_cast<std::size_t>(cd.index)].attribute("Name"); };
  auto is_int = [&](const Candidate& cd) {
    Scalar_type t;
    return internal::parse_scalar_type(x.elements[static_cast<std::size_t>(cd.index)].attribute("type"), t) &&
           t.kind != Scalar_type::real;
  };
  if (!o.array_name.empty()) {
    for (const Candidate& cd : arrays) if (name_of(cd) == o.array_name) { chosen = &cd; break; }
    if (!chosen) {
      std::string names;
      for (const Candidate& cd : arrays) names += (names.empty() ? "" : ", ") + name_of(cd);
      x.fail(pc.offset, "no array named '" + o.array_name + "' (the file has: " + names + ")");
    }
  } else {
    for (const char* pref : {"material", "MaterialId", "material_id", "Material", "Spin", "labels", "label", "grain",
                             "GrainId", "FeatureIds", "ids"}) {
      for (const Candidate& cd : arrays) if (name_of(cd) == pref) { chosen = &cd; break; }
      if (chosen) break;
    }
    if (!chosen) for (const Candidate& cd : arrays) if (cd.cell && is_int(cd)) { chosen = &cd; break; }
    if (!chosen) for (const Candidate& cd : arrays) if (is_int(cd)) { chosen = &cd; break; }
    if (!chosen) x.fail(pc.offset, "no integer label array (name one with array_name / --array)");
  }
  const internal::Xml_element& arr = x.elements[static_cast<std::size_t>(chosen->index)];
  std::int64_t components = 1;
  if (arr.has("NumberOfComponents") && (!internal::parse_int(arr.attribute("NumberOfComponents"), components) || components != 1))
    x.fail(arr.offset, "DataArray '" + arr.attribute("Name") + "' has " + arr.attribute("NumberOfComponents") +
                           " components; a label array has 1");
  std::int64_t d[3];
  for (int a = 0; a < 3; ++a) d[a] = chosen->cell ? std::max<std::int64_t>(cells[a], 1) : cells[a] + 1;
  const std::uint64_t n = checked_voxels(file, internal::line_of_offset(c, arr.offset), d[0], d[1], d[2], o);
  std::string bytes;
  Scalar_type t;
  x.data_array(arr, n, bytes, t);
  try {
    internal::decode_labels(reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<std::size_t>(n), t,
                            im.labels, file, 0);
  } catch (const Input_error& e) {
    x.fail(arr.offset, std::string(e.what()).substr(file.size() + 2) + " (offset in the decoded array)");
  }
  set_dims(im, d[0], d[1], d[2]);
  for (std::size_t a = 0; a < 3; ++a) {
    im.voxel_size[a] = spacing[a];
    im.origin[a] = origin[a] + ext[2 * a] * spacing[a] - (chosen->cell ? 0.0 : 0.5 * spacing[a]);
  }
  if (!chosen->cell)
    warnings.push_back("labels are point data: each point of the grid becomes a voxel centred on it");
}

} // namespace

bool is_segmentation_file(const std::string& filename) { return kind_of(filename) != Kind::unknown; }

IO_report read_segmentation(const std::string& filename, Label_image& image, const Segmentation_options& options) {
  image = Label_image();
  IO_report report;
  report.file = filename;
  const Kind kind = kind_of(filename);
  if (kind == Kind::unknown) {
    report.status = Status::invalid_input;
    const std::string e = lower_extension(filename);
    report.message = filename + ": unknown segmentation extension " + (e.empty() ? std::string("(none)") : "'" + e + "'") +
                     " (expected .npy, .spn, .raw, .nrrd, .nhdr, .vti or .tesr)";
    return report;
  }
  try {
    Label_image im;
    std::string content, error;
    if (kind == Kind::raw) {
      // Dimensions and type first: nothing is read for an impossible request.
      Scalar_type t;
      if (!internal::parse_scalar_type(options.dtype, t) || t.kind == Scalar_type::real)
        throw Input_error(filename, 0, "unsupported raw dtype '" + options.dtype +
                                           "' (expected uint8, int8, uint16, int16, uint32, int32, uint64, int64, "
                                           "with 'be' for big-endian, or a NumPy descr like <u2)");
      const auto& d = options.dims;
      if (d[0] == 0 && d[1] == 0 && d[2] == 0)
        throw Input_error(filename, 0, "raw files need their dimensions (nx ny nz), e.g. --dims 64 64 64");
      Segmentation_options o2 = options;
      o2.dims = {{0, 0, 0}};
      const std::uint64_t n = checked_voxels(filename, 0, d[0], d[1], d[2], o2);
      const std::uint64_t size = file_size_or_fail(filename);
      if (size != n * static_cast<std::uint64_t>(t.size))
        read_raw_bytes(filename, nullptr, size, n, t, 0, im, dims_text(d[0], d[1], d[2]));
      if (!internal::read_whole_file(filename, content, error)) throw Input_error(filename, 0, error);
      read_raw_bytes(filename, reinterpret_cast<const unsigned char*>(content.data()), content.size(), n, t, 0, im,
                     dims_text(d[0], d[1], d[2]));
      set_dims(im, d[0], d[1], d[2]);
    } else {
      if (!internal::read_whole_file(filename, content, error)) {
        report.status = Status::io_error;
        report.message = filename + ": " + error;
        return report;
      }
      switch (kind) {
        case Kind::npy: read_npy(filename, content, options, im); break;
        case Kind::spn: read_spn(filename, content, options, im); break;
        case Kind::nrrd:
        case Kind::nhdr: read_nrrd(filename, content, options, im, report.warnings); break;
        case Kind::vti: read_vti(filename, content, options, im, report.warnings); break;
        case Kind::tesr: read_tesr(filename, content, options, im); break;
        default: break;
      }
    }
    image = std::move(im);
  } catch (const Input_error& e) {
    report.status = Status::invalid_input;
    report.message = e.what();
    report.line = e.line();
  } catch (const std::bad_alloc&) {
    report.status = Status::io_error;
    report.message = filename + ": out of memory while reading";
  }
  return report;
}

} // namespace hexflow
