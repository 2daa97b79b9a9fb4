#pragma once
// Unidirectional path tracer: next-event estimation at every scattering vertex, combined
// with BSDF sampling by multiple importance sampling (power heuristic), Russian roulette
// from rr_start_depth on, at most max_depth scattering vertices (1 = direct light only).
// With MIS off, light sources are reached only by next-event estimation past the camera
// ray (each strategy alone is unbiased; MIS on/off converge to the same mean). Where a
// skin's subsurface walk leaves the skin, NEE alone counts the direct light (docs/skin.md).
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/trace/bsdfs.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/environment.h"
#include "renderer/trace/eye_pattern.h"
#include "renderer/trace/hair_bsdf.h"
#include "renderer/trace/lights.h"
#include "renderer/trace/sampler.h"

namespace facefarm {

struct Material {
  std::string name;
  Bsdf bsdf;
  Rgbf emission;  // radiance emitted by the surface, both sides (W·sr⁻¹·m⁻²); no NEE
  // Skin (bsdf.type == SkinSpecular): the specular layer over a random walk inside the
  // hit mesh (skin.h) with these mean free paths (metres, per channel).
  bool subsurface = false;
  Rgbf mean_free_path_m{1.2e-3f, 0.5e-3f, 0.25e-3f};
  // Hair (hits on strands): the fibre BSDF's parameters; `bsdf` is unused there.
  HairParameters hair;
  // Procedural detail made by code (eye_pattern.h): the albedo times an iris or sclera
  // pattern in the nearest eye's frame.
  EyePattern pattern = EyePattern::None;
  // Shadow rays pass through this material (the cornea). Light reached by a path that
  // crossed it after a scattering vertex is then counted by that vertex's next-event
  // estimate alone (MIS weight 1), never twice: see docs/eyes.md.
  bool shadow_transparent = false;
  // Pores (skin_detail.h): normal perturbation slope amplitude (0 = off) and feature
  // size in metres.
  float bump = 0.0f;
  float bump_scale_m = 0.35e-3f;
};

struct PathSettings {
  int max_depth = 8;
  int rr_start_depth = 3;
  bool mis = true;
  // Subsurface walks traced at a camera-visible skin point: 3 (one per hero channel) or 1
  // (hero chosen at random); deeper skin vertices always take one.
  int skin_camera_walks = 3;
};

// What the camera ray hit first, for the AOVs. World space, metres.
struct PrimaryHit {
  bool surface = false;   // hit scene geometry
  bool light = false;     // hit an area light first
  Rgbf albedo;
  Vec3f normal, position;
  float distance = 0;     // along the camera ray
  int material = -1;
};

// Sampler dimensions used per scattering vertex when one light is chosen (fixed, so an
// event always draws the same dimensions): light choice, light point (2), lobe choice,
// direction (2), roulette. With every light sampled: a light point (2) per emitter, then
// lobe, direction (2) and roulette. A skin vertex uses a second group of the same
// layout for the walk's exit vertex, then one dimension for the walk's seed.
constexpr int kDimensionsPerVertex = 7;
// Up to this many emitters NEE samples every one of them at each vertex (studio scenes:
// no selection noise between a lit key and an occluded rim); beyond it one is chosen.
constexpr std::size_t kSampleAllLightsLimit = 8;

class Integrator {
 public:
  Integrator(const EmbreeScene& scene, const std::vector<AreaLight>& lights, const Environment& environment,
             const std::vector<Material>& materials, PathSettings settings);

  // Radiance along the camera ray (linear RGB). *rays counts every ray traced.
  Rgbf trace(Ray ray, PixelSampler& sampler, PrimaryHit* primary, std::uint64_t* rays) const;

  // Probability of choosing light i (i == lights.size() is the environment) for NEE.
  float light_choice_probability(std::size_t i) const;
  bool other_light_blocks(std::size_t li, const Vec3f& origin, const Vec3f& dir, float tmax) const;

 private:
  struct NeeVertex;
  struct NeeRandom;
  // Light reaching vertex v directly by next-event estimation (every emitter, or one
  // chosen), times the BSDF and MIS weight, over the light's density. time: the path's
  // shutter time.
  Rgbf direct_light(const NeeVertex& v, NeeRandom& random, float time, std::uint64_t* rays) const;
  NeeVertex walk_exit_vertex(const SurfaceHit& exit) const;
  // The analytic light a ray meets first before *t_closest (its index, or -1); on a hit
  // *t_closest becomes its distance (metres) and *radiance its emitted radiance.
  int closest_light(const Ray& ray, float* t_closest, Rgbf* radiance) const;
  // Light reaching skin vertex v through its specular lobes, by one direction sampled from
  // them (MIS-weighted against direct_light): the estimator of a sharp lobe's highlight
  // that NEE alone samples poorly. Emitters and the environment only.
  Rgbf lobe_light_sample(const NeeVertex& v, NeeRandom& random, float time, std::uint64_t* rays) const;

  const EmbreeScene& scene_;
  const std::vector<AreaLight>& lights_;
  const Environment& environment_;
  const std::vector<Material>& materials_;
  PathSettings settings_;
  Distribution1D light_choice_;
  bool has_emitters_ = false;
  std::vector<std::size_t> emitters_;   // indices with power > 0 (lights, then environment)
  bool sample_all_lights_ = false;
  int dimensions_per_vertex_ = kDimensionsPerVertex;
  // Dimensions per path depth: one vertex group, or with skin in the scene two (the
  // entry and the walk's exit vertex) plus the walk's seed.
  int dimensions_per_depth_ = kDimensionsPerVertex;
};

}  // namespace facefarm
