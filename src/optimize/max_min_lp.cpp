// GLPK behind internal::Max_min_lp: one problem per thread, messages off.

#include <hexflow/internal/Max_min_lp.h>

#include <glpk.h>

#include <cmath>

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

} // namespace internal
} // namespace hexflow
