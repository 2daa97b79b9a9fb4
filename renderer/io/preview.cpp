#include "renderer/io/preview.h"

#include "renderer/io/exr_writer.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace facefarm {

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

Image tone_map_to_display(const Image& image, const ToneMapping& tm) {
  const int r = image.channel("R"), g = image.channel("G"), b = image.channel("B"),
            a = image.channel("A");
  if (r < 0 || g < 0 || b < 0) throw std::runtime_error("preview needs R, G and B channels");
  Image out(image.width, image.height, {"R", "G", "B", "A"});
  const float scale = static_cast<float>(std::exp2(tm.exposure_stops));
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      float rgb[3] = {image.at(x, y, r) * scale, image.at(x, y, g) * scale, image.at(x, y, b) * scale};
      if (tm.filmic) {
        // Compress luminance with a soft shoulder, keeping hue.
        const float lum = 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2];
        const float k = lum > 0 ? (lum / (1 + lum)) / lum : 1;
        for (float& c : rgb) c *= k;
      }
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = linear_to_srgb(rgb[c]);
      out.at(x, y, 3) = a >= 0 ? std::clamp(image.at(x, y, a), 0.0f, 1.0f) : 1.0f;
    }
  }
  return out;
}

void write_png_preview(const std::filesystem::path& path, const Image& linear, const ToneMapping& tm) {
  const Image display = tone_map_to_display(linear, tm);
  auto out = OIIO::ImageOutput::create("png");
  // Opaque RGB: the background is the rendered environment, as a viewer expects.
  OIIO::ImageSpec spec(display.width, display.height, 3, OIIO::TypeDesc::UINT8);
  const OIIO::stride_t pixel_stride = 4 * sizeof(float);
  // Encoded in memory and written by the checked atomic path (as the EXR frames).
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput memory(bytes);
  if (!out || !out->set_ioproxy(&memory) || !out->open(path.string(), spec) ||
      !out->write_image(OIIO::TypeDesc::FLOAT, display.data.data(), pixel_stride) || !out->close())
    throw std::runtime_error("cannot write preview " + path.string() + ": " +
                             (out ? out->geterror() : OIIO::geterror()));
  write_bytes_atomically(path, bytes.data(), bytes.size());
}

}  // namespace facefarm
