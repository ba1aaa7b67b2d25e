// hexflow improve-surface IN -o OUT: the boundary quad-mesh improvement of
// the paper's Sec. 5.1-5.2 (pillow the patches with quad doublets, Sec. 4.1;
// regularize, then curve diffusion and a surface flow, re-regularizing every
// k steps), Table 1/2 statistics before/after, the area after every step as
// CSV and as an SVG plot (Fig. 10).

#include "cli.h"

#include <hexflow/IO/read_quad_surface.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/IO/write_quad_surface.h>
#include <hexflow/improve_surface.h>
#include <hexflow/internal/json_writer.h>
#include <hexflow/surface_statistics.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace hexflow {
namespace cli {

namespace {

struct Run {
  Surface_flow flow;
  Quad_surface surface;
  Fairing_report report;
};

std::string extension_of(const std::string& f) {
  const std::size_t slash = f.find_last_of("/\\"), dot = f.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::string();
  std::string e = f.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// OUT with "_FLOW" before its extension.
std::string with_suffix(const std::string& f, const std::string& suffix) {
  const std::string e = extension_of(f);
  return f.substr(0, f.size() - e.size()) + "_" + suffix + e;
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string csv(const std::vector<Run>& runs) {
  std::string out = "step";
  for (const Run& r : runs) out += std::string(",area_") + to_string(r.flow);
  for (const Run& r : runs) out += std::string(",volume_") + to_string(r.flow);
  out += "\n";
  std::size_t n = 0;
  for (const Run& r : runs) n = std::max(n, r.report.area_history.size());
  for (std::size_t i = 0; i < n; ++i) {
    out += std::to_string(i);
    for (const Run& r : runs) out += "," + (i < r.report.area_history.size() ? number(r.report.area_history[i]) : "");
    for (const Run& r : runs)
      out += "," + (i < r.report.volume_history.size() ? number(r.report.volume_history[i]) : "");
    out += "\n";
  }
  return out;
}

const char* colour(Surface_flow f) {
  switch (f) {
    case Surface_flow::mcf: return "#d62728";
    case Surface_flow::amcf: return "#1f77b4";
    case Surface_flow::sdf: return "#2ca02c";
    case Surface_flow::wf: return "#9467bd";
  }
  return "#000000";
}

/// "Nice" tick step for a range.
double tick_step(double range) {
  if (!(range > 0)) return 1;
  const double raw = range / 5, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

/// Area against step, one polyline per flow (Fig. 10), as a standalone SVG.
std::string svg(const std::vector<Run>& runs, const std::string& title) {
  const double W = 720, H = 440, left = 90, right = 150, top = 40, bottom = 60;
  double amin = HUGE_VAL, amax = -HUGE_VAL;
  std::size_t steps = 1;
  for (const Run& r : runs) {
    for (double a : r.report.area_history) { amin = std::min(amin, a); amax = std::max(amax, a); }
    steps = std::max(steps, r.report.area_history.size() > 0 ? r.report.area_history.size() - 1 : 1);
  }
  if (!(amax > amin)) { amin -= 1; amax += 1; }
  const double pad = 0.05 * (amax - amin);
  amin -= pad;
  amax += pad;
  const double pw = W - left - right, ph = H - top - bottom;
  auto X = [&](double s) { return left + pw * s / static_cast<double>(steps); };
  auto Y = [&](double a) { return top + ph * (1 - (a - amin) / (amax - amin)); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << title << "</text>\n";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#444\"/>\n";
  const double sx = tick_step(static_cast<double>(steps));
  for (double s = 0; s <= static_cast<double>(steps) + 1e-9; s += sx) {
    o << "<line x1=\"" << X(s) << "\" y1=\"" << top + ph << "\" x2=\"" << X(s) << "\" y2=\"" << top + ph + 5
      << "\" stroke=\"#444\"/><text x=\"" << X(s) << "\" y=\"" << top + ph + 20 << "\" text-anchor=\"middle\">" << s
      << "</text>\n";
  }
  const double sy = tick_step(amax - amin);
  for (double a = std::ceil(amin / sy) * sy; a <= amax; a += sy) {
    o << "<line x1=\"" << left - 5 << "\" y1=\"" << Y(a) << "\" x2=\"" << left + pw << "\" y2=\"" << Y(a)
      << "\" stroke=\"#ddd\"/><text x=\"" << left - 8 << "\" y=\"" << Y(a) + 4 << "\" text-anchor=\"end\">"
      << number(a) << "</text>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 15 << "\" text-anchor=\"middle\">step</text>\n";
  o << "<text x=\"20\" y=\"" << top + ph / 2 << "\" text-anchor=\"middle\" transform=\"rotate(-90 20 " << top + ph / 2
    << ")\">area</text>\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Run& r = runs[k];
    o << "<polyline fill=\"none\" stroke=\"" << colour(r.flow) << "\" stroke-width=\"1.8\" points=\"";
    for (std::size_t i = 0; i < r.report.area_history.size(); ++i)
      o << X(static_cast<double>(i)) << "," << Y(r.report.area_history[i]) << " ";
    o << "\"/>\n";
    const double ly = top + 20 + 20 * static_cast<double>(k);
    o << "<line x1=\"" << left + pw + 15 << "\" y1=\"" << ly << "\" x2=\"" << left + pw + 45 << "\" y2=\"" << ly
      << "\" stroke=\"" << colour(r.flow) << "\" stroke-width=\"2\"/><text x=\"" << left + pw + 52 << "\" y=\""
      << ly + 4 << "\">" << to_string(r.flow) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

int run_improve_surface(int argc, char** argv) {
  std::vector<std::string> valued = load_valued_options();
  for (const char* o : {"-o", "--flow", "--steps", "--regularize-every", "--initial-regularization",
                        "--regularization-iterations", "--time-step", "--csv", "--plot", "--json", "--hex-out",
                        "--patch-array", "--pillow-offset", "--gmsh-version"})
    valued.push_back(o);
  std::vector<std::string> flags = load_flag_options();
  flags.push_back("--no-curves");
  flags.push_back("--binary");
  flags.push_back("--no-pillow");
  flags.push_back("--no-flow-quad-guard");
  Arguments args(argc, argv, 2, valued, flags);
  if (args.positional().size() != 1) throw Usage_error("improve-surface takes one input file (a hex mesh or a quad surface .vtk)");
  if (!args.has("-o")) throw Usage_error("improve-surface needs an output file: -o OUT.vtk");
  const std::string in = args.positional()[0], out = args.value("-o");
  if (extension_of(out) != ".vtk") throw Usage_error("the output quad surface is written as .vtk");

  Improve_surface_parameters p;
  p.steps = static_cast<int>(args.integer("--steps", p.steps));
  p.regularize_every = static_cast<int>(args.integer("--regularize-every", p.regularize_every));
  p.initial_regularization_iterations =
      static_cast<int>(args.integer("--initial-regularization", p.initial_regularization_iterations));
  p.regularization.iterations = static_cast<int>(args.integer("--regularization-iterations", p.regularization.iterations));
  p.smoothing.time_step = args.number("--time-step", 0);
  p.fair_curves = !args.has("--no-curves");
  if (args.has("--no-flow-quad-guard")) {
    p.smoothing.moves.keep_quad_corners_positive = false;
    p.curves.moves.keep_quad_corners_positive = false;
  }
  if (p.steps < 0 || p.regularize_every < 0 || p.initial_regularization_iterations < 0 ||
      p.regularization.iterations < 0 || p.smoothing.time_step < 0)
    throw Usage_error("--steps, --regularize-every, --initial-regularization, --regularization-iterations and "
                      "--time-step must not be negative");
  std::vector<Surface_flow> flows;
  const std::string flow = args.value("--flow", "sdf");
  if (flow == "all") {
    flows = {Surface_flow::mcf, Surface_flow::amcf, Surface_flow::sdf, Surface_flow::wf};
  } else {
    Surface_flow f;
    if (!parse_surface_flow(flow, f)) throw Usage_error("--flow must be sdf, mcf, amcf, wf or all, not '" + flow + "'");
    flows = {f};
  }
  if (args.has("--hex-out") && flows.size() > 1) throw Usage_error("--hex-out needs a single --flow");

  // Input: a quad surface, or a hex mesh whose boundary is extracted.
  Quad_surface surface;
  std::unique_ptr<Loaded_mesh> hex;
  bool is_surface = false;
  if (extension_of(in) == ".vtk") {
    Quad_surface_IO_options io;
    if (args.has("--patch-array")) io.patch_array = args.value("--patch-array");
    const Quad_surface_IO_report r = read_quad_surface(in, surface, io);
    if (r.ok()) {
      is_surface = true;
      for (const auto& w : r.warnings) std::cerr << "warning: " << in << ": " << w << "\n";
      const Surface_build_report c = classify_quad_surface(surface);
      if (!c.ok()) throw Bad_input(in + ": " + c.message);
    } else if (r.volume_cells == 0) {
      throw Bad_input(r.message);
    }
  }
  if (!is_surface) {
    if (args.has("--patch-array")) throw Usage_error("--patch-array applies to quad surface input only");
    hex = load_mesh(in, args);
    for (const auto& w : hex->warnings) std::cerr << "warning: " << w << "\n";
    const Surface_build_report b = make_quad_surface(hex->data, hex->boundary, surface);
    if (!b.ok()) throw Bad_input(in + ": " + b.message);
  } else if (args.has("--hex-out")) {
    throw Usage_error("--hex-out needs a hex mesh as input");
  }
  auto describe = [&](const char* what) {
    std::cout << what << ", " << surface.quads.size() << " quads, " << surface.patches.size() << " patches, "
              << surface.curves.size() << " curves, " << surface.count(Vertex_class::fixed) << " fixed / "
              << surface.count(Vertex_class::curve) << " curve / " << surface.count(Vertex_class::surface)
              << " surface vertices\n";
  };
  std::cout << in << ": ";
  describe(is_surface ? "quad surface" : "hex mesh boundary");
  const Surface_statistics input_statistics = compute_surface_statistics(surface);

  // Quad pillowing (Sec. 4.1): a layer inside every patch with a quad doublet
  // (a quad with 2+ edges on curves), before any vertex moves. It adds
  // vertices and quads, so it is skipped with --hex-out, whose hex mesh keeps
  // its own vertices (pillow the hex mesh first: hexflow pillow).
  const bool pillowing = !args.has("--no-pillow") && !args.has("--hex-out");
  Quad_pillow_report pillow_report;
  if (pillowing) {
    Quad_pillow_parameters pp;
    pp.offset = args.number("--pillow-offset", pp.offset);
    if (!(pp.offset > 0 && pp.offset <= 0.5)) throw Usage_error("--pillow-offset must be in (0, 0.5]");
    pillow_report = pillow_quad_surface(surface, pp);
    if (!pillow_report.ok()) throw Bad_input(in + ": " + pillow_report.message);
    std::cout << "pillowing: quad doublets " << pillow_report.doublets_before << " -> " << pillow_report.doublets_after
              << ", " << pillow_report.patches_pillowed << " patches pillowed, " << pillow_report.new_vertices
              << " new vertices, " << pillow_report.new_quads << " new quads";
    if (pillow_report.new_quads > 0)
      std::cout << " (worst new quad scaled Jacobian " << pillow_report.min_scaled_jacobian_new_quads << ", "
                << pillow_report.offset_reductions << " offsets halved, " << pillow_report.excluded_quads
                << " small-angle quads left out" << (pillow_report.message.empty() ? "" : "; ")
                << pillow_report.message << ")";
    std::cout << "\n";
    if (pillow_report.new_quads > 0) describe("pillowed");
  } else if (!args.has("--no-pillow")) {
    std::cout << "pillowing skipped: --hex-out keeps the hex mesh's vertices (" << input_statistics.quad_doublets
              << " quad doublets; pillow the hex mesh first with hexflow pillow)\n";
  }
  const bool pillowed = pillowing && pillow_report.new_quads > 0;

  std::vector<Run> runs;
  int failed = 0;
  for (Surface_flow f : flows) {
    Run r{f, surface, Fairing_report()};
    p.smoothing.flow = f;
    r.report = args.has("--hex-out") ? improve_surface(r.surface, hex->data, p) : improve_surface(r.surface, p);
    if (r.report.status == Status::invalid_input || (!r.report.ok() && flows.size() == 1))
      throw Bad_input(in + ": " + r.report.message);
    if (!r.report.ok()) {  // --flow all: report it, go on with the others
      std::cerr << "hexflow improve-surface: " << to_string(f) << " failed (" << to_string(r.report.status)
                << "): " << r.report.message << "\n";
      ++failed;
      continue;
    }
    runs.push_back(std::move(r));
  }
  if (runs.empty()) throw Bad_input(in + ": every flow failed");

  std::vector<std::pair<std::string, Surface_statistics>> rows{{"Original", input_statistics}};
  if (pillowed) rows.push_back({"Pillowed", runs[0].report.before});
  rows.push_back({"Regularized", runs[0].report.regularized});
  const int reference = static_cast<int>(rows.size()) - 1;
  for (const Run& r : runs) rows.push_back({to_string(r.flow), r.report.after});
  std::cout << "\nBoundary quads: scaled Jacobian of the 4 corners (Tables 1-2), quad doublets (quads with 2+ "
               "edges on curves); volume change from Regularized\n"
            << to_text(rows, reference) << "\n";
  for (const Run& r : runs) {
    const Fairing_report& rep = r.report;
    std::printf("%-5s %d steps: %.3f s (regularization %.3f, curves %.3f, flow %.3f = %.2f ms/step, statistics %.3f); "
                "max displacement %.4g; moves %zu, shortened %zu, refused %zu, clamped %zu, outliers refused %zu; "
                "regularization quad guard: shortened %zu, refused %zu; flow quad guard: shortened %zu, refused %zu; "
                "Willmore term clipped %zu\n",
                to_string(r.flow), rep.flow_steps, rep.seconds, rep.seconds_regularization, rep.seconds_curves,
                rep.seconds_flow, 1e3 * rep.seconds_flow / std::max(1, rep.flow_steps), rep.seconds_statistics,
                rep.max_displacement, rep.moves, rep.shortened_moves, rep.refused_moves, rep.clamped_moves,
                rep.outlier_moves, rep.quad_shortened_moves, rep.quad_refused_moves, rep.flow_quad_shortened_moves,
                rep.flow_quad_refused_moves, rep.willmore_limited_moves);
  }

  for (const Run& r : runs) {
    const std::string file = runs.size() > 1 ? with_suffix(out, to_string(r.flow)) : out;
    const IO_report w = write_quad_surface(file, r.surface, args.has("--binary"));
    if (!w.ok()) throw Bad_input(w.message);
    std::cout << "wrote " << file << "\n";
  }
  if (args.has("--hex-out")) {
    const IO_report w = write_hex_mesh(args.value("--hex-out"), hex->data, write_options(args));
    if (!w.ok()) throw Bad_input(w.message);
    std::cout << "wrote " << args.value("--hex-out") << "\n";
  }
  if (args.has("--csv")) {
    write_text_file(args.value("--csv"), csv(runs));
    std::cout << "wrote " << args.value("--csv") << "\n";
  }
  if (args.has("--plot")) {
    write_text_file(args.value("--plot"), svg(runs, "Surface area during the evolution (" + in + ")"));
    std::cout << "wrote " << args.value("--plot") << "\n";
  }
  if (args.has("--json")) {
    // The input's statistics and the pillowing first; then the report (one
    // flow: its members at the top level; --flow all: one object per flow).
    internal::Json_writer w(2);
    w.begin_object();
    w.member("pillowed", pillowed);
    w.key("pillowing").begin_object();
    w.member("quad_doublets_before", pillowing ? pillow_report.doublets_before : input_statistics.quad_doublets);
    w.member("quad_doublets_after", pillowing ? pillow_report.doublets_after : input_statistics.quad_doublets);
    w.member("patches_pillowed", pillow_report.patches_pillowed);
    w.member("new_vertices", pillow_report.new_vertices).member("new_quads", pillow_report.new_quads);
    w.member("excluded_quads", pillow_report.excluded_quads);
    w.member("offset_reductions", pillow_report.offset_reductions);
    w.member("min_scaled_jacobian_new_quads", pillow_report.min_scaled_jacobian_new_quads);
    w.end_object();
    w.end_object();
    std::string head = w.str();  // "{ ... }": reopened below
    head = head.substr(0, head.find_last_of('}'));
    while (!head.empty() && (head.back() == '\n' || head.back() == ' ')) head.pop_back();
    head += ",\n\"input\": " + to_json(input_statistics, 0) + ",\n";
    std::string j;
    if (runs.size() == 1) {
      const std::string report = to_json(runs[0].report);
      j = head + report.substr(report.find('{') + 1);
    } else {
      j = head;
      for (std::size_t i = 0; i < runs.size(); ++i)
        j += std::string("\"") + to_string(runs[i].flow) + "\": " + to_json(runs[i].report, 0) +
             (i + 1 < runs.size() ? ",\n" : "\n");
      j += "}";
    }
    write_text_file(args.value("--json"), j + "\n");
    std::cout << "wrote " << args.value("--json") << "\n";
  }
  return failed > 0 ? exit_target_missed : exit_ok;
}

const Register registered({"improve-surface", run_improve_surface,
    "  improve-surface IN -o OUT.vtk    boundary quad-mesh improvement (Sec. 4.1, 5.1-5.2): pillow the patches\n"
    "                                   with quad doublets (skipped by --no-pillow or --hex-out), regularize,\n"
    "                                   fair curves and patches by a geometric flow; IN: a hex mesh (its\n"
    "                                   boundary, written as a quad mesh) or a quad surface .vtk with a\n"
    "                                   patch_id cell array. [--flow sdf|mcf|amcf|wf|all] [--no-pillow]\n"
    "                                   [--pillow-offset 0.25]\n"
    "                                   [--steps 400] [--regularize-every 100] [--initial-regularization 50]\n"
    "                                   [--regularization-iterations 20] [--time-step C] [--no-curves]\n"
    "                                   [--no-flow-quad-guard] (flow moves may fold quad corners)\n"
    "                                   [--csv area.csv] [--plot area.svg] [--json report.json]\n"
    "                                   [--hex-out HEX] (the hex mesh with the moved boundary, no inverted\n"
    "                                   corner) [--patch-array NAME] [--binary]; --flow all writes OUT_<flow>.vtk\n"
    "                                   (exit 3 when one of the four flows diverged; the others are written)\n",
    35});

} // namespace
} // namespace cli
} // namespace hexflow
