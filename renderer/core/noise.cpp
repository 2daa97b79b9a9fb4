#include "renderer/core/noise.h"

#include <cmath>

#include "renderer/core/rng.h"

namespace facefarm {

namespace {

float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

// Pseudo-random unit-ish gradient of a lattice point: one of 12 cube-edge directions.
float lattice_dot(int x, int y, int z, std::uint32_t seed, float dx, float dy, float dz) {
  const std::uint64_t h = hash_values(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y),
                                      static_cast<std::uint32_t>(z), seed);
  switch (h % 12) {
    case 0: return dx + dy;
    case 1: return -dx + dy;
    case 2: return dx - dy;
    case 3: return -dx - dy;
    case 4: return dx + dz;
    case 5: return -dx + dz;
    case 6: return dx - dz;
    case 7: return -dx - dz;
    case 8: return dy + dz;
    case 9: return -dy + dz;
    case 10: return dy - dz;
    default: return -dy - dz;
  }
}

float lerp(float a, float b, float t) { return a + (b - a) * t; }

}  // namespace

float gradient_noise(const Vec3f& p, std::uint32_t seed) {
  const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
  const float dx = p.x - fx, dy = p.y - fy, dz = p.z - fz;
  const float u = fade(dx), v = fade(dy), w = fade(dz);
  auto g = [&](int i, int j, int k) { return lattice_dot(x + i, y + j, z + k, seed, dx - i, dy - j, dz - k); };
  const float x00 = lerp(g(0, 0, 0), g(1, 0, 0), u), x10 = lerp(g(0, 1, 0), g(1, 1, 0), u);
  const float x01 = lerp(g(0, 0, 1), g(1, 0, 1), u), x11 = lerp(g(0, 1, 1), g(1, 1, 1), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

float fractal_noise(const Vec3f& p, int octaves, float gain, std::uint32_t seed) {
  float sum = 0, amplitude = 1, norm = 0, frequency = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * gradient_noise(p * frequency, seed + static_cast<std::uint32_t>(o) * 131u);
    norm += amplitude;
    amplitude *= gain;
    frequency *= 2.0f;
  }
  return norm > 0 ? sum / norm : 0.0f;
}

}  // namespace facefarm
