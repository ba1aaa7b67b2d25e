#ifndef HEXFLOW_IO_INTERNAL_ECOSYSTEM_H
#define HEXFLOW_IO_INTERNAL_ECOSYSTEM_H

/// \file IO/internal/ecosystem.h
/// Shared pieces of the segmentation readers and of the simulation-ecosystem
/// mesh formats (Abaqus .inp, VTK XML .vtu, Exodus II): binary scalar types,
/// base64, zlib, and a minimal XML scanner for VTK XML files.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/IO/internal/Output.h>
#include <hexflow/IO/internal/Tokenizer.h>
#include <hexflow/IO/read_hex_mesh.h>

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace hexflow {
namespace internal {

/// A binary scalar type.
struct Scalar_type {
  enum Kind { sint, uint, real } kind = uint;
  int size = 1;             ///< bytes: 1, 2, 4, 8
  bool big_endian = false;
  std::string name() const;  ///< "int16", "uint8be", "float32", ...
};

/// Parses "uint8", "Int16", "UInt64", "int32be", "unsigned short", NumPy
/// descrs ("<u2", ">i4", "|u1", "|b1"), NRRD names ("uchar", "short",
/// "unsigned int", "int64", "float") and VTK XML names ("Int64", "Float32").
/// False when the name is none of them.
bool parse_scalar_type(std::string_view name, Scalar_type& type);

/// Reads value `index` of `data` as an integer (reals must be integral: false otherwise).
bool scalar_to_int64(const unsigned char* data, std::size_t index, const Scalar_type& t, std::int64_t& v);
double scalar_to_double(const unsigned char* data, std::size_t index, const Scalar_type& t);

/// Converts `count` values of `data` to int labels; a value outside the int
/// range (or a non-integral real) throws Input_error(file, 0, message with
/// the voxel index and the byte offset `base_offset` + its position).
void decode_labels(const unsigned char* data, std::size_t count, const Scalar_type& t, std::vector<int>& out,
                   const std::string& file, std::uint64_t base_offset, const char* what = "voxel");

/// `a * b * c` checked against `limit`; false when it exceeds it (or overflows).
bool checked_product(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t limit, std::uint64_t& n);

/// Base64 decoding (blanks ignored; '=' padding may end any 4-character
/// group, so separately encoded pieces can be concatenated). False on a bad
/// character.
bool base64_decode(std::string_view text, std::string& out);
void base64_encode(const unsigned char* data, std::size_t n, std::string& out);

/// zlib/gzip inflation of `in` into exactly `expected` bytes (`gzip`: auto
/// detect gzip or zlib header). Throws Input_error(file, 0, ...) when the
/// stream is corrupt, shorter (truncated) or longer than expected.
void inflate_exactly(const std::string& file, const unsigned char* in, std::size_t n, std::size_t expected,
                     std::string& out, bool gzip, const char* what);

/// Reads the whole file (read_write.cpp); false with `error` set on failure.
bool read_whole_file(const std::string& filename, std::string& content, std::string& error);

/// The line (1-based) of byte `offset` of `text`.
long line_of_offset(std::string_view text, std::size_t offset);

// --- a minimal XML scanner for VTK XML files ---------------------------------

struct Xml_element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::size_t offset = 0;        ///< of the '<'
  std::size_t content_begin = 0; ///< after the start tag's '>'
  std::size_t content_end = 0;   ///< before the end tag (== content_begin for <x/>)
  int depth = 0;
  std::string attribute(const std::string& key, const std::string& fallback = std::string()) const {
    auto it = attributes.find(key);
    return it == attributes.end() ? fallback : it->second;
  }
  bool has(const std::string& key) const { return attributes.count(key) > 0; }
};

/// A VTK XML file scanned into its elements (in document order). The
/// `<AppendedData>` content is not scanned: `appended` is the offset just
/// after its '_' marker (npos when absent) and `appended_encoding` its encoding.
struct Vtk_xml {
  std::string file;
  std::string_view text;
  std::vector<Xml_element> elements;
  std::size_t appended = std::string::npos;
  std::string appended_encoding;
  std::string byte_order = "LittleEndian";
  int header_size = 4;  ///< UInt32 or UInt64
  bool compressed = false;

  void parse(const std::string& file, std::string_view text);
  [[noreturn]] void fail(std::size_t offset, const std::string& message) const;
  /// The first element named `name` after index `from` (and before `until`,
  /// -1: the end); -1 when none.
  long find(const std::string& name, long from = 0, long until = -1) const;
  /// Decodes the values of a DataArray (ascii, binary, appended) into
  /// `bytes` (native byte order) as type `type`, `count` values expected.
  /// Throws Input_error with the file and line of the DataArray.
  void data_array(const Xml_element& array, std::uint64_t count, std::string& bytes, Scalar_type& type) const;
};

// --- the ecosystem mesh formats ----------------------------------------------
void read_abaqus(Tokenizer& tok, Hex_mesh_data& mesh, std::vector<std::string>& warnings);
void write_abaqus(Output& out, const Hex_mesh_data& mesh);
void read_vtu(const std::string& file, std::string_view text, const IO_options& options, Hex_mesh_data& mesh,
              std::vector<std::string>& warnings);
void write_vtu(Output& out, const Hex_mesh_data& mesh, const IO_options& options);
/// Exodus II goes through the library's own file access: read and write by name.
IO_report read_exodus(const std::string& file, Hex_mesh_data& mesh);
IO_report write_exodus(const std::string& file, const Hex_mesh_data& mesh);

} // namespace internal
} // namespace hexflow

#endif
