// The hexflow command line: shared pieces of the subcommands.
#ifndef HEXFLOW_CLI_CLI_H
#define HEXFLOW_CLI_CLI_H

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/pillow_curves.h>

#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexflow {
namespace cli {

/// Exit codes of every subcommand.
enum Exit : int { exit_ok = 0, exit_bad_input = 1, exit_usage = 2, exit_target_missed = 3 };

/// A usage error: exit code 2, message on stderr.
struct Usage_error : std::runtime_error { using std::runtime_error::runtime_error; };
/// Bad input (file or mesh): exit code 1, message on stderr.
struct Bad_input : std::runtime_error { using std::runtime_error::runtime_error; };

/// Parsed arguments: positionals and --options (with or without a value).
class Arguments {
public:
  /// `valued` lists the options that take a value (e.g. "-o", "--feature-angle");
  /// `flags` those that do not. Anything else starting with '-' is a usage error.
  Arguments(int argc, char** argv, int first, const std::vector<std::string>& valued,
            const std::vector<std::string>& flags);
  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string value(const std::string& name, const std::string& fallback = "") const;
  double number(const std::string& name, double fallback) const;
  /// An integer option; refused (usage error) unless it is an integer in
  /// the `int` range, so that no option wraps when it is stored in an int.
  long integer(const std::string& name, long fallback) const;
  /// A seed: any non-negative integer that fits a `long`.
  std::uint64_t seed(const std::string& name, std::uint64_t fallback) const;

private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
};

/// A mesh loaded for a subcommand: arrays, map and boundary.
struct Loaded_mesh {
  std::string name;  ///< file name, or a description of the embedded default
  Hex_mesh_data data;
  Segmented_hex_mesh mesh;
  Boundary_data boundary;
  std::vector<std::string> warnings;
};

/// Options shared by the subcommands that load a mesh.
const std::vector<std::string>& load_valued_options();  // --material-array, --feature-angle
const std::vector<std::string>& load_flag_options();    // --no-box-sides, --reorient

/// Options shared by the subcommands that write a hex mesh: --binary (VTK
/// legacy BINARY), --material-array NAME (VTK/VTU cell array), --gmsh-version
/// 22|41 (.msh).
const std::vector<std::string>& write_valued_options();  // --material-array, --gmsh-version
const std::vector<std::string>& write_flag_options();    // --binary
/// The writing options those flags select (throws Usage_error on a bad value).
IO_options write_options(const Arguments& args);
/// Options of curve pillowing (`pillow --curves`, `improve`):
/// --min-slide-entry X, --small-angle DEG, --flat-angle DEG (valued) and
/// --no-off-diagonal-slides (flag).
const std::vector<std::string>& curve_pillowing_valued_options();
const std::vector<std::string>& curve_pillowing_flag_options();
/// Sets those options in `p` (throws Usage_error on a value out of range);
/// the ones not given keep `p`'s values.
void curve_pillowing_options(const Arguments& args, Pillow_curves_parameters& p);
/// Whether any curve-pillowing option was given.
bool has_curve_pillowing_options(const Arguments& args);
/// `--min-offset-fraction F` (both pillowings' floor of the halved offsets), in [0, 1]; `fallback` when absent.
double min_offset_fraction_option(const Arguments& args, double fallback);
/// Reads --junction-radius, --kink-radius and --release-radius into `m` (each in [0, 1]; throws Usage_error).
void motion_options(const Arguments& args, Motion_parameters& m);
/// Writes `text` to `file` under a temporary name, renamed into place when
/// complete (never a half-written file); throws Bad_input naming the file.
void write_text_file(const std::string& file, const std::string& text);
/// Reads, builds and decomposes `file` (throws Bad_input with the located message).
std::unique_ptr<Loaded_mesh> load_mesh(const std::string& file, const Arguments& args);
/// Builds and decomposes arrays already in memory.
std::unique_ptr<Loaded_mesh> load_arrays(Hex_mesh_data data, const std::string& name, const Arguments& args);

/// The embedded default: the paper's 8-material cube, 16^3, vertices
/// perturbed by 0.3 edge lengths (seed 1), so that there is something to measure.
Hex_mesh_data embedded_default();
std::string embedded_default_name();

/// A subcommand: `hexflow NAME ...` calls `run(argc, argv)` (argv[1] is NAME).
struct Command {
  const char* name;
  int (*run)(int argc, char** argv);
  const char* usage;  ///< lines for `hexflow --help`, each starting with the synopsis
  int order;          ///< position in the help text
};

/// Each subcommand's .cpp registers itself with a static `Register` object,
/// so that adding a command touches no shared file.
std::vector<Command>& commands();
struct Register {
  explicit Register(const Command& c) { commands().push_back(c); }
};

/// Multi-value options: "--dims 4 5 3" or "--dims 4,5,3"; values are taken
/// while they are numbers (and, for the comma form, split).
struct Multi {
  std::map<std::string, std::vector<double>> values;
};
/// Removes the multi-value options (--dims, --voxel-size, --origin, --remove)
/// from argv into `m`; the rest goes through `Arguments`.
std::vector<char*> extract_multi(int argc, char** argv, Multi& m);
/// Reads a segmentation (options --dims, --dtype, --array) and meshes it
/// (--voxel-size, --origin, --remove, --downsample); `log` gets a summary line.
Hex_mesh_data segmentation_to_mesh_data(const std::string& file, const Multi& m, const Arguments& args,
                                        std::ostream* log);

} // namespace cli
} // namespace hexflow

#endif
