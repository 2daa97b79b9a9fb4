#include "renderer/trace/frame_renderer.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "renderer/trace/camera.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/environment.h"
#include "renderer/trace/film.h"
#include "renderer/trace/integrator.h"
#include "renderer/trace/lights.h"
#include "renderer/trace/sampler.h"
#include "renderer/trace/skin.h"
#include "renderer/trace/skin_slab.h"

namespace facefarm {

namespace {

Material make_material(const MaterialSpec& spec) {
  Material m;
  m.name = spec.name;
  m.emission = to_rgbf(spec.emission);
  m.pattern = spec.pattern == "iris" ? EyePattern::Iris : spec.pattern == "sclera" ? EyePattern::Sclera : EyePattern::None;
  m.shadow_transparent = spec.shadow_transparent;
  m.bump = static_cast<float>(spec.bump);
  m.bump_scale_m = static_cast<float>(spec.bump_scale_mm * 1e-3);
  Bsdf& b = m.bsdf;
  b.albedo = to_rgbf(spec.albedo);
  b.ggx.alpha = std::max(kMinAlpha, static_cast<float>(spec.roughness * spec.roughness));
  if (spec.type == "conductor") {
    b.type = BsdfType::Conductor;
    b.conductor_eta = to_rgbf(spec.eta);
    b.conductor_k = to_rgbf(spec.k);
  } else if (spec.type == "dielectric") {
    b.type = BsdfType::Dielectric;
    b.eta = static_cast<float>(spec.ior);
    // The cornea (shadow-transparent): its iris is lit by NEE, so a third of the samples
    // can go to the wet reflection and its catch light instead of to caustics.
    if (spec.shadow_transparent) b.reflect_floor = 0.35f;
  } else if (spec.type == "skin") {
    // Two specular lobes around the material's roughness (the dual-lobe split of skin
    // shaders: 0.75× and 1.3× the roughness, 85 : 15) over the random walk.
    b.type = BsdfType::SkinSpecular;
    b.skin.eta = static_cast<float>(spec.ior);
    b.skin.alpha1 = std::max(kMinAlpha, sqr(static_cast<float>(0.75 * spec.roughness)));
    b.skin.alpha2 = std::max(kMinAlpha, sqr(static_cast<float>(std::min(1.0, 1.3 * spec.roughness))));
    b.skin.lobe2_weight = 0.15f;
    m.subsurface = true;
    m.mean_free_path_m = to_rgbf(spec.mean_free_path_mm) * 1e-3f;
  } else {
    b.type = BsdfType::Diffuse;
  }
  if (spec.type == "hair") {
    // Strands get the fibre BSDF whatever `bsdf` says; a triangle with this material
    // (a part mapped to it by mistake) renders diffuse.
    m.hair.sigma_a = melanin_absorption(static_cast<float>(spec.eumelanin), static_cast<float>(spec.pheomelanin));
    m.hair.beta_m = std::max(0.02f, static_cast<float>(spec.roughness));
    m.hair.beta_n = std::max(0.02f, static_cast<float>(spec.azimuthal_roughness));
    m.hair.alpha = static_cast<float>(spec.tilt_deg * kPi / 180.0);
    m.hair.eta = static_cast<float>(spec.ior);
  }
  return m;
}

// How many non-finite samples are reported individually before only being counted.
constexpr int kNonfiniteLogLimit = 5;

// Adaptive sampling: a neighbourhood with fewer non-zero pilot samples than this gets
// the full spp (a run of zeros, a small emitter not yet found, estimates no error).
constexpr int kAdaptiveMinNonzero = 4;

}  // namespace

struct FrameRenderer::Impl {
  SceneSpec scene;
  EmbreeScene embree;
  std::vector<AreaLight> lights;
  Environment environment;
  std::vector<Material> materials;
  std::map<std::string, int> material_index;
  int part_material[static_cast<int>(anim::SurfacePart::Count)] = {};
  PixelFilter filter;
  AovLayout layout;
  int threads = 0;
  bool last_refit = false;
  bool moving = false;  // the geometry has shutter open and close time steps
  // Kept across frames: a new arena per frame would make the workers re-join each time.
  std::unique_ptr<tbb::task_arena> arena;

  explicit Impl(const SceneSpec& s)
      : scene(s), environment(s.environment),
        filter(s.render.filter, static_cast<float>(s.render.filter_radius_px)), layout(s.render.aovs),
        threads(s.render.threads) {}
};

FrameRenderer::FrameRenderer(const SceneSpec& scene) : impl_(std::make_unique<Impl>(scene)) {
  Impl& im = *impl_;
  for (const auto& l : scene.lights) im.lights.emplace_back(l);
  // Material ids are positions in the scene's (name-sorted) material table.
  for (const auto& [name, spec] : scene.materials) {
    im.material_index[name] = static_cast<int>(im.materials.size());
    MaterialSpec named = spec;
    named.name = name;
    im.materials.push_back(make_material(named));
  }
  if (im.materials.empty()) {
    MaterialSpec fallback;
    fallback.name = "default";
    im.material_index["default"] = 0;
    im.materials.push_back(make_material(fallback));
  }
  std::vector<bool> transparent, walked;
  bool subsurface = false;
  for (const Material& m : im.materials) {
    transparent.push_back(m.shadow_transparent);
    walked.push_back(m.subsurface);
    subsurface |= m.subsurface;
  }
  if (subsurface) prepare_slab_inversion();  // at setup, not inside the first frame's render

  im.embree.set_shadow_transparent_materials(transparent);
  im.embree.set_subsurface_materials(walked);
  for (int p = 0; p < static_cast<int>(anim::SurfacePart::Count); ++p) {
    const std::string part(anim::surface_part_name(static_cast<anim::SurfacePart>(p)));
    auto it = scene.part_materials.find(part);
    const std::string& mat = it != scene.part_materials.end() ? it->second : part;
    auto mi = im.material_index.find(mat);
    im.part_material[p] = mi != im.material_index.end() ? mi->second : 0;
  }
}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::set_thread_count(int threads) { impl_->threads = threads; }

void FrameRenderer::record_queries(std::vector<TracedQuery>* log) { impl_->embree.record_queries(log); }

void FrameRenderer::set_geometry(const anim::FrameGeometry& geometry) {
  Impl& im = *impl_;
  im.last_refit = im.embree.set_geometry(geometry, [&](const anim::FrameMesh&, anim::SurfacePart part) {
    return im.part_material[static_cast<int>(part)];
  });
  im.moving = false;
}

void FrameRenderer::set_motion_geometry(const anim::FrameGeometry& open, const anim::FrameGeometry& close) {
  Impl& im = *impl_;
  if (!(im.scene.render.shutter > 0)) {
    set_geometry(open);
    return;
  }
  im.last_refit = im.embree.set_motion_geometry(open, close, [&](const anim::FrameMesh&, anim::SurfacePart part) {
    return im.part_material[static_cast<int>(part)];
  });
  im.moving = true;
}

Image FrameRenderer::render(int frame, const RenderProgress& progress, RenderStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t leaked_before = leaked_walk_count();
  Impl& im = *impl_;
  const RenderSpec& rs = im.scene.render;
  const int width = rs.width, height = rs.height, spp = rs.spp;

  // Autofocus on the midpoint between the eyes (the centroid of both pupils).
  float focus = 0;
  if (im.scene.camera.autofocus_eyes) {
    Vec3f eyes;
    if (im.embree.part_centroid(anim::SurfacePart::Pupil, &eyes) ||
        im.embree.part_centroid(anim::SurfacePart::Iris, &eyes)) {
      const Camera probe(im.scene.camera, width, height);
      focus = std::max(1e-3f, dot(eyes - probe.position(), probe.forward()));
    }
  }
  const Camera camera(im.scene.camera, width, height, focus);
  PathSettings settings;
  settings.max_depth = rs.max_depth;
  settings.rr_start_depth = rs.rr_start_depth;
  settings.skin_camera_walks = rs.skin_camera_walks;
  settings.mis = rs.mis;
  const Integrator integrator(im.embree, im.lights, im.environment, im.materials, settings);
  const float clamp_luminance = static_cast<float>(rs.clamp);
  // Adaptive sampling, unbiased by construction: a pilot pass of `pilot` samples per
  // pixel on a separate sampler stream (another seed) measures each pixel's luminance
  // mean and variance; a pixel's budget is the multiple N of the pilot size
  // (pilot <= N <= spp) that brings the standard error of its mean below threshold × (mean + 0.01), with mean
  // and variance pooled over its 3×3 neighbourhood (an isolated dark pixel next to lit
  // ones keeps sampling). A neighbourhood with fewer than kAdaptiveMinNonzero non-zero
  // pilot samples gets the full spp: zeros estimate no error at all. The pixel's value is
  // then a fresh run of N samples from index 0 of the final stream, which is a stratified
  // prefix. N depends on the pilot only, which is independent of the final stream, so
  // E[value | N] is the pixel's integral for every N: no bias, whatever the rule. The
  // pilot is discarded (not in the value, not in the `samples`/`variance` AOVs; counted
  // in RenderStats::camera_samples as cost). Both passes are pure functions of the pixel
  // and its neighbours' pilot samples, so thread count and tile size do not matter.
  const double adaptive_threshold = rs.adaptive_threshold;
  const bool adaptive = adaptive_threshold > 0;
  int pilot = 1;
  while (pilot * 2 <= std::min(spp, std::max(16, spp / 8))) pilot *= 2;
  const std::uint64_t pilot_seed = rs.seed ^ 0x9e3779b97f4a7c15ull;

  Image image(width, height, im.layout.channels);
  const AovLayout& L = im.layout;
  const int tile = rs.tile_size;
  const int tiles_x = (width + tile - 1) / tile, tiles_y = (height + tile - 1) / tile;
  const int tiles = tiles_x * tiles_y;
  std::atomic<std::uint64_t> total_rays{0}, nonfinite{0}, camera_samples{0};
  int tiles_done = 0;
  std::mutex report_mutex;

  // One camera sample of pixel (x, y): nullopt-like `false` when it was non-finite
  // (never accumulated: counted, and the first few reported with pixel and sample).
  auto trace_sample = [&](std::uint64_t seed, int x, int y, int s, std::uint64_t* rays, Point2f* offset,
                          PrimaryHit* primary, Rgbf* value) {
    PixelSampler sampler(seed, frame, x, y, s);
    *offset = im.filter.sample(sampler.get_2d());
    const Point2f lens = sampler.get_2d();
    Ray ray = camera.generate_ray(static_cast<float>(x) + 0.5f + offset->x,
                                  static_cast<float>(y) + 0.5f + offset->y, lens);
    if (im.moving) {
      // The sample's time within the shutter, from a dimension of its own.
      sampler.set_dimension(kTimeDimension);
      ray.time = sampler.get_1d();
    }
    *value = integrator.trace(ray, sampler, primary, rays);
    if (!is_finite(*value)) {
      const std::uint64_t n = nonfinite.fetch_add(1);
      if (n < kNonfiniteLogLimit) {
        std::lock_guard<std::mutex> lock(report_mutex);
        std::fprintf(stderr, "facefarm: warning: frame %d pixel (%d, %d) sample %d: non-finite radiance "
                     "(%g, %g, %g) discarded\n", frame, x, y, s, value->x, value->y, value->z);
      }
      return false;
    }
    if (clamp_luminance > 0) {
      const float lum = luminance(*value);
      if (lum > clamp_luminance) *value *= clamp_luminance / lum;
    }
    return true;
  };

  // The pilot pass: per pixel, the luminance sum, sum of squares and non-zero count.
  struct PilotStats {
    double sum = 0, sum2 = 0;
    int count = 0, nonzero = 0;
  };
  std::vector<PilotStats> pilot_stats(adaptive ? static_cast<std::size_t>(width) * height : 0);
  auto pilot_pixel = [&](int x, int y, std::uint64_t* rays, std::uint64_t* samples_taken) {
    PilotStats& p = pilot_stats[static_cast<std::size_t>(y) * width + x];
    for (int s = 0; s < pilot; ++s) {
      Point2f offset;
      PrimaryHit primary;
      Rgbf value;
      if (!trace_sample(pilot_seed, x, y, s, rays, &offset, &primary, &value)) continue;
      const double lum = luminance(value);
      p.sum += lum;
      p.sum2 += lum * lum;
      ++p.count;
      p.nonzero += lum != 0.0;
    }
    *samples_taken += static_cast<std::uint64_t>(pilot);
  };
  // A pixel's final sample count: from its 3×3 neighbourhood's pilot statistics only.
  auto budget = [&](int x, int y) {
    if (!adaptive) return spp;
    PilotStats n;
    for (int yy = std::max(0, y - 1); yy <= std::min(height - 1, y + 1); ++yy)
      for (int xx = std::max(0, x - 1); xx <= std::min(width - 1, x + 1); ++xx) {
        const PilotStats& p = pilot_stats[static_cast<std::size_t>(yy) * width + xx];
        n.sum += p.sum;
        n.sum2 += p.sum2;
        n.count += p.count;
        n.nonzero += p.nonzero;
      }
    if (n.nonzero < kAdaptiveMinNonzero || n.count < 2) return spp;
    const double mean = n.sum / n.count;
    const double variance = std::max(0.0, (n.sum2 - n.sum * mean) / (n.count - 1));
    const double target = adaptive_threshold * (mean + 0.01);
    const double needed = variance / (target * target);
    // A multiple of the pilot size: under the index shuffle every aligned block of
    // `pilot` samples is itself a net, so the prefix is a union of stratified blocks.
    const double blocks = std::ceil(std::min(needed, static_cast<double>(spp)) / pilot);
    return std::clamp(static_cast<int>(blocks) * pilot, pilot, spp);
  };

  auto render_pixel = [&](int x, int y, std::uint64_t* rays, std::uint64_t* samples_taken) {
    // Per-pixel accumulation in a fixed sample order: the pixel is a function of its own
    // samples (and, adaptive, of its neighbourhood's pilot samples) only.
    Rgbf sum;
    double coverage = 0, lum_mean = 0, lum_m2 = 0;
    int accepted = 0;
    Rgbf albedo_sum;
    Vec3f normal_sum, position_sum;
    double depth_sum = 0;
    int surface_hits = 0, material = -1;
    float best_offset = INFINITY;
    const int samples = budget(x, y);
    for (int s = 0; s < samples; ++s) {
      Point2f offset;
      PrimaryHit primary;
      Rgbf value;
      if (!trace_sample(rs.seed, x, y, s, rays, &offset, &primary, &value)) continue;
      ++accepted;
      sum += value;
      // Welford's running variance of the sample luminance.
      const double lum = luminance(value);
      const double delta = lum - lum_mean;
      lum_mean += delta / accepted;
      lum_m2 += delta * (lum - lum_mean);
      if (primary.surface || primary.light) coverage += 1;
      if (primary.surface) {
        ++surface_hits;
        albedo_sum += primary.albedo;
        normal_sum += primary.normal;
        position_sum += primary.position;
        depth_sum += dot(primary.position - camera.position(), camera.forward());
        const float off2 = offset.x * offset.x + offset.y * offset.y;
        if (off2 < best_offset) {
          best_offset = off2;
          material = primary.material;
        }
      }
    }
    *samples_taken += static_cast<std::uint64_t>(samples);
    const float inv = accepted > 0 ? 1.0f / static_cast<float>(accepted) : 0.0f;
    image.at(x, y, 0) = sum.x * inv;
    image.at(x, y, 1) = sum.y * inv;
    image.at(x, y, 2) = sum.z * inv;
    image.at(x, y, 3) = static_cast<float>(coverage) * inv;
    // Surface AOVs average over the samples that hit a surface (0 where none did).
    const float inv_hits = surface_hits > 0 ? 1.0f / static_cast<float>(surface_hits) : 0.0f;
    if (L.albedo >= 0)
      for (int c = 0; c < 3; ++c) image.at(x, y, L.albedo + c) = albedo_sum[c] * inv_hits;
    if (L.normal >= 0) {
      const Vec3f n = normalize(normal_sum);
      for (int c = 0; c < 3; ++c) image.at(x, y, L.normal + c) = n[c];
    }
    if (L.depth >= 0) image.at(x, y, L.depth) = static_cast<float>(depth_sum) * inv_hits;
    if (L.position >= 0)
      for (int c = 0; c < 3; ++c) image.at(x, y, L.position + c) = position_sum[c] * inv_hits;
    if (L.material >= 0) image.at(x, y, L.material) = static_cast<float>(material);
    if (L.samples >= 0) image.at(x, y, L.samples) = static_cast<float>(accepted);
    if (L.variance >= 0)
      image.at(x, y, L.variance) = accepted > 1 ? static_cast<float>(lum_m2 / (accepted - 1) / accepted) : 0.0f;
  };

  // One pass over the tiles; progress is reported for the final pass only. The work
  // unit handed to a thread is one pixel row of a tile (units in tile order, so a thread
  // mostly works through whole tiles): with whole tiles as units a small frame (60×60:
  // 16 tiles on 2 threads) ended with one thread idle for about half a tile, a fixed
  // cost per frame. A tile counts as done when its last row is.
  const int units = tiles * tile;
  std::vector<std::atomic<int>> rows_left(static_cast<std::size_t>(tiles));
  auto run_pass = [&](auto&& pixel, bool report) {
    for (int t = 0; t < tiles; ++t)
      rows_left[static_cast<std::size_t>(t)] = std::min(tile, height - (t / tiles_x) * tile);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, units, 1),
        [&](const tbb::blocked_range<int>& range) {
          std::uint64_t rays = 0, samples = 0;
          for (int u = range.begin(); u != range.end(); ++u) {
            const int t = u / tile;
            const int x0 = (t % tiles_x) * tile, y = (t / tiles_x) * tile + u % tile;
            if (y >= height) continue;  // the bottom tiles' rows below the image
            for (int x = x0; x < std::min(width, x0 + tile); ++x) pixel(x, y, &rays, &samples);
            if (report && progress && --rows_left[static_cast<std::size_t>(t)] == 0) {
              // Counted under the lock so the callback sees 1, 2, ..., tiles in order.
              std::lock_guard<std::mutex> lock(report_mutex);
              progress(++tiles_done, tiles);
            }
          }
          total_rays += rays;
          camera_samples += samples;
        },
        tbb::simple_partitioner());
  };
  auto render_tiles = [&] {
    if (adaptive) run_pass(pilot_pixel, false);
    run_pass(render_pixel, true);
  };
  if (im.threads > 0) {
    if (!im.arena || im.arena->max_concurrency() != im.threads)
      im.arena = std::make_unique<tbb::task_arena>(im.threads);
    im.arena->execute(render_tiles);
  } else {
    render_tiles();
  }

  if (stats) {
    stats->camera_samples = camera_samples.load();
    stats->rays = total_rays.load();
    stats->nonfinite_samples = nonfinite.load();
    stats->leaked_walks = leaked_walk_count() - leaked_before;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->focus_distance_m = camera.focus_distance();
    stats->refit = im.last_refit;
  }
  return image;
}

}  // namespace facefarm
