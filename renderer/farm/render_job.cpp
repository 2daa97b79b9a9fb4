#include "renderer/farm/render_job.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "anim/rig/face_pipeline.h"
#include "anim/model/timeline.h"
#include "renderer/core/progress.h"
#include "renderer/farm/interrupt.h"
#include "renderer/farm/trajectory_export.h"
#include "renderer/io/exr_writer.h"
#include "renderer/io/preview.h"
#include "renderer/trace/frame_renderer.h"

namespace facefarm {

std::vector<int> job_frames(const SceneSpec& scene, const RenderJobOptions& options) {
  std::vector<int> frames;
  if (!options.frames.empty()) {
    frames = parse_frame_range(options.frames, "--frames");
  } else if (!scene.output.frames.empty()) {
    frames = parse_frame_range(scene.output.frames, "output.frames");
  } else {
    // The whole timeline, from the spec alone: no face needs to be built to know it.
    double duration = 0;
    for (const auto& s : scene.animation.timeline) duration += s.duration_s;
    const int last = last_timeline_frame(duration, scene.animation.fps);
    for (int f = 0; f <= last; ++f) frames.push_back(f);
  }
  if (!options.chunk.empty()) {
    const ChunkSpec chunk = parse_chunk(options.chunk);
    const std::size_t all = frames.size();
    frames = frames_of_chunk(frames, chunk);
    // A farm task with no frame is a mis-sized job array, not a success.
    if (frames.empty())
      throw InputError({}, "--chunk", fmt::format("chunk {}/{} of {} frame(s) is empty; expected N <= {}", chunk.index,
                                                  chunk.count, all, all));
  }
  return frames;
}

std::filesystem::path frame_path(const SceneSpec& scene, int frame) {
  return scene.output.directory / scene.output.shot /
         fmt::format("{}.{:04}.exr", scene.output.name, frame);
}

namespace {

// The bone trajectories of the whole shot, as CSV and figures, beside its frames; of a
// chunked farm job only the first chunk writes them, so tasks never race. A resumed job
// with nothing left to render still writes them if they are missing.
void export_trajectories_if_wanted(const SceneSpec& scene, const RenderJobOptions& options,
                                   const anim::FacePipeline& face, bool only_if_missing) {
  if (!options.export_trajectories) return;
  if (!options.chunk.empty() && parse_chunk(options.chunk).index != 1) return;
  const std::filesystem::path dir = scene.output.directory / scene.output.shot;
  if (only_if_missing && std::filesystem::exists(dir / "trajectory.csv")) return;
  const auto result = export_job_trajectories(face.timeline(), dir, scene.output.shot);
  if (!result.warning.empty()) std::fprintf(stderr, "facefarm: warning: %s\n", result.warning.c_str());
}

// A shot folder that is a symbolic link must stay inside the output root: a link planted
// in a shared output tree must not redirect a job's frames elsewhere (InputError).
void check_shot_folder_confined(const SceneSpec& scene) {
  namespace fs = std::filesystem;
  const fs::path root = scene.output.directory, dir = root / scene.output.shot;
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(dir, ec))) return;
  const fs::path target = fs::weakly_canonical(dir, ec), real_root = fs::weakly_canonical(root, ec);
  const auto [root_end, target_it] = std::mismatch(real_root.begin(), real_root.end(), target.begin(), target.end());
  if (root_end != real_root.end() || target == real_root)
    throw InputError({dir.string(), 0, 0}, "output.shot",
                     "the shot folder is a symbolic link to \"" + target.string() + "\", outside the output root \"" +
                         real_root.string() + "\"; refusing to write there");
}

// Creates the shot folder and proves it writable before any rendering work, so a
// read-only or missing mount fails in a second, not after the first frame's render.
void prepare_shot_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder " + dir.string() + ": " + ec.message());
  const std::filesystem::path probe = dir / (".facefarm-write-test-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const bool ok = fd >= 0 && ::write(fd, "x", 1) == 1;
  const int err = errno;
  if (fd >= 0) ::close(fd);
  ::unlink(probe.c_str());
  if (!ok) throw std::runtime_error("cannot write to the output folder " + dir.string() + ": " + std::strerror(err));
}

// Temporaries of killed processes: frames, previews, trajectory CSVs and plots.
void remove_stale_temporaries_of_shot(const SceneSpec& scene) {
  const std::filesystem::path dir = scene.output.directory / scene.output.shot;
  for (const std::string& stem : {scene.output.name, std::string("trajectory"), std::string("trajectory_segments")})
    remove_stale_temporaries(dir, stem);
}

}  // namespace

int run_render_job(const SceneSpec& scene, const RenderJobOptions& options) {
  // Everything that can reject the input is built before the first file is touched.
  const std::vector<int> frames = job_frames(scene, options);
  anim::FacePipeline face(scene.face, scene.animation);
  FrameRenderer renderer(scene);
  check_shot_folder_confined(scene);
  const InterruptGuard interrupt_guard;  // SIGINT/SIGTERM: abandon the frame, unwind

  std::vector<int> todo;
  ProgressReporter progress(static_cast<int>(frames.size()));
  for (int f : frames) {
    if (!options.overwrite && std::filesystem::exists(frame_path(scene, f)))
      progress.skipped(f, "exists (use --overwrite to render it again)");
    else
      todo.push_back(f);
  }
  const std::filesystem::path dir = scene.output.directory / scene.output.shot;
  if (todo.empty()) {
    if (options.export_trajectories) {
      prepare_shot_folder(dir);
      remove_stale_temporaries_of_shot(scene);
    }
    export_trajectories_if_wanted(scene, options, face, /*only_if_missing=*/true);
    return 0;
  }

  prepare_shot_folder(dir);
  remove_stale_temporaries_of_shot(scene);

  ProgressReporter render_progress(static_cast<int>(todo.size()));
  const int total = static_cast<int>(todo.size());
  for (std::size_t i = 0; i < todo.size(); ++i) {
    const int f = todo[i], finished = static_cast<int>(i);
    throw_if_interrupted(-1, finished, total);
    const double t = f / scene.animation.fps;
    render_progress.begin_frame(static_cast<int>(i + 1), f);
    const auto start = std::chrono::steady_clock::now();

    if (scene.render.shutter > 0) {
      // Centred shutter, clamped to the shot (the face holds still outside it).
      const double half = 0.5 * scene.render.shutter / scene.animation.fps;
      renderer.set_motion_geometry(face.geometry_at(std::max(0.0, t - half)), face.geometry_at(t + half));
    } else {
      renderer.set_geometry(face.geometry_at(t));
    }
    RenderStats stats;
    // Polled once per finished tile: the exception cancels the other tiles and unwinds.
    Image image = renderer.render(
        f,
        [&](int done, int tiles) {
          throw_if_interrupted(f, finished, total);
          render_progress.tiles(done, tiles);
        },
        &stats);
    throw_if_interrupted(f, finished, total);  // last poll: from here the frame is written whole

    const anim::TimelineSample s = face.sample(t);
    ExrOptions exr;
    exr.compression = scene.output.compression;
    exr.metadata = {
        {"facefarm:version", FACEFARM_VERSION},
        {"facefarm:scene", scene.source_file.string()},
        {"facefarm:scene_hash", scene.source_hash},
        {"facefarm:tables_hash", face.tables_hash()},
        {"facefarm:frame", std::to_string(f)},
        {"facefarm:time", fmt::format("{:.6f}", t)},
        {"facefarm:fps", fmt::format("{}", scene.animation.fps)},
        {"facefarm:segment", std::to_string(s.segment)},
        {"facefarm:from_state", s.from_state},
        {"facefarm:to_state", s.to_state},
        {"facefarm:segment_t", fmt::format("{:.6f}", s.t)},
        {"facefarm:alpha", fmt::format("{}", s.alpha)},
        {"facefarm:seed", std::to_string(scene.render.seed)},
        {"facefarm:spp", std::to_string(scene.render.spp)},
        {"facefarm:nonfinite_samples", std::to_string(stats.nonfinite_samples)},
        {"facefarm:render_seconds", fmt::format("{:.3f}", stats.seconds)},
        {"facefarm:command_line", options.command_line},
    };
    // The preview goes first: the EXR is the mark of a finished frame that resume trusts.
    if (scene.output.preview) {
      std::filesystem::path png = frame_path(scene, f);
      png.replace_extension(".png");
      write_png_preview(png, image, preview_tone_mapping(scene.output));
    }
    try {
      write_exr_atomic(frame_path(scene, f), image, exr);
    } catch (...) {
      // No preview of a frame that is not there (disk full, I/O error): resume redoes both.
      if (scene.output.preview) {
        std::filesystem::path png = frame_path(scene, f);
        std::error_code ec;
        std::filesystem::remove(png.replace_extension(".png"), ec);
      }
      throw;
    }

    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    render_progress.end_frame(secs, frame_path(scene, f).string());
  }
  render_progress.finish();
  throw_if_interrupted(-1, total, total);  // a rerun restores the trajectory files
  export_trajectories_if_wanted(scene, options, face, /*only_if_missing=*/false);
  return static_cast<int>(todo.size());
}

}  // namespace facefarm
