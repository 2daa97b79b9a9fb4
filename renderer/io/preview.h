#pragma once
// 8-bit sRGB previews of linear renders: for looking at frames, contact sheets and
// README figures. The EXR stays the master; previews are display-referred.
#include <filesystem>

#include "renderer/core/image.h"

namespace facefarm {

struct ToneMapping {
  double exposure_stops = 0.0;  // scale by 2^stops before the curve
  bool filmic = false;          // false: clamp; true: a soft shoulder (x / (1 + x) on luminance)
};

// sRGB encoding of a linear value in [0, 1].
float linear_to_srgb(float linear);

// RGB (and A if present) of `image`, tone-mapped to 8-bit sRGB.
Image tone_map_to_display(const Image& image, const ToneMapping& tm);

// Writes an 8-bit sRGB PNG atomically (temporary + rename). Throws std::runtime_error.
void write_png_preview(const std::filesystem::path& path, const Image& linear, const ToneMapping& tm);

}  // namespace facefarm
