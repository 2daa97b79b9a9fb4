#pragma once
// The mesh importers read files: each input is written to a per-process scratch file.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

inline std::filesystem::path fuzz_input_file(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  const auto p = std::filesystem::temp_directory_path() / ("facefarm_fuzz_" + std::to_string(::getpid()) + ext);
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return p;
}
