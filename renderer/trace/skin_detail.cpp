#include "renderer/trace/skin_detail.h"

#include <algorithm>
#include <cmath>

#include "anim/rig/wrinkles.h"
#include "renderer/core/noise.h"

namespace facefarm {

namespace {
// The relief's three noise layers, one definition for the height and for the bump's
// gradient: pores (narrow pits where a fine noise peaks), fine wrinkles stretched along
// the face's z, and a coarse mottle. Frequencies per feature size, weights of the height.
struct PoreLayers {
  static constexpr float kFineFrequency = 2.3f, kPitFloor = 0.25f, kPitGain = 1.8f;
  static constexpr float kWrinkleAcross = 0.6f, kWrinkleAlong = 1.8f, kWrinkleWeight = 0.35f;
  static constexpr float kMottleFrequency = 0.25f, kMottleWeight = 0.25f;
  static constexpr std::uint32_t kFineSeed = 101, kWrinkleSeed = 103, kMottleSeed = 107;
  static float pit(float fine) { return std::max(0.0f, fine - kPitFloor) * kPitGain; }
  static Vec3f wrinkle_point(const Vec3f& q) { return Vec3f{q.x * kWrinkleAcross, q.y * kWrinkleAcross, q.z * kWrinkleAlong}; }
};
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
  using L = PoreLayers;
  const Vec3f q = p * (1.0f / scale_m);
  const float pit = L::pit(gradient_noise(q * L::kFineFrequency, L::kFineSeed));
  const float wrinkle = gradient_noise(L::wrinkle_point(q), L::kWrinkleSeed);
  const float mottle = gradient_noise(q * L::kMottleFrequency, L::kMottleSeed);
  return std::clamp(-pit + L::kWrinkleWeight * wrinkle + L::kMottleWeight * mottle, -1.0f, 1.0f);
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
  using L = PoreLayers;
  const float inv_scale = 1.0f / scale_m;
  const Vec3f q = p * inv_scale;
  Vec3f g_wrinkle, g_mottle;
  const float wrinkle = gradient_noise_with_gradient(L::wrinkle_point(q), L::kWrinkleSeed, &g_wrinkle);
  const float mottle = gradient_noise_with_gradient(q * L::kMottleFrequency, L::kMottleSeed, &g_mottle);
  const float smooth = L::kWrinkleWeight * wrinkle + L::kMottleWeight * mottle;
  const Vec3f g_smooth = (g_wrinkle * Vec3f{L::kWrinkleWeight * L::kWrinkleAcross, L::kWrinkleWeight * L::kWrinkleAcross,
                                            L::kWrinkleWeight * L::kWrinkleAlong} +
                          g_mottle * (L::kMottleWeight * L::kMottleFrequency)) *
                         (inv_scale * e);
  NoiseCell cell;
  const auto height = [&](const Vec3f& x, float smooth_change) {
    const float pit = L::pit(gradient_noise(x * inv_scale * L::kFineFrequency, L::kFineSeed, &cell));
    return std::clamp(-pit + smooth + smooth_change, -1.0f, 1.0f);
  };
  const float st = dot(g_smooth, t), sb = dot(g_smooth, b);
  const float dt = (height(p + t * e, st) - height(p - t * e, -st)) / (2 * e);
  const float db = (height(p + b * e, sb) - height(p - b * e, -sb)) / (2 * e);
  return normalize(ns - (t * dt + b * db) * (amplitude * scale_m));
}

}  // namespace facefarm
