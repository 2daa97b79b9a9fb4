#include "renderer/trace/skin_detail.h"

#include <algorithm>
#include <cmath>

#include "anim/rig/wrinkles.h"
#include "renderer/core/noise.h"

namespace facefarm {

namespace {
// The relief with the three noise layers' last lattice cells kept in `cells`.
float pore_height(const Vec3f& p, float scale_m, NoiseCell cells[3]) {
  const Vec3f q = p * (1.0f / scale_m);
  // Pores: narrow pits where a fine noise peaks; fine wrinkles and a coarse mottle.
  const float fine = gradient_noise(q * 2.3f, 101, &cells[0]);
  const float pit = std::max(0.0f, fine - 0.25f) * 1.8f;
  const float wrinkle = gradient_noise(Vec3f{q.x * 0.6f, q.y * 0.6f, q.z * 1.8f}, 103, &cells[1]);
  const float mottle = gradient_noise(q * 0.25f, 107, &cells[2]);
  return std::clamp(-pit + 0.35f * wrinkle + 0.25f * mottle, -1.0f, 1.0f);
}
}  // namespace

Vec3f perturb_normal_by_wrinkles(const Vec3f& ns, const Vec3f& p_face, const anim::WrinkleField& field,
                                 const float* activation) {
  // Central differences along two tangents, 0.2 mm apart (the finest line is 1 mm wide).
  const Frame frame(ns);
  const Vec3f t = frame.to_world(Vec3f{1, 0, 0}), b = frame.to_world(Vec3f{0, 1, 0});
  constexpr float e = 0.0002f;
  const Vec3 n{ns.x, ns.y, ns.z};
  const auto h = [&](const Vec3f& q) { return field.height(Vec3{q.x, q.y, q.z}, n, activation); };
  const double dt = (h(p_face + t * e) - h(p_face - t * e)) / (2 * e);
  const double db = (h(p_face + b * e) - h(p_face - b * e)) / (2 * e);
  if (dt == 0.0 && db == 0.0) return ns;
  return normalize(ns - (t * float(dt) + b * float(db)));
}

float pore_height(const Vec3f& p, float scale_m) {
  NoiseCell cells[3];
  return pore_height(p, scale_m, cells);
}

Vec3f perturb_normal(const Vec3f& ns, const Vec3f& p, float amplitude, float scale_m) {
  if (amplitude == 0.0f) return ns;
  // Central differences along two tangents, a tenth of the feature size apart (their
  // blur is part of the look: the pits' rims are kinks of the relief).
  const Frame frame(ns);
  const Vec3f t = frame.to_world(Vec3f{1, 0, 0}), b = frame.to_world(Vec3f{0, 1, 0});
  const float e = 0.1f * scale_m;
  // The wrinkle and mottle layers are 4–40 × wider than that step: linear across it, so
  // one evaluation with the exact gradient gives their four values. Only the fine layer
  // (and its pits) is evaluated at the four points, which mostly share a lattice cell.
  const float inv_scale = 1.0f / scale_m;
  const Vec3f q = p * inv_scale;
  Vec3f g_wrinkle, g_mottle;
  const float wrinkle = gradient_noise_with_gradient(Vec3f{q.x * 0.6f, q.y * 0.6f, q.z * 1.8f}, 103, &g_wrinkle);
  const float mottle = gradient_noise_with_gradient(q * 0.25f, 107, &g_mottle);
  const float smooth = 0.35f * wrinkle + 0.25f * mottle;
  const Vec3f g_smooth =
      (g_wrinkle * Vec3f{0.35f * 0.6f, 0.35f * 0.6f, 0.35f * 1.8f} + g_mottle * (0.25f * 0.25f)) * (inv_scale * e);
  NoiseCell cell;
  const auto height = [&](const Vec3f& x, float smooth_change) {
    const float fine = gradient_noise(x * inv_scale * 2.3f, 101, &cell);
    const float pit = std::max(0.0f, fine - 0.25f) * 1.8f;
    return std::clamp(-pit + smooth + smooth_change, -1.0f, 1.0f);
  };
  const float st = dot(g_smooth, t), sb = dot(g_smooth, b);
  const float dt = (height(p + t * e, st) - height(p - t * e, -st)) / (2 * e);
  const float db = (height(p + b * e, sb) - height(p - b * e, -sb)) / (2 * e);
  return normalize(ns - (t * dt + b * db) * (amplitude * scale_m));
}

}  // namespace facefarm
