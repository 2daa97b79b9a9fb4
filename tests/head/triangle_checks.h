#pragma once
// Triangle tests shared by the head's mesh checks (garment, ears).
#include <cmath>

#include "anim/core/vec3.h"

namespace facefarm::anim::test {

// Segment [p, q] against triangle (a, b, c), strictly inside both (Möller-Trumbore).
inline bool segment_hits_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 d = q - p, e1 = b - a, e2 = c - a;
  const Vec3 h = cross(d, e2);
  const double det = dot(e1, h);
  if (std::abs(det) < 1e-22) return false;
  const Vec3 s = p - a;
  const double u = dot(s, h) / det;
  if (u <= 1e-9 || u >= 1 - 1e-9) return false;
  const Vec3 qv = cross(s, e1);
  const double v = dot(d, qv) / det;
  if (v <= 1e-9 || u + v >= 1 - 1e-9) return false;
  const double t = dot(e2, qv) / det;
  return t > 1e-9 && t < 1 - 1e-9;
}

}  // namespace facefarm::anim::test
