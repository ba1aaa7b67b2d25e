// hexflow mesh SEGMENTATION -o MESH: a labelled voxel image to a conforming
// multi-material hex mesh (one hex per voxel).

#include "cli.h"

#include <hexflow/IO/read_segmentation.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/mesh_segmentation.h>

#include <cstdlib>
#include <iostream>

namespace hexflow {
namespace cli {

namespace {

bool is_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

} // namespace

/// Removes the multi-value options from argv (kept in `m`), so that the rest
/// goes through the one-value `Arguments`.
std::vector<char*> extract_multi(int argc, char** argv, Multi& m) {
  static const char* names[] = {"--dims", "--voxel-size", "--origin", "--remove"};
  std::vector<char*> rest(argv, argv + 2);
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    bool multi = false;
    for (const char* n : names)
      if (a == n) multi = true;
    if (!multi) {
      rest.push_back(argv[i]);
      continue;
    }
    std::vector<double>& v = m.values[a];
    while (i + 1 < argc) {
      std::string s = argv[i + 1];
      bool all = true;
      std::vector<double> parsed;
      std::size_t p = 0;
      while (p <= s.size()) {
        std::size_t e = s.find(',', p);
        if (e == std::string::npos) e = s.size();
        const std::string part = s.substr(p, e - p);
        if (!is_number(part)) { all = false; break; }
        parsed.push_back(std::strtod(part.c_str(), nullptr));
        p = e + 1;
      }
      if (!all || (s.size() > 1 && s[0] == '-' && s[1] == '-')) break;
      v.insert(v.end(), parsed.begin(), parsed.end());
      ++i;
    }
    if (v.empty()) throw Usage_error(a + " needs values");
  }
  return rest;
}

Point_3d three(const Multi& m, const std::string& name) {
  const std::vector<double>& v = m.values.at(name);
  if (v.size() != 3) throw Usage_error(name + " takes three values (x y z, or x,y,z)");
  return {{v[0], v[1], v[2]}};
}

/// Reads a segmentation named by the command line's options (--dims, --dtype,
/// --array) and meshes it (--voxel-size, --origin, --remove, --downsample).
/// Shared by `mesh` and, through `segmentation_to_mesh_data`, by any command
/// that accepts a segmentation in place of a mesh.
Hex_mesh_data segmentation_to_mesh_data(const std::string& file, const Multi& m, const Arguments& args,
                                        std::ostream* log) {
  Segmentation_options so;
  if (m.values.count("--dims")) {
    const Point_3d d = three(m, "--dims");
    for (int a = 0; a < 3; ++a) {
      if (d[a] < 1 || d[a] != static_cast<double>(static_cast<Index>(d[a]))) throw Usage_error("--dims must be positive integers");
      so.dims[a] = static_cast<Index>(d[a]);
    }
  }
  if (args.has("--dtype")) so.dtype = args.value("--dtype");
  if (args.has("--array")) so.array_name = args.value("--array");
  Label_image image;
  const IO_report r = read_segmentation(file, image, so);
  if (!r.ok()) throw Bad_input(r.message);
  for (const std::string& w : r.warnings) std::cerr << "warning: " << w << "\n";
  Segmentation_mesh_parameters p;
  if (m.values.count("--voxel-size")) p.voxel_size = three(m, "--voxel-size");
  if (m.values.count("--origin")) {
    p.override_origin = true;
    p.origin = three(m, "--origin");
  }
  if (m.values.count("--remove"))
    for (double v : m.values.at("--remove")) p.remove.push_back(static_cast<int>(v));
  const long k = args.integer("--downsample", 1);
  if (k < 1 || k > 1000000) throw Usage_error("--downsample must be >= 1");
  p.downsample = static_cast<int>(k);
  Hex_mesh_data mesh;
  const Segmentation_mesh_report mr = mesh_segmentation(image, mesh, p);
  if (!mr.ok()) throw Bad_input(file + ": " + mr.message);
  if (log) {
    *log << file << ": " << image.nx << " x " << image.ny << " x " << image.nz << " voxels -> " << mr.hexes << " hexes, "
         << mr.vertices << " vertices, " << mr.materials.size() << " materials";
    if (mr.removed_voxels) *log << ", " << mr.removed_voxels << (k > 1 ? " blocks" : " voxels") << " removed";
    *log << "\n";
  }
  return mesh;
}

namespace {

int run_mesh(int argc, char** argv) {
  Multi m;
  std::vector<char*> rest = extract_multi(argc, argv, m);
  Arguments args(static_cast<int>(rest.size()), rest.data(), 2, {"-o", "--downsample", "--dtype", "--array", "--material-array", "--gmsh-version"},
                 {"--binary"});
  if (args.positional().size() != 1) throw Usage_error("mesh takes one segmentation file");
  if (!args.has("-o")) throw Usage_error("mesh needs an output file: -o MESH");
  const std::string in = args.positional()[0];
  if (!is_segmentation_file(in))
    throw Usage_error("'" + in + "' is not a segmentation (.npy, .spn, .raw, .nrrd, .nhdr, .vti, .tesr)");
  const Hex_mesh_data mesh = segmentation_to_mesh_data(in, m, args, &std::cout);
  const IO_report w = write_hex_mesh(args.value("-o"), mesh, write_options(args));
  if (!w.ok()) throw Bad_input(w.message);
  std::cout << "-> " << args.value("-o") << "\n";
  return exit_ok;
}

const Register registered({"mesh", run_mesh,
    "  mesh SEGMENTATION -o MESH        a labelled image (.npy .spn .raw .nrrd .nhdr .vti .tesr) to a\n"
    "                                   hex mesh, one hex per voxel, material = label:\n"
    "                                   [--dims NX NY NZ] (.spn, .raw) [--dtype uint8|int16|...] (.raw)\n"
    "                                   [--array NAME] (.vti) [--voxel-size SX SY SZ] [--origin X Y Z]\n"
    "                                   [--remove L ...] [--downsample K] [--binary]; values may also be\n"
    "                                   comma-separated (--dims 4,5,3)\n",
    15});

} // namespace
} // namespace cli
} // namespace hexflow
