#pragma once
// One shot's render on this machine: which frames, where they go, and the loop
// pose -> mesh -> Embree update -> render -> film -> EXR, with resume.
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/farm/frame_range.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

struct RenderJobOptions {
  std::string frames;         // "" = scene's output.frames or the whole timeline
  std::string chunk;          // "" = all, else "K/N"
  bool overwrite = false;     // re-render frames whose file exists
  std::string command_line;   // recorded in metadata
  bool export_trajectories = true;  // trajectory CSVs and plots next to the frames
};

// The frames the shot is meant to have (--frames, output.frames or the whole timeline),
// before --chunk: what `facefarm status` checks a shot against.
std::vector<int> shot_frames(const SceneSpec& scene, const RenderJobOptions& options);
// The frames a job covers (after --frames and --chunk).
std::vector<int> job_frames(const SceneSpec& scene, const RenderJobOptions& options);
// output/<shot>
std::filesystem::path shot_dir(const SceneSpec& scene);
// output/<shot>/<name>.<frame:04>.exr
std::filesystem::path frame_path(const SceneSpec& scene, int frame);

// Renders the job; returns the number of frames rendered. Throws InputError for input
// problems found before anything is written, std::runtime_error for failures.
int run_render_job(const SceneSpec& scene, const RenderJobOptions& options);

}  // namespace facefarm
