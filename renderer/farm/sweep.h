#pragma once
// `facefarm sweep`: the Cartesian grid of any scene keys (--vary KEY=V1,V2,... or the
// scene's [sweep] table), one shot folder per point named by its values, then the
// videos, a contact sheet with rows and columns by parameter, a grid video, one plot
// overlaying the chosen bones of every point, and the report (renderer/farm/shot_job.h).
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/farm/shot_job.h"

namespace facefarm {

struct SweepRequest {
  std::vector<std::string> vary;   // "KEY=V1,V2,..." (values read like --set; commas inside [] {} "" are kept)
  int sample = -1;                 // -1 = the scene's sweep.sample; 0 = all points; N = N evenly spaced points
  int frame = -2;                  // -2 = the scene's sweep.frame; -1 = the apex; else that frame
  std::vector<std::string> bones;  // overlay bones; empty = the scene's sweep.bones or the default
};

// Splits "V1,V2,..." at top-level commas.
std::vector<std::string> split_sweep_values(const std::string& text);
// A file-name-safe form of a value: letters, digits, '.', '+', '-'; anything else '_'.
std::string safe_name(const std::string& text);

// Plans the sweep (every point's scene loaded and validated; nothing written). Throws
// InputError (field "--vary", "--sample", "--bones", or the scene's sweep keys).
ShotJob plan_sweep(const std::filesystem::path& scene_file, const std::vector<std::string>& sets,
                   const SweepRequest& request, const std::string& command_line);

}  // namespace facefarm
