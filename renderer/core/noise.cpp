#include "renderer/core/noise.h"

#include <cmath>

#include "renderer/core/rng.h"

namespace facefarm {

namespace {

float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

// The dot product of lattice gradient `g` (one of the 12 cube-edge directions
// ±x±y, ±x±z, ±y±z) with the offset (dx, dy, dz) from its lattice point, without a
// branch on g (a random gradient would mispredict one per corner): the first axis is x
// for g < 8, else y; the second y for g < 4, else z; bit 0 negates the first term,
// bit 1 the second (dx - dy is dx + (-dy) exactly).
float gradient_dot(unsigned g, float dx, float dy, float dz) {
  const float d[3] = {dx, dy, dz};
  const float first = d[g >= 8], second = d[1 + (g >= 4)];
  return ((g & 1) ? -first : first) + ((g & 2) ? -second : second);
}

float lerp(float a, float b, float t) { return a + (b - a) * t; }

}  // namespace

void NoiseCell::fill(int cx, int cy, int cz, std::uint32_t cell_seed) {
  // hash_values(x, y, z, seed) of the 8 corners, sharing the hashes of common prefixes
  // ((x), (x, y), (x, y, z)): 22 mixes instead of 32, the same values.
  for (int i = 0; i < 2; ++i) {
    const std::uint64_t hx = hash_values(static_cast<std::uint32_t>(cx + i));
    for (int j = 0; j < 2; ++j) {
      const std::uint64_t hxy = hash_combine(hx, static_cast<std::uint32_t>(cy + j));
      for (int k = 0; k < 2; ++k) {
        const std::uint64_t h = hash_combine(hash_combine(hxy, static_cast<std::uint32_t>(cz + k)), cell_seed);
        gradient[4 * i + 2 * j + k] = static_cast<std::uint8_t>(h % 12);
      }
    }
  }
  x = cx;
  y = cy;
  z = cz;
  seed = cell_seed;
  valid = true;
}

float gradient_noise(const Vec3f& p, std::uint32_t seed, NoiseCell* cell) {
  const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
  if (!cell->valid || cell->x != x || cell->y != y || cell->z != z || cell->seed != seed) cell->fill(x, y, z, seed);
  const float dx = p.x - fx, dy = p.y - fy, dz = p.z - fz;
  const float u = fade(dx), v = fade(dy), w = fade(dz);
  auto g = [&](int i, int j, int k) { return gradient_dot(cell->gradient[4 * i + 2 * j + k], dx - i, dy - j, dz - k); };
  const float x00 = lerp(g(0, 0, 0), g(1, 0, 0), u), x10 = lerp(g(0, 1, 0), g(1, 1, 0), u);
  const float x01 = lerp(g(0, 0, 1), g(1, 0, 1), u), x11 = lerp(g(0, 1, 1), g(1, 1, 1), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

float gradient_noise(const Vec3f& p, std::uint32_t seed) {
  NoiseCell cell;
  return gradient_noise(p, seed, &cell);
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
