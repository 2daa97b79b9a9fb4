#pragma once
// Tolerant reading of a shot folder's manifest.json for the finishing steps (report,
// encode): a missing or unreadable manifest is not an error, it only means the frame
// status is unknown and is taken from the files on disk instead. The format and the
// strict reader are manifest.h's.
#include <filesystem>
#include <optional>

#include "renderer/farm/manifest.h"

namespace facefarm {

struct ShotManifest : Manifest {
  bool present = false;  // manifest.json existed and read
};

ShotManifest read_shot_manifest(const std::filesystem::path& shot_dir);

// output.preview_exposure of the manifest's resolved scene (stops), if it says.
std::optional<double> manifest_preview_exposure(const ShotManifest& m);
// The shot's output.tone_map ("filmic" | "srgb"), when its resolved scene says.
std::optional<std::string> manifest_tone_map(const ShotManifest& m);

}  // namespace facefarm
