// read_hex_mesh() and write_hex_mesh(): the format is chosen by extension;
// the file is read whole into memory and handed to the format's reader.

#include <hexflow/IO/internal/ecosystem.h>
#include <hexflow/IO/internal/formats.h>
#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>

namespace hexflow {
namespace {

enum class Format { unknown, vtk, mesh, msh, inp, vtu, exodus };

Format format_of(const std::string& filename, std::string& extension) {
  const std::size_t slash = filename.find_last_of("/\\");
  const std::size_t dot = filename.find_last_of('.');
  extension.clear();
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return Format::unknown;
  extension = filename.substr(dot);
  if (internal::iequals(extension, ".vtk")) return Format::vtk;
  if (internal::iequals(extension, ".mesh")) return Format::mesh;
  if (internal::iequals(extension, ".msh")) return Format::msh;
  if (internal::iequals(extension, ".inp")) return Format::inp;
  if (internal::iequals(extension, ".vtu")) return Format::vtu;
  if (internal::iequals(extension, ".e") || internal::iequals(extension, ".exo") || internal::iequals(extension, ".ex2"))
    return Format::exodus;
  return Format::unknown;
}

IO_report unknown_extension(const std::string& filename, const std::string& extension) {
  IO_report r;
  r.status = Status::invalid_input;
  r.file = filename;
  r.message = filename + ": unknown file extension " +
              (extension.empty() ? std::string("(none)") : "'" + extension + "'") +
              " (expected .vtk, .vtu, .mesh, .msh, .inp, .e or .exo)";
  return r;
}

} // namespace

namespace internal {
/// Reads the whole file; false (with `error` set) when it cannot be opened or read.
bool read_whole_file(const std::string& filename, std::string& content, std::string& error) {
  errno = 0;
  std::FILE* f = std::fopen(filename.c_str(), "rb");
  if (f == nullptr) {
    error = "cannot open file" + (errno ? std::string(": ") + std::strerror(errno) : std::string());
    return false;
  }
  content.clear();
  char chunk[1 << 16];
  bool ok = true;
  // Grow by the file's size when it is known (one allocation), else by chunks.
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) content.reserve(static_cast<std::size_t>(size));
    std::rewind(f);
  }
  for (;;) {
    const std::size_t n = std::fread(chunk, 1, sizeof chunk, f);
    content.append(chunk, n);
    if (n < sizeof chunk) {
      if (std::ferror(f)) ok = false;
      break;
    }
  }
  if (!ok) error = "cannot read file" + (errno ? std::string(": ") + std::strerror(errno) : std::string());
  std::fclose(f);
  return ok;
}
} // namespace internal

namespace {
using internal::read_whole_file;

/// A `.mesh` file is MFEM when its first token (after `#` comments) is "MFEM".
bool is_mfem(const std::string& content) {
  internal::Tokenizer tok(std::string(), content, '#');
  return tok.peek() == "MFEM";
}

} // namespace

IO_report read_hex_mesh(const std::string& filename, Hex_mesh_data& mesh, const IO_options& options) {
  mesh.clear();
  std::string extension;
  const Format format = format_of(filename, extension);
  if (format == Format::unknown) return unknown_extension(filename, extension);

  if (format == Format::exodus) {
    IO_report r;
    try {
      r = internal::read_exodus(filename, mesh);
    } catch (const std::bad_alloc&) {
      mesh.clear();
      r.status = Status::io_error;
      r.file = filename;
      r.message = filename + ": out of memory while reading";
    }
    if (r.ok() && mesh.hexes.empty()) r.warnings.push_back("no hexahedron in " + filename);
    return r;
  }
  IO_report report;
  report.file = filename;
  std::string content, error;
  if (!read_whole_file(filename, content, error)) {
    report.status = Status::io_error;
    report.message = filename + ": " + error;
    return report;
  }
  try {
    Hex_mesh_data result;
    switch (format) {
      case Format::vtk: {
        internal::Tokenizer tok(filename, content);
        internal::read_vtk(tok, options, result, report.warnings);
        break;
      }
      case Format::mesh: {
        internal::Tokenizer tok(filename, content, '#');
        if (is_mfem(content))
          internal::read_mfem(tok, result, report.warnings);
        else
          internal::read_medit(tok, result, report.warnings);
        break;
      }
      case Format::msh: {
        internal::Tokenizer tok(filename, content);
        internal::read_gmsh(tok, result, report.warnings);
        break;
      }
      case Format::inp: {
        internal::Tokenizer tok(filename, content);
        internal::read_abaqus(tok, result, report.warnings);
        break;
      }
      case Format::vtu: internal::read_vtu(filename, content, options, result, report.warnings); break;
      case Format::exodus:
      case Format::unknown: break;
    }
    if (result.hexes.empty()) report.warnings.push_back("no hexahedron in " + filename);
    mesh = std::move(result);
  } catch (const Input_error& e) {
    report.status = Status::invalid_input;
    report.message = e.what();
    report.line = e.line();
  } catch (const std::bad_alloc&) {
    report.status = Status::io_error;
    report.message = filename + ": out of memory while reading";
  } catch (const std::exception& e) {
    report.status = Status::invalid_input;
    report.message = filename + ": " + e.what();
  }
  return report;
}

IO_report write_hex_mesh(const std::string& filename, const Hex_mesh_data& mesh, const IO_options& options) {
  std::string extension;
  const Format format = format_of(filename, extension);
  if (format == Format::unknown) return unknown_extension(filename, extension);
  if (format == Format::msh && options.gmsh_version != 22 && options.gmsh_version != 41) {
    IO_report r;
    r.status = Status::invalid_input;
    r.file = filename;
    r.message = filename + ": unsupported Gmsh version " + std::to_string(options.gmsh_version) +
                " (expected 22 or 41)";
    return r;
  }
  try {
    internal::check_mesh_for_writing(mesh);
    if (format == Format::msh) internal::check_gmsh_writable(mesh);
    if (format == Format::vtk && options.binary && mesh.points.size() > static_cast<std::size_t>(INT32_MAX))
      throw Input_error("too many vertices for VTK legacy BINARY (32-bit cell indices)");
  } catch (const Input_error& e) {
    IO_report r;
    r.status = Status::invalid_input;
    r.file = filename;
    r.message = filename + ": " + e.what();
    return r;
  }
  if (format == Format::exodus) {
    try {
      return internal::write_exodus(filename, mesh);
    } catch (const std::bad_alloc&) {
      IO_report r;
      r.status = Status::io_error;
      r.file = filename;
      r.message = filename + ": out of memory while writing";
      return r;
    }
  }
  return internal::write_atomically(filename, [&](internal::Output& out) {
    switch (format) {
      case Format::vtk: internal::write_vtk(out, mesh, options); break;
      case Format::mesh: internal::write_medit(out, mesh); break;
      case Format::msh: internal::write_gmsh(out, mesh, options); break;
      case Format::inp: internal::write_abaqus(out, mesh); break;
      case Format::vtu: internal::write_vtu(out, mesh, options); break;
      case Format::exodus:
      case Format::unknown: break;
    }
  });
}

} // namespace hexflow
