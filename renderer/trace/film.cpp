#include "renderer/trace/film.h"

#include <algorithm>

namespace facefarm {

namespace {
constexpr int kFilterTableSize = 256;
constexpr int kInverseSize = 4096;
}

PixelFilter::PixelFilter(const std::string& type, float radius_px)
    : type_(type), box_(type == "box"), radius_(radius_px) {
  if (box_) return;
  std::vector<float> w(kFilterTableSize);
  for (int i = 0; i < kFilterTableSize; ++i) {
    // Average of the profile over the bin (a few sub-samples), so the table integrates it.
    float sum = 0;
    for (int k = 0; k < 8; ++k) {
      const float t = (static_cast<float>(i) + (static_cast<float>(k) + 0.5f) / 8.0f) / kFilterTableSize;
      sum += profile((2.0f * t - 1.0f) * radius_);
    }
    w[i] = sum / 8.0f;
  }
  // The piecewise-constant density's CDF is piecewise linear; invert it at equally
  // spaced probabilities.
  std::vector<double> cdf(kFilterTableSize + 1, 0.0);
  for (int i = 0; i < kFilterTableSize; ++i) cdf[i + 1] = cdf[i] + w[i];
  for (double& c : cdf) c /= cdf.back();
  inverse_cdf_.resize(kInverseSize + 1);
  int bin = 0;
  for (int k = 0; k <= kInverseSize; ++k) {
    const double u = static_cast<double>(k) / kInverseSize;
    while (bin < kFilterTableSize - 1 && cdf[bin + 1] < u) ++bin;
    const double width = cdf[bin + 1] - cdf[bin];
    const double t = width > 0 ? std::clamp((u - cdf[bin]) / width, 0.0, 1.0) : 0.0;
    inverse_cdf_[k] = static_cast<float>((bin + t) / kFilterTableSize);
  }
}

float PixelFilter::profile(float x) const {
  const float ax = std::fabs(x);
  if (ax > radius_) return 0;
  if (type_ == "box") return 1;
  if (type_ == "gaussian") {
    const float sigma = radius_ / 3.0f;
    const auto g = [&](float v) { return std::exp(-v * v / (2 * sigma * sigma)); };
    return std::max(0.0f, g(ax) - g(radius_));
  }
  // Blackman-Harris window over [-radius, radius].
  const float t = (x + radius_) / (2.0f * radius_);
  return std::max(0.0f, 0.35875f - 0.48829f * std::cos(2 * kPi * t) + 0.14128f * std::cos(4 * kPi * t) -
                            0.01168f * std::cos(6 * kPi * t));
}

Point2f PixelFilter::sample(Point2f u) const {
  if (box_) return {(2.0f * u.x - 1.0f) * radius_, (2.0f * u.y - 1.0f) * radius_};
  auto invert = [&](float v) {
    const float x = v * kInverseSize;
    const int i = std::min(static_cast<int>(x), kInverseSize - 1);
    const float t = x - static_cast<float>(i);
    const float q = inverse_cdf_[i] * (1.0f - t) + inverse_cdf_[i + 1] * t;
    return (2.0f * q - 1.0f) * radius_;
  };
  return {invert(u.x), invert(u.y)};
}

AovLayout::AovLayout(const std::vector<std::string>& aovs) : channels{"R", "G", "B", "A"} {
  auto wants = [&](const char* name) { return std::find(aovs.begin(), aovs.end(), name) != aovs.end(); };
  auto add = [&](std::initializer_list<const char*> names) {
    const int first = static_cast<int>(channels.size());
    for (const char* n : names) channels.emplace_back(n);
    return first;
  };
  if (wants("albedo")) albedo = add({"albedo.R", "albedo.G", "albedo.B"});
  if (wants("N")) normal = add({"N.X", "N.Y", "N.Z"});
  if (wants("Z")) depth = add({"Z"});
  if (wants("P")) position = add({"P.X", "P.Y", "P.Z"});
  if (wants("material")) material = add({"material"});
  if (wants("samples")) samples = add({"samples"});
  if (wants("variance")) variance = add({"variance"});
}

}  // namespace facefarm
