#pragma once
#include <algorithm>
// BSDFs in the local shading frame (+Z = shading normal, outward). wo and wi both point
// away from the surface. eval() returns f(wo, wi)·|cos θi|; pdf() is per solid angle of
// wi; sample() returns the weight f·|cos θi| / pdf. Lambertian and GGX conductor are
// two-sided reflectors; the rough dielectric (Walter et al. 2007, GGX with visible-normal
// sampling, Heitz 2018) reflects and transmits, with the 1/η² radiance scaling.
#include "renderer/core/math.h"
#include "renderer/core/sampling.h"
#include "renderer/trace/skin_specular.h"

namespace facefarm {

// SkinSpecular: the reflection layer of skin only (skin_specular.h); the subsurface part
// is the integrator's random walk.
enum class BsdfType { Diffuse, Conductor, Dielectric, SkinSpecular };

struct BsdfSample {
  Vec3f wi;
  Rgbf weight;          // f·|cos θi| / pdf
  float pdf = 0;
  bool transmission = false;
  float eta = 1;        // relative IOR crossed (η_t/η_i); 1 for reflection
};

// GGX (Trowbridge-Reitz) isotropic microfacet distribution; alpha = roughness².
struct GgxDistribution {
  float alpha = 0.25f;
  float d(const Vec3f& m) const;                 // D(m), m in the upper hemisphere
  float lambda(const Vec3f& w) const;            // Smith Λ
  float g1(const Vec3f& w) const { return 1.0f / (1.0f + lambda(w)); }
  float g(const Vec3f& wo, const Vec3f& wi) const { return 1.0f / (1.0f + lambda(wo) + lambda(wi)); }
  // Density of visible normals seen from w: G1(w)·max(0, w·m)·D(m) / |w.z|.
  float visible_pdf(const Vec3f& w, const Vec3f& m) const;
  // A visible normal for direction w (either hemisphere), in the upper hemisphere.
  Vec3f sample_visible(const Vec3f& w, Point2f u) const;
};

// Unpolarised Fresnel reflectance at a dielectric boundary; eta = η_t/η_i, cos_i signed
// (negative: arriving from inside).
float fresnel_dielectric(float cos_i, float eta);
// Unpolarised Fresnel reflectance of a conductor with complex IOR eta + i·k.
float fresnel_conductor(float cos_i, float eta, float k);

// Smallest GGX alpha used: below it the lobe is a near-delta that float cannot resolve.
constexpr float kMinAlpha = 2e-3f;

struct Bsdf {
  BsdfType type = BsdfType::Diffuse;
  Rgbf albedo{0.8f};                   // diffuse reflectance
  GgxDistribution ggx;                 // conductor, dielectric
  Rgbf conductor_eta{0.2f, 0.9f, 1.1f}, conductor_k{3.9f, 2.4f, 2.2f};
  float eta = 1.5f;                    // dielectric: inside / outside
  SkinSpecular skin;                   // skin specular lobes
  // Dielectric: the probability of sampling reflection is max(F, reflect_floor), so a
  // faint reflection (the cornea's catch light, F ≈ 3 %) gets samples; weights and
  // pdf() follow the same choice. 0 = choose by F alone.
  float reflect_floor = 0.0f;
  float reflect_choice(float fresnel) const {
    return fresnel >= 1.0f ? 1.0f : std::max(fresnel, reflect_floor);
  }

  Rgbf eval(const Vec3f& wo, const Vec3f& wi) const;
  float pdf(const Vec3f& wo, const Vec3f& wi) const;
  // uc: 1D sample (lobe choice); u: 2D sample (direction).
  bool sample(const Vec3f& wo, float uc, Point2f u, BsdfSample* out) const;
  // Reflectance-like colour for the albedo AOV.
  Rgbf albedo_estimate() const;
};

}  // namespace facefarm
