#pragma once
// The tables of anim/data/*.toml compiled into the library (generated at build time by
// anim/embed_data.cmake), so the binary works from any folder without its sources.
#include <optional>
#include <string_view>
#include <utility>

namespace facefarm::anim::embedded {
// (file name, file text), e.g. ("emotions.toml", "...").
extern const std::pair<std::string_view, std::string_view> kFiles[];
extern const int kFileCount;
}  // namespace facefarm::anim::embedded

namespace facefarm::anim {

// The text of the built-in data file `name` ("action_units.toml"), or nullopt.
inline std::optional<std::string_view> embedded_file(std::string_view name) {
  for (int i = 0; i < embedded::kFileCount; ++i)
    if (embedded::kFiles[i].first == name) return embedded::kFiles[i].second;
  return std::nullopt;
}

}  // namespace facefarm::anim
