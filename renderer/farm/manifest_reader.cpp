#include "renderer/farm/manifest_reader.h"

#include <fstream>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace facefarm {

ShotManifest read_manifest(const std::filesystem::path& shot_dir) {
  ShotManifest m;
  std::ifstream in(shot_dir / "manifest.json");
  if (!in) return m;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return m;
  // Every field is optional: a manifest from an older or newer facefarm still reads.
  auto str = [&](const char* key) { return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string(); };
  auto num = [&](const char* key) { return j.contains(key) && j[key].is_number() ? j[key].get<long long>() : -1LL; };
  m.present = true;
  m.version = str("facefarm_version");
  m.command_line = str("command_line");
  m.scene_file = str("scene_file");
  m.scene_hash = str("scene_hash");
  m.host = str("host");
  m.resolved_scene = str("resolved_scene");
  m.seed = num("seed");
  m.spp = num("spp");
  if (j.contains("resolution") && j["resolution"].is_array() && j["resolution"].size() == 2 &&
      j["resolution"][0].is_number() && j["resolution"][1].is_number()) {
    m.width = j["resolution"][0].get<int>();
    m.height = j["resolution"][1].get<int>();
  }
  if (j.contains("frames") && j["frames"].is_object()) {
    for (const auto& [key, value] : j["frames"].items()) {
      int frame = 0;
      try {
        frame = std::stoi(key);
      } catch (...) {
        continue;
      }
      ManifestFrame f;
      if (value.is_object()) {
        if (value.contains("status") && value["status"].is_string()) f.status = value["status"];
        if (value.contains("render_seconds") && value["render_seconds"].is_number())
          f.render_seconds = value["render_seconds"];
        if (value.contains("host") && value["host"].is_string()) f.host = value["host"];
      }
      m.frames[frame] = f;
    }
  }
  return m;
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
