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

// d fade / dt.
float fade_derivative(float t) { return 30.0f * t * t * (t * (t - 2.0f) + 1.0f); }

// Gradient direction g as a vector (gradient_dot(g, d) == dot(kGradientVector[g], d)).
constexpr Vec3f kGradientVector[12] = {{1, 1, 0},  {-1, 1, 0},  {1, -1, 0},  {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
                                       {1, 0, -1}, {-1, 0, -1}, {0, 1, 1},  {0, -1, 1},  {0, 1, -1}, {0, -1, -1}};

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

float gradient_noise_with_gradient(const Vec3f& p, std::uint32_t seed, Vec3f* gradient) {
  const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  NoiseCell cell;
  cell.fill(static_cast<int>(fx), static_cast<int>(fy), static_cast<int>(fz), seed);
  const float dx = p.x - fx, dy = p.y - fy, dz = p.z - fz;
  const float u = fade(dx), v = fade(dy), w = fade(dz);
  // The trilinear blend written as a polynomial in (u, v, w) of the eight corner values;
  // its gradient is the same blend of the corner gradients plus the fades' derivatives
  // times the polynomial's partial derivatives (Quilez's form of Perlin noise).
  Vec3f gv[8];
  float c[8];
  for (int i = 0; i < 8; ++i) {
    gv[i] = kGradientVector[cell.gradient[i]];
    c[i] = dot(gv[i], Vec3f{dx - float(i >> 2), dy - float((i >> 1) & 1), dz - float(i & 1)});
  }
  // Corner index 4i + 2j + k: c[0] (0,0,0), c[4] (1,0,0), c[2] (0,1,0), c[1] (0,0,1)...
  const float k0 = c[0], k1 = c[4] - c[0], k2 = c[2] - c[0], k3 = c[1] - c[0];
  const float k4 = c[0] - c[4] - c[2] + c[6], k5 = c[0] - c[2] - c[1] + c[3], k6 = c[0] - c[4] - c[1] + c[5];
  const float k7 = -c[0] + c[4] + c[2] - c[6] + c[1] - c[5] - c[3] + c[7];
  const Vec3f g0 = gv[0], g1 = gv[4] - gv[0], g2 = gv[2] - gv[0], g3 = gv[1] - gv[0];
  const Vec3f g4 = gv[0] - gv[4] - gv[2] + gv[6], g5 = gv[0] - gv[2] - gv[1] + gv[3], g6 = gv[0] - gv[4] - gv[1] + gv[5];
  const Vec3f g7 = gv[4] + gv[2] - gv[6] + gv[1] - gv[5] - gv[3] + gv[7] - gv[0];
  *gradient = g0 + g1 * u + g2 * v + g3 * w + g4 * (u * v) + g5 * (v * w) + g6 * (w * u) + g7 * (u * v * w) +
              Vec3f{fade_derivative(dx) * (k1 + k4 * v + k6 * w + k7 * v * w),
                    fade_derivative(dy) * (k2 + k5 * w + k4 * u + k7 * w * u),
                    fade_derivative(dz) * (k3 + k6 * u + k5 * v + k7 * u * v)};
  return k0 + k1 * u + k2 * v + k3 * w + k4 * u * v + k5 * v * w + k6 * w * u + k7 * u * v * w;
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
