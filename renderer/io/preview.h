#pragma once
// 8-bit sRGB previews of linear renders: for looking at frames, contact sheets, videos
// and README figures. The EXR stays the master (scene-linear); previews are
// display-referred: exposure, then a tone curve, then the sRGB transfer function.
#include <cstdint>
#include <filesystem>
#include <vector>
#include <string_view>

#include "renderer/core/image.h"
#include "renderer/core/math.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

enum class ToneCurve {
  Srgb,    // clamp to [0, 1]: linear radiance 1 is display white, highlights clip
  Filmic,  // ACES RRT + sRGB ODT (Hill's fit), pre-scaled so scene 0.18 stays display 0.18:
           // a toe, and a soft shoulder (scene 1 → 0.73, 16 → 0.98) that rolls
           // highlights toward white instead of clipping them
};

struct ToneMapping {
  double exposure_stops = 0.0;      // scale by 2^stops before the curve
  ToneCurve curve = ToneCurve::Srgb;
};

// Parses "filmic" / "srgb" (the scene key output.tone_map); false when unknown.
bool parse_tone_curve(std::string_view name, ToneCurve* out);

// The scene's preview settings (output.preview_exposure, output.tone_map).
ToneMapping preview_tone_mapping(const OutputSpec& output);

// Display-linear RGB in [0, 1] of a scene-linear RGB (exposure applied by the caller).
Rgbf tone_curve(const Rgbf& scene_linear, ToneCurve curve);

// sRGB encoding of a linear value in [0, 1].
float linear_to_srgb(float linear);

// RGB (and A if present) of `image`, tone-mapped to 8-bit sRGB.
Image tone_map_to_display(const Image& image, const ToneMapping& tm);

// A display image's R, G, B (0..1) as 8-bit RGB, rounded to nearest.
std::vector<std::uint8_t> to_rgb8(const Image& display);

// Writes an 8-bit sRGB PNG atomically (temporary + rename). Throws std::runtime_error.
void write_png_preview(const std::filesystem::path& path, const Image& linear, const ToneMapping& tm);

}  // namespace facefarm
