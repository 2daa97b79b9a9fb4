#pragma once
// Owen-scrambled Sobol sampler, "padded" per dimension pair (Burley 2020; pbrt-v4's
// PaddedSobolSampler): each 1D/2D request uses the first two Sobol dimensions, Owen
// scrambled by a hash of (seed, frame, pixel, dimension), with the sample order permuted
// per (pixel, dimension) so successive dimension pairs are decorrelated. Every number is
// a pure function of (seed, frame, pixel, sample index, dimension): no state is shared
// between pixels, so images do not depend on thread count or tile order.
#include <cstdint>

#include "renderer/core/sampling.h"

namespace facefarm {

// Sobol dimensions 0 and 1 of point `index`, as 32-bit fixed-point fractions.
std::uint32_t sobol_dim0(std::uint32_t index);
std::uint32_t sobol_dim1(std::uint32_t index);
// Nested uniform (Owen) scramble of a 32-bit fraction, keyed by seed (Laine-Karras hash
// in bit-reversed order, as improved by Vegdahl).
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed);
// Element i of a pseudo-random permutation of [0, n), keyed by seed (cycle walking
// over a bijective hash on the next power of two).
std::uint32_t permutation_element(std::uint32_t i, std::uint32_t n, std::uint32_t seed);

class PixelSampler {
 public:
  // spp: samples per pixel (the permutation domain); sample_index in [0, spp).
  PixelSampler(std::uint64_t seed, int frame, int px, int py, int sample_index, int spp);
  float get_1d();
  Point2f get_2d();
  int dimension() const { return dimension_; }
  // Jumps to a fixed dimension (each path vertex starts at its own offset).
  void set_dimension(int d) { dimension_ = d; }

 private:
  std::uint64_t pixel_key_;
  std::uint32_t sample_index_, spp_;
  int dimension_ = 0;
};

// Dimension budget: the camera uses dims 0..3 (filter 2D, lens 2D); each bounce then
// draws a fixed number so the same event always gets the same dimension.
constexpr int kCameraDimensions = 4;
// The camera sample's shutter time (motion blur): far past any path's dimensions.
constexpr int kTimeDimension = 1 << 20;

}  // namespace facefarm
