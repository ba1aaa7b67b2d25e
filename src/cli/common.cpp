#include "cli.h"

#include <hexflow/IO/internal/Output.h>
#include <hexflow/generators.h>

#include <cerrno>
#include <cstdlib>
#include <limits>

namespace hexflow {
namespace cli {

Arguments::Arguments(int argc, char** argv, int first, const std::vector<std::string>& valued,
                     const std::vector<std::string>& flags) {
  auto is = [](const std::vector<std::string>& list, const std::string& s) {
    for (const auto& x : list) if (x == s) return true;
    return false;
  };
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      if (is(valued, a)) {
        if (i + 1 >= argc) throw Usage_error("option " + a + " needs a value");
        values_[a] = argv[++i];
      } else if (is(flags, a)) {
        values_[a] = "";
      } else {
        throw Usage_error("unknown option " + a);
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Arguments::value(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Arguments::number(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  const std::string& s = values_.at(name);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw Usage_error("option " + name + " expects a number, got '" + s + "'");
  return v;
}

namespace {
/// The whole of `s` as a decimal long: false when it is not one; `in_range`
/// false when it overflows a long.
bool parse_long(const std::string& s, long& v, bool& in_range) {
  char* end = nullptr;
  errno = 0;
  v = std::strtol(s.c_str(), &end, 10);
  in_range = errno != ERANGE;
  return !s.empty() && *end == '\0';
}
} // namespace

long Arguments::integer(const std::string& name, long fallback) const {
  if (!has(name)) return fallback;
  const std::string& s = values_.at(name);
  long v = 0;
  bool in_range = true;
  if (!parse_long(s, v, in_range)) throw Usage_error("option " + name + " expects an integer, got '" + s + "'");
  // Every integer option but a seed is an int: a larger value must not wrap into range.
  if (!in_range || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw Usage_error("option " + name + " expects an integer, got '" + s + "' (out of range)");
  return v;
}

std::uint64_t Arguments::seed(const std::string& name, std::uint64_t fallback) const {
  if (!has(name)) return fallback;
  const std::string& s = values_.at(name);
  long v = 0;
  bool in_range = true;
  if (!parse_long(s, v, in_range) || !in_range || v < 0)
    throw Usage_error("option " + name + " expects a non-negative integer, got '" + s + "'");
  return static_cast<std::uint64_t>(v);
}

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

const std::vector<std::string>& load_valued_options() {
  static const std::vector<std::string> o = {"--material-array", "--feature-angle"};
  return o;
}
const std::vector<std::string>& load_flag_options() {
  static const std::vector<std::string> o = {"--no-box-sides", "--reorient"};
  return o;
}

const std::vector<std::string>& write_valued_options() {
  static const std::vector<std::string> o = {"--material-array", "--gmsh-version"};
  return o;
}
const std::vector<std::string>& write_flag_options() {
  static const std::vector<std::string> o = {"--binary"};
  return o;
}

IO_options write_options(const Arguments& args) {
  IO_options io;
  io.binary = args.has("--binary");
  if (args.has("--material-array")) io.material_array = args.value("--material-array");
  const long v = args.integer("--gmsh-version", io.gmsh_version);
  if (v != 22 && v != 41) throw Usage_error("--gmsh-version must be 22 (MSH 2.2) or 41 (MSH 4.1)");
  io.gmsh_version = static_cast<int>(v);
  return io;
}

const std::vector<std::string>& curve_pillowing_valued_options() {
  static const std::vector<std::string> v{"--min-slide-entry", "--small-angle", "--flat-angle"};
  return v;
}

const std::vector<std::string>& curve_pillowing_flag_options() {
  static const std::vector<std::string> v{"--no-off-diagonal-slides"};
  return v;
}

void curve_pillowing_options(const Arguments& args, Pillow_curves_parameters& p) {
  p.min_slide_entry = args.number("--min-slide-entry", p.min_slide_entry);
  if (!(p.min_slide_entry >= -0.1 && p.min_slide_entry <= 1))
    throw Usage_error("--min-slide-entry must be in [-0.1, 1] (the cosine between a boundary copy's slide and a "
                      "layer quad's inward normal)");
  p.small_angle = args.number("--small-angle", p.small_angle);
  if (!(p.small_angle >= 0 && p.small_angle <= 180)) throw Usage_error("--small-angle must be between 0 and 180 degrees");
  p.flat_angle = args.number("--flat-angle", p.flat_angle);
  if (!(p.flat_angle >= 0 && p.flat_angle <= 180)) throw Usage_error("--flat-angle must be between 0 and 180 degrees");
  if (args.has("--no-off-diagonal-slides")) p.off_diagonal_slides = false;
}

double min_offset_fraction_option(const Arguments& args, double fallback) {
  const double f = args.number("--min-offset-fraction", fallback);
  if (!(f >= 0 && f <= 1)) throw Usage_error("--min-offset-fraction must be in [0, 1] (0: no floor)");
  return f;
}

void motion_options(const Arguments& args, Motion_parameters& m) {
  m.junction_radius = args.number("--junction-radius", m.junction_radius);
  if (!(m.junction_radius >= 0 && m.junction_radius <= 1)) throw Usage_error("--junction-radius must be in [0, 1]");
  m.doublet_kink_radius = args.number("--kink-radius", m.doublet_kink_radius);
  if (!(m.doublet_kink_radius >= 0 && m.doublet_kink_radius <= 1)) throw Usage_error("--kink-radius must be in [0, 1]");
  m.surface_release_radius = args.number("--release-radius", m.surface_release_radius);
  if (!(m.surface_release_radius >= 0 && m.surface_release_radius <= 1))
    throw Usage_error("--release-radius must be in [0, 1]");
}

bool has_curve_pillowing_options(const Arguments& args) {
  for (const auto& o : curve_pillowing_valued_options())
    if (args.has(o)) return true;
  for (const auto& o : curve_pillowing_flag_options())
    if (args.has(o)) return true;
  return false;
}

std::unique_ptr<Loaded_mesh> load_arrays(Hex_mesh_data data, const std::string& name, const Arguments& args) {
  auto m = std::make_unique<Loaded_mesh>();
  m->name = name;
  m->data = std::move(data);
  Build_options bo;
  bo.reorient_inverted_hexes = args.has("--reorient");
  const Build_report br = build_segmented_hex_mesh(m->data, m->mesh, bo);
  if (!br.ok()) throw Bad_input(name + ": " + br.message);
  for (const auto& w : br.warnings) m->warnings.push_back(name + ": " + w);
  if (br.unused_vertices_dropped > 0 || br.reoriented_hexes > 0) m->data = to_hex_mesh_data(m->mesh);
  Decomposition_options dopt;
  dopt.split_box_sides = !args.has("--no-box-sides");
  dopt.feature_angle = args.number("--feature-angle", 0);
  if (dopt.feature_angle < 0 || dopt.feature_angle > 180)
    throw Usage_error("--feature-angle must be between 0 and 180 degrees");
  const Decomposition_report dr = decompose_boundary(m->mesh, m->boundary, dopt);
  if (!dr.ok()) throw Bad_input(name + ": " + dr.message);
  return m;
}

std::unique_ptr<Loaded_mesh> load_mesh(const std::string& file, const Arguments& args) {
  IO_options io;
  if (args.has("--material-array")) io.material_array = args.value("--material-array");
  Hex_mesh_data data;
  const IO_report r = read_hex_mesh(file, data, io);
  if (!r.ok()) throw Bad_input(r.message);
  auto m = load_arrays(std::move(data), file, args);
  for (const auto& w : r.warnings) m->warnings.insert(m->warnings.begin(), file + ": " + w);
  return m;
}

Hex_mesh_data embedded_default() {
  Hex_mesh_data m = make_eight_material_cube(16);
  perturb_vertices(m, 0.45, 1);
  return m;
}

std::string embedded_default_name() {
  return "embedded default (the paper's Fig. 1 cube: 8 materials, 16^3 hexes, vertices moved by up to 0.45 edge lengths, seed 1)";
}

void write_text_file(const std::string& file, const std::string& text) {
  const IO_report r = internal::write_atomically(file, [&](internal::Output& out) { out.text(text); });
  if (!r.ok()) throw Bad_input(r.message);
}

} // namespace cli
} // namespace hexflow
