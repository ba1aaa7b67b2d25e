#include <hexflow/IO/internal/formats.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace hexflow {
namespace internal {

void check_mesh_for_writing(const Hex_mesh_data& mesh) {
  if (mesh.materials.size() != mesh.hexes.size())
    throw Input_error("the mesh has " + std::to_string(mesh.hexes.size()) + " hexes but " +
                      std::to_string(mesh.materials.size()) + " materials");
  const Index n = static_cast<Index>(mesh.points.size());
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    for (Index v : mesh.hexes[h])
      if (v < 0 || v >= n)
        throw Input_error("hex " + std::to_string(h) + ": vertex index " + std::to_string(v) +
                          " out of range [0, " + std::to_string(n) + ")");
  for (std::size_t p = 0; p < mesh.points.size(); ++p)
    for (double x : mesh.points[p])
      if (!std::isfinite(x)) throw Input_error("vertex " + std::to_string(p) + ": coordinate is not finite");
}

void check_vertex_index(const Tokenizer& tok, Index v, std::size_t number_of_vertices, std::int64_t element,
                        const char* element_kind) {
  if (v < 0 || static_cast<std::uint64_t>(v) >= number_of_vertices)
    tok.fail(std::string(element_kind) + " " + std::to_string(element) + ": vertex index " +
             std::to_string(v) + " out of range [0, " + std::to_string(number_of_vertices) + ")");
}

int to_material(const Tokenizer& tok, std::int64_t value) {
  if (value < INT32_MIN || value > INT32_MAX)
    tok.fail("material " + std::to_string(value) + " does not fit in a 32-bit int");
  return static_cast<int>(value);
}

std::string skipped_cells_warning(const std::vector<std::pair<std::string, std::int64_t>>& counts) {
  std::int64_t total = 0;
  std::string detail;
  for (const auto& [kind, n] : counts) {
    if (n == 0) continue;
    total += n;
    if (!detail.empty()) detail += ", ";
    detail += std::to_string(n) + " " + kind;
  }
  if (total == 0) return std::string();
  return "skipped " + std::to_string(total) + " lower-dimensional cell" + (total == 1 ? "" : "s") + " (" +
         detail + ")";
}

std::string skipped_cells_warning(const std::unordered_map<int, std::int64_t>& counts,
                                  const char* type_kind) {
  std::map<int, std::int64_t> sorted(counts.begin(), counts.end());
  std::vector<std::pair<std::string, std::int64_t>> named;
  for (const auto& [type, n] : sorted)
    named.emplace_back("of " + std::string(type_kind) + " " + std::to_string(type), n);
  return skipped_cells_warning(named);
}

bool Tag_map::insert(std::int64_t tag, Index index) {
  if (tag >= 0 && tag < dense_limit_) {
    const std::size_t t = static_cast<std::size_t>(tag);
    if (t >= dense_.size())
      dense_.resize(
          std::max(t + 1, std::min<std::size_t>(2 * dense_.size(), static_cast<std::size_t>(dense_limit_))),
          -1);
    if (dense_[t] != -1) return false;
    dense_[t] = index;
    return true;
  }
  return sparse_.emplace(tag, index).second;
}

void order_hexes_by_tag(Hex_mesh_data& mesh, const std::vector<std::int64_t>& tags) {
  if (std::is_sorted(tags.begin(), tags.end())) return;
  std::vector<std::size_t> order(tags.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return tags[a] < tags[b]; });
  std::vector<Hex> hexes(order.size());
  std::vector<int> materials(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    hexes[i] = mesh.hexes[order[i]];
    materials[i] = mesh.materials[order[i]];
  }
  mesh.hexes.swap(hexes);
  mesh.materials.swap(materials);
}

} // namespace internal
} // namespace hexflow
