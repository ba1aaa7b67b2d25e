// hexflow stats MESH [--json]: the paper's quality tables.

#include "cli.h"

#include <hexflow/statistics.h>

#include <iostream>

namespace hexflow {
namespace cli {

namespace {

int run_stats(int argc, char** argv) {
  std::vector<std::string> flags = load_flag_options();
  flags.push_back("--json");
  Arguments args(argc, argv, 2, load_valued_options(), flags);
  if (args.positional().size() > 1) throw Usage_error("stats takes one mesh file");
  std::unique_ptr<Loaded_mesh> m = args.positional().empty()
                                       ? load_arrays(embedded_default(), embedded_default_name(), args)
                                       : load_mesh(args.positional()[0], args);
  for (const auto& w : m->warnings) std::cerr << "warning: " << w << "\n";
  const Mesh_statistics s = compute_statistics(m->data, m->boundary);
  if (args.has("--json")) {
    std::cout << to_json(s) << "\n";
  } else {
    std::cout << m->name << "\n" << to_text(s);
  }
  return exit_ok;
}

const Register registered({"stats", run_stats,
    "  stats [MESH] [--json]            quality tables of the paper (hexes: Table 3, boundary quads:\n"
    "                                   Table 2), per material; without MESH: the embedded default\n",
    10});

} // namespace
} // namespace cli
} // namespace hexflow
