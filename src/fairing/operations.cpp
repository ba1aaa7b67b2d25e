// The public fairing operations: thin fronts over internal::Surface_fairer
// that check the parameters, time the stages and fill the report.

#include <hexflow/fair_curves.h>
#include <hexflow/improve_surface.h>
#include <hexflow/internal/Surface_fairer.h>
#include <hexflow/regularize.h>
#include <hexflow/smooth_surface_patches.h>

#include <chrono>
#include <cmath>

namespace hexflow {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string check(const Move_parameters& m) {
  if (m.halvings < 0) return "halvings must be >= 0";
  if (!(m.max_move_fraction >= 0) || !std::isfinite(m.max_move_fraction)) return "max_move_fraction must be >= 0";
  if (!(m.max_outlier_fraction >= 0 && m.max_outlier_fraction <= 1)) return "max_outlier_fraction must be in [0, 1]";
  if (!(m.max_doublet_angle >= 90 && m.max_doublet_angle <= 180)) return "max_doublet_angle must be in [90, 180] degrees";
  return std::string();
}
std::string check(const Geometry_parameters& g) {
  if (!(g.rank_tolerance > 0 && g.rank_tolerance < 1)) return "rank_tolerance must be in (0, 1)";
  return std::string();
}
std::string check(const Curve_fairing_parameters& p) {
  if (p.steps < 0) return "curve steps must be >= 0";
  if (!(p.time_step >= 0) || !std::isfinite(p.time_step)) return "the curve time step must be >= 0";
  return check(p.moves);
}
std::string check(const Regularization_parameters& p) {
  if (p.iterations < 0) return "regularization iterations must be >= 0";
  if (!(p.time_step >= 0) || !std::isfinite(p.time_step)) return "the regularization time step must be >= 0";
  if (!(p.curve_time_step >= 0) || !std::isfinite(p.curve_time_step))
    return "the curve regularization time step must be >= 0";
  if (!(p.lambda1 >= 0) || !(p.lambda2 >= 0) || !std::isfinite(p.lambda1 + p.lambda2))
    return "lambda1 and lambda2 must be >= 0";
  return check(p.moves);
}
std::string check(const Surface_smoothing_parameters& p) {
  if (p.steps < 0) return "smoothing steps must be >= 0";
  if (!(p.time_step >= 0) || !std::isfinite(p.time_step)) return "the flow time step must be >= 0 (0: the default)";
  if (std::isnan(p.willmore_curvature_limit)) return "willmore_curvature_limit must be a number (0 or less: no limit)";
  std::string m = check(p.geometry);
  return m.empty() ? check(p.moves) : m;
}
std::string check(const Improve_surface_parameters& p) {
  if (p.steps < 0) return "steps must be >= 0";
  if (p.regularize_every < 0) return "regularize_every must be >= 0";
  if (p.interior_follow_every < 0) return "interior_follow_every must be >= 0";
  if (p.interior_follow_passes < 1) return "interior_follow_passes must be >= 1";
  if (p.initial_regularization_iterations < 0) return "initial_regularization_iterations must be >= 0";
  std::string m = check(p.smoothing);
  if (m.empty()) m = check(p.regularization);
  if (m.empty()) m = check(p.curves);
  return m;
}

/// Runs `body(fairer)` with the common bookkeeping: parameter check,
/// preparation, before/after statistics, restore on divergence, times.
template <class Params, class Body>
Fairing_report run(const char* name, Quad_surface& s, Hex_mesh_data* hex, const Params& p, Body&& body) {
  const auto t0 = Clock::now();
  Fairing_report r;
  r.operation = name;
  const std::string bad = check(p);
  if (!bad.empty()) {
    r.status = Status::invalid_input;
    r.message = std::string(name) + ": " + bad;
    return r;
  }
  internal::Surface_fairer f(s, hex, r);
  if (!f.prepare()) {
    r.message = std::string(name) + ": " + r.message;
    return r;
  }
  auto ts = Clock::now();
  r.before = compute_surface_statistics(s);
  r.regularized = r.before;
  r.seconds_statistics += since(ts);
  body(f, r);
  if (f.failed()) {
    r.status = Status::solver_failed;
    f.restore();
    const Index v = f.failed_vertex();
    const std::size_t vi = static_cast<std::size_t>(v);
    r.message = std::string(name) + ": step diverged at vertex " + std::to_string(v) + " (" +
                to_string(s.vertex_class[vi]) + ", at " + std::to_string(s.points[vi][0]) + " " +
                std::to_string(s.points[vi][1]) + " " + std::to_string(s.points[vi][2]) +
                "): too many moves (more than max_outlier_fraction of a step's, in one step or in the whole run) were "
                "non-finite or longer than 10 edge lengths "
                "(time step too large?); "
                "every point was restored";
  }
  f.finish();
  ts = Clock::now();
  r.after = compute_surface_statistics(s);
  r.seconds_statistics += since(ts);
  r.seconds = since(t0);
  return r;
}

Fairing_report do_fair_curves(Quad_surface& s, Hex_mesh_data* hex, const Curve_fairing_parameters& p) {
  return run("fair_curves", s, hex, p, [&](internal::Surface_fairer& f, Fairing_report& r) {
    const auto t = Clock::now();
    for (int i = 0; i < p.steps && !f.failed(); ++i) f.curve_diffusion_step(p);
    r.seconds_curves = since(t);
  });
}

Fairing_report do_regularize(Quad_surface& s, Hex_mesh_data* hex, const Regularization_parameters& p) {
  return run("regularize_boundary", s, hex, p, [&](internal::Surface_fairer& f, Fairing_report& r) {
    const auto t = Clock::now();
    for (int i = 0; i < p.iterations && !f.failed(); ++i) f.regularize_iteration(p);
    r.regularization_passes = 1;
    r.seconds_regularization = since(t);
  });
}

Fairing_report do_smooth(Quad_surface& s, Hex_mesh_data* hex, const Surface_smoothing_parameters& p) {
  return run("smooth_surface_patches", s, hex, p, [&](internal::Surface_fairer& f, Fairing_report& r) {
    const auto t = Clock::now();
    f.record_history();
    for (int i = 0; i < p.steps && !f.failed(); ++i) {
      f.flow_step(p);
      f.record_history();
    }
    r.seconds_flow = since(t);
  });
}

Fairing_report do_improve(Quad_surface& s, Hex_mesh_data* hex, const Improve_surface_parameters& p) {
  return run("improve_surface", s, hex, p, [&](internal::Surface_fairer& f, Fairing_report& r) {
    auto regularize = [&](int iterations) {
      const auto t = Clock::now();
      for (int i = 0; i < iterations && !f.failed(); ++i) f.regularize_iteration(p.regularization);
      ++r.regularization_passes;
      r.seconds_regularization += since(t);
    };
    regularize(p.initial_regularization_iterations);
    const bool follow = hex != nullptr && p.interior_follow_every > 0;
    auto follow_interior = [&]() {
      const auto t = Clock::now();
      f.follow_interior(p.interior_follow_passes, p.smoothing.moves.halvings);
      r.seconds_flow += since(t);
    };
    if (follow) follow_interior();
    auto ts = Clock::now();
    r.regularized = compute_surface_statistics(s);
    r.seconds_statistics += since(ts);
    if (p.record_history) f.record_history();
    for (int step = 1; step <= p.steps && !f.failed(); ++step) {
      if (p.fair_curves) {
        const auto t = Clock::now();
        f.curve_diffusion_step(p.curves);
        r.seconds_curves += since(t);
      }
      if (p.fair_surfaces) {
        const auto t = Clock::now();
        f.flow_step(p.smoothing);
        r.seconds_flow += since(t);
      }
      if (p.regularize_every > 0 && step % p.regularize_every == 0) regularize(p.regularization.iterations);
      if (follow && step % p.interior_follow_every == 0 && !f.failed()) follow_interior();
      if (p.record_history) {
        ts = Clock::now();
        f.record_history();
        r.seconds_statistics += since(ts);
      }
    }
  });
}

} // namespace

Fairing_report fair_curves(Quad_surface& s, const Curve_fairing_parameters& p) { return do_fair_curves(s, nullptr, p); }
Fairing_report fair_curves(Quad_surface& s, Hex_mesh_data& h, const Curve_fairing_parameters& p) {
  return do_fair_curves(s, &h, p);
}
Fairing_report regularize_boundary(Quad_surface& s, const Regularization_parameters& p) {
  return do_regularize(s, nullptr, p);
}
Fairing_report regularize_boundary(Quad_surface& s, Hex_mesh_data& h, const Regularization_parameters& p) {
  return do_regularize(s, &h, p);
}
Fairing_report smooth_surface_patches(Quad_surface& s, const Surface_smoothing_parameters& p) {
  return do_smooth(s, nullptr, p);
}
Fairing_report smooth_surface_patches(Quad_surface& s, Hex_mesh_data& h, const Surface_smoothing_parameters& p) {
  return do_smooth(s, &h, p);
}
Fairing_report improve_surface(Quad_surface& s, const Improve_surface_parameters& p) { return do_improve(s, nullptr, p); }
Fairing_report improve_surface(Quad_surface& s, Hex_mesh_data& h, const Improve_surface_parameters& p) {
  return do_improve(s, &h, p);
}

} // namespace hexflow
