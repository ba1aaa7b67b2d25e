// JSON and plain-text renderings of Mesh_statistics.

#include <hexflow/internal/json_writer.h>
#include <hexflow/statistics.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace hexflow {
namespace {

// "0.0-0.2": hexeval's "%.1f-%.1f" bin label.
std::string bin_label(double lo, double hi) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f-%.1f", lo, hi);
  return buf;
}

void write_histogram(internal::Json_writer& w, const Histogram& h) {
  w.begin_object();
  w.member("negative", h.negative);
  for (std::size_t k = 0; k < h.counts.size(); ++k) w.member(bin_label(h.edges[k], h.edges[k + 1]), h.counts[k]);
  w.end_object();
}

enum class Element { hex, quad };

void write_jacobians(internal::Json_writer& w, const Jacobian_statistics& j, Element e) {
  w.begin_object();
  w.member("corners", j.corners);
  w.key("scaled_jacobian").begin_object();
  w.member("min", j.min).member("max", j.max).member("mean", j.mean);
  w.end_object();
  w.member("negative_corners", j.negative);
  w.member(e == Element::hex ? "hexes_with_negative_corner" : "quads_with_negative_corner",
           j.elements_with_negative_corner);
  w.key("bins");
  write_histogram(w, j.bins);
  if (e == Element::hex) {
    w.key("fine_bins");
    write_histogram(w, j.fine_bins);
    w.key("condition").begin_object();
    w.member("min", j.condition_min).member("max", j.condition_max);
    w.end_object();
  }
  w.end_object();
}

// Text formatting helpers.
std::string format(const char* f, double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
// Condition numbers as in Table 3: 1.0004, 328.3, 4.9e6.
std::string format_condition(double v) {
  if (!std::isfinite(v) || std::fabs(v) < 1e4) return format("%.4f", v);
  return format("%.2g", v);
}
std::string pad(const std::string& s, std::size_t width, bool left = false) {
  if (s.size() >= width) return s;
  return left ? s + std::string(width - s.size(), ' ') : std::string(width - s.size(), ' ') + s;
}

struct Row {
  std::string name;
  std::size_t elements;
  const Jacobian_statistics* j;
};

// One table: name, elements, corners, worst, best, negative, bins, [condition min, max].
void write_table(std::string& out, const std::string& title, const char* elements, const std::vector<Row>& rows,
                 bool condition) {
  const std::size_t name_w = 14, num_w = 10;
  const Histogram& h0 = rows.front().j->bins;
  std::string head = pad("", name_w, true) + pad(elements, num_w) + pad("corners", num_w) + pad("worst", num_w) +
                     pad("best", num_w) + pad("negative", num_w);
  for (std::size_t k = 0; k < h0.counts.size(); ++k) head += pad(bin_label(h0.edges[k], h0.edges[k + 1]), num_w);
  if (condition) head += pad("cond min", num_w) + pad("cond max", num_w);
  out += title + "\n" + head + "\n" + std::string(head.size(), '-') + "\n";
  for (const Row& r : rows) {
    const Jacobian_statistics& j = *r.j;
    std::string line = pad(r.name, name_w, true) + pad(std::to_string(r.elements), num_w) +
                       pad(std::to_string(j.corners), num_w) + pad(format("%.4f", j.min), num_w) +
                       pad(format("%.4f", j.max), num_w) + pad(std::to_string(j.negative), num_w);
    for (std::size_t c : j.bins.counts) line += pad(std::to_string(c), num_w);
    if (condition) line += pad(format_condition(j.condition_min), num_w) + pad(format_condition(j.condition_max), num_w);
    out += line + "\n";
  }
}

} // namespace

std::string to_json(const Mesh_statistics& s, int indent) {
  internal::Json_writer w(indent);
  w.begin_object();
  w.member("vertices", s.vertices);
  w.member("hexes", s.hexes);
  w.key("materials").array(s.materials);
  w.key("hex");
  write_jacobians(w, s.hex, Element::hex);
  w.key("quad");
  write_jacobians(w, s.quad, Element::quad);
  w.member("volume", s.volume);
  w.key("volume_by_material").begin_object();
  for (const auto& mv : s.volume_by_material) w.member(std::to_string(mv.first), mv.second);
  w.end_object();
  w.key("boundary").begin_object();
  w.member("quads", s.boundary_quads)
      .member("patches", s.patches)
      .member("curves", s.curves)
      .member("fixed_vertices", s.fixed_vertices)
      .member("area", s.boundary_area);
  w.end_object();
  w.key("vertex_classes").begin_object();
  w.member("fixed", s.fixed_vertices)
      .member("curve", s.curve_vertices)
      .member("surface", s.surface_vertices)
      .member("interior", s.interior_vertices);
  w.end_object();
  w.key("per_material").begin_array();
  for (const Material_statistics& m : s.per_material) {
    w.begin_object();
    w.member("material", m.material).member("hexes", m.hexes).member("volume", m.volume);
    w.key("hex");
    write_jacobians(w, m.hex, Element::hex);
    w.member("boundary_quads", m.boundary_quads).member("boundary_area", m.boundary_area);
    w.key("quad");
    write_jacobians(w, m.quad, Element::quad);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.str() + (indent > 0 ? "\n" : "");
}

std::string to_text(const Mesh_statistics& s) {
  std::string out;
  out += std::to_string(s.vertices) + " vertices, " + std::to_string(s.hexes) + " hexahedra, " +
         std::to_string(s.materials.size()) + " materials, " + std::to_string(s.boundary_quads) +
         " boundary quads\n\n";

  std::vector<Row> hex_rows{{"all", s.hexes, &s.hex}}, quad_rows{{"all", s.boundary_quads, &s.quad}};
  for (const Material_statistics& m : s.per_material) {
    hex_rows.push_back({"material " + std::to_string(m.material), m.hexes, &m.hex});
    quad_rows.push_back({"material " + std::to_string(m.material), m.boundary_quads, &m.quad});
  }
  write_table(out, "Hexahedra: scaled Jacobian of the 8 corners (Table 3)", "hexes", hex_rows, true);
  out += "\n";
  write_table(out, "Boundary quads: scaled Jacobian of the 4 corners (Table 2)", "quads", quad_rows, false);

  out += "\nVolume: " + format("%.10g", s.volume) + "\n";
  for (const Material_statistics& m : s.per_material)
    out += "  material " + pad(std::to_string(m.material), 6, true) + pad(format("%.10g", m.volume), 18) +
           "   boundary area " + format("%.10g", m.boundary_area) + "\n";
  out += "Boundary: " + std::to_string(s.boundary_quads) + " quads, " + std::to_string(s.patches) + " patches, " +
         std::to_string(s.curves) + " curves, area " + format("%.10g", s.boundary_area) + "\n";
  out += "Vertices: " + std::to_string(s.fixed_vertices) + " fixed, " + std::to_string(s.curve_vertices) +
         " curve, " + std::to_string(s.surface_vertices) + " surface, " + std::to_string(s.interior_vertices) +
         " interior\n";
  return out;
}

} // namespace hexflow
