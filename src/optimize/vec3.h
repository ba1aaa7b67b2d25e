// Small vector algebra on Point_3d for the optimisation module (private to src/optimize).
#ifndef HEXFLOW_SRC_OPTIMIZE_VEC3_H
#define HEXFLOW_SRC_OPTIMIZE_VEC3_H

#include <hexflow/Hex_mesh_data.h>

#include <cmath>

namespace hexflow {
namespace opt {

inline Point_3d operator-(const Point_3d& a, const Point_3d& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
inline Point_3d operator+(const Point_3d& a, const Point_3d& b) { return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}}; }
inline Point_3d operator*(double s, const Point_3d& a) { return {{s * a[0], s * a[1], s * a[2]}}; }
inline Point_3d& operator+=(Point_3d& a, const Point_3d& b) {
  a[0] += b[0]; a[1] += b[1]; a[2] += b[2];
  return a;
}
inline double dot(const Point_3d& a, const Point_3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Point_3d cross(const Point_3d& a, const Point_3d& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
inline double norm(const Point_3d& a) { return std::sqrt(dot(a, a)); }
inline double distance(const Point_3d& a, const Point_3d& b) { return norm(a - b); }
inline bool finite(const Point_3d& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }
/// a / |a|, or zero.
inline Point_3d normalized(const Point_3d& a) {
  const double n = norm(a);
  return n > 0 ? (1.0 / n) * a : Point_3d{{0, 0, 0}};
}

} // namespace opt
} // namespace hexflow

#endif
