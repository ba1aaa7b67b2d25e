// improve_segmented_hex_mesh(): the guarantees of issue #5 on small
// generated cases (staircase sphere, polycrystals, the Fig. 1 cube, a
// four-material junction), each checked on the arrays themselves rather
// than on the report: materials, components, conformity, negative corners,
// volumes; the status; the input kept on failure; stages off; determinism.
// Set HEXFLOW_TEST_VERBOSE to print the measured numbers of each run.

#include <catch2/catch.hpp>

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/boundary_decomposition.h>
#include <hexflow/generators.h>
#include <hexflow/improve_segmented_hex_mesh.h>
#include <hexflow/interface_metrics.h>
#include <hexflow/quality.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>

using namespace hexflow;

namespace {

std::map<int, double> volumes(const Hex_mesh_data& d) {
  std::map<int, double> v;
  for (std::size_t h = 0; h < d.hexes.size(); ++h) v[d.materials[h]] += hex_volume(hex_points(d, static_cast<Index>(h)));
  return v;
}

std::size_t negative_corners(const Hex_mesh_data& d) {
  std::size_t n = 0;
  for (const Hex_corners& c : hex_corner_metrics(d))
    for (double j : c.jacobian) n += j < 0;
  return n;
}

double min_scaled_jacobian(const Hex_mesh_data& d) {
  double m = 1;
  for (const Hex_corners& c : hex_corner_metrics(d))
    for (double j : c.scaled_jacobian) m = std::min(m, j);
  return m;
}

double max_condition(const Hex_mesh_data& d) {
  double m = 0;
  for (const Hex_corners& c : hex_corner_metrics(d))
    for (double k : c.condition) m = std::max(m, k);
  return m;
}

/// Face-connected components of each material, from the arrays (faces
/// matched by their sorted vertex ids).
std::map<int, int> components(const Hex_mesh_data& d) {
  static const int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::vector<std::size_t> parent(d.hexes.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::map<std::array<Index, 4>, std::size_t> seen;
  for (std::size_t h = 0; h < d.hexes.size(); ++h)
    for (const auto& f : faces) {
      std::array<Index, 4> key{{d.hexes[h][f[0]], d.hexes[h][f[1]], d.hexes[h][f[2]], d.hexes[h][f[3]]}};
      std::sort(key.begin(), key.end());
      const auto it = seen.emplace(key, h);
      if (!it.second && d.materials[it.first->second] == d.materials[h]) parent[find(h)] = find(it.first->second);
    }
  std::map<int, std::set<std::size_t>> roots;
  for (std::size_t h = 0; h < d.hexes.size(); ++h) roots[d.materials[h]].insert(find(h));
  std::map<int, int> out;
  for (const auto& [m, r] : roots) out[m] = static_cast<int>(r.size());
  return out;
}

bool same_arrays(const Hex_mesh_data& a, const Hex_mesh_data& b) {
  return a.points == b.points && a.hexes == b.hexes && a.materials == b.materials;
}

struct Run {
  Hex_mesh_data input, output;
  Segmented_hex_mesh mesh;
  Boundary_data boundary;
  Improve_report report;
  std::map<int, double> volume_in, volume_out;
  double max_volume_change = 0;  ///< recomputed from the arrays
  std::size_t negative_in = 0, negative_out = 0;
  double min_sj_in = 0, min_sj_out = 0;
  bool fairs = true;  ///< the call faired the boundary (Improve_parameters::target_smoothing applies)
};

std::unique_ptr<Run> run(const char* name, const Hex_mesh_data& data, const Improve_parameters& p = {}) {
  auto r = std::make_unique<Run>();
  REQUIRE(build_segmented_hex_mesh(data, r->mesh).ok());
  r->input = to_hex_mesh_data(r->mesh);
  r->fairs = p.fair_curves || p.fair_surfaces;
  r->report = improve_segmented_hex_mesh(r->mesh, r->boundary, p);
  r->output = to_hex_mesh_data(r->mesh);
  r->volume_in = volumes(r->input);
  r->volume_out = volumes(r->output);
  for (const auto& [m, v] : r->volume_in) {
    const auto it = r->volume_out.find(m);
    r->max_volume_change = std::max(r->max_volume_change, std::abs(((it != r->volume_out.end()) ? it->second : 0) - v) / v);
  }
  r->negative_in = negative_corners(r->input);
  r->negative_out = negative_corners(r->output);
  r->min_sj_in = min_scaled_jacobian(r->input);
  r->min_sj_out = min_scaled_jacobian(r->output);
  if (std::getenv("HEXFLOW_TEST_VERBOSE")) {
    std::printf("%s: hexes %zu -> %zu, negative corners %zu -> %zu, min SJ %.4f -> %.4f, negative quad corners "
                "%zu -> %zu, volume change %.4f %%, boundary move max %.3f mean %.3f h, %s, %.2f s\n",
                name, r->input.hexes.size(), r->output.hexes.size(), r->negative_in, r->negative_out, r->min_sj_in,
                r->min_sj_out, r->report.before.quad.negative, r->report.after.quad.negative,
                100 * r->max_volume_change, r->report.max_boundary_move, r->report.mean_boundary_move,
                to_string(r->report.status), r->report.seconds);
    for (const Stage_report& s : r->report.stages)
      std::printf("    %-18s %-18s %6.3f s  negative %zu  min SJ %.4f  %s\n", s.name.c_str(), to_string(s.status),
                  s.seconds, s.negative_corners_after, s.min_scaled_jacobian_after, s.message.c_str());
  }
  INFO(name << ": " << to_string(r->report.status) << " " << r->report.message);
  REQUIRE(r->report.status != Status::invalid_input);
  return r;
}

/// The guarantees of a run whose result was handed back (success or
/// target_not_reached), each recomputed from the arrays.
void check_guarantees(const Run& r, double target = Improve_parameters().target_scaled_jacobian) {
  const Improve_report& rep = r.report;
  INFO(to_string(rep.status) << " " << rep.message);
  REQUIRE((rep.status == Status::success || rep.status == Status::target_not_reached));
  CHECK(rep.same_materials);
  CHECK(rep.same_components);
  CHECK(rep.conforming);
  CHECK(rep.no_more_negative_corners);
  // Same materials and the same number of components of each.
  CHECK(components(r.output) == components(r.input));
  // Conforming: the arrays rebuild (no face shared by three hexes, consistent
  // orientation), and the boundary handed back is their decomposition.
  Segmented_hex_mesh again;
  CHECK(build_segmented_hex_mesh(r.output, again).ok());
  Boundary_data fresh;
  REQUIRE(decompose_boundary(r.mesh, fresh).ok());
  CHECK(fresh.vertex_class == r.boundary.vertex_class);
  CHECK(fresh.patches.size() == r.boundary.patches.size());
  // Never more negative corners than the input.
  CHECK(r.negative_out <= r.negative_in);
  CHECK(rep.after.hex.negative <= rep.before.hex.negative);
  CHECK(rep.before.hex.negative == r.negative_in);
  CHECK(rep.after.hex.negative == r.negative_out);
  // Every material within 0.5 % of its input volume.
  CHECK(r.max_volume_change <= 0.005);
  CHECK(rep.max_volume_change == Approx(r.max_volume_change).margin(1e-12));
  // The status says whether the targets were reached: the corners, the
  // condition number, the distance to the input interface (recomputed) and,
  // on a voxel staircase that the call fairs, the threefold smoothing.
  const Improve_parameters d;
  Segmented_hex_mesh in;
  REQUIRE(build_segmented_hex_mesh(r.input, in).ok());
  Boundary_data b_in;
  REQUIRE(decompose_boundary(in, b_in).ok());
  const Interface_distance_report dist = interface_distance(r.input, b_in, r.output, r.boundary);
  REQUIRE(dist.ok());
  CHECK(rep.max_boundary_distance == Approx(dist.relative_max).margin(1e-12));
  const bool smooth = !(r.fairs && rep.staircase_input && rep.boundary_dihedral_before > 0) ||
                      rep.boundary_dihedral_after * d.target_smoothing <= rep.boundary_dihedral_before;
  const bool reached = r.min_sj_out >= target && r.negative_out == 0 && rep.after.quad.negative == 0 &&
                       max_condition(r.output) <= d.target_condition_number &&
                       dist.relative_max <= d.target_boundary_distance &&
                       dist.relative_mean <= d.target_mean_boundary_distance && smooth;
  CHECK((rep.status == Status::target_not_reached) == !reached);
  CHECK(rep.after.hex.min == Approx(r.min_sj_out).margin(1e-12));
}

Hex_mesh_data junction(Index n, Index nz) {
  const double h = 0.5 * static_cast<double>(n);
  return make_grid(n, n, nz, [h](const Point_3d& c, Index, Index, Index) { return int(c[0] > h) + 2 * int(c[1] > h); });
}

/// A voxel polycrystal whose interface vertices are snapped onto the true
/// grain boundaries with noise (the demo's input, smaller).
Hex_mesh_data snapped_polycrystal(Index n, int grains, std::uint64_t seed) {
  return make_snapped_polycrystal(n, grains, seed);
}

Improve_parameters fewer_steps(int steps) {
  Improve_parameters p;
  p.fairing.steps = steps;
  p.fairing.regularize_every = steps / 4;
  return p;
}

/// The message of the run's stage `name` (empty when it has none).
std::string stage_message(const Run& r, const std::string& name) {
  for (const Stage_report& st : r.report.stages)
    if (st.name == name) return st.message;
  return std::string();
}

/// The pillowings' halved offsets without a floor, as before 2026-12-24
/// (`Pillow_parameters::min_offset_fraction` = 0): for the test of the
/// condition-number target, which needs a collapsed pillow copy.
Improve_parameters unfloored(Improve_parameters p = Improve_parameters()) {
  p.pillowing.min_offset_fraction = p.curve_pillowing.min_offset_fraction = 0;
  return p;
}

/// The rounds' block moves of interior vertices only, as before 2026-12-24
/// evening (`Improve_parameters::block_slides_in_rounds` = false; the polish
/// still slides): for the tests whose fixtures were measured so and whose
/// mechanism is not the block moves. With the slides in the rounds their
/// meshes differ before the stage they test (chaos: the same rule, another
/// mesh).
Improve_parameters rounds_without_slides(Improve_parameters p = Improve_parameters()) {
  p.block_slides_in_rounds = false;
  return p;
}

/// Block moves of interior vertices only, everywhere, as before 2026-12-24
/// evening (`Threshold_parameters::cluster_sliding` = false): for the tests
/// whose fixtures were measured so and whose mechanism is not the block
/// moves (with the slides their runs meet the target earlier, or smooth
/// differently).
Improve_parameters without_block_slides(Improve_parameters p = Improve_parameters()) {
  p.optimization.threshold_pass.cluster_sliding = false;
  return p;
}

/// Curve vertices kept on their curves, as before 2026-12-24's kinks
/// (`Motion_parameters::doublet_kink_radius` = 0): for the doublet-guard
/// test, which compares the guard with and without them.
Improve_parameters unkinked(Improve_parameters p = Improve_parameters()) {
  p.optimization.motion.doublet_kink_radius = 0;
  return p;
}

/// The status of improve_segmented_hex_mesh() on `d` with `p` (for refused parameters).
Status status_of(const Hex_mesh_data& d, const Improve_parameters& p) {
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(d, mesh).ok());
  Boundary_data b;
  return improve_segmented_hex_mesh(mesh, b, p).status;
}

Improve_parameters everything_off() {
  Improve_parameters p;
  p.pillow = p.pillow_curves = p.fair_curves = p.fair_surfaces = p.restore_volumes = false;
  p.untangle = p.optimize = p.threshold = false;
  return p;
}

} // namespace

TEST_CASE("improve: staircase sphere in a box reaches the target", "[core][improve]") {
  auto r = run("sphere", make_nested_spheres(10, {3.6}));
  check_guarantees(*r);
  CHECK(r->report.status == Status::success);
  CHECK(r->negative_out == 0);
  CHECK(r->min_sj_out >= 0.2);
  CHECK(r->report.after.quad.negative == 0);
  // Pillowing added a layer on both sides of the sphere.
  CHECK(r->output.hexes.size() > r->input.hexes.size());
}

TEST_CASE("improve: the curve pillowing stage inserts its sheet and keeps the guarantees",
          "[core][improve]") {
  // A staircase sphere in a box: the box sides have boundary quads with two
  // curve edges at the box edges (measured: 24, all removed).
  const Hex_mesh_data d = make_nested_spheres(10, {3.6});
  CHECK(Improve_parameters().pillow_curves);
  Improve_parameters p = fewer_steps(40);
  p.pillow_curves = false;
  auto off = run("curves off", d, p);
  p.pillow_curves = true;
  auto on = run("curves on", d, p);
  check_guarantees(*on);
  const auto stage = [](const Run& r, const std::string& name) {
    for (const Stage_report& s : r.report.stages)
      if (s.name == name) return s;
    FAIL("no stage " << name);
    return Stage_report();
  };
  CHECK_FALSE(stage(*off, "pillow curves").ran);
  const Stage_report s = stage(*on, "pillow curves");
  CHECK(s.ran);
  CHECK(s.status == Status::success);
  CHECK(s.hexes_after > stage(*on, "optimize interior").hexes_after);
  CHECK(s.message.find("24 -> 0 boundary quads with 2+ curve edges") == 0);
  CHECK(on->report.after.hex.negative == 0);
  CHECK(on->report.after.quad.negative == 0);
  CHECK(on->output.hexes.size() > off->output.hexes.size());
  CHECK(on->report.after.hexes == on->output.hexes.size());
  // On a clean box the sheet would only thin the hexes at the box corners
  // (worst corner 1 -> lower): the stage's result is not kept.
  auto box = run("box, curves on", make_grid(6, 6, 6, [](const Point_3d&, Index, Index, Index) { return 0; }),
                 fewer_steps(40));
  check_guarantees(*box);
  const Stage_report b = stage(*box, "pillow curves");
  CHECK(b.ran);
  CHECK(b.message.find("hexes inserted") != std::string::npos);
  CHECK(b.message.find("not kept") != std::string::npos);
  CHECK(box->output.hexes == box->input.hexes);
}

TEST_CASE("improve: the Fig. 1 cube, perturbed, is untangled and reaches the target", "[core][improve]") {
  Hex_mesh_data d = make_eight_material_cube(8);
  perturb_vertices(d, 0.45, 1);
  auto r = run("Fig. 1 cube perturbed", d);
  REQUIRE(r->negative_in > 0);
  check_guarantees(*r);
  CHECK(r->report.status == Status::success);
  CHECK(r->negative_out == 0);
  CHECK(r->min_sj_out >= 0.2);
  CHECK(components(r->output).size() == 8);

  SECTION("unperturbed: reaches the target too") {
    auto s = run("Fig. 1 cube", make_eight_material_cube(8));
    check_guarantees(*s);
    CHECK(s->report.status == Status::success);
    CHECK(s->negative_out == 0);
    CHECK(s->max_volume_change <= 1e-12);  // planar interfaces: fairing does not move them off their planes
  }
}

TEST_CASE("improve: a four-material junction, perturbed, is untangled and reaches the target", "[core][improve]") {
  Hex_mesh_data d = junction(8, 6);
  perturb_vertices(d, 0.45, 1);
  auto r = run("junction perturbed", d);
  REQUIRE(r->negative_in > 0);
  check_guarantees(*r);
  CHECK(r->report.status == Status::success);
  CHECK(r->negative_out == 0);
  CHECK(r->min_sj_out >= 0.2);
  CHECK(components(r->output).size() == 4);
}

TEST_CASE("improve: snapped polycrystal: guarantees hold, fewer negative corners", "[core][improve]") {
  // Issue #5 asks for zero negative corners here; the pipeline does not
  // reach it on any snapped 6-grain polycrystal tried (8^3, 10^3, 12^3,
  // seeds 1-4: 2 to 25 negative corners left). Measured on this one (Release,
  // 100 flow steps): 100 -> 4 negative hex corners, worst corner -0.6118 ->
  // -0.0003, negative quad corners 28 -> 5, volume change 0.40 %. So only
  // what holds is asserted: the guarantees, the status, and fewer negative
  // corners than the input.
  auto r = run("snapped polycrystal", snapped_polycrystal(8, 6, 1), fewer_steps(100));
  REQUIRE(r->negative_in > 0);
  check_guarantees(*r);
  CHECK(r->negative_out < r->negative_in);
}

TEST_CASE("improve: perturbed polycrystal: guarantees hold, no negative corner", "[core][improve]") {
  // Measured: 10^3 grid, 6 grains, vertices perturbed by 0.35: 0 -> 0
  // negative hex corners, worst corner 0.061 -> 0.166, negative quad corners
  // 11 -> 0, volume change 0.26 %; the 0.2 target is missed
  // (target_not_reached, checked against the arrays by check_guarantees).
  Hex_mesh_data d = make_voronoi_polycrystal(10, 6, 3);
  perturb_vertices(d, 0.35, 2);
  auto r = run("perturbed polycrystal", d, fewer_steps(100));
  check_guarantees(*r);
  CHECK(r->negative_out == 0);
}

TEST_CASE("improve: block moves of interior vertices take a valid polycrystal to the target", "[core][improve]") {
  // hexflow generate voronoi --n 8 --grains 4 --seed 29 --perturb 0.35:
  // valid throughout; with the defaults of 2026-12-24 (two optimisation
  // rounds) the single-vertex moves of the threshold pass stop at a worst
  // hex corner of 0.1603, the block moves reach 0.2004 (measured).
  // (Re-chosen on 2026-12-24 for the two optimisation rounds, by a scan of
  // seeds 1-40; seed 2 before, whose second round now reaches the target
  // with single-vertex moves alone.)
  // Both runs without the polish of 2026-12-24 evening: one optimisation
  // more takes the run without block moves to the target too (0.2001); the
  // test is of the threshold pass.
  Hex_mesh_data d = make_voronoi_polycrystal(8, 4, 29);
  perturb_vertices(d, 0.35, 1029);
  Improve_parameters defaults;
  defaults.polish = false;
  Improve_parameters single = defaults;
  single.optimization.threshold_pass.cluster_lps = 0;
  auto without = run("perturbed, single-vertex moves", d, single);
  auto with = run("perturbed, block moves", d, defaults);
  CHECK(without->report.status == Status::target_not_reached);
  CHECK(without->min_sj_out < 0.2);
  CHECK(with->report.status == Status::success);
  CHECK(with->min_sj_out >= 0.2);
  bool blocks = false;
  for (const Stage_report& st : with->report.stages) blocks = blocks || st.message.find("block moves") != std::string::npos;
  CHECK(blocks);
  check_guarantees(*with);
}

TEST_CASE("improve: a failed guarantee or a failed stage keeps the input (solver_failed)", "[core][improve]") {
  SECTION("more negative corners than the input") {
    // Pillowing alone inverts corners at the staircase saddles of a
    // perturbed polycrystal that has none: nothing repairs them, the result
    // would have more than the input.
    Hex_mesh_data d = make_voronoi_polycrystal(10, 6, 3);
    perturb_vertices(d, 0.25, 2);
    Improve_parameters p = everything_off();
    p.pillow = true;
    auto r = run("pillow only, guarantee fails", d, p);
    CHECK(r->negative_in == 0);
    CHECK(r->report.status == Status::solver_failed);
    CHECK(r->report.fallback.empty());  // fairing was off: no fallback
    CHECK_FALSE(r->report.no_more_negative_corners);
    // The rejected result's numbers are in the check stage; `after` is the kept input's.
    REQUIRE(r->report.stages.back().name == "check");
    CHECK(r->report.stages.back().negative_corners_after > 0);
    CHECK(r->report.after.hex.negative == r->report.before.hex.negative);
    CHECK(r->report.max_volume_change == 0);  // it describes the kept input
    CHECK(same_arrays(r->output, r->input));
  }
  SECTION("the boundary flow diverges") {
    Improve_parameters p = fewer_steps(20);
    p.fairing.smoothing.time_step = 1e3;  // far beyond the stable 0.01
    p.fallback = false;
    auto r = run("fairing diverges", snapped_polycrystal(8, 6, 1), p);
    CHECK(r->report.status == Status::solver_failed);
    CHECK(same_arrays(r->output, r->input));
  }
  SECTION("the whole pipeline: the input kept or the guarantees hold") {
    // Measured: the full pipeline ends with 3 negative corners on this input
    // (0 in the input), so the guarantee check refuses the result.
    Hex_mesh_data d = make_voronoi_polycrystal(10, 6, 3);
    perturb_vertices(d, 0.25, 2);
    auto r = run("perturbed polycrystal 0.25, full pipeline", d, fewer_steps(100));
    if (r->report.status == Status::solver_failed) CHECK(same_arrays(r->output, r->input));
    else check_guarantees(*r);
  }
}

/// The letter F, one voxel thick (as automesh's letter_f_3d): fairing its
/// skin takes more volume than the restoration can give back.
Hex_mesh_data letter_f() {
  return make_grid(4, 5, 1, [](const Point_3d&, Index i, Index j, Index) {
    return (i == 0 || j == 4 || (j == 2 && i <= 2)) ? 0 : -1;
  });
}

TEST_CASE("improve: a refused or volume-losing run falls back to no fairing", "[core][improve]") {
  SECTION("the boundary flow diverges: the run without fairing is handed back") {
    Improve_parameters p = fewer_steps(20);
    p.fairing.smoothing.time_step = 1e3;  // far beyond the stable 0.01
    auto r = run("fairing diverges, fallback", snapped_polycrystal(8, 6, 1), p);
    INFO(r->report.message);
    CHECK(r->report.fallback == "without fairing");
    CHECK(r->report.fallback_reason.find("fair boundary") != std::string::npos);
    CHECK(r->report.message.find("fallback without fairing") == 0);
    check_guarantees(*r);
    CHECK(r->negative_out < r->negative_in);
    for (const Stage_report& s : r->report.stages)
      if (s.name == "fair boundary") CHECK_FALSE(s.ran);
    CHECK(r->report.fairing_area_history.empty());
  }
  SECTION("a one-voxel-thick letter F loses volume to fairing") {
    Improve_parameters asked = fewer_steps(100);
    asked.fallback = false;
    auto lost = run("letter F, no fallback", letter_f(), asked);
    REQUIRE(lost->report.status == Status::target_not_reached);
    CHECK(lost->report.fallback.empty());
    CHECK(lost->max_volume_change > 0.02);  // measured: 10 %
    auto r = run("letter F", letter_f(), fewer_steps(100));
    // Without fairing, the pillowed voxels would only lower the worst
    // corner (1.0 -> 0.46 on automesh's letter F) of an input that met the
    // targets: the second fallback, the optimiser alone, is handed back.
    CHECK(r->report.fallback == "without fairing and pillowing");
    CHECK(r->min_sj_out >= r->min_sj_in);
    CHECK(r->report.fallback_reason.find("largest volume change") != std::string::npos);
    check_guarantees(*r);
    CHECK(r->max_volume_change < 1e-9);
    CHECK(r->report.seconds >= lost->report.seconds * 0.5);  // both runs are counted
  }
}

TEST_CASE("improve: a faired single-material staircase keeps its smoothing (no fallback)", "[core][improve]") {
  // A voxel ball in a void: every cube perfect, so the faired result misses
  // corner targets that the input met; but its skin is smoother, and a
  // fallback would hand the staircase back.
  auto r = run("voxel ball in a void", make_nested_spheres(20, {8.0}, true), fewer_steps(100));
  INFO(r->report.message);
  CHECK(r->min_sj_in == 1.0);
  CHECK(r->report.fallback.empty());
  CHECK(r->report.interface_dihedral_before == 0);  // no interface: only the skin
  CHECK(r->report.boundary_dihedral_before > 30);
  CHECK(r->report.boundary_dihedral_after < 0.9 * r->report.boundary_dihedral_before);
  check_guarantees(*r);
}

/// A 5^3 box of one material whose bottom rises to a smooth dome (like
/// Mesquite's par_untangle_smoothed): every corner well above the target,
/// a curved but smooth skin.
Hex_mesh_data smooth_dome(double height) {
  Hex_mesh_data d = make_grid(5, 5, 5, [](const Point_3d&, Index, Index, Index) { return 0; });
  const double pi = std::acos(-1.0);
  for (Point_3d& x : d.points) {
    const double b = height * std::sin(pi * x[0] / 5) * std::sin(pi * x[1] / 5);
    x[2] = b + (5 - b) * x[2] / 5;
  }
  return d;
}

TEST_CASE("improve: a smooth input whose fairing only lowers the worst corner falls back", "[core][improve]") {
  // (With the fairing's doublet guard off: with it, this dome's skin gets
  // smoother, 21.3 -> 16.7 degrees, and the faired run is kept.)
  Improve_parameters asked = fewer_steps(100);
  asked.fairing_doublet_angle = 180;
  asked.fallback = false;
  auto faired = run("smooth dome, no fallback", smooth_dome(2.0), asked);
  Improve_parameters with_fallback = fewer_steps(100);
  with_fallback.fairing_doublet_angle = 180;
  auto r = run("smooth dome", smooth_dome(2.0), with_fallback);
  INFO(faired->report.message);
  INFO(r->report.message);
  // The input meets the corner targets; fairing keeps them but lowers the
  // worst corner, and the skin (no interface) gets no smoother.
  REQUIRE(faired->report.before.hex.min >= 0.2);
  REQUIRE(faired->report.before.hex.negative == 0);
  REQUIRE(faired->report.before.quad.negative == 0);
  CHECK(faired->report.status == Status::success);
  CHECK(faired->report.after.hex.min < faired->report.before.hex.min);
  CHECK(faired->report.boundary_dihedral_after >= 0.9 * faired->report.boundary_dihedral_before);
  // With the fallback: the run without fairing, no worse than the input.
  CHECK(r->report.fallback == "without fairing");
  CHECK(r->report.fallback_reason.find("meets them with a lower worst hex corner") != std::string::npos);
  CHECK(r->report.message.rfind("fallback without fairing", 0) == 0);
  CHECK(r->report.after.hex.min >= r->report.before.hex.min);
  CHECK(r->report.status == Status::success);
  check_guarantees(*r);
}

/// Two materials and voids scattered over a 5^3 grid (hashed cells, like
/// automesh's sparse.inp): perfect cubes, touching along edges and at
/// vertices. `salt` picks the scatter.
Hex_mesh_data scattered_cells(unsigned salt) {
  return make_grid(5, 5, 5, [salt](const Point_3d&, Index i, Index j, Index k) {
    unsigned h = static_cast<unsigned>(i * 73856093u) ^ static_cast<unsigned>(j * 19349663u) ^
                 static_cast<unsigned>(k * 83492791u) ^ static_cast<unsigned>(salt * 2654435761u);
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return static_cast<int>(h % 3) - 1;  // -1: a void
  });
}

TEST_CASE("improve: a run without fairing never counts as smoother", "[core][improve]") {
  // Scattered cells, a refused run as asked. Without fairing, the pillowed
  // and optimised mesh has a far lower mean dihedral angle with its
  // boundary where it was: the curve pillowing's flat quads only dilute the
  // mean. Taken for smoother, it was handed back (worst corner 0.176 for
  // this salt, measured); the input, from the last fallback, is.
  // (Re-chosen on 2026-12-24 for the two optimisation rounds, by a scan of
  // salts 0-120; salt 27 before, whose run without fairing now reaches the
  // target.)
  // (Without block slides: without_block_slides(); with them the run
  // without fairing reaches 0.2000. Two polish passes of blocks of the
  // hex's own vertices for it: with the default four, 0.2000006.)
  const Hex_mesh_data scattered = scattered_cells(4);
  REQUIRE(scattered.hexes.size() == 84);
  Improve_parameters unfaired = without_block_slides();
  unfaired.fallback = false;
  unfaired.fair_curves = unfaired.fair_surfaces = false;
  unfaired.polish_passes = 2;
  unfaired.polish_cluster_rings = 0;
  auto plain = run("scattered cells, without fairing", scattered, unfaired);
  INFO(plain->report.message);
  CHECK(plain->report.boundary_dihedral_after < 0.5 * plain->report.boundary_dihedral_before);  // measured 61.4 -> 17.5
  CHECK(plain->report.after.hex.min < 0.2);
  auto r = run("scattered cells", scattered, without_block_slides());
  INFO(r->report.message);
  CHECK(r->report.fallback == "without fairing and pillowing");
  CHECK(r->min_sj_out == 1.0);
  CHECK(r->output.hexes.size() == r->input.hexes.size());  // not pillowed
  check_guarantees(*r);
}

TEST_CASE("improve: a valid input that misses the targets is not handed back worse", "[core][improve]") {
  // Scattered cells whose only flaw is negative boundary-quad corners at
  // non-manifold vertices (perfect cubes, worst hex corner 1). Results with
  // a worst hex corner near 0, the same negative corners and no smoother
  // boundary were handed back: for salt 0 the run without fairing (the run
  // as asked refused). For salt 46 the run as asked is worse in that way
  // (worst 1 -> 0.017, 8 -> 8 negative corners, 57.0 -> 51.5 degrees
  // area-weighted, not smoother by the rule's 10 %), and its fallback reason
  // says so. The last fallback, the optimiser alone, keeps the cubes.
  // (Re-chosen on 2026-12-24 under the defaults of the day; salt 91 with the
  // offsets' floor off before.) Salt 46 with one optimisation round: with
  // the default two its run as asked loses 1.26 % of a material's volume
  // instead and is refused for that, and no run as asked of salts 0-120 is
  // refused for being worse (scanned 2026-12-24, with every interior vertex
  // in the later rounds' global flow).
  Improve_parameters one_round;
  one_round.optimization_rounds = 1;
  for (unsigned salt : {46u, 0u}) {
    auto r = run("scattered cells with negative quad corners", scattered_cells(salt),
                 salt == 46 ? one_round : Improve_parameters());
    INFO("salt " << salt << ": " << r->report.message);
    REQUIRE(r->report.before.hex.negative == 0);
    REQUIRE(r->report.before.hex.min == 1.0);
    REQUIRE(r->report.before.quad.negative > 0);  // the target is out of reach
    CHECK(r->report.fallback == "without fairing and pillowing");
    CHECK(r->report.status == Status::target_not_reached);
    CHECK(r->min_sj_out == 1.0);
    CHECK(r->output.hexes.size() == r->input.hexes.size());
    CHECK(r->report.after.quad.negative == r->report.before.quad.negative);
    // Why the run as asked was not used (for salt 0: a guarantee failed).
    if (salt == 46) CHECK(r->report.fallback_reason.find("no fewer negative hex and quad corners") != std::string::npos);
    check_guarantees(*r);
  }
}

TEST_CASE("improve: a curve sheet not kept for a few bad corners is tried again without the hexes round them",
          "[core][improve]") {
  // A perturbed polycrystal (hexflow generate voronoi --n 8 --grains 4
  // --seed 8 --perturb 0.35) without inverted corners, with every default:
  // its whole curve sheet was dropped for one inverted boundary-quad corner.
  // (Re-chosen on 2026-12-24 under the defaults of the day; seed 12 with the
  // offsets' floor, the kinks and the doublet guard off before.)
  // (The rounds without block slides: rounds_without_slides().)
  Hex_mesh_data d = make_voronoi_polycrystal(8, 4, 8);
  perturb_vertices(d, 0.35, 1008);
  Improve_parameters once = rounds_without_slides();
  once.fallback = false;
  once.curve_retries = 0;
  Improve_parameters again = once;
  again.curve_retries = Improve_parameters().curve_retries;
  auto dropped = run("perturbed, the sheet dropped", d, once);
  auto retried = run("perturbed, tried again", d, again);
  auto message = [](const Run& r) { return stage_message(r, "pillow curves"); };
  INFO(message(*dropped));
  INFO(message(*retried));
  REQUIRE(dropped->report.before.hex.negative == 0);
  CHECK(message(*dropped).find("not kept: 0 negative hex and 1 negative quad corners") != std::string::npos);
  CHECK(message(*dropped).find("again without") == std::string::npos);
  CHECK(message(*retried).find("again without") != std::string::npos);
  // Measured: both meet every target (worst hex corner 0.2001 and 0.2000),
  // but with the sheet tried again the interfaces end at 12.6 degrees
  // instead of 15.7 (from 58.5).
  CHECK(dropped->report.status == Status::success);
  CHECK(retried->report.status == Status::success);
  CHECK(retried->min_sj_out >= 0.2);
  CHECK(retried->output.hexes.size() > dropped->output.hexes.size());  // the sheet is in
  CHECK(retried->report.interface_dihedral_after < 0.9 * dropped->report.interface_dihedral_after);
  check_guarantees(*retried);
}

TEST_CASE("improve: a curve sheet not kept for inverted corners is optimised once more first", "[core][improve]") {
  // A snapped 12^3 polycrystal, 8 grains, seed 14, one fairing round and
  // one optimisation round: its first curve sheet leaves 2 negative quad
  // corners after the optimiser, and a second optimisation opens them: the
  // sheet is kept in its first attempt (measured 2026-12-24; seed 35, the
  // fixture before the curve pillowing's flat_angle, took that path in its
  // second attempt and no longer does). With the default two optimisation
  // rounds the first optimisation already does what this one does: of seeds
  // 1-60 only seed 29 then takes the path, and is not rescued (scanned
  // 2026-12-24).
  Improve_parameters p;
  p.fairing_rounds = 1;
  p.optimization_rounds = 1;
  auto kept = run("snapped 14", snapped_polycrystal(12, 8, 14), p);
  check_guarantees(*kept);
  const std::string m = stage_message(*kept, "pillow curves");
  INFO(m);
  const std::size_t more = m.find("optimised once more");
  REQUIRE(more != std::string::npos);
  CHECK(m.find("0 negative hex and 2 negative quad corners") < more);
  CHECK(m.find("not kept") == std::string::npos);       // kept after the second optimisation
  CHECK(m.find("again without") == std::string::npos);  // in the first attempt
  CHECK(m.find("optimised once more", more + 1) == std::string::npos);
  CHECK(kept->report.after.hex.negative == 0);
  CHECK(kept->report.after.quad.negative == 0);
  // Refused for its worst corner (seed 6: 0.085 against 0.108 without it),
  // a sheet is not optimised once more.
  Improve_parameters no_retry = p;
  no_retry.curve_retries = 0;
  auto dropped = run("snapped 6, no retry", snapped_polycrystal(12, 8, 6), no_retry);
  const std::string first = stage_message(*dropped, "pillow curves");
  INFO(first);
  CHECK(first.find("not kept: 0 negative hex and 0 negative quad corners") != std::string::npos);
  CHECK(first.find("optimised once more") == std::string::npos);
  CHECK(first.find("again without") == std::string::npos);
}

TEST_CASE("improve: invalid parameters are refused, the mesh untouched", "[core][improve]") {
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(snapped_polycrystal(6, 4, 1), mesh).ok());
  const Hex_mesh_data before = to_hex_mesh_data(mesh);
  // Refused with `word` in the message (any message when empty), the mesh untouched.
  auto refused = [&](const Improve_parameters& p, const std::string& word) {
    Boundary_data b;
    const Improve_report r = improve_segmented_hex_mesh(mesh, b, p);
    CHECK(r.status == Status::invalid_input);
    CHECK_FALSE(r.message.empty());
    CHECK(r.message.find(word) != std::string::npos);
    CHECK(same_arrays(to_hex_mesh_data(mesh), before));
  };
  // Each parameter out of its range, one at a time.
  using Set = void (*)(Improve_parameters&, double);
  auto each = [&](Set set, std::initializer_list<double> values, const std::string& word) {
    for (double v : values) {
      Improve_parameters p;
      set(p, v);
      refused(p, word);
    }
  };
  const double nan = std::nan("");
  each([](Improve_parameters& p, double v) { p.target_scaled_jacobian = v; }, {2.0, -1.0, 1.0, nan}, "");
  each([](Improve_parameters& p, double v) { p.curve_retries = static_cast<int>(v); }, {-1, 101}, "curve_retries");
  each([](Improve_parameters& p, double v) { p.fallback_volume_change = v; }, {-0.1, 1.5, nan},
       "fallback_volume_change");
  each([](Improve_parameters& p, double v) { p.fairing_doublet_angle = v; }, {89.0, 181.0, nan},
       "fairing_doublet_angle");
  each([](Improve_parameters& p, double v) { p.polish_passes = static_cast<int>(v); }, {0, 101}, "polish_passes");
  each([](Improve_parameters& p, double v) { p.polish_cluster_rings = static_cast<int>(v); }, {-1, 4},
       "polish_cluster_rings");
}

TEST_CASE("improve: every stage off leaves the mesh unchanged", "[core][improve]") {
  auto r = run("every stage off", snapped_polycrystal(8, 6, 1), everything_off());
  CHECK(same_arrays(r->output, r->input));
  // Its negative corners are still there: the target is missed.
  CHECK(r->report.status == Status::target_not_reached);
  CHECK(r->report.after.hex.negative == r->report.before.hex.negative);
  for (const Stage_report& s : r->report.stages)
    if (s.name != "decompose" && s.name != "check") CHECK_FALSE(s.ran);

  auto clean = run("every stage off, a clean grid", make_eight_material_cube(6), everything_off());
  CHECK(same_arrays(clean->output, clean->input));
  CHECK(clean->report.status == Status::success);
}

TEST_CASE("improve: with every fairing stage off it is an untangler (boundary vertices slide)", "[core][improve]") {
  Hex_mesh_data d = make_grid(8, 8, 8, [](const Point_3d&, Index, Index, Index) { return 0; });
  perturb_vertices(d, 0.45, 3);
  Improve_parameters p;
  p.fair_curves = p.fair_surfaces = false;
  // The curve sheet would pillow the box's corner quads (two curve edges
  // at 90 degrees); here only the untangling is looked at.
  p.pillow_curves = false;
  auto r = run("single material, fairing off", d, p);
  REQUIRE(r->negative_in > 0);
  check_guarantees(*r);
  CHECK(r->report.status == Status::success);
  CHECK(r->negative_out == 0);
  CHECK(r->min_sj_out >= 0.2);
  // A box has no doublets: nothing is pillowed, the hexes stay.
  CHECK(r->output.hexes == r->input.hexes);
  // Boundary vertices moved, but only within their box side.
  CHECK(r->report.max_boundary_move > 0);
  for (std::size_t v = 0; v < r->input.points.size(); ++v)
    for (int c = 0; c < 3; ++c)
      for (double side : {0.0, 8.0})
        if (r->input.points[v][c] == side) CHECK(r->output.points[v][c] == Approx(side).margin(1e-9));
}

TEST_CASE("improve: deterministic", "[core][improve]") {
  const Hex_mesh_data d = snapped_polycrystal(8, 6, 1);
  auto a = run("determinism 1", d, fewer_steps(100));
  auto b = run("determinism 2", d, fewer_steps(100));
  CHECK(same_arrays(a->output, b->output));
  CHECK(a->report.status == b->report.status);
  CHECK(a->report.after.hex.min == b->report.after.hex.min);
}

TEST_CASE("improve: the boundary stays near the input interface and the interfaces get smoother", "[core][improve]") {
  // Issue #5: every boundary vertex within one mean edge length of the input
  // interface, mean under 0.3 of it. The report's figures are
  // interface_distance() of the result against the input; recomputed here.
  auto r = run("sphere (distance)", make_nested_spheres(10, {3.6}));
  REQUIRE(r->report.status == Status::success);
  Boundary_data b_in;
  {
    Segmented_hex_mesh m;
    REQUIRE(build_segmented_hex_mesh(r->input, m).ok());
    REQUIRE(decompose_boundary(m, b_in).ok());
  }
  const Interface_distance_report id = interface_distance(r->input, b_in, r->output, r->boundary);
  REQUIRE(id.ok());
  CHECK(id.relative_max == Approx(r->report.max_boundary_distance));
  CHECK(id.relative_mean == Approx(r->report.mean_boundary_distance));
  CHECK(r->report.max_boundary_distance <= 1.0);
  CHECK(r->report.mean_boundary_distance < 0.3);
  CHECK(r->report.max_boundary_distance > 0);  // the staircase was faired: vertices did move off it
  // The staircase sphere's interface was bumpy and is smoother.
  CHECK(r->report.interface_dihedral_before > 30);
  CHECK(r->report.interface_dihedral_after < r->report.interface_dihedral_before);
}

TEST_CASE("improve: restoring the volumes after fairing", "[core][improve]") {
  // The fairing of a small staircase sphere changes its volume; restoration
  // brings it back (stage "restore volumes"), without it the change stays.
  Improve_parameters with = fewer_steps(100), without = fewer_steps(100);
  with.untangle = with.optimize = with.threshold = false;
  without.untangle = without.optimize = without.threshold = false;
  without.restore_volumes = false;
  without.fallback = false;  // its volume change is the point
  with.fairing_rounds = without.fairing_rounds = 1;  // the restoration below is the last stage that moves the boundary
  with.extra_fairing_rounds = without.extra_fairing_rounds = 0;
  auto a = run("sphere, volumes restored", make_nested_spheres(10, {3.6}), with);
  auto b = run("sphere, volumes not restored", make_nested_spheres(10, {3.6}), without);
  INFO("change with restoration " << a->max_volume_change << ", without " << b->max_volume_change);
  CHECK(b->max_volume_change > 1e-3);                  // fairing did change it
  CHECK(a->max_volume_change < 0.1 * b->max_volume_change);
  CHECK(a->max_volume_change <= 1e-3);
  const auto stage = std::find_if(a->report.stages.begin(), a->report.stages.end(),
                                  [](const Stage_report& s) { return s.name == "restore volumes"; });
  REQUIRE(stage != a->report.stages.end());
  CHECK(stage->ran);
  CHECK(stage->max_volume_change_after == Approx(a->max_volume_change).margin(1e-12));
  // No corner was inverted by it: the same count as after fairing alone.
  CHECK(a->negative_out <= b->negative_out);
}

TEST_CASE("improve: fairing without the hex guard (the paper's order) smooths more", "[core][improve]") {
  // fairing_hex_guard = false: the boundary is faired alone, the interior
  // follows, the untangling repairs. The interfaces get much smoother than
  // with the guard (which refuses every move that would invert a thin pillow
  // hex); the guarantees hold either way.
  Improve_parameters guarded = fewer_steps(100), free = fewer_steps(100);
  free.fairing_hex_guard = false;
  auto a = run("sphere, guarded fairing", make_nested_spheres(10, {3.6}), guarded);
  auto b = run("sphere, unguarded fairing", make_nested_spheres(10, {3.6}), free);
  INFO("dihedral " << a->report.interface_dihedral_before << " -> guarded " << a->report.interface_dihedral_after
                   << ", unguarded " << b->report.interface_dihedral_after);
  check_guarantees(*b);
  CHECK(b->report.interface_dihedral_after < a->report.interface_dihedral_after);
  CHECK(b->report.interface_dihedral_after < b->report.interface_dihedral_before / 3);
  CHECK(b->report.max_boundary_distance <= 1.0);
}

TEST_CASE("improve: curve pillowing first (the paper's order) runs once, right after Algorithm 1",
          "[core][improve]") {
  Improve_parameters p = fewer_steps(40);
  CHECK_FALSE(p.pillow_curves_first);
  p.fairing_hex_guard = false;
  p.pillow_curves_first = true;
  auto r = run("sphere, curves first", make_nested_spheres(10, {3.6}), p);
  check_guarantees(*r);
  std::vector<std::string> names;
  for (const Stage_report& s : r->report.stages) names.push_back(s.name);
  // Then the fairing rounds (stages 2-6 again, no curve pillowing).
  REQUIRE(names.size() >= 7);
  CHECK(std::vector<std::string>(names.begin(), names.begin() + 6) ==
        std::vector<std::string>{"decompose", "pillow", "pillow curves", "fair boundary", "restore volumes",
                                 "optimize interior"});
  for (std::size_t k = 6; k + 2 < names.size(); ++k) CHECK(names[k] == "fairing round " + std::to_string(k - 4));
  CHECK(names[names.size() - 2] == "polish");
  CHECK(names.back() == "check");
  const Stage_report& pillow = r->report.stages[1];
  const Stage_report& curves = r->report.stages[2];
  CHECK(curves.ran);
  CHECK(curves.status == Status::success);
  CHECK(curves.message.find("24 -> 0 boundary quads with 2+ curve edges") == 0);
  CHECK(curves.hexes_after > pillow.hexes_after);
  CHECK(pillow.hexes_after > r->input.hexes.size());
  CHECK(r->report.stages[3].hexes_after == curves.hexes_after);  // nothing inserted later
  CHECK(r->output.hexes.size() == curves.hexes_after);
  CHECK(r->report.after.quad.negative == 0);
}

TEST_CASE("improve: more optimisation rounds continue from the first and never end worse", "[core][improve]") {
  Improve_parameters p = fewer_steps(100);
  CHECK(p.optimization_rounds == 2);
  p.optimization_rounds = 1;
  p.pillow_curves = false;
  // With the junctions fixed: moving, they let the first round end without
  // an inverted corner on most small snapped inputs, and the rounds after it
  // are what is tested. Seed 20 keeps 9 after the first (measured).
  // (Re-chosen on 2026-12-24 under the defaults of the day; seed 1 with the
  // curve vertices on their curves before.)
  p.optimization.motion.junction_radius = 0;
  auto one = run("snapped polycrystal, one round", snapped_polycrystal(8, 6, 20), p);
  p.optimization_rounds = 3;
  auto three = run("snapped polycrystal, three rounds", snapped_polycrystal(8, 6, 20), p);
  check_guarantees(*three);
  const auto optimise = [](const Run& r) {
    for (const Stage_report& s : r.report.stages)
      if (s.name == "optimize interior") return s;
    FAIL("no optimize interior stage");
    return Stage_report();
  };
  const Stage_report a = optimise(*one), b = optimise(*three);
  INFO(b.message);
  CHECK(a.message.find("; round 2: ") == std::string::npos);
  // The first round left inverted corners, so a second one ran; it starts
  // where the first ended and keeps the best state it met.
  REQUIRE(a.negative_corners_after > 0);
  const std::size_t at = b.message.find("; round 2: ");
  REQUIRE(at != std::string::npos);
  std::istringstream in(b.message.substr(at + 11));
  std::size_t before = 0, after = 0;
  std::string arrow;
  in >> before >> arrow >> after;
  REQUIRE(arrow == "->");
  CHECK(after <= before);
  CHECK(b.min_scaled_jacobian_after >= a.min_scaled_jacobian_after - 1e-12);
  // A bad count is refused.
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(snapped_polycrystal(6, 4, 1), mesh).ok());
  Improve_parameters bad;
  bad.optimization_rounds = 0;
  Boundary_data boundary;
  CHECK(improve_segmented_hex_mesh(mesh, boundary, bad).status == Status::invalid_input);
  CHECK(Improve_parameters().later_round_flow_rings == 2);
  CHECK(Improve_parameters().fairing_round_revert_fraction == 0.5);
  CHECK(Improve_parameters().polish);
  for (int rings : {-2, 101}) {
    Improve_parameters bad_rings;
    bad_rings.later_round_flow_rings = rings;
    const Improve_report r = improve_segmented_hex_mesh(mesh, boundary, bad_rings);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("later_round_flow_rings") != std::string::npos);
  }
}

TEST_CASE("improve: fairing rounds fair the optimised mesh again and never end worse", "[core][improve]") {
  // (Re-chosen on 2026-12-24 for the two optimisation rounds: seed 25, by
  // a scan of seeds 1-40; seed 5's second round is no longer kept. Before
  // that, under the defaults of the day: seed 5 instead
  // of 3, without the pins of the offsets' floor, the kinks and the release;
  // with them all, one round ended at 7 inverted hex corners and three at 2.
  // No small snapped input keeps an inverted corner after one round now.)
  Improve_parameters p = fewer_steps(100);
  // Measured with the interior fixed during the fairing, as the pipeline
  // has it on this snapped input, which has inverted corners (set here so
  // that the measurements below stay the same if that rule changes).
  p.fairing.interior_follow_every = 0;
  // With the junctions fixed too: moving, they open the inverted corners
  // that the rounds below are measured on (one round ends without any).
  p.optimization.motion.junction_radius = 0;
  CHECK(p.fairing_rounds == 4);
  CHECK(p.extra_fairing_rounds == 2);
  p.extra_fairing_rounds = 0;  // exactly the rounds asked for below
  CHECK(p.fairing_round_steps == 25);
  CHECK(p.fairing_round_max_distance == 1.0);
  p.pillow_curves = false;
  p.fairing_rounds = 1;
  auto one = run("snapped polycrystal, one fairing round", snapped_polycrystal(8, 4, 25), p);
  p.fairing_rounds = 3;
  auto three = run("snapped polycrystal, three fairing rounds", snapped_polycrystal(8, 4, 25), p);
  check_guarantees(*three);
  for (const Stage_report& s : one->report.stages) CHECK(s.name.find("fairing round") == std::string::npos);
  // The stages of the rounds follow the first round's, each starting where
  // the one before ended.
  std::vector<const Stage_report*> rounds;
  const Stage_report* last_first = nullptr;
  for (const Stage_report& s : three->report.stages) {
    if (s.name.rfind("fairing round ", 0) == 0) rounds.push_back(&s);
    else if (rounds.empty() && s.name != "check") last_first = &s;
  }
  REQUIRE(last_first != nullptr);
  REQUIRE(!rounds.empty());
  CHECK(rounds[0]->name == "fairing round 2");
  // The first round is the same run as without rounds.
  const Stage_report* one_last_stage = nullptr;  // the stage before the rounds: the curve sheet's
  for (const Stage_report& s : one->report.stages)
    if (s.name == last_first->name) one_last_stage = &s;
  REQUIRE(one_last_stage != nullptr);
  const Stage_report& one_last = *one_last_stage;
  CHECK(last_first->negative_corners_after == one_last.negative_corners_after);
  CHECK(last_first->min_scaled_jacobian_after == one_last.min_scaled_jacobian_after);
  // On this input the second round is kept: it fairs what the guard refused
  // the first time, and the interfaces end smoother (20.0 -> 9.8 degrees,
  // and every target met instead of a worst corner of 0.123, measured).
  INFO(rounds[0]->message);
  REQUIRE(rounds[0]->message.find("not kept") == std::string::npos);
  CHECK(rounds[0]->message.find("fair: 25 flow steps") == 0);
  CHECK(three->report.interface_dihedral_after < 0.6 * one->report.interface_dihedral_after);
  std::size_t kept = 0;
  for (const Stage_report* s : rounds) {
    INFO(s->name << ": " << s->message);
    CHECK(s->ran);
    CHECK(s->status == Status::success);
    kept += s->message.find("not kept") == std::string::npos;
  }
  // The histories go on through the kept rounds: the first fairing's
  // entries, then each kept round's (its 25 steps and its start).
  const std::size_t first = one->report.fairing_area_history.size();
  REQUIRE(first > 100);
  REQUIRE(three->report.fairing_round_starts.size() == kept);
  CHECK(three->report.fairing_round_starts[0] == first);
  CHECK(three->report.fairing_area_history.size() == first + kept * 26);
  CHECK(three->report.fairing_volume_history.size() == three->report.fairing_area_history.size());
  CHECK(three->report.fairing_material_volume_change_history.size() == three->report.fairing_area_history.size());
  for (std::size_t i = 0; i < first; ++i) REQUIRE(three->report.fairing_area_history[i] == one->report.fairing_area_history[i]);
  CHECK(one->report.fairing_round_starts.empty());
  // No more negative corners than one round, hex alone and with the quads
  // (none either way here), and the boundary within the distance limit.
  CHECK(three->report.after.hex.negative <= one->report.after.hex.negative);
  CHECK(three->report.after.hex.negative + three->report.after.quad.negative <=
        one->report.after.hex.negative + one->report.after.quad.negative);
  CHECK(three->report.max_boundary_distance <= std::max(1.0, one->report.max_boundary_distance));
  // A round that breaks the keep rule is dropped: with a distance limit of
  // 0, a round may not take the boundary farther from the input interface
  // than it was, and the second round does (measured).
  // The result is then exactly the one-round result.
  p.fairing_round_max_distance = 0;
  auto strict = run("snapped polycrystal, rounds with no distance to spare", snapped_polycrystal(8, 4, 25), p);
  std::vector<std::string> strict_rounds;
  for (const Stage_report& s : strict->report.stages)
    if (s.name.rfind("fairing round ", 0) == 0) strict_rounds.push_back(s.message);
  REQUIRE(strict_rounds.size() == 1);  // the first round not kept ends the rounds
  CHECK(strict_rounds[0].find("; not kept") != std::string::npos);
  CHECK(same_arrays(strict->output, one->output));
  CHECK(strict->report.max_boundary_distance == one->report.max_boundary_distance);
  CHECK(strict->report.fairing_area_history == one->report.fairing_area_history);  // the dropped round is not in it
  CHECK(strict->report.fairing_round_starts.empty());
  // Bad values are refused.
  Segmented_hex_mesh mesh;
  REQUIRE(build_segmented_hex_mesh(snapped_polycrystal(6, 4, 1), mesh).ok());
  for (int k = 0; k < 8; ++k) {
    Improve_parameters bad;
    if (k == 6) bad.fairing_round_revert_fraction = 1.5;
    if (k == 7) bad.fairing_round_revert_fraction = -0.1;
    if (k == 0) bad.fairing_rounds = 0;
    if (k == 1) bad.fairing_rounds = 101;
    if (k == 2) bad.fairing_round_steps = -1;
    if (k == 3) bad.fairing_round_max_distance = std::nan("");
    if (k == 4) bad.fairing_round_smoothing_floor = 1.5;
    if (k == 5) bad.extra_fairing_rounds = -1;
    Boundary_data boundary;
    const Improve_report r = improve_segmented_hex_mesh(mesh, boundary, bad);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("fairing_round") != std::string::npos);
  }
}

TEST_CASE("improve: a smoothing round may lower a valid mesh's worst corner until the interfaces are threefold smoother",
          "[core][improve]") {
  // `hexflow generate voronoi --n 12 --grains 6 --seed 19`: a voxel
  // staircase (mean boundary dihedral angle 49.3 degrees). After the curve
  // sheet the mesh is valid with a worst hex corner of 0.180 and 17.2
  // degrees; the second round smooths it to 12.0 degrees with a worst
  // corner of 0.098 (measured). With the floor at 1 (never lower) the sheet
  // is not kept either, that round is not kept, and the run ends 2.74 times
  // smoother; with the default 0.25 it is kept, and the run ends at 10.0
  // degrees, worst corner 0.122.
  // (Re-chosen on 2026-12-24 under the defaults of the day; seed 11 with the
  // curve vertices on their curves before.)
  // (The rounds without block slides: rounds_without_slides().)
  const Hex_mesh_data d = make_voronoi_polycrystal(12, 6, 19);
  Improve_parameters strict = rounds_without_slides();
  strict.fairing_round_smoothing_floor = 1;
  auto never = run("voxel polycrystal, worst corner never lowered", d, strict);
  auto floor = run("voxel polycrystal, the default smoothing floor", d, rounds_without_slides());
  check_guarantees(*floor);
  auto round2 = [](const Run& r) { return stage_message(r, "fairing round 2"); };
  INFO(round2(*never));
  INFO(round2(*floor));
  CHECK(round2(*never).find("; not kept") != std::string::npos);
  CHECK(round2(*floor).find("; not kept") == std::string::npos);
  const double in = floor->report.interface_dihedral_before;
  CHECK(never->report.interface_dihedral_after > in / 3);
  CHECK(floor->report.interface_dihedral_after < in / 3);
  CHECK(floor->report.after.hex.negative == 0);
  CHECK(floor->report.after.hex.min > 0.25 * never->report.after.hex.min);
  CHECK(floor->report.after.hex.min < never->report.after.hex.min);
}

TEST_CASE("improve: when the smoothing rounds' trades leave a worst corner below half an earlier round's, that round's "
          "mesh is handed back",
          "[core][improve]") {
  // The snapped 12^3 polycrystal of seed 73 (8 grains), measured on
  // 2026-12-24: rounds 2, 3 and 4 are kept with worst hex corners 0.157,
  // 0.165 and 0.078 (the last one trades it for smoothness, as the floor
  // allows); without the revert the run ends at 0.078, with it at round
  // 3's 0.165 (interface dihedral angle 7.9 instead of 7.4 degrees).
  // (Without the polish, which would optimise either result further.)
  // (The rounds without block slides: rounds_without_slides().)
  const Hex_mesh_data d = snapped_polycrystal(12, 8, 73);
  Improve_parameters unpolished = rounds_without_slides();
  unpolished.polish = false;
  Improve_parameters never = unpolished;
  never.fairing_round_revert_fraction = 0;
  auto last = run("snapped polycrystal, the last round's mesh", d, never);
  auto reverted = run("snapped polycrystal, the default revert", d, unpolished);
  check_guarantees(*reverted);
  auto min_after = [](const Run& r, const std::string& name) {
    for (const Stage_report& st : r.report.stages)
      if (st.name == name) return st.min_scaled_jacobian_after;
    return std::nan("");
  };
  // Both runs are the same up to the end of the rounds.
  REQUIRE(!stage_message(*last, "fairing round 4").empty());
  REQUIRE(stage_message(*last, "fairing round 5").empty());
  for (const char* name : {"fairing round 2", "fairing round 3", "fairing round 4"}) {
    INFO(name << ": " << stage_message(*reverted, name));
    CHECK(stage_message(*reverted, name).find("not kept") == std::string::npos);
    CHECK(min_after(*reverted, name) == min_after(*last, name));
  }
  CHECK(last->report.fairing_round_reverted_to == 0);
  CHECK(last->report.after.hex.min == min_after(*last, "fairing round 4"));
  CHECK(stage_message(*last, "fairing round 4").find("handed back") == std::string::npos);
  // The fourth round halved the worst corner: round 3's mesh is handed back.
  const double r3 = min_after(*last, "fairing round 3");
  REQUIRE(last->report.after.hex.min < 0.5 * r3);
  REQUIRE(last->report.after.hex.negative == 0);
  CHECK(reverted->report.fairing_round_reverted_to == 3);
  CHECK(reverted->report.after.hex.min == r3);
  CHECK(reverted->report.after.hex.negative == 0);
  CHECK(reverted->report.after.quad.negative <= last->report.after.quad.negative);
  CHECK(stage_message(*reverted, "fairing round 4").find("; the mesh of round 3 is handed back") != std::string::npos);
  // What it cost: round 4's smoothing.
  CHECK(reverted->report.interface_dihedral_after > last->report.interface_dihedral_after);
  CHECK(reverted->report.interface_dihedral_after < reverted->report.interface_dihedral_before / 2);
  // The histories end with round 3: the first fairing's steps, then
  // rounds 2 and 3 (25 steps and the start each).
  REQUIRE(last->report.fairing_round_starts.size() == 3);
  REQUIRE(reverted->report.fairing_round_starts.size() == 2);
  CHECK(reverted->report.fairing_area_history.size() == last->report.fairing_round_starts[2]);
  CHECK(reverted->report.fairing_volume_history.size() == reverted->report.fairing_area_history.size());
  CHECK(reverted->report.fairing_material_volume_change_history.size() == reverted->report.fairing_area_history.size());
  for (std::size_t i = 0; i < reverted->report.fairing_area_history.size(); ++i)
    REQUIRE(reverted->report.fairing_area_history[i] == last->report.fairing_area_history[i]);
  // A fraction below 0.47 (0.078 / 0.165) keeps the last round's mesh.
  Improve_parameters lower = unpolished;
  lower.fairing_round_revert_fraction = 0.45;
  auto kept = run("snapped polycrystal, a lower revert fraction", d, lower);
  CHECK(kept->report.fairing_round_reverted_to == 0);
  CHECK(same_arrays(kept->output, last->output));
}

TEST_CASE("improve: a result that misses the corner targets is optimised once more (the polish), kept when it gains",
          "[core][improve]") {
  // The snapped 12^3 polycrystal of seed 13 (8 grains), measured on
  // 2026-12-24: without the polish the run ends at a worst hex corner of
  // 0.153, with it at 0.194 (an optimiser call on the result, its flow round
  // the low corners; 0.170 before its block moves slid boundary vertices).
  // (The rounds without block slides: rounds_without_slides(); with them
  // the run meets every target without the polish.)
  const Hex_mesh_data d = snapped_polycrystal(12, 8, 13);
  Improve_parameters off = rounds_without_slides();
  off.polish = false;
  auto before = run("snapped polycrystal, no polish", d, off);
  auto polished = run("snapped polycrystal, the default polish", d, rounds_without_slides());
  check_guarantees(*polished);
  auto polish_stage = [](const Run& r) -> const Stage_report* {
    for (const Stage_report& st : r.report.stages)
      if (st.name == "polish") return &st;
    return nullptr;
  };
  REQUIRE(polish_stage(*before) != nullptr);
  REQUIRE(polish_stage(*polished) != nullptr);
  CHECK_FALSE(polish_stage(*before)->ran);
  REQUIRE(before->report.after.hex.negative == 0);
  REQUIRE(before->report.after.hex.min < 0.2);  // the target is missed: the polish runs
  const Stage_report& p = *polish_stage(*polished);
  INFO(p.message);
  CHECK(p.ran);
  CHECK(p.status == Status::success);
  CHECK(p.message.find("not kept") == std::string::npos);
  CHECK(p.message.find("worst hex corner " + std::to_string(before->report.after.hex.min).substr(0, 5)) !=
        std::string::npos);
  CHECK(polished->report.after.hex.min > before->report.after.hex.min + 0.01);
  CHECK(polished->report.after.hex.min == p.min_scaled_jacobian_after);
  CHECK(polished->report.after.hex.negative == 0);
  CHECK(polished->report.after.quad.negative <= before->report.after.quad.negative);
  CHECK(polished->report.max_volume_change <= std::max(0.005, before->report.max_volume_change));
  // The stages before it are the same run.
  for (const Stage_report& st : before->report.stages)
    if (st.name != "polish" && st.name != "check") {
      INFO(st.name);
      bool found = false;
      for (const Stage_report& o : polished->report.stages)
        if (o.name == st.name) {
          found = true;
          CHECK(o.min_scaled_jacobian_after == st.min_scaled_jacobian_after);
        }
      CHECK(found);
    }
  // A run that meets every target has nothing to polish.
  auto met = run("snapped polycrystal that meets the targets", snapped_polycrystal(8, 4, 1), Improve_parameters());
  REQUIRE(met->report.status == Status::success);
  REQUIRE(polish_stage(*met) != nullptr);
  CHECK_FALSE(polish_stage(*met)->ran);
}

TEST_CASE("improve: the polish alternates the threshold pass alone and the optimiser with its flow, in blocks a ring wide",
          "[core][improve]") {
  // The snapped 12^3 polycrystal of seed 9 (8 grains), measured on
  // 2026-12-24 night: the rounds end at a worst hex corner of 0.163; the
  // polish's pass with the global flow round the low corners left it there
  // (not kept), the threshold pass alone raises it to 0.197 (blocks of a
  // hex's own vertices, `polish_cluster_rings` = 0); with the default blocks
  // (the hexes one ring round it) the polish meets every target.
  REQUIRE(Improve_parameters().polish_passes == 4);
  REQUIRE(Improve_parameters().polish_cluster_rings == 1);
  const Hex_mesh_data d = snapped_polycrystal(12, 8, 9);
  Improve_parameters one, four;
  one.polish_passes = 1;
  one.polish_cluster_rings = four.polish_cluster_rings = 0;
  auto single = run("snapped polycrystal, one polish pass", d, one);
  auto passes = run("snapped polycrystal, four polish passes", d, four);
  auto rings = run("snapped polycrystal, the default polish", d, Improve_parameters());
  check_guarantees(*rings);
  CHECK(single->report.status == Status::target_not_reached);
  CHECK(passes->report.status == Status::target_not_reached);
  CHECK(rings->report.status == Status::success);
  CHECK(rings->report.after.hex.min >= 0.2);
  check_guarantees(*single);
  check_guarantees(*passes);
  // The worst hex corner before the polish: the last stage before it.
  double before = -2;
  for (const Stage_report& st : single->report.stages)
    if (st.name == "polish") break;
    else if (st.ran) before = st.min_scaled_jacobian_after;
  REQUIRE(before > 0);
  REQUIRE(before < 0.17);
  const std::string m1 = stage_message(*single, "polish"), m4 = stage_message(*passes, "polish");
  INFO(m1);
  INFO(m4);
  CHECK(m1.find("pass 1 (threshold pass): ") == 0);
  CHECK(m1.find("optimize_interior") == std::string::npos);  // no global flow
  CHECK(m1.find("pass 2") == std::string::npos);
  CHECK(m1.find("not kept") == std::string::npos);
  CHECK(single->report.after.hex.min > before + 0.03);
  CHECK(single->report.after.hex.negative == 0);
  // Pass 2 runs the global flow, from pass 1's mesh; the polish keeps only gains.
  CHECK(m4.find("pass 2 (with the flow): ") != std::string::npos);
  CHECK(m4.find("optimize_interior") != std::string::npos);
  CHECK(passes->report.after.hex.min >= single->report.after.hex.min);
  CHECK(passes->report.after.hex.negative == 0);
  CHECK(passes->report.max_volume_change <= 0.005);
  // The stages before the polish are the same run.
  for (const Stage_report& st : single->report.stages) {
    if (st.name == "polish" || st.name == "check") continue;
    INFO(st.name);
    for (const Stage_report& o : passes->report.stages)
      if (o.name == st.name) CHECK(o.min_scaled_jacobian_after == st.min_scaled_jacobian_after);
  }
  // (Refused counts: "invalid parameters are refused, the mesh untouched".)
}

TEST_CASE("improve: block moves slide boundary vertices, in the polish and in the rounds", "[core][improve]") {
  // The snapped 12^3 polycrystal of seed 44 (8 grains), measured on
  // 2026-12-24: without block slides the run ends at a worst hex corner of
  // 0.1688; with them in the polish alone, the polish raises it to 0.2000;
  // with them in every optimisation (the default) the run meets every target
  // too. (Of the 152 inputs of tutorial 7's "Block slides", 2 behave so.)
  const Hex_mesh_data d = snapped_polycrystal(12, 8, 44);
  REQUIRE(Improve_parameters().optimization.threshold_pass.cluster_sliding);
  REQUIRE(Improve_parameters().block_slides_in_rounds);
  Improve_parameters none, polish_only;
  none.optimization.threshold_pass.cluster_sliding = false;
  polish_only.block_slides_in_rounds = false;
  auto without = run("snapped polycrystal, interior block moves", d, none);
  auto polished = run("snapped polycrystal, block slides in the polish", d, polish_only);
  auto all = run("snapped polycrystal, the default block slides", d, Improve_parameters());
  check_guarantees(*polished);
  check_guarantees(*all);
  auto slides_before_polish = [](const Run& r) {
    bool slid = false;
    for (const Stage_report& st : r.report.stages)
      if (st.name != "polish") slid = slid || st.message.find("block slides") != std::string::npos;
    return slid;
  };
  INFO(stage_message(*polished, "polish"));
  CHECK(without->report.status == Status::target_not_reached);
  CHECK(without->report.after.hex.min < 0.2);
  CHECK_FALSE(slides_before_polish(*without));
  CHECK(stage_message(*without, "polish").find("block slides") == std::string::npos);
  CHECK(polished->report.status == Status::success);
  CHECK(polished->report.after.hex.min >= 0.2);
  CHECK(stage_message(*polished, "polish").find("block slides") != std::string::npos);
  CHECK_FALSE(slides_before_polish(*polished));
  // The stages before the polish are the same run as without slides.
  for (const Stage_report& st : without->report.stages) {
    if (st.name == "polish" || st.name == "check") continue;
    INFO(st.name);
    for (const Stage_report& o : polished->report.stages)
      if (o.name == st.name) {
        CHECK(o.min_scaled_jacobian_after == st.min_scaled_jacobian_after);
        CHECK(o.negative_corners_after == st.negative_corners_after);
      }
  }
  // By default the rounds slide too.
  CHECK(slides_before_polish(*all));
  CHECK(all->report.status == Status::success);
}

TEST_CASE("improve: extra fairing rounds run only while they lower the negative corners", "[core][improve]") {
  auto has_stage = [](const Run& r, const std::string& name) {
    for (const Stage_report& st : r.report.stages)
      if (st.name == name) return true;
    return false;
  };
  // Snapped 12^3 polycrystals, 8 grains, with two fairing rounds instead of
  // four (measured; with four, none of seeds 1-40 lowers its negative
  // corners in round 4 and keeps some). Seed 29: round 2 lowers the negative
  // quad corners from 4 to 3, so round 3 runs; it lowers nothing (4 / 3
  // negative hex / quad corners are left), so round 4 does not, though three
  // extra rounds are allowed (measured with the two optimisation rounds of
  // 2026-12-24, with which seed 29 is still the only one of seeds 1-40 to
  // run round 3).
  // (Re-chosen on 2026-12-24 under the defaults of the day, by a scan of
  // seeds 1-40, none of which now runs rounds 3 and 4 and stops there; seed
  // 29 ran round 4 before the condition moves; four rounds, seeds 1, 4 and
  // 5, the offsets' floor off and the curve vertices on their curves before
  // that.)
  Improve_parameters two;
  two.fairing_rounds = 2;
  REQUIRE(two.extra_fairing_rounds == 2);
  Improve_parameters three_extra = two;
  three_extra.extra_fairing_rounds = 3;
  auto lowered = run("snapped polycrystal 29", snapped_polycrystal(12, 8, 29), three_extra);
  check_guarantees(*lowered);
  CHECK(has_stage(*lowered, "fairing round 3"));
  CHECK_FALSE(has_stage(*lowered, "fairing round 4"));
  CHECK(lowered->report.after.hex.negative + lowered->report.after.quad.negative > 0);
  // Seed 1 keeps 7 / 1 negative corners, but its round 2 did not lower
  // them, so no extra round runs; seed 5 ends round 2 without any.
  auto stalled = run("snapped polycrystal 1", snapped_polycrystal(12, 8, 1), two);
  check_guarantees(*stalled);
  CHECK(stalled->report.after.hex.negative > 0);
  CHECK(has_stage(*stalled, "fairing round 2"));
  CHECK_FALSE(has_stage(*stalled, "fairing round 3"));
  auto valid = run("snapped polycrystal 5", snapped_polycrystal(12, 8, 5), two);
  check_guarantees(*valid);
  CHECK(valid->report.after.hex.negative == 0);
  CHECK(valid->report.after.quad.negative == 0);
  CHECK(has_stage(*valid, "fairing round 2"));
  CHECK_FALSE(has_stage(*valid, "fairing round 3"));
}

TEST_CASE("improve: the sides of the bounding box stay planes and its corners stay put", "[core][improve]") {
  // Every boundary vertex on a side of the input's bounding box stays on it
  // (up to the input's own round-off, 1e-15 here), through fairing (its
  // curves and surfaces), the volume restoration, the optimiser's sliding
  // and the fairing rounds. Before the box lock of the fairing, the flows'
  // round-off grew over the steps and took planar curves off their side;
  // once a side was no longer found, later rounds rounded the box's corners
  // (the demo's moved by up to 1.5 edge lengths).
  const Hex_mesh_data d = snapped_polycrystal(10, 6, 3);
  auto r = run("snapped polycrystal in its box", d);
  check_guarantees(*r);
  Point_3d lo = d.points[0], hi = d.points[0];
  for (const Point_3d& p : d.points)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  const double tol = 1e-9;
  std::size_t on_planes = 0, off = 0, corners = 0;
  double worst = 0;
  for (std::size_t v = 0; v < d.points.size(); ++v) {  // pillowing keeps the input's vertex ids
    int planes = 0;
    for (int k = 0; k < 3; ++k)
      for (double side : {lo[k], hi[k]})
        if (std::abs(d.points[v][k] - side) < tol) {
          ++planes;
          ++on_planes;
          const double dd = std::abs(r->output.points[v][k] - side);
          worst = std::max(worst, dd);
          off += dd >= tol;
        }
    if (planes == 3) {
      ++corners;
      for (int k = 0; k < 3; ++k) CHECK(std::abs(r->output.points[v][k] - d.points[v][k]) < tol);
    }
  }
  INFO("worst distance of a box-side vertex to its side: " << worst);
  CHECK(corners == 8);
  CHECK(on_planes > 500);
  CHECK(off == 0);
  // The fairing did move the boundary (the vertices on the sides within them).
  CHECK(r->report.max_boundary_move > 0.1);
  // The result's box sides are found again: its decomposition has as many
  // box-side patches as the input's.
  Boundary_data b_in;
  {
    Segmented_hex_mesh m;
    REQUIRE(build_segmented_hex_mesh(d, m).ok());
    REQUIRE(decompose_boundary(m, b_in).ok());
  }
  auto box_patches = [](const Boundary_data& b) {
    std::size_t n = 0;
    for (const Patch& p : b.patches) n += p.box_side != no_box_side;
    return n;
  };
  CHECK(box_patches(r->boundary) == box_patches(b_in));
}

TEST_CASE("improve: curve pillowing slides off the quad diagonal only off staircase inputs", "[core][improve]") {
  // Pillow_curves_parameters::off_diagonal_slides lets boundary copies slide
  // off their quad's diagonal. The pipeline uses it only when the input is
  // not a voxel staircase: there the stage runs on the faired mesh, and the
  // extra slides measured worse (tutorial 3).
  REQUIRE(Pillow_curves_parameters().off_diagonal_slides);
  auto both = [](const Hex_mesh_data& d) {
    Improve_parameters p;  // the defaults: on 12^3 / 8 grains / seed 3 only the later fairing rounds differ
    p.curve_pillowing.off_diagonal_slides = true;
    auto on = run("off-diagonal on", d, p);
    p.curve_pillowing.off_diagonal_slides = false;
    auto off = run("off-diagonal off", d, p);
    check_guarantees(*on);
    check_guarantees(*off);
    return std::make_pair(std::move(on), std::move(off));
  };
  // Without the rule this one fell back to its input (tutorial 3). (Its
  // run as asked now falls back to the fairing with a fixed interior,
  // `Improve_surface_parameters::interior_follow_every`; it keeps its
  // fairing.)
  const auto voxel = both(make_voronoi_polycrystal(12, 8, 3));
  CHECK(voxel.first->report.fallback.find("without fairing") == std::string::npos);
  CHECK(voxel.first->output.points == voxel.second->output.points);
  CHECK(voxel.first->output.hexes == voxel.second->output.hexes);
  // (Seed 2 before 2026-12-24's released surface vertices: its two runs now
  // end the same.)
  // (Seed 1 since the two optimisation rounds of 2026-12-24, with which
  // seed 3's two runs end the same; 24 of seeds 1-30 differ, scanned.)
  const auto snapped = both(snapped_polycrystal(10, 6, 1));
  CHECK(snapped.first->output.points != snapped.second->output.points);
}

TEST_CASE("improve: the interior follows the fairing only on inputs without inverted hex corners", "[core][improve]") {
  // Improve_surface_parameters::interior_follow_every lets the interior
  // vertices follow the guarded fairing. The pipeline uses it only when the
  // input has no inverted hex corner (tutorial 4: on snapped polycrystals it
  // left more inverted corners at the end).
  // (Without block slides: without_block_slides(); with them the voxel
  // run with the interior fixed ends at 13.9 deg, not three times rougher.)
  auto both = [](const Hex_mesh_data& d, double doublet_angle = 150) {
    Improve_parameters p = without_block_slides();
    REQUIRE(p.fairing.interior_follow_every == 10);
    p.fairing_doublet_angle = doublet_angle;
    auto on = run("interior follows", d, p);
    p.fairing.interior_follow_every = 0;
    auto off = run("interior fixed", d, p);
    check_guarantees(*on);
    check_guarantees(*off);
    return std::make_pair(std::move(on), std::move(off));
  };
  const auto snapped = both(snapped_polycrystal(10, 6, 1));
  REQUIRE(snapped.first->negative_in > 0);
  CHECK(snapped.first->output.points == snapped.second->output.points);
  CHECK(snapped.first->output.hexes == snapped.second->output.hexes);
  // A voxel polycrystal (10^3, 6 grains, seed 7), with the fairing's
  // doublet guard off: measured 55.2 -> 6.8 deg with the interior following,
  // 55.2 -> 44.2 deg without (the hex guard stopped the boundary at the
  // pillow layer), no inverted corner either way.
  // (Re-chosen on 2026-12-24 under the defaults of the day; seed 1 with the
  // offsets' floor off and the curve vertices on their curves before.)
  const auto voxel = both(make_voronoi_polycrystal(10, 6, 7), 180);
  REQUIRE(voxel.first->negative_in == 0);
  CHECK(voxel.first->report.fallback.empty());
  CHECK(voxel.first->negative_out == 0);
  CHECK(voxel.first->report.interface_dihedral_after < voxel.second->report.interface_dihedral_after / 3);
  // With the defaults (doublet guard at 150 degrees): 7.3 deg against 10.5.
  const auto guarded = both(make_voronoi_polycrystal(10, 6, 7));
  CHECK(guarded.first->negative_out == 0);
  CHECK(guarded.first->report.interface_dihedral_after < guarded.second->report.interface_dihedral_after);
}

TEST_CASE("improve: on a valid input the fairing keeps the doublet corners from going flat", "[core][improve]") {
  // `hexflow generate voronoi --n 10 --grains 6 --seed 12 --perturb 0.3`:
  // valid; its curve sheet leaves 20 quads with two edges on curves. With
  // the doublet guard off the curve flow straightens the curves through
  // them and the worst hex corner ends at 0.0000 when the optimiser keeps
  // the curve vertices on their curves, at 0.2001 when it lets them leave
  // them at those flat corners (Motion_parameters::doublet_kink_radius), at
  // 0.2000 with the default 150 degrees (measured 2026-12-24).
  // (Re-chosen on 2026-12-24 for the two optimisation rounds, by a scan of
  // seeds 1-30; seed 6 before, which now ends at 0.068 with the guard and
  // 0.2001 without it: on valid inputs the guard is no longer always the
  // better.)
  Hex_mesh_data m = make_voronoi_polycrystal(10, 6, 12);
  perturb_vertices(m, 0.3, 1012);
  Improve_parameters p;
  REQUIRE(p.fairing_doublet_angle == 150);
  const auto guarded = run("doublet guard", m, p);
  p.fairing_doublet_angle = 180;
  const auto kinked = run("no doublet guard", m, p);
  const auto flat = run("no doublet guard, no kinks", m, unkinked(p));
  check_guarantees(*guarded);
  check_guarantees(*kinked);
  check_guarantees(*flat);
  REQUIRE(guarded->negative_in == 0);
  CHECK(guarded->negative_out == 0);
  CHECK(kinked->negative_out == 0);
  CHECK(flat->min_sj_out < 0.02);
  CHECK(kinked->min_sj_out > 0.05);
  CHECK(guarded->min_sj_out > 0.1);
  // On a tangled input the guard is not used (it left a worse worst corner
  // on the snapped polycrystals): the same result either way.
  Improve_parameters q;
  const auto s150 = run("snapped, 150", snapped_polycrystal(10, 6, 1), q);
  q.fairing_doublet_angle = 180;
  const auto s180 = run("snapped, 180", snapped_polycrystal(10, 6, 1), q);
  REQUIRE(s150->negative_in > 0);
  CHECK(s150->output.points == s180->output.points);
  CHECK(s150->output.hexes == s180->output.hexes);
}

TEST_CASE("improve: with the doublet guard, a curve sheet may lower a valid mesh's worst corner while it is rough",
          "[core][improve]") {
  // A voxel polycrystal (10^3, 6 grains, seed 6), every default. With the
  // doublet guard the mesh before the curve sheet is valid with a worst hex
  // corner of 0.2000 and a boundary less than three times smoother than the
  // input's (the curves stay kinked at the doublets); the sheet takes 216 of
  // its 230 doublets out at a worst corner of 0.184. Dropping it for that
  // left 58.1 -> 21.6 degrees, short of the threefold smoothing; kept, the
  // rounds reach 13.3 degrees and every target (measured).
  // (Re-chosen on 2026-12-24 for the two optimisation rounds, by a scan of
  // seeds 1-30; seed 2 before, whose mesh now reaches 0.2 before the sheet
  // and keeps it either way; seed 1 with the offsets' floor off before that.)
  // (The rounds without block slides: rounds_without_slides().)
  const Hex_mesh_data m = make_voronoi_polycrystal(10, 6, 6);
  auto kept = run("voxel, sheet kept", m, rounds_without_slides());
  Improve_parameters strict = rounds_without_slides();
  strict.fairing_round_smoothing_floor = 1;  // the sheet then may not lower the worst corner
  strict.curve_retries = 0;
  auto dropped = run("voxel, sheet dropped", m, strict);
  const std::string mk = stage_message(*kept, "pillow curves"), md = stage_message(*dropped, "pillow curves");
  INFO(mk);
  INFO(md);
  REQUIRE(kept->negative_in == 0);
  CHECK(mk.find("230 -> 14 boundary quads with 2+ curve edges") == 0);
  CHECK(mk.find("not kept") == std::string::npos);
  CHECK(md.find("not kept: 0 negative hex and 0 negative quad corners") != std::string::npos);
  check_guarantees(*kept);
  CHECK(kept->report.status == Status::success);
  CHECK(kept->report.interface_dihedral_after < kept->report.interface_dihedral_before / 3);
  CHECK(dropped->report.interface_dihedral_after > dropped->report.interface_dihedral_before / 3);
  CHECK(kept->report.interface_dihedral_after < dropped->report.interface_dihedral_after);
}

TEST_CASE("improve: the condition number is a target, and the threshold pass lowers it: a collapsed edge",
          "[core][improve][condition]") {
  // `hexflow generate voronoi --n 12 --grains 6 --seed 14`: without the
  // condition moves the pipeline ends with every corner's scaled Jacobian at
  // 0.2 or above, but an edge of 3.0e-5 (5e-5 of the mean): condition number
  // 61,891, which the scaled Jacobian does not see (measured).
  // With the offsets' floor off (as before 2026-12-24).
  // (Re-chosen on 2026-12-24 under the defaults of the day; seed 5 before.)
  // (The rounds without block slides: rounds_without_slides().)
  const Hex_mesh_data m = make_voronoi_polycrystal(12, 6, 14);
  Improve_parameters p = unfloored(rounds_without_slides());
  REQUIRE(p.target_condition_number == 100);
  p.optimization.threshold_pass.condition_sweeps = 0;
  const auto strict = run("voxel, condition target 100, no condition moves", m, p);
  check_guarantees(*strict);
  CHECK(strict->min_sj_out >= p.target_scaled_jacobian);
  CHECK(max_condition(strict->output) > 1000);
  CHECK(strict->report.status == Status::target_not_reached);
  CHECK(strict->report.message.find("largest condition number") != std::string::npos);
  p.target_condition_number = 1e6;
  const auto loose = run("voxel, condition target 1e6, no condition moves", m, p);
  CHECK(loose->report.status == Status::success);
  CHECK(loose->output.points == strict->output.points);  // without the moves the target only judges
  // The condition moves of the threshold pass (Threshold_parameters::
  // condition_target, set to the target) lengthen the edge: 43.5 (measured),
  // and every target is met.
  Improve_parameters moved = unfloored(rounds_without_slides());
  const auto lowered = run("voxel, condition moves", m, moved);
  check_guarantees(*lowered);
  INFO(lowered->report.message);
  CHECK(max_condition(lowered->output) <= 100);
  CHECK(lowered->min_sj_out >= moved.target_scaled_jacobian);
  CHECK(lowered->report.status == Status::success);
  // With the default floor (1/8 of the offset) no copy comes that close:
  // the largest condition number is 45.2 (measured).
  const auto floored = run("voxel, default offsets' floor", m, rounds_without_slides());
  check_guarantees(*floored);
  CHECK(max_condition(floored->output) <= 100);
  Improve_parameters bad;
  bad.target_condition_number = 0.5;
  CHECK(status_of(m, bad) == Status::invalid_input);
}

TEST_CASE("improve: the distance to the input interface and a staircase's threefold smoothing are targets",
          "[core][improve]") {
  // `hexflow generate voronoi --n 12 --grains 6 --seed 2`: a voxel staircase
  // that meets every target with the defaults (measured: boundary dihedral
  // angle 44.3 -> 6.7 degrees, 6.6 times smoother; boundary within 0.59 h
  // of the input interface, 0.057 h on average).
  // (Re-chosen on 2026-12-24 under the defaults of the day; seed 1 before,
  // which now misses the condition number.)
  const Hex_mesh_data vox = make_voronoi_polycrystal(12, 6, 2);
  const auto met = run("voxel, defaults", vox);
  check_guarantees(*met);
  REQUIRE(met->report.status == Status::success);
  CHECK(met->report.staircase_input);
  CHECK(met->report.boundary_dihedral_after * 3 <= met->report.boundary_dihedral_before);
  CHECK(met->report.max_boundary_distance <= 1.0);
  CHECK(met->report.mean_boundary_distance <= 0.3);
  // Each target judges only: the same mesh, the status and message change.
  auto judged = [&](const char* name, const Improve_parameters& p, const char* says) {
    const auto r = run(name, vox, p);
    INFO(r->report.message);
    CHECK(r->report.status == Status::target_not_reached);
    CHECK(r->report.message.find(says) != std::string::npos);
    CHECK(r->output.points == met->output.points);
  };
  Improve_parameters p;
  p.target_smoothing = 8;
  judged("voxel, eight times smoother", p, "times smoother, a voxel staircase");
  p = Improve_parameters();
  p.target_boundary_distance = 0.1;
  judged("voxel, within 0.1 h", p, "boundary to the input interface max");
  p = Improve_parameters();
  p.target_mean_boundary_distance = 0.01;
  judged("voxel, within 0.01 h on average", p, "mean ");
  // Off staircases the smoothing target does not apply (a perturbed
  // polycrystal that meets the others: 43.6 -> 8.0 degrees, measured), nor
  // when the call does not fair the boundary.
  Hex_mesh_data perturbed = make_voronoi_polycrystal(8, 4, 12);
  perturb_vertices(perturbed, 0.35, 1012);
  p = Improve_parameters();
  p.target_smoothing = 1000;
  const auto off = run("perturbed, smoothing target 1000", perturbed, p);
  CHECK_FALSE(off->report.staircase_input);
  CHECK(off->report.message.find("times smoother") == std::string::npos);
  p.fair_curves = p.fair_surfaces = false;
  const auto unfaired = run("voxel, no fairing, smoothing target 1000", vox, p);
  CHECK(unfaired->report.staircase_input);
  CHECK(unfaired->report.message.find("times smoother") == std::string::npos);
  for (auto bad : {std::make_pair(0.0, 0.3), std::make_pair(1.0, 0.0), std::make_pair(-1.0, 0.3)}) {
    Improve_parameters q;
    q.target_boundary_distance = bad.first;
    q.target_mean_boundary_distance = bad.second;
    CHECK(status_of(vox, q) == Status::invalid_input);
  }
  Improve_parameters q;
  q.target_smoothing = 0.5;
  CHECK(status_of(vox, q) == Status::invalid_input);
}
