#include "renderer/farm/manifest_reader.h"

#include <toml++/toml.h>

namespace facefarm {

ShotManifest read_shot_manifest(const std::filesystem::path& shot_dir) {
  ShotManifest m;
  try {
    static_cast<Manifest&>(m) = read_manifest(manifest_path(shot_dir));
    m.present = true;
  } catch (const std::exception&) {
    // Missing or malformed: the caller falls back to what is on disk.
  }
  return m;
}

std::optional<std::string> manifest_tone_map(const ShotManifest& m) {
  if (m.resolved_scene.empty()) return std::nullopt;
  try {
    const toml::table doc = toml::parse(m.resolved_scene);
    if (auto v = doc["output"]["tone_map"].value<std::string>()) return *v;
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

std::optional<double> manifest_preview_exposure(const ShotManifest& m) {
  if (m.resolved_scene.empty()) return std::nullopt;
  try {
    const toml::table doc = toml::parse(m.resolved_scene);
    if (auto v = doc["output"]["preview_exposure"].value<double>()) return *v;
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

}  // namespace facefarm
