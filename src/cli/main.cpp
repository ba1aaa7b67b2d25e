// hexflow: quality improvement of segmented hexahedral meshes (command line).

#include "cli.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>

namespace {

void print_usage(std::ostream& out) {
  using namespace hexflow::cli;
  std::vector<Command> cs = commands();
  std::sort(cs.begin(), cs.end(), [](const Command& a, const Command& b) { return a.order < b.order; });
  out << "usage: hexflow COMMAND [ARGS]\n\ncommands:\n";
  for (const Command& c : cs) out << c.usage;
  out << "\n"
         "options of the commands that read a mesh:\n"
         "  --material-array NAME   VTK cell-data array holding the material (default: material)\n"
         "  --feature-angle DEG     also split the outer skin where quads meet at more than DEG (default: off)\n"
         "  --no-box-sides          do not give each side of the bounding box its own patch\n"
         "  --reorient              reorient hexes whose 8 corners are all negative instead of refusing them\n"
         "\n"
         "options of the commands that write a mesh:\n"
         "  --binary                VTK legacy BINARY instead of ASCII\n"
         "  --material-array NAME   VTK/VTU cell-data array for the material (default: material)\n"
         "  --gmsh-version 22|41    .msh as MSH 2.2 or 4.1 (default: 41)\n"
         "\n"
         "mesh formats (by extension, read and write): .vtk (legacy, ASCII/BINARY), .vtu (VTK XML),\n"
         "  .mesh (MEDIT; MFEM read only), .msh (Gmsh 2.2/4.1 ASCII), .inp (Abaqus), .e/.exo/.ex2 (Exodus II, when built with libexodusii)\n"
         "segmentations (mesh, improve): .npy, .spn, .raw, .nrrd/.nhdr, .vti, .tesr\n"
         "exit codes: 0 ok, 1 bad input, 2 usage error, 3 quality target not reached (improve, optimize)\n";
}

} // namespace

int main(int argc, char** argv) {
  using namespace hexflow::cli;
  if (argc < 2) { print_usage(std::cerr); return exit_usage; }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") { print_usage(std::cout); return exit_ok; }
  if (cmd == "--version") { std::cout << "hexflow 0.1.0\n"; return exit_ok; }
  try {
    for (const Command& c : commands())
      if (cmd == c.name) return c.run(argc, argv);
    std::cerr << "hexflow: unknown command '" << cmd << "'\n\n";
    print_usage(std::cerr);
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
