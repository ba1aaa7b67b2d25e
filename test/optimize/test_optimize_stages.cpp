// The global flow (Eq. 20-22), the threshold pass (Sec. 4.6.3) and the three
// in a row: guarantees on generated meshes.

#include "helpers.h"

#include <hexflow/generators.h>
#include <hexflow/improve_jacobians.h>
#include <hexflow/internal/Boundary_projector.h>
#include <hexflow/internal/hex_ordering.h>
#include <hexflow/optimize_hex_mesh.h>
#include <hexflow/optimize_interior.h>
#include <hexflow/quality.h>
#include <hexflow/statistics.h>
#include <hexflow/untangle.h>

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <map>

using namespace hexflow;
using namespace hexflow_test;

namespace {

Hex_mesh_data unit_grid(Index n) {
  return make_grid(n, n, n, [](const Point_3d&, Index, Index, Index) { return 0; });
}

// A 6^3 grid whose interior vertices moved by up to 0.6 edge lengths: inverted corners.
struct Perturbed_grid {
  Hex_mesh_data mesh;
  Boundary_data boundary;
  Perturbed_grid(Index n = 6, double a = 0.6, std::uint64_t seed = 7) : mesh(unit_grid(n)) {
    boundary = boundary_of(mesh);
    perturb_interior(mesh, boundary, a, seed);
  }
};

double length(const Point_3d& a, const Point_3d& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// The mean length of the edges at the vertices' hex corners (each edge once
// per corner), at `points`: the l of Motion_parameters::junction_radius.
std::vector<double> corner_edge_means(const Hex_mesh_data& m, const std::vector<Point_3d>& points) {
  std::vector<double> sum(points.size(), 0.0);
  std::vector<int> count(points.size(), 0);
  for (const Hex& hex : m.hexes)
    for (int k = 0; k < 8; ++k)
      for (int j = 0; j < 3; ++j) {
        sum[hex[k]] += length(points[hex[k]], points[hex[internal::corner_neighbors[k][j]]]);
        ++count[hex[k]];
      }
  for (std::size_t v = 0; v < sum.size(); ++v) sum[v] = count[v] ? sum[v] / count[v] : 0.0;
  return sum;
}

// `m` optimised with the defaults (in place) and, in `off`, with `p_off`;
// both must end success or target_not_reached.
std::pair<Hex_optimization_report, Hex_optimization_report> with_and_without(Hex_mesh_data& m, Hex_mesh_data& off,
                                                                             const Boundary_data& b,
                                                                             const Hex_optimization_parameters& p_off) {
  off = m;
  const Hex_optimization_report r0 = optimize_hex_mesh(off, b, p_off);
  const Hex_optimization_report r = optimize_hex_mesh(m, b);
  REQUIRE((r0.status == Status::success || r0.status == Status::target_not_reached));
  REQUIRE((r.status == Status::success || r.status == Status::target_not_reached));
  return {r, r0};
}

// A counter of Optimization_report summed over the stages of a run.
std::size_t stage_sum(const Hex_optimization_report& r, std::size_t Optimization_report::*counter) {
  std::size_t n = 0;
  for (const Optimization_report& st : r.stages) n += st.*counter;
  return n;
}

std::map<int, double> volumes(const Hex_mesh_data& m) {
  std::map<int, double> v;
  for (std::size_t h = 0; h < m.hexes.size(); ++h) v[m.materials[h]] += hex_volume(hex_points(m, static_cast<Index>(h)));
  return v;
}

} // namespace

TEST_CASE("optimize_hex_mesh: a perturbed grid (interior only) reaches no inverted corner and min SJ >= 0.2",
          "[optimize]") {
  Perturbed_grid g;
  REQUIRE(non_positive_corners(g.mesh) > 0);
  Hex_optimization_parameters p;
  p.motion.boundary = Boundary_motion::fixed;
  const Hex_optimization_report r = optimize_hex_mesh(g.mesh, g.boundary, p);
  CHECK(r.status == Status::success);
  CHECK(r.corners_before.negative > 0);
  CHECK(r.corners_after.negative == 0);
  CHECK(non_positive_corners(g.mesh) == 0);
  CHECK(min_scaled_jacobian(g.mesh) >= 0.2);
  CHECK(r.after.hex.negative == 0);      // the statistics say the same
  CHECK(r.after.hex.min >= 0.2);
  CHECK(r.before.hex.negative == r.corners_before.negative);
  REQUIRE(r.stages.size() >= 3);
  CHECK(r.stages.front().stage == "untangle");
  CHECK(r.stages.back().stage == "improve_jacobians");
}

TEST_CASE("optimize_hex_mesh: with a fixed boundary no boundary vertex moves (bit-identical)", "[optimize]") {
  Perturbed_grid g;
  const std::vector<Point_3d> before = g.mesh.points;
  Hex_optimization_parameters p;
  p.motion.boundary = Boundary_motion::fixed;
  optimize_hex_mesh(g.mesh, g.boundary, p);
  std::size_t moved = 0;
  for (std::size_t v = 0; v < before.size(); ++v) {
    if (g.boundary.vertex_class[v] != Vertex_class::interior) CHECK(g.mesh.points[v] == before[v]);
    else moved += g.mesh.points[v] != before[v];
  }
  CHECK(moved > 0);
}

TEST_CASE("optimize_hex_mesh: sliding vertices stay exactly on the box planes and edges, fixed ones never move",
          "[optimize][slide]") {
  const Index n = 5;
  Hex_mesh_data m = unit_grid(n);
  const Boundary_data b = boundary_of(m);
  perturb_vertices(m, 0.55, 11);  // box sides stay in their planes
  REQUIRE(non_positive_corners(m) > 0);
  const std::vector<Point_3d> before = m.points;
  const Hex_optimization_report r = optimize_hex_mesh(m, b);
  CHECK(r.corners_after.negative == 0);
  CHECK(r.corners_after.min_scaled_jacobian > 0);
  std::size_t surface_moved = 0, curve_moved = 0;
  auto plane_value = [&](int side) { return side % 2 == 0 ? 0.0 : static_cast<double>(n); };
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const Point_3d& x = m.points[v];
    switch (b.vertex_class[v]) {
      case Vertex_class::fixed: CHECK(x == before[v]); break;
      case Vertex_class::surface: {
        const int side = b.patches[b.vertex_patch[v]].box_side;
        REQUIRE(side >= 0);
        CHECK(x[side / 2] == plane_value(side));
        surface_moved += x != before[v];
        break;
      }
      case Vertex_class::curve: {
        const Curve& c = b.curves[b.vertex_curve[v]];
        REQUIRE(c.patches.size() == 2);
        for (int p : c.patches) {
          const int side = b.patches[p].box_side;
          CHECK(x[side / 2] == plane_value(side));
        }
        curve_moved += x != before[v];
        break;
      }
      case Vertex_class::interior: break;
    }
    for (int a = 0; a < 3; ++a) {  // inside the box
      CHECK(x[a] >= 0.0);
      CHECK(x[a] <= static_cast<double>(n));
    }
  }
  CHECK(surface_moved > 0);
  CAPTURE(curve_moved);
  // planar box sides: the volume is exactly kept (up to rounding)
  CHECK(std::fabs(volumes(m)[0] - 125.0) < 1e-9);
}

TEST_CASE("optimize_hex_mesh: junction vertices move within their ball, on the box sides they lie on",
          "[optimize][slide][junction]") {
  // A voxel polycrystal with its interface vertices snapped onto the true
  // grain boundaries (the demo's input, smaller): inverted corners at the
  // junctions, where the curves meet flat.
  Hex_mesh_data m = snapped_polycrystal_10();
  const Boundary_data b = boundary_of(m);
  const std::vector<Point_3d> before = m.points;
  REQUIRE(b.count(Vertex_class::fixed) > 0);

  Hex_mesh_data still;
  Hex_optimization_parameters p0;
  p0.motion.junction_radius = 0;
  const auto [r, r0] = with_and_without(m, still, b, p0);
  CHECK(stage_sum(r0, &Optimization_report::junction_moves) == 0);
  CHECK(stage_sum(r, &Optimization_report::junction_moves) > 0);

  // The ball: junction_radius (0.3) times the mean length of the edges at
  // the vertex's hex corners, around where it started; the box sides it
  // lies on keep their coordinate exactly, box corners stay.
  const std::vector<double> mean_edge = corner_edge_means(m, before);
  const double lo = 0, hi = 10;
  std::size_t moved = 0, on_box = 0, box_corners = 0;
  double largest = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    if (b.vertex_class[v] != Vertex_class::fixed) continue;
    CHECK(still.points[v] == before[v]);
    const double d = length(m.points[v], before[v]), l = mean_edge[v];
    CHECK(d <= 0.3 * l * (1 + 1e-12));
    largest = std::max(largest, d / l);
    moved += d > 0;
    int sides = 0;
    for (int a = 0; a < 3; ++a)
      if (before[v][a] == lo || before[v][a] == hi) {
        ++sides;
        CHECK(m.points[v][a] == before[v][a]);
      }
    on_box += sides > 0;
    box_corners += sides == 3;
    if (sides == 3) CHECK(m.points[v] == before[v]);
  }
  INFO("junction vertices moved: " << moved << ", farthest " << largest << " l");
  CHECK(moved > 0);
  CHECK(on_box > 0);
  CHECK(box_corners == 8);
  // Measured (Release, no pillowing): 268 / 49 negative hex / quad corners
  // -> 27 / 2 with the junctions moving, 37 / 12 without; worst hex corner
  // -0.022 against -0.714.
  const std::size_t bad = r.after.hex.negative + r.after.quad.negative;
  const std::size_t bad0 = r0.after.hex.negative + r0.after.quad.negative;
  CHECK(bad < bad0);
  CHECK(r.after.hex.min > r0.after.hex.min + 0.3);
}

namespace {
// Distance from p to the polyline of curve c at `points`.
double curve_distance(const Curve& c, const std::vector<Point_3d>& points, const Point_3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i) {
    const Point_3d& a = points[c.vertices[i]];
    const Point_3d& b = points[c.vertices[i + 1]];
    double ab2 = 0, t = 0;
    for (int k = 0; k < 3; ++k) {
      ab2 += (b[k] - a[k]) * (b[k] - a[k]);
      t += (p[k] - a[k]) * (b[k] - a[k]);
    }
    t = ab2 > 0 ? std::min(1.0, std::max(0.0, t / ab2)) : 0.0;
    Point_3d f;
    for (int k = 0; k < 3; ++k) f[k] = a[k] + t * (b[k] - a[k]);
    best = std::min(best, length(p, f));
  }
  return best;
}
} // namespace

TEST_CASE("optimize_hex_mesh: curve vertices at flat quad doublets leave their curve, within their tube",
          "[optimize][slide][kink]") {
  // The snapped polycrystal of the junction test: where a curve runs
  // straight through two edges of one boundary quad, its corner there is
  // flat, and sliding along the curve cannot open it.
  Hex_mesh_data m = snapped_polycrystal_10();
  const Boundary_data b = boundary_of(m);
  const std::vector<Point_3d> before = m.points;

  Hex_mesh_data sliding;
  Hex_optimization_parameters p0;
  p0.motion.doublet_kink_radius = 0;
  const auto [r, r0] = with_and_without(m, sliding, b, p0);
  CHECK(stage_sum(r0, &Optimization_report::kink_moves) == 0);
  CHECK(stage_sum(r, &Optimization_report::kink_moves) > 0);

  // The tube: 0.3 times the mean length of the edges at the vertex's hex
  // corners, around its reference curve; a box side it lies on keeps its
  // coordinate exactly. Without the kinks every curve vertex is on its curve.
  const std::vector<double> mean_edge = corner_edge_means(m, before);
  const double lo = 0, hi = 10;
  std::size_t off = 0;
  double farthest = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    if (b.vertex_class[v] != Vertex_class::curve) continue;
    const Curve& c = b.curves[static_cast<std::size_t>(b.vertex_curve[v])];
    const double l = mean_edge[v];
    CHECK(curve_distance(c, before, sliding.points[v]) <= 1e-9 * l);
    const double d = curve_distance(c, before, m.points[v]);
    CHECK(d <= 0.3 * l * (1 + 1e-9));
    farthest = std::max(farthest, d / l);
    off += d > 1e-9 * l;
    for (int a = 0; a < 3; ++a)
      // (the snapped curves are off the box sides by rounding, up to 7e-16,
      // and the sliding vertices with them)
      if (before[v][a] == lo || before[v][a] == hi) CHECK(std::fabs(m.points[v][a] - before[v][a]) <= 1e-12 * hi);
  }
  INFO("curve vertices off their curve: " << off << ", farthest " << farthest << " l");
  CHECK(off > 0);
  CHECK(r.max_relative_volume_change <= p0.motion.volume_tolerance);
  const std::size_t bad = r.after.hex.negative + r.after.quad.negative;
  const std::size_t bad0 = r0.after.hex.negative + r0.after.quad.negative;
  INFO("negative hex / quad corners " << r.after.hex.negative << " / " << r.after.quad.negative << " against "
       << r0.after.hex.negative << " / " << r0.after.quad.negative << "; worst " << r.after.hex.min << " against "
       << r0.after.hex.min);
  CHECK(bad < bad0);
}

TEST_CASE("optimize_hex_mesh: interface vertices with a bad hex corner leave their patch, within their slab",
          "[optimize][slide][release]") {
  // The snapped polycrystal of the kink test. Where a hex has two or three
  // faces on one patch, or the patch runs flat through a hex corner, sliding
  // on the patch cannot open that corner.
  Hex_mesh_data m = snapped_polycrystal_10();
  const Boundary_data b = boundary_of(m);
  const std::vector<Point_3d> before = m.points;

  Hex_mesh_data sliding;
  Hex_optimization_parameters p0;
  REQUIRE(p0.motion.surface_release_radius == 0.3);
  REQUIRE(p0.motion.surface_release_below == 0.2);
  p0.motion.surface_release_radius = 0;
  const auto [r, r0] = with_and_without(m, sliding, b, p0);
  CHECK(stage_sum(r0, &Optimization_report::release_moves) == 0);
  CHECK(stage_sum(r, &Optimization_report::release_moves) > 0);

  // The slab: 0.3 times the mean length of the edges at the vertex's hex
  // corners, along its reference patch. Vertices of the outer skin stay on
  // it, and without the release every surface vertex is on its patch.
  internal::Boundary_projector proj(b, before);
  const std::vector<double> mean_edge = corner_edge_means(m, before);
  auto off_patch = [&](const Point_3d& x, std::size_t v) {
    int foot = -1;
    return length(proj.project_surface(static_cast<Index>(v), x, foot), x);
  };
  std::vector<char> skin(m.points.size(), 0);
  for (const Boundary_quad& q : b.quads)
    if (q.other_hex == -1)
      for (Index v : q.vertices) skin[static_cast<std::size_t>(v)] = 1;
  std::size_t off = 0, skin_off = 0;
  double farthest = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    if (b.vertex_class[v] != Vertex_class::surface) continue;
    const double l = mean_edge[v];
    CHECK(off_patch(sliding.points[v], v) <= 1e-9 * l);
    const double d = off_patch(m.points[v], v);
    CHECK(d <= 0.3 * l * (1 + 1e-9));
    farthest = std::max(farthest, d / l);
    off += d > 1e-9 * l;
    skin_off += skin[v] && d > 1e-9 * l;
  }
  INFO("surface vertices off their patch: " << off << ", farthest " << farthest << " l");
  CHECK(off > 0);
  CHECK(skin_off == 0);
  CHECK(r.max_relative_volume_change <= p0.motion.volume_tolerance);
  // Measured: 13 / 0 negative hex / quad corners and 380 corners in [0, 0.2)
  // without the release (worst -0.027), none and 2 with it (worst 0.190);
  // 186 surface vertices off their patch, up to the slab's 0.3 l.
  INFO("negative hex / quad corners " << r.after.hex.negative << " / " << r.after.quad.negative << " against "
       << r0.after.hex.negative << " / " << r0.after.quad.negative << "; worst " << r.after.hex.min << " against "
       << r0.after.hex.min << "; below 0.2: " << r.after.hex.bins.counts[0] << " against " << r0.after.hex.bins.counts[0]);
  CHECK(r0.after.hex.negative > 0);
  CHECK(r.after.hex.negative + r.after.quad.negative == 0);
  CHECK(r.after.hex.min > r0.after.hex.min);
  CHECK(10 * r.after.hex.bins.counts[0] < r0.after.hex.bins.counts[0]);
}

TEST_CASE("optimize_interior: never makes a valid corner invalid, moves interior vertices only", "[optimize][global]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    Perturbed_grid g(6, 0.6, seed);
    const std::vector<Hex_corners> c0 = hex_corner_metrics(g.mesh);
    const std::vector<Point_3d> before = g.mesh.points;
    const Optimization_report r = optimize_interior(g.mesh, g.boundary);
    CHECK(r.status == Status::success);
    CHECK(r.moves_accepted > 0);
    CHECK(r.energy_after < r.energy_before);
    const std::vector<Hex_corners> c1 = hex_corner_metrics(g.mesh);
    std::size_t created = 0;
    for (std::size_t h = 0; h < c0.size(); ++h)
      for (int k = 0; k < 8; ++k) created += c0[h].jacobian[k] > 0 && !(c1[h].jacobian[k] > 0);
    CHECK(created == 0);
    CHECK(r.after.non_positive <= r.before.non_positive);
    for (std::size_t v = 0; v < before.size(); ++v)
      if (g.boundary.vertex_class[v] != Vertex_class::interior) CHECK(g.mesh.points[v] == before[v]);
  }
}

TEST_CASE("optimize_interior: on a valid mesh the floor holds and the mean quality rises", "[optimize][global]") {
  Perturbed_grid g(6, 0.3, 5);
  REQUIRE(non_positive_corners(g.mesh) == 0);
  const double min0 = min_scaled_jacobian(g.mesh);
  Global_optimization_parameters p;
  const Optimization_report r = optimize_interior(g.mesh, g.boundary, p);
  CHECK(r.status == Status::success);
  CHECK(min_scaled_jacobian(g.mesh) >= std::min(p.floor, min0));
  CHECK(r.after.mean_scaled_jacobian > r.before.mean_scaled_jacobian);
  CHECK(non_positive_corners(g.mesh) == 0);
}

TEST_CASE("optimize_interior: with active_rings only the vertices round the low corners move", "[optimize][global]") {
  // A perturbed 6^3 grid: the hexes with a corner below 0.3 and the vertices
  // within k rings of them. Ring 0: those hexes' own vertices.
  const Perturbed_grid g(6, 0.5, 3);
  auto low_hexes = [](const Hex_mesh_data& m, double below) {
    std::vector<std::size_t> out;
    const std::vector<Hex_corners> c = hex_corner_metrics(m);
    for (std::size_t h = 0; h < c.size(); ++h)
      if (*std::min_element(c[h].scaled_jacobian.begin(), c[h].scaled_jacobian.end()) < below) out.push_back(h);
    return out;
  };
  const std::vector<std::size_t> low = low_hexes(g.mesh, 0.3);
  REQUIRE(!low.empty());
  REQUIRE(low.size() < g.mesh.hexes.size() / 2);
  auto within = [&](int rings) {  // the vertices within `rings` rings of the low hexes
    std::vector<char> near(g.mesh.points.size(), 0);
    for (std::size_t h : low)
      for (Index v : g.mesh.hexes[h]) near[static_cast<std::size_t>(v)] = 1;
    for (int k = 0; k < rings; ++k) {
      std::vector<char> grown = near;
      for (const Hex& hex : g.mesh.hexes)
        if (std::any_of(hex.begin(), hex.end(), [&](Index v) { return near[static_cast<std::size_t>(v)] != 0; }))
          for (Index v : hex) grown[static_cast<std::size_t>(v)] = 1;
      near.swap(grown);
    }
    return near;
  };
  auto moved = [&](const Hex_mesh_data& m) {
    std::vector<char> out(m.points.size(), 0);
    for (std::size_t v = 0; v < m.points.size(); ++v) out[v] = m.points[v] != g.mesh.points[v];
    return out;
  };
  Global_optimization_parameters p;
  REQUIRE(p.active_rings == -1);
  Hex_mesh_data all = g.mesh;
  const Optimization_report ra = optimize_interior(all, g.boundary, p);
  REQUIRE(ra.status == Status::success);
  const std::vector<char> moved_all = moved(all);
  for (int rings : {0, 1}) {
    p.active_rings = rings;
    p.active_below = 0.3;
    Hex_mesh_data m = g.mesh;
    const Optimization_report r = optimize_interior(m, g.boundary, p);
    INFO("rings " << rings);
    CHECK(r.status == Status::success);
    CHECK(r.moves_accepted > 0);
    CHECK(r.energy_after < r.energy_before);  // both of every interior vertex
    const std::vector<char> near = within(rings), mv = moved(m);
    std::size_t inside = 0, outside = 0, outside_all = 0;
    for (std::size_t v = 0; v < mv.size(); ++v) {
      if (mv[v]) (near[v] ? inside : outside) += 1;
      if (moved_all[v] && !near[v]) ++outside_all;
    }
    CHECK(inside > 0);
    CHECK(outside == 0);
    if (rings == 0) {  // one ring already covers this small grid
      CHECK(outside_all > 0);  // without the rings, vertices far from the low corners move too
      CHECK(r.moves_accepted < ra.moves_accepted);
    }
  }
  // Bad values are refused.
  for (int k = 0; k < 3; ++k) {
    Global_optimization_parameters bad;
    if (k == 0) bad.active_rings = -2;
    if (k == 1) bad.active_rings = 101;
    if (k == 2) bad.active_below = std::numeric_limits<double>::quiet_NaN();
    Hex_mesh_data m = g.mesh;
    const Optimization_report r = optimize_interior(m, g.boundary, bad);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("active_") != std::string::npos);
    CHECK(m.points == g.mesh.points);
  }
}

TEST_CASE("improve_jacobians: raises every corner of a valid perturbed grid to the target", "[optimize][threshold]") {
  Perturbed_grid g(6, 0.35, 6);  // valid, min SJ 0.065
  REQUIRE(non_positive_corners(g.mesh) == 0);
  REQUIRE(min_scaled_jacobian(g.mesh) < 0.2);
  Threshold_parameters t;
  t.motion.boundary = Boundary_motion::fixed;
  const Optimization_report r = improve_jacobians(g.mesh, g.boundary, t);
  CHECK(r.status == Status::success);
  CHECK(min_scaled_jacobian(g.mesh) >= 0.2);
  CHECK(r.thresholds.size() == 4);
  CHECK(r.thresholds.back() == 0.2);
  CHECK(r.gradient_moves > 0);
}

TEST_CASE("improve_jacobians: the LP sweeps take only the corners below lp_threshold", "[optimize][threshold]") {
  Perturbed_grid g(6, 0.35, 6);  // valid, min SJ 0.065: nothing below the default lp_threshold 0.05
  REQUIRE(min_scaled_jacobian(g.mesh) > 0.05);
  REQUIRE(min_scaled_jacobian(g.mesh) < 0.2);
  Threshold_parameters t;
  t.motion.boundary = Boundary_motion::fixed;
  t.gradient_sweeps = 0;  // the LP sweeps alone
  t.cluster_lps = 0;
  REQUIRE(t.lp_threshold == 0.05);
  Hex_mesh_data m = g.mesh;
  const Optimization_report r = improve_jacobians(m, g.boundary, t);
  CHECK(r.status == Status::target_not_reached);
  CHECK(r.lps_solved + r.lps_skipped == 0);
  CHECK(m.points == g.mesh.points);
  // Every corner below each level: the LP raises the worst ones.
  t.lp_threshold = 1;
  Hex_mesh_data all = g.mesh;
  const Optimization_report ra = improve_jacobians(all, g.boundary, t);
  CHECK(ra.lps_solved > 0);
  CHECK(ra.moves_accepted > 0);
  CHECK(min_scaled_jacobian(all) > min_scaled_jacobian(g.mesh));
  // Out of range: refused, the mesh untouched.
  t.lp_threshold = 1.5;
  Hex_mesh_data bad = g.mesh;
  const Optimization_report rb = improve_jacobians(bad, g.boundary, t);
  CHECK(rb.status == Status::invalid_input);
  CHECK(rb.message.find("lp_threshold") != std::string::npos);
  CHECK(bad.points == g.mesh.points);
}

TEST_CASE("improve_jacobians: block moves raise the worst corner and keep the corners at the target there",
          "[optimize][threshold][cluster]") {
  Perturbed_grid g(6, 0.4, 3);  // valid, min SJ 0.022
  REQUIRE(non_positive_corners(g.mesh) == 0);
  REQUIRE(min_scaled_jacobian(g.mesh) < 0.05);
  Threshold_parameters t;
  t.motion.boundary = Boundary_motion::fixed;
  t.gradient_sweeps = 0;  // the block moves alone
  t.lp_sweeps = 0;
  t.quad_sweeps = 0;
  REQUIRE(t.cluster_lps == 400);
  Hex_mesh_data m = g.mesh;
  const Optimization_report r = improve_jacobians(m, g.boundary, t);
  CHECK(r.clusters > 0);
  CHECK(r.cluster_lps > 0);
  CHECK(r.cluster_lps <= 400);
  CHECK(r.cluster_moves > 0);
  CHECK(r.lps_solved == r.cluster_lps);
  CHECK(non_positive_corners(m) == 0);
  // Measured: 0.022 -> 0.237 in 3 blocks of one LP each.
  CHECK(r.status == Status::success);
  CHECK(min_scaled_jacobian(m) >= 0.2);
  // no corner at the target or above before falls below it
  std::size_t lost = 0, below_before = 0, below_after = 0;
  for (std::size_t h = 0; h < m.hexes.size(); ++h) {
    const Hex_corners a = hex_corner_metrics(hex_points(g.mesh, static_cast<Index>(h)));
    const Hex_corners b = hex_corner_metrics(hex_points(m, static_cast<Index>(h)));
    for (int k = 0; k < 8; ++k) {
      lost += a.scaled_jacobian[k] >= 0.2 && b.scaled_jacobian[k] < 0.2;
      below_before += a.scaled_jacobian[k] < 0.2;
      below_after += b.scaled_jacobian[k] < 0.2;
    }
  }
  CHECK(lost == 0);
  CHECK(below_after < below_before);
  // Only interior vertices move.
  for (std::size_t v = 0; v < m.points.size(); ++v)
    if (g.boundary.vertex_class[v] != Vertex_class::interior) CHECK(m.points[v] == g.mesh.points[v]);
  // The budget holds, and 0 switches them off.
  INFO("clusters " << r.clusters << ", LPs " << r.cluster_lps << ", moves " << r.cluster_moves);
  CHECK(r.cluster_lps > 1);
  t.cluster_lps = 1;
  Hex_mesh_data few = g.mesh;
  CHECK(improve_jacobians(few, g.boundary, t).cluster_lps == 1);
  CHECK(min_scaled_jacobian(few) < 0.2);
  t.cluster_lps = 0;
  Hex_mesh_data none = g.mesh;
  const Optimization_report r0 = improve_jacobians(none, g.boundary, t);
  CHECK(r0.clusters == 0);
  CHECK(none.points == g.mesh.points);
  // Out of range: refused, the mesh untouched.
  for (int which = 0; which < 3; ++which) {
    Threshold_parameters bad = t;
    if (which == 0) bad.cluster_lps = -1;
    if (which == 1) bad.cluster_rings = 4;
    if (which == 2) bad.cluster_iterations = 0;
    Hex_mesh_data untouched = g.mesh;
    const Optimization_report rb = improve_jacobians(untouched, g.boundary, bad);
    CHECK(rb.status == Status::invalid_input);
    CHECK(rb.message.find("cluster_") != std::string::npos);
    CHECK(untouched.points == g.mesh.points);
  }
}

TEST_CASE("improve_jacobians: block moves keep the short edges of thin hexes at their floor and still raise them",
          "[optimize][threshold][cluster]") {
  // The 15 hexes round the four interior vertices (12, 30, 34, 39) of the
  // worst hex left by `hexflow improve` (eefae05) on `hexflow generate voronoi
  // --n 12 --grains 6 --seed 5`: thin pillow hexes along the skin, worst corner
  // 0.1353. The edge 34-22 is 1.005 times its floor min_edge_fraction l_v, and
  // every block move the LP found without edge rows shortened it below the
  // floor at each halving: the worst corner stayed at 0.1353.
  const std::vector<Point_3d> points = {
      {{11.28167720327527, 7.446538573309517, 0.0}},
      {{11.004296758511822, 8.104437255775046, 0.0}},
      {{12.0, 7.994292515106842, 0.0}},
      {{10.939021996244762, 9.211282413430533, 0.0}},
      {{10.973826197275988, 8.859985742044937, 0.7893320523524808}},
      {{12.0, 8.979753592510022, 0.0}},
      {{11.280390795489913, 7.362561114655045, 0.6427502755032709}},
      {{11.733733706787996, 7.305278183229576, 0.6593897178435266}},
      {{11.129688155123292, 8.040063767576312, 0.26022624354545837}},
      {{11.229627861817951, 7.819440910055921, 1.2567973934678114}},
      {{11.64728560944899, 8.010459226659098, 0.6044773751155634}},
      {{11.537575243440843, 7.778800997333429, 1.360152810996218}},
      {{10.978008045803321, 9.160232312333488, 0.028776746118320373}},
      {{11.297972222578794, 8.61094666482813, 0.7536515840169669}},
      {{11.730774067016409, 8.803576874695608, 0.20678406945900354}},
      {{11.896813808539422, 8.745942770063067, 0.7810023273363665}},
      {{11.36135185388103, 7.446847201361722, 0.0}},
      {{11.73722716136446, 7.30416655680093, 0.0}},
      {{10.969430799843797, 7.885351112759583, 0.20791640799251027}},
      {{11.126714780070378, 8.035249895247663, 0.0}},
      {{11.836996258929483, 8.013887513744084, 0.0}},
      {{10.927583540609842, 9.05837564548913, 0.09836664473279089}},
      {{11.021765984241627, 9.107465857317097, 0.0}},
      {{11.061969937720146, 9.15537841777606, 0.10980847676180965}},
      {{10.966818828969021, 8.790995577014781, 0.7741963493897971}},
      {{11.323884227887657, 8.740573216602819, 0.8277446753889244}},
      {{11.632098717918737, 8.765642171181753, 0.0}},
      {{11.940387772237994, 8.990556089516163, 0.05334522645108031}},
      {{11.325305510044258, 7.492466734774324, 0.45497118755192334}},
      {{11.692162191207938, 7.356736079178126, 0.40663904807279155}},
      {{11.139198813385011, 8.216377888926626, 0.10539726344120752}},
      {{11.087245353407724, 7.975558419603584, 0.27209717928273425}},
      {{11.077240689229653, 7.756021206339322, 1.0024643818335237}},
      {{11.610476719062762, 8.100248849929008, 0.4852582410549116}},
      {{10.994709075046526, 9.12602849811349, 0.027433542648880066}},
      {{11.030622296421035, 9.144458147593122, 0.07062494861877068}},
      {{10.973123608373077, 9.100579419549241, 0.06888993891801899}},
      {{11.351043335496504, 8.594671191173399, 0.8325542247523979}},
      {{11.231861784585943, 8.63747478073839, 0.7331842152303775}},
      {{11.6036427054099, 8.815460318829054, 0.1658721921649271}},
      {{11.788464913883585, 8.9616134718532, 0.12073581855001853}},
      {{11.785135256010692, 8.749205444902382, 0.817030112437682}},
  };
  const std::vector<Hex> hexes = {
      {{8, 10, 14, 12, 9, 11, 15, 13}},
      {{28, 30, 33, 29, 16, 19, 20, 17}},
      {{30, 34, 39, 33, 19, 22, 26, 20}},
      {{28, 29, 33, 30, 6, 7, 10, 8}},
      {{28, 30, 19, 16, 6, 8, 1, 0}},
      {{30, 33, 39, 34, 8, 10, 14, 12}},
      {{30, 34, 22, 19, 8, 12, 3, 1}},
      {{34, 39, 26, 22, 12, 14, 5, 3}},
      {{39, 33, 20, 26, 14, 10, 2, 5}},
      {{40, 41, 37, 35, 14, 15, 13, 12}},
      {{40, 35, 23, 27, 14, 12, 3, 5}},
      {{35, 37, 25, 23, 12, 13, 4, 3}},
      {{36, 38, 32, 31, 12, 13, 9, 8}},
      {{36, 31, 18, 21, 12, 8, 1, 3}},
      {{38, 36, 21, 24, 13, 12, 3, 4}},
  };

  Hex_mesh_data mesh;
  mesh.points = points;
  mesh.hexes = hexes;
  mesh.materials.assign(hexes.size(), 0);
  const Boundary_data boundary = boundary_of(mesh);
  for (Index v : {12, 30, 34, 39}) REQUIRE(boundary.vertex_class[static_cast<std::size_t>(v)] == Vertex_class::interior);
  REQUIRE(non_positive_corners(mesh) == 0);
  const double before = min_scaled_jacobian(mesh);
  REQUIRE(before == Approx(0.1353).margin(1e-4));
  Threshold_parameters t;
  t.motion.boundary = Boundary_motion::fixed;
  t.gradient_sweeps = 0;  // the block moves alone
  t.lp_sweeps = 0;
  t.quad_sweeps = 0;
  Hex_mesh_data m = mesh;
  const Optimization_report r = improve_jacobians(m, boundary, t);
  INFO("clusters " << r.clusters << ", LPs " << r.cluster_lps << ", moves " << r.cluster_moves << ", worst "
                   << min_scaled_jacobian(m));
  CHECK(r.cluster_moves > 0);
  CHECK(non_positive_corners(m) == 0);
  // Measured: 0.1353 -> 0.2002 in four block moves (none without the rows).
  CHECK(r.status == Status::success);
  CHECK(min_scaled_jacobian(m) >= 0.2);
  // No edge at a moved vertex is shorter than min(its length before, the
  // floor at the vertex before), and no corner at the target before is below
  // it after.
  const std::vector<double> l = corner_edge_means(mesh, mesh.points);
  std::size_t moved = 0, too_short = 0, lost = 0;
  for (std::size_t h = 0; h < m.hexes.size(); ++h) {
    const Hex& hex = m.hexes[h];
    const Hex_corners a = hex_corner_metrics(hex_points(mesh, static_cast<Index>(h)));
    const Hex_corners b = hex_corner_metrics(hex_points(m, static_cast<Index>(h)));
    for (int k = 0; k < 8; ++k) {
      lost += a.scaled_jacobian[k] >= 0.2 && b.scaled_jacobian[k] < 0.2;
      const Index v = hex[k];
      if (m.points[v] == mesh.points[v]) continue;
      ++moved;
      for (int j = 0; j < 3; ++j) {
        const Index w = hex[internal::corner_neighbors[k][j]];
        const double floor = std::min(length(mesh.points[v], mesh.points[w]), t.motion.min_edge_fraction * l[v]);
        too_short += length(m.points[v], m.points[w]) < floor;
      }
    }
  }
  CHECK(moved > 0);
  CHECK(too_short == 0);
  CHECK(lost == 0);
}

// The block moves alone (no gradient, LP, quad or condition moves) on `m`,
// with interior blocks only and with block slides.
struct Block_runs {
  Hex_mesh_data inner, slid;
  Optimization_report interior, sliding;
};
static Block_runs block_moves_alone(const Hex_mesh_data& m, const Boundary_data& b) {
  Threshold_parameters t;
  t.gradient_sweeps = t.lp_sweeps = t.quad_sweeps = 0;
  t.condition_target = 0;
  Block_runs r{m, m, {}, {}};
  t.cluster_sliding = false;
  r.interior = improve_jacobians(r.inner, b, t);
  t.cluster_sliding = true;
  r.sliding = improve_jacobians(r.slid, b, t);
  return r;
}

TEST_CASE("improve_jacobians: block moves slide the hex's boundary vertices where its interior ones stop",
          "[optimize][threshold][cluster]") {
  // A 6^3 grid, every vertex moved by up to 0.4 (those on the box's sides
  // within their side): valid, worst corner 0.050, at the skin. Measured
  // (2026-12-24, block moves alone): interior blocks stop at 0.051, blocks
  // with the hex's sliding vertices reach 0.268. (Of seeds 1-40, the block
  // slides gained on 4 (11, 19, 22, 26), each to the target; on the others
  // the interior blocks reached it alone.)
  Hex_mesh_data m = unit_grid(6);
  perturb_vertices(m, 0.4, 22);
  const Boundary_data b = boundary_of(m);
  REQUIRE(non_positive_corners(m) == 0);
  const double worst = min_scaled_jacobian(m);
  REQUIRE(worst < 0.2);

  REQUIRE(Threshold_parameters().cluster_sliding);
  const Block_runs runs = block_moves_alone(m, b);
  const Hex_mesh_data &inner = runs.inner, &slid = runs.slid;
  const Optimization_report &ri = runs.interior, &rs = runs.sliding;
  INFO("worst " << worst << " -> interior blocks " << min_scaled_jacobian(inner) << ", sliding blocks "
                << min_scaled_jacobian(slid) << "; " << rs.cluster_slides << " slides in " << rs.cluster_moves
                << " block moves (" << ri.cluster_moves << " without)");
  CHECK(ri.cluster_slides == 0);
  CHECK(ri.status == Status::target_not_reached);
  CHECK(min_scaled_jacobian(inner) < 0.2);
  CHECK(rs.cluster_slides > 0);
  CHECK(rs.boundary_moves == rs.cluster_slides);  // no other moves ran
  CHECK(rs.status == Status::success);
  CHECK(min_scaled_jacobian(slid) >= 0.2);
  CHECK(non_positive_corners(slid) == 0);
  // Without slides only interior vertices move; with them boundary vertices
  // too, each within the sides of the box it lies on.
  std::size_t boundary_moved = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    if (b.vertex_class[v] == Vertex_class::interior) continue;
    CHECK(inner.points[v] == m.points[v]);
    boundary_moved += slid.points[v] != m.points[v];
    for (int a = 0; a < 3; ++a)
      if (m.points[v][a] == 0 || m.points[v][a] == 6) CHECK(std::fabs(slid.points[v][a] - m.points[v][a]) <= 1e-12);
  }
  CHECK(boundary_moved > 0);
  // No hex corner at the target falls below it, no boundary-quad corner below
  // min(the quads' worst before, 0.2), and the box keeps its volume.
  std::size_t lost = 0;
  for (std::size_t h = 0; h < m.hexes.size(); ++h) {
    const Hex_corners c0 = hex_corner_metrics(hex_points(m, static_cast<Index>(h)));
    const Hex_corners c1 = hex_corner_metrics(hex_points(slid, static_cast<Index>(h)));
    for (int k = 0; k < 8; ++k) lost += c0.scaled_jacobian[k] >= 0.2 && c1.scaled_jacobian[k] < 0.2;
  }
  CHECK(lost == 0);
  auto quad_min = [&](const Hex_mesh_data& x) {
    double q = 1;
    for (const Quad_corners& c : quad_corner_metrics(x.points, b.quads))
      for (double s : c.scaled_jacobian) q = std::min(q, s);
    return q;
  };
  CHECK(quad_min(slid) >= std::min(quad_min(m), 0.2));
  CHECK(std::fabs(volumes(slid).at(0) - 216.0) <= 1e-9);
}

TEST_CASE("improve_jacobians: block slides on a faceted interface follow the projection's two directions",
          "[optimize][threshold][cluster]") {
  // The snapped polycrystal of the junction test, made valid by the
  // optimiser with interior block moves only: worst corner 0.1900, in a hex
  // whose 8 vertices are on the boundary. Its interfaces are faceted, so a
  // sliding vertex moved in its tangent plane lands, projected, on one of its
  // facets: with the tangent directions in the LP every halving of the block
  // move lost, and the block was refused; with the projected directions
  // (each sign of a column on its own) it reaches 0.2015 (measured
  // 2026-12-24).
  Hex_mesh_data m = snapped_polycrystal_10();
  const Boundary_data b = boundary_of(m);
  Hex_optimization_parameters p;
  p.threshold_pass.cluster_sliding = false;
  optimize_hex_mesh(m, b, p);
  REQUIRE(non_positive_corners(m) == 0);
  const double worst = min_scaled_jacobian(m);
  REQUIRE(worst < 0.2);
  const Block_runs runs = block_moves_alone(m, b);
  const Hex_mesh_data &inner = runs.inner, &slid = runs.slid;
  const Optimization_report &ri = runs.interior, &rs = runs.sliding;
  INFO("worst " << worst << " -> interior blocks " << min_scaled_jacobian(inner) << ", sliding blocks "
                << min_scaled_jacobian(slid) << "; " << rs.cluster_slides << " slides");
  CHECK(ri.cluster_moves == 0);  // no interior vertex to move there
  CHECK(min_scaled_jacobian(inner) == worst);
  CHECK(rs.cluster_slides > 0);
  CHECK(min_scaled_jacobian(slid) >= 0.2);
  CHECK(rs.status == Status::success);
  CHECK(non_positive_corners(slid) == 0);
  // The moved boundary vertices stay on the interface as their single moves
  // would: no material off by more than the volume guard.
  const std::map<int, double> v0 = volumes(m), v1 = volumes(slid);
  for (const auto& [material, volume] : v0)
    CHECK(std::fabs(v1.at(material) - volume) <= 0.004 * std::fabs(volume) * (1 + 1e-9));
}

TEST_CASE("improve_jacobians: corners with a nearly collapsed edge get their condition number lowered",
          "[optimize][threshold][condition]") {
  // The 14 hexes round the interior vertices 20 and 36 of the corner with the
  // largest condition number (142.9) left by `hexflow improve` (e6de853) on
  // `hexflow generate voronoi --n 12 --grains 6 --seed 4`: their edge is
  // 0.0094 long (1.2 % of the mean edge there), every scaled Jacobian is at
  // 0.2 or above. Moved down the gradient of that corner's condition number,
  // either vertex inverts a neighbouring corner of the edge within 0.004;
  // moved away from the other end, it lengthens the edge.
  const std::vector<Point_3d> points = {
      {{8.517034209333804, 8.553042474820693, 5.545794829513861}},
      {{9.786807798088232, 8.160783543914603, 4.564727167382729}},
      {{8.67913584838196, 9.197402247235045, 5.346053930929208}},
      {{9.85611613027155, 8.881890212623208, 4.501852518877674}},
      {{9.262872794687025, 7.063786731170261, 5.977212378059498}},
      {{9.931123668262478, 7.212120664098315, 6.0919029969072875}},
      {{9.478427032121486, 7.613840494906054, 6.0598674070526135}},
      {{10.138264343574516, 7.795959588665054, 6.151161007260317}},
      {{9.25312680171594, 8.85244392827911, 5.68240893162422}},
      {{9.997532457202173, 9.04610404911059, 5.8396625528419515}},
      {{8.366628873377255, 7.2476673020850315, 4.353286618099365}},
      {{9.029775365585213, 7.250910423998163, 4.556385909723424}},
      {{9.703978568972246, 7.468173658628516, 4.574069816505562}},
      {{8.310008014992816, 7.9826878723708665, 4.481020206435467}},
      {{9.07664258180136, 8.00643761903701, 4.630521490257816}},
      {{9.101984543929248, 8.803888444722487, 4.4161468851894785}},
      {{8.48167118315324, 7.279457635919367, 5.315983220701111}},
      {{9.27130818598501, 7.289823036642517, 5.416200156270457}},
      {{9.896155073565522, 7.430281857090567, 5.4218224181659185}},
      {{8.314885331167671, 7.736878690862681, 5.325187411421003}},
      {{9.12503587951545, 7.905759783655801, 5.776123646578186}},
      {{9.955591756161011, 8.106376508999457, 5.411173404346939}},
      {{9.496987689594427, 8.744081017602797, 5.0438950667252636}},
      {{10.077858734169999, 8.837820049486453, 5.116735990358767}},
      {{7.945535764994115, 8.474734865112193, 5.219823480599728}},
      {{8.558233024746785, 7.378255701937797, 5.857451857317834}},
      {{8.939804386053455, 7.485357300987782, 5.937096981525525}},
      {{8.07956850204068, 7.76299539521578, 5.604872848237957}},
      {{8.961828661719139, 8.101533343637815, 5.994928053442094}},
      {{9.877193603735996, 8.33538911967974, 5.935689496255682}},
      {{8.257615436535724, 8.389854515447595, 4.866421318776016}},
      {{8.785283201587642, 8.364951977261102, 5.075400935729676}},
      {{8.842431570404383, 8.959352141136483, 4.913556665256637}},
      {{8.522417640506792, 7.4382424637267945, 5.551642769132941}},
      {{9.11223547871769, 7.380999320763198, 5.5138531439709215}},
      {{8.334591483206099, 7.853461288476654, 5.476883485247806}},
      {{9.117328405282752, 7.90990564714181, 5.779419848288065}},
      {{9.922589918787896, 8.368248886605064, 5.621434638612174}},
      {{9.35602684935557, 8.847517490411184, 5.333759112207983}},
      {{10.039367361012763, 8.961445037015036, 5.546951720911067}},
  };
  const std::vector<Hex> hexes = {
      {{10, 11, 14, 13, 16, 17, 20, 19}},
      {{11, 12, 1, 14, 17, 18, 21, 20}},
      {{14, 1, 3, 15, 20, 21, 23, 22}},
      {{33, 34, 36, 35, 25, 26, 28, 27}},
      {{31, 30, 35, 36, 0, 24, 27, 28}},
      {{17, 18, 21, 20, 4, 5, 7, 6}},
      {{36, 37, 39, 38, 28, 29, 9, 8}},
      {{32, 31, 36, 38, 2, 0, 28, 8}},
      {{33, 35, 36, 34, 16, 19, 20, 17}},
      {{34, 36, 28, 26, 17, 20, 6, 4}},
      {{31, 36, 35, 30, 14, 20, 19, 13}},
      {{36, 38, 39, 37, 20, 22, 23, 21}},
      {{36, 37, 29, 28, 20, 21, 7, 6}},
      {{32, 38, 36, 31, 15, 22, 20, 14}},
  };

  Hex_mesh_data mesh;
  mesh.points = points;
  mesh.hexes = hexes;
  mesh.materials.assign(hexes.size(), 0);
  const Boundary_data boundary = boundary_of(mesh);
  for (Index v : {20, 36}) REQUIRE(boundary.vertex_class[static_cast<std::size_t>(v)] == Vertex_class::interior);
  auto largest_condition = [](const Hex_mesh_data& d) {
    double c = 0;
    for (std::size_t h = 0; h < d.hexes.size(); ++h)
      for (double x : hex_corner_metrics(hex_points(d, static_cast<Index>(h))).condition) c = std::max(c, x);
    return c;
  };
  REQUIRE(non_positive_corners(mesh) == 0);
  const double sj_before = min_scaled_jacobian(mesh);
  REQUIRE(sj_before >= 0.2);
  REQUIRE(largest_condition(mesh) == Approx(142.9).margin(0.1));
  Threshold_parameters t;
  t.motion.boundary = Boundary_motion::fixed;
  t.gradient_sweeps = 0;  // the condition moves alone
  t.lp_sweeps = 0;
  t.quad_sweeps = 0;
  t.cluster_lps = 0;
  REQUIRE(t.condition_target == 100);
  Hex_mesh_data m = mesh;
  const Optimization_report r = improve_jacobians(m, boundary, t);
  INFO("condition moves " << r.condition_moves << ", largest condition number " << largest_condition(m));
  CHECK(r.condition_moves > 0);
  CHECK(r.moves_accepted == r.condition_moves);
  CHECK(largest_condition(m) <= 100);
  CHECK(non_positive_corners(m) == 0);
  CHECK(min_scaled_jacobian(m) >= 0.2);  // the scaled Jacobians stay at the target
  CHECK(length(m.points[20], m.points[36]) > 5 * length(mesh.points[20], mesh.points[36]));

  // Off (condition_target 0, or no sweeps): nothing moves.
  for (int which = 0; which < 2; ++which) {
    Threshold_parameters off = t;
    if (which == 0) off.condition_target = 0;
    else off.condition_sweeps = 0;
    Hex_mesh_data n = mesh;
    const Optimization_report ro = improve_jacobians(n, boundary, off);
    CHECK(ro.condition_moves == 0);
    CHECK(n.points == mesh.points);
  }
  // Refused: a target in (0, 1) (no corner is below 1), negative sweeps.
  for (int which = 0; which < 2; ++which) {
    Threshold_parameters bad = t;
    if (which == 0) bad.condition_target = 0.5;
    else bad.condition_sweeps = -1;
    Hex_mesh_data untouched = mesh;
    const Optimization_report rb = improve_jacobians(untouched, boundary, bad);
    CHECK(rb.status == Status::invalid_input);
    CHECK(rb.message.find("condition_") != std::string::npos);
    CHECK(untouched.points == mesh.points);
  }
}

TEST_CASE("improve_jacobians: the negative boundary-quad corners of a valid polycrystal are raised to the target",
          "[optimize][threshold][quad]") {
  // `hexflow generate voronoi --n 8 --grains 4 --seed 2 --perturb 0.35`:
  // every hex corner above 0.16, four boundary-quad corners negative.
  Hex_mesh_data d = make_voronoi_polycrystal(8, 4, 2);
  perturb_vertices(d, 0.35, 1002);
  const Boundary_data b = boundary_of(d);
  const Mesh_statistics s0 = compute_statistics(d, b);
  REQUIRE(s0.hex.negative == 0);
  REQUIRE(s0.hex.min > 0.16);
  REQUIRE(s0.quad.negative == 4);
  REQUIRE(s0.quad.min < -0.16);
  const std::map<int, double> v0 = volumes(d);

  Threshold_parameters t;
  REQUIRE(t.quad_threshold == 0.2);
  REQUIRE(t.quad_sweeps == 10);
  Hex_mesh_data m = d;
  const Optimization_report r = improve_jacobians(m, b, t);
  const Mesh_statistics s1 = compute_statistics(m, b);
  CHECK(r.quad_moves > 0);
  CHECK(s1.quad.negative == 0);
  CHECK(s1.quad.min >= 0.2);
  CHECK(s1.hex.negative == 0);
  CHECK(s1.hex.min >= s0.hex.min);  // the hex corners were raised as well
  for (const auto& e : volumes(m)) CHECK(std::fabs(e.second - v0.at(e.first)) <= 0.004 * std::fabs(v0.at(e.first)));

  // Without the quad sweeps the hex moves leave the quad corners as they are.
  t.quad_sweeps = 0;
  Hex_mesh_data n = d;
  const Optimization_report rn = improve_jacobians(n, b, t);
  const Mesh_statistics sn = compute_statistics(n, b);
  CHECK(rn.quad_moves == 0);
  CHECK(sn.quad.negative == 4);
  CHECK(sn.quad.min < -0.16);

  // Out of range: refused, the mesh untouched.
  for (const auto& bad : {std::make_pair(1.5, 10), std::make_pair(0.2, -1)}) {
    t.quad_threshold = bad.first;
    t.quad_sweeps = bad.second;
    Hex_mesh_data u = d;
    const Optimization_report ru = improve_jacobians(u, b, t);
    CHECK(ru.status == Status::invalid_input);
    CHECK(ru.message.find("quad") != std::string::npos);
    CHECK(u.points == d.points);
  }
}

TEST_CASE("optimize_hex_mesh: the stages are ranked by inverted quad corners too", "[optimize][quad]") {
  // `hexflow generate voronoi --n 14 --grains 8 --seed 2 --perturb 0.3`: valid hexes (worst 0.31),
  // 11 negative boundary-quad corners. The threshold pass raises them and lowers the worst hex
  // corner a little; ranked by the hex minimum alone it was thrown away whole.
  Hex_mesh_data d = make_voronoi_polycrystal(14, 8, 2);
  perturb_vertices(d, 0.3, 1002);
  const Boundary_data b = boundary_of(d);
  const Mesh_statistics s0 = compute_statistics(d, b);
  REQUIRE(s0.hex.negative == 0);
  REQUIRE(s0.quad.negative == 11);
  Hex_mesh_data m = d;
  const Hex_optimization_report r = optimize_hex_mesh(m, b);
  const Mesh_statistics s1 = compute_statistics(m, b);
  CHECK_FALSE(r.restored_best);
  CHECK(s1.hex.negative == 0);
  CHECK(s1.hex.min > s0.hex.min);
  CHECK(s1.quad.negative == 0);
  CHECK(s1.quad.min >= 0.2);
  CHECK(r.stages.back().quad_moves > 0);
}

TEST_CASE("optimize_hex_mesh: per-material volumes of a perturbed Voronoi polycrystal stay within 0.5 %",
          "[optimize][slide][volume]") {
  Hex_mesh_data m = make_voronoi_polycrystal(10, 6, 4);
  const Boundary_data b = boundary_of(m);
  perturb_vertices(m, 0.4, 21);  // interfaces too: the reference interface is the perturbed one
  perturb_interior(m, b, 0.3, 22);
  const std::vector<Point_3d> input = m.points;
  const std::map<int, double> v0 = volumes(m);
  const Hex_optimization_report r = optimize_hex_mesh(m, b);
  REQUIRE(r.status != Status::invalid_input);
  CHECK(r.corners_after.non_positive <= r.corners_before.non_positive);
  CHECK(r.corners_after.negative == 0);
  const std::map<int, double> v1 = volumes(m);
  REQUIRE(v0.size() == 6);
  std::size_t boundary_moved = 0;
  for (const auto& e : v0) CHECK(std::fabs(v1.at(e.first) - e.second) <= 0.005 * e.second);
  CHECK(r.max_relative_volume_change <= 0.005);
  REQUIRE(r.volumes.size() == 6);
  // Every curve vertex is on the input interface, every junction within its
  // ball (Motion_parameters::junction_radius), every surface vertex within
  // Motion_parameters::surface_release_radius of its patch; without the
  // release every surface vertex is on it.
  internal::Boundary_projector proj(b, input);
  const std::vector<double> mean_edge = corner_edge_means(m, input);
  const Motion_parameters motion;
  REQUIRE(motion.surface_release_radius == 0.3);
  auto off_interface = [&](const Hex_mesh_data& mesh, std::size_t v) {
    int foot = -1;
    const Point_3d f = b.vertex_class[v] == Vertex_class::surface
                           ? proj.project_surface(static_cast<Index>(v), mesh.points[v], foot)
                           : proj.project_curve(static_cast<Index>(v), mesh.points[v], foot);
    return std::hypot(f[0] - mesh.points[v][0], f[1] - mesh.points[v][1], f[2] - mesh.points[v][2]);
  };
  double worst_curve = 0;
  std::size_t released = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const Vertex_class c = b.vertex_class[v];
    if (c == Vertex_class::fixed) CHECK(length(m.points[v], input[v]) <= 0.3 * mean_edge[v] * (1 + 1e-12));
    if (c != Vertex_class::surface && c != Vertex_class::curve) continue;
    boundary_moved += m.points[v] != input[v];
    const double off = off_interface(m, v);
    if (c == Vertex_class::curve) worst_curve = std::max(worst_curve, off);
    if (c == Vertex_class::surface) {
      CHECK(off <= motion.surface_release_radius * mean_edge[v] * (1 + 1e-12));
      released += off > 1e-9;
    }
  }
  CHECK(boundary_moved > 0);
  CHECK(worst_curve < 1e-9);
  CHECK(released > 0);
  Hex_optimization_parameters sliding;
  sliding.motion.surface_release_radius = 0;
  Hex_mesh_data s(m);
  s.points = input;
  REQUIRE(optimize_hex_mesh(s, b, sliding).corners_after.negative == 0);
  double worst_surface = 0;
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (b.vertex_class[v] == Vertex_class::surface) worst_surface = std::max(worst_surface, off_interface(s, v));
  CHECK(worst_surface < 1e-9);
}

TEST_CASE("optimize_hex_mesh: reference_volumes replace the volumes at the reference points", "[optimize][slide][volume]") {
  Hex_mesh_data m = make_voronoi_polycrystal(10, 6, 4);
  const Boundary_data b = boundary_of(m);
  perturb_vertices(m, 0.4, 21);
  perturb_interior(m, b, 0.3, 22);
  const std::map<int, double> v0 = volumes(m);
  // A reference 1 % above every current volume (as after a fairing that
  // shrank the grains): sliding may only move a volume towards it or stay
  // within the tolerance of it.
  Hex_optimization_parameters p;
  for (const auto& e : v0) p.motion.reference_volumes[e.first] = 1.01 * e.second;
  const Hex_optimization_report r = optimize_hex_mesh(m, b, p);
  REQUIRE(r.status != Status::invalid_input);
  REQUIRE(r.volumes.size() == v0.size());
  const std::map<int, double> v1 = volumes(m);
  for (const Material_volume_change& c : r.volumes) {
    CAPTURE(c.material);
    CHECK(c.reference == 1.01 * v0.at(c.material));
    const double before = std::fabs(v0.at(c.material) - c.reference), after = std::fabs(v1.at(c.material) - c.reference);
    CHECK(after <= std::max(before, p.motion.volume_tolerance * c.reference) * (1 + 1e-9));
  }
}

TEST_CASE("optimize_hex_mesh: an unreachable target gives target_not_reached and keeps the best mesh",
          "[optimize][status]") {
  Perturbed_grid g;
  perturb_vertices(g.mesh, 0.3, 5);  // the skin too (in its planes), and it stays fixed
  Hex_optimization_parameters p;
  p.target = 0.97;
  p.motion.boundary = Boundary_motion::fixed;
  const Hex_optimization_report r = optimize_hex_mesh(g.mesh, g.boundary, p);
  CHECK(r.status == Status::target_not_reached);
  CHECK_FALSE(r.message.empty());
  CHECK(r.corners_after.non_positive == 0);
  CHECK(r.corners_after.min_scaled_jacobian > r.corners_before.min_scaled_jacobian);
  CHECK(non_positive_corners(g.mesh) == 0);

  // Every vertex fixed: nothing can move, the inverted corner stays, the mesh is untouched.
  Hex_mesh_data one = unit_grid(1);
  const Boundary_data b1 = boundary_of(one);
  one.points[6] = {{0.2, 0.3, 0.1}};  // corner 6 pushed through the hex
  REQUIRE(non_positive_corners(one) > 0);
  const std::vector<Point_3d> before = one.points;
  const Hex_optimization_report r1 = optimize_hex_mesh(one, b1);
  CHECK(r1.status == Status::target_not_reached);
  CHECK(one.points == before);
  CHECK(r1.corners_after.negative == r1.corners_before.negative);
}

TEST_CASE("optimization: bad input gives invalid_input and leaves the mesh untouched", "[optimize][input]") {
  const Perturbed_grid g;
  auto expect_refused = [](Hex_mesh_data m, const Boundary_data& b, const Hex_optimization_parameters& p) {
    const Hex_mesh_data copy = m;
    const Hex_optimization_report r = optimize_hex_mesh(m, b, p);
    CHECK(r.status == Status::invalid_input);
    CHECK_FALSE(r.message.empty());
    CHECK(m.points == copy.points);
    CHECK(m.hexes == copy.hexes);
    Untangle_parameters u;
    u.motion = p.motion;
    CHECK(untangle(m, b, u).status == Status::invalid_input);
    Threshold_parameters t;
    t.motion = p.motion;
    CHECK(improve_jacobians(m, b, t).status == Status::invalid_input);
    CHECK(m.points == copy.points);
  };
  const Hex_optimization_parameters defaults;
  {
    Hex_mesh_data m = g.mesh;
    m.points[3][1] = std::numeric_limits<double>::quiet_NaN();
    const Hex_mesh_data copy = m;
    Hex_optimization_parameters p;
    const Hex_optimization_report r = optimize_hex_mesh(m, g.boundary, p);
    CHECK(r.status == Status::invalid_input);
    CHECK(r.message.find("vertex 3") != std::string::npos);
    CHECK(std::isnan(m.points[3][1]));
    CHECK(optimize_interior(m, g.boundary).status == Status::invalid_input);
  }
  {
    Hex_mesh_data m = g.mesh;
    m.materials.pop_back();
    expect_refused(m, g.boundary, defaults);
  }
  {
    Hex_mesh_data m = g.mesh;
    m.hexes[4][2] = static_cast<Index>(m.points.size());
    expect_refused(m, g.boundary, defaults);
    m.hexes[4][2] = -1;
    expect_refused(m, g.boundary, defaults);
    m.hexes[4][2] = m.hexes[4][3];
    expect_refused(m, g.boundary, defaults);
  }
  {
    Boundary_data b = g.boundary;
    b.vertex_class.pop_back();
    expect_refused(g.mesh, b, defaults);
    b = g.boundary;
    b.quads[0].patch = 1000;
    expect_refused(g.mesh, b, defaults);
    b = g.boundary;
    for (std::size_t v = 0; v < b.vertex_class.size(); ++v)
      if (b.vertex_class[v] == Vertex_class::curve) {
        b.vertex_curve[v] = -1;
        break;
      }
    expect_refused(g.mesh, b, defaults);
  }
  {
    Hex_optimization_parameters p;
    std::vector<Point_3d> wrong(3);
    p.motion.reference_points = &wrong;
    expect_refused(g.mesh, g.boundary, p);
    p = Hex_optimization_parameters();
    p.motion.volume_tolerance = -1;
    expect_refused(g.mesh, g.boundary, p);
    for (double bad : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
      p = Hex_optimization_parameters();
      p.motion.surface_release_radius = bad;
      expect_refused(g.mesh, g.boundary, p);
      p = Hex_optimization_parameters();
      p.motion.surface_release_below = bad == 1.5 ? -1.5 : bad == -0.1 ? 1.1 : bad;
      expect_refused(g.mesh, g.boundary, p);
    }
    // Reference volumes: every material needs one, finite.
    p = Hex_optimization_parameters();
    p.motion.reference_volumes[-12345] = 1.0;  // not empty, but none for the mesh's materials
    expect_refused(g.mesh, g.boundary, p);
    p.motion.reference_volumes.clear();
    for (int m : g.mesh.materials) p.motion.reference_volumes[m] = std::numeric_limits<double>::quiet_NaN();
    expect_refused(g.mesh, g.boundary, p);
    p = Hex_optimization_parameters();
    p.local.trust_region = 0;
    Hex_mesh_data m = g.mesh;
    CHECK(optimize_hex_mesh(m, g.boundary, p).status == Status::invalid_input);
    p = Hex_optimization_parameters();
    p.global.time_step = std::numeric_limits<double>::infinity();
    CHECK(optimize_hex_mesh(m, g.boundary, p).status == Status::invalid_input);
    p = Hex_optimization_parameters();
    p.threshold_pass.levels = 0;
    CHECK(optimize_hex_mesh(m, g.boundary, p).status == Status::invalid_input);
    CHECK(m.points == g.mesh.points);
  }
}

TEST_CASE("optimize_hex_mesh: two runs are bit-identical", "[optimize][determinism]") {
  Hex_mesh_data m = make_voronoi_polycrystal(8, 4, 2);
  const Boundary_data b = boundary_of(m);
  perturb_vertices(m, 0.35, 3);
  perturb_interior(m, b, 0.3, 4);
  Hex_mesh_data a = m, c = m;
  const Hex_optimization_report ra = optimize_hex_mesh(a, b);
  const Hex_optimization_report rc = optimize_hex_mesh(c, b);
  CHECK(a.points == c.points);
  REQUIRE(ra.stages.size() == rc.stages.size());
  for (std::size_t i = 0; i < ra.stages.size(); ++i) {
    CHECK(ra.stages[i].moves_accepted == rc.stages[i].moves_accepted);
    CHECK(ra.stages[i].lps_solved == rc.stages[i].lps_solved);
  }
  CHECK(a.points != m.points);
}

TEST_CASE("optimize_hex_mesh: one thread and all threads give bit-identical results", "[optimize][determinism][threads]") {
  // 8,000 hexes: enough for the parallel loops (corner values, gradients,
  // summaries, volumes, statistics) to split into several tasks.
  Hex_mesh_data m = make_voronoi_polycrystal(20, 6, 2);
  const Boundary_data b = boundary_of(m);
  perturb_vertices(m, 0.35, 3);
  perturb_interior(m, b, 0.3, 4);
  Hex_mesh_data a = m, c = m;
  Hex_optimization_report ra;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    ra = optimize_hex_mesh(a, b);
  }
  const Hex_optimization_report rc = optimize_hex_mesh(c, b);
  CHECK(ra.corners_before.non_positive > 0);
  CHECK(a.points != m.points);
  CHECK(a.points == c.points);
  CHECK(ra.corners_after.mean_scaled_jacobian == rc.corners_after.mean_scaled_jacobian);
  CHECK(ra.after.hex.mean == rc.after.hex.mean);
  CHECK(ra.after.quad.mean == rc.after.quad.mean);
  REQUIRE(ra.stages.size() == rc.stages.size());
  for (std::size_t i = 0; i < ra.stages.size(); ++i) {
    CHECK(ra.stages[i].energy_before == rc.stages[i].energy_before);
    CHECK(ra.stages[i].energy_after == rc.stages[i].energy_after);
    CHECK(ra.stages[i].moves_accepted == rc.stages[i].moves_accepted);
    CHECK(ra.stages[i].lps_solved == rc.stages[i].lps_solved);
    CHECK(ra.stages[i].lps_skipped == rc.stages[i].lps_skipped);
  }
}

TEST_CASE("optimize_hex_mesh: a mesh scaled by 2^10 or 2^-10 is optimised to the same mesh scaled",
          "[optimize][scale]") {
  Perturbed_grid g(5, 0.55, 13);
  Hex_mesh_data ref = g.mesh;
  optimize_hex_mesh(ref, g.boundary);
  for (double s : {1024.0, 1.0 / 1024.0}) {
    Hex_mesh_data m = g.mesh;
    for (auto& x : m.points)
      for (double& c : x) c *= s;
    const Hex_optimization_report r = optimize_hex_mesh(m, g.boundary);
    CHECK(r.corners_after.non_positive == 0);
    double worst = 0;
    for (std::size_t v = 0; v < m.points.size(); ++v)
      for (int a = 0; a < 3; ++a) worst = std::max(worst, std::fabs(m.points[v][a] / s - ref.points[v][a]));
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("report: JSON of a stage and of the whole optimisation", "[optimize][report]") {
  Perturbed_grid g(4, 0.5, 3);
  const Hex_optimization_report r = optimize_hex_mesh(g.mesh, g.boundary);
  const std::string j = to_json(r);
  for (const char* key : {"\"status\"", "\"stages\"", "\"untangle\"", "\"optimize_interior\"", "\"improve_jacobians\"",
                          "\"lps_solved\"", "\"moves_refused\"", "\"volumes\"", "\"statistics_before\"",
                          "\"statistics_after\"", "\"negative_corners\"", "\"corners_after\""})
    CHECK(j.find(key) != std::string::npos);
  CHECK(j.find("@statistics") == std::string::npos);
  const std::string s = to_json(r.stages.front());
  CHECK(s.find("\"seconds\"") != std::string::npos);
}
