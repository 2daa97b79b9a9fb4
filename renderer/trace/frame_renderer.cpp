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

namespace facefarm {

namespace {

Material make_material(const MaterialSpec& spec) {
  Material m;
  m.name = spec.name;
  m.emission = to_rgbf(spec.emission);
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
  return m;
}

// How many non-finite samples are reported individually before only being counted.
constexpr int kNonfiniteLogLimit = 5;

// Adaptive sampling's second estimate: the luminance means of a pixel's even and odd
// samples, and how many of each were non-zero.
constexpr int kAdaptiveMinNonzero = 4;
struct AdaptiveHalves {
  double mean[2] = {0, 0};
  int count[2] = {0, 0}, nonzero[2] = {0, 0};
  void add(int sample_index, double lum) {
    const int h = sample_index & 1;
    ++count[h];
    mean[h] += (lum - mean[h]) / count[h];
    nonzero[h] += lum != 0.0;
  }
  bool enough_nonzero() const { return nonzero[0] >= kAdaptiveMinNonzero && nonzero[1] >= kAdaptiveMinNonzero; }
};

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
  settings.mis = rs.mis;
  const Integrator integrator(im.embree, im.lights, im.environment, im.materials, settings);
  const float clamp_luminance = static_cast<float>(rs.clamp);
  // Adaptive sampling: after min_samples, every 8 samples, a pixel stops once its error
  // estimate is below threshold × (mean + 0.01). The estimate is the larger of the
  // standard error of the mean luminance and half the difference between the means of
  // the even and the odd samples (Cycles' half buffer: for symmetric noise that
  // difference is independent of the pixel's mean, so stopping on it does not pull the
  // mean). A pixel never stops before each half has kAdaptiveMinNonzero samples with
  // non-zero luminance: a run of zeros (a small emitter not yet found) estimates no
  // error at all. The decision uses the pixel's own samples only, so determinism is kept;
  // the sampler's prefixes are stratified, so a pixel stopped at N samples is as good
  // as an N-spp render.
  const double adaptive_threshold = rs.adaptive_threshold;
  const int min_samples = std::min(spp, std::max(16, spp / 8));

  Image image(width, height, im.layout.channels);
  const AovLayout& L = im.layout;
  const int tile = rs.tile_size;
  const int tiles_x = (width + tile - 1) / tile, tiles_y = (height + tile - 1) / tile;
  const int tiles = tiles_x * tiles_y;
  std::atomic<std::uint64_t> total_rays{0}, nonfinite{0}, camera_samples{0};
  int tiles_done = 0;
  std::mutex report_mutex;

  auto render_pixel = [&](int x, int y, std::uint64_t* rays, std::uint64_t* samples_taken) {
    // Per-pixel accumulation in a fixed sample order: the pixel is a function of its own
    // samples only.
    Rgbf sum;
    double coverage = 0, lum_mean = 0, lum_m2 = 0;
    int accepted = 0, taken = 0;
    AdaptiveHalves halves;
    Rgbf albedo_sum;
    Vec3f normal_sum, position_sum;
    double depth_sum = 0;
    int surface_hits = 0, material = -1;
    float best_offset = INFINITY;
    for (int s = 0; s < spp; ++s) {
      ++taken;
      PixelSampler sampler(rs.seed, frame, x, y, s);
      const Point2f offset = im.filter.sample(sampler.get_2d());
      const Point2f lens = sampler.get_2d();
      Ray ray = camera.generate_ray(static_cast<float>(x) + 0.5f + offset.x,
                                    static_cast<float>(y) + 0.5f + offset.y, lens);
      if (im.moving) {
        // The sample's time within the shutter, from a dimension of its own.
        sampler.set_dimension(kTimeDimension);
        ray.time = sampler.get_1d();
      }
      PrimaryHit primary;
      Rgbf value = integrator.trace(ray, sampler, &primary, rays);
      if (!is_finite(value)) {
        // Never accumulated: counted, and the first few reported with pixel and sample.
        const std::uint64_t n = nonfinite.fetch_add(1);
        if (n < kNonfiniteLogLimit) {
          std::lock_guard<std::mutex> lock(report_mutex);
          std::fprintf(stderr, "facefarm: warning: frame %d pixel (%d, %d) sample %d: non-finite radiance "
                       "(%g, %g, %g) discarded\n", frame, x, y, s, value.x, value.y, value.z);
        }
        continue;
      }
      if (clamp_luminance > 0) {
        const float lum = luminance(value);
        if (lum > clamp_luminance) value *= clamp_luminance / lum;
      }
      ++accepted;
      sum += value;
      // Welford's running variance of the sample luminance.
      const double lum = luminance(value);
      const double delta = lum - lum_mean;
      lum_mean += delta / accepted;
      lum_m2 += delta * (lum - lum_mean);
      if (primary.surface || primary.light) coverage += 1;
      halves.add(s, lum);
      // The error estimate: the larger of the standard error of the mean and Cycles'
      // half-buffer difference |mean − mean of the even samples| = |even − odd| / 2.
      const double error =
          std::max(std::sqrt(lum_m2 / (accepted - 1) / accepted), 0.5 * std::abs(halves.mean[0] - halves.mean[1]));
      const bool converged =
          adaptive_threshold > 0 && s + 1 >= min_samples && (s + 1) % 8 == 0 && accepted > 1 &&
          halves.enough_nonzero() && error <= adaptive_threshold * (lum_mean + 0.01);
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
      if (converged) break;
    }
    *samples_taken += static_cast<std::uint64_t>(taken);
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

  auto render_tiles = [&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles, 1),
        [&](const tbb::blocked_range<int>& range) {
          std::uint64_t rays = 0, samples = 0;
          for (int t = range.begin(); t != range.end(); ++t) {
            const int x0 = (t % tiles_x) * tile, y0 = (t / tiles_x) * tile;
            for (int y = y0; y < std::min(height, y0 + tile); ++y)
              for (int x = x0; x < std::min(width, x0 + tile); ++x) render_pixel(x, y, &rays, &samples);
            if (progress) {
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
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->focus_distance_m = camera.focus_distance();
    stats->refit = im.last_refit;
  }
  return image;
}

}  // namespace facefarm
