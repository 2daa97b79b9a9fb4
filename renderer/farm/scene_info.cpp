#include "renderer/farm/scene_info.h"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "anim/rig/face_pipeline.h"
#include "renderer/trace/frame_renderer.h"
#include "renderer/core/progress.h"
#include "renderer/farm/worker_identity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

namespace facefarm {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The measured basis of the render-time estimate.
struct CostProbe {
  int width = 0, height = 0, spp = 0;  // the probe image
  std::uint64_t paths = 0;             // camera samples traced by the probe
  double render_seconds = 0;           // wall time of the probe render
  double samples_per_second = 0;
  double pose_seconds = 0;             // posing the face and updating the BVH, per frame
};

// Renders a small image of the real scene (same camera, lights, materials, the face at
// `frame`) at the scene's settings, on the scene's threads, and times it. The image keeps
// the aspect ratio, has enough tiles to keep every thread busy, and is grown until the
// render takes ~0.3 s so the timing is not noise; spp is capped at 16 (the cost of a
// sample does not depend on how many a pixel gets), adaptive sampling is off (so the
// estimate is an upper bound for scenes that use it).
CostProbe measure_cost(const SceneSpec& scene, anim::FacePipeline& face, int frame, unsigned threads) {
  CostProbe p;
  const double aspect = double(scene.render.width) / scene.render.height;
  SceneSpec probe = scene;
  probe.render.spp = std::min(scene.render.spp, 16);
  probe.render.adaptive_threshold = 0;
  probe.render.tile_size = 8;
  double pixels = std::max(64.0 * 4 * threads, 256.0);  // >= 4 tiles per thread
  const double full = double(scene.render.width) * scene.render.height;
  const double t = frame / scene.animation.fps;
  for (int attempt = 0; attempt < 4; ++attempt) {
    pixels = std::min(pixels, full);
    probe.render.height = std::max(1, int(std::lround(std::sqrt(pixels / aspect))));
    probe.render.width = std::max(1, int(std::lround(probe.render.height * aspect)));
    FrameRenderer renderer(probe);
    const auto pose_start = Clock::now();
    renderer.set_geometry(face.geometry_at(t));
    p.pose_seconds = seconds_since(pose_start);
    RenderStats stats;
    renderer.render(frame, {}, &stats);
    p.width = probe.render.width;
    p.height = probe.render.height;
    p.spp = probe.render.spp;
    p.paths = stats.camera_samples;
    p.render_seconds = stats.seconds;
    if (stats.seconds >= 0.3 || pixels >= full) break;
    pixels *= std::min(8.0, 0.4 / std::max(stats.seconds, 1e-3));
  }
  p.samples_per_second = p.paths / std::max(p.render_seconds, 1e-9);
  return p;
}

// The 1-minute load average, as the kernel reports it ("?" if unreadable).
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  return in >> one ? one : "?";
}

}  // namespace

void print_scene_info(const SceneSpec& scene, const RenderJobOptions& options, std::ostream& out) {
  // Build what a render builds (face, lights, environment map), so a scene that passes
  // `info` is one that `render` accepts.
  anim::FacePipeline face(scene.face, scene.animation);
  { const FrameRenderer renderer(scene); }
  // What a render spends before its first frame: starting, loading, parsing, building.
  const double setup_seconds = process_age_seconds();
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
  if (frames.empty()) return;
  // The estimate: frames x (posing + pixels x spp / measured samples per second), plus
  // the scene setup once; every number it rests on is printed.
  const unsigned threads = r.threads > 0 ? r.threads : std::max(1u, std::thread::hardware_concurrency());
  const int probe_frame = frames[frames.size() / 2];
  const CostProbe p = measure_cost(scene, face, probe_frame, threads);
  const double samples = double(r.width) * r.height * r.spp;
  const double per_frame = p.pose_seconds + samples / p.samples_per_second;
  const double total = setup_seconds + per_frame * frames.size();
  fmt::print(out, "estimate     ~{} ({:.1f} s) for {} frame(s) on {} thread(s), {} per frame\n",
             format_duration(total), total, frames.size(), threads, format_duration(per_frame));
  fmt::print(out, "  basis      {:.3g} samples/s measured: {} paths of frame {} at {}x{}, {} spp in {:.2f} s; "
                  "{}x{} = {} pixels x {} spp = {:.3g} samples per frame; posing + BVH update {:.3f} s per frame; "
                  "scene setup {:.2f} s; load average {} (a busy machine measures, and renders, slower){}\n",
             p.samples_per_second, p.paths, probe_frame, p.width, p.height, p.spp, p.render_seconds, r.width,
             r.height, r.width * r.height, r.spp, samples, p.pose_seconds, setup_seconds, load_average(),
             r.adaptive_threshold > 0 ? "; adaptive sampling will take fewer samples (an upper bound)" : "");
}

}  // namespace facefarm
