// hexflow: quality improvement of segmented hexahedral meshes (command line).

#include "cli.h"

#include <cstring>
#include <exception>
#include <iostream>
#include <new>

namespace {

const char* usage =
    "usage: hexflow COMMAND [ARGS]\n"
    "\n"
    "commands:\n"
    "  stats [MESH] [--json]            quality tables of the paper (hexes: Table 3, boundary quads:\n"
    "                                   Table 2), per material; without MESH: the embedded default\n"
    "  boundary [MESH] -o OUT.vtk       the boundary split into patches, curves and fixed vertices,\n"
    "                                   as a VTK file for ParaView [--binary]\n"
    "  generate KIND -o OUT             test meshes: cube (the paper's Fig. 1, --n N even),\n"
    "                                   voronoi (--n N --grains G --seed S), spheres (--n N --radius R\n"
    "                                   [--void]); --perturb A moves vertices by up to A [--binary]\n"
    "\n"
    "options of stats and boundary:\n"
    "  --material-array NAME   VTK cell-data array holding the material (default: material)\n"
    "  --feature-angle DEG     also split the outer skin where quads meet at more than DEG (default: off)\n"
    "  --no-box-sides          do not give each side of the bounding box its own patch\n"
    "  --reorient              reorient hexes whose 8 corners are all negative instead of refusing them\n"
    "\n"
    "formats (by extension): .vtk (legacy, ASCII/BINARY), .mesh (MEDIT; MFEM read), .msh (Gmsh 2.2/4.1)\n"
    "exit codes: 0 ok, 1 bad input, 2 usage error\n";

} // namespace

int main(int argc, char** argv) {
  using namespace hexflow::cli;
  if (argc < 2) { std::cerr << usage; return exit_usage; }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") { std::cout << usage; return exit_ok; }
  if (cmd == "--version") { std::cout << "hexflow 0.1.0\n"; return exit_ok; }
  try {
    if (cmd == "stats") return run_stats(argc, argv);
    if (cmd == "boundary") return run_boundary(argc, argv);
    if (cmd == "generate") return run_generate(argc, argv);
    std::cerr << "hexflow: unknown command '" << cmd << "'\n\n" << usage;
    return exit_usage;
  } catch (const Usage_error& e) {
    std::cerr << "hexflow " << cmd << ": " << e.what() << "\n(see hexflow --help)\n";
    return exit_usage;
  } catch (const Bad_input& e) {
    std::cerr << "hexflow " << cmd << ": error: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const std::bad_alloc&) {
    std::cerr << "hexflow " << cmd << ": error: out of memory\n";
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "hexflow " << cmd << ": error: " << e.what() << "\n";
    return exit_bad_input;
  }
}
