#pragma once
// Tolerant reading of a shot folder's manifest.json (written by the render job): a
// missing or unreadable manifest is not an error, it only means the frame status is
// unknown and is taken from the files on disk instead.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace facefarm {

struct ManifestFrame {
  std::string status;           // "done" | "failed" | "rendering" | ...
  double render_seconds = 0;    // wall seconds, 0 = unknown
  std::string host;
};

struct ShotManifest {
  bool present = false;         // manifest.json existed and parsed
  std::string version, command_line, scene_file, scene_hash, host, resolved_scene;
  long long seed = -1, spp = -1;
  int width = 0, height = 0;
  std::map<int, ManifestFrame> frames;  // by frame number
};

ShotManifest read_manifest(const std::filesystem::path& shot_dir);

// output.preview_exposure of the manifest's resolved scene (stops), if it says.
std::optional<double> manifest_preview_exposure(const ShotManifest& m);

}  // namespace facefarm
