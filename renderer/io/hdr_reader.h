#pragma once
// Reads Radiance .hdr (RGBE) images: flat and run-length-encoded scanlines, the
// standard "-Y height +X width" orientation (top row first).
#include <filesystem>

#include "renderer/core/image.h"

namespace facefarm {

// R, G, B as linear floats (texel = mantissa · 2^(exponent − 136), Ward's rgbe
// convention). Throws std::runtime_error saying what is wrong with the file.
Image read_hdr_file(const std::filesystem::path& path);

}  // namespace facefarm
