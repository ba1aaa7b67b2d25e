#ifndef HEXFLOW_INTERNAL_MAX_MIN_LP_H
#define HEXFLOW_INTERNAL_MAX_MIN_LP_H

/// \file internal/Max_min_lp.h
/// The linear program of the local untangling (paper Eq. 19), solved with
/// GLPK's primal simplex:
///
///     maximise t  subject to  a_r . u - t >= b_r  (r = 1..m),  -1 <= u_j <= 1  (j < d)
///
/// with d <= 3 move coordinates u (scaled by the trust region) and m rows
/// (one per dependent corner Jacobian). One GLPK problem per thread, reused
/// from solve to solve; GLPK's terminal output is switched off for that
/// thread. No GLPK type in this header.

#include <array>
#include <cstddef>
#include <vector>

namespace hexflow {
namespace internal {

class Max_min_lp {
public:
  /// The problem of the calling thread (created on first use).
  static Max_min_lp& for_this_thread();

  /// Solves the program above. Returns false (and leaves `u`, `t`
  /// unspecified) when the input is unusable (d not in 1..3, no row, a
  /// non-finite coefficient) or when GLPK finds no optimum; never aborts.
  bool solve(int d, const std::vector<std::array<double, 3>>& a, const std::vector<double>& b,
             std::array<double, 3>& u, double& t);

  /// The same program for n >= 1 move coordinates (a block of vertices):
  /// row r is sum over k in [start[r], start[r+1]) of value[k] u[column[k]]
  /// (- t where with_t[r]) >= b[r], with 0 <= column[k] < n and
  /// -1 <= u_j <= 1, t <= t_max (infinity: no bound); the rows without t are
  /// plain constraints (u = 0 must satisfy them for the program to be
  /// feasible). The objective is t - move_cost sum |u_j| (move_cost >= 0):
  /// with a small cost, the shortest of the moves that reach (nearly) the
  /// best t. A second GLPK problem of the thread, so that the small one keeps
  /// its shape. Returns false as `solve()` does.
  /// With `value_negative` (the same size as `value`), a coordinate's
  /// negative part q_j = max(0, -u_j) has coefficients of its own: the row
  /// is sum value[k] p_j + value_negative[k] q_j with u_j = p_j - q_j (a
  /// move whose two directions differ, as a projection onto a kinked
  /// interface makes them); without it, value_negative = -value.
  bool solve_block(int n, const std::vector<int>& start, const std::vector<int>& column,
                   const std::vector<double>& value, const std::vector<double>& b, const std::vector<char>& with_t,
                   double t_max, double move_cost, std::vector<double>& u, double& t,
                   const std::vector<double>* value_negative = nullptr);

  Max_min_lp(const Max_min_lp&) = delete;
  Max_min_lp& operator=(const Max_min_lp&) = delete;
  ~Max_min_lp();

private:
  Max_min_lp();
  void* problem_ = nullptr;  // glp_prob*
  void* block_ = nullptr;    // glp_prob* of solve_block(), made on first use
  std::vector<int> block_i_, block_j_;
  std::vector<double> block_a_;
  int rows_ = 0;
  std::vector<int> index_;
  std::vector<double> value_;
};

} // namespace internal
} // namespace hexflow

#endif
