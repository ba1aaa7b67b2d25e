// hexflow optimize as a user meets it: exit codes, tables, the written mesh and report.

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/quality.h>

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace hexflow;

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
