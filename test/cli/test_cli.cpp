// The command line as a user meets it: exit codes, messages, outputs.

#include <catch2/catch.hpp>

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/generators.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct Run {
  int code;
  std::string out, err;
};

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("hexflow_test_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Run run_cli(const std::string& args) {
  const fs::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  const std::string cmd = std::string(HEXFLOW_CLI) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

std::string write_cube(const std::string& name) {
  hexflow::Hex_mesh_data m = hexflow::make_eight_material_cube(4);
  const fs::path p = scratch() / name;
  REQUIRE(hexflow::write_hex_mesh(p.string(), m).ok());
  return p.string();
}

} // namespace

TEST_CASE("cli: stats prints the paper's tables and exits 0", "[cli]") {
  const std::string f = write_cube("cube.vtk");
  const Run r = run_cli("stats " + f);
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("Table 3") && Catch::Contains("Table 2") && Catch::Contains("material 7"));
  CHECK_THAT(r.out, Catch::Contains("36 patches, 54 curves"));
}

TEST_CASE("cli: stats --json carries the documented keys with the right values", "[cli]") {
  const std::string f = write_cube("cube.msh");
  const Run r = run_cli("stats " + f + " --json");
  REQUIRE(r.code == 0);
  for (const char* key : {"\"vertices\": 125", "\"hexes\": 64", "\"materials\"", "\"scaled_jacobian\"",
                          "\"negative_corners\": 0", "\"bins\"", "\"condition\"", "\"volume_by_material\"",
                          "\"patches\": 36", "\"curves\": 54", "\"fixed_vertices\": 27", "\"vertex_classes\"",
                          "\"interior\": 8", "\"per_material\""})
    CHECK_THAT(r.out, Catch::Contains(key));
}

TEST_CASE("cli: the embedded default runs without a file", "[cli]") {
  const Run r = run_cli("stats");
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("embedded default") && Catch::Contains("4096 hexahedra"));
}

TEST_CASE("cli: bad input exits 1 with the file and line named", "[cli]") {
  CHECK(run_cli("stats " + (scratch() / "missing.vtk").string()).code == 1);
  const fs::path bad = scratch() / "truncated.vtk";
  {
    std::ofstream o(bad);
    o << "# vtk DataFile Version 3.0\nbroken\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n0 0 0\n1 0 0\n";
  }
  const Run r = run_cli("stats " + bad.string());
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("truncated.vtk:"));
  const fs::path nonconf = scratch() / "three.vtk";
  {
    // Three hexes sharing one face.
    hexflow::Hex_mesh_data m = hexflow::make_grid(1, 1, 2, [](const hexflow::Point_3d&, hexflow::Index, hexflow::Index, hexflow::Index) { return 0; });
    hexflow::Hex third = m.hexes[1];
    for (int c = 0; c < 4; ++c) {
      hexflow::Point_3d p = m.points[static_cast<std::size_t>(m.hexes[1][4 + c])];
      p[2] += 3;
      m.points.push_back(p);
      third[4 + c] = static_cast<hexflow::Index>(m.points.size() - 1);
    }
    m.hexes.push_back(third);
    m.materials.push_back(0);
    REQUIRE(hexflow::write_hex_mesh(nonconf.string(), m).ok());
  }
  const Run n = run_cli("stats " + nonconf.string());
  CHECK(n.code == 1);
  CHECK_THAT(n.err, Catch::Contains("hex 2") && Catch::Contains("non-conforming"));
}

TEST_CASE("cli: usage errors exit 2", "[cli]") {
  CHECK(run_cli("").code == 2);
  CHECK(run_cli("frobnicate").code == 2);
  CHECK(run_cli("stats --no-such-option").code == 2);
  CHECK(run_cli("boundary").code == 2);  // no -o
  CHECK(run_cli("stats --feature-angle abc").code == 2);
  CHECK(run_cli("--help").code == 0);
  // Integers: an int option out of range is refused; a seed may be larger, not negative.
  CHECK(run_cli("generate voronoi --n 4 --grains 2 --seed 3000000000 -o " + (scratch() / "seed.vtk").string()).code == 0);
  CHECK(run_cli("generate voronoi --n 4 --grains 2 --seed -1 -o " + (scratch() / "seed.vtk").string()).code == 2);
  CHECK(run_cli("generate voronoi --n 4 --grains 4294967298 -o " + (scratch() / "seed.vtk").string()).code == 2);
  // The pipeline's values are checked before anything is written.
  const fs::path in = scratch() / "usage_in.vtk", out = scratch() / "usage_out.vtk", demo = scratch() / "usage_demo";
  REQUIRE(run_cli("generate cube --n 2 -o " + in.string()).code == 0);
  // 4294967297 would wrap to 1 through an int.
  for (const char* bad : {"--fairing-rounds 0", "--fairing-rounds 101", "--fairing-rounds 4294967297",
                          "--fairing-round-steps -1", "--fairing-round-max-distance -1",
                          "--fairing-round-max-distance nan", "--fairing-round-smoothing-floor -0.1",
                          "--fairing-round-smoothing-floor 2", "--fairing-round-revert-fraction -0.1",
                          "--fairing-round-revert-fraction 1.5", "--fairing-round-revert-fraction x"}) {
    const Run r = run_cli("improve " + in.string() + " -o " + out.string() + " " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--fairing-round"));
    CHECK_FALSE(fs::exists(out));
    CHECK(run_cli("demo " + demo.string() + " " + bad).code == 2);
    CHECK_FALSE(fs::exists(demo));
  }
  for (const char* bad : {"--extra-fairing-rounds -1", "--extra-fairing-rounds 101"}) {
    const Run r = run_cli("improve " + in.string() + " -o " + out.string() + " " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--extra-fairing-rounds must be in [0, 100]"));
    CHECK_FALSE(fs::exists(out));
  }
  for (const char* bad : {"--curve-retries -1", "--curve-retries 101"}) {
    const Run r = run_cli("improve " + in.string() + " -o " + out.string() + " " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--curve-retries must be in [0, 100]"));
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("cli: boundary writes patches, curves and vertex classes for ParaView", "[cli]") {
  const std::string f = write_cube("cube.mesh");
  const fs::path out = scratch() / "boundary.vtk";
  const Run r = run_cli("boundary " + f + " -o " + out.string());
  REQUIRE(r.code == 0);
  const std::string vtk = slurp(out);
  CHECK_THAT(vtk, Catch::Contains("patch_id") && Catch::Contains("curve_id") && Catch::Contains("vertex_class"));
  // 4^3 cube: 96 + 48 quads, 54 curves of 2 edges, 27 fixed vertices.
  CHECK_THAT(vtk, Catch::Contains("CELL_TYPES " + std::to_string(96 + 48 + 54 * 2 + 27)));
  // A failed write leaves nothing behind.
  const Run bad = run_cli("boundary " + f + " -o " + (scratch() / "no" / "such" / "dir.vtk").string());
  CHECK(bad.code == 1);
  CHECK(!fs::exists(scratch() / "no"));
}

TEST_CASE("cli: generate writes meshes that read back", "[cli]") {
  const fs::path out = scratch() / "poly.vtk";
  REQUIRE(run_cli("generate voronoi --n 6 --grains 3 --seed 2 --perturb 0.2 -o " + out.string()).code == 0);
  hexflow::Hex_mesh_data m;
  REQUIRE(hexflow::read_hex_mesh(out.string(), m).ok());
  CHECK(m.hexes.size() == 216);
  CHECK(run_cli("generate cube --n 3 -o " + out.string()).code == 2);  // odd n
}

static double point_distance(const hexflow::Point_3d& a, const hexflow::Point_3d& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

TEST_CASE("cli: generate snapped writes the demo's kind of input at any size", "[cli]") {
  const fs::path out = scratch() / "snapped.vtk";
  REQUIRE(run_cli("generate snapped --n 8 --grains 4 --seed 3 -o " + out.string()).code == 0);
  hexflow::Hex_mesh_data m;
  REQUIRE(hexflow::read_hex_mesh(out.string(), m).ok());
  // The library's generator and snapping with the demo's noise (0.05, its
  // stream seed 2) and largest move (0.75).
  std::vector<hexflow::Point_3d> seeds;
  hexflow::Hex_mesh_data grid = hexflow::make_voronoi_polycrystal(8, 4, 3, &seeds), snapped = grid;
  const std::size_t moved = hexflow::snap_to_voronoi_interfaces(snapped, seeds, 0.05, 2, 0.75);
  REQUIRE(m.hexes.size() == 512);
  REQUIRE(m.points.size() == snapped.points.size());
  CHECK(m.hexes == snapped.hexes);
  CHECK(m.materials == snapped.materials);
  double off_snapped = 0;
  std::size_t off_grid = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    off_snapped = std::max(off_snapped, point_distance(m.points[v], snapped.points[v]));
    if (point_distance(m.points[v], grid.points[v]) > 1e-9) ++off_grid;
  }
  CHECK(off_snapped < 1e-12);
  // The library's make_snapped_polycrystal() is that composition.
  const hexflow::Hex_mesh_data made = hexflow::make_snapped_polycrystal(8, 4, 3);
  CHECK(made.points == snapped.points);
  CHECK(made.hexes == snapped.hexes);
  CHECK(made.materials == snapped.materials);
  CHECK(moved > 50);
  CHECK(off_grid == moved);
  // Without noise and moves it is the voxel polycrystal.
  REQUIRE(run_cli("generate snapped --n 8 --grains 4 --seed 3 --noise 0 --max-move 0 -o " + out.string()).code == 0);
  REQUIRE(hexflow::read_hex_mesh(out.string(), m).ok());
  double off = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) off = std::max(off, point_distance(m.points[v], grid.points[v]));
  CHECK(off < 1e-12);
  const Run bad = run_cli("generate snapped --n 8 --grains 4 --noise -0.1 -o " + out.string());
  CHECK(bad.code == 2);
  CHECK(bad.err.find("--noise") != std::string::npos);
  CHECK(run_cli("generate snapped --n 8 --grains 4 --max-move -1 -o " + out.string()).code == 2);
}

TEST_CASE("cli: pillow splits saddles at fixed vertices unless --no-split-saddles", "[cli]") {
  // A perturbed polycrystal: its faces are not axis-aligned, so its fixed-vertex saddles are split.
  const fs::path in = scratch() / "pert.vtk", out = scratch() / "pert_p.vtk", rep = scratch() / "pert_p.json";
  REQUIRE(run_cli("generate voronoi --n 10 --grains 8 --seed 2 --perturb 0.2 -o " + in.string()).code == 0);
  const Run split = run_cli("pillow " + in.string() + " -o " + out.string() + " --report " + rep.string());
  REQUIRE(split.code == 0);
  CHECK_THAT(split.out, Catch::Contains("hexes split at fixed-vertex saddles: 12"));
  CHECK_THAT(slurp(rep), Catch::Contains("\"split_hexes\": 12"));
  const Run off = run_cli("pillow " + in.string() + " -o " + out.string() + " --no-split-saddles");
  REQUIRE(off.code == 0);
  CHECK_THAT(off.out, Catch::Contains("hexes split at fixed-vertex saddles: 0"));
}

TEST_CASE("cli: --curve-retries reaches the pipeline", "[cli]") {
  // A perturbed polycrystal whose curve sheet is dropped for its bad corners,
  // and tried again without the hexes round them (tutorial 7; measured).
  // (Re-chosen on 2026-12-24 under the defaults of the day, by a scan of
  // seeds 1-40; seed 12 with the doublet guard and the offsets' floor off
  // before.)
  const fs::path in = scratch() / "cr_in.vtk", out = scratch() / "cr_out.vtk", rep = scratch() / "cr.json";
  REQUIRE(run_cli("generate voronoi --n 8 --grains 4 --seed 9 --perturb 0.35 -o " + in.string()).code == 0);
  auto report = [&](const std::string& options) {
    fs::remove(rep);
    const Run r = run_cli("improve " + in.string() + " -o " + out.string() + " --no-fallback --quiet --report " +
                          rep.string() + " " + options);
    INFO(r.out << r.err);
    REQUIRE((r.code == 0 || r.code == 3));
    return slurp(rep);
  };
  const std::string dropped = report("--curve-retries 0"), kept = report("");
  CHECK_THAT(dropped, Catch::Contains("not kept"));
  CHECK_THAT(dropped, !Catch::Contains("again without"));
  CHECK_THAT(kept, Catch::Contains("again without"));
  CHECK_THAT(kept, Catch::Contains("\"status\": \"success\""));
}

TEST_CASE("cli: --doublet-angle and --kink-radius reach the pipeline, bad values (and bad targets) are refused", "[cli]") {
  // A valid perturbed polycrystal whose worst hex corner, at a doublet the
  // curve sheet leaves, ends above 0.1 with the guard, above 0.05 without it
  // and below 0.02 without it when the curve vertices stay on their curves
  // (measured; test_improve.cpp).
  const fs::path in = scratch() / "da_in.vtk", out = scratch() / "da_out.vtk", rep = scratch() / "da.json";
  REQUIRE(run_cli("generate voronoi --n 10 --grains 6 --seed 12 --perturb 0.3 -o " + in.string()).code == 0);
  auto worst = [&](const std::string& options) {
    fs::remove(rep);
    const Run r = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --report " + rep.string() + " " +
                          options);
    INFO(r.out << r.err);
    REQUIRE((r.code == 0 || r.code == 3));
    const std::string j = slurp(rep), key = "\"hex_min_scaled_jacobian\": ";
    const std::size_t k = j.find(key, j.find("\"after\""));
    REQUIRE(k != std::string::npos);
    return std::stod(j.substr(k + key.size()));
  };
  CHECK(worst("") > 0.1);
  CHECK(worst("--doublet-angle 150") == worst(""));
  CHECK(worst("--doublet-angle 180") > 0.05);
  CHECK(worst("--doublet-angle 180 --kink-radius 0") < 0.02);  // 0.0000 (measured; the fixture of test_improve.cpp)
  fs::remove(out);
  for (const char* bad : {"--doublet-angle 80", "--doublet-angle 181", "--doublet-angle x", "--target-cond 0.5",
                          "--target-cond x", "--kink-radius 1.5", "--kink-radius -0.1", "--kink-radius x",
                          "--target-distance 0", "--target-mean-distance -1", "--target-smoothing 0.5",
                          "--later-round-flow-rings -2", "--later-round-flow-rings 101", "--later-round-flow-rings x"}) {
    const Run r = run_cli("improve " + in.string() + " -o " + out.string() + " " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains(std::string(bad).substr(0, std::string(bad).find(' '))));
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("cli: the curve-pillowing options reach pillow --curves and improve, so does --interior-follow-every, bad ones are refused", "[cli]") {
  // pillow --curves on a perturbed polycrystal (10^3, 8 grains): 273 quad
  // doublets before; how many each setting leaves (measured).
  const fs::path in = scratch() / "cp_pert.vtk", out = scratch() / "cp_out.vtk", rep = scratch() / "cp.json";
  REQUIRE(run_cli("generate voronoi --n 10 --grains 8 --seed 2 --perturb 0.2 -o " + in.string()).code == 0);
  auto left = [&](const std::string& options) {
    fs::remove(rep);
    const Run r = run_cli("pillow " + in.string() + " -o " + out.string() + " --curves --report " + rep.string() + " " +
                          options);
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("quads with 2+ edges on curves: 273 -> "));
    const std::string j = slurp(rep);
    const std::size_t k = j.find("\"quad_doublets_after\": ");
    REQUIRE(k != std::string::npos);
    return std::stol(j.substr(k + 23));
  };
  CHECK(left("") == 28);
  CHECK(left("--min-slide-entry 0.01 --small-angle 60 --flat-angle 170") == 28);  // the defaults, written out
  CHECK(left("--min-slide-entry 0.5") == 239);                   // more clusters refused
  CHECK(left("--no-off-diagonal-slides") == 31);                 // copies on the quad diagonal only
  CHECK(left("--small-angle 120") == 257);                       // more quads taken for patch corners
  // Refused before anything is read or written.
  fs::remove(out);
  for (const char* bad : {"--min-slide-entry 2", "--min-slide-entry -0.2", "--min-slide-entry x", "--small-angle 181",
                          "--small-angle -1", "--flat-angle 181", "--flat-angle -1", "--flat-angle x"}) {
    const Run r = run_cli("pillow " + in.string() + " -o " + out.string() + " --curves " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains(std::string(bad).substr(0, std::string(bad).find(' '))));
    CHECK_FALSE(fs::exists(out));
  }
  const Run no_curves = run_cli("pillow " + in.string() + " -o " + out.string() + " --no-off-diagonal-slides");
  CHECK(no_curves.code == 2);
  CHECK_THAT(no_curves.err, Catch::Contains("need --curves"));
  CHECK_FALSE(fs::exists(out));

  // improve: the same options reach the pipeline's curve-pillowing stage
  // (snapped 10^3 polycrystal, 6 grains, one fairing round): each leaves
  // more quad doublets than the defaults, as pillow --curves does above
  // (measured: 225 -> 12 with the defaults, 15 without the off-diagonal
  // slides, 7 with --flat-angle 120, the rule before 2026-12-24, which also
  // pillows quads whose 30-degree corners a sheet would split). (Re-chosen on 2026-12-24 under the defaults of the day, by a
  // scan of seeds 1-12, 7 of which show the off-diagonal slides; seed 2 with
  // exact counts, the offsets' floor off and the boundary vertices on their
  // curves and patches before.)
  std::vector<hexflow::Point_3d> seeds;
  hexflow::Hex_mesh_data snapped = hexflow::make_voronoi_polycrystal(10, 6, 8, &seeds);
  hexflow::snap_to_voronoi_interfaces(snapped, seeds, 0.05, 2, 0.75);
  const fs::path sin = scratch() / "cp_snapped.vtk", sout = scratch() / "cp_snapped_out.vtk";
  REQUIRE(hexflow::write_hex_mesh(sin.string(), snapped).ok());
  // The message of one stage of `improve`'s JSON report, from `from` on.
  auto stage_message = [&](const fs::path& in, const std::string& options, const std::string& name,
                           const std::string& from) {
    fs::remove(rep);
    const Run r = run_cli("improve " + in.string() + " -o " + sout.string() +
                          " --fairing-rounds 1 --quiet --report " + rep.string() +
                          " " + options);
    REQUIRE((r.code == 0 || r.code == 3));
    const std::string j = slurp(rep);
    const std::size_t k = j.find("\"" + name + "\"");
    REQUIRE(k != std::string::npos);
    const std::size_t m = j.find(from, j.find("\"message\": \"", k));
    REQUIRE(m != std::string::npos);
    return j.substr(m + from.size());
  };
  // "N -> M boundary quads with 2+ curve edges": N, M
  auto stage = [&](const std::string& options) {
    const std::string m = stage_message(sin, options, "pillow curves", "\"message\": \"");
    INFO(options << ": " << m.substr(0, m.find(" boundary quads")));
    return std::make_pair(std::stol(m), std::stol(m.substr(m.find(" -> ") + 4)));
  };
  const auto defaults = stage(""), entry = stage("--min-slide-entry 0.5"), diagonal = stage("--no-off-diagonal-slides"),
             angle = stage("--small-angle 120"), flat = stage("--flat-angle 120");
  CHECK(defaults.first > 100);
  CHECK(defaults.second * 10 < defaults.first);
  CHECK(entry.first == defaults.first);  // the same mesh up to the stage
  CHECK(diagonal.first == defaults.first);
  CHECK(angle.first == defaults.first);
  CHECK(entry.second > 5 * defaults.second + 50);      // more clusters refused
  CHECK(diagonal.second > defaults.second);            // copies on the quad diagonal only
  CHECK(angle.second > 5 * defaults.second + 50);      // more quads taken for patch corners
  CHECK(flat.first == defaults.first);
  CHECK(flat.second < defaults.second);                 // quads with a 150-degree corner pillowed too
  // --interior-follow-every reaches the fairing (0: the interior stays while
  // the boundary is faired). The pipeline uses it on inputs without inverted
  // hex corners, such as this voxel polycrystal: the guard refused 70,850
  // boundary moves with the interior following, 135,083 without (measured).
  const fs::path vox = scratch() / "cp_voxel.vtk";
  REQUIRE(run_cli("generate voronoi --n 10 --grains 6 --seed 1 -o " + vox.string()).code == 0);
  auto refused = [&](const std::string& options) {
    return std::stol(stage_message(vox, options, "fair boundary", "flow steps, "));
  };
  const long follows = refused(""), fixed = refused("--interior-follow-every 0");
  CHECK(follows < 0.6 * static_cast<double>(fixed));
  fs::remove(sout);
  const Run bad = run_cli("improve " + sin.string() + " -o " + sout.string() + " --min-slide-entry 1.5");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Catch::Contains("--min-slide-entry must be in [-0.1, 1]"));
  CHECK_FALSE(fs::exists(sout));
  const Run bad_follow = run_cli("improve " + sin.string() + " -o " + sout.string() + " --interior-follow-every -1");
  CHECK(bad_follow.code == 2);
  CHECK_THAT(bad_follow.err, Catch::Contains("--interior-follow-every must be >= 0"));
  CHECK_FALSE(fs::exists(sout));
}

TEST_CASE("cli: the writing options reach every writer, and bad ones are refused", "[cli]") {
  const std::string f = write_cube("write_options.vtk");
  const fs::path msh = scratch() / "cube22.msh", vtk = scratch() / "cube_binary.vtk",
                 named = scratch() / "named.vtk";
  // generate: Gmsh 2.2 on request (the default is 4.1).
  Run r = run_cli("generate cube --n 4 -o " + msh.string() + " --gmsh-version 22");
  REQUIRE(r.code == 0);
  CHECK(slurp(msh).rfind("$MeshFormat\n2.2", 0) == 0);
  // optimize: --binary and --material-array are honoured when writing.
  r = run_cli("optimize " + f + " -o " + vtk.string() + " --binary");
  REQUIRE(r.code == 0);
  CHECK_THAT(slurp(vtk), Catch::Contains("\nBINARY\n"));
  // --material-array names the array on reading and on writing.
  hexflow::IO_options io;
  io.material_array = "grain";
  const fs::path grain_in = scratch() / "grain_in.vtk";
  REQUIRE(hexflow::write_hex_mesh(grain_in.string(), hexflow::make_eight_material_cube(4), io).ok());
  r = run_cli("optimize " + grain_in.string() + " -o " + named.string() + " --material-array grain");
  REQUIRE(r.code == 0);
  CHECK_THAT(slurp(named), Catch::Contains("SCALARS grain int"));
  CHECK_THAT(r.err, !Catch::Contains("warning"));
  hexflow::Hex_mesh_data back;
  REQUIRE(hexflow::read_hex_mesh(named.string(), back, io).ok());
  CHECK(back.hexes.size() == 64);
  CHECK(*std::max_element(back.materials.begin(), back.materials.end()) == 7);
  // Bad values: usage errors before any work, nothing written.
  const fs::path never = scratch() / "never.msh";
  r = run_cli("generate cube --n 4 -o " + never.string() + " --gmsh-version 3");
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("--gmsh-version must be 22"));
  CHECK_FALSE(fs::exists(never));
  // boundary writes legacy VTK only: another extension is refused, not mislabelled.
  const fs::path vtu = scratch() / "boundary.vtu";
  r = run_cli("boundary " + f + " -o " + vtu.string());
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("must end in .vtk"));
  CHECK_FALSE(fs::exists(vtu));
}

TEST_CASE("cli: improve writes the mesh, the report and the plots, exit 3 when the target is missed", "[cli]") {
  const fs::path in = scratch() / "cube_in.vtk", out = scratch() / "cube_out.vtk", report = scratch() / "cube.json",
                 plots = scratch() / "cube_plots";
  REQUIRE(run_cli("generate cube --n 4 --perturb 0.15 -o " + in.string()).code == 0);
  const Run ok = run_cli("improve " + in.string() + " -o " + out.string() + " --report " + report.string() +
                         " --plot " + plots.string() + " --steps 20 --quiet");
  CHECK(ok.code == 0);
  CHECK(ok.out.find("status: success") != std::string::npos);
  CHECK(ok.err.empty());  // --quiet: no progress bar
  hexflow::Hex_mesh_data m;
  REQUIRE(hexflow::read_hex_mesh(out.string(), m).ok());
  CHECK(std::set<int>(m.materials.begin(), m.materials.end()).size() == 8);
  CHECK(slurp(report).find("\"status\": \"success\"") != std::string::npos);
  CHECK(slurp(report).find("\"fairing_round_reverted_to\": 0,") != std::string::npos);  // a success keeps its last round
  CHECK(slurp(report).find("\"name\": \"polish\",\n      \"ran\": false") != std::string::npos);  // nothing to polish
  CHECK(run_cli("improve " + in.string() + " -o " + out.string() + " --steps 20 --quiet --no-polish").code == 0);
  CHECK(run_cli("improve " + in.string() + " -o " + out.string() + " --steps 20 --quiet --polish-passes 1").code == 0);
  for (const char* bad : {"0", "101", "x"}) {
    const Run refused = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --polish-passes " + bad);
    CHECK(refused.code == 2);
    CHECK(refused.err.find("--polish-passes") != std::string::npos);
  }
  CHECK(run_cli("improve " + in.string() + " -o " + out.string() + " --steps 20 --quiet --polish-block-rings 0").code == 0);
  for (const char* bad : {"-1", "4"}) {
    const Run refused = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --polish-block-rings " + bad);
    CHECK(refused.code == 2);
    CHECK(refused.err.find("--polish-block-rings") != std::string::npos);
  }
  CHECK(fs::exists(plots / "scaled_jacobian_histogram.svg"));
  // area, total volume and the largest per-material volume change
  const std::string curves = slurp(plots / "fairing_area_volume.svg");
  std::size_t lines = 0;
  for (std::size_t i = curves.find("<polyline"); i != std::string::npos; i = curves.find("<polyline", i + 1)) ++lines;
  CHECK(lines == 3);
  CHECK(curves.find("largest material volume change") != std::string::npos);

  // An unreachable target: the best mesh is still written, the exit code is 3.
  fs::remove(out);
  const Run missed = run_cli("improve " + in.string() + " -o " + out.string() + " --target-sj 0.99 --steps 20 --quiet");
  CHECK(missed.code == 3);
  CHECK(missed.out.find("status: target_not_reached") != std::string::npos);
  CHECK(fs::exists(out));
  // A report that cannot be written: exit 1, the file named, nothing half-written.
  const fs::path missing = scratch() / "no_such_dir" / "r.json";
  const Run unwritable = run_cli("improve " + in.string() + " -o " + out.string() + " --report " + missing.string() +
                                 " --steps 5 --quiet");
  CHECK(unwritable.code == 1);
  CHECK(unwritable.err.find(missing.string() + ": cannot create") != std::string::npos);
  CHECK(!fs::exists(missing.parent_path()));
  // A one-voxel-thick letter F: fairing takes 18 % of its volume, so the run
  // as asked is not used. The run without fairing pillows it: its worst
  // corner falls from 1 to 0.46 and its boundary gets no smoother, so the
  // input itself comes back, via the second fallback (the fallback in the
  // status line and the report; exit 3: a voxel staircase whose boundary is
  // not three times smoother misses Improve_parameters::target_smoothing);
  // --no-fallback keeps the run as asked (exit 3).
  const fs::path f_in = scratch() / "letter_f.vtk", f_out = scratch() / "letter_f_out.vtk",
                 f_report = scratch() / "letter_f.json";
  REQUIRE(hexflow::write_hex_mesh(f_in.string(),
                                  hexflow::make_grid(4, 5, 1, [](const hexflow::Point_3d&, hexflow::Index i,
                                                                 hexflow::Index j, hexflow::Index) {
                                    return (i == 0 || j == 4 || (j == 2 && i <= 2)) ? 0 : -1;
                                  }))
              .ok());
  const Run fallback = run_cli("improve " + f_in.string() + " -o " + f_out.string() + " --report " +
                               f_report.string() + " --steps 100 --quiet");
  CHECK(fallback.code == 3);
  CHECK_THAT(fallback.out, Catch::Contains("status: target_not_reached (fallback without fairing and pillowing (the run "
                                           "as asked was not used: largest volume change"));
  CHECK_THAT(fallback.out, Catch::Contains("deg (target: 3 times smoother, a voxel staircase)"));
  CHECK_THAT(slurp(f_report), Catch::Contains("\"fallback\": \"without fairing and pillowing\""));
  hexflow::Hex_mesh_data f;
  REQUIRE(hexflow::read_hex_mesh(f_out.string(), f).ok());
  CHECK(f.hexes.size() == 10);  // the input's
  const Run asked = run_cli("improve " + f_in.string() + " -o " + f_out.string() + " --steps 100 --no-fallback --quiet");
  CHECK(asked.code == 3);
  CHECK_THAT(asked.out, !Catch::Contains("fallback"));
  // Usage errors: no output file, an unknown flow.
  CHECK(run_cli("improve " + in.string()).code == 2);
  CHECK(run_cli("improve " + in.string() + " -o " + out.string() + " --flow xyz").code == 2);
}
