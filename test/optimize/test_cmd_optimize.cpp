// hexflow optimize as a user meets it: exit codes, tables, the written mesh and report.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/quality.h>

#include <catch2/catch.hpp>

#include "helpers.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using namespace hexflow;
using hexflow_test::snapped_polycrystal_10;

namespace {

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("hexflow_test_optimize_" + std::to_string(::getpid()));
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

struct Run {
  int code;
  std::string out, err;
};

Run run_cli(const std::string& args) {
  const fs::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  const std::string cmd = std::string(HEXFLOW_CLI) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

// The numbers after every `key` in `text`, summed (a report's counters, a
// stage line's counts).
unsigned long summed(const std::string& text, const std::string& key) {
  unsigned long n = 0;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1))
    n += std::stoul(text.substr(at + key.size()));
  return n;
}

std::size_t negative_corners(const Hex_mesh_data& m) {
  std::size_t n = 0;
  for (const Hex_corners& c : hex_corner_metrics(m))
    for (int k = 0; k < 8; ++k) n += c.jacobian[k] < 0;
  return n;
}

std::string tangled_cube() {
  Hex_mesh_data m = make_eight_material_cube(6);
  perturb_vertices(m, 0.5, 3);
  REQUIRE(negative_corners(m) > 0);
  const fs::path p = scratch() / "tangled.vtk";
  REQUIRE(write_hex_mesh(p.string(), m).ok());
  return p.string();
}

} // namespace

TEST_CASE("cli optimize: untangles, prints Table 3 before and after, writes mesh and report", "[optimize][cli]") {
  const std::string in = tangled_cube();
  const fs::path out = scratch() / "out.vtk", report = scratch() / "r.json";
  const Run r = run_cli("optimize " + in + " -o " + out.string() + " --report " + report.string());
  CAPTURE(r.out, r.err);
  CHECK(r.code == 0);
  CHECK(r.out.find("before") != std::string::npos);
  CHECK(r.out.find("after") != std::string::npos);
  CHECK(r.out.find("untangle") != std::string::npos);
  CHECK(r.out.find("status: success") != std::string::npos);
  Hex_mesh_data m;
  REQUIRE(read_hex_mesh(out.string(), m).ok());
  CHECK(negative_corners(m) == 0);
  const std::string j = slurp(report);
  CHECK(j.find("\"status\": \"success\"") != std::string::npos);
  CHECK(j.find("\"stages\"") != std::string::npos);
}

TEST_CASE("cli optimize: a missed target exits 3 and still writes the best mesh", "[optimize][cli]") {
  const std::string in = tangled_cube();
  const fs::path out = scratch() / "best.vtk";
  fs::remove(out);
  const Run r = run_cli("optimize " + in + " -o " + out.string() + " --target-sj 0.99 --fix-boundary");
  CAPTURE(r.out, r.err);
  CHECK(r.code == 3);
  CHECK(r.out.find("target_not_reached") != std::string::npos);
  Hex_mesh_data m, input;
  REQUIRE(read_hex_mesh(out.string(), m).ok());
  REQUIRE(read_hex_mesh(in, input).ok());
  // interfaces fixed: the corners at perturbed interfaces cannot all open, but never more are inverted
  CHECK(negative_corners(m) < negative_corners(input));
}

TEST_CASE("cli optimize: usage errors exit 2, unreadable input exits 1", "[optimize][cli]") {
  const std::string in = tangled_cube();
  CHECK(run_cli("optimize " + in).code == 2);                                      // no -o
  CHECK(run_cli("optimize " + in + " -o x.vtk --target-sj 7").code == 2);          // out of range
  CHECK(run_cli("optimize " + in + " -o x.vtk --frobnicate").code == 2);           // unknown option
  CHECK(run_cli("optimize /nonexistent.vtk -o x.vtk").code == 1);
}

TEST_CASE("cli optimize: --quad-threshold: the negative boundary-quad corners are raised first, or left",
          "[optimize][cli]") {
  // `hexflow generate voronoi --n 8 --grains 4 --seed 2 --perturb 0.35`: valid hexes, 4 negative quad corners
  Hex_mesh_data m = make_voronoi_polycrystal(8, 4, 2);
  perturb_vertices(m, 0.35, 1002);
  const fs::path in = scratch() / "quads.vtk", out = scratch() / "quads_out.vtk";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  // The "before" / "after" rows end with the quad minimum and the negative quad corners.
  auto quads = [](const std::string& text, const std::string& row) {
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind(row + " ", 0) == 0) {
        std::istringstream words(line);
        std::vector<std::string> w;
        for (std::string x; words >> x;) w.push_back(x);
        REQUIRE(w.size() >= 2);
        return std::make_pair(std::stod(w[w.size() - 2]), std::stoul(w.back()));
      }
    FAIL("no row " << row);
    return std::make_pair(0.0, 0ul);
  };
  const Run r = run_cli("optimize " + in.string() + " -o " + out.string());
  CAPTURE(r.out, r.err);
  CHECK(r.code == 0);
  CHECK(quads(r.out, "before").second == 4);
  CHECK(quads(r.out, "after").second == 0);
  CHECK(quads(r.out, "after").first >= 0.2);
  const Run off = run_cli("optimize " + in.string() + " -o " + out.string() + " --quad-threshold -1");
  CAPTURE(off.out, off.err);
  CHECK(off.code == 0);
  CHECK(quads(off.out, "after").second == 4);
  CHECK(run_cli("optimize " + in.string() + " -o x.vtk --quad-threshold 1.5").code == 2);
}

TEST_CASE("cli improve and optimize: --block-lps reaches the threshold pass, bad values are refused",
          "[optimize][cli]") {
  // `hexflow generate voronoi --n 8 --grains 4 --seed 29 --perturb 0.35`:
  // valid; with the defaults the pipeline without block moves ends at a
  // worst hex corner of 0.1603, with them at the target (measured; the
  // fixture of test_improve.cpp, seed 2 before the two optimisation rounds).
  Hex_mesh_data m = make_voronoi_polycrystal(8, 4, 29);
  perturb_vertices(m, 0.35, 1029);
  const fs::path in = scratch() / "blocks.vtk", single = scratch() / "blocks_single.vtk",
                 out = scratch() / "blocks_out.vtk", rep = scratch() / "blocks.json";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  // Both without the polish (test_improve.cpp: one optimisation more takes
  // the run without block moves to the target too).
  const Run with = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --no-polish");
  CAPTURE(with.out, with.err);
  CHECK(with.code == 0);
  const Run without =
      run_cli("improve " + in.string() + " -o " + single.string() + " --quiet --no-polish --block-lps 0");
  CAPTURE(without.out, without.err);
  CHECK(without.code == 3);
  // hexflow optimize on the pipeline's result for seed 10 without block
  // moves: the block moves take the threshold pass's worst corner higher
  // than the single moves alone (measured 2026-12-24: 0.1515 -> 0.1934 with
  // 11 block moves; seed 13 before, whose result they now take to the
  // target).
  Hex_mesh_data m13 = make_voronoi_polycrystal(8, 4, 10);
  perturb_vertices(m13, 0.35, 1010);
  const fs::path in13 = scratch() / "blocks10.vtk";
  REQUIRE(write_hex_mesh(in13.string(), m13).ok());
  REQUIRE(run_cli("improve " + in13.string() + " -o " + single.string() + " --quiet --block-lps 0").code == 3);
  const Run blocks = run_cli("optimize " + single.string() + " -o " + out.string() + " --report " + rep.string());
  CAPTURE(blocks.out);
  CHECK(blocks.code == 3);
  // the improve_jacobians line: its block moves and its worst corner after
  auto threshold_line = [](const std::string& text, const char* key) {
    const std::size_t line = text.find("improve_jacobians");
    const std::size_t at = line == std::string::npos ? line : text.find(key, line);
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + std::string(key).size()));
  };
  const double block_moves = threshold_line(blocks.out, "block moves ");
  CHECK(block_moves > 0);
  // the stages' block moves, summed from the report (only improve_jacobians has any)
  CHECK(static_cast<double>(summed(slurp(rep), "\"cluster_moves\": ")) == block_moves);
  const Run none = run_cli("optimize " + single.string() + " -o " + out.string() + " --block-lps 0");
  CAPTURE(none.out);
  CHECK(none.code == 3);
  CHECK(threshold_line(none.out, "block moves ") == 0);
  auto worst_after = [](const std::string& text) {  // "min SJ a -> b" of the improve_jacobians line
    const std::size_t line = text.find("improve_jacobians");
    const std::size_t at = line == std::string::npos ? line : text.find(" -> ", text.find("min SJ ", line));
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + 4));
  };
  const double worst_with = worst_after(blocks.out), worst_without = worst_after(none.out);
  CHECK(worst_without > 0.1);
  CHECK(worst_with > worst_without + 1e-3);
  for (const char* bad : {"--block-lps -1", "--block-lps 1000001", "--block-lps x"}) {
    CHECK(run_cli("optimize " + single.string() + " -o x.vtk " + bad).code == 2);
    const Run r = run_cli("improve " + in.string() + " -o x.vtk " + bad);
    CHECK(r.code == 2);
    CHECK_FALSE(fs::exists("x.vtk"));
  }
}

TEST_CASE("cli improve and optimize: --no-block-slides and --no-block-slides-in-rounds reach the block moves",
          "[optimize][cli]") {
  // The snapped 12^3 polycrystal of seed 44 (test_improve.cpp): block moves
  // that slide boundary vertices take it to the target, in every
  // optimisation (the default) or in the polish alone; interior block moves
  // alone stop at 0.1688 (measured 2026-12-24).
  std::vector<Point_3d> seeds;
  Hex_mesh_data m = make_voronoi_polycrystal(12, 8, 44, &seeds);
  snap_to_voronoi_interfaces(m, seeds, 0.05, 2, 0.75);
  const fs::path in = scratch() / "slides.vtk", out = scratch() / "slides_out.vtk",
                 rep = scratch() / "slides.json";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  auto count = [](const std::string& text, const std::string& key) {
    std::size_t n = 0;
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) ++n;
    return n;
  };
  const Run with = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --report " + rep.string());
  CAPTURE(with.out, with.err);
  CHECK(with.code == 0);
  const std::size_t everywhere = count(slurp(rep), "block slides");
  const Run polish = run_cli("improve " + in.string() + " -o " + out.string() +
                             " --quiet --no-block-slides-in-rounds --report " + rep.string());
  CAPTURE(polish.out, polish.err);
  CHECK(polish.code == 0);
  const std::size_t in_polish = count(slurp(rep), "block slides");
  CHECK(in_polish > 0);  // the polish's message
  CHECK(everywhere > in_polish);  // the rounds' messages too
  const Run without = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --no-block-slides --report " +
                              rep.string());
  CAPTURE(without.out, without.err);
  CHECK(without.code == 3);
  CHECK(count(slurp(rep), "block slides") == 0);
  // hexflow optimize: the threshold line counts the slides, none with the flag.
  const Run opt = run_cli("optimize " + in.string() + " -o " + out.string() + " --no-block-slides");
  CAPTURE(opt.out);
  CHECK(opt.out.find("block slides 0,") != std::string::npos);
}

TEST_CASE("cli improve and optimize: --junction-radius lets the fixed vertices move, 0 keeps them, bad values are refused",
          "[optimize][cli][junction]") {
  // A snapped voxel polycrystal (10^3, 6 grains): inverted corners where its
  // curves meet flat at the junctions.
  Hex_mesh_data m = snapped_polycrystal_10();
  const fs::path in = scratch() / "junctions.vtk", out = scratch() / "junctions_out.vtk",
                 still = scratch() / "junctions_still.vtk";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  // The optimiser alone (measured: 268 -> 27 negative hex corners with the
  // junctions moving, 37 with them fixed).
  const Run moving = run_cli("optimize " + in.string() + " -o " + out.string());
  const Run fixed = run_cli("optimize " + in.string() + " -o " + still.string() + " --junction-radius 0");
  CAPTURE(moving.out, fixed.out);
  CHECK(moving.code == 3);
  CHECK(fixed.code == 3);
  // the junction moves of the stage lines, summed
  auto junction_moves = [](const std::string& text) {
    const std::string key = "junction moves ";
    unsigned long n = 0;
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1))
      n += std::stoul(text.substr(at + key.size()));
    return n;
  };
  CHECK(junction_moves(moving.out) > 0);
  CHECK(junction_moves(fixed.out) == 0);
  Hex_mesh_data a, b;
  REQUIRE(read_hex_mesh(out.string(), a).ok());
  REQUIRE(read_hex_mesh(still.string(), b).ok());
  CHECK(negative_corners(a) < negative_corners(b));
  // improve: the optimiser's stages say how many junction moves they made
  const fs::path rep = scratch() / "junctions.json";
  const Run improved = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --fairing-rounds 1 --report " +
                               rep.string());
  CHECK((improved.code == 0 || improved.code == 3));
  CHECK(slurp(rep).find(" junction moves, ") != std::string::npos);
  const Run improved0 = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --fairing-rounds 1 --report " +
                                rep.string() + " --junction-radius 0");
  CHECK((improved0.code == 0 || improved0.code == 3));
  CHECK(slurp(rep).find(" junction moves, ") == std::string::npos);
  for (const char* bad : {"--junction-radius -0.1", "--junction-radius 1.5", "--junction-radius x"}) {
    CHECK(run_cli("optimize " + in.string() + " -o x.vtk " + bad).code == 2);
    CHECK(run_cli("improve " + in.string() + " -o x.vtk " + bad).code == 2);
    CHECK_FALSE(fs::exists("x.vtk"));
  }
}

TEST_CASE("cli optimize: --kink-radius lets curve vertices at flat quad doublets leave their curve, 0 keeps them",
          "[optimize][cli][kink]") {
  // The snapped polycrystal of the junction test (measured with the
  // optimiser alone: 13 / 0 negative hex / quad corners with the kinks, 27 / 2
  // without; test_optimize_stages.cpp).
  Hex_mesh_data m = snapped_polycrystal_10();
  const fs::path in = scratch() / "kinks.vtk", out = scratch() / "kinks_out.vtk", still = scratch() / "kinks_still.vtk",
                 rep = scratch() / "kinks.json";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  const Run kinked = run_cli("optimize " + in.string() + " -o " + out.string() + " --report " + rep.string());
  CAPTURE(kinked.out);
  CHECK(kinked.code == 3);
  const unsigned long moves = summed(slurp(rep), "\"kink_moves\": ");
  auto kink_moves = [](const std::string& text) { return summed(text, "kink moves "); };  // of the stage lines
  CHECK(moves > 0);
  CHECK(kink_moves(kinked.out) == moves);
  const Run sliding = run_cli("optimize " + in.string() + " -o " + still.string() + " --kink-radius 0");
  CAPTURE(sliding.out);
  CHECK(sliding.code == 3);
  CHECK(kink_moves(sliding.out) == 0);
  Hex_mesh_data a, b;
  REQUIRE(read_hex_mesh(out.string(), a).ok());
  REQUIRE(read_hex_mesh(still.string(), b).ok());
  CHECK(negative_corners(a) < negative_corners(b));
  for (const char* bad : {"--kink-radius -0.1", "--kink-radius 1.5", "--kink-radius x"}) {
    const Run r = run_cli("optimize " + in.string() + " -o x.vtk " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--kink-radius"));
    CHECK_FALSE(fs::exists("x.vtk"));
  }
}

TEST_CASE("cli optimize: --release-radius lets interface vertices with a bad hex corner leave their patch, 0 keeps them",
          "[optimize][cli][release]") {
  // The snapped polycrystal of the kink test (measured with the optimiser
  // alone: no negative corner with the release, 13 / 0 negative hex / quad
  // corners without; test_optimize_stages.cpp).
  Hex_mesh_data m = snapped_polycrystal_10();
  const fs::path in = scratch() / "release.vtk", out = scratch() / "release_out.vtk",
                 still = scratch() / "release_still.vtk", rep = scratch() / "release.json";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  const Run released = run_cli("optimize " + in.string() + " -o " + out.string() + " --report " + rep.string());
  CAPTURE(released.out);
  CHECK(released.code == 3);
  const unsigned long moves = summed(slurp(rep), "\"release_moves\": ");
  auto release_moves = [](const std::string& text) { return summed(text, "release moves "); };  // of the stage lines
  CHECK(moves > 0);
  CHECK(release_moves(released.out) == moves);
  const Run sliding = run_cli("optimize " + in.string() + " -o " + still.string() + " --release-radius 0");
  CAPTURE(sliding.out);
  CHECK(sliding.code == 3);
  CHECK(release_moves(sliding.out) == 0);
  Hex_mesh_data a, b;
  REQUIRE(read_hex_mesh(out.string(), a).ok());
  REQUIRE(read_hex_mesh(still.string(), b).ok());
  CHECK(negative_corners(a) == 0);
  CHECK(negative_corners(b) > 0);
  for (const char* bad : {"--release-radius -0.1", "--release-radius 1.5", "--release-radius x"}) {
    for (const char* command : {"optimize ", "improve "}) {
      const Run r = run_cli(command + in.string() + " -o x.vtk " + bad);
      CHECK(r.code == 2);
      CHECK_THAT(r.err, Catch::Contains("--release-radius"));
      CHECK_FALSE(fs::exists("x.vtk"));
    }
  }
}

TEST_CASE("cli optimize and improve: --target-cond and --no-condition-moves reach the condition moves, bad values are refused",
          "[optimize][cli][condition]") {
  // `hexflow generate voronoi --n 12 --grains 6 --seed 4` through `improve`
  // with one optimisation round and without the condition moves: every
  // scaled Jacobian at the target, an edge of 0.0094 with a condition number
  // of 142.9 (measured; the fixture of test_optimize_stages.cpp). With the
  // default two rounds the second round's global flow lengthens that edge
  // too (largest condition number 33.4, measured 2026-12-24).
  Hex_mesh_data m = make_voronoi_polycrystal(12, 6, 4);
  const fs::path in = scratch() / "cond.vtk", mid = scratch() / "cond_mid.vtk", out = scratch() / "cond_out.vtk",
                 rep = scratch() / "cond.json";
  REQUIRE(write_hex_mesh(in.string(), m).ok());
  auto largest_condition = [](const fs::path& p) {
    Hex_mesh_data d;
    REQUIRE(read_hex_mesh(p.string(), d).ok());
    double c = 0;
    for (std::size_t h = 0; h < d.hexes.size(); ++h)
      for (double x : hex_corner_metrics(hex_points(d, static_cast<Index>(h))).condition) c = std::max(c, x);
    return c;
  };
  const Run without = run_cli("improve " + in.string() + " -o " + mid.string() +
                              " --quiet --no-condition-moves --optimization-rounds 1 --report " + rep.string());
  CAPTURE(without.out);
  CHECK(without.code == 3);
  const std::string without_report = slurp(rep);
  CHECK_THAT(without_report, Catch::Contains("largest condition number"));
  CHECK_THAT(without_report, !Catch::Contains("condition moves"));
  CHECK(largest_condition(mid) > 100);
  // optimize on that result: the condition moves lower it to the target,
  // counted on the stage lines and in the report; --target-cond 0: none.
  const Run lowered = run_cli("optimize " + mid.string() + " -o " + out.string() + " --report " + rep.string());
  CAPTURE(lowered.out);
  const unsigned long moves = summed(slurp(rep), "\"condition_moves\": ");
  CHECK(moves > 0);
  CHECK(summed(lowered.out, "condition moves ") == moves);
  CHECK(largest_condition(out) <= 100);
  const Run off = run_cli("optimize " + mid.string() + " -o " + out.string() + " --target-cond 0");
  CAPTURE(off.out);
  CHECK(summed(off.out, "condition moves ") == 0);
  CHECK(largest_condition(out) > 100);
  // improve with them (the default): they run in its optimiser stages.
  const Run with = run_cli("improve " + in.string() + " -o " + out.string() + " --quiet --report " + rep.string());
  CAPTURE(with.out);
  CHECK_THAT(slurp(rep), Catch::Contains("condition moves"));
  CHECK(largest_condition(out) <= 100);
  for (const char* bad : {"--target-cond 0.5", "--target-cond -1", "--target-cond x"}) {
    const Run r = run_cli("optimize " + mid.string() + " -o x.vtk " + bad);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--target-cond"));
    CHECK_FALSE(fs::exists("x.vtk"));
  }
}
