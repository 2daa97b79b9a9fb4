#include "renderer/trace/skin_detail.h"

#include <algorithm>
#include <cmath>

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

float pore_height(const Vec3f& p, float scale_m) {
  NoiseCell cells[3];
  return pore_height(p, scale_m, cells);
}

Vec3f perturb_normal(const Vec3f& ns, const Vec3f& p, float amplitude, float scale_m) {
  if (amplitude == 0.0f) return ns;
  // Central differences along two tangents, a tenth of the feature size apart.
  const Frame frame(ns);
  const Vec3f t = frame.to_world(Vec3f{1, 0, 0}), b = frame.to_world(Vec3f{0, 1, 0});
  const float e = 0.1f * scale_m;
  // The four points mostly share their lattice cells: their gradients are hashed once.
  NoiseCell cells[3];
  const float dt = (pore_height(p + t * e, scale_m, cells) - pore_height(p - t * e, scale_m, cells)) / (2 * e);
  const float db = (pore_height(p + b * e, scale_m, cells) - pore_height(p - b * e, scale_m, cells)) / (2 * e);
  const Vec3f n = ns - (t * dt + b * db) * (amplitude * scale_m);
  return normalize(n);
}

}  // namespace facefarm
