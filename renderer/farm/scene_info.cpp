#include "renderer/farm/scene_info.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "anim/rig/face_pipeline.h"
#include "renderer/trace/frame_renderer.h"
#include "renderer/core/progress.h"

#include <thread>

namespace facefarm {

namespace {
// Paths traced per second per core on this project's reference machine for the default
// head scene, used only for the rough estimate (see README, Benchmarks).
constexpr double kSamplesPerSecondPerCore = 2.0e5;
}  // namespace

void print_scene_info(const SceneSpec& scene, const RenderJobOptions& options, std::ostream& out) {
  // Build what a render builds (face, lights, environment map), so a scene that passes
  // `info` is one that `render` accepts.
  anim::FacePipeline face(scene.face, scene.animation);
  const FrameRenderer renderer(scene);
  const auto frames = job_frames(scene, options);
  const auto st = face.stats();
  const auto& r = scene.render;
  fmt::print(out, "scene        {}  (hash {})\n", scene.source_file.string(), scene.source_hash);
  fmt::print(out, "timeline     {} segment(s), {:.3f} s at {} fps, tables {}\n",
             scene.animation.timeline.size(), face.duration_seconds(), scene.animation.fps,
             face.tables_hash());
  for (std::size_t i = 0; i < scene.animation.timeline.size(); ++i) {
    const auto& seg = scene.animation.timeline[i];
    std::string target;
    for (const auto& c : seg.target)
      target += (target.empty() ? "" : " + ") + fmt::format("{}{}", c.weight == 1 ? "" : fmt::format("{}*", c.weight),
                                                            c.emotion.empty() ? "AU" + c.action_unit : c.emotion);
    fmt::print(out, "  [{}] {:<7} {:>7.3f} s  alpha {}  {}\n", i, seg.kind, seg.duration_s, seg.alpha,
               seg.kind == "hold" ? "" : (target.empty() ? "neutral" : target));
  }
  fmt::print(out, "face         {}  cage {} vertices / {} faces, render {} vertices / {} triangles "
                  "(subdivision level {}), {} bones, 1 face unit = {:.1f} mm\n",
             scene.face.source, st.cage_vertices, st.cage_faces, st.render_vertices,
             st.render_triangles, scene.face.subdivision_level, st.bones, st.reference_length_m * 1000);
  fmt::print(out, "frames       {} frame(s){}\n", frames.size(),
             frames.empty() ? "" : fmt::format(", {}..{}", frames.front(), frames.back()));
  fmt::print(out, "render       {}x{}, {} spp, max depth {}, seed {}, {} light(s), environment {}\n",
             r.width, r.height, r.spp, r.max_depth, r.seed, scene.lights.size(), scene.environment.type);
  if (!frames.empty()) {
    fmt::print(out, "output       {} .. {}\n", frame_path(scene, frames.front()).string(),
               frame_path(scene, frames.back()).string());
  }
  const double samples = double(r.width) * r.height * r.spp * frames.size();
  const unsigned cores = r.threads > 0 ? r.threads : std::max(1u, std::thread::hardware_concurrency());
  fmt::print(out, "estimate     {:.3g} camera samples, roughly {} on {} core(s)\n", samples,
             format_duration(samples / (kSamplesPerSecondPerCore * cores)), cores);
}

}  // namespace facefarm
