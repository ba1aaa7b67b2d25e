// Every default of optimization_parameters.h is the one the tutorial's
// table states (doc/tutorials/05_interior_optimization.md).

#include <hexflow/optimization_parameters.h>

#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

using namespace hexflow;

namespace {
std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}
} // namespace

TEST_CASE("optimization parameters: the documented defaults are the code's", "[optimize][doc]") {
  const Motion_parameters m;
  const Untangle_parameters u;
  const Global_optimization_parameters g;
  const Threshold_parameters t;
  const Hex_optimization_parameters h;
  const std::map<std::string, std::string> code = {
      {"Motion_parameters::boundary", to_string(m.boundary)},
      {"Motion_parameters::volume_tolerance", number(m.volume_tolerance)},
      {"Motion_parameters::min_edge_fraction", number(m.min_edge_fraction)},
      {"Motion_parameters::min_quad_scaled_jacobian", number(m.min_quad_scaled_jacobian)},
      {"Motion_parameters::junction_radius", number(m.junction_radius)},
      {"Motion_parameters::doublet_kink_radius", number(m.doublet_kink_radius)},
      {"Motion_parameters::surface_release_radius", number(m.surface_release_radius)},
      {"Motion_parameters::surface_release_below", number(m.surface_release_below)},
      {"Untangle_parameters::threshold", number(u.threshold)},
      {"Untangle_parameters::trust_region", number(u.trust_region)},
      {"Untangle_parameters::max_sweeps", number(u.max_sweeps)},
      {"Untangle_parameters::halvings", number(u.halvings)},
      {"Untangle_parameters::laplacian_passes", number(u.laplacian_passes)},
      {"Untangle_parameters::laplacian_rings", number(u.laplacian_rings)},
      {"Untangle_parameters::min_improvement", number(u.min_improvement)},
      {"Global_optimization_parameters::iterations", number(g.iterations)},
      {"Global_optimization_parameters::time_step", number(g.time_step)},
      {"Global_optimization_parameters::lambda", number(g.lambda)},
      {"Global_optimization_parameters::floor", number(g.floor)},
      {"Global_optimization_parameters::halvings", number(g.halvings)},
      {"Global_optimization_parameters::relative_tolerance", number(g.relative_tolerance)},
      {"Global_optimization_parameters::active_rings", number(g.active_rings)},
      {"Global_optimization_parameters::active_below", number(g.active_below)},
      {"Threshold_parameters::target", number(t.target)},
      {"Threshold_parameters::start", number(t.start)},
      {"Threshold_parameters::levels", number(t.levels)},
      {"Threshold_parameters::gradient_sweeps", number(t.gradient_sweeps)},
      {"Threshold_parameters::step", number(t.step)},
      {"Threshold_parameters::halvings", number(t.halvings)},
      {"Threshold_parameters::lp_sweeps", number(t.lp_sweeps)},
      {"Threshold_parameters::lp_threshold", number(t.lp_threshold)},
      {"Threshold_parameters::trust_region", number(t.trust_region)},
      {"Threshold_parameters::quad_threshold", number(t.quad_threshold)},
      {"Threshold_parameters::cluster_lps", number(t.cluster_lps)},
      {"Threshold_parameters::cluster_rings", number(t.cluster_rings)},
      {"Threshold_parameters::cluster_iterations", number(t.cluster_iterations)},
      {"Threshold_parameters::cluster_sliding", t.cluster_sliding ? "true" : "false"},
      {"Threshold_parameters::quad_sweeps", number(t.quad_sweeps)},
      {"Threshold_parameters::condition_target", number(t.condition_target)},
      {"Threshold_parameters::condition_sweeps", number(t.condition_sweeps)},
      {"Threshold_parameters::min_improvement", number(t.min_improvement)},
      {"Hex_optimization_parameters::target", number(h.target)},
      {"Hex_optimization_parameters::statistics", h.statistics ? "true" : "false"},
  };
  std::ifstream in(std::string(HEXFLOW_SOURCE_DIR) + "/doc/tutorials/05_interior_optimization.md");
  REQUIRE(in);
  std::map<std::string, std::string> doc;
  for (std::string line; std::getline(in, line);) {
    // | `Struct::member` | value | meaning |
    if (line.rfind("| `", 0) != 0) continue;
    const auto close = line.find('`', 3);
    const auto bar = line.find('|', close);
    const auto bar2 = line.find('|', bar + 1);
    if (close == std::string::npos || bar == std::string::npos || bar2 == std::string::npos) continue;
    doc[line.substr(3, close - 3)] = trim(line.substr(bar + 1, bar2 - bar - 1));
  }
  for (const auto& e : code) {
    CAPTURE(e.first);
    REQUIRE(doc.count(e.first) == 1);
    const std::string& d = doc.at(e.first);
    char* end = nullptr;
    const double dv = std::strtod(d.c_str(), &end);
    if (end != d.c_str() && *end == '\0') CHECK(dv == std::strtod(e.second.c_str(), nullptr));
    else CHECK(d == e.second);
  }
  CHECK(doc.size() == code.size());  // no documented parameter that the code does not have
  // the combined run's stages carry the same defaults as alone
  CHECK(h.threshold_pass.target == h.target);
  CHECK(h.local.threshold == u.threshold);
}
