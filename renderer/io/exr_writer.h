#pragma once
// Writes one frame as an OpenEXR file, atomically: the pixels go to a hidden temporary
// name in the same folder (not ending in .exr), are flushed, and the file is renamed
// into place. A killed render therefore never leaves a file that looks finished.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "anim/core/atomic_file.h"  // temporary_path_for
#include "renderer/core/image.h"

namespace facefarm {

struct ExrOptions {
  std::string compression = "zip";  // "zip" | "piz" | "dwaa" | "none"
  // Colour channels (R G B A, albedo.*) as half floats, data AOVs (N, Z, P, material,
  // samples, variance) always float32; false: every channel float32.
  bool half = true;
  // String metadata, written as EXR header attributes ("facefarm:frame", ...).
  std::vector<std::pair<std::string, std::string>> metadata;
};

// R, G, B, A and albedo.*: the channels written as half when ExrOptions::half is set.
bool is_colour_channel(const std::string& name);

// Throws std::runtime_error when the file cannot be written (disk full, permissions);
// the temporary is removed and `final_path` is left as it was.
void write_exr_atomic(const std::filesystem::path& final_path, const Image& image,
                      const ExrOptions& options);

// Removes temporaries (".<stem>.*.tmp-<host>-<pid>", files or folders) left in `dir` by
// killed processes: frames named `stem.*`, videos `stem.mp4`, ...; this host's are kept
// while their pid lives, another host's until untouched for 24 hours.
void remove_stale_temporaries(const std::filesystem::path& dir, const std::string& stem);

}  // namespace facefarm
