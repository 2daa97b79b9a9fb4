#pragma once
// Smooth procedural noise for surface detail made by code (iris fibres, sclera veins,
// skin pores): gradient (Perlin-style) noise on the integer lattice with a quintic fade,
// hashed from the lattice point alone, so a pattern is a pure function of position.
#include <cstdint>

#include "renderer/core/math.h"

namespace facefarm {

// Gradient noise at p (lattice units), in about [-1, 1], zero at every lattice point.
float gradient_noise(const Vec3f& p, std::uint32_t seed = 0);

// The hashed gradients of one lattice cell, kept between calls: evaluations close
// together (a central difference) reuse them instead of hashing the corners again.
struct NoiseCell {
  int x = 0, y = 0, z = 0;
  std::uint32_t seed = 0;
  bool valid = false;
  std::uint8_t gradient[8] = {};  // corner (i, j, k) at 4i + 2j + k: one of 12 directions
  void fill(int cx, int cy, int cz, std::uint32_t cell_seed);
};
// gradient_noise(p, seed), bit for bit, with `cell` as the cache of the last cell used.
float gradient_noise(const Vec3f& p, std::uint32_t seed, NoiseCell* cell);
// gradient_noise(p, seed) (to float rounding) and its exact gradient ∂n/∂p (per lattice
// unit) in *gradient, from one cell: a bump map's slope without finite differences.
float gradient_noise_with_gradient(const Vec3f& p, std::uint32_t seed, Vec3f* gradient);

// Sum of `octaves` noises, each at twice the frequency and `gain` times the amplitude of
// the previous; normalised by the amplitude sum (about [-1, 1]).
float fractal_noise(const Vec3f& p, int octaves, float gain = 0.5f, std::uint32_t seed = 0);

}  // namespace facefarm
