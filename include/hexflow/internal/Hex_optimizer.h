#ifndef HEXFLOW_INTERNAL_HEX_OPTIMIZER_H
#define HEXFLOW_INTERNAL_HEX_OPTIMIZER_H

/// \file internal/Hex_optimizer.h
/// The machinery behind `untangle()`, `optimize_interior()` and
/// `improve_jacobians()`: vertex-to-corner incidences, the cached scaled
/// Jacobian of every corner, the dependent corners of a vertex (its *star*:
/// in every hex at the vertex, the corner there and the corners at its three
/// edge neighbours), exact-sign trial moves, sliding of boundary vertices and
/// the per-material volume guard.
///
/// Every move is tried on the mesh itself and undone when refused, so the
/// mesh is always consistent. The moves are sequential, in vertex (or hex,
/// corner) index order. What runs in parallel (TBB) is only what reads one
/// state and writes separate slots: the corner values at construction, the
/// global flow's gradients, the corner summaries and volumes; their sums are
/// taken in index order afterwards. The global flow's moves run by levels
/// of vertices that share no hex, each level after every lower-numbered
/// vertex its vertices share a hex with: the results of the sequential
/// order. So two runs give bit-identical results, whatever the number of
/// threads.

#include <hexflow/Boundary_data.h>
#include <hexflow/Hex_mesh_data.h>
#include <hexflow/internal/Boundary_projector.h>
#include <hexflow/optimization_parameters.h>
#include <hexflow/optimization_report.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace hexflow {
namespace internal {

/// Checks a mesh, its boundary and motion parameters at a public entry.
/// Empty when usable; otherwise the reason (the mesh is not touched).
std::string check_optimization_input(const Hex_mesh_data& mesh, const Boundary_data& boundary,
                                     const Motion_parameters& motion);

/// Corner summary of a whole mesh (exact signs; `target` counts below_target).
Corner_summary summarize_corners(const Hex_mesh_data& mesh, double target);

/// Volume of each material (sorted by material id).
std::vector<std::pair<int, double>> material_volumes(const Hex_mesh_data& mesh, const std::vector<Point_3d>& points);

class Hex_optimizer {
public:
  /// Precondition: `check_optimization_input(mesh, boundary, motion)` is empty.
  Hex_optimizer(Hex_mesh_data& mesh, const Boundary_data& boundary, const Motion_parameters& motion);

  /// Eq. (19) sweeps over the vertices whose star has a corner below `threshold`.
  void lp_sweeps(double threshold, double trust_region, int max_sweeps, int halvings, double min_improvement,
                 Optimization_report& report);
  /// Plain Laplacian passes (Jacobi, edge neighbours) on the interior
  /// vertices within `rings` hex rings of an inverted or flat corner; kept
  /// only when the mesh then has fewer such corners (or as many and a higher
  /// minimum), else undone. Returns true when kept.
  bool laplacian_presmoothing(int passes, int rings, Optimization_report& report);
  /// Eq. (20)-(22) on the interior vertices.
  void global_flow(const Global_optimization_parameters& p, Optimization_report& report);
  /// Sec. 4.6.3: gradient moves for the corners below each threshold, then LP sweeps.
  void threshold_pass(const Threshold_parameters& p, Optimization_report& report);
  /// Sweeps over the boundary-quad corners below `threshold`: each vertex of
  /// such a quad that slides moves along the gradient of that corner (in its
  /// tangent plane or along its curve, projected back), while no hex corner
  /// of its star falls below min(its star's minimum, `hex_floor`, the quad
  /// corner's new value), no valid one turns non-positive, and no dependent
  /// quad corner falls below min(their minimum, min_quad_scaled_jacobian).
  void quad_sweeps(double threshold, double hex_floor, int sweeps, double step, int halvings,
                   double min_improvement, Optimization_report& report);

  /// Energy (20) at the current positions (the global flow's parameters).
  double energy(double lambda) const;

  /// Fills `volumes`, `max_relative_volume_change`, `max_displacement` of `r`.
  void finish_report(Optimization_report& r) const;
  /// The positions at construction.
  const std::vector<Point_3d>& start_points() const { return start_; }

  std::size_t vertices() const { return mesh_.points.size(); }

private:
  /// at_junction: a vertex of class fixed within Motion_parameters::junction_radius;
  /// off_curve: a curve vertex within Motion_parameters::doublet_kink_radius of its curve;
  /// off_surface: a surface vertex within Motion_parameters::surface_release_radius of its patch
  enum Mobility : std::uint8_t { immobile = 0, on_curve = 1, on_surface = 2, free_3d = 3, at_junction = 4, off_curve = 5, off_surface = 6 };
  /// A boundary vertex that moves (its quads and the volumes are guarded).
  bool boundary_mobile(Index v) const { return mobility_[v] != immobile && mobility_[v] != free_3d; }
  struct Star_state {
    double min = 0;       // smallest scaled Jacobian
    double deficit = 0;   // sum of max(0, tau - SJ)
  };

  std::size_t star(Index v, std::vector<Index>& corners) const;  // corners as 8 h + k
  double star_min(Index v) const;
  // Grows the hexes with in_hex set by `rings` rings of hexes sharing a
  // vertex, and returns the vertices of the grown set (ring 0: those hexes'
  // own vertices); 1 = in.
  std::vector<char> vertices_within(std::vector<char>& in_hex, int rings) const;
  /// Evaluates the star of v at p (v is moved there, and moved back unless
  /// the caller keeps it). Fills the scratch values; returns false when a
  /// corner valid before becomes non-positive, or when a corner's value is
  /// below `reject_below` (or equal to it, with `reject_equal`): the callers'
  /// own bound on the star's new minimum, which lets a refusal stop early
  /// (`after` is then unspecified).
  bool evaluate_at(Index v, const Point_3d& p, double tau, Star_state& after,
                   double reject_below = -std::numeric_limits<double>::infinity(), bool reject_equal = false);
  /// The scratch of one thread's flow_move().
  struct Flow_scratch {
    std::vector<Index> corners;
    std::vector<double> sj, length;
  };
  unsigned char flow_move(std::size_t v, const Point_3d& dx, const Global_optimization_parameters& p, Flow_scratch& f);
  /// The lengths of the edges at v, one per (hex at v, edge of its corner
  /// there), in vh_ order; returns their mean (0 when none).
  double edge_lengths(Index v, std::vector<double>& lengths) const;
  /// The edge rule of every move: with v at p, no edge at v shorter than
  /// min(its length before, `shortest`) (`before` from edge_lengths()).
  bool edges_allow(Index v, const Point_3d& p, const std::vector<double>& before, double shortest) const;
  /// Keeps v at the last evaluated position (commits the scratch values).
  void keep(Index v, const Point_3d& p, int foot);
  bool volume_allows(Index v, const Point_3d& p, std::vector<double>& delta) const;
  /// The volume guard for the changes `delta` (per material index): no
  /// material beyond Motion_parameters::volume_tolerance of its reference
  /// volume that was not already farther.
  bool volume_change_allowed(const std::vector<double>& delta) const;
  /// The quad rule of a sliding vertex v: every boundary-quad corner that
  /// depends on it (Boundary_projector::quad_values, `before` and `after`
  /// the move) at `floor` or above, and for a junction, kink or released
  /// vertex no valid one turned non-positive.
  bool quads_allow(Index v, const std::vector<double>& before, double floor, const std::vector<double>& after) const;
  double local_edge_length(Index v) const;
  /// The move basis of v (columns: 3 for interior, 2 tangents on a surface, 1 on a curve).
  int basis(Index v, std::array<Point_3d, 3>& b) const;
  /// p for interior vertices, its projection onto the reference interface otherwise.
  Point_3d constrain(Index v, const Point_3d& p, int& foot) const;
  bool lp_move(Index v, double trust_region, int halvings, double min_improvement, Optimization_report& r);
  /// Along the gradient of the deficit of v's star (its corners below tau).
  bool deficit_move(Index v, double tau, double step, int halvings, double min_improvement, Optimization_report& r);
  bool gradient_move(Index v, Index corner, double tau, double step, int halvings, double min_improvement,
                     Optimization_report& r);
  /// Tries x0 + s dir, halving s up to `halvings` times; keeps the first
  /// trial (constrained onto the interface) that `accept` passes and the
  /// volume guard allows, counting it in `kind` of `r` (when not null) and
  /// the attempt in `r.vertices_visited` (when `visit`).
  template <class Accept>
  bool halving_move(Index v, Point_3d x0, const Point_3d& dir, double s, int halvings, Accept accept,
                    std::size_t Optimization_report::*kind, Optimization_report& r, bool visit = true);
  /// Moves sliding vertex v along the gradient of corner j of boundary quad q.
  bool quad_move(Index v, int q, int j, double hex_floor, double step, int halvings, double min_improvement,
                 Optimization_report& r);
  /// One max-min LP over the interior vertices `cluster` together (3 moves
  /// each, a box of trust_region l_v), rows the scaled Jacobians of
  /// `corners` (every corner that depends on a vertex of the cluster),
  /// linearised: the minimum of those below tau is raised, the others are
  /// kept at tau or above. The move is halved up to `halvings` times and
  /// kept when that minimum gains `min_improvement`, no corner at tau or
  /// above falls below it, no valid corner turns non-positive and no edge at
  /// a moved vertex gets shorter than evaluate_at() allows.
  bool cluster_move(const std::vector<Index>& cluster, const std::vector<Index>& corners, double tau,
                    double trust_region, int halvings, double min_improvement, Optimization_report& r);
  /// After the thresholds: the hexes with a corner below the target, worst
  /// first, each with the interior vertices of the hexes within
  /// `cluster_rings` vertex rings moved together by cluster_move().
  void cluster_pass(const Threshold_parameters& p, Optimization_report& r);
  /// Moves m along the negative gradient of the condition number of corner
  /// hk (in its basis, projected back): kept when the excess of m's star
  /// over `kappa_target` falls by `min_improvement`, no corner of the star
  /// rises above max(its largest, kappa_target), no scaled Jacobian of it
  /// falls below min(where it was, sj_floor), and evaluate_at() and the
  /// volume guard allow it.
  bool condition_move(Index m, Index hk, double kappa_target, double sj_floor, double step, int halvings,
                      double min_improvement, Optimization_report& r);
  /// After the block moves: condition_move() for the four vertices of every
  /// corner whose condition number exceeds `condition_target`.
  void condition_pass(const Threshold_parameters& p, Optimization_report& r);
  double material_h(Index v) const;
  /// Gradient of (20) with respect to x_v as the paper's variation, with
  /// `weight` the trace of its Gauss-Newton Hessian and `energy` the terms
  /// E1(x_v) / 2 + lambda E2(x_v).
  Point_3d energy_gradient(Index v, double lambda, double& weight, double& energy) const;
  /// The neighbour lists of energy_gradient() (built on first use).
  void build_neighbourhoods() const;

  Hex_mesh_data& mesh_;
  const Boundary_data& boundary_;
  Motion_parameters motion_;
  std::vector<Point_3d> start_;
  std::unique_ptr<Boundary_projector> projector_;
  std::vector<std::uint8_t> mobility_;
  // at_junction (off_curve) vertices: the radius of their ball around the
  // reference position (of their tube around the reference curve), and the
  // axes (bit a: coordinate a) of the box sides they keep
  std::vector<double> junction_radius_;
  std::vector<std::uint8_t> junction_kept_axes_;
  std::vector<std::size_t> vh_offset_;  // vertex -> 8 h + corner (CSR)
  std::vector<Index> vh_;
  std::vector<double> sj_;              // scaled Jacobian of every corner, 8 per hex
  std::vector<int> material_index_;     // per hex: index into materials_
  std::vector<int> materials_;
  std::vector<double> reference_volume_, volume_, start_volume_, h_;
  // scratch of evaluate_at
  std::vector<Index> scratch_corners_;
  std::vector<double> scratch_sj_;
  std::vector<double> scratch_delta_;
  std::vector<double> scratch_length_;
  Index star_cache_vertex_ = -1;        // evaluate_at: the vertex whose star and edge lengths before its move are cached
  double star_cache_mean_length_ = 0;
  Index quad_cache_vertex_ = -1;        // evaluate_at: the vertex whose quad minimum before its move is cached
  double quad_cache_min_ = 0;
  std::vector<double> quad_cache_values_, quad_scratch_values_;
  mutable Index volume_cache_vertex_ = -1;      // volume_allows: the vertex whose hex volumes before its move are cached
  mutable std::vector<double> volume_cache_;
  std::vector<char> lp_stuck_;
  std::vector<int> cluster_column_;     // cluster_move: vertex -> its index in the cluster (-1 otherwise)
  // energy_gradient's neighbours of each free vertex: [edge | face diagonal | hex diagonal]
  mutable std::vector<std::size_t> nb_offset_;
  mutable std::vector<std::uint32_t> nb_edge_end_, nb_face_end_;
  mutable std::vector<std::int32_t> nb_;          // vertices whose LP and deficit moves failed (lp_sweeps)
};

} // namespace internal
} // namespace hexflow

#endif
