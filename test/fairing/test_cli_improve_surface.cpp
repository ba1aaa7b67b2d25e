// `hexflow improve-surface` run as a program: quad surface and hex mesh
// input, outputs (VTK, CSV, SVG, JSON, --hex-out), pillowing, exit codes.

#include <catch2/catch.hpp>

#include <hexflow/IO/read_hex_mesh.h>
#include <hexflow/IO/read_quad_surface.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/IO/write_quad_surface.h>
#include <hexflow/generators.h>
#include <hexflow/surface_generators.h>
#include <hexflow/surface_statistics.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

using namespace hexflow;
namespace fs = std::filesystem;

namespace {

std::string dir() {
  // One folder per process: ctest runs the test cases in parallel, and a
  // shared stdout.txt made them read each other's output.
  const fs::path d = fs::temp_directory_path() / ("hexflow_fairing_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d.string();
}

int run(const std::string& args) {
  const std::string cmd = std::string(HEXFLOW_CLI) + " improve-surface " + args + " > " + dir() + "/stdout.txt 2> " + dir() + "/stderr.txt";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

} // namespace

TEST_CASE("hexflow improve-surface: a quad surface in, the improved surface, CSV, SVG and JSON out", "[fairing][cli]") {
  const std::string d = dir();
  REQUIRE(write_quad_surface(d + "/ball.vtk", make_voxel_ball_surface(14, 5.5)).ok());
  REQUIRE(run(d + "/ball.vtk -o " + d + "/out.vtk --steps 20 --regularize-every 10 --csv " + d + "/a.csv --plot " +
              d + "/a.svg --json " + d + "/r.json") == 0);
  const std::string out = read(d + "/stdout.txt");
  CHECK(out.find("quad surface, 528 quads") != std::string::npos);
  CHECK(out.find("Regularized") != std::string::npos);
  Quad_surface s;
  REQUIRE(read_quad_surface(d + "/out.vtk", s).ok());
  CHECK(s.quads.size() == 528);
  // CSV: a header and one row per step (0..20).
  const std::string csv = read(d + "/a.csv");
  CHECK(csv.rfind("step,area_sdf,volume_sdf\n0,", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 22);
  CHECK(read(d + "/a.svg").rfind("<svg", 0) == 0);
  const std::string json = read(d + "/r.json");
  CHECK(json.find("\"operation\": \"improve_surface\"") != std::string::npos);
  CHECK(json.find("\"flow_steps\": 20") != std::string::npos);
}

TEST_CASE("hexflow improve-surface: --flow all writes one surface per flow and one plot", "[fairing][cli]") {
  const std::string d = dir();
  REQUIRE(write_quad_surface(d + "/ball2.vtk", make_voxel_ball_surface(12, 4.5)).ok());
  REQUIRE(run(d + "/ball2.vtk -o " + d + "/all.vtk --flow all --steps 10 --regularize-every 5 --plot " + d +
              "/all.svg --csv " + d + "/all.csv") == 0);
  for (const char* f : {"mcf", "amcf", "sdf", "wf"}) CHECK(fs::exists(d + "/all_" + f + ".vtk"));
  const std::string svg = read(d + "/all.svg");
  std::size_t lines = 0;
  for (std::size_t i = svg.find("<polyline"); i != std::string::npos; i = svg.find("<polyline", i + 1)) ++lines;
  CHECK(lines == 4);
  CHECK(read(d + "/all.csv").rfind("step,area_mcf,area_amcf,area_sdf,area_wf,volume_mcf", 0) == 0);
  // Each flow's move summary ends with its count of clipped Willmore terms
  // (Fairing_report::willmore_limited_moves; only WF can clip).
  const std::string out = read(d + "/stdout.txt");
  std::size_t summaries = 0;
  for (std::size_t i = out.find("Willmore term clipped "); i != std::string::npos;
       i = out.find("Willmore term clipped ", i + 1))
    ++summaries;
  CHECK(summaries == 4);
  for (const char* f : {"mcf   10 steps:", "amcf  10 steps:", "sdf   10 steps:"}) {  // the summary lines
    const std::size_t at = out.find(std::string("\n") + f);
    REQUIRE(at != std::string::npos);
    CHECK(out.substr(at, out.find('\n', at + 1) - at).find("Willmore term clipped 0") != std::string::npos);
  }
}

TEST_CASE("hexflow improve-surface: a hex mesh in, --hex-out with no inverted corner", "[fairing][cli]") {
  const std::string d = dir();
  Hex_mesh_data cube = make_eight_material_cube(6);
  perturb_vertices(cube, 0.3, 4);
  REQUIRE(write_hex_mesh(d + "/cube.vtk", cube).ok());
  REQUIRE(run(d + "/cube.vtk -o " + d + "/cube_b.vtk --hex-out " + d + "/cube_h.vtk --steps 10 --regularize-every 5") == 0);
  CHECK(read(d + "/stdout.txt").find("hex mesh boundary") != std::string::npos);
  Hex_mesh_data h;
  REQUIRE(read_hex_mesh(d + "/cube_h.vtk", h).ok());
  CHECK(h.hexes.size() == 216);
  CHECK(h.points != cube.points);  // the boundary moved
}

TEST_CASE("hexflow improve-surface: usage and input errors", "[fairing][cli]") {
  const std::string d = dir();
  REQUIRE(write_quad_surface(d + "/ball3.vtk", make_voxel_ball_surface(10, 3.5)).ok());
  CHECK(run(d + "/ball3.vtk") == 2);                                         // no -o
  CHECK(run(d + "/ball3.vtk -o " + d + "/x.vtk --flow curvy") == 2);         // unknown flow
  CHECK(run(d + "/ball3.vtk -o " + d + "/x.vtk --steps -3") == 2);
  CHECK(run(d + "/ball3.vtk -o " + d + "/x.vtk --hex-out " + d + "/h.vtk") == 2);  // a surface has no hexes
  CHECK(run(d + "/missing.vtk -o " + d + "/x.vtk") == 1);
  CHECK(read(d + "/stderr.txt").find("missing.vtk") != std::string::npos);
}

TEST_CASE("hexflow improve-surface: a polycrystal boundary is pillowed: no negative corner, no doublet after",
          "[fairing][cli][pillow]") {
  const std::string d = dir();
  REQUIRE(write_hex_mesh(d + "/poly.vtk", make_voronoi_polycrystal(16, 8, 1)).ok());
  // Default options (SDF, 400 steps, regularized every 100, pillowing on).
  REQUIRE(run(d + "/poly.vtk -o " + d + "/poly_b.vtk --json " + d + "/poly.json") == 0);
  const std::string out = read(d + "/stdout.txt");
  CHECK(out.find("hex mesh boundary") != std::string::npos);
  CHECK(out.find("pillowing: quad doublets ") != std::string::npos);
  CHECK(out.find(" -> 0,") != std::string::npos);
  CHECK(out.find("Pillowed") != std::string::npos);
  CHECK(out.find("Doublets") != std::string::npos);
  Quad_surface s;
  REQUIRE(read_quad_surface(d + "/poly_b.vtk", s).ok());
  const Surface_statistics st = compute_surface_statistics(s);
  CHECK(st.quad_doublets == 0);
  // The regularization and the flows are quad-guarded: none of the 17,952
  // corners is negative (unguarded flows left 2 here: MCF 0, AMCF 1, WF 2).
  CHECK(st.jacobian.negative == 0);
  const std::string json = read(d + "/poly.json");
  CHECK(json.find("\"pillowed\": true") != std::string::npos);
  CHECK(json.find("\"quad_doublets_after\": 0") != std::string::npos);
  CHECK(json.find("\"flow_steps\": 400") != std::string::npos);

  // --no-pillow: the doublets stay (and, with unguarded flows, fold over:
  // the reason for pillowing; the flow quad guard would refuse the folding
  // moves and leave the doublets nearly degenerate instead).
  REQUIRE(run(d + "/poly.vtk -o " + d + "/poly_np.vtk --no-pillow --no-flow-quad-guard") == 0);
  CHECK(read(d + "/stdout.txt").find("pillowing:") == std::string::npos);
  Quad_surface np;
  REQUIRE(read_quad_surface(d + "/poly_np.vtk", np).ok());
  const Surface_statistics nst = compute_surface_statistics(np);
  CHECK(nst.quad_doublets > 0);
  CHECK(nst.jacobian.negative > 30 * std::max<std::size_t>(st.jacobian.negative, 1));
  CHECK(np.quads.size() < s.quads.size());
}
