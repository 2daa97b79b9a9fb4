#include "anim/core/geometry.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace facefarm {

Vec3 closest_point_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return {1 - t, t, 0};
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return {1 - t, 0, t};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - t, t};
  }
  const double denom = va + vb + vc;
  if (denom <= 0) return {1, 0, 0};  // degenerate triangle
  return {1 - (vb + vc) / denom, vb / denom, vc / denom};
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 w = closest_point_barycentric(p, a, b, c);
  return length(p - (a * w.x + b * w.y + c * w.z));
}

// Least-squares sphere through points: |p|^2 = 2 c.p + k, solved by normal equations.
Vec3 fit_sphere_centre(const std::vector<Vec3>& pts) {
  double A[4][4] = {}, rhs[4] = {};
  for (const Vec3& p : pts) {
    const double row[4] = {2 * p.x, 2 * p.y, 2 * p.z, 1};
    const double y = dot(p, p);
    for (int i = 0; i < 4; ++i) {
      rhs[i] += row[i] * y;
      for (int j = 0; j < 4; ++j) A[i][j] += row[i] * row[j];
    }
  }
  // Gaussian elimination with partial pivoting (4x4).
  int perm[4] = {0, 1, 2, 3};
  for (int c = 0; c < 4; ++c) {
    int best = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(A[r][c]) > std::abs(A[best][c])) best = r;
    std::swap(A[c], A[best]);
    std::swap(rhs[c], rhs[best]);
    std::swap(perm[c], perm[best]);
    if (std::abs(A[c][c]) < 1e-30) {
      Vec3 mean;
      for (const Vec3& p : pts) mean += p;
      return mean / std::max<std::size_t>(1, pts.size());
    }
    for (int r = c + 1; r < 4; ++r) {
      const double f = A[r][c] / A[c][c];
      for (int k = c; k < 4; ++k) A[r][k] -= f * A[c][k];
      rhs[r] -= f * rhs[c];
    }
  }
  double x[4];
  for (int r = 3; r >= 0; --r) {
    double s = rhs[r];
    for (int k = r + 1; k < 4; ++k) s -= A[r][k] * x[k];
    x[r] = s / A[r][r];
  }
  return {x[0], x[1], x[2]};
}

}  // namespace facefarm
