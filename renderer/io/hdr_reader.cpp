#include "renderer/io/hdr_reader.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace facefarm {

namespace {

// One scanline of `width` RGBE pixels from `p`; advances `p`. False on a malformed line.
bool read_scanline(const std::uint8_t*& p, const std::uint8_t* end, int width, std::uint8_t* rgbe) {
  if (end - p < 4) return false;
  const bool rle = width >= 8 && width < 32768 && p[0] == 2 && p[1] == 2 && (p[2] & 0x80) == 0;
  if (!rle) {
    // Flat pixels (files of old writers); old-style runs are not supported.
    if (end - p < 4 * width) return false;
    std::copy(p, p + 4 * width, rgbe);
    p += 4 * width;
    return true;
  }
  if (((p[2] << 8) | p[3]) != width) return false;
  p += 4;
  // Adaptive RLE: each of the four components is stored as its own run-length stream.
  for (int c = 0; c < 4; ++c) {
    for (int x = 0; x < width;) {
      if (p >= end) return false;
      int n = *p++;
      if (n > 128) {
        n -= 128;
        if (p >= end || x + n > width) return false;
        for (int k = 0; k < n; ++k) rgbe[4 * (x + k) + c] = *p;
        ++p;
      } else {
        if (n == 0 || x + n > width || end - p < n) return false;
        for (int k = 0; k < n; ++k) rgbe[4 * (x + k) + c] = *p++;
      }
      x += n;
    }
  }
  return true;
}

}  // namespace

Image read_hdr_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto fail = [&](const std::string& why) -> Image { throw std::runtime_error(path.string() + ": " + why); };
  // Header: "#?RADIANCE" (or "#?RGBE"), lines up to an empty one, then the size line.
  std::size_t pos = 0;
  auto next_line = [&](std::string* line) {
    if (pos >= bytes.size()) return false;
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    line->assign(bytes.begin() + static_cast<std::ptrdiff_t>(start), bytes.begin() + static_cast<std::ptrdiff_t>(pos));
    ++pos;
    return true;
  };
  std::string line;
  if (!next_line(&line) || line.rfind("#?", 0) != 0) return fail("not a Radiance .hdr file (no #? signature)");
  bool rgbe_format = true;
  while (true) {
    if (!next_line(&line)) return fail("header without an end");
    if (line.empty()) break;
    if (line.rfind("FORMAT=", 0) == 0) rgbe_format = line == "FORMAT=32-bit_rle_rgbe";
  }
  if (!rgbe_format) return fail("only FORMAT=32-bit_rle_rgbe is supported");
  int width = 0, height = 0;
  char ybuf[3] = {}, xbuf[3] = {};
  if (!next_line(&line) || std::sscanf(line.c_str(), "%2s %d %2s %d", ybuf, &height, xbuf, &width) != 4 ||
      std::string(ybuf) != "-Y" || std::string(xbuf) != "+X" || width < 1 || height < 1 ||
      static_cast<long long>(width) * height > (1ll << 28))
    return fail("expected a \"-Y <height> +X <width>\" size line, got \"" + line.substr(0, 40) + "\"");
  Image image(width, height, {"R", "G", "B"});
  std::vector<std::uint8_t> rgbe(4 * static_cast<std::size_t>(width));
  const std::uint8_t* p = bytes.data() + pos;
  const std::uint8_t* end = bytes.data() + bytes.size();
  for (int y = 0; y < height; ++y) {
    if (!read_scanline(p, end, width, rgbe.data())) return fail("scanline " + std::to_string(y) + " is truncated or malformed");
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* t = &rgbe[4 * static_cast<std::size_t>(x)];
      const float f = t[3] == 0 ? 0.0f : std::ldexp(1.0f, static_cast<int>(t[3]) - (128 + 8));
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = static_cast<float>(t[c]) * f;
    }
  }
  return image;
}

}  // namespace facefarm
