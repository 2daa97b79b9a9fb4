#pragma once
// Smooth procedural noise for surface detail made by code (iris fibres, sclera veins,
// skin pores): gradient (Perlin-style) noise on the integer lattice with a quintic fade,
// hashed from the lattice point alone, so a pattern is a pure function of position.
#include "renderer/core/math.h"

namespace facefarm {

// Gradient noise at p (lattice units), in about [-1, 1], zero at every lattice point.
float gradient_noise(const Vec3f& p, std::uint32_t seed = 0);

// Sum of `octaves` noises, each at twice the frequency and `gain` times the amplitude of
// the previous; normalised by the amplitude sum (about [-1, 1]).
float fractal_noise(const Vec3f& p, int octaves, float gain = 0.5f, std::uint32_t seed = 0);

}  // namespace facefarm
