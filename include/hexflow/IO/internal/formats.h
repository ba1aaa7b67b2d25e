#ifndef HEXFLOW_IO_INTERNAL_FORMATS_H
#define HEXFLOW_IO_INTERNAL_FORMATS_H

/// \file IO/internal/formats.h
/// The readers and writers of each format, called by `read_hex_mesh()` and
/// `write_hex_mesh()` (read_write.cpp), and the helpers they share.
/// Readers throw `Input_error` (through the tokenizer) and fill `mesh` only
/// partially on failure: the caller reads into a fresh object.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/IO/internal/Output.h>
#include <hexflow/IO/internal/Tokenizer.h>
#include <hexflow/IO/read_hex_mesh.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace hexflow {
namespace internal {

using Warnings = std::vector<std::string>;

// --- readers (one per format) -----------------------------------------------
void read_vtk(Tokenizer& tok, const IO_options& options, Hex_mesh_data& mesh, Warnings& warnings);
void read_medit(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings);
void read_mfem(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings);
void read_gmsh(Tokenizer& tok, Hex_mesh_data& mesh, Warnings& warnings);

// --- writers (the mesh has been checked by check_mesh_for_writing) ----------
void write_vtk(Output& out, const Hex_mesh_data& mesh, const IO_options& options);
void write_medit(Output& out, const Hex_mesh_data& mesh);
void write_gmsh(Output& out, const Hex_mesh_data& mesh, const IO_options& options);
/// Throws `Input_error` when the materials cannot be stored as Gmsh tags.
void check_gmsh_writable(const Hex_mesh_data& mesh);

// --- shared helpers ---------------------------------------------------------

/// VTK legacy names: blanks, '%' and non-printable bytes as %XX (as VTK does).
std::string vtk_encode_name(std::string_view name);
std::string vtk_decode_name(std::string_view name);

/// Throws `Input_error("hex H: ...")` unless `materials` has one entry per
/// hex, every vertex index is in range and every coordinate is finite.
void check_mesh_for_writing(const Hex_mesh_data& mesh);

/// Fails at the tokenizer's line unless 0 <= v < number_of_vertices.
/// `element` is the element's index (0-based, in the file's order).
void check_vertex_index(const Tokenizer& tok, Index v, std::size_t number_of_vertices, std::int64_t element,
                        const char* element_kind = "element");

/// A material id read as a 64-bit integer, checked to fit in an int.
int to_material(const Tokenizer& tok, std::int64_t value);

/// "skipped 12 lower-dimensional cells (4 of VTK type 3, 8 of VTK type 9)":
/// `counts[type]` cells of each skipped type. Empty when nothing was skipped.
std::string skipped_cells_warning(const std::unordered_map<int, std::int64_t>& counts, const char* type_kind);
/// The same with named kinds, in the given order: "skipped 3 lower-dimensional
/// cells (2 Triangles, 1 Edges)".
std::string skipped_cells_warning(const std::vector<std::pair<std::string, std::int64_t>>& counts);

/// Maps file tags (Gmsh node tags) to 0-based indices: a dense table for the
/// usual contiguous tags, a hash map for sparse ones. Its memory is bounded by
/// the expected count, never by the size of a tag.
class Tag_map {
public:
  explicit Tag_map(std::int64_t expected_count) : dense_limit_(2 * expected_count + 1024) {}
  /// False when `tag` is already present.
  bool insert(std::int64_t tag, Index index);
  /// -1 when absent.
  Index find(std::int64_t tag) const {
    if (tag >= 0 && tag < dense_limit_)
      return tag < static_cast<std::int64_t>(dense_.size()) ? dense_[static_cast<std::size_t>(tag)] : -1;
    auto it = sparse_.find(tag);
    return it == sparse_.end() ? -1 : it->second;
  }

private:
  std::int64_t dense_limit_;
  std::vector<Index> dense_;
  std::unordered_map<std::int64_t, Index> sparse_;
};

/// Reorders `mesh.hexes` and `mesh.materials` by increasing `tags` (one per
/// hex; stable), unless they already increase.
void order_hexes_by_tag(Hex_mesh_data& mesh, const std::vector<std::int64_t>& tags);

} // namespace internal
} // namespace hexflow

#endif
