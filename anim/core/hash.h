#pragma once
// Stable 64-bit content hashes (FNV-1a) for scene and table fingerprints in metadata.
#include <cstdint>
#include <string>
#include <string_view>

namespace facefarm {

constexpr std::uint64_t fnv1a64(std::string_view data,
                                std::uint64_t h = 0xcbf29ce484222325ull) {
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

// 16 lowercase hex digits.
std::string hex64(std::uint64_t v);

}  // namespace facefarm
