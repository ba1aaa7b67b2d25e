// JSON of the optimisation reports.

#include <hexflow/internal/json_writer.h>
#include <hexflow/optimization_report.h>

namespace hexflow {

namespace {

void write(internal::Json_writer& w, const Corner_summary& c) {
  w.begin_object();
  w.member("corners", c.corners)
      .member("negative", c.negative)
      .member("non_positive", c.non_positive)
      .member("min_scaled_jacobian", c.min_scaled_jacobian)
      .member("mean_scaled_jacobian", c.mean_scaled_jacobian)
      .member("below_target", c.below_target);
  w.end_object();
}

void write(internal::Json_writer& w, const std::vector<Material_volume_change>& v) {
  w.begin_array();
  for (const auto& c : v) {
    w.begin_object();
    w.member("material", c.material)
        .member("reference", c.reference)
        .member("before", c.before)
        .member("after", c.after)
        .member("relative_change", c.relative_change());
    w.end_object();
  }
  w.end_array();
}

void write(internal::Json_writer& w, const Optimization_report& r) {
  w.begin_object();
  w.member("stage", r.stage).member("status", to_string(r.status)).member("message", r.message);
  w.member("seconds", r.seconds);
  w.key("before");
  write(w, r.before);
  w.key("after");
  write(w, r.after);
  w.key("volumes");
  write(w, r.volumes);
  w.member("max_relative_volume_change", r.max_relative_volume_change);
  w.member("sweeps", r.sweeps)
      .member("vertices_visited", r.vertices_visited)
      .member("lps_solved", r.lps_solved)
      .member("lp_failures", r.lp_failures)
      .member("lps_skipped", r.lps_skipped)
      .member("moves_accepted", r.moves_accepted)
      .member("moves_refused", r.moves_refused)
      .member("moves_refused_volume", r.moves_refused_volume)
      .member("moves_shortened", r.moves_shortened)
      .member("boundary_moves", r.boundary_moves)
      .member("junction_moves", r.junction_moves)
      .member("kink_moves", r.kink_moves)
      .member("release_moves", r.release_moves)
      .member("gradient_moves", r.gradient_moves)
      .member("quad_moves", r.quad_moves)
      .member("clusters", r.clusters)
      .member("cluster_lps", r.cluster_lps)
      .member("cluster_moves", r.cluster_moves)
      .member("cluster_slides", r.cluster_slides)
      .member("condition_moves", r.condition_moves)
      .member("max_displacement", r.max_displacement)
      .member("energy_before", r.energy_before)
      .member("energy_after", r.energy_after);
  w.key("thresholds").array(r.thresholds);
  w.end_object();
}

// The statistics JSON (statistics.h) spliced in where a placeholder string was written.
std::string splice(std::string text, const std::string& placeholder, const std::string& json) {
  const std::string quoted = "\"" + placeholder + "\"";
  const auto at = text.find(quoted);
  if (at != std::string::npos) text.replace(at, quoted.size(), json);
  return text;
}

} // namespace

std::string to_json(const Optimization_report& r, int indent) {
  internal::Json_writer w(indent);
  write(w, r);
  return w.str();
}

std::string to_json(const Hex_optimization_report& r, int indent) {
  internal::Json_writer w(indent);
  w.begin_object();
  w.member("status", to_string(r.status)).member("message", r.message);
  w.member("target", r.target).member("seconds", r.seconds).member("seconds_statistics", r.seconds_statistics);
  w.member("restored_best", r.restored_best);
  w.key("corners_before");
  write(w, r.corners_before);
  w.key("corners_after");
  write(w, r.corners_after);
  w.key("volumes");
  write(w, r.volumes);
  w.member("max_relative_volume_change", r.max_relative_volume_change);
  w.key("stages").begin_array();
  for (const auto& s : r.stages) write(w, s);
  w.end_array();
  const bool stats = r.before.hexes > 0 || r.after.hexes > 0;
  if (stats) {
    w.member("statistics_before", "@statistics_before@");
    w.member("statistics_after", "@statistics_after@");
  }
  w.end_object();
  std::string text = w.str();
  if (stats) {
    text = splice(text, "@statistics_before@", to_json(r.before, 0));
    text = splice(text, "@statistics_after@", to_json(r.after, 0));
  }
  return text;
}

} // namespace hexflow
