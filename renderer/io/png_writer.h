#pragma once
// 8-bit sRGB PNG files through libpng (no OpenImageIO in the render process).
#include <cstdint>
#include <filesystem>
#include <vector>

namespace facefarm {

// Encodes width × height RGB8 pixels (row-major, top row first, 3 bytes a pixel).
// Throws std::runtime_error if libpng fails.
std::vector<unsigned char> encode_png_rgb8(int width, int height, const std::uint8_t* rgb);

// The same, written atomically (temporary + rename, as the EXR frames). Throws
// std::runtime_error naming `path` when it cannot be written.
void write_png_rgb8_atomic(const std::filesystem::path& path, int width, int height, const std::uint8_t* rgb);

}  // namespace facefarm
