// Every default of fairing_parameters.h is stated three times: in the code,
// in the header's "Default: X." comment and in the tutorial's table. They
// must agree.

#include <catch2/catch.hpp>

#include <hexflow/fairing_parameters.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace hexflow;

namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t`"), b = s.find_last_not_of(" \t`");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

/// "| `name` | value | ..." rows of the doc's tables.
std::map<std::string, std::string> doc_table(const std::string& path) {
  std::map<std::string, std::string> r;
  for (const std::string& l : lines_of(path)) {
    if (l.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(l.substr(1));
    for (std::string c; std::getline(ss, c, '|');) cells.push_back(trim(c));
    if (cells.size() >= 2) r[cells[0]] = cells[1];
  }
  return r;
}

/// "Struct::field" -> the X of the last "Default: X." in the comment above
/// the field's declaration.
std::map<std::string, std::string> header_defaults(const std::string& path) {
  std::map<std::string, std::string> r;
  std::string structure, pending;
  for (const std::string& raw : lines_of(path)) {
    const std::string l = trim(raw);
    if (l.rfind("struct ", 0) == 0) {
      structure = l.substr(7, l.find(' ', 7) - 7);
      pending.clear();
      continue;
    }
    if (l.rfind("///", 0) == 0) {
      const std::size_t d = l.find("Default: ");
      if (d != std::string::npos) {
        pending = l.substr(d + 9);
        if (!pending.empty() && pending.back() == '.') pending.pop_back();
      }
      continue;
    }
    const std::size_t eq = l.find(" = ");
    if (!structure.empty() && eq != std::string::npos && l.back() == ';' && !pending.empty()) {
      const std::string decl = l.substr(0, eq);
      r[structure + "::" + decl.substr(decl.find_last_of(' ') + 1)] = pending;
    }
    pending.clear();
  }
  return r;
}

std::string text(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
std::string text(int v) { return std::to_string(v); }
std::string text(bool v) { return v ? "true" : "false"; }
std::string text(Surface_flow f) { return to_string(f); }
std::string text(Quadric_fit_method m) { return m == Quadric_fit_method::qr ? "qr" : "normal_equations"; }

/// Compares "0.001" with "1e-3" numerically, the rest as text.
bool same(const std::string& a, const std::string& b) {
  char* ea = nullptr;
  char* eb = nullptr;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  if (!a.empty() && !b.empty() && *ea == '\0' && *eb == '\0') return x == y;
  return a == b;
}

} // namespace

TEST_CASE("fairing parameters: the tutorial and the header state the code's defaults", "[fairing][doc]") {
  const std::string root = HEXFLOW_SOURCE_DIR;
  const auto doc = doc_table(root + "/doc/tutorials/04_boundary_fairing.md");
  const auto header = header_defaults(root + "/include/hexflow/fairing_parameters.h");
  const Improve_surface_parameters ip;
  const Surface_smoothing_parameters sp;
  const Geometry_parameters gp;
  const Move_parameters mp;
  const Curve_fairing_parameters cp;
  const Regularization_parameters rp;
  const std::vector<std::pair<std::string, std::string>> code = {
      {"Improve_surface_parameters::steps", text(ip.steps)},
      {"Improve_surface_parameters::regularize_every", text(ip.regularize_every)},
      {"Improve_surface_parameters::initial_regularization_iterations", text(ip.initial_regularization_iterations)},
      {"Improve_surface_parameters::fair_curves", text(ip.fair_curves)},
      {"Improve_surface_parameters::fair_surfaces", text(ip.fair_surfaces)},
      {"Improve_surface_parameters::interior_follow_every", text(ip.interior_follow_every)},
      {"Improve_surface_parameters::interior_follow_passes", text(ip.interior_follow_passes)},
      {"Improve_surface_parameters::record_history", text(ip.record_history)},
      {"Surface_smoothing_parameters::flow", text(sp.flow)},
      {"Surface_smoothing_parameters::steps", text(sp.steps)},
      {"Surface_smoothing_parameters::time_step", text(sp.time_step)},
      {"Surface_smoothing_parameters::willmore_curvature_limit", text(sp.willmore_curvature_limit)},
      {"Geometry_parameters::fit_method", text(gp.fit_method)},
      {"Geometry_parameters::interpolate_vertex", text(gp.interpolate_vertex)},
      {"Geometry_parameters::rank_tolerance", text(gp.rank_tolerance)},
      {"Move_parameters::halvings", text(mp.halvings)},
      {"Move_parameters::max_move_fraction", text(mp.max_move_fraction)},
      {"Move_parameters::max_outlier_fraction", text(mp.max_outlier_fraction)},
      {"Move_parameters::keep_quad_corners_positive", text(mp.keep_quad_corners_positive)},
      {"Move_parameters::max_doublet_angle", text(mp.max_doublet_angle)},
      {"Curve_fairing_parameters::steps", text(cp.steps)},
      {"Curve_fairing_parameters::time_step", text(cp.time_step)},
      {"Regularization_parameters::iterations", text(rp.iterations)},
      {"Regularization_parameters::time_step", text(rp.time_step)},
      {"Regularization_parameters::curve_time_step", text(rp.curve_time_step)},
      {"Regularization_parameters::lambda1", text(rp.lambda1)},
      {"Regularization_parameters::lambda2", text(rp.lambda2)},
      {"Regularization_parameters::local_h", text(rp.local_h)},
      {"Regularization_parameters::curves", text(rp.curves)},
      {"Regularization_parameters::patches", text(rp.patches)},
      {"Regularization_parameters::keep_quad_corners_positive", text(rp.keep_quad_corners_positive)},
  };
  for (const auto& kv : code) {
    CAPTURE(kv.first, kv.second);
    REQUIRE(doc.count(kv.first) == 1);
    CHECK(same(doc.at(kv.first), kv.second));
    REQUIRE(header.count(kv.first) == 1);
    CHECK(same(header.at(kv.first), kv.second));
  }
  // Every documented parameter is one of these (no stale rows).
  for (const auto& kv : doc) {
    if (kv.first.rfind("default_time_step(", 0) == 0) continue;
    bool known = false;
    for (const auto& c : code) known = known || c.first == kv.first;
    CAPTURE(kv.first);
    CHECK(known);
  }
  // The per-flow time steps.
  for (Surface_flow f : {Surface_flow::mcf, Surface_flow::amcf, Surface_flow::sdf, Surface_flow::wf}) {
    const std::string key = std::string("default_time_step(") + to_string(f) + ")";
    CAPTURE(key);
    REQUIRE(doc.count(key) == 1);
    CHECK(same(doc.at(key), text(default_time_step(f))));
  }
}
