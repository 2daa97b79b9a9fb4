#pragma once
// Renders frames of one shot: the Embree scene, lights, camera and integrator are built
// once from the SceneSpec; per frame the face geometry is updated (refit) and the image
// rendered. The image is a pure function of (scene, geometry, seed, frame): independent
// of thread count and tile order, bit for bit.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "anim/rig/frame_mesh.h"
#include "renderer/core/image.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

struct TracedQuery;  // embree_scene.h

struct RenderStats {
  std::uint64_t camera_samples = 0;
  std::uint64_t rays = 0;            // all rays traced (camera, bounce, shadow)
  std::uint64_t nonfinite_samples = 0;  // NaN/Inf samples discarded (never accumulated)
  // Subsurface walks lost because they left their mesh through an opening no walk cap
  // closes (the energy they carried is missing from the image; the mesh's cap warnings
  // at scene build say where). Counted process-wide, so exact while one frame renders.
  std::uint64_t leaked_walks = 0;
  double seconds = 0;                // wall time of render()
  double focus_distance_m = 0;       // the focus distance used (after autofocus)
  bool refit = false;                // the last set_geometry() refit instead of rebuilding
};

// Called from the rendering threads' coordinator with (tiles done, tiles total).
using RenderProgress = std::function<void(int done, int total)>;

class FrameRenderer {
 public:
  // Throws InputError for scene content that only the renderer can check (e.g. an
  // unreadable environment map) and std::runtime_error for Embree failures.
  explicit FrameRenderer(const SceneSpec& scene);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // Replaces the face geometry. Same topology as last time: vertex buffers are updated
  // and the BVH refit; otherwise the geometry is rebuilt.
  void set_geometry(const anim::FrameGeometry& geometry);
  // Deformation motion blur: the geometry at shutter open and close (same topology);
  // each camera sample gets its own time in between. With render.shutter = 0 `close`
  // is ignored and this is set_geometry(open), bit for bit.
  void set_motion_geometry(const anim::FrameGeometry& open, const anim::FrameGeometry& close);

  // Renders frame `frame` (its index feeds the sampler seed). Channels: R G B A, then
  // the AOVs the scene asks for (albedo.R/G/B, N.X/Y/Z, Z, P.X/Y/Z, material, samples,
  // variance). Pixel values are linear scene-referred radiance.
  Image render(int frame, const RenderProgress& progress = {}, RenderStats* stats = nullptr);

  // Overrides render.threads (0 = all cores); the image does not change with it.
  void set_thread_count(int threads);

  // Benchmarks: the ray queries of the following renders are appended to *log (render
  // with one thread while recording); nullptr stops.
  void record_queries(std::vector<TracedQuery>* log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facefarm
