// hexflow boundary MESH -o OUT.vtk: the decomposed boundary for ParaView.

#include "cli.h"

#include <hexflow/IO/write_vtk_cells.h>

#include <iostream>

namespace hexflow {
namespace cli {

namespace {

int run_boundary(int argc, char** argv) {
  std::vector<std::string> valued = load_valued_options();
  valued.push_back("-o");
  std::vector<std::string> flags = load_flag_options();
  flags.push_back("--binary");
  Arguments args(argc, argv, 2, valued, flags);
  if (args.positional().size() > 1) throw Usage_error("boundary takes one mesh file");
  if (!args.has("-o")) throw Usage_error("boundary needs an output file: -o OUT.vtk");
  const std::string out = args.value("-o");
  if (out.size() < 4 || out.compare(out.size() - 4, 4, ".vtk") != 0)
    throw Usage_error("boundary writes VTK legacy files: -o must end in .vtk, got '" + out + "'");
  std::unique_ptr<Loaded_mesh> m = args.positional().empty()
                                       ? load_arrays(embedded_default(), embedded_default_name(), args)
                                       : load_mesh(args.positional()[0], args);
  for (const auto& w : m->warnings) std::cerr << "warning: " << w << "\n";
  const Boundary_data& b = m->boundary;

  // Quads (patch id, materials), curve edges as lines (curve id), fixed
  // vertices as vertex cells; vertex class and ids as point data.
  Vtk_cells cells;
  cells.points = m->data.points;
  std::vector<int> patch, curve, material, other, kind;
  for (const Boundary_quad& q : b.quads) {
    cells.add_cell(9, {q.vertices[0], q.vertices[1], q.vertices[2], q.vertices[3]});
    const Patch& p = b.patches[static_cast<std::size_t>(q.patch)];
    patch.push_back(q.patch); curve.push_back(-1); material.push_back(p.material);
    other.push_back(p.other_material); kind.push_back(2);
  }
  for (std::size_t c = 0; c < b.curves.size(); ++c) {
    const Curve& cv = b.curves[c];
    for (std::size_t i = 0; i + 1 < cv.vertices.size(); ++i) {
      cells.add_cell(3, {cv.vertices[i], cv.vertices[i + 1]});
      patch.push_back(-1); curve.push_back(static_cast<int>(c)); material.push_back(-1);
      other.push_back(-1); kind.push_back(1);
    }
  }
  for (std::size_t v = 0; v < b.vertex_class.size(); ++v)
    if (b.vertex_class[v] == Vertex_class::fixed) {
      cells.add_cell(1, {static_cast<Index>(v)});
      patch.push_back(-1); curve.push_back(-1); material.push_back(-1); other.push_back(-1); kind.push_back(0);
    }
  cells.cell_int_data = {{"patch_id", patch}, {"curve_id", curve}, {"material", material},
                         {"other_material", other}, {"cell_dimension", kind}};
  std::vector<int> vclass(b.vertex_class.size());
  for (std::size_t v = 0; v < vclass.size(); ++v) vclass[v] = static_cast<int>(b.vertex_class[v]);
  cells.point_int_data = {{"vertex_class", vclass}, {"vertex_curve", b.vertex_curve}, {"vertex_patch", b.vertex_patch}};
  const IO_report r = write_vtk_cells(args.value("-o"), cells, args.has("--binary"));
  if (!r.ok()) throw Bad_input(r.message);
  std::cout << m->name << ": " << b.quads.size() << " boundary quads in " << b.patches.size() << " patches, "
            << b.curves.size() << " curves, " << b.count(Vertex_class::fixed) << " fixed vertices -> "
            << args.value("-o") << "\n";
  return exit_ok;
}

const Register registered({"boundary", run_boundary,
    "  boundary [MESH] -o OUT.vtk       the boundary split into patches, curves and fixed vertices,\n"
    "                                   as a VTK file for ParaView [--binary]\n",
    20});

} // namespace
} // namespace cli
} // namespace hexflow
