#pragma once
// A job of several shots of one scene (a batch of emotions, a parameter sweep) in one
// folder <output.directory>/<job>/<shot>/: rendering every shot through the frame
// pipeline (run_render_job, with resume and --chunk), then finishing the job from
// what is on disk: per shot an MP4 and the trajectory plots, for the job a labelled
// contact sheet, a grid video, an optional overlay plot, and the HTML report.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "renderer/farm/contact_sheet.h"
#include "renderer/farm/render_job.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

struct JobShot {
  std::string name;    // folder name inside the job folder (a safe file name)
  std::string label;   // printed under its cell ("joy"; "alpha = 0.5\nto = fear")
  std::vector<std::pair<std::string, std::string>> params;  // key, value: the report's table
  SceneSpec scene;     // resolved: output.directory = the job folder, output.shot = name
  int row = 0, col = 0;  // its cell on the contact sheet and in the grid video
};

struct ShotJob {
  std::string kind;                 // "batch" | "sweep" | "render" (for messages and the report)
  std::string title;                // printed on the sheet and the report
  std::filesystem::path dir;        // the job folder
  std::vector<JobShot> shots;
  SheetLayout layout;               // rows, cols, headers of the sheet and the grid video
  int video_cols = 0;               // grid video: 0 = the sheet's layout, else shots in order, this many a row
  bool neutral_cell = false;        // batch: cell 0 of the sheet is the rest pose (frame 0 of shot 0)
  int sheet_frame = -1;             // frame of the contact sheet; -1 = each shot's apex
  std::vector<std::string> overlay_bones;  // sweep: bones overlaid across points in one plot
  bool sheet_and_grid = true;       // false (one shot): no contact sheet, no grid video
  std::string command_line;
};

struct ShotJobOptions {
  RenderJobOptions render;  // frames, chunk, overwrite, command line
  bool render_frames = true;  // false: --finish-only
  bool finish = true;         // false: --no-finish
};

// The frame at the end of the first segment that moves to a non-neutral target (the
// expression's apex), in frames of the scene's fps; 0 when there is none.
int apex_frame(const SceneSpec& scene);

// Renders (unless options.render_frames is false) and finishes (unless options.finish is
// false, or a --chunk was given: the finishing then belongs to a --finish-only run after
// all chunks). Returns the number of frames rendered.
int run_shot_job(const ShotJob& job, const ShotJobOptions& options);

// Only the finishing (videos, sheet, plots, report) from the frames on disk.
void finish_shot_job(const ShotJob& job, const ShotJobOptions& options);

// `render --finish-only`: the job of one shot whose folder is also the job folder (its
// index.html sits beside the frames); finishing writes the shot's MP4, its trajectory
// plots (unless the render options turn them off) and the report.
ShotJob single_shot_job(const SceneSpec& scene, const std::string& command_line);

// A scene override setting a string key: key="value" with TOML quoting.
std::string string_override(const std::string& key, const std::string& value);

}  // namespace facefarm

namespace facefarm {

// The scene of one shot of a job: the file with the user's --set overrides, then
// `extra` (the shot's own values), then output.directory = job_dir, output.shot = name.
SceneSpec load_shot_scene(const std::filesystem::path& scene_file, const std::vector<std::string>& sets,
                          const std::vector<std::string>& extra, const std::filesystem::path& job_dir,
                          const std::string& name);

// The job folder of a scene: <output.directory>/<output.shot>.
std::filesystem::path job_folder(const SceneSpec& scene);

}  // namespace facefarm
