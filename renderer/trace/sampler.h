#pragma once
// Owen-scrambled Sobol sampler, "padded" per dimension pair with a shuffled index (Burley
// 2020, "Practical Hash-based Owen Scrambling"): each 1D/2D request takes Sobol
// dimensions 0 and 1 of a point whose index is the sample index under a nested uniform
// (Owen) scramble keyed by (seed, frame, pixel, dimension), and Owen scrambles the point
// with further keys. The index scramble maps every prefix [0, 2^k) of sample indices onto
// one aligned block of 2^k Sobol indices, so every power-of-two prefix of a pixel's
// samples is a (0, k, 2)-net in every dimension pair (a pixel stopped early by adaptive
// sampling keeps its stratification); independent keys per dimension decorrelate the
// pairs. Every number is a pure function of (seed, frame, pixel, sample index,
// dimension): no state is shared between pixels, so images do not depend on thread count
// or tile order, and a pixel's first N samples do not depend on how many follow.
#include <cstdint>

#include "renderer/core/rng.h"
#include "renderer/core/sampling.h"

namespace facefarm {

// Sobol dimensions 0 and 1 of point `index`, as 32-bit fixed-point fractions.
std::uint32_t sobol_dim0(std::uint32_t index);
std::uint32_t sobol_dim1(std::uint32_t index);
// Nested uniform (Owen) scramble of a 32-bit fraction, keyed by seed: each bit is flipped
// by a hash of the bits above it (a Laine-Karras style hash with Vegdahl's 2021
// operations, applied in bit-reversed order).
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed);

class PixelSampler {
 public:
  // Sample `sample_index` (0, 1, 2, ...) of pixel (px, py) of `frame`.
  PixelSampler(std::uint64_t seed, int frame, int px, int py, int sample_index);
  float get_1d();
  Point2f get_2d();
  int dimension() const { return dimension_; }
  // Jumps to a fixed dimension (each path vertex starts at its own offset).
  void set_dimension(int d) { dimension_ = d; }
  // This sample's own key (frame, pixel, sample index) and the dimension it has reached:
  // for a choice that must differ between samples without drawing a dimension.
  std::uint64_t sample_key() const { return hash_values(pixel_key_, sample_index_, std::uint32_t(dimension_)); }

 private:
  // The shuffled Sobol index and the point-scramble keys of the next request, which
  // consumes `width` dimensions.
  struct Shuffled {
    std::uint32_t index, seed_x, seed_y;
  };
  Shuffled next(int width);

  std::uint64_t pixel_key_;
  std::uint32_t sample_index_;
  int dimension_ = 0;
};

// Dimension budget: the camera uses dims 0..3 (filter 2D, lens 2D); each bounce then
// draws a fixed number so the same event always gets the same dimension.
constexpr int kCameraDimensions = 4;
// The camera sample's shutter time (motion blur): far past any path's dimensions.
constexpr int kTimeDimension = 1 << 20;

}  // namespace facefarm
