// VTK legacy writers (version 4.2 layout, ASCII or BINARY big-endian): the
// hex mesh of write_hex_mesh() and the mixed cells of write_vtk_cells().

#include <hexflow/IO/internal/formats.h>
#include <hexflow/IO/write_vtk_cells.h>

#include <cmath>

namespace hexflow {
namespace internal {
namespace {

/// A named data array, either int or real.
struct Array_view {
  const std::string* name;
  const int* ints;
  const double* reals;
};

struct Hex_cells {
  const Hex_mesh_data& mesh;
  std::size_t count() const { return mesh.hexes.size(); }
  std::size_t size(std::size_t) const { return 8; }
  Index vertex(std::size_t c, std::size_t j) const { return mesh.hexes[c][j]; }
  int type(std::size_t) const { return 12; }
};

struct Mixed_cells {
  const Vtk_cells& cells;
  std::size_t count() const { return cells.cell_types.size(); }
  std::size_t size(std::size_t c) const {
    return static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]);
  }
  Index vertex(std::size_t c, std::size_t j) const {
    return cells.connectivity[static_cast<std::size_t>(cells.offsets[c]) + j];
  }
  int type(std::size_t c) const { return cells.cell_types[c]; }
};

void write_arrays(Output& out, bool binary, const char* section, std::size_t n,
                  const std::vector<Array_view>& arrays) {
  if (arrays.empty()) return;
  out.text(section);
  out.put(' ');
  out.integer(static_cast<std::int64_t>(n));
  out.put('\n');
  for (const Array_view& a : arrays) {
    out.text("SCALARS ");
    out.text(vtk_encode_name(*a.name));
    out.text(a.ints ? " int 1\nLOOKUP_TABLE default\n" : " double 1\nLOOKUP_TABLE default\n");
    for (std::size_t i = 0; i < n; ++i) {
      if (binary) {
        if (a.ints)
          out.big_endian<std::int32_t>(a.ints[i]);
        else
          out.big_endian<double>(a.reals[i]);
      } else {
        if (a.ints)
          out.integer(a.ints[i]);
        else
          out.real(a.reals[i]);
        out.put('\n');
      }
    }
    if (binary) out.put('\n');
  }
}

template <class Cells>
void write_unstructured_grid(Output& out, bool binary, const std::vector<Point_3d>& points,
                             const Cells& cells, const std::vector<Array_view>& cell_arrays,
                             const std::vector<Array_view>& point_arrays) {
  out.text("# vtk DataFile Version 4.2\nhexflow\n");
  out.text(binary ? "BINARY\n" : "ASCII\n");
  out.text("DATASET UNSTRUCTURED_GRID\nPOINTS ");
  out.integer(static_cast<std::int64_t>(points.size()));
  out.text(" double\n");
  for (const Point_3d& p : points) {
    if (binary) {
      for (double x : p) out.big_endian<double>(x);
    } else {
      out.real(p[0]);
      out.put(' ');
      out.real(p[1]);
      out.put(' ');
      out.real(p[2]);
      out.put('\n');
    }
  }
  if (binary) out.put('\n');

  const std::size_t nc = cells.count();
  std::size_t size = 0;
  for (std::size_t c = 0; c < nc; ++c) size += 1 + cells.size(c);
  out.text("CELLS ");
  out.integer(static_cast<std::int64_t>(nc));
  out.put(' ');
  out.integer(static_cast<std::int64_t>(size));
  out.put('\n');
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t k = cells.size(c);
    if (binary) {
      out.big_endian<std::int32_t>(static_cast<std::int32_t>(k));
      for (std::size_t j = 0; j < k; ++j)
        out.big_endian<std::int32_t>(static_cast<std::int32_t>(cells.vertex(c, j)));
    } else {
      out.integer(static_cast<std::int64_t>(k));
      for (std::size_t j = 0; j < k; ++j) {
        out.put(' ');
        out.integer(cells.vertex(c, j));
      }
      out.put('\n');
    }
  }
  if (binary) out.put('\n');

  out.text("CELL_TYPES ");
  out.integer(static_cast<std::int64_t>(nc));
  out.put('\n');
  for (std::size_t c = 0; c < nc; ++c) {
    if (binary) {
      out.big_endian<std::int32_t>(cells.type(c));
    } else {
      out.integer(cells.type(c));
      out.put('\n');
    }
  }
  if (binary) out.put('\n');
  write_arrays(out, binary, "CELL_DATA", nc, cell_arrays);
  write_arrays(out, binary, "POINT_DATA", points.size(), point_arrays);
}

void check_vtk_cells(const Vtk_cells& cells, bool binary) {
  const std::size_t nc = cells.cell_types.size();
  const std::size_t np = cells.points.size();
  if (!(cells.offsets.size() == nc + 1 || (nc == 0 && cells.offsets.empty())))
    throw Input_error("offsets has " + std::to_string(cells.offsets.size()) + " entries for " +
                      std::to_string(nc) + " cells (expected cells + 1)");
  if (nc > 0) {
    if (cells.offsets.front() != 0) throw Input_error("offsets must start with 0");
    for (std::size_t c = 0; c < nc; ++c)
      if (cells.offsets[c + 1] < cells.offsets[c])
        throw Input_error("cell " + std::to_string(c) + ": offsets decrease");
    if (cells.offsets.back() != static_cast<Index>(cells.connectivity.size()))
      throw Input_error("the last offset " + std::to_string(cells.offsets.back()) + " differs from the " +
                        std::to_string(cells.connectivity.size()) + " connectivity entries");
  } else if (!cells.connectivity.empty()) {
    throw Input_error("connectivity without cells");
  }
  for (std::size_t c = 0; c < nc; ++c)
    for (Index j = cells.offsets[c]; j < cells.offsets[c + 1]; ++j) {
      const Index v = cells.connectivity[static_cast<std::size_t>(j)];
      if (v < 0 || static_cast<std::size_t>(v) >= np)
        throw Input_error("cell " + std::to_string(c) + ": vertex index " + std::to_string(v) +
                          " out of range [0, " + std::to_string(np) + ")");
    }
  if (binary && (np > static_cast<std::size_t>(INT32_MAX) ||
                 cells.connectivity.size() + nc > static_cast<std::size_t>(INT32_MAX)))
    throw Input_error("too many points or cells for VTK legacy BINARY (32-bit cell indices)");
  for (std::size_t p = 0; p < np; ++p)
    for (double x : cells.points[p])
      if (!std::isfinite(x)) throw Input_error("vertex " + std::to_string(p) + ": coordinate is not finite");
  auto check = [](const auto& arrays, std::size_t n, const char* kind) {
    for (const auto& [name, values] : arrays) {
      if (values.size() != n)
        throw Input_error(std::string(kind) + " array '" + name + "' has " + std::to_string(values.size()) +
                          " values for " + std::to_string(n) + (kind[0] == 'c' ? " cells" : " points"));
      if (name.empty()) throw Input_error(std::string(kind) + " array with an empty name");
    }
  };
  check(cells.cell_int_data, nc, "cell");
  check(cells.cell_real_data, nc, "cell");
  check(cells.point_int_data, np, "point");
  check(cells.point_real_data, np, "point");
}

template <class Int_arrays, class Real_arrays>
std::vector<Array_view> views(const Int_arrays& ints, const Real_arrays& reals) {
  std::vector<Array_view> r;
  for (const auto& [name, values] : ints) r.push_back({&name, values.data(), nullptr});
  for (const auto& [name, values] : reals) r.push_back({&name, nullptr, values.data()});
  return r;
}

} // namespace

void write_vtk(Output& out, const Hex_mesh_data& mesh, const IO_options& options) {
  const std::string& name = options.material_array.empty() ? std::string("material") : options.material_array;
  write_unstructured_grid(out, options.binary, mesh.points, Hex_cells{mesh},
                          {Array_view{&name, mesh.materials.data(), nullptr}}, {});
}

} // namespace internal

IO_report write_vtk_cells(const std::string& filename, const Vtk_cells& cells, bool binary) {
  try {
    internal::check_vtk_cells(cells, binary);
  } catch (const Input_error& e) {
    IO_report r;
    r.status = Status::invalid_input;
    r.file = filename;
    r.message = filename + ": " + e.what();
    return r;
  }
  const auto cell_arrays = internal::views(cells.cell_int_data, cells.cell_real_data);
  const auto point_arrays = internal::views(cells.point_int_data, cells.point_real_data);
  return internal::write_atomically(filename, [&](internal::Output& out) {
    internal::write_unstructured_grid(out, binary, cells.points, internal::Mixed_cells{cells}, cell_arrays,
                                      point_arrays);
  });
}

} // namespace hexflow
