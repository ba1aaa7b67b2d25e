#ifndef HEXFLOW_INTERNAL_QUADRIC_FIT_H
#define HEXFLOW_INTERNAL_QUADRIC_FIT_H

/// \file internal/Quadric_fit.h
/// The local quadric fit of Sec. 4.4 (see discrete_geometry.h for the
/// mathematics). Includes Eigen: only the fairing module's .cpp files
/// include this header.
///
/// The system is solved in scaled coordinates (lengths divided by a local
/// scale `ell`), so that its conditioning and its rank test do not depend on
/// the size of the mesh; results are scaled back. Up to `max_fixed_rows`
/// points the matrices live on the stack (no allocation per fit); larger
/// rings (2-ring fallbacks at high valence) use dynamic matrices.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/discrete_geometry.h>
#include <hexflow/fairing_parameters.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>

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

class Quadric_fitter {
public:
  static constexpr int max_fixed_rows = 40;

  /// Fits `m` points `p[0..m)` (p[0] is the vertex) around `p[0]` with the
  /// normal guess `n0` (unit) and length scale `ell` > 0. With `basis` = 6
  /// the quadric, with 3 the plane {1, u, v}. Returns false when the system
  /// is rank deficient (`result.rank` < basis). On success with the quadric,
  /// `wD` and `wB` (each of size m, or null) receive the weights w^D and
  /// w^B in physical units (1 / length^2 and 1 / length^3).
  bool fit(const Point_3d* const* p, int m, const Vec3& n0, double ell, int basis,
           const Geometry_parameters& gp, Quadric_fit_result& result, double* wD, double* wB) {
    result = Quadric_fit_result();
    if (m < basis || !(ell > 0)) return false;
    // Tangent frame of the guess.
    Vec3 a = Vec3::Zero();
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::fabs(n0[i]) < std::fabs(n0[k])) k = i;
    a[k] = 1;
    Vec3 e1 = a - a.dot(n0) * n0;
    e1.normalize();
    const Vec3 e2 = n0.cross(e1);
    if (m <= max_fixed_rows)
      return fit_impl(fixed_, p, m, n0, e1, e2, ell, basis, gp, result, wD, wB);
    return fit_impl(dynamic_, p, m, n0, e1, e2, ell, basis, gp, result, wD, wB);
  }

private:
  template <int MaxRows>
  struct Work {
    using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxRows, 6>;
    using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, MaxRows, 3>;
    using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, MaxRows, 1>;
    Matrix B;
    Rhs X;
    Column w;
    Eigen::ColPivHouseholderQR<Matrix> qr;
  };

  template <class W>
  static bool fit_impl(W& work, const Point_3d* const* p, int m, const Vec3& n0, const Vec3& e1, const Vec3& e2,
                       double ell, int basis, const Geometry_parameters& gp, Quadric_fit_result& r, double* wD,
                       double* wB) {
    // Interpolating fit: the quadric passes through x_i, the constant term
    // is dropped and only the ring rows are fitted; else the paper's plain
    // least squares over all m points with the basis {1, u, v, ...}.
    const bool interp = gp.interpolate_vertex;
    const int skip = interp ? 1 : 0;             // basis functions dropped (the constant)
    const int cols = basis - skip;               // unknowns
    const int row0 = interp ? 1 : 0;             // first fitted point
    const int rows = m - row0;
    if (rows < cols) return false;
    auto& B = work.B;
    auto& X = work.X;
    B.resize(rows, cols);
    X.resize(rows, 3);
    const Vec3 x0 = to_vec(*p[0]);
    const double inv = 1.0 / ell;
    for (int k = row0; k < m; ++k) {
      const Vec3 d = (to_vec(*p[k]) - x0) * inv;
      const double u = d.dot(e1), v = d.dot(e2);
      const double all[6] = {1, u, v, 0.5 * u * u, u * v, 0.5 * v * v};
      for (int j = 0; j < cols; ++j) B(k - row0, j) = all[j + skip];
      X.row(k - row0) = d.transpose();
    }

    // c.row(l) = coefficient of basis function l (c.row(0) = 0 when interpolating).
    Eigen::Matrix<double, 6, 3> c = Eigen::Matrix<double, 6, 3>::Zero();
    const bool use_qr = gp.fit_method == Quadric_fit_method::qr;
    Eigen::LDLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> ldlt;
    if (use_qr) {
      work.qr.setThreshold(gp.rank_tolerance);
      work.qr.compute(B);
      r.rank = static_cast<int>(work.qr.rank()) + skip;
      if (r.rank < basis) return false;
      c.middleRows(skip, cols) = work.qr.solve(X);
    } else {
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> M = B.transpose() * B;
      ldlt.compute(M);
      const auto D = ldlt.vectorD();
      const double dmax = D.cwiseAbs().maxCoeff();
      int rank = 0;
      for (int i = 0; i < cols; ++i) rank += D[i] > gp.rank_tolerance * gp.rank_tolerance * dmax;
      r.rank = rank + skip;
      if (r.rank < basis || ldlt.info() != Eigen::Success) return false;
      c.middleRows(skip, cols) = ldlt.solve(B.transpose() * X);
    }

    const Vec3 xu = c.row(1).transpose(), xv = c.row(2).transpose();
    Vec3 n = xu.cross(xv);
    const double nn = n.norm();
    if (!(nn > 0) || !std::isfinite(nn)) return false;
    n /= nn;
    if (n.dot(n0) < 0) n = -n;
    r.normal = n;
    if (basis < 6) {
      r.kind = Fit_kind::planar;
      if (wD) for (int k = 0; k < m; ++k) wD[k] = 0;
      if (wB) for (int k = 0; k < m; ++k) wB[k] = 0;
      return true;
    }
    const Vec3 xuu = c.row(3).transpose(), xuv = c.row(4).transpose(), xvv = c.row(5).transpose();
    const double g11 = xu.dot(xu), g12 = xu.dot(xv), g22 = xv.dot(xv);
    const double g = g11 * g22 - g12 * g12;
    if (!(g > 0)) return false;
    const double b11 = xuu.dot(n), b12 = xuv.dot(n), b22 = xvv.dot(n);
    const double g111 = xu.dot(xuu), g112 = xu.dot(xuv), g122 = xu.dot(xvv);
    const double g211 = xv.dot(xuu), g212 = xv.dot(xuv), g222 = xv.dot(xvv);
    const double gg = g * g;
    // The paper's coefficients (Sec. 4.4), g^D and g^B, per basis function.
    double gD[6], gB[6];
    gD[0] = gB[0] = 0;
    gD[1] = -(g11 * (g22 * g122 - g12 * g222) + 2 * g12 * (g12 * g212 - g22 * g112) +
              g22 * (g22 * g111 - g12 * g211)) / gg;
    gD[2] = -(g11 * (g11 * g222 - g12 * g122) + 2 * g12 * (g12 * g112 - g11 * g212) +
              g22 * (g11 * g211 - g12 * g111)) / gg;
    gD[3] = g22 / g;
    gD[4] = -2 * g12 / g;
    gD[5] = g11 / g;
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

    // Weights of the fitted rows: w = (B^+)^T g. With B P = Q R:
    // (B^+)^T = Q1 R^-T P^T; with the normal equations: w = B M^-1 g. When
    // interpolating, the vertex's own weight is minus the sum of the others
    // (the Laplacian of a constant vanishes).
    // Physical units: w^D ~ 1/length^2 (g^D is dimensionless in its second
    // derivative terms), w^B ~ 1/length^3 (b carries one more 1/length).
    for (int which = 0; which < 2; ++which) {
      double* out = which == 0 ? wD : wB;
      const double s2 = which == 0 ? inv * inv : inv * inv * inv;
      if (!out) continue;
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> gvec(cols);
      for (int j = 0; j < cols; ++j) gvec[j] = which == 0 ? gD[j + skip] : gB[j + skip];
      auto& w = work.w;
      if (use_qr) {
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> y = work.qr.colsPermutation().transpose() * gvec;
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> z =
            work.qr.matrixQR().topLeftCorner(cols, cols).template triangularView<Eigen::Upper>().transpose().solve(y);
        w.setZero(rows);
        w.head(cols) = z;
        w = work.qr.householderQ() * w;
      } else {
        w = B * ldlt.solve(gvec);
      }
      double sum = 0;
      for (int k = 0; k < rows; ++k) {
        out[k + row0] = w[k] * s2;
        sum += out[k + row0];
      }
      if (interp) out[0] = -sum;
    }
    return true;
  }

  Work<max_fixed_rows> fixed_;
  Work<Eigen::Dynamic> dynamic_;
};

} // namespace internal
} // namespace hexflow

#endif
