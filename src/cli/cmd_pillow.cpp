// hexflow pillow IN -o OUT: remove doublets by pillowing (Algorithm 1).

#include "cli.h"

#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/internal/json_writer.h>
#include <hexflow/pillow.h>
#include <hexflow/pillow_curves.h>

#include <iostream>
#include <sstream>

namespace hexflow {
namespace cli {
namespace {

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') throw Usage_error("--materials expects a comma-separated list of integers");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

int run_pillow(int argc, char** argv) {
  std::vector<std::string> valued = load_valued_options();
  for (const char* o : {"-o", "--offset", "--min-offset-fraction", "--materials", "--report", "--gmsh-version"}) valued.push_back(o);
  std::vector<std::string> flags = load_flag_options();
  for (const char* o : {"--all", "--dry-run", "--exclude-saddles", "--no-split-saddles", "--binary", "--curves"}) flags.push_back(o);
  for (const auto& o : curve_pillowing_valued_options()) valued.push_back(o);
  for (const auto& o : curve_pillowing_flag_options()) flags.push_back(o);
  Arguments args(argc, argv, 2, valued, flags);
  if (args.positional().size() > 1) throw Usage_error("pillow takes one mesh file");
  if (!args.has("-o") && !args.has("--dry-run")) throw Usage_error("pillow needs an output file: -o OUT");
  Pillow_parameters p;
  p.offset = args.number("--offset", p.offset);
  if (!(p.offset > 0 && p.offset <= 0.5)) throw Usage_error("--offset must be in (0, 0.5]");
  p.min_offset_fraction = min_offset_fraction_option(args, p.min_offset_fraction);
  if (args.has("--all")) p.selection = Pillow_selection::all;
  if (args.has("--materials")) { p.selection = Pillow_selection::materials; p.materials = parse_list(args.value("--materials")); }
  p.dry_run = args.has("--dry-run");
  p.exclude_saddles = args.has("--exclude-saddles");
  p.split_fixed_saddles = !args.has("--no-split-saddles");
  p.decomposition.split_box_sides = !args.has("--no-box-sides");
  p.decomposition.feature_angle = args.number("--feature-angle", 0);
  const bool curves = args.has("--curves");
  if (!curves && has_curve_pillowing_options(args))
    throw Usage_error("--min-slide-entry, --small-angle, --flat-angle and --no-off-diagonal-slides need --curves");
  Pillow_curves_parameters cp;
  curve_pillowing_options(args, cp);

  std::unique_ptr<Loaded_mesh> m = args.positional().empty()
                                       ? load_arrays(embedded_default(), embedded_default_name(), args)
                                       : load_mesh(args.positional()[0], args);
  for (const auto& w : m->warnings) std::cerr << "warning: " << w << "\n";
  const Pillow_report r = pillow(m->mesh, m->boundary, p);
  if (!r.ok()) throw Bad_input(m->name + ": " + r.message);
  std::cout << m->name << "\n"
            << "hexes with 2+ faces on one patch: " << r.hex_doublets_before << " -> " << r.hex_doublets_after << "\n"
            << "components pillowed: " << r.components_pillowed << " of " << r.components
            << ", outer-layer quads: " << r.outer_layer_quads << ", excluded hexes: " << r.excluded_hexes
            << ", hexes split at fixed-vertex saddles: " << r.split_hexes << "\n";
  // --curves: curve pillowing after Algorithm 1 (on the pillowed mesh).
  Pillow_curves_report c;
  if (curves) {
    cp.offset = p.offset;
    cp.min_offset_fraction = p.min_offset_fraction;
    cp.dry_run = p.dry_run;
    cp.decomposition = p.decomposition;
    // After a real pillow() `boundary` is the decomposition of the mesh; a
    // dry run left the mesh as it was and decomposed nothing.
    cp.use_given_boundary = !p.dry_run;
    c = pillow_curves(m->mesh, m->boundary, cp);
    if (!c.ok()) throw Bad_input(m->name + ": " + c.message);
    std::cout << "curve pillowing: quads with 2+ edges on curves: " << c.quad_doublets_before << " -> "
              << c.quad_doublets_after << ", hexes with 2+ faces on one patch: " << c.hex_doublets_before << " -> "
              << c.hex_doublets_after << "\n"
              << "patches pillowed: " << c.patches_pillowed << " of " << c.patches << ", sheet quads: " << c.layer_quads
              << ", excluded hexes: " << c.excluded_hexes + c.unassigned_hexes << "\n";
    if (p.dry_run)
      std::cout << "(counted on the input: a dry run inserts nothing, so Algorithm 1's layer is not there)\n";
    else
      std::cout << "curve pillowing: new hexes: " << c.new_hexes << ", new vertices: " << c.new_vertices
                << ", worst new corner (scaled Jacobian): " << c.min_scaled_jacobian_new_hexes
                << ", flat or inverted new corners: " << c.new_nonpositive_corners
                << ", largest material volume change: " << c.max_volume_change << ", time: " << c.seconds << " s\n";
  }
  if (!p.dry_run) {
    std::cout << "new hexes: " << r.new_hexes << ", new vertices: " << r.new_vertices
              << ", worst new corner (scaled Jacobian): " << r.min_scaled_jacobian_new_hexes
              << ", flat or inverted new corners: " << r.new_nonpositive_corners << "\n"
              << "largest material volume change: " << r.max_volume_change << ", time: " << r.seconds << " s\n";
    const IO_options io = write_options(args);
    const IO_report w = write_hex_mesh(args.value("-o"), to_hex_mesh_data(m->mesh), io);
    if (!w.ok()) throw Bad_input(w.message);
    std::cout << "-> " << args.value("-o") << "\n";
  }
  if (args.has("--report")) {
    internal::Json_writer j;
    j.begin_object();
    j.member("input", m->name);
    j.member("status", to_string(r.status));
    j.member("hex_doublets_before", r.hex_doublets_before);
    j.member("hex_doublets_after", r.hex_doublets_after);
    j.member("quad_doublets", curves ? c.quad_doublets_after : r.quad_doublets_after);
    j.member("components", r.components);
    j.member("components_pillowed", r.components_pillowed);
    j.member("outer_layer_quads", r.outer_layer_quads);
    j.member("split_hexes", r.split_hexes);
    j.member("excluded_hexes", r.excluded_hexes);
    j.member("new_hexes", r.new_hexes);
    j.member("new_vertices", r.new_vertices);
    j.member("min_scaled_jacobian_new_hexes", r.min_scaled_jacobian_new_hexes);
    j.member("new_nonpositive_corners", r.new_nonpositive_corners);
    j.member("max_volume_change", r.max_volume_change);
    j.member("seconds", r.seconds);
    if (curves) {
      j.key("curves").begin_object();
      j.member("status", to_string(c.status));
      j.member("quad_doublets_before", c.quad_doublets_before);
      j.member("quad_doublets_after", c.quad_doublets_after);
      j.member("hex_doublets_after", c.hex_doublets_after);
      j.member("patches_pillowed", c.patches_pillowed);
      j.member("layer_quads", c.layer_quads);
      j.member("excluded_hexes", c.excluded_hexes + c.unassigned_hexes);
      j.member("new_hexes", c.new_hexes);
      j.member("new_vertices", c.new_vertices);
      j.member("offset_reductions", c.offset_reductions);
      j.member("min_scaled_jacobian_new_hexes", c.min_scaled_jacobian_new_hexes);
      j.member("new_nonpositive_corners", c.new_nonpositive_corners);
      j.member("max_volume_change", c.max_volume_change);
      j.member("seconds", c.seconds);
      j.end_object();
    }
    j.end_object();
    write_text_file(args.value("--report"), j.str() + "\n");
  }
  return exit_ok;
}

const Register registered({"pillow", run_pillow,
    "  pillow [MESH] -o OUT              insert a layer inside the components with doublets (hexes with 2+\n"
    "                                   faces on one patch; Algorithm 1): [--all | --materials 1,2]\n"
    "                                   [--offset 0.25] [--min-offset-fraction 0.125] (floor of the halved\n"
    "                                   offsets, 0: none) [--exclude-saddles] [--no-split-saddles]\n"
    "                                   [--dry-run] [--report r.json];\n"
    "                                   --curves then also pillows along the curves of the patches with quad\n"
    "                                   doublets (boundary quads with 2+ curve edges; pillow_curves):\n"
    "                                   [--min-slide-entry 0.01] [--small-angle 60] [--flat-angle 170]\n"
    "                                   [--no-off-diagonal-slides]\n",
    30});

} // namespace
} // namespace cli
} // namespace hexflow
