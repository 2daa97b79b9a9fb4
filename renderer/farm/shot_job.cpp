#include "renderer/farm/shot_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "anim/model/timeline.h"
#include "renderer/farm/encode.h"
#include "renderer/farm/report.h"
#include "renderer/farm/subprocess.h"
#include "renderer/farm/trajectory_export.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm {

namespace fs = std::filesystem;

std::string string_override(const std::string& key, const std::string& value) {
  std::ostringstream quoted;  // a TOML string literal, whatever the value holds
  quoted << toml::value<std::string>(value);
  return key + "=" + quoted.str();
}

int apex_frame(const SceneSpec& scene) {
  double t = 0;
  for (const auto& s : scene.animation.timeline) {
    t += s.duration_s;
    const bool moves = s.kind == "emotion" &&
                       std::any_of(s.target.begin(), s.target.end(), [](const anim::TargetComponentSpec& c) {
                         return !c.action_unit.empty() || (c.emotion != "neutral" && !c.emotion.empty());
                       });
    if (moves) return static_cast<int>(std::lround(t * scene.animation.fps));
  }
  return 0;
}

namespace {

fs::path shot_dir(const JobShot& s) { return s.scene.output.directory / s.scene.output.shot; }

// The frame on disk nearest to `wanted` (ties: the earlier), or nullptr.
const ShotFrame* nearest_frame(const std::vector<ShotFrame>& frames, int wanted) {
  const ShotFrame* best = nullptr;
  for (const auto& f : frames)
    if (!best || std::abs(f.frame - wanted) < std::abs(best->frame - wanted)) best = &f;
  return best;
}

void warn(const std::string& what) { std::fprintf(stderr, "facefarm: warning: %s\n", what.c_str()); }

// Per shot: its video, and its trajectory plots when the render did not leave them.
void finish_shot(const JobShot& s, const std::vector<ShotFrame>& frames, bool trajectories) {
  const fs::path dir = shot_dir(s);
  if (frames.empty()) {
    warn("shot " + s.name + " has no frames yet; no video");
    return;
  }
  VideoOptions v;
  v.fps = s.scene.animation.fps;
  v.mp4 = dir / (s.name + ".mp4");
  const ToneMapping tone = preview_tone_mapping(s.scene.output);
  write_video(static_cast<int>(frames.size()), [&](int i) { return read_display_frame(frames[i].exr, tone); }, v);
  std::printf("wrote %s (%zu frames)\n", v.mp4.string().c_str(), frames.size());
  if (trajectories && (!fs::exists(dir / "trajectory.png") || !fs::exists(dir / "trajectory.csv"))) {
    const auto r = export_job_trajectories(anim::Timeline(s.scene.animation), dir, s.name);
    if (!r.warning.empty()) warn(r.warning);
  }
}

// Cells of the contact sheet (frame `sheet_frame` or each shot's apex) and of the grid
// video's frame i; both follow the job's layout.
struct GridImages {
  std::vector<DisplayFrame> images;  // owned; cells point into it
  std::vector<SheetCell> cells;
};

// The grid video's layout: the sheet's, or the shots in order `video_cols` a row.
SheetLayout video_layout(const ShotJob& job) {
  if (job.video_cols <= 0) return job.layout;
  SheetLayout l;
  l.title = job.layout.title;
  l.cols = job.video_cols;
  l.rows = (static_cast<int>(job.shots.size()) + l.cols - 1) / l.cols;
  return l;
}

std::size_t cell_of(const ShotJob& job, const SheetLayout& layout, std::size_t shot, bool sheet) {
  if (sheet || job.video_cols <= 0) return static_cast<std::size_t>(job.shots[shot].row) * layout.cols + job.shots[shot].col;
  return shot;
}

GridImages grid_cells(const ShotJob& job, const SheetLayout& layout, bool sheet,
                      const std::vector<std::vector<ShotFrame>>& frames, bool with_neutral,
                      const std::function<const ShotFrame*(std::size_t shot)>& pick) {
  GridImages g;
  const std::size_t n = static_cast<std::size_t>(layout.rows) * layout.cols;
  g.images.reserve(job.shots.size() + 1);
  std::vector<std::pair<std::size_t, std::size_t>> image_of_cell;  // cell, image
  g.cells.assign(n, SheetCell{});
  if (with_neutral && !frames.empty() && !frames[0].empty()) {
    g.images.push_back(read_display_frame(frames[0].front().exr, preview_tone_mapping(job.shots[0].scene.output)));
    image_of_cell.emplace_back(0, g.images.size() - 1);
    g.cells[0].label = "neutral";
  }
  for (std::size_t i = 0; i < job.shots.size(); ++i) {
    const JobShot& s = job.shots[i];
    const std::size_t cell = cell_of(job, layout, i, sheet);
    if (cell >= n) continue;
    g.cells[cell].label = s.label;
    if (const ShotFrame* f = pick(i)) {
      g.images.push_back(read_display_frame(f->exr, preview_tone_mapping(s.scene.output)));
      image_of_cell.emplace_back(cell, g.images.size() - 1);
    }
  }
  for (const auto& [cell, image] : image_of_cell) g.cells[cell].image = &g.images[image];
  return g;
}

// One plot of the chosen bones of every shot (sweep points) over time, via the script.
void write_overlay_plot(const ShotJob& job) {
  std::vector<std::string> argv;
  const std::string python = python_interpreter();
  const auto exe = find_program(python);
  std::string script = std::string(FACEFARM_SOURCE_DIR) + "/scripts/plot_trajectories.py";
  if (const char* env = std::getenv("FACEFARM_PLOT_SCRIPT")) script = env;
  if (!exe || !fs::exists(script)) {
    warn("overlay plot skipped: " + python + " or " + script + " not found");
    return;
  }
  argv = python_script_argv(*exe, script);
  std::vector<std::string> labels;
  for (const auto& s : job.shots) {
    const fs::path csv = shot_dir(s) / "trajectory.csv";
    if (!fs::exists(csv)) continue;
    argv.push_back(csv.string());
    std::string label = s.label;
    for (std::size_t at; (at = label.find('\n')) != std::string::npos;) label.replace(at, 1, "; ");
    labels.push_back(label);
  }
  if (labels.empty()) return;
  argv.push_back("--overlay");
  argv.insert(argv.end(), job.overlay_bones.begin(), job.overlay_bones.end());
  argv.push_back("--labels");
  argv.insert(argv.end(), labels.begin(), labels.end());
  argv.insert(argv.end(), {"--title", job.title, "--out", (job.dir / "trajectories_overlay").string()});
  const fs::path log = job.dir / ".overlay_plot.log";
  if (run_process(argv, log) != 0) warn("overlay plot failed: " + tail_of_file(log));
  std::error_code ec;
  fs::remove(log, ec);
}

}  // namespace

void finish_shot_job(const ShotJob& job, const ShotJobOptions& options) {
  fs::create_directories(job.dir);
  // Each shot's frames of this job (its --frames, every chunk) that are on disk.
  std::vector<std::vector<ShotFrame>> frames;
  RenderJobOptions whole = options.render;
  whole.chunk.clear();
  for (const auto& s : job.shots) {
    const std::vector<int> wanted = job_frames(s.scene, whole);
    std::vector<ShotFrame> on_disk = shot_frames(shot_dir(s));
    std::erase_if(on_disk, [&](const ShotFrame& f) {
      return !std::binary_search(wanted.begin(), wanted.end(), f.frame) || f.exr.filename() != frame_path(s.scene, f.frame).filename();
    });
    frames.push_back(std::move(on_disk));
  }
  for (std::size_t i = 0; i < job.shots.size(); ++i)
    finish_shot(job.shots[i], frames[i], options.render.export_trajectories);

  const bool any = std::any_of(frames.begin(), frames.end(), [](const auto& f) { return !f.empty(); });
  if (any && job.sheet_and_grid) {
    // Contact sheet: the apex (or the chosen frame) of every shot.
    GridImages sheet = grid_cells(job, job.layout, true, frames, job.neutral_cell, [&](std::size_t i) {
      return nearest_frame(frames[i], job.sheet_frame >= 0 ? job.sheet_frame : apex_frame(job.shots[i].scene));
    });
    const SheetGeometry geometry = sheet_geometry(sheet.cells);
    write_display_png(job.dir / "contact_sheet.png", compose_sheet(sheet.cells, job.layout, geometry));
    std::printf("wrote %s\n", (job.dir / "contact_sheet.png").string().c_str());

    // Grid video: frame i of every shot side by side (a shorter shot holds its last frame).
    const SheetLayout grid_layout = video_layout(job);
    std::size_t longest = 0;
    for (const auto& f : frames) longest = std::max(longest, f.size());
    VideoOptions v;
    v.fps = job.shots.front().scene.animation.fps;
    v.mp4 = job.dir / "grid.mp4";
    write_video(static_cast<int>(longest), [&](int i) {
      GridImages g = grid_cells(job, grid_layout, false, frames, false, [&](std::size_t s) -> const ShotFrame* {
        if (frames[s].empty()) return nullptr;
        return &frames[s][std::min<std::size_t>(i, frames[s].size() - 1)];
      });
      return compose_sheet(g.cells, grid_layout, geometry);
    }, v);
    std::printf("wrote %s (%zu frames)\n", v.mp4.string().c_str(), longest);
  } else if (!any) {
    warn(job.kind + " " + job.dir.string() + " has no frames yet; no sheet or videos");
  }
  if (!job.overlay_bones.empty()) write_overlay_plot(job);
  write_job_report(job, options);
  std::printf("wrote %s\n", (job.dir / "index.html").string().c_str());
}

int run_shot_job(const ShotJob& job, const ShotJobOptions& options) {
  int rendered = 0;
  if (options.render_frames) {
    for (std::size_t i = 0; i < job.shots.size(); ++i) {
      std::printf("%s: shot %zu/%zu %s\n", job.kind.c_str(), i + 1, job.shots.size(), job.shots[i].name.c_str());
      std::fflush(stdout);
      rendered += run_render_job(job.shots[i].scene, options.render);
    }
  }
  if (!options.finish) return rendered;
  if (options.render_frames && !options.render.chunk.empty()) {
    std::printf("%s: chunk %s rendered; run with --finish-only when every chunk is done\n", job.kind.c_str(),
                options.render.chunk.c_str());
    return rendered;
  }
  finish_shot_job(job, options);
  return rendered;
}

}  // namespace facefarm

namespace facefarm {

SceneSpec load_shot_scene(const fs::path& scene_file, const std::vector<std::string>& sets,
                          const std::vector<std::string>& extra, const fs::path& job_dir, const std::string& name) {
  std::vector<std::string> all = sets;
  all.insert(all.end(), extra.begin(), extra.end());
  all.push_back(string_override("output.directory", job_dir.string()));
  all.push_back(string_override("output.shot", name));
  SceneSpec s = load_scene(scene_file, all);
  const anim::Timeline check(s.animation);  // unknown emotions and bad tables fail here, before any render
  (void)check;
  return s;
}

ShotJob single_shot_job(const SceneSpec& scene, const std::string& command_line) {
  ShotJob job;
  job.kind = "render";
  job.title = scene.output.shot;
  job.dir = shot_dir(scene);
  job.sheet_and_grid = false;
  job.command_line = command_line;
  JobShot s;
  s.name = s.label = scene.output.shot;
  s.scene = scene;
  job.shots.push_back(std::move(s));
  job.layout.rows = job.layout.cols = 1;
  return job;
}

fs::path job_folder(const SceneSpec& scene) { return scene.output.directory / scene.output.shot; }

}  // namespace facefarm
