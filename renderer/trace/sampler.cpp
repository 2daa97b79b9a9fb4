#include "renderer/trace/sampler.h"

#include "renderer/core/rng.h"

namespace facefarm {

namespace {
std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}
}  // namespace

std::uint32_t sobol_dim0(std::uint32_t index) { return reverse_bits(index); }

std::uint32_t sobol_dim1(std::uint32_t index) {
  // Direction numbers of Sobol dimension 2 (primitive polynomial x + 1): v_0 = 1/2,
  // v_k = v_{k-1} ^ (v_{k-1} >> 1), i.e. the Pascal matrix mod 2.
  std::uint32_t result = 0, v = 0x80000000u;
  for (; index; index >>= 1, v ^= v >> 1)
    if (index & 1) result ^= v;
  return result;
}

std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  // In bit-reversed order, "each bit is flipped by a hash of the bits above it" becomes
  // "of the bits below it", which multiplication-based hashes provide.
  x = reverse_bits(x);
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return reverse_bits(x);
}

std::uint32_t permutation_element(std::uint32_t i, std::uint32_t n, std::uint32_t seed) {
  if (n <= 1) return 0;
  std::uint32_t mask = n - 1;
  mask |= mask >> 1; mask |= mask >> 2; mask |= mask >> 4; mask |= mask >> 8; mask |= mask >> 16;
  // Each step is a bijection on [0, mask]; walking the cycle until the value lands in
  // [0, n) keeps it a bijection on [0, n).
  do {
    i ^= seed;
    i *= 0xe170893du;
    i ^= seed >> 16;
    i ^= (i & mask) >> 4;
    i ^= seed >> 8;
    i *= 0x0929eb3fu;
    i ^= seed >> 23;
    i ^= (i & mask) >> 1;
    i *= 1u | seed >> 27;
    i *= 0x6935fa69u;
    i ^= (i & mask) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & mask) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & mask) >> 2;
    i *= 0xc860a3dfu;
    i &= mask;
    i ^= i >> 5;
  } while (i >= n);
  return (i + seed) % n;
}

PixelSampler::PixelSampler(std::uint64_t seed, int frame, int px, int py, int sample_index, int spp)
    : pixel_key_(hash_values(seed, static_cast<std::uint32_t>(frame), static_cast<std::uint32_t>(px),
                             static_cast<std::uint32_t>(py))),
      sample_index_(static_cast<std::uint32_t>(sample_index)),
      spp_(static_cast<std::uint32_t>(spp)) {}

float PixelSampler::get_1d() {
  const std::uint64_t h = hash_combine(pixel_key_, static_cast<std::uint64_t>(dimension_++));
  const std::uint32_t index = permutation_element(sample_index_, spp_, static_cast<std::uint32_t>(h));
  return u32_to_unit_float(owen_scramble(sobol_dim0(index), static_cast<std::uint32_t>(h >> 32)));
}

Point2f PixelSampler::get_2d() {
  const std::uint64_t h = hash_combine(pixel_key_, static_cast<std::uint64_t>(dimension_));
  dimension_ += 2;
  const std::uint32_t index = permutation_element(sample_index_, spp_, static_cast<std::uint32_t>(h));
  const std::uint64_t h2 = mix64(h);
  return {u32_to_unit_float(owen_scramble(sobol_dim0(index), static_cast<std::uint32_t>(h >> 32))),
          u32_to_unit_float(owen_scramble(sobol_dim1(index), static_cast<std::uint32_t>(h2 >> 32)))};
}

}  // namespace facefarm
