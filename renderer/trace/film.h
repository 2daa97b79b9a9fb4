#pragma once
// Pixel reconstruction and the per-pixel accumulators. The pixel filter is applied by
// importance sampling its offsets (each camera sample lands at pixel centre + offset drawn
// from the filter's own distribution, weight 1), so every pixel is the plain mean of its
// own samples — no sample is shared between pixels, which keeps pixels independent and the
// image bit-identical for any tiling or thread count. Filters are separable: box
// (half-width = radius), Gaussian (σ = radius / 3, truncated at the radius) and
// Blackman-Harris (over [-radius, radius]).
#include <string>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/sampling.h"

namespace facefarm {

class PixelFilter {
 public:
  PixelFilter(const std::string& type, float radius_px);
  // Offset from the pixel centre in pixels, each axis in [-radius, radius].
  Point2f sample(Point2f u) const;
  float radius() const { return radius_; }
  // The 1D filter profile (unnormalised) at offset x pixels; for tests.
  float profile(float x) const;

 private:
  std::string type_;
  bool box_ = false;  // decided once: no string compare per sample
  float radius_;
  // Inverse CDF of the tabulated profile on [0, 1] (mapped to [-radius, radius]),
  // sampled at kInverseSize + 1 points and interpolated linearly: O(1) per sample.
  std::vector<float> inverse_cdf_;
};

// AOV names the scene may request, in channel order.
struct AovLayout {
  // Channel index of each AOV's first channel, or -1 when not requested.
  int albedo = -1, normal = -1, depth = -1, position = -1, material = -1, samples = -1, variance = -1;
  std::vector<std::string> channels;  // "R","G","B","A", then the requested AOV channels
  explicit AovLayout(const std::vector<std::string>& aovs);
};

}  // namespace facefarm
