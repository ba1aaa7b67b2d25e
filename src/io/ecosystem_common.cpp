// Shared pieces of the segmentation readers and the ecosystem formats:
// scalar types, base64, zlib, and the VTK XML scanner.

#include <hexflow/IO/internal/ecosystem.h>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace hexflow {
namespace internal {

std::string Scalar_type::name() const {
  std::string s = kind == real ? "float" : (kind == sint ? "int" : "uint");
  s += std::to_string(8 * size);
  if (big_endian && size > 1) s += "be";
  return s;
}

bool parse_scalar_type(std::string_view name_in, Scalar_type& t) {
  std::string n;
  for (char c : trim(name_in)) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  t = Scalar_type();
  // NumPy descr: [<>|=] kind size
  if (n.size() >= 2 && (n[0] == '<' || n[0] == '>' || n[0] == '|' || n[0] == '=')) {
    t.big_endian = n[0] == '>';
    const char k = n[1];
    std::int64_t size;
    if (!parse_int(std::string_view(n).substr(2), size)) return false;
    if (k == 'u' || k == 'b') t.kind = Scalar_type::uint;
    else if (k == 'i') t.kind = Scalar_type::sint;
    else if (k == 'f') t.kind = Scalar_type::real;
    else return false;
    if (!(size == 1 || size == 2 || size == 4 || size == 8)) return false;
    if (t.kind == Scalar_type::real && size < 4) return false;
    t.size = static_cast<int>(size);
    return true;
  }
  if (n.size() > 2 && n.compare(n.size() - 2, 2, "be") == 0) {
    t.big_endian = true;
    n.resize(n.size() - 2);
  } else if (n.size() > 2 && n.compare(n.size() - 2, 2, "le") == 0) {
    n.resize(n.size() - 2);
  }
  struct Name { const char* name; Scalar_type::Kind kind; int size; };
  static const Name names[] = {
      {"uint8", Scalar_type::uint, 1},   {"int8", Scalar_type::sint, 1},    {"uint16", Scalar_type::uint, 2},
      {"int16", Scalar_type::sint, 2},   {"uint32", Scalar_type::uint, 4},  {"int32", Scalar_type::sint, 4},
      {"uint64", Scalar_type::uint, 8},  {"int64", Scalar_type::sint, 8},   {"float32", Scalar_type::real, 4},
      {"float64", Scalar_type::real, 8}, {"float", Scalar_type::real, 4},   {"double", Scalar_type::real, 8},
      {"uchar", Scalar_type::uint, 1},   {"unsigned char", Scalar_type::uint, 1}, {"uint8_t", Scalar_type::uint, 1},
      {"signed char", Scalar_type::sint, 1}, {"int8_t", Scalar_type::sint, 1}, {"char", Scalar_type::sint, 1},
      {"short", Scalar_type::sint, 2},   {"short int", Scalar_type::sint, 2}, {"signed short", Scalar_type::sint, 2},
      {"signed short int", Scalar_type::sint, 2}, {"int16_t", Scalar_type::sint, 2},
      {"ushort", Scalar_type::uint, 2},  {"unsigned short", Scalar_type::uint, 2},
      {"unsigned short int", Scalar_type::uint, 2}, {"uint16_t", Scalar_type::uint, 2},
      {"int", Scalar_type::sint, 4},     {"signed int", Scalar_type::sint, 4}, {"int32_t", Scalar_type::sint, 4},
      {"uint", Scalar_type::uint, 4},    {"unsigned int", Scalar_type::uint, 4}, {"uint32_t", Scalar_type::uint, 4},
      {"longlong", Scalar_type::sint, 8}, {"long long", Scalar_type::sint, 8}, {"long long int", Scalar_type::sint, 8},
      {"signed long long", Scalar_type::sint, 8}, {"signed long long int", Scalar_type::sint, 8},
      {"int64_t", Scalar_type::sint, 8}, {"ulonglong", Scalar_type::uint, 8},
      {"unsigned long long", Scalar_type::uint, 8}, {"unsigned long long int", Scalar_type::uint, 8},
      {"uint64_t", Scalar_type::uint, 8}};
  for (const Name& nm : names)
    if (n == nm.name) {
      t.kind = nm.kind;
      t.size = nm.size;
      return true;
    }
  return false;
}

namespace {
bool host_is_little() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}
template <class T>
T load(const unsigned char* p, bool big) {
  unsigned char b[sizeof(T)];
  if (big == host_is_little())
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
  else
    std::memcpy(b, p, sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}
} // namespace

double scalar_to_double(const unsigned char* data, std::size_t index, const Scalar_type& t) {
  const unsigned char* p = data + index * static_cast<std::size_t>(t.size);
  if (t.kind == Scalar_type::real) return t.size == 4 ? load<float>(p, t.big_endian) : load<double>(p, t.big_endian);
  std::int64_t v = 0;
  scalar_to_int64(data, index, t, v);
  return t.kind == Scalar_type::uint && t.size == 8 ? static_cast<double>(load<std::uint64_t>(p, t.big_endian))
                                                     : static_cast<double>(v);
}

bool scalar_to_int64(const unsigned char* data, std::size_t index, const Scalar_type& t, std::int64_t& v) {
  const unsigned char* p = data + index * static_cast<std::size_t>(t.size);
  const bool be = t.big_endian;
  switch (t.kind) {
    case Scalar_type::uint:
      switch (t.size) {
        case 1: v = *p; return true;
        case 2: v = load<std::uint16_t>(p, be); return true;
        case 4: v = load<std::uint32_t>(p, be); return true;
        default: {
          const std::uint64_t u = load<std::uint64_t>(p, be);
          if (u > static_cast<std::uint64_t>(INT64_MAX)) return false;
          v = static_cast<std::int64_t>(u);
          return true;
        }
      }
    case Scalar_type::sint:
      switch (t.size) {
        case 1: v = static_cast<std::int8_t>(*p); return true;
        case 2: v = load<std::int16_t>(p, be); return true;
        case 4: v = load<std::int32_t>(p, be); return true;
        default: v = load<std::int64_t>(p, be); return true;
      }
    case Scalar_type::real: {
      const double d = t.size == 4 ? load<float>(p, be) : load<double>(p, be);
      if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e18) return false;
      v = static_cast<std::int64_t>(d);
      return true;
    }
  }
  return false;
}

void decode_labels(const unsigned char* data, std::size_t count, const Scalar_type& t, std::vector<int>& out,
                   const std::string& file, std::uint64_t base_offset, const char* what) {
  out.resize(count);
  // Fast paths for the common little/native types.
  if (t.kind != Scalar_type::real && (t.size == 1 || !(t.big_endian == host_is_little()))) {
    if (t.size == 1 && t.kind == Scalar_type::uint) {
      for (std::size_t i = 0; i < count; ++i) out[i] = data[i];
      return;
    }
    if (t.size == 4 && t.kind == Scalar_type::sint) {
      std::memcpy(out.data(), data, count * 4);
      return;
    }
  }
  for (std::size_t i = 0; i < count; ++i) {
    std::int64_t v = 0;
    if (!scalar_to_int64(data, i, t, v) || v < INT32_MIN || v > INT32_MAX) {
      std::string value;
      if (t.kind == Scalar_type::real)
        value = std::to_string(scalar_to_double(data, i, t));
      else if (t.kind == Scalar_type::uint && t.size == 8)
        value = std::to_string(load<std::uint64_t>(data + 8 * i, t.big_endian));
      else
        value = std::to_string(v);
      throw Input_error(file, 0,
                        std::string(what) + " " + std::to_string(i) + " (byte offset " +
                            std::to_string(base_offset + i * static_cast<std::uint64_t>(t.size)) + "): label " + value +
                            (t.kind == Scalar_type::real ? " is not an integer that fits in an int"
                                                         : " is outside the int range"));
    }
    out[i] = static_cast<int>(v);
  }
}

bool checked_product(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t limit, std::uint64_t& n) {
  n = 0;
  if (a == 0 || b == 0 || c == 0) return true;
  if (a > limit || b > limit / a) return false;
  const std::uint64_t ab = a * b;
  if (c > limit / ab) return false;
  n = ab * c;
  return true;
}

bool base64_decode(std::string_view text, std::string& out) {
  static signed char table[256];
  static bool init = false;
  if (!init) {
    std::memset(table, -1, sizeof table);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) table[static_cast<unsigned char>(a[i])] = static_cast<signed char>(i);
    init = true;
  }
  out.clear();
  out.reserve(text.size() / 4 * 3 + 3);
  int group[4];
  int n = 0, pad = 0;
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      group[n++] = 0;
      ++pad;
    } else {
      if (table[c] < 0 || pad > 0) return false;
      group[n++] = table[c];
    }
    if (n == 4) {
      const std::uint32_t v = (std::uint32_t(group[0]) << 18) | (std::uint32_t(group[1]) << 12) |
                              (std::uint32_t(group[2]) << 6) | std::uint32_t(group[3]);
      out += static_cast<char>((v >> 16) & 0xff);
      if (pad < 2) out += static_cast<char>((v >> 8) & 0xff);
      if (pad < 1) out += static_cast<char>(v & 0xff);
      if (pad > 2) return false;
      n = 0;
      pad = 0;
    }
  }
  return n == 0;
}

void base64_encode(const unsigned char* d, std::size_t n, std::string& out) {
  const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = (std::uint32_t(d[i]) << 16) | (i + 1 < n ? std::uint32_t(d[i + 1]) << 8 : 0) |
                            (i + 2 < n ? std::uint32_t(d[i + 2]) : 0);
    out += a[(v >> 18) & 63];
    out += a[(v >> 12) & 63];
    out += i + 1 < n ? a[(v >> 6) & 63] : '=';
    out += i + 2 < n ? a[v & 63] : '=';
  }
}

void inflate_exactly(const std::string& file, const unsigned char* in, std::size_t n, std::size_t expected,
                     std::string& out, bool gzip, const char* what) {
  z_stream zs;
  std::memset(&zs, 0, sizeof zs);
  if (inflateInit2(&zs, gzip ? 15 + 32 : 15) != Z_OK) throw Input_error(file, 0, "zlib initialisation failed");
  out.assign(expected, '\0');
  zs.next_in = const_cast<Bytef*>(in);
  std::size_t in_left = n, out_done = 0;
  int rc = Z_OK;
  unsigned char sink[256];
  for (;;) {
    const uInt in_chunk = static_cast<uInt>(std::min<std::size_t>(in_left, 1u << 30));
    zs.avail_in = in_chunk;
    const bool to_sink = out_done >= expected;
    const uInt out_chunk =
        to_sink ? sizeof sink : static_cast<uInt>(std::min<std::size_t>(expected - out_done, 1u << 30));
    zs.next_out = to_sink ? sink : reinterpret_cast<Bytef*>(&out[out_done]);
    zs.avail_out = out_chunk;
    rc = inflate(&zs, Z_NO_FLUSH);
    in_left -= in_chunk - zs.avail_in;
    const std::size_t produced = out_chunk - zs.avail_out;
    if (to_sink && produced > 0) {
      inflateEnd(&zs);
      throw Input_error(file, 0, std::string(what) + ": the compressed data holds more than the " +
                                     std::to_string(expected) + " bytes expected (wrong sizes?)");
    }
    out_done += produced;
    if (rc == Z_STREAM_END) break;
    if (rc != Z_OK && rc != Z_BUF_ERROR) {
      inflateEnd(&zs);
      throw Input_error(file, 0, std::string(what) + ": corrupt compressed data (zlib: " +
                                     (zs.msg ? zs.msg : "error " + std::to_string(rc)) + ")");
    }
    if (produced == 0 && in_left == 0) break;  // no more input
    if (rc == Z_BUF_ERROR && produced == 0 && zs.avail_in == 0 && in_left == 0) break;
  }
  inflateEnd(&zs);
  if (out_done < expected)
    throw Input_error(file, 0, std::string(what) + ": truncated compressed data: " + std::to_string(out_done) +
                                   " bytes instead of " + std::to_string(expected));
}

long line_of_offset(std::string_view text, std::size_t offset) {
  long line = 1;
  const std::size_t end = std::min(offset, text.size());
  for (std::size_t i = 0; i < end; ++i)
    if (text[i] == '\n') ++line;
  return line;
}

// --- XML ---------------------------------------------------------------------

void Vtk_xml::fail(std::size_t offset, const std::string& message) const {
  throw Input_error(file, line_of_offset(text, offset), message);
}

long Vtk_xml::find(const std::string& name, long from, long until) const {
  const long end = until < 0 ? static_cast<long>(elements.size()) : until;
  for (long i = std::max(0L, from); i < end; ++i)
    if (elements[static_cast<std::size_t>(i)].name == name) return i;
  return -1;
}

void Vtk_xml::parse(const std::string& f, std::string_view t) {
  file = f;
  text = t;
  elements.clear();
  std::vector<std::size_t> open;  // indices of open elements
  std::size_t p = 0;
  const std::size_t n = t.size();
  bool seen_root = false;
  while (p < n) {
    const std::size_t lt = t.find('<', p);
    if (lt == std::string_view::npos) break;
    if (t.compare(lt, 4, "<!--") == 0) {
      const std::size_t e = t.find("-->", lt + 4);
      if (e == std::string_view::npos) fail(lt, "unterminated XML comment");
      p = e + 3;
      continue;
    }
    if (t.compare(lt, 2, "<?") == 0 || t.compare(lt, 2, "<!") == 0) {
      const std::size_t e = t.find('>', lt);
      if (e == std::string_view::npos) fail(lt, "unterminated XML declaration");
      p = e + 1;
      continue;
    }
    if (t.compare(lt, 2, "</") == 0) {
      const std::size_t e = t.find('>', lt);
      if (e == std::string_view::npos) fail(lt, "unterminated end tag");
      const std::string name(trim(t.substr(lt + 2, e - lt - 2)));
      if (open.empty() || elements[open.back()].name != name)
        fail(lt, "unexpected end tag </" + name + ">" +
                     (open.empty() ? std::string() : " (expected </" + elements[open.back()].name + ">)"));
      elements[open.back()].content_end = lt;
      open.pop_back();
      p = e + 1;
      continue;
    }
    // start tag
    Xml_element el;
    el.offset = lt;
    el.depth = static_cast<int>(open.size());
    std::size_t q = lt + 1;
    while (q < n && !std::isspace(static_cast<unsigned char>(t[q])) && t[q] != '>' && t[q] != '/') ++q;
    el.name = std::string(t.substr(lt + 1, q - lt - 1));
    if (el.name.empty()) fail(lt, "malformed XML tag");
    bool self_closing = false;
    for (;;) {
      while (q < n && std::isspace(static_cast<unsigned char>(t[q]))) ++q;
      if (q >= n) fail(lt, "unterminated tag <" + el.name + ">");
      if (t[q] == '>') { ++q; break; }
      if (t[q] == '/') {
        if (q + 1 < n && t[q + 1] == '>') { self_closing = true; q += 2; break; }
        fail(q, "malformed tag <" + el.name + ">");
      }
      std::size_t k = q;
      while (k < n && t[k] != '=' && !std::isspace(static_cast<unsigned char>(t[k])) && t[k] != '>') ++k;
      const std::string key(t.substr(q, k - q));
      while (k < n && std::isspace(static_cast<unsigned char>(t[k]))) ++k;
      if (k >= n || t[k] != '=') fail(q, "attribute '" + key + "' of <" + el.name + "> has no value");
      ++k;
      while (k < n && std::isspace(static_cast<unsigned char>(t[k]))) ++k;
      if (k >= n || (t[k] != '"' && t[k] != '\'')) fail(q, "attribute '" + key + "' of <" + el.name + "> is not quoted");
      const char quote = t[k];
      const std::size_t ve = t.find(quote, k + 1);
      if (ve == std::string_view::npos) fail(q, "unterminated value of attribute '" + key + "'");
      el.attributes[key] = std::string(t.substr(k + 1, ve - k - 1));
      q = ve + 1;
    }
    el.content_begin = el.content_end = q;
    if (!seen_root) {
      seen_root = true;
      if (el.name != "VTKFile") fail(lt, "not a VTK XML file: the root element is <" + el.name + ">, not <VTKFile>");
      byte_order = el.attribute("byte_order", "LittleEndian");
      if (byte_order != "LittleEndian" && byte_order != "BigEndian")
        fail(lt, "unknown byte_order '" + byte_order + "'");
      const std::string ht = el.attribute("header_type", "UInt32");
      if (ht == "UInt32") header_size = 4;
      else if (ht == "UInt64") header_size = 8;
      else fail(lt, "unsupported header_type '" + ht + "' (expected UInt32 or UInt64)");
      const std::string comp = el.attribute("compressor");
      if (!comp.empty() && comp != "vtkZLibDataCompressor")
        fail(lt, "unsupported compressor '" + comp + "' (only vtkZLibDataCompressor)");
      compressed = !comp.empty();
    }
    const std::size_t index = elements.size();
    elements.push_back(el);
    if (!self_closing) open.push_back(index);
    p = q;
    if (el.name == "AppendedData" && !self_closing) {
      appended_encoding = el.attribute("encoding", "raw");
      const std::size_t us = t.find('_', q);
      if (us == std::string_view::npos) fail(lt, "AppendedData without its '_' marker");
      appended = us + 1;
      // The end tag is searched backwards: raw data may hold any byte.
      const std::size_t e = t.rfind("</AppendedData>");
      if (e == std::string_view::npos || e < appended) {
        elements[index].content_end = n;
        open.pop_back();
        break;
      }
      elements[index].content_end = e;
      open.pop_back();
      p = e + std::strlen("</AppendedData>");
    }
  }
  if (!seen_root) fail(0, "not a VTK XML file (no <VTKFile> element)");
}

void Vtk_xml::data_array(const Xml_element& a, std::uint64_t count, std::string& bytes, Scalar_type& type) const {
  const std::string tname = a.attribute("type");
  const std::string name = a.attribute("Name", "(unnamed)");
  if (!parse_scalar_type(tname, type) || tname.empty())
    fail(a.offset, "DataArray '" + name + "': unsupported type '" + tname + "'");
  type.big_endian = byte_order == "BigEndian";
  const std::string format = a.attribute("format", "ascii");
  const std::uint64_t nbytes = count * static_cast<std::uint64_t>(type.size);
  const std::string what = "DataArray '" + name + "'";
  const bool host_little = host_is_little();
  auto to_native = [&](std::string& b) {
    if (type.size > 1 && type.big_endian == host_little) {
      for (std::size_t i = 0; i + type.size <= b.size(); i += static_cast<std::size_t>(type.size))
        for (int l = 0, r = type.size - 1; l < r; ++l, --r) std::swap(b[i + l], b[i + r]);
    }
    type.big_endian = !host_little;
  };
  if (format == "ascii") {
    std::string_view content = text.substr(a.content_begin, a.content_end - a.content_begin);
    const long first_line = line_of_offset(text, a.content_begin);
    Tokenizer ct(file, content);
    if (count > content.size() / 2 + 1)
      fail(a.offset, what + ": " + std::to_string(count) + " values cannot fit in its " +
                         std::to_string(content.size()) + " characters: wrong sizes or truncated data");
    bytes.assign(static_cast<std::size_t>(nbytes), '\0');
    unsigned char* out = reinterpret_cast<unsigned char*>(&bytes[0]);
    for (std::uint64_t i = 0; i < count; ++i) {
      std::string_view t = ct.next_token();
      if (t.empty())
        throw Input_error(file, first_line + ct.last_line() - 1,
                          what + ": only " + std::to_string(i) + " values, " + std::to_string(count) + " expected");
      const long line = first_line + ct.line() - 1;
      if (type.kind == Scalar_type::real) {
        double v;
        if (!parse_real(t, v)) throw Input_error(file, line, what + ": expected a number, found " + quoted(t));
        if (type.size == 4) { float f = static_cast<float>(v); std::memcpy(out + 4 * i, &f, 4); }
        else std::memcpy(out + 8 * i, &v, 8);
      } else {
        std::int64_t v;
        if (!parse_int(t, v)) throw Input_error(file, line, what + ": expected an integer, found " + quoted(t));
        if (type.kind == Scalar_type::sint || v >= 0) {
          const bool fits = type.size == 8 || (type.kind == Scalar_type::sint
                                                   ? (v >= -(std::int64_t(1) << (8 * type.size - 1)) &&
                                                      v < (std::int64_t(1) << (8 * type.size - 1)))
                                                   : v < (std::int64_t(1) << (8 * type.size)));
          if (!fits) throw Input_error(file, line, what + ": value " + std::to_string(v) + " does not fit in " + tname);
        } else {
          throw Input_error(file, line, what + ": negative value " + std::to_string(v) + " in an unsigned array");
        }
        // native little/big: write as native
        std::uint64_t u = static_cast<std::uint64_t>(v);
        if (host_little) std::memcpy(out + type.size * i, &u, static_cast<std::size_t>(type.size));
        else {
          unsigned char b[8];
          std::memcpy(b, &u, 8);
          std::memcpy(out + type.size * i, b + 8 - type.size, static_cast<std::size_t>(type.size));
        }
      }
    }
    if (!ct.at_end())
      throw Input_error(file, first_line + ct.line(), what + ": more than the " + std::to_string(count) +
                                                          " values expected (wrong sizes?)");
    type.big_endian = !host_little;
    return;
  }
  // binary: decoded bytes = [header][data]
  std::string decoded;
  std::size_t data_offset = 0;  // for messages
  if (format == "binary") {
    std::string_view content = text.substr(a.content_begin, a.content_end - a.content_begin);
    if (!base64_decode(content, decoded)) fail(a.content_begin, what + ": invalid base64 data");
    data_offset = a.content_begin;
  } else if (format == "appended") {
    if (appended == std::string::npos) fail(a.offset, what + ": format=\"appended\" but the file has no AppendedData");
    std::int64_t off;
    if (!parse_int(a.attribute("offset"), off) || off < 0) fail(a.offset, what + ": missing or bad offset");
    const std::size_t begin = appended + static_cast<std::size_t>(off);
    const std::size_t end = elements.empty() ? text.size() : text.size();
    if (begin > end) fail(a.offset, what + ": offset " + std::to_string(off) + " is beyond the end of the file");
    data_offset = begin;
    if (appended_encoding == "base64") {
      // up to the next '<' or the end: decode lazily (header first)
      std::size_t stop = text.find('<', begin);
      if (stop == std::string_view::npos) stop = text.size();
      if (!base64_decode(text.substr(begin, stop - begin), decoded)) {
        // pieces of the following arrays may follow without a separator: decode
        // only what this array needs, group by group.
        decoded.clear();
      }
      if (decoded.empty()) fail(begin, what + ": invalid base64 appended data");
    } else if (appended_encoding == "raw") {
      // the raw bytes: header then data (exact length checked below)
      const std::size_t avail = text.size() - begin;
      const std::size_t hs = static_cast<std::size_t>(header_size);
      if (avail < hs) fail(begin, what + ": truncated appended data (no size header)");
      std::uint64_t h0 = header_size == 4 ? load<std::uint32_t>(reinterpret_cast<const unsigned char*>(text.data() + begin), byte_order == "BigEndian")
                                          : load<std::uint64_t>(reinterpret_cast<const unsigned char*>(text.data() + begin), byte_order == "BigEndian");
      std::uint64_t need = hs;
      if (compressed) {
        const std::uint64_t nb = h0;
        if (nb > avail / hs) fail(begin, what + ": truncated appended data (block count " + std::to_string(nb) + ")");
        need = (3 + nb) * hs;
        if (need > avail) fail(begin, what + ": truncated appended data (compression header)");
        std::uint64_t total = need;
        for (std::uint64_t b = 0; b < nb; ++b) {
          const unsigned char* hp = reinterpret_cast<const unsigned char*>(text.data() + begin + (3 + b) * hs);
          total += header_size == 4 ? load<std::uint32_t>(hp, byte_order == "BigEndian") : load<std::uint64_t>(hp, byte_order == "BigEndian");
          if (total > avail) fail(begin, what + ": truncated appended data (compressed blocks run past the end of the file)");
        }
        need = total;
      } else {
        if (h0 > avail - hs) fail(begin, what + ": truncated appended data: " + std::to_string(h0) + " bytes announced, " +
                                             std::to_string(avail - hs) + " follow");
        need = hs + h0;
      }
      decoded.assign(text.data() + begin, static_cast<std::size_t>(need));
    } else {
      fail(a.offset, "unsupported AppendedData encoding '" + appended_encoding + "'");
    }
  } else {
    fail(a.offset, what + ": unsupported format '" + format + "' (expected ascii, binary or appended)");
  }
  const bool be = byte_order == "BigEndian";
  const std::size_t hs = static_cast<std::size_t>(header_size);
  auto header = [&](std::size_t i) -> std::uint64_t {
    if ((i + 1) * hs > decoded.size()) fail(data_offset, what + ": truncated data (header)");
    const unsigned char* hp = reinterpret_cast<const unsigned char*>(decoded.data() + i * hs);
    return header_size == 4 ? load<std::uint32_t>(hp, be) : load<std::uint64_t>(hp, be);
  };
  if (!compressed) {
    const std::uint64_t n = header(0);
    if (n != nbytes)
      fail(data_offset, what + ": holds " + std::to_string(n) + " bytes, " + std::to_string(nbytes) + " expected (" +
                            std::to_string(count) + " values of " + tname + "): wrong sizes");
    if (decoded.size() - hs < nbytes)
      fail(data_offset, what + ": truncated data: " + std::to_string(decoded.size() - hs) + " of " +
                            std::to_string(nbytes) + " bytes");
    bytes.assign(decoded.data() + hs, static_cast<std::size_t>(nbytes));
  } else {
    const std::uint64_t nb = header(0), bs = header(1), last = header(2);
    if (nb > decoded.size() / hs) fail(data_offset, what + ": truncated data (" + std::to_string(nb) + " blocks announced)");
    const std::uint64_t total = nb == 0 ? 0 : (nb - 1) * bs + (last == 0 ? bs : last);
    if (total != nbytes)
      fail(data_offset, what + ": uncompressed size " + std::to_string(total) + " bytes, " + std::to_string(nbytes) +
                            " expected (" + std::to_string(count) + " values of " + tname + "): wrong sizes");
    bytes.clear();
    bytes.reserve(static_cast<std::size_t>(nbytes));
    std::size_t pos = (3 + static_cast<std::size_t>(nb)) * hs;
    std::string block;
    for (std::uint64_t b = 0; b < nb; ++b) {
      const std::uint64_t csize = header(3 + static_cast<std::size_t>(b));
      const std::uint64_t usize = b + 1 == nb ? (last == 0 ? bs : last) : bs;
      if (pos + csize > decoded.size())
        fail(data_offset, what + ": truncated compressed data (block " + std::to_string(b) + ")");
      try {
        inflate_exactly(file, reinterpret_cast<const unsigned char*>(decoded.data() + pos), static_cast<std::size_t>(csize),
                        static_cast<std::size_t>(usize), block, false, what.c_str());
      } catch (const Input_error& e) {
        fail(data_offset, std::string(e.what()).substr(file.size() + 2));
      }
      bytes += block;
      pos += static_cast<std::size_t>(csize);
    }
  }
  to_native(bytes);
}

} // namespace internal
} // namespace hexflow
