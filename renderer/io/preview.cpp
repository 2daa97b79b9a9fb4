#include "renderer/io/preview.h"

#include "renderer/io/png_writer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace facefarm {

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

bool parse_tone_curve(std::string_view name, ToneCurve* out) {
  if (name == "srgb") *out = ToneCurve::Srgb;
  else if (name == "filmic") *out = ToneCurve::Filmic;
  else return false;
  return true;
}

ToneMapping preview_tone_mapping(const OutputSpec& output) {
  ToneMapping tm;
  tm.exposure_stops = output.preview_exposure;
  if (!parse_tone_curve(output.tone_map, &tm.curve)) tm.curve = ToneCurve::Filmic;
  return tm;
}

namespace {
// ACES fit: linear sRGB → the RRT's working space (with its saturation), the RRT + ODT
// as one rational curve per channel, back to linear sRGB (Stephen Hill's fit, 2016).
// Gain that puts scene mid-grey 0.18 at display 0.18 (the fit alone maps it to 0.106,
// 0.77 stops darker than the clamp, for scenes lit for the clamp).
constexpr float kFilmicMidGreyGain = 1.4620f;

Rgbf aces_fitted(Rgbf c) {
  c *= kFilmicMidGreyGain;
  const Rgbf v{0.59719f * c.x + 0.35458f * c.y + 0.04823f * c.z,
               0.07600f * c.x + 0.90834f * c.y + 0.01566f * c.z,
               0.02840f * c.x + 0.13383f * c.y + 0.83777f * c.z};
  auto rrt_odt = [](float x) {
    return (x * (x + 0.0245786f) - 0.000090537f) / (x * (0.983729f * x + 0.4329510f) + 0.238081f);
  };
  const Rgbf w{rrt_odt(v.x), rrt_odt(v.y), rrt_odt(v.z)};
  return {1.60475f * w.x - 0.53108f * w.y - 0.07367f * w.z,
          -0.10208f * w.x + 1.10813f * w.y - 0.00605f * w.z,
          -0.00327f * w.x - 0.07276f * w.y + 1.07602f * w.z};
}
}  // namespace

Rgbf tone_curve(const Rgbf& scene_linear, ToneCurve curve) {
  const Rgbf c = vmax(scene_linear, Rgbf(0.0f));
  const Rgbf d = curve == ToneCurve::Filmic ? aces_fitted(c) : c;
  return vmin(vmax(d, Rgbf(0.0f)), Rgbf(1.0f));
}

Image tone_map_to_display(const Image& image, const ToneMapping& tm) {
  const int r = image.channel("R"), g = image.channel("G"), b = image.channel("B"),
            a = image.channel("A");
  if (r < 0 || g < 0 || b < 0) throw std::runtime_error("preview needs R, G and B channels");
  Image out(image.width, image.height, {"R", "G", "B", "A"});
  const float scale = static_cast<float>(std::exp2(tm.exposure_stops));
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const Rgbf d = tone_curve(Rgbf{image.at(x, y, r), image.at(x, y, g), image.at(x, y, b)} * scale, tm.curve);
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = linear_to_srgb(d[c]);
      out.at(x, y, 3) = a >= 0 ? std::clamp(image.at(x, y, a), 0.0f, 1.0f) : 1.0f;
    }
  }
  return out;
}

std::vector<std::uint8_t> to_rgb8(const Image& display) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(display.width) * display.height * 3);
  for (int y = 0; y < display.height; ++y)
    for (int x = 0; x < display.width; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(static_cast<std::size_t>(y) * display.width + x) * 3 + c] =
            static_cast<std::uint8_t>(std::lround(std::clamp(display.at(x, y, c), 0.0f, 1.0f) * 255.0f));
  return rgb;
}

void write_png_preview(const std::filesystem::path& path, const Image& linear, const ToneMapping& tm) {
  const Image display = tone_map_to_display(linear, tm);
  // Opaque RGB: the background is the rendered environment, as a viewer expects.
  const std::vector<std::uint8_t> rgb = to_rgb8(display);
  try {
    write_png_rgb8_atomic(path, display.width, display.height, rgb.data());
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write preview " + path.string() + ": " + e.what());
  }
}

}  // namespace facefarm
