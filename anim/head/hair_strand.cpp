#include "anim/head/hair_strand.h"

#include <algorithm>
#include <cmath>

#include "anim/core/geometry.h"

namespace facefarm::anim::hair {

SkinGrid::SkinGrid(const FrameMesh& skin) : skin_(skin) {
  for (std::uint32_t t = 0; t < skin.triangle_count(); ++t) {
    if (skin.parts[t] != SurfacePart::Skin) continue;
    Vec3 lo = vertex(skin, skin.triangles[3 * t]), hi = lo;
    for (int k = 1; k < 3; ++k) {
      const Vec3 p = vertex(skin, skin.triangles[3 * t + k]);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    const int c0[3] = {cell(lo.x), cell(lo.y), cell(lo.z)}, c1[3] = {cell(hi.x), cell(hi.y), cell(hi.z)};
    for (int d = 0; d < 3; ++d) {
      lo_[d] = cells_.empty() ? c0[d] : std::min(lo_[d], c0[d]);
      hi_[d] = cells_.empty() ? c1[d] : std::max(hi_[d], c1[d]);
    }
    for (int i = c0[0]; i <= c1[0]; ++i)
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int k = c0[2]; k <= c1[2]; ++k) cells_[key(i, j, k)].push_back(t);
  }
}

int SkinGrid::cell(double x) { return static_cast<int>(std::floor(x / kCell)); }

std::int64_t SkinGrid::key(int i, int j, int k) {
  return (static_cast<std::int64_t>(i + 4096) << 40) | (static_cast<std::int64_t>(j + 4096) << 20) | (k + 4096);
}

SkinPoint SkinGrid::nearest(const Vec3& p) const {
  SkinPoint best;
  if (cells_.empty()) return best;
  const int c[3] = {cell(p.x), cell(p.y), cell(p.z)};
  // Every point within r cells of p lies in the block of cells c ± r, so a nearest point
  // at most r·kCell away is final; otherwise widen. Each pass visits only the new shell of
  // the block, clipped to the occupied cells, so a far query costs rings, not volumes.
  auto visit = [&](int i, int j, int k) {
    const auto it = cells_.find(key(i, j, k));
    if (it == cells_.end()) return;
    for (std::uint32_t t : it->second) {
      const Vec3 a = vertex(skin_, skin_.triangles[3 * t]), b = vertex(skin_, skin_.triangles[3 * t + 1]),
                 d = vertex(skin_, skin_.triangles[3 * t + 2]);
      const Vec3 w = closest_point_barycentric(p, a, b, d);
      const Vec3 x = a * w.x + b * w.y + d * w.z;
      const double dist = length(x - p);
      if (dist < best.distance || (dist == best.distance && t < best.triangle)) best = {t, w, x, dist};
    }
  };
  for (int r = 1;; ++r) {
    const int i0 = std::max(c[0] - r, lo_[0]), i1 = std::min(c[0] + r, hi_[0]);
    const int j0 = std::max(c[1] - r, lo_[1]), j1 = std::min(c[1] + r, hi_[1]);
    const int k0 = std::max(c[2] - r, lo_[2]), k1 = std::min(c[2] + r, hi_[2]);
    // The first pass is the whole 3×3×3 block; later ones its faces: full k rows where i or
    // j is on the shell, else only the two k ends.
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        if (r == 1 || std::abs(i - c[0]) == r || std::abs(j - c[1]) == r) {
          for (int k = k0; k <= k1; ++k) visit(i, j, k);
        } else {
          if (c[2] - r >= lo_[2]) visit(i, j, c[2] - r);
          if (c[2] + r <= hi_[2]) visit(i, j, c[2] + r);
        }
      }
    if (best.distance <= r * kCell) return best;
    // Past every occupied cell: nothing nearer can come.
    if (c[0] - r < lo_[0] && c[0] + r > hi_[0] && c[1] - r < lo_[1] && c[1] + r > hi_[1] && c[2] - r < lo_[2] &&
        c[2] + r > hi_[2])
      return best;
  }
}

Vec3 SkinGrid::normal_at(const SkinPoint& s) const {
  const std::uint32_t* v = &skin_.triangles[3 * s.triangle];
  return normalize(vertex_normal(skin_, v[0]) * s.weights.x + vertex_normal(skin_, v[1]) * s.weights.y +
                   vertex_normal(skin_, v[2]) * s.weights.z);
}

SurfaceFrame frame_at(const FrameMesh& m, std::uint32_t tri, double w1, double w2, double ea, double eb) {
  const std::uint32_t i0 = m.triangles[3 * tri], i1 = m.triangles[3 * tri + 1], i2 = m.triangles[3 * tri + 2];
  const Vec3 p0 = vertex(m, i0), p1 = vertex(m, i1), p2 = vertex(m, i2);
  const double w0 = 1 - w1 - w2;
  SurfaceFrame f;
  f.p = p0 * w0 + p1 * w1 + p2 * w2;
  f.n = normalize(vertex_normal(m, i0) * w0 + vertex_normal(m, i1) * w1 + vertex_normal(m, i2) * w2);
  const Vec3 along = (p1 - p0) * ea + (p2 - p0) * eb;
  f.t = normalize(along - f.n * dot(along, f.n));
  f.b = cross(f.n, f.t);
  return f;
}

HairGroom::Strand strand_on_triangle(const FrameMesh& skin, std::uint32_t tri, double w1, double w2,
                                     const Vec3& direction, const Vec3 offsets[3], double root_radius,
                                     double tip_scale, SurfacePart part) {
  HairGroom::Strand s;
  s.part = part;
  s.triangle = tri;
  s.w1 = w1;
  s.w2 = w2;
  const std::uint32_t i0 = skin.triangles[3 * tri], i1 = skin.triangles[3 * tri + 1], i2 = skin.triangles[3 * tri + 2];
  const Vec3 e1 = vertex(skin, i1) - vertex(skin, i0), e2 = vertex(skin, i2) - vertex(skin, i0);
  // The tangent in the edge basis: least squares of a·e1 + b·e2 = direction.
  const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
  const double r1 = dot(direction, e1), r2 = dot(direction, e2);
  const double det = g11 * g22 - g12 * g12;
  s.edge_a = det != 0 ? (r1 * g22 - r2 * g12) / det : 1;
  s.edge_b = det != 0 ? (r2 * g11 - r1 * g12) / det : 0;
  const SurfaceFrame f = frame_at(skin, tri, w1, w2, s.edge_a, s.edge_b);
  for (int k = 0; k < 3; ++k) s.local[k] = {dot(offsets[k], f.t), dot(offsets[k], f.b), dot(offsets[k], f.n)};
  for (int k = 0; k < 4; ++k) s.radius[k] = static_cast<float>(root_radius * (1 - (1 - tip_scale) * k / 3.0));
  return s;
}

}  // namespace facefarm::anim::hair
