// GLPK behind internal::Max_min_lp: one problem per thread, messages off.

#include <hexflow/internal/Max_min_lp.h>

#include <glpk.h>

#include <cmath>
#include <limits>

namespace hexflow {
namespace internal {

namespace {
glp_prob* as_problem(void* p) { return static_cast<glp_prob*>(p); }
} // namespace

Max_min_lp& Max_min_lp::for_this_thread() {
  thread_local Max_min_lp lp;
  return lp;
}

Max_min_lp::Max_min_lp() {
  glp_term_out(GLP_OFF);
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  glp_add_cols(lp, 4);  // u1, u2, u3, t
  for (int j = 1; j <= 3; ++j) glp_set_col_bnds(lp, j, GLP_DB, -1.0, 1.0);
  glp_set_col_bnds(lp, 4, GLP_FR, 0.0, 0.0);
  glp_set_obj_coef(lp, 4, 1.0);
  problem_ = lp;
  index_.assign(5, 0);
  value_.assign(5, 0.0);
}

Max_min_lp::~Max_min_lp() {
  // The thread's GLPK environment is left to the process end (glp_free_env
  // would also free problems other code of this thread might hold).
  if (problem_) glp_delete_prob(as_problem(problem_));
  if (block_) glp_delete_prob(as_problem(block_));
}

bool Max_min_lp::solve(int d, const std::vector<std::array<double, 3>>& a, const std::vector<double>& b,
                       std::array<double, 3>& u, double& t) {
  const int m = static_cast<int>(a.size());
  if (d < 1 || d > 3 || m < 1 || b.size() != a.size()) return false;
  for (int r = 0; r < m; ++r) {
    if (!std::isfinite(b[r])) return false;
    for (int j = 0; j < d; ++j)
      if (!std::isfinite(a[r][j])) return false;
  }
  glp_prob* lp = as_problem(problem_);
  if (rows_ < m) {
    glp_add_rows(lp, m - rows_);
  } else if (rows_ > m) {
    std::vector<int> del(static_cast<std::size_t>(rows_ - m) + 1);
    for (int i = m + 1; i <= rows_; ++i) del[static_cast<std::size_t>(i - m)] = i;
    glp_del_rows(lp, rows_ - m, del.data());
  }
  rows_ = m;
  for (int j = 1; j <= 3; ++j) {
    if (j <= d) glp_set_col_bnds(lp, j, GLP_DB, -1.0, 1.0);
    else glp_set_col_bnds(lp, j, GLP_FX, 0.0, 0.0);
  }
  for (int r = 0; r < m; ++r) {
    int len = 0;
    for (int j = 0; j < d; ++j) {
      ++len;
      index_[len] = j + 1;
      value_[len] = a[r][j];
    }
    ++len;
    index_[len] = 4;
    value_[len] = -1.0;
    glp_set_mat_row(lp, r + 1, len, index_.data(), value_.data());
    glp_set_row_bnds(lp, r + 1, GLP_LO, b[r], 0.0);
  }
  glp_std_basis(lp);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  // Four columns: an optimum takes a handful of pivots. Badly scaled rows
  // (corners with nearly zero-length edges) can make the simplex cycle for
  // minutes; a bounded search fails instead, and the caller counts an LP
  // failure and tries its fallback.
  parm.it_lim = 50 + 4 * m;
  parm.tm_lim = 1000;  // ms
  if (glp_simplex(lp, &parm) != 0) return false;
  if (glp_get_status(lp) != GLP_OPT) return false;
  for (int j = 0; j < 3; ++j) u[j] = j < d ? glp_get_col_prim(lp, j + 1) : 0.0;
  t = glp_get_col_prim(lp, 4);
  return std::isfinite(t) && std::isfinite(u[0]) && std::isfinite(u[1]) && std::isfinite(u[2]);
}

bool Max_min_lp::solve_block(int n, const std::vector<int>& start, const std::vector<int>& column,
                             const std::vector<double>& value, const std::vector<double>& b,
                             const std::vector<char>& with_t, double t_max, double move_cost, std::vector<double>& u,
                             double& t, const std::vector<double>* value_negative) {
  const int m = static_cast<int>(b.size());
  if (n < 1 || m < 1 || start.size() != b.size() + 1 || with_t.size() != b.size() || start.front() != 0 ||
      static_cast<std::size_t>(start.back()) != column.size() || column.size() != value.size() ||
      std::isnan(t_max) || !(move_cost >= 0) || !std::isfinite(move_cost) ||
      (value_negative && value_negative->size() != value.size()))
    return false;
  for (std::size_t r = 0; r < b.size(); ++r)
    if (!std::isfinite(b[r]) || start[r + 1] < start[r]) return false;
  for (std::size_t k = 0; k < column.size(); ++k)
    if (column[k] < 0 || column[k] >= n || !std::isfinite(value[k]) ||
        (value_negative && !std::isfinite((*value_negative)[k])))
      return false;
  if (!block_) {
    glp_term_out(GLP_OFF);
    block_ = glp_create_prob();
  }
  glp_prob* lp = as_problem(block_);
  glp_erase_prob(lp);
  glp_set_obj_dir(lp, GLP_MAX);
  // u = p - q with p, q in [0, 1]: the standard basis starts at u = 0, and
  // the cost of |u| picks the shortest move among the (near) optimal ones.
  const int tc = 2 * n + 1;
  glp_add_cols(lp, tc);
  for (int j = 1; j <= 2 * n; ++j) {
    glp_set_col_bnds(lp, j, GLP_DB, 0.0, 1.0);
    glp_set_obj_coef(lp, j, -move_cost);
  }
  if (t_max < std::numeric_limits<double>::infinity()) glp_set_col_bnds(lp, tc, GLP_UP, 0.0, t_max);
  else glp_set_col_bnds(lp, tc, GLP_FR, 0.0, 0.0);
  glp_set_obj_coef(lp, tc, 1.0);
  glp_add_rows(lp, m);
  // 1-based triplets: the row's coefficients on p and q, then -1 for t
  block_i_.assign(1, 0);
  block_j_.assign(1, 0);
  block_a_.assign(1, 0.0);
  for (int r = 0; r < m; ++r) {
    for (int k = start[static_cast<std::size_t>(r)]; k < start[static_cast<std::size_t>(r) + 1]; ++k) {
      const double a = value[static_cast<std::size_t>(k)];
      const double an = value_negative ? (*value_negative)[static_cast<std::size_t>(k)] : -a;
      if (a == 0 && an == 0) continue;
      const int j = column[static_cast<std::size_t>(k)] + 1;
      if (a != 0) {
        block_i_.push_back(r + 1);
        block_j_.push_back(j);
        block_a_.push_back(a);
      }
      if (an != 0) {
        block_i_.push_back(r + 1);
        block_j_.push_back(j + n);
        block_a_.push_back(an);
      }
    }
    if (with_t[static_cast<std::size_t>(r)]) {
      block_i_.push_back(r + 1);
      block_j_.push_back(tc);
      block_a_.push_back(-1.0);
    }
    glp_set_row_bnds(lp, r + 1, GLP_LO, b[static_cast<std::size_t>(r)], 0.0);
  }
  glp_load_matrix(lp, static_cast<int>(block_i_.size()) - 1, block_i_.data(), block_j_.data(), block_a_.data());
  glp_std_basis(lp);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  parm.it_lim = 200 + 4 * (m + 2 * n);  // bounded, as in solve()
  parm.tm_lim = 2000;                   // ms
  if (glp_simplex(lp, &parm) != 0) return false;
  if (glp_get_status(lp) != GLP_OPT) return false;
  u.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    u[static_cast<std::size_t>(j)] = glp_get_col_prim(lp, j + 1) - glp_get_col_prim(lp, j + 1 + n);
    if (!std::isfinite(u[static_cast<std::size_t>(j)])) return false;
  }
  t = glp_get_col_prim(lp, tc);
  return std::isfinite(t);
}

} // namespace internal
} // namespace hexflow
