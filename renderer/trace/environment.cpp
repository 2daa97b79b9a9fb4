#include "renderer/trace/environment.h"

#include <fstream>
#include <stdexcept>

#include "renderer/io/exr_reader.h"
#include "renderer/io/hdr_reader.h"

#include "anim/core/input_error.h"

namespace facefarm {

Environment::Environment(const EnvironmentSpec& spec) {
  visible_to_camera_ = spec.visible_to_camera;
  rotation_rad_ = static_cast<float>(spec.rotation_deg * M_PI / 180.0);
  const float scale = static_cast<float>(spec.intensity);
  if (spec.type == "none") return;
  if (spec.type == "constant") {
    constant_ = to_rgbf(spec.colour) * scale;
    active_ = !is_black(constant_);
    mean_luminance_ = luminance(constant_);
    return;
  }
  // Lat-long map: .hdr (Radiance RGBE) by its signature, anything else as OpenEXR.
  Image map;
  try {
    std::ifstream probe(spec.map_path, std::ios::binary);
    char magic[2] = {};
    probe.read(magic, 2);
    if (!probe) throw std::runtime_error("empty or unreadable file");
    map = magic[0] == '#' && magic[1] == '?' ? read_hdr_file(spec.map_path)
                                             : read_exr_file(spec.map_path, {"R", "G", "B"}).image;
    if (map.channel_count() == 0) map = read_exr_file(spec.map_path, {"Y"}).image;
  } catch (const std::exception& e) {
    // The line names the file already: keep the readers' reason only.
    std::string why = e.what();
    for (const std::string& prefix : {"cannot read " + spec.map_path.string() + ": ", spec.map_path.string() + ": "})
      if (why.rfind(prefix, 0) == 0) why.erase(0, prefix.size());
    throw InputError({spec.map_path.string(), 0, 0}, "environment.map",
                     "a readable lat-long .exr or .hdr image (" + why + ")");
  }
  width_ = map.width;
  height_ = map.height;
  const int nch = static_cast<int>(map.channel_count());
  if (width_ < 2 || height_ < 1 || nch == 0)
    throw InputError({spec.map_path.string(), 0, 0}, "environment.map",
                     "a readable lat-long .exr or .hdr image (R, G, B or Y channels, at least 2×1 texels)");
  const std::vector<float>& pixels = map.data;
  texels_.resize(static_cast<std::size_t>(width_) * height_);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const float* p = &pixels[(static_cast<std::size_t>(y) * width_ + x) * nch];
      Rgbf c = nch >= 3 ? Rgbf{p[0], p[1], p[2]} : Rgbf(p[0]);
      if (!is_finite(c)) c = {};
      texels_[static_cast<std::size_t>(y) * width_ + x] = vmax(c, Rgbf(0.0f)) * scale;
    }
  // Importance: luminance × sin θ (the lat-long area element) per texel, where the
  // luminance is the maximum over the texel's 3 × 3 neighbourhood: bilinear lookup
  // spreads a bright texel (a sun) half a texel into its neighbours, and a density that
  // followed the texels alone would sample that spill rarely — fireflies.
  std::vector<float> weights(texels_.size());
  double total = 0, solid_angle_total = 0;
  for (int y = 0; y < height_; ++y) {
    const float sin_theta = std::sin(kPi * (static_cast<float>(y) + 0.5f) / static_cast<float>(height_));
    for (int x = 0; x < width_; ++x) {
      float peak = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) peak = std::max(peak, luminance(texel(x + dx, y + dy)));
      weights[static_cast<std::size_t>(y) * width_ + x] = peak * sin_theta;
      total += luminance(texel(x, y)) * sin_theta;
      solid_angle_total += sin_theta;
    }
  }
  mean_luminance_ = solid_angle_total > 0 ? static_cast<float>(total / solid_angle_total) : 0.0f;
  active_ = total > 0;
  if (active_) distribution_ = Distribution2D(weights, width_, height_);
}

Point2f Environment::direction_to_uv(const Vec3f& dir) const {
  const float theta = std::acos(clampf(dir.z, -1.0f, 1.0f));
  float phi = std::atan2(dir.x, dir.y) - rotation_rad_;  // 0 at +Y, +pi/2 at +X
  float u = phi * kInv2Pi + 0.5f;
  u -= std::floor(u);
  return {std::min(u, 0.99999994f), std::min(theta * kInvPi, 0.99999994f)};
}

Vec3f Environment::uv_to_direction(Point2f uv) const {
  const float theta = uv.y * kPi;
  const float phi = (uv.x - 0.5f) * 2.0f * kPi + rotation_rad_;
  const float s = std::sin(theta);
  return {s * std::sin(phi), s * std::cos(phi), std::cos(theta)};
}

Rgbf Environment::texel(int x, int y) const {
  x = ((x % width_) + width_) % width_;
  y = std::clamp(y, 0, height_ - 1);
  return texels_[static_cast<std::size_t>(y) * width_ + x];
}

Rgbf Environment::eval(const Vec3f& dir) const {
  if (!active_) return {};
  if (texels_.empty()) return constant_;
  // Bilinear, wrapping in u.
  const Point2f uv = direction_to_uv(dir);
  const float fx = uv.x * width_ - 0.5f, fy = uv.y * height_ - 0.5f;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const float ax = fx - x0, ay = fy - y0;
  return (texel(x0, y0) * (1 - ax) + texel(x0 + 1, y0) * ax) * (1 - ay) +
         (texel(x0, y0 + 1) * (1 - ax) + texel(x0 + 1, y0 + 1) * ax) * ay;
}

bool Environment::sample(Point2f u, Vec3f* wi, Rgbf* radiance, float* pdf) const {
  if (!active_) return false;
  if (texels_.empty()) {
    *wi = square_to_uniform_sphere(u);
    *radiance = constant_;
    *pdf = uniform_sphere_pdf();
    return true;
  }
  float map_pdf;
  const Point2f uv = distribution_.sample(u, &map_pdf);
  const float sin_theta = std::sin(uv.y * kPi);
  if (map_pdf <= 0 || sin_theta <= 0) return false;
  *wi = uv_to_direction(uv);
  *pdf = map_pdf / (2.0f * kPi * kPi * sin_theta);
  *radiance = eval(*wi);
  return std::isfinite(*pdf);
}

float Environment::pdf(const Vec3f& dir) const {
  if (!active_) return 0;
  if (texels_.empty()) return uniform_sphere_pdf();
  const Point2f uv = direction_to_uv(dir);
  const float sin_theta = std::sin(uv.y * kPi);
  if (sin_theta <= 0) return 0;
  return distribution_.pdf(uv) / (2.0f * kPi * kPi * sin_theta);
}

}  // namespace facefarm
