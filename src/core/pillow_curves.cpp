// Curve pillowing: the slabs of the patches with quad doublets are pillowed
// by the engine of Algorithm 1 (src/core/pillow.cpp) in region mode.

#include <hexflow/Segmented_hex_mesh.h>
#include <hexflow/doublets.h>
#include <hexflow/internal/Region_pillower.h>
#include <hexflow/pillow_curves.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace hexflow {
namespace {

/// The region of every hex: the patch whose slab it is in, or -1.
std::vector<int> curve_regions(const Hex_mesh_data& data, const Boundary_data& b, const Pillow_curves_parameters& par,
                               Pillow_curves_report& r) {
  const std::vector<std::pair<Index, Index>> ce = curve_edges(b);
  auto is_curve = [&](Index x, Index y) {
    return std::binary_search(ce.begin(), ce.end(), std::pair<Index, Index>(std::min(x, y), std::max(x, y)));
  };
  const std::size_t nh = data.hexes.size();
  r.patches = b.patches.size();
  std::vector<char> selected(b.patches.size(), par.all_patches ? 1 : 0);
  std::vector<char> small(b.quads.size(), 0);
  const double cos_small = std::cos(par.small_angle * M_PI / 180.0);
  const double cos_flat = std::cos(par.flat_angle * M_PI / 180.0);
  for (std::size_t i = 0; i < b.quads.size(); ++i) {
    const auto& q = b.quads[i].vertices;
    int n = 0;
    for (int k = 0; k < 4; ++k) n += is_curve(q[static_cast<std::size_t>(k)], q[static_cast<std::size_t>((k + 1) % 4)]);
    if (n >= 2) selected[static_cast<std::size_t>(b.quads[i].patch)] = 1;
    // Two curve edges meeting at a small angle: a real corner, left out,
    // unless two curve edges of the quad also meet at a flat angle (above
    // flat_angle): that corner turns inverted as the curves are faired, and
    // only the sheet opens it (a patch of one quad with corners of 45, 180,
    // 45 and 90 degrees; tutorial 3). Corners of 150 degrees, as in a patch
    // of one quad between two curves meeting at both ends (30, 150, 30, 150),
    // are not flat: there the sheet would split the 30-degree corners.
    bool flat_corner = false;
    for (int k = 0; k < 4; ++k) {
      const Index prev = q[static_cast<std::size_t>((k + 3) % 4)], v = q[static_cast<std::size_t>(k)],
                  next = q[static_cast<std::size_t>((k + 1) % 4)];
      if (!is_curve(prev, v) || !is_curve(v, next)) continue;
      const Point_3d& x = data.points[static_cast<std::size_t>(v)];
      const Point_3d& a = data.points[static_cast<std::size_t>(next)];
      const Point_3d& c = data.points[static_cast<std::size_t>(prev)];
      double dot = 0, la = 0, lc = 0;
      for (int j = 0; j < 3; ++j) {
        dot += (a[j] - x[j]) * (c[j] - x[j]);
        la += (a[j] - x[j]) * (a[j] - x[j]);
        lc += (c[j] - x[j]) * (c[j] - x[j]);
      }
      const double cosine = dot / std::max(std::sqrt(la * lc), 1e-300);
      if (cosine > cos_small) small[i] = 1;
      if (cosine < cos_flat) flat_corner = true;
    }
    if (flat_corner) small[i] = 0;
  }
  // Patches per hex: a hex with faces on two or more patches is in no slab.
  std::vector<int> patch_of(nh, -1);
  std::vector<char> several(nh, 0);
  for (const Boundary_quad& q : b.quads)
    for (Index h : {q.hex, q.other_hex}) {
      if (h < 0) continue;
      int& p = patch_of[static_cast<std::size_t>(h)];
      if (p >= 0 && p != q.patch) several[static_cast<std::size_t>(h)] = 1;
      p = q.patch;
    }
  std::vector<int> label(nh, -1);
  std::vector<char> out(nh, 0);
  for (std::size_t i = 0; i < b.quads.size(); ++i) {
    const Boundary_quad& q = b.quads[i];
    if (!selected[static_cast<std::size_t>(q.patch)]) continue;
    r.small_angle_quads += small[i];
    for (Index h : {q.hex, q.other_hex}) {
      if (h < 0) continue;
      const std::size_t k = static_cast<std::size_t>(h);
      if (small[i]) out[k] = 1;
      if (several[k]) { r.unassigned_hexes += label[k] != -2; label[k] = -2; continue; }
      label[k] = q.patch;
    }
  }
  for (Index h : par.excluded_hexes) out[static_cast<std::size_t>(h)] = 1;
  for (std::size_t h = 0; h < nh; ++h)
    if (out[h] || label[h] < 0) label[h] = -1;
  // Dense labels in patch order.
  std::vector<int> dense(b.patches.size(), -1);
  int next = 0;
  for (std::size_t p = 0; p < b.patches.size(); ++p)
    if (selected[p]) dense[p] = next++;
  for (int& l : label)
    if (l >= 0) l = dense[static_cast<std::size_t>(l)];
  r.patches_pillowed = static_cast<std::size_t>(next);
  return label;
}

} // namespace

Pillow_curves_report pillow_curves(Segmented_hex_mesh& mesh, Boundary_data& boundary,
                                   const Pillow_curves_parameters& par) {
  const auto t0 = std::chrono::steady_clock::now();
  Pillow_curves_report r;
  if (!(par.offset > 0 && par.offset <= 0.5) || !(par.min_offset_fraction >= 0 && par.min_offset_fraction <= 1) ||
      !(par.small_angle >= 0 && par.small_angle <= 180) || !(par.flat_angle >= 0 && par.flat_angle <= 180) ||
      !(par.min_slide_entry >= -0.1 && par.min_slide_entry <= 1)) {
    r.status = Status::invalid_input;
    r.message = "pillow_curves: offset must be in (0, 0.5], min_offset_fraction in [0, 1], small_angle and flat_angle "
                "in [0, 180] and min_slide_entry in [-0.1, 1]";
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  {
    const std::size_t nh = mesh.number_of_hexes();
    for (Index h : par.excluded_hexes)
      if (h < 0 || static_cast<std::size_t>(h) >= nh) {
        r.status = Status::invalid_input;
        r.message = "pillow_curves: excluded hex " + std::to_string(h) + " is not in the mesh (" + std::to_string(nh) +
                    " hexes)";
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return r;
      }
  }
  internal::Region_pillowing setup;
  setup.parameters.offset = par.offset;
  setup.parameters.min_offset_fraction = par.min_offset_fraction;
  setup.parameters.dry_run = par.dry_run;
  setup.parameters.decomposition = par.decomposition;
  setup.parameters.use_given_boundary = par.use_given_boundary;
  setup.min_slide_entry = par.min_slide_entry;
  setup.off_diagonal_slides = par.off_diagonal_slides;
  setup.regions = [&](const Hex_mesh_data& data, const Boundary_data& before) {
    return curve_regions(data, before, par, r);
  };
  const Pillow_report p = internal::pillow_regions(mesh, boundary, setup);
  r.status = p.status;
  r.message = p.message.empty() ? p.message : "pillow_curves: " + p.message;
  r.quad_doublets_before = p.quad_doublets_before;
  r.quad_doublets_after = p.quad_doublets_after;
  r.hex_doublets_before = p.hex_doublets_before;
  r.hex_doublets_after = p.hex_doublets_after;
  r.excluded_hexes = p.excluded_hexes;
  r.layer_quads = p.outer_layer_quads;
  r.new_vertices = p.new_vertices;
  r.new_hexes = p.new_hexes;
  r.offset_reductions = p.offset_reductions;
  r.min_scaled_jacobian_new_hexes = p.min_scaled_jacobian_new_hexes;
  r.new_nonpositive_corners = p.new_nonpositive_corners;
  r.max_volume_change = p.max_volume_change;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

} // namespace hexflow
