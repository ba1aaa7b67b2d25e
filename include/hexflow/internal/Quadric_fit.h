#ifndef HEXFLOW_INTERNAL_QUADRIC_FIT_H
#define HEXFLOW_INTERNAL_QUADRIC_FIT_H

/// \file internal/Quadric_fit.h
/// The local quadric fit of Sec. 4.4 (see discrete_geometry.h for the
/// mathematics). Includes Eigen: only the fairing module's .cpp files
/// include this header.
///
/// The system is solved in scaled coordinates (lengths divided by a local
/// scale `ell`), so that its conditioning and its rank test do not depend on
/// the size of the mesh; results are scaled back. The least-squares solver is
/// a small hand-written Householder QR with column pivoting (`Small_qr`) on
/// reused buffers: at these sizes (7-40 rows, at most 6 columns) Eigen's
/// dynamic-size ColPivHouseholderQR spent more time in its block machinery
/// than in the arithmetic (measured: 3.1 us per vertex and step with it, 0.7 with
/// this and the height-only fit below).

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/discrete_geometry.h>
#include <hexflow/fairing_parameters.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace hexflow {
namespace internal {

using Vec3 = Eigen::Vector3d;

inline Vec3 to_vec(const Point_3d& p) { return Vec3(p[0], p[1], p[2]); }
inline Point_3d to_point(const Vec3& v) { return {{v[0], v[1], v[2]}}; }

/// The result of one fit, in physical units.
struct Quadric_fit_result {
  Fit_kind kind = Fit_kind::failed;
  int rank = 0;
  Vec3 normal = Vec3::Zero();
  Vec3 mean_curvature_vector = Vec3::Zero();  ///< 1/2 Laplace-Beltrami of x
  Vec3 gauss_vector = Vec3::Zero();           ///< 1/2 Giaquinta-Hildebrandt of x (= K n)
  double H = 0;                               ///< -<H, n>
  double K = 0;                               ///< <K n, n>
};

/// Householder QR with column pivoting of a small dense matrix (rows x
/// cols, cols <= 6), column-major in reused buffers: A P = Q R, the numerical
/// rank (pivots above tol * the first one, as Eigen's threshold), the least
/// squares solve x = P R^-1 Q^T b and the weights w = Q R^-T P^T g, i.e.
/// (A^+)^T g.
class Small_qr {
public:
  void resize(int rows, int cols) {
    rows_ = rows;
    cols_ = cols;
    a_.resize(static_cast<std::size_t>(rows * cols));
    v_.resize(static_cast<std::size_t>(rows * cols));
  }
  double& at(int i, int j) { return a_[static_cast<std::size_t>(j * rows_ + i)]; }
  double at(int i, int j) const { return a_[static_cast<std::size_t>(j * rows_ + i)]; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }

  /// Factorizes in place; returns the rank. The pivot is the remaining
  /// column of largest norm below row k, from norms computed once and
  /// downdated after each reflection (recomputed when the downdate loses
  /// more than half of the digits); the reflector itself uses the pivot
  /// column's norm recomputed exactly.
  int compute(double tol) {
    const int m = rows_, n = cols_;
    double norms[6], first_norms[6];
    for (int j = 0; j < n; ++j) {
      perm_[j] = j;
      const double* col = &a_[static_cast<std::size_t>(j * m)];
      double s = 0;
      for (int i = 0; i < m; ++i) s += col[i] * col[i];
      norms[j] = first_norms[j] = s;
    }
    for (int k = 0; k < n; ++k) {
      int best = k;
      for (int j = k + 1; j < n; ++j)
        if (norms[j] > norms[best]) best = j;
      if (best != k) {
        std::swap(perm_[k], perm_[best]);
        std::swap(norms[k], norms[best]);
        std::swap(first_norms[k], first_norms[best]);
        double* ck = &a_[static_cast<std::size_t>(k * m)];
        double* cb = &a_[static_cast<std::size_t>(best * m)];
        for (int i = 0; i < m; ++i) std::swap(ck[i], cb[i]);
      }
      double* col = &a_[static_cast<std::size_t>(k * m)];
      double* v = &v_[static_cast<std::size_t>(k * m)];
      double sk = 0;
      for (int i = k; i < m; ++i) sk += col[i] * col[i];
      const double norm = std::sqrt(sk);
      const double alpha = col[k] > 0 ? -norm : norm;
      double vv = 0;
      for (int i = k; i < m; ++i) {
        v[i] = i == k ? col[i] - alpha : col[i];
        vv += v[i] * v[i];
      }
      beta_[k] = vv > 0 ? 2.0 / vv : 0.0;
      for (int j = k + 1; j < n; ++j) {
        double* cj = &a_[static_cast<std::size_t>(j * m)];
        apply_reflector(k, cj);
        norms[j] -= cj[k] * cj[k];
        if (!(norms[j] > 1e-8 * first_norms[j])) {  // cancellation: recompute
          double s = 0;
          for (int i = k + 1; i < m; ++i) s += cj[i] * cj[i];
          norms[j] = s;
        }
      }
      col[k] = alpha;
      diag_[k] = alpha;
    }
    const double first = std::fabs(diag_[0]);
    int rank = 0;
    for (int k = 0; k < n; ++k) rank += first > 0 && std::fabs(diag_[k]) > tol * first;
    return rank;
  }

  /// x (cols entries) = the least-squares solution of A x = b (b: rows entries).
  void solve(const double* b, double* x) {
    const int m = rows_, n = cols_;
    tmp_.assign(b, b + m);
    for (int k = 0; k < n; ++k) apply_reflector(k, tmp_.data());
    double z[6];
    for (int k = n - 1; k >= 0; --k) {
      double s = tmp_[static_cast<std::size_t>(k)];
      for (int j = k + 1; j < n; ++j) s -= r(k, j) * z[j];
      z[k] = s / r(k, k);
    }
    for (int k = 0; k < n; ++k) x[perm_[k]] = z[k];
  }

  /// w (rows entries) = Q [R^-T P^T g; 0].
  void weights(const double* g, double* w) const {
    const int m = rows_, n = cols_;
    double z[6];
    for (int k = 0; k < n; ++k) {
      double s = g[perm_[k]];
      for (int j = 0; j < k; ++j) s -= r(j, k) * z[j];
      z[k] = s / r(k, k);
    }
    for (int i = 0; i < m; ++i) w[i] = i < n ? z[i] : 0.0;
    for (int k = n - 1; k >= 0; --k) apply_reflector(k, w);
  }

private:
  double r(int i, int j) const { return a_[static_cast<std::size_t>(j * rows_ + i)]; }
  void apply_reflector(int k, double* x) const {
    const double* v = &v_[static_cast<std::size_t>(k * rows_)];
    double d = 0;
    for (int i = k; i < rows_; ++i) d += v[i] * x[i];
    d *= beta_[k];
    for (int i = k; i < rows_; ++i) x[i] -= d * v[i];
  }

  int rows_ = 0, cols_ = 0;
  std::vector<double> a_, v_, tmp_;
  int perm_[6] = {0, 1, 2, 3, 4, 5};
  double beta_[6] = {0, 0, 0, 0, 0, 0}, diag_[6] = {0, 0, 0, 0, 0, 0};
};

/// The same Householder QR with column pivoting as `Small_qr`, for `L`
/// systems of one fixed shape (M rows, N columns) at once, stored lane-
/// innermost: every operation of one system is the operation `Small_qr`
/// does, in the same order, so each lane's result is bit-identical to
/// `Small_qr`'s. The lanes are independent chains of operations that the
/// processor overlaps (and the compiler vectorizes): one system alone is
/// bound by the latency of its sums, square roots and divisions.
template <int M, int N, int L>
class Batch_qr {
  static_assert(M >= N && N <= 6 && L >= 1, "shape");

public:
  double& at(int lane, int i, int j) { return a_[j][i][lane]; }

  /// Factorizes every lane; rank[l] as `Small_qr::compute()`.
  void compute(double tol, int* rank) {
    double norms[N][L], first_norms[N][L];
    for (int j = 0; j < N; ++j) {
      double s[L];
      for (int l = 0; l < L; ++l) {
        perm_[j][l] = j;
        s[l] = 0;
      }
      for (int i = 0; i < M; ++i)
        for (int l = 0; l < L; ++l) s[l] += a_[j][i][l] * a_[j][i][l];
      for (int l = 0; l < L; ++l) norms[j][l] = first_norms[j][l] = s[l];
    }
    for (int k = 0; k < N; ++k) {
      for (int l = 0; l < L; ++l) {
        int best = k;
        for (int j = k + 1; j < N; ++j)
          if (norms[j][l] > norms[best][l]) best = j;
        if (best != k) {
          std::swap(perm_[k][l], perm_[best][l]);
          std::swap(norms[k][l], norms[best][l]);
          std::swap(first_norms[k][l], first_norms[best][l]);
          for (int i = 0; i < M; ++i) std::swap(a_[k][i][l], a_[best][i][l]);
        }
      }
      double sk[L], alpha[L], vv[L];
      for (int l = 0; l < L; ++l) sk[l] = 0;
      for (int i = k; i < M; ++i)
        for (int l = 0; l < L; ++l) sk[l] += a_[k][i][l] * a_[k][i][l];
      for (int l = 0; l < L; ++l) {
        const double norm = std::sqrt(sk[l]);
        alpha[l] = a_[k][k][l] > 0 ? -norm : norm;
        vv[l] = 0;
      }
      for (int i = k; i < M; ++i)
        for (int l = 0; l < L; ++l) {
          v_[k][i][l] = i == k ? a_[k][i][l] - alpha[l] : a_[k][i][l];
          vv[l] += v_[k][i][l] * v_[k][i][l];
        }
      for (int l = 0; l < L; ++l) beta_[k][l] = vv[l] > 0 ? 2.0 / vv[l] : 0.0;
      for (int j = k + 1; j < N; ++j) {
        apply_reflector(k, a_[j]);
        for (int l = 0; l < L; ++l) {
          norms[j][l] -= a_[j][k][l] * a_[j][k][l];
          if (!(norms[j][l] > 1e-8 * first_norms[j][l])) {  // cancellation: recompute
            double s = 0;
            for (int i = k + 1; i < M; ++i) s += a_[j][i][l] * a_[j][i][l];
            norms[j][l] = s;
          }
        }
      }
      for (int l = 0; l < L; ++l) {
        a_[k][k][l] = alpha[l];
        diag_[k][l] = alpha[l];
      }
    }
    for (int l = 0; l < L; ++l) {
      const double first = std::fabs(diag_[0][l]);
      int r = 0;
      for (int k = 0; k < N; ++k) r += first > 0 && std::fabs(diag_[k][l]) > tol * first;
      rank[l] = r;
    }
  }

  /// x[l] (N entries) = the least-squares solution of lane l for b[l] (M entries).
  void solve(const double (*b)[M], double (*x)[6], int offset) {
    double t[M][L];
    for (int i = 0; i < M; ++i)
      for (int l = 0; l < L; ++l) t[i][l] = b[l][i];
    for (int k = 0; k < N; ++k) apply_reflector(k, t);
    double z[N][L];
    for (int k = N - 1; k >= 0; --k)
      for (int l = 0; l < L; ++l) {
        double s = t[k][l];
        for (int j = k + 1; j < N; ++j) s -= a_[j][k][l] * z[j][l];
        z[k][l] = s / a_[k][k][l];
      }
    for (int k = 0; k < N; ++k)
      for (int l = 0; l < L; ++l) x[l][offset + perm_[k][l]] = z[k][l];
  }

  /// w[l] (M entries) = Q [R^-T P^T g[l]; 0] of lane l, as `Small_qr::weights()`.
  void weights(const double (*g)[6], double (*w)[M]) const {
    double z[N][L];
    for (int k = 0; k < N; ++k)
      for (int l = 0; l < L; ++l) {
        double s = g[l][perm_[k][l]];
        for (int j = 0; j < k; ++j) s -= a_[k][j][l] * z[j][l];
        z[k][l] = s / a_[k][k][l];
      }
    double t[M][L];
    for (int i = 0; i < M; ++i)
      for (int l = 0; l < L; ++l) t[i][l] = i < N ? z[i][l] : 0.0;
    for (int k = N - 1; k >= 0; --k) apply_reflector(k, t);
    for (int i = 0; i < M; ++i)
      for (int l = 0; l < L; ++l) w[l][i] = t[i][l];
  }

private:
  void apply_reflector(int k, double (*x)[L]) const {
    double d[L];
    for (int l = 0; l < L; ++l) d[l] = 0;
    for (int i = k; i < M; ++i)
      for (int l = 0; l < L; ++l) d[l] += v_[k][i][l] * x[i][l];
    for (int l = 0; l < L; ++l) d[l] *= beta_[k][l];
    for (int i = k; i < M; ++i)
      for (int l = 0; l < L; ++l) x[i][l] -= d[l] * v_[k][i][l];
  }

  double a_[N][M][L], v_[N][M][L];
  int perm_[N][L];
  double beta_[N][L], diag_[N][L];
};

class Quadric_fitter {
public:
  /// Lanes of `fit_batch()`.
  static constexpr int batch_lanes = 4;

  /// Fits `m` points `p[0..m)` (p[0] is the vertex) around `p[0]` with the
  /// normal guess `n0` (unit) and length scale `ell` > 0. With `basis` = 6
  /// the quadric, with 3 the plane {1, u, v}. Returns false when the system
  /// is rank deficient (`result.rank` < basis). On success with the quadric,
  /// `wD` and `wB` (each of size m, or null) receive the weights w^D and
  /// w^B in physical units (1 / length^2 and 1 / length^3). `gauss` = false
  /// skips the Gaussian terms (K, the Gauss vector; K stays 0) for a caller
  /// that needs only the mean curvature vector, without weights.
  bool fit(const Point_3d* const* p, int m, const Vec3& n0, double ell, int basis,
           const Geometry_parameters& gp, Quadric_fit_result& r, double* wD, double* wB, bool gauss = true) {
    r = Quadric_fit_result();
    if (m < basis || !(ell > 0)) return false;
    const Shape sh(m, basis, gp);
    if (sh.rows < sh.cols) return false;
    const Frame fr(n0, ell);
    qr_.resize(sh.rows, sh.cols);
    X_.resize(static_cast<std::size_t>(sh.rows));
    fill_rows(p, m, fr, sh, [&](int i, int j, double a) { qr_.at(i, j) = a; }, X_.data());

    // hc[l] = coefficient of basis function l in h (0 for the constant when interpolating).
    double hc[6] = {0, 0, 0, 0, 0, 0};
    const bool use_qr = gp.fit_method == Quadric_fit_method::qr;
    const int rows = sh.rows, cols = sh.cols, skip = sh.skip;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> M(cols, cols);
    Eigen::LDLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> ldlt;
    if (use_qr) {
      r.rank = qr_.compute(gp.rank_tolerance) + skip;
      if (r.rank < basis) return false;
      qr_.solve(X_.data(), hc + skip);
    } else {
      for (int i = 0; i < cols; ++i)
        for (int j = 0; j <= i; ++j) {
          double sum = 0;
          for (int k = 0; k < rows; ++k) sum += qr_.at(k, i) * qr_.at(k, j);
          M(i, j) = M(j, i) = sum;
        }
      ldlt.compute(M);
      const auto D = ldlt.vectorD();
      const double dmax = D.cwiseAbs().maxCoeff();
      int rank = 0;
      for (int i = 0; i < cols; ++i) rank += D[i] > gp.rank_tolerance * gp.rank_tolerance * dmax;
      r.rank = rank + skip;
      if (r.rank < basis || ldlt.info() != Eigen::Success) return false;
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> Bth(cols);
      for (int i = 0; i < cols; ++i) {
        double sum = 0;
        for (int j = 0; j < rows; ++j) sum += qr_.at(j, i) * X_[static_cast<std::size_t>(j)];
        Bth[i] = sum;
      }
      const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> sol = ldlt.solve(Bth);
      for (int j = 0; j < cols; ++j) hc[j + skip] = sol[j];
    }
    double gD[6], gB[6];
    const int c = curvatures(hc, fr, basis, gauss, r, gD, gB);
    if (c == failed) return false;
    if (c == planar) {
      if (wD) for (int k = 0; k < m; ++k) wD[k] = 0;
      if (wB) for (int k = 0; k < m; ++k) wB[k] = 0;
      return true;
    }
    if (c == mean_only) return !(wD || wB);  // weights are not supported without the Gaussian terms

    // Weights of the fitted rows: w = (B^+)^T g (QR: Q R^-T P^T g; normal
    // equations: B M^-1 g). Physical units: w^D ~ 1/length^2, w^B ~
    // 1/length^3 (b carries one more 1/length). When interpolating, the
    // vertex's own weight is minus the sum of the others (the Laplacian of a
    // constant vanishes).
    for (int which = 0; which < 2; ++which) {
      double* out = which == 0 ? wD : wB;
      if (!out) continue;
      double g[6];
      for (int j = 0; j < cols; ++j) g[j] = which == 0 ? gD[j + skip] : gB[j + skip];
      w_.assign(static_cast<std::size_t>(rows), 0.0);
      if (use_qr) {
        qr_.weights(g, w_.data());
      } else {
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> gv(cols);
        for (int j = 0; j < cols; ++j) gv[j] = g[j];
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> y = ldlt.solve(gv);
        for (int k = 0; k < rows; ++k) {
          double sum = 0;
          for (int j = 0; j < cols; ++j) sum += qr_.at(k, j) * y[j];
          w_[static_cast<std::size_t>(k)] = sum;
        }
      }
      scale_weights(w_.data(), fr, sh, which, out);
    }
    return true;
  }

  /// True when `fit_batch()` takes this shape: the interpolating QR quadric
  /// (basis 6) of a first ring of valence 3 to 6 (`m` = 7, 9, 11, 13).
  static bool batchable(int m, int basis, const Geometry_parameters& gp) {
    return basis == 6 && gp.interpolate_vertex && gp.fit_method == Quadric_fit_method::qr &&
           (m == 7 || m == 9 || m == 11 || m == 13);
  }

  /// `n` (1 to batch_lanes) fits of one batchable shape (`m` points each) at
  /// once: ok[l] and r[l] (and the weights wD[l], wB[l] of size m, each
  /// array or entry may be null) exactly as `fit(p[l], m, n0[l], ell[l], 6,
  /// gp, r[l], wD[l], wB[l], gauss)` would give them, bit for bit, in less
  /// time.
  void fit_batch(int n, const Point_3d* const* const* p, int m, const Vec3* n0, const double* ell,
                 const Geometry_parameters& gp, Quadric_fit_result* r, bool* ok, double* const* wD,
                 double* const* wB, bool gauss) {
    switch (m) {
      case 7: batch_with(b6_, n, p, m, n0, ell, gp, r, ok, wD, wB, gauss); break;
      case 9: batch_with(b8_, n, p, m, n0, ell, gp, r, ok, wD, wB, gauss); break;
      case 11: batch_with(b10_, n, p, m, n0, ell, gp, r, ok, wD, wB, gauss); break;
      case 13: batch_with(b12_, n, p, m, n0, ell, gp, r, ok, wD, wB, gauss); break;
      default:
        for (int l = 0; l < n; ++l)
          ok[l] = fit(p[l], m, n0[l], ell[l], 6, gp, r[l], wD ? wD[l] : nullptr, wB ? wB[l] : nullptr, gauss);
    }
  }

private:
  enum { failed = -1, planar = 0, mean_only = 1, full = 2 };

  /// The unknowns of a fit. Interpolating fit: the quadric passes through
  /// x_i, the constant term is dropped and only the ring rows are fitted;
  /// else the paper's plain least squares over all m points with the basis
  /// {1, u, v, ...}.
  struct Shape {
    bool interp;
    int skip, cols, row0, rows;  // basis functions dropped (the constant), unknowns, first fitted point, rows
    Shape(int m, int basis, const Geometry_parameters& gp)
        : interp(gp.interpolate_vertex), skip(interp ? 1 : 0), cols(basis - skip), row0(interp ? 1 : 0),
          rows(m - row0) {}
  };

  /// Tangent frame of the normal guess.
  struct Frame {
    Vec3 n0, e1, e2;
    double inv = 0;
    Frame() = default;
    Frame(const Vec3& n, double ell) : n0(n), inv(1.0 / ell) {
      Vec3 a = Vec3::Zero();
      int axis = 0;
      for (int i = 1; i < 3; ++i)
        if (std::fabs(n0[i]) < std::fabs(n0[axis])) axis = i;
      a[axis] = 1;
      e1 = a - a.dot(n0) * n0;
      e1.normalize();
      e2 = n0.cross(e1);
    }
  };

  /// The rows of the system: set(row, column, value) and the right-hand
  /// side X. Only the height h = <x - x_i, n0> is fitted: the tangential
  /// components of (x - x_i) / ell are u and v themselves, which the basis
  /// reproduces exactly, so x(u, v) = x_i + ell (u e1 + v e2 + h(u, v) n0).
  template <class Set>
  static void fill_rows(const Point_3d* const* p, int m, const Frame& fr, const Shape& sh, Set set, double* X) {
    const Vec3 x0 = to_vec(*p[0]);
    for (int k = sh.row0; k < m; ++k) {
      const Vec3 d = (to_vec(*p[k]) - x0) * fr.inv;
      const double u = d.dot(fr.e1), v = d.dot(fr.e2);
      const double all[6] = {1, u, v, 0.5 * u * u, u * v, 0.5 * v * v};
      for (int j = 0; j < sh.cols; ++j) set(k - sh.row0, j, all[j + sh.skip]);
      X[k - sh.row0] = d.dot(fr.n0);
    }
  }

  /// From the height coefficients hc: the normal, and with the quadric the
  /// mean curvature vector (with `gauss` also K and the Gauss vector) and
  /// the weight coefficients gD, gB (Sec. 4.4) in r. Returns failed, planar,
  /// mean_only (gauss false) or full.
  static int curvatures(const double* hc, const Frame& fr, int basis, bool gauss, Quadric_fit_result& r, double* gD,
                        double* gB) {
    const Vec3& n0 = fr.n0;
    const double inv = fr.inv;
    Eigen::Matrix<double, 6, 3> c;
    for (int l = 0; l < 6; ++l) c.row(l) = (hc[l] * n0).transpose();
    c.row(1) += fr.e1.transpose();
    c.row(2) += fr.e2.transpose();

    const Vec3 xu = c.row(1).transpose(), xv = c.row(2).transpose();
    Vec3 n = xu.cross(xv);
    const double nn = n.norm();
    if (!(nn > 0) || !std::isfinite(nn)) return failed;
    n /= nn;
    if (n.dot(n0) < 0) n = -n;
    r.normal = n;
    if (basis < 6) {
      r.kind = Fit_kind::planar;
      return planar;
    }
    const Vec3 xuu = c.row(3).transpose(), xuv = c.row(4).transpose(), xvv = c.row(5).transpose();
    const double g11 = xu.dot(xu), g12 = xu.dot(xv), g22 = xv.dot(xv);
    const double g = g11 * g22 - g12 * g12;
    if (!(g > 0)) return failed;
    const double b11 = xuu.dot(n), b12 = xuv.dot(n), b22 = xvv.dot(n);
    const double g111 = xu.dot(xuu), g112 = xu.dot(xuv), g122 = xu.dot(xvv);
    const double g211 = xv.dot(xuu), g212 = xv.dot(xuv), g222 = xv.dot(xvv);
    const double gg = g * g;
    // The paper's coefficients (Sec. 4.4), g^D and g^B, per basis function.
    gD[0] = gB[0] = 0;
    gD[1] = -(g11 * (g22 * g122 - g12 * g222) + 2 * g12 * (g12 * g212 - g22 * g112) +
              g22 * (g22 * g111 - g12 * g211)) / gg;
    gD[2] = -(g11 * (g11 * g222 - g12 * g122) + 2 * g12 * (g12 * g112 - g11 * g212) +
              g22 * (g11 * g211 - g12 * g111)) / gg;
    gD[3] = g22 / g;
    gD[4] = -2 * g12 / g;
    gD[5] = g11 / g;
    if (!gauss) {  // the mean curvature vector alone (MCF): no Giaquinta-Hildebrandt terms
      Vec3 Hs = Vec3::Zero();
      for (int l = 1; l < 6; ++l) Hs += 0.5 * gD[l] * c.row(l).transpose();
      r.mean_curvature_vector = Hs * inv;
      r.H = -r.mean_curvature_vector.dot(n);
      r.kind = Fit_kind::first_ring;
      return mean_only;
    }
    gB[1] = -(b11 * (g22 * g122 - g12 * g222) + 2 * b12 * (g12 * g212 - g22 * g112) +
              b22 * (g22 * g111 - g12 * g211)) / gg;
    gB[2] = -(b11 * (g11 * g222 - g12 * g122) + 2 * b12 * (g12 * g112 - g11 * g212) +
              b22 * (g11 * g211 - g12 * g111)) / gg;
    gB[3] = b22 / g;
    gB[4] = -2 * b12 / g;
    gB[5] = b11 / g;

    Vec3 Hs = Vec3::Zero(), Ks = Vec3::Zero();
    for (int l = 1; l < 6; ++l) {
      Hs += 0.5 * gD[l] * c.row(l).transpose();
      Ks += 0.5 * gB[l] * c.row(l).transpose();
    }
    // Back to physical units: H ~ 1/length, K ~ 1/length^2.
    r.mean_curvature_vector = Hs * inv;
    r.gauss_vector = Ks * (inv * inv);
    r.H = -r.mean_curvature_vector.dot(n);
    r.K = r.gauss_vector.dot(n);
    r.kind = Fit_kind::first_ring;
    return full;
  }

  /// The fitted rows' weights w (rows entries) in physical units into out
  /// (m entries; `which` 0: w^D, 1: w^B).
  static void scale_weights(const double* w, const Frame& fr, const Shape& sh, int which, double* out) {
    const double inv = fr.inv;
    const double scale = which == 0 ? inv * inv : inv * inv * inv;
    double sum = 0;
    for (int k = 0; k < sh.rows; ++k) {
      out[k + sh.row0] = w[k] * scale;
      sum += out[k + sh.row0];
    }
    if (sh.interp) out[0] = -sum;
  }

  template <int M>
  void batch_with(Batch_qr<M, 5, batch_lanes>& qr, int n, const Point_3d* const* const* p, int m, const Vec3* n0,
                  const double* ell, const Geometry_parameters& gp, Quadric_fit_result* r, bool* ok,
                  double* const* wD, double* const* wB, bool gauss) {
    constexpr int L = batch_lanes;
    const Shape sh(m, 6, gp);  // rows M, cols 5, skip 1
    // Lanes without a valid input (and the unused ones) get a copy of the
    // first valid lane's system; their results are dropped.
    bool live[L];
    int src = -1;
    double X[L][M];
    Frame fr[L];
    for (int l = 0; l < L; ++l) {
      live[l] = false;
      if (l >= n) continue;
      r[l] = Quadric_fit_result();
      ok[l] = false;
      if (!(ell[l] > 0)) continue;
      fr[l] = Frame(n0[l], ell[l]);
      fill_rows(p[l], m, fr[l], sh, [&](int i, int j, double a) { qr.at(l, i, j) = a; }, X[l]);
      live[l] = true;
      if (src < 0) src = l;
    }
    if (src < 0) return;
    for (int l = 0; l < L; ++l)
      if (!live[l]) {
        for (int i = 0; i < M; ++i) {
          for (int j = 0; j < 5; ++j) qr.at(l, i, j) = qr.at(src, i, j);
          X[l][i] = X[src][i];
        }
      }
    int rank[L];
    qr.compute(gp.rank_tolerance, rank);
    double hc[L][6];
    for (int l = 0; l < L; ++l)
      for (int j = 0; j < 6; ++j) hc[l][j] = 0;
    qr.solve(X, hc, 1);
    double gD[L][6], gB[L][6];
    bool need_w = false;
    for (int l = 0; l < n; ++l) {
      if (!live[l]) continue;
      r[l].rank = rank[l] + 1;
      if (r[l].rank < 6) continue;
      const int c = curvatures(hc[l], fr[l], 6, gauss, r[l], gD[l], gB[l]);
      const bool want_w = (wD && wD[l]) || (wB && wB[l]);
      if (c == failed) continue;
      if (c == mean_only) {
        ok[l] = !want_w;
        continue;
      }
      ok[l] = true;  // full
      need_w = need_w || want_w;
    }
    if (need_w)
      for (int which = 0; which < 2; ++which) {
        double* const* outs = which == 0 ? wD : wB;
        if (!outs) continue;
        double g[L][6];
        for (int l = 0; l < L; ++l)
          for (int j = 0; j < 6; ++j) g[l][j] = 0;
        for (int l = 0; l < n; ++l)
          if (ok[l] && outs[l])
            for (int j = 0; j < 5; ++j) g[l][j] = which == 0 ? gD[l][j + 1] : gB[l][j + 1];
        double w[L][M];
        qr.weights(g, w);
        for (int l = 0; l < n; ++l)
          if (ok[l] && outs[l]) scale_weights(w[l], fr[l], sh, which, outs[l]);
      }
  }

  Small_qr qr_;
  Batch_qr<6, 5, batch_lanes> b6_;
  Batch_qr<8, 5, batch_lanes> b8_;
  Batch_qr<10, 5, batch_lanes> b10_;
  Batch_qr<12, 5, batch_lanes> b12_;
  std::vector<double> X_, w_;
};

} // namespace internal
} // namespace hexflow

#endif
