#pragma once
// Reads OpenEXR files with the OpenEXR library itself (no OpenImageIO: the render
// process then loads ~15 shared libraries instead of ~265, see docs/benchmarks.md row 2).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "renderer/core/image.h"

namespace facefarm {

// The first part of an EXR: every channel as float32 (half converted), interleaved in
// the order of `wanted` (names missing from the file are left out of the result; empty
// `wanted` = every channel, in the file's order). String header attributes in `strings`.
// Throws std::runtime_error naming the file when it cannot be read.
struct ExrContents {
  Image image;
  std::vector<std::pair<std::string, std::string>> strings;
  std::string string_attribute(const std::string& name) const;  // "" when absent
};
ExrContents read_exr_file(const std::filesystem::path& path, const std::vector<std::string>& wanted = {});

// One string header attribute ("" when absent or unreadable), without reading pixels.
std::string read_exr_string_attribute(const std::filesystem::path& path, const std::string& name);

}  // namespace facefarm
