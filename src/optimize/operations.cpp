// The public fronts of the interior optimisation: check the input and the
// parameters, hand off to internal::Hex_optimizer, fill the report.

#include <hexflow/improve_jacobians.h>
#include <hexflow/internal/Hex_optimizer.h>
#include <hexflow/optimize_hex_mesh.h>
#include <hexflow/optimize_interior.h>
#include <hexflow/quality.h>
#include <hexflow/untangle.h>

#include <chrono>
#include <cmath>

namespace hexflow {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool finite_in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

std::string check(const Untangle_parameters& p) {
  if (!finite_in(p.threshold, -1, 1)) return "untangle: threshold must be in [-1, 1]";
  if (!finite_in(p.trust_region, 1e-12, 1e6)) return "untangle: trust_region must be > 0";
  if (p.max_sweeps < 0) return "untangle: max_sweeps must be >= 0";
  if (p.halvings < 0 || p.halvings > 60) return "untangle: halvings must be in [0, 60]";
  if (!finite_in(p.min_improvement, 0, 1)) return "untangle: min_improvement must be in [0, 1]";
  if (p.laplacian_passes < 0 || p.laplacian_rings < 0 || p.laplacian_rings > 100)
    return "untangle: laplacian_passes and laplacian_rings must be >= 0";
  return std::string();
}

std::string check(const Global_optimization_parameters& p) {
  if (p.iterations < 0) return "optimize_interior: iterations must be >= 0";
  if (!finite_in(p.time_step, 0, 10)) return "optimize_interior: time_step must be in [0, 10]";
  if (!finite_in(p.lambda, 0, 1e12)) return "optimize_interior: lambda must be >= 0";
  if (!finite_in(p.floor, -1, 1)) return "optimize_interior: floor must be in [-1, 1]";
  if (p.halvings < 0 || p.halvings > 60) return "optimize_interior: halvings must be in [0, 60]";
  if (!finite_in(p.relative_tolerance, 0, 1)) return "optimize_interior: relative_tolerance must be in [0, 1]";
  if (p.active_rings < -1 || p.active_rings > 100) return "optimize_interior: active_rings must be in [-1, 100]";
  if (!finite_in(p.active_below, -1, 1)) return "optimize_interior: active_below must be in [-1, 1]";
  return std::string();
}

std::string check(const Threshold_parameters& p) {
  if (!finite_in(p.target, -1, 1)) return "improve_jacobians: target must be in [-1, 1]";
  if (!finite_in(p.start, -1, 1)) return "improve_jacobians: start must be in [-1, 1]";
  if (!finite_in(p.lp_threshold, -1, 1)) return "improve_jacobians: lp_threshold must be in [-1, 1]";
  if (!finite_in(p.quad_threshold, -1, 1)) return "improve_jacobians: quad_threshold must be in [-1, 1]";
  if (p.quad_sweeps < 0) return "improve_jacobians: quad_sweeps must be >= 0";
  if (p.levels < 1 || p.levels > 1000) return "improve_jacobians: levels must be in [1, 1000]";
  if (p.gradient_sweeps < 0 || p.lp_sweeps < 0) return "improve_jacobians: sweeps must be >= 0";
  if (p.cluster_lps < 0) return "improve_jacobians: cluster_lps must be >= 0";
  if (p.cluster_rings < 0 || p.cluster_rings > 3) return "improve_jacobians: cluster_rings must be in [0, 3]";
  if (p.cluster_iterations < 1 || p.cluster_iterations > 1000) return "improve_jacobians: cluster_iterations must be in [1, 1000]";
  if (!(p.condition_target == 0 || finite_in(p.condition_target, 1, 1e300)))
    return "improve_jacobians: condition_target must be 0 (off) or >= 1";
  if (p.condition_sweeps < 0) return "improve_jacobians: condition_sweeps must be >= 0";
  if (!finite_in(p.step, 0, 10)) return "improve_jacobians: step must be in [0, 10]";
  if (p.halvings < 0 || p.halvings > 60) return "improve_jacobians: halvings must be in [0, 60]";
  if (!finite_in(p.trust_region, 1e-12, 1e6)) return "improve_jacobians: trust_region must be > 0";
  if (!finite_in(p.min_improvement, 0, 1)) return "improve_jacobians: min_improvement must be in [0, 1]";
  return std::string();
}

Optimization_report refused(const char* stage, const std::string& why) {
  Optimization_report r;
  r.stage = stage;
  r.status = Status::invalid_input;
  r.message = why;
  return r;
}

// solver_failed when every LP tried failed: the stage's start is restored.
void settle(Optimization_report& r, Hex_mesh_data& mesh, const internal::Hex_optimizer& opt) {
  if (r.lp_failures > 0 && r.lps_solved == 0 && r.lps_skipped == 0) {
    mesh.points = opt.start_points();
    r.status = Status::solver_failed;
    r.message = "GLPK found no optimum in " + std::to_string(r.lp_failures) + " LPs; positions restored";
  }
}

} // namespace

Optimization_report untangle(Hex_mesh_data& mesh, const Boundary_data& boundary, const Untangle_parameters& p) {
  const auto t0 = Clock::now();
  std::string why = internal::check_optimization_input(mesh, boundary, p.motion);
  if (why.empty()) why = check(p);
  if (!why.empty()) return refused("untangle", why);
  Optimization_report r;
  r.stage = "untangle";
  r.before = internal::summarize_corners(mesh, p.threshold);
  internal::Hex_optimizer opt(mesh, boundary, p.motion);
  opt.laplacian_presmoothing(p.laplacian_passes, p.laplacian_rings, r);
  opt.lp_sweeps(p.threshold, p.trust_region, p.max_sweeps, p.halvings, p.min_improvement, r);
  settle(r, mesh, opt);
  opt.finish_report(r);
  r.after = internal::summarize_corners(mesh, p.threshold);
  if (r.status == Status::success && r.after.non_positive > 0) {
    r.status = Status::target_not_reached;
    r.message = std::to_string(r.after.non_positive) + " corners still inverted or flat";
  }
  r.seconds = since(t0);
  return r;
}

Optimization_report optimize_interior(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                      const Global_optimization_parameters& p) {
  const auto t0 = Clock::now();
  Motion_parameters motion;
  motion.boundary = Boundary_motion::fixed;
  std::string why = internal::check_optimization_input(mesh, boundary, motion);
  if (why.empty()) why = check(p);
  if (!why.empty()) return refused("optimize_interior", why);
  Optimization_report r;
  r.stage = "optimize_interior";
  r.before = internal::summarize_corners(mesh, p.floor);
  internal::Hex_optimizer opt(mesh, boundary, motion);
  opt.global_flow(p, r);
  opt.finish_report(r);
  r.after = internal::summarize_corners(mesh, p.floor);
  r.seconds = since(t0);
  return r;
}

Optimization_report improve_jacobians(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                      const Threshold_parameters& p) {
  const auto t0 = Clock::now();
  std::string why = internal::check_optimization_input(mesh, boundary, p.motion);
  if (why.empty()) why = check(p);
  if (!why.empty()) return refused("improve_jacobians", why);
  Optimization_report r;
  r.stage = "improve_jacobians";
  r.before = internal::summarize_corners(mesh, p.target);
  internal::Hex_optimizer opt(mesh, boundary, p.motion);
  opt.threshold_pass(p, r);
  settle(r, mesh, opt);
  opt.finish_report(r);
  r.after = internal::summarize_corners(mesh, p.target);
  if (r.status == Status::success && (r.after.below_target > 0 || r.after.non_positive > 0)) {
    r.status = Status::target_not_reached;
    r.message = std::to_string(r.after.below_target) + " corners below the target";
  }
  r.seconds = since(t0);
  return r;
}

namespace {
// What optimize_hex_mesh() ranks the meshes of its stages by.
struct Ranked {
  Corner_summary hex;
  std::size_t quad_negative = 0;  // boundary-quad corners with a negative Jacobian (quality.h)
};

Ranked rank(const Hex_mesh_data& mesh, const Boundary_data& boundary, const Corner_summary& hex) {
  Ranked r;
  r.hex = hex;
  for (const Quad_corners& c : quad_corner_metrics(mesh.points, boundary.quads))
    for (double j : c.jacobian) r.quad_negative += j < 0;
  return r;
}

// Fewer inverted or flat hex corners first, then fewer inverted boundary-quad
// corners, then a higher minimum.
bool better(const Ranked& a, const Ranked& b) {
  if (a.hex.non_positive != b.hex.non_positive) return a.hex.non_positive < b.hex.non_positive;
  if (a.quad_negative != b.quad_negative) return a.quad_negative < b.quad_negative;
  return a.hex.min_scaled_jacobian > b.hex.min_scaled_jacobian;
}
} // namespace

Hex_optimization_report optimize_hex_mesh(Hex_mesh_data& mesh, const Boundary_data& boundary,
                                          const Hex_optimization_parameters& p) {
  const auto t0 = Clock::now();
  Hex_optimization_report r;
  r.target = p.target;
  std::string why = internal::check_optimization_input(mesh, boundary, p.motion);
  if (why.empty()) why = check(p.local);
  if (why.empty()) why = check(p.global);
  if (why.empty()) why = check(p.threshold_pass);
  if (why.empty() && !finite_in(p.target, -1, 1)) why = "target must be in [-1, 1]";
  if (!why.empty()) {
    r.status = Status::invalid_input;
    r.message = why;
    return r;
  }
  const std::vector<Point_3d> input = mesh.points;
  Motion_parameters motion = p.motion;
  if (!motion.reference_points) motion.reference_points = &input;

  auto stats_time = Clock::now();
  if (p.statistics) r.before = compute_statistics(mesh, boundary);
  r.seconds_statistics += since(stats_time);
  r.corners_before = internal::summarize_corners(mesh, p.target);

  std::vector<Point_3d> best = mesh.points;
  Ranked best_summary = rank(mesh, boundary, r.corners_before);
  auto record = [&](Optimization_report s) {
    const bool failed = s.status == Status::solver_failed;
    const Ranked after = failed ? Ranked() : rank(mesh, boundary, s.after);
    if (!failed && better(after, best_summary)) {
      best = mesh.points;
      best_summary = after;
    } else if (!failed && !better(best_summary, after)) {
      best = mesh.points;  // as good: keep the later mesh
    }
    r.stages.push_back(std::move(s));
    return !failed;
  };

  bool ok = true;
  if (p.untangle) {
    Untangle_parameters u = p.local;
    u.motion = motion;
    ok = record(untangle(mesh, boundary, u));
  }
  if (ok && p.optimize) ok = record(optimize_interior(mesh, boundary, p.global));
  if (ok && p.untangle && p.optimize && r.stages.back().after.non_positive > 0) {
    Untangle_parameters u = p.local;
    u.motion = motion;
    ok = record(untangle(mesh, boundary, u));
  }
  if (ok && p.threshold) {
    Threshold_parameters t = p.threshold_pass;
    t.target = p.target;
    t.motion = motion;
    if (t.start > t.target) t.start = t.target;
    ok = record(improve_jacobians(mesh, boundary, t));
  }

  if (!ok) {
    mesh.points = input;
    r.status = Status::solver_failed;
    r.message = "stage " + r.stages.back().stage + ": " + r.stages.back().message + "; input positions restored";
  }
  if (ok) {
    // The last stage's own summary is that of the mesh now when it was taken
    // with the same target (the threshold pass: t.target = p.target).
    const bool reuse = !r.stages.empty() && r.stages.back().stage == "improve_jacobians" &&
                       r.stages.back().status != Status::invalid_input;
    const Corner_summary now = reuse ? r.stages.back().after : internal::summarize_corners(mesh, p.target);
    if (better(best_summary, rank(mesh, boundary, now))) {
      mesh.points = best;
      r.restored_best = true;
      r.corners_after = internal::summarize_corners(mesh, p.target);
    } else {
      r.corners_after = now;
    }
  } else {
    r.corners_after = internal::summarize_corners(mesh, p.target);
  }
  // Volumes against the input.
  {
    auto ref = internal::material_volumes(mesh, *motion.reference_points);
    for (auto& e : ref) {
      const auto it = motion.reference_volumes.find(e.first);
      if (it != motion.reference_volumes.end()) e.second = it->second;
    }
    const auto in = internal::material_volumes(mesh, input);
    const auto now = internal::material_volumes(mesh, mesh.points);
    for (std::size_t m = 0; m < now.size(); ++m) {
      Material_volume_change c;
      c.material = now[m].first;
      c.reference = ref[m].second;
      c.before = in[m].second;
      c.after = now[m].second;
      r.max_relative_volume_change = std::max(r.max_relative_volume_change, std::fabs(c.relative_change()));
      r.volumes.push_back(c);
    }
  }
  stats_time = Clock::now();
  if (p.statistics) r.after = compute_statistics(mesh, boundary);
  r.seconds_statistics += since(stats_time);
  if (ok) {
    if (r.corners_after.non_positive > 0 || r.corners_after.below_target > 0) {
      r.status = Status::target_not_reached;
      r.message = std::to_string(r.corners_after.non_positive) + " corners inverted or flat, " +
                  std::to_string(r.corners_after.below_target) + " below the target " + std::to_string(p.target);
    }
  }
  r.seconds = since(t0);
  return r;
}

} // namespace hexflow
