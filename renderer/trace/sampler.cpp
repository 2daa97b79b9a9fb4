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

// Laine-Karras style hash: every step (add; xor with an even multiple) changes a bit only
// from the bits below it, so it is a bijection on the low m bits for every m.
inline std::uint32_t laine_karras(std::uint32_t x, std::uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Sobol dimension 1 in bit-reversed form: direction numbers of dimension 2 (primitive
// polynomial x + 1: v_0 = 1/2, v_k = v_{k-1} ^ (v_{k-1} >> 1), the Pascal matrix mod 2),
// bit-reversed so the scramble below needs no reversal on input.
std::uint32_t reversed_sobol_dim1(std::uint32_t index) {
  std::uint32_t result = 0, v = 1u;
  for (; index; index >>= 1, v ^= v << 1)
    if (index & 1) result ^= v;
  return result;
}
}  // namespace

std::uint32_t sobol_dim0(std::uint32_t index) { return reverse_bits(index); }
std::uint32_t sobol_dim1(std::uint32_t index) { return reverse_bits(reversed_sobol_dim1(index)); }

std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  // In bit-reversed order, "each bit is flipped by a hash of the bits above it" becomes
  // "of the bits below it", which the Laine-Karras hash provides.
  return reverse_bits(laine_karras(reverse_bits(x), seed));
}

std::uint32_t permutation_element(std::uint32_t i, std::uint32_t n, std::uint32_t seed) {
  if (n <= 1) return 0;
  std::uint32_t mask = n - 1;
  mask |= mask >> 1; mask |= mask >> 2; mask |= mask >> 4; mask |= mask >> 8; mask |= mask >> 16;
  const int bits = 32 - __builtin_clz(mask);
  const int shift = (bits + 1) / 2;
  const std::uint32_t seed2 = seed * 0x9e3779b9u + 1u;
  // A bijection on [0, mask]: the hash mixes low bits into high ones, the masked
  // xor-shift high into low. Walking its cycle until the value lands in [0, n) keeps it
  // a bijection on [0, n) (fewer than 2 steps on average).
  do {
    i = laine_karras(i, seed) & mask;
    i ^= i >> shift;
    i = laine_karras(i, seed2) & mask;
  } while (i >= n);
  return i;
}

PixelSampler::PixelSampler(std::uint64_t seed, int frame, int px, int py, int sample_index, int spp)
    : pixel_key_(hash_values(seed, static_cast<std::uint32_t>(frame), static_cast<std::uint32_t>(px),
                             static_cast<std::uint32_t>(py))),
      sample_index_(static_cast<std::uint32_t>(sample_index)),
      spp_(static_cast<std::uint32_t>(spp)) {}

// Owen-scrambled Sobol dimension 0 is reverse(LK(index)): its reversed form is the index.
float PixelSampler::get_1d() {
  const std::uint64_t h = hash_combine(pixel_key_, static_cast<std::uint64_t>(dimension_++));
  const std::uint32_t index = permutation_element(sample_index_, spp_, static_cast<std::uint32_t>(h));
  return u32_to_unit_float(reverse_bits(laine_karras(index, static_cast<std::uint32_t>(h >> 32))));
}

Point2f PixelSampler::get_2d() {
  const std::uint64_t h = hash_combine(pixel_key_, static_cast<std::uint64_t>(dimension_));
  dimension_ += 2;
  const std::uint32_t index = permutation_element(sample_index_, spp_, static_cast<std::uint32_t>(h));
  const std::uint32_t seed_y = static_cast<std::uint32_t>(mix64(h) >> 32);
  return {u32_to_unit_float(reverse_bits(laine_karras(index, static_cast<std::uint32_t>(h >> 32)))),
          u32_to_unit_float(reverse_bits(laine_karras(reversed_sobol_dim1(index), seed_y)))};
}

}  // namespace facefarm
