#include "renderer/core/sampling.h"

#include <algorithm>

namespace facefarm {

Point2f square_to_concentric_disc(Point2f u) {
  const float ox = 2.0f * u.x - 1.0f, oy = 2.0f * u.y - 1.0f;
  if (ox == 0 && oy == 0) return {0, 0};
  float r, theta;
  if (std::fabs(ox) > std::fabs(oy)) {
    r = ox;
    theta = (kPi / 4.0f) * (oy / ox);
  } else {
    r = oy;
    theta = kPi / 2.0f - (kPi / 4.0f) * (ox / oy);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}

Vec3f square_to_cosine_hemisphere(Point2f u) {
  const Point2f d = square_to_concentric_disc(u);
  const float z = safe_sqrt(1.0f - d.x * d.x - d.y * d.y);
  return {d.x, d.y, z};
}

Vec3f square_to_uniform_sphere(Point2f u) {
  const float z = 1.0f - 2.0f * u.x;
  const float r = safe_sqrt(1.0f - z * z);
  const float phi = 2.0f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3f square_to_uniform_cone(Point2f u, float cos_max) {
  const float cos_theta = 1.0f - u.x * (1.0f - cos_max);
  const float sin_theta = safe_sqrt(1.0f - cos_theta * cos_theta);
  const float phi = 2.0f * kPi * u.y;
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

Distribution1D::Distribution1D(const std::vector<float>& weights) : func_(weights) {
  const std::size_t n = func_.size();
  cdf_.assign(n + 1, 0.0f);
  // Accumulate in double so long tables (environment rows) keep their small bins.
  double sum = 0;
  std::vector<double> c(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    func_[i] = std::max(0.0f, func_[i]);
    sum += func_[i];
    c[i + 1] = sum;
  }
  integral_ = static_cast<float>(sum / static_cast<double>(n));
  for (std::size_t i = 1; i <= n; ++i)
    cdf_[i] = sum > 0 ? static_cast<float>(c[i] / sum) : static_cast<float>(i) / n;
  cdf_[n] = 1.0f;
}

std::size_t Distribution1D::sample_discrete(float u, float* prob, float* u_remapped) const {
  // Largest i with cdf[i] <= u.
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
  std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - cdf_.begin()) - 1));
  i = std::min(i, func_.size() - 1);
  // Skip zero-width bins that upper_bound can land on at their shared edge.
  while (cdf_[i + 1] - cdf_[i] <= 0 && i + 1 < func_.size()) ++i;
  const float width = cdf_[i + 1] - cdf_[i];
  if (prob) *prob = width;
  if (u_remapped) *u_remapped = width > 0 ? std::min((u - cdf_[i]) / width, 0.99999994f) : 0.0f;
  return i;
}

float Distribution1D::sample(float u, float* pdf, std::size_t* bin) const {
  float prob, du;
  const std::size_t i = sample_discrete(u, &prob, &du);
  if (bin) *bin = i;
  const float n = static_cast<float>(func_.size());
  if (pdf) *pdf = integral_ > 0 ? func_[i] / integral_ : 1.0f;
  return std::min((static_cast<float>(i) + du) / n, 0.99999994f);
}

float Distribution1D::pdf(float x) const {
  const std::size_t n = func_.size();
  const std::size_t i = std::min(n - 1, static_cast<std::size_t>(std::max(0.0f, x) * n));
  return integral_ > 0 ? func_[i] / integral_ : 1.0f;
}

Distribution2D::Distribution2D(const std::vector<float>& weights, int nx, int ny) : nx_(nx), ny_(ny) {
  std::vector<float> marginal(ny);
  rows_.reserve(ny);
  for (int y = 0; y < ny; ++y) {
    rows_.emplace_back(std::vector<float>(weights.begin() + static_cast<std::ptrdiff_t>(y) * nx,
                                          weights.begin() + static_cast<std::ptrdiff_t>(y + 1) * nx));
    marginal[y] = rows_.back().integral();
  }
  marginal_ = Distribution1D(marginal);
}

Point2f Distribution2D::sample(Point2f u, float* pdf) const {
  float pdf_y, pdf_x;
  std::size_t row;
  const float y = marginal_.sample(u.y, &pdf_y, &row);
  const float x = rows_[row].sample(u.x, &pdf_x);
  *pdf = pdf_x * pdf_y;
  return {x, y};
}

float Distribution2D::pdf(Point2f p) const {
  const int iy = std::clamp(static_cast<int>(p.y * ny_), 0, ny_ - 1);
  return marginal_.pdf(p.y) * rows_[iy].pdf(p.x);
}

}  // namespace facefarm
