#pragma once
// Warps from the unit square to directions/points, with their densities, plus tabulated
// 1D/2D piecewise-constant distributions (environment map, filter tables).
// Densities are per solid angle (directions) or per unit area (points).
#include <cstddef>
#include <vector>

#include "renderer/core/math.h"

namespace facefarm {

struct Point2f {
  float x = 0, y = 0;
};

// Concentric map of the square onto the unit disc (Shirley & Chiu): low distortion,
// so stratification survives.
Point2f square_to_concentric_disc(Point2f u);

// Cosine-weighted hemisphere around +Z; pdf = cos(theta) / pi.
Vec3f square_to_cosine_hemisphere(Point2f u);
inline float cosine_hemisphere_pdf(float cos_theta) { return cos_theta > 0 ? cos_theta * kInvPi : 0; }

Vec3f square_to_uniform_sphere(Point2f u);
constexpr float uniform_sphere_pdf() { return kInv4Pi; }

// Uniform in the cone of directions around +Z with cos(theta) >= cos_max;
// pdf = 1 / (2 pi (1 - cos_max)).
Vec3f square_to_uniform_cone(Point2f u, float cos_max);
inline float uniform_cone_pdf(float cos_max) { return 1.0f / (2.0f * kPi * (1.0f - cos_max)); }

// Power heuristic with beta = 2 (Veach): weight of a strategy with density pa against pb.
inline float power_heuristic(float pa, float pb) {
  const float a = pa * pa, b = pb * pb;
  return a + b > 0 ? a / (a + b) : 0.0f;
}

// Piecewise-constant density on [0, 1) with n equal bins; sample() inverts the CDF.
class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(const std::vector<float>& weights);
  std::size_t size() const { return func_.size(); }
  float integral() const { return integral_; }
  // Returns x in [0, 1); *pdf is the density at x; *bin the bin index.
  float sample(float u, float* pdf, std::size_t* bin = nullptr) const;
  // Discrete choice of a bin with probability weight / sum.
  std::size_t sample_discrete(float u, float* prob, float* u_remapped = nullptr) const;
  float discrete_probability(std::size_t bin) const {
    return integral_ > 0 ? func_[bin] / (integral_ * static_cast<float>(func_.size())) : 0.0f;
  }
  float pdf(float x) const;

 private:
  std::vector<float> func_, cdf_;
  float integral_ = 0;
};

// Piecewise-constant density on [0,1)^2 (rows = y, columns = x), sampled by the marginal
// in y then the conditional in x.
class Distribution2D {
 public:
  Distribution2D() = default;
  Distribution2D(const std::vector<float>& weights, int nx, int ny);
  Point2f sample(Point2f u, float* pdf) const;
  float pdf(Point2f p) const;
  bool empty() const { return rows_.empty(); }

 private:
  std::vector<Distribution1D> rows_;
  Distribution1D marginal_;
  int nx_ = 0, ny_ = 0;
};

}  // namespace facefarm
