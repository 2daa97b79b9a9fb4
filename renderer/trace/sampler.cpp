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

// Laine-Karras style hash with Vegdahl's (2021) operations: every step (xor with an even
// multiple; add; multiply by an odd number) changes a bit only from the bits below it, so
// it is a bijection on the low m bits for every m. The seed enters twice (added, and as
// the odd multiplier), which randomises the high bits far better than Burley's 2020
// constants alone.
inline std::uint32_t laine_karras(std::uint32_t x, std::uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

// Sobol dimension 1 in bit-reversed form: direction numbers of dimension 2 (primitive
// polynomial x + 1: v_0 = 1/2, v_k = v_{k-1} ^ (v_{k-1} >> 1), the Pascal matrix mod 2),
// bit-reversed so the scramble below needs no reversal on input. Bit j of reversed v_k
// is C(k, j) mod 2 = [j ⊆ k] (Lucas), so bit j of the result is the parity of the index
// bits k ⊇ j: the superset-parity transform over the 5 bits of the bit position, one
// shift-and-xor per bit (was a loop with a data-dependent branch per index bit).
std::uint32_t reversed_sobol_dim1(std::uint32_t index) {
  std::uint32_t r = index;
  r ^= (r >> 1) & 0x55555555u;
  r ^= (r >> 2) & 0x33333333u;
  r ^= (r >> 4) & 0x0f0f0f0fu;
  r ^= (r >> 8) & 0x00ff00ffu;
  r ^= (r >> 16) & 0x0000ffffu;
  return r;
}
}  // namespace

std::uint32_t sobol_dim0(std::uint32_t index) { return reverse_bits(index); }
std::uint32_t sobol_dim1(std::uint32_t index) { return reverse_bits(reversed_sobol_dim1(index)); }

std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  // In bit-reversed order, "each bit is flipped by a hash of the bits above it" becomes
  // "of the bits below it", which the Laine-Karras hash provides.
  return reverse_bits(laine_karras(reverse_bits(x), seed));
}

PixelSampler::PixelSampler(std::uint64_t seed, int frame, int px, int py, int sample_index)
    : pixel_key_(hash_values(seed, static_cast<std::uint32_t>(frame), static_cast<std::uint32_t>(px),
                             static_cast<std::uint32_t>(py))),
      sample_index_(static_cast<std::uint32_t>(sample_index)) {}

PixelSampler::Shuffled PixelSampler::next(int width) {
  const std::uint64_t h = hash_combine(pixel_key_, static_cast<std::uint64_t>(dimension_));
  dimension_ += width;
  const std::uint64_t h2 = mix64(h);
  return {owen_scramble(sample_index_, static_cast<std::uint32_t>(h)), static_cast<std::uint32_t>(h >> 32),
          static_cast<std::uint32_t>(h2)};
}

// Owen-scrambled Sobol dimension 0 is reverse(LK(index)): its reversed form is the index.
float PixelSampler::get_1d() {
  const Shuffled s = next(1);
  return u32_to_unit_float(reverse_bits(laine_karras(s.index, s.seed_x)));
}

Point2f PixelSampler::get_2d() {
  const Shuffled s = next(2);
  return {u32_to_unit_float(reverse_bits(laine_karras(s.index, s.seed_x))),
          u32_to_unit_float(reverse_bits(laine_karras(reversed_sobol_dim1(s.index), s.seed_y)))};
}

}  // namespace facefarm
