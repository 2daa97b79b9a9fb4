#include "renderer/trace/integrator.h"

#include <algorithm>
#include <bit>

#include "renderer/core/rng.h"
#include "renderer/trace/skin.h"
#include "renderer/trace/skin_detail.h"

namespace facefarm {

Integrator::Integrator(const EmbreeScene& scene, const std::vector<AreaLight>& lights,
                       const Environment& environment, const std::vector<Material>& materials,
                       PathSettings settings)
    : scene_(scene), lights_(lights), environment_(environment), materials_(materials), settings_(settings) {
  // Choose lights by estimated power, mixed with a uniform share so that no light with a
  // small power estimate is starved. The environment's power follows pbrt:
  // π r² · 4π · mean radiance, r = the scene's bounding radius.
  const std::size_t n = lights_.size() + 1;
  std::vector<float> power(n, 0.0f);
  double total = 0;
  for (std::size_t i = 0; i < lights_.size(); ++i) total += power[i] = lights_[i].power();
  if (environment_.active()) {
    const float r = std::max(0.1f, 0.5f * length(scene_.bounds_max() - scene_.bounds_min()));
    total += power[n - 1] = kPi * r * r * 4.0f * kPi * environment_.mean_luminance();
  }
  std::size_t active = 0;
  for (std::size_t i = 0; i < n; ++i) active += (i < lights_.size() ? power[i] > 0 : environment_.active());
  std::vector<float> weights(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    const bool on = i < lights_.size() ? power[i] > 0 : environment_.active();
    if (on) weights[i] = static_cast<float>(0.9 * power[i] / total + 0.1 / static_cast<double>(active));
  }
  has_emitters_ = active > 0;
  if (has_emitters_) light_choice_ = Distribution1D(weights);
  for (std::size_t i = 0; i < n; ++i)
    if (weights[i] > 0) emitters_.push_back(i);
  sample_all_lights_ = has_emitters_ && emitters_.size() <= kSampleAllLightsLimit;
  if (sample_all_lights_)
    dimensions_per_vertex_ = std::max(kDimensionsPerVertex, 4 + 2 * static_cast<int>(emitters_.size()));
  dimensions_per_depth_ = dimensions_per_vertex_;
  for (const Material& m : materials_)
    if (m.subsurface) dimensions_per_depth_ = 2 * dimensions_per_vertex_ + 1;
}

// Analytic lights are opaque to BSDF rays (a path ends on the first one it meets), so a
// shadow ray toward light `li` must be blocked by any other light in between too;
// otherwise MIS weights of the two strategies would not sum to one there.
bool Integrator::other_light_blocks(std::size_t li, const Vec3f& origin, const Vec3f& dir,
                                    float tmax) const {
  for (std::size_t j = 0; j < lights_.size(); ++j) {
    if (j == li) continue;
    float t;
    Rgbf le;
    if (lights_[j].intersect(Ray{origin, dir, tmax}, &t, &le)) return true;
  }
  return false;
}

float Integrator::light_choice_probability(std::size_t i) const {
  if (!has_emitters_) return 0.0f;
  if (sample_all_lights_) return std::find(emitters_.begin(), emitters_.end(), i) != emitters_.end() ? 1.0f : 0.0f;
  return light_choice_.discrete_probability(i);
}

namespace {
float fraction(float x) { return x - std::floor(x); }
}  // namespace

// A scattering vertex as next-event estimation sees it (world space but wo, local).
struct Integrator::NeeVertex {
  Vec3f p, ng;            // ng on the side wo is on (two-sided reflectors are flipped)
  Frame frame;            // shading frame (a strand's own frame for hair)
  Vec3f wo;               // local
  float wo_ng = 0;        // dot(wo_world, ng)
  Bsdf bsdf;
  const HairBsdf* hair = nullptr;  // a strand: its fibre BSDF instead of bsdf
  unsigned geometry = 0, primitive = 0;
  bool shadow_transparent = false;  // the vertex's material lets shadow rays through
  float p_bsdf = 1;       // probability that the path continues by sampling the BSDF
  bool mis = true;        // false: NEE alone counts the direct light (weight 1)
};

// NEE's random numbers: the pixel sampler's dimensions, or (extra walk exits) a hashed stream.
struct Integrator::NeeRandom {
  PixelSampler* sampler = nullptr;
  std::uint64_t seed = 0, counter = 0;
  float get_1d() {
    return sampler ? sampler->get_1d()
                   : u32_to_unit_float(static_cast<std::uint32_t>(hash_values(seed, counter++) >> 32));
  }
  Point2f get_2d() {
    if (sampler) return sampler->get_2d();
    const float x = get_1d();
    return {x, get_1d()};
  }
  // Where this NEE call is in its sample (pixel, sample, dimension; a walk exit's stream),
  // drawing nothing: the shadow roulette's key.
  std::uint64_t key() const { return sampler ? sampler->sample_key() : hash_values(seed, counter, 0x4b4559u); }
};

// Where a subsurface walk leaves the skin: a Lambertian surface of albedo 1 (the walk's
// weight carries the colour), lit by NEE alone.
Integrator::NeeVertex Integrator::walk_exit_vertex(const SurfaceHit& exit) const {
  NeeVertex v;
  v.p = exit.p;
  v.ng = exit.ng;
  // The light leaving the skin sees the AU-driven wrinkles (they are shading detail,
  // not geometry, so the walk itself does not).
  Vec3f ns = exit.ns;
  if (exit.wrinkles) {
    ns = perturb_normal_by_wrinkles(ns, exit.p_reference - exit.wrinkle_origin, *exit.wrinkles, exit.wrinkle_activation);
    if (dot(ns, exit.ng) * dot(exit.ns, exit.ng) <= 0.0f) ns = exit.ns;
  }
  v.frame = Frame(ns);
  v.wo = v.frame.to_local(ns);
  v.wo_ng = dot(ns, exit.ng);
  v.bsdf.type = BsdfType::Diffuse;
  v.bsdf.albedo = Rgbf(1.0f);
  v.geometry = exit.geometry;
  v.primitive = exit.primitive;
  v.mis = false;
  return v;
}

int Integrator::closest_light(const Ray& ray, float* t_closest, Rgbf* radiance) const {
  int light_hit = -1;
  for (std::size_t i = 0; i < lights_.size(); ++i) {
    Ray r = ray;
    r.tmax = *t_closest;
    float t;
    Rgbf le;
    if (lights_[i].intersect(r, &t, &le)) {
      *t_closest = t;
      light_hit = static_cast<int>(i);
      *radiance = le;
    }
  }
  return light_hit;
}

Rgbf Integrator::lobe_light_sample(const NeeVertex& v, NeeRandom& random, float time, std::uint64_t* rays) const {
  BsdfSample bs;
  const float uc = random.get_1d();
  if (!v.bsdf.sample(v.wo, uc, random.get_2d(), &bs)) return {};
  const Vec3f wi = v.frame.to_world(bs.wi);
  if ((bs.wi.z * v.wo.z > 0) != (dot(wi, v.ng) * v.wo_ng > 0)) return {};
  const Ray ray{offset_ray_origin(v.p, v.ng, wi), wi, INFINITY, time};
  SurfaceHit hit;
  const bool has_hit = scene_.intersect(ray, &hit);
  ++*rays;
  float t_closest = has_hit ? hit.t : ray.tmax;
  Rgbf le;
  const int light_hit = closest_light(ray, &t_closest, &le);
  // Behind an opaque surface: no light; behind a shadow-transparent one NEE counts it in
  // full (direct_light's rule).
  if (light_hit >= 0) {
    const float p_light = light_choice_probability(static_cast<std::size_t>(light_hit)) *
                          lights_[static_cast<std::size_t>(light_hit)].pdf(v.p, wi, t_closest);
    return bs.weight * le * power_heuristic(bs.pdf, p_light);
  }
  if (has_hit || !environment_.active()) return {};
  const float p_light = light_choice_probability(lights_.size()) * environment_.pdf(wi);
  return bs.weight * environment_.eval(wi) * power_heuristic(bs.pdf, p_light);
}

namespace {
// One light's next-event candidate at a vertex, before its shadow ray.
struct NeeCandidate {
  std::size_t light = 0;
  Vec3f wi, wi_local;   // world and local direction to the light point
  float tmax = INFINITY;  // shadow ray length (metres)
  Rgbf unweighted;      // f · Le / p_light: the contribution if unoccluded, MIS weight 1
  float p_light = 0;    // light choice × solid-angle density
};
// A light whose unoccluded contribution is below this share of the vertex's total keeps
// its shadow ray with probability share / kShadowRouletteShare and is weighted by the
// inverse (Russian roulette, unbiased): the dim environment's rays next to a lit key.
constexpr float kShadowRouletteShare = 0.1f;
}  // namespace

Rgbf Integrator::direct_light(const NeeVertex& v, NeeRandom& random, float time, std::uint64_t* rays) const {
  const std::size_t env_index = lights_.size();
  // One point on light li, chosen with probability p_choice: false when it adds nothing
  // even unoccluded.
  auto prepare = [&](std::size_t li, float p_choice, const Point2f& u_point, NeeCandidate* c) {
    Rgbf li_radiance;
    float pdf = 0, distance = INFINITY;
    bool ok;
    if (li == env_index) {
      ok = environment_.sample(u_point, &c->wi, &li_radiance, &pdf);
    } else {
      LightSample ls;
      ok = lights_[li].sample(v.p, u_point, &ls);
      c->wi = ls.wi;
      li_radiance = ls.radiance;
      pdf = ls.pdf;
      distance = ls.distance;
    }
    if (!ok || pdf <= 0 || is_black(li_radiance)) return false;
    c->wi_local = v.frame.to_local(c->wi);
    // Shading and geometric normals must agree on reflection vs transmission (a fibre
    // scatters to every direction: no hemispheres there).
    const bool shading_reflect = c->wi_local.z * v.wo.z > 0;
    const bool geometric_reflect = dot(c->wi, v.ng) * v.wo_ng > 0;
    const Rgbf f = v.hair ? v.hair->eval(v.wo, c->wi_local)
                          : shading_reflect == geometric_reflect ? v.bsdf.eval(v.wo, c->wi_local) : Rgbf{};
    if (is_black(f)) return false;
    c->light = li;
    c->tmax = std::isfinite(distance) ? distance * (1.0f - 1e-4f) : INFINITY;
    c->p_light = p_choice * pdf;
    c->unweighted = f * li_radiance * (1.0f / c->p_light);
    return true;
  };
  // The candidate's shadow ray and MIS weight; `scale` is its roulette weight.
  auto add = [&](const NeeCandidate& c, float scale) {
    // A shadow ray from a strand starts on it and ignores it.
    const Vec3f origin = v.hair ? v.p : offset_ray_origin(v.p, v.ng, c.wi);
    ++*rays;
    bool crossed = false;
    if (scene_.occluded(origin, c.wi, c.tmax, time, &crossed, v.hair ? v.geometry : 0xffffffffu, v.primitive) ||
        other_light_blocks(c.light, origin, c.wi, c.tmax))
      return Rgbf{};
    // Through a shadow-transparent surface BSDF sampling never counts this light, so
    // NEE takes it in full.
    const bool nee_only = crossed && !v.shadow_transparent;
    const float pdf_bsdf = v.hair ? v.hair->pdf(v.wo, c.wi_local) : v.bsdf.pdf(v.wo, c.wi_local);
    const float w = v.mis && !nee_only ? power_heuristic(c.p_light, v.p_bsdf * pdf_bsdf) : 1.0f;
    return c.unweighted * (w * scale);
  };
  Rgbf sum;
  if (sample_all_lights_) {
    // Every emitter, one point each; the shadow rays of the faint ones by roulette, its
    // random number hashed from the vertex and the sample (pixel, sample index,
    // dimension), drawing no dimension (the sampler's layout is fixed).
    NeeCandidate candidates[kSampleAllLightsLimit];
    float share[kSampleAllLightsLimit];
    std::size_t n = 0;
    float total = 0;
    for (std::size_t li : emitters_) {
      if (!prepare(li, 1.0f, random.get_2d(), &candidates[n])) continue;
      total += share[n] = std::max(0.0f, luminance(candidates[n].unweighted));
      ++n;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const float keep = share[k] / (kShadowRouletteShare * total);
      if (keep >= 1.0f) {
        sum += add(candidates[k], 1.0f);
        continue;
      }
      using std::bit_cast;
      const float u = u32_to_unit_float(static_cast<std::uint32_t>(
          hash_values(random.key(), bit_cast<std::uint32_t>(v.p.x), bit_cast<std::uint32_t>(v.p.y),
                      bit_cast<std::uint32_t>(v.p.z), candidates[k].light, 0x52524e45u) >> 32));
      if (u < keep) sum += add(candidates[k], 1.0f / keep);
    }
  } else {
    const float u_light = random.get_1d();
    const Point2f u_point = random.get_2d();
    if (has_emitters_) {
      float p_choice;
      const std::size_t li = light_choice_.sample_discrete(u_light, &p_choice);
      NeeCandidate c;
      if (prepare(li, p_choice, u_point, &c)) sum += add(c, 1.0f);
    }
  }
  return sum;
}

Rgbf Integrator::trace(Ray ray, PixelSampler& sampler, PrimaryHit* primary, std::uint64_t* rays) const {
  Rgbf radiance, beta(1.0f);
  float prev_pdf = 0, eta_scale = 1;
  Vec3f prev_point;
  const std::size_t env_index = lights_.size();
  SurfaceHit hit;
  // `hit` is where a subsurface walk left the skin: shaded as a Lambertian surface of
  // albedo 1 (the walk's weight is in beta), without tracing a ray to it.
  bool walk_exit = false;
  // Shadow-transparent rule: `after_surface` once the path has left a scattering vertex
  // that is not shadow-transparent (its NEE saw through the cornea); `nee_counted` while
  // the current segment chain from that vertex has crossed a shadow-transparent surface,
  // whose light that vertex's NEE has already counted in full.
  bool after_surface = false, nee_counted = false;
  // The path left a walk's exit, whose NEE counted the direct light alone: the lights
  // this chain meets before its next opaque surface are not counted again.
  bool exit_nee_only = false;
  float exit_nee_scale = 1;  // the exit's share of the walks traced at its entry

  for (int depth = 0;;) {
    Bsdf bsdf;
    HairBsdf hair_bsdf;
    Frame hair_local;
    bool hair = false;  // a hair strand: the fibre BSDF in its own frame, no hemispheres
    Vec3f ng, ns, wo_world;
    const Material* material = nullptr;
    bool subsurface = false;  // a skin vertex: specular layer here, the walk below
    if (walk_exit) {
      bsdf.type = BsdfType::Diffuse;
      bsdf.albedo = Rgbf(1.0f);
      ng = hit.ng;
      ns = hit.ns;
      wo_world = ns;
    } else {
      // Closest of the scene geometry and the analytic lights.
      const bool has_hit = scene_.intersect(ray, &hit);
      ++*rays;
      float t_closest = has_hit ? hit.t : ray.tmax;
      Rgbf light_radiance;
      const int light_hit = closest_light(ray, &t_closest, &light_radiance);

      // Emission found by this ray: full weight from the camera, MIS-weighted against NEE
      // after a bounce, or left to NEE alone when MIS is off.
      if (light_hit >= 0) {
        if (nee_counted || exit_nee_only) break;
        if (depth == 0) {
          radiance += beta * light_radiance;
          if (primary) primary->light = true;
        } else if (settings_.mis) {
          const float p_light = light_choice_probability(static_cast<std::size_t>(light_hit)) *
                                lights_[static_cast<std::size_t>(light_hit)].pdf(prev_point, ray.dir, t_closest);
          radiance += beta * light_radiance * power_heuristic(prev_pdf, p_light);
        }
        break;
      }
      if (!has_hit) {
        if (environment_.active() && !nee_counted && !exit_nee_only) {
          if (depth == 0) {
            if (environment_.visible_to_camera()) radiance += beta * environment_.eval(ray.dir);
          } else if (settings_.mis) {
            const float p_light = light_choice_probability(env_index) * environment_.pdf(ray.dir);
            radiance += beta * environment_.eval(ray.dir) * power_heuristic(prev_pdf, p_light);
          }
        }
        break;
      }

      // Shading setup. Reflectors are two-sided: face the normals toward the viewer.
      material = &materials_[static_cast<std::size_t>(std::max(0, hit.material))];
      bsdf = material->bsdf;
      if (hit.has_vertex_colour) {
        // Vertex colours are the diffuse (or, for skin, the base) colour.
        if (bsdf.type != BsdfType::SkinSpecular) bsdf.type = BsdfType::Diffuse;
        bsdf.albedo = vmin(vmax(hit.vertex_colour, Rgbf(0.0f)), Rgbf(1.0f));
      }
      if (material->pattern != EyePattern::None) {
        if (const EyeFrame* eye = nearest_eye(scene_.eyes(), hit.p)) {
          bsdf.albedo = material->pattern == EyePattern::Iris ? iris_albedo(bsdf.albedo, *eye, hit.p)
                                                              : sclera_albedo(bsdf.albedo, *eye, hit.p);
        }
      }
      // The skin's per-vertex colour: variation by region, painted brows and lid margins.
      if (!hit.has_vertex_colour) bsdf.albedo = vmin(vmax(bsdf.albedo * hit.albedo_scale, Rgbf(0.0f)), Rgbf(1.0f));
      wo_world = -ray.dir;
      ng = hit.ng;
      ns = hit.ns;
      if (hit.hair) {
        hair = true;
        float h;
        hair_local = hair_frame(hit.tangent, hit.ns, wo_world, &h);
        hair_bsdf = HairBsdf(material->hair, h);
      } else if (material->bump != 0.0f || hit.wrinkles) {
        if (material->bump != 0.0f) ns = perturb_normal(ns, hit.p_reference, material->bump, material->bump_scale_m);
        if (hit.wrinkles)
          ns = perturb_normal_by_wrinkles(ns, hit.p_reference - hit.wrinkle_origin, *hit.wrinkles, hit.wrinkle_activation);
        // Keep the shading normal on the geometric side (grazing views).
        if (dot(ns, ng) * dot(hit.ns, ng) <= 0.0f) ns = hit.ns;
      }
      // Skin seen from outside scatters below its surface; seen from inside (an open
      // mesh, through a hole) it is a plain diffuse surface of its base colour.
      if (bsdf.type == BsdfType::SkinSpecular) {
        subsurface = material->subsurface && dot(wo_world, ng) > 0;
        if (!subsurface) bsdf.type = BsdfType::Diffuse;
      }
      if (!hair && bsdf.type != BsdfType::Dielectric && dot(wo_world, ng) < 0) {
        ng = -ng;
        ns = -ns;
      }
      if (primary && depth == 0) {
        primary->surface = true;
        primary->albedo = hair ? hair_bsdf.albedo_estimate() : bsdf.albedo_estimate();
        primary->normal = hit.ns;
        primary->position = hit.p;
        primary->distance = hit.t;
        primary->material = hit.material;
      }
      if (!is_black(material->emission) && !nee_counted) radiance += beta * material->emission;
      // The shadow-transparent rule's bookkeeping (see the flags above).
      if (material->shadow_transparent) {
        nee_counted = nee_counted || after_surface;
      } else {
        after_surface = true;
        nee_counted = false;
        exit_nee_only = false;
      }
    }

    const int vertex = depth + 1;
    if (vertex > settings_.max_depth) break;
    const int dimension = kCameraDimensions + depth * dimensions_per_depth_;
    sampler.set_dimension(walk_exit ? dimension + dimensions_per_vertex_ : dimension);
    const Frame frame = hair ? hair_local : Frame(ns);
    const Vec3f wo = frame.to_local(wo_world);
    const float wo_ng = dot(wo_world, ng);
    // Probability that the path continues by sampling `bsdf` (at a skin vertex the
    // alternative is the walk); it scales the BSDF density in the MIS weights.
    const float p_bsdf = subsurface ? clampf(fresnel_dielectric(wo.z, bsdf.skin.eta), 0.1f, 0.9f) : 1.0f;

    // Next-event estimation at this vertex: every emitter or one chosen. On a
    // shadow-transparent vertex whose chain a surface's NEE already covers, the light it
    // would scatter towards that surface is left out with the rest of the chain. At a
    // walk's exit NEE alone counts the direct light (the path continuing from it ignores
    // the lights it meets), weighted by the exit's share of the walks (exit_nee_scale).
    const bool skip_nee = material && material->shadow_transparent && nee_counted;
    if (!skip_nee) {
      NeeVertex v;
      v.p = hit.p;
      v.ng = ng;
      v.frame = frame;
      v.wo = wo;
      v.wo_ng = wo_ng;
      v.bsdf = bsdf;
      v.hair = hair ? &hair_bsdf : nullptr;
      v.geometry = hit.geometry;
      v.primitive = hit.primitive;
      v.shadow_transparent = material && material->shadow_transparent;
      // Skin's specular lobes light it by two strategies always taken: NEE and one
      // lobe sample of its own (the path's lobe-or-walk choice would leave a sharp
      // highlight's light sampling to NEE alone at p_bsdf ≥ 0.1, the white specks of a
      // grazing rim light); the path continuing by the lobes then ignores lights.
      const bool lobe_sample = subsurface && !walk_exit && settings_.mis;
      v.p_bsdf = lobe_sample ? 1.0f : p_bsdf;
      v.mis = settings_.mis && !walk_exit;
      const Rgbf weight = walk_exit ? beta * exit_nee_scale : beta;
      NeeRandom random{&sampler};
      radiance += weight * direct_light(v, random, ray.time, rays);
      if (lobe_sample) {
        using std::bit_cast;
        NeeRandom lobe_random{nullptr, hash_values(bit_cast<std::uint32_t>(ray.dir.x), bit_cast<std::uint32_t>(ray.dir.y),
                                                   bit_cast<std::uint32_t>(hit.t), depth, 0x4c4f4245u)};
        radiance += weight * lobe_light_sample(v, lobe_random, ray.time, rays);
      }
    }

    float u_lobe = sampler.get_1d();
    const Point2f u_dir = sampler.get_2d();
    if (subsurface) {
      if (u_lobe >= p_bsdf) {
        // Below the surface: the light not reflected by the layer (1 − F) walks to
        // where it leaves the skin. A walk samples its distances by one hero channel and
        // serves mostly that channel (spectral MIS cannot share a walk between channels
        // whose mean free paths differ 5×), so one walk per pixel sample made the skin's
        // red/green grain. Seen from the camera, one walk per hero channel is traced
        // (multi-sample balance heuristic: each walk counts a third of its one-sample
        // weight) and every exit is lit by NEE; the path continues from one of them
        // (the next vertex, at this depth). Deeper skin vertices take one walk.
        sampler.set_dimension(dimension + 2 * dimensions_per_vertex_);
        const float u_seed = sampler.get_1d();
        const float u_channel = std::min((u_lobe - p_bsdf) / (1.0f - p_bsdf), 0.99999f);
        using std::bit_cast;
        const std::uint64_t seed = hash_values(bit_cast<std::uint32_t>(u_seed), bit_cast<std::uint32_t>(u_dir.x),
                                               bit_cast<std::uint32_t>(u_dir.y), hit.primitive, depth);
        // Thin parts (ears, nostril rims) get the medium of a slab as thick as the skin
        // along the inward normal, so they keep their base colour.
        const float thickness = skin_thickness(scene_, hit.geometry, hit.p, ng, rays, ray.time);
        const SubsurfaceMedium medium = skin_medium(bsdf.albedo, material->mean_free_path_m, thickness);
        const Rgbf entry = beta * ((1.0f - fresnel_dielectric(wo.z, bsdf.skin.eta)) / (1.0f - p_bsdf));
        const int walks = depth == 0 ? settings_.skin_camera_walks : 1;
        const int first_hero = std::min(2, static_cast<int>(u_channel * 3.0f));
        WalkExit exits[3];
        float share[3] = {0, 0, 0};  // each exit's weight in the estimate (luminance)
        for (int k = 0; k < walks; ++k) {
          const int hero = walks == 1 ? first_hero : k;
          // Each walk's entry direction: the stratified sample, shifted per channel.
          const float shift = static_cast<float>(hero - first_hero);
          const Point2f u_entry{fraction(u_dir.x + shift / 3.0f), fraction(u_dir.y + shift * 0.618034f)};
          if (!random_walk(scene_, hit.geometry, hit.p, ng, medium, u_entry, (static_cast<float>(hero) + 0.5f) / 3.0f,
                           hash_values(seed, k), &exits[k], rays, ray.time))
            continue;
          exits[k].weight *= 1.0f / static_cast<float>(walks);
          share[k] = std::max(0.0f, luminance(exits[k].weight));
        }
        // The path continues from one exit, chosen in proportion to its share (weight
        // over the choice probability: the three exits' estimate in expectation); the
        // others are lit here by NEE with hashed random numbers.
        const float total = share[0] + share[1] + share[2];
        if (!(total > 0)) break;
        int chosen = 0;
        for (float u = u_channel * total; chosen < walks - 1 && u >= share[chosen]; ++chosen) u -= share[chosen];
        if (share[chosen] <= 0) break;
        for (int k = 0; k < walks; ++k) {
          if (k == chosen || share[k] <= 0) continue;
          NeeRandom random{nullptr, hash_values(seed, k, 0x4e4545u)};
          radiance += entry * exits[k].weight * direct_light(walk_exit_vertex(exits[k].hit), random, ray.time, rays);
        }
        const float p_chosen = share[chosen] / total;
        exit_nee_scale = p_chosen;  // its NEE counts its own weight, not the continuation's
        beta = entry * exits[chosen].weight * (1.0f / p_chosen);
        hit = exits[chosen].hit;
        walk_exit = true;
        exit_nee_only = true;
        continue;
      }
      u_lobe /= p_bsdf;
    }

    // Continue the path by sampling the BSDF.
    BsdfSample bs;
    if (hair) {
      if (!hair_bsdf.sample(wo, u_lobe, u_dir, &bs.wi, &bs.pdf, &bs.weight)) break;
    } else if (!bsdf.sample(wo, u_lobe, u_dir, &bs)) {
      break;
    }
    const Vec3f wi = frame.to_world(bs.wi);
    if (!hair && (bs.wi.z * wo.z > 0) != (dot(wi, ng) * wo_ng > 0)) break;
    if (subsurface && !walk_exit && settings_.mis) exit_nee_only = true;  // lobe_light_sample counted them
    beta *= bs.weight / p_bsdf;
    if (bs.transmission) eta_scale *= sqr(bs.eta);
    prev_pdf = bs.pdf * p_bsdf;
    prev_point = hit.p;
    if (hair)
      ray = Ray{hit.p, wi, INFINITY, ray.time, hit.geometry, hit.primitive};
    else
      ray = Ray{offset_ray_origin(hit.p, ng, wi), wi, INFINITY, ray.time};
    walk_exit = false;
    if (is_black(beta)) break;

    // Russian roulette on the throughput (without the radiance scaling of refraction,
    // so paths inside a dielectric are not killed for being "dim").
    const float u_rr = sampler.get_1d();
    if (vertex >= settings_.rr_start_depth) {
      const float m = max_component(beta) * eta_scale;
      if (m < 1.0f) {
        const float q = std::max(0.0f, 1.0f - m);
        if (u_rr < q) break;
        beta /= 1.0f - q;
      }
    }
    ++depth;
  }
  return radiance;
}

}  // namespace facefarm
