// hexflow generate KIND -o OUT: the project's test meshes.

#include "cli.h"

#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/generators.h>

#include <iostream>

namespace hexflow {
namespace cli {

namespace {

int run_generate(int argc, char** argv) {
  Arguments args(argc, argv, 2, {"-o", "--n", "--grains", "--seed", "--perturb", "--radius", "--noise", "--max-move", "--material-array",
                                      "--gmsh-version"}, {"--binary", "--void"});
  if (args.positional().size() != 1)
    throw Usage_error("generate takes one kind: cube (Fig. 1, 8 materials), voronoi, snapped, spheres");
  if (!args.has("-o")) throw Usage_error("generate needs an output file: -o OUT");
  const std::string kind = args.positional()[0];
  const long n = args.integer("--n", kind == "voronoi" ? 20 : kind == "snapped" ? 31 : 8);
  if (n < 1 || n > 2000) throw Usage_error("--n must be between 1 and 2000");
  Hex_mesh_data m;
  if (kind == "cube") {
    if (n % 2 != 0) throw Usage_error("cube: --n must be even");
    m = make_eight_material_cube(n);
  } else if (kind == "voronoi") {
    const long g = args.integer("--grains", 10);
    if (g < 1) throw Usage_error("--grains must be >= 1");
    m = make_voronoi_polycrystal(n, static_cast<int>(g), args.seed("--seed", 1));
  } else if (kind == "snapped") {
    // The input of `hexflow demo` at any size (make_snapped_polycrystal).
    const long g = args.integer("--grains", 52);
    if (g < 1) throw Usage_error("--grains must be >= 1");
    const double noise = args.number("--noise", 0.05), max_move = args.number("--max-move", 0.75);
    if (!(noise >= 0)) throw Usage_error("--noise must be >= 0");
    if (!(max_move >= 0)) throw Usage_error("--max-move must be >= 0");
    m = make_snapped_polycrystal(n, static_cast<int>(g), args.seed("--seed", 1), noise, max_move);
  } else if (kind == "spheres") {
    const double r = args.number("--radius", 0.35 * static_cast<double>(n));
    m = make_nested_spheres(n, {r}, args.has("--void"));
  } else {
    throw Usage_error("unknown kind '" + kind + "' (cube, voronoi, snapped, spheres)");
  }
  const double a = args.number("--perturb", 0);
  if (a < 0) throw Usage_error("--perturb must be >= 0");
  if (a > 0) perturb_vertices(m, a, args.seed("--seed", 1) + 1000);
  const IO_report r = write_hex_mesh(args.value("-o"), m, write_options(args));
  if (!r.ok()) throw Bad_input(r.message);
  std::cout << kind << ": " << m.hexes.size() << " hexes, " << m.points.size() << " vertices -> " << args.value("-o")
            << "\n";
  return exit_ok;
}

const Register registered({"generate", run_generate,
    "  generate KIND -o OUT             test meshes: cube (the paper's Fig. 1, --n N even),\n"
    "                                   voronoi (--n N --grains G --seed S), snapped (the demo's input:\n"
    "                                   voronoi with the interface vertices snapped onto the grain\n"
    "                                   boundaries, --noise E (0.05) --max-move M (0.75) edge lengths;\n"
    "                                   default --n 31 --grains 52), spheres (--n N --radius R\n"
    "                                   [--void]); --perturb A moves vertices by up to A [--binary]\n",
    90});

} // namespace
} // namespace cli
} // namespace hexflow
