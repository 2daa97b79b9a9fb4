#pragma once
// The hair fibre BSDF of Chiang, Bitterli, Tappan and Burley, "A Practical and
// Controllable Hair and Fur Model for Production Path Tracing" (EGSR 2016): a dielectric
// cylinder with an absorbing interior seen from afar. Lobes p = 0 (R), 1 (TT), 2 (TRT)
// each get a longitudinal term Mp (d'Eon et al. 2011, normalised), an attenuation Ap
// (Fresnel and Beer absorption along the chord) and an azimuthal term Np (trimmed
// logistic around the lobe's exit angle); p = 3 is the residual of all longer paths,
// isotropic in azimuth. Scales tilt the lobes by 2α, α, 4α.
//
// Local frame (hair_frame): x = fibre tangent (root to tip), z = the component of wo
// perpendicular to the fibre, y = z × x... completed right-handed. sin θ = w.x, φ =
// atan2(w.y, w.z). h ∈ [-1, 1] is the offset across the fibre where the ray hit.
// Conventions of bsdfs.h: eval() = f·|cos| (here Σp Mp·Ap·Np, per solid angle), pdf()
// per solid angle, sample() weight = eval / pdf. Units: σa per fibre radius (the chord
// length at h = 0 is 2), angles in radians.
#include "renderer/core/math.h"
#include "renderer/core/sampling.h"

namespace facefarm {

// Absorption per fibre radius of unit concentrations of the two melanins (Donner and
// Jensen's spectra reduced to Rec.709 RGB as in Chiang et al.).
Rgbf melanin_absorption(float eumelanin, float pheomelanin);

struct HairParameters {
  Rgbf sigma_a{0.0f};          // absorption per fibre radius
  float beta_m = 0.3f;         // longitudinal roughness, (0, 1]
  float beta_n = 0.3f;         // azimuthal roughness, (0, 1]
  float alpha = 0.035f;        // cuticle scale tilt, radians (2° in human hair)
  float eta = 1.55f;           // refractive index of keratin
};

class HairBsdf {
 public:
  HairBsdf() = default;
  HairBsdf(const HairParameters& params, float h);

  Rgbf eval(const Vec3f& wo, const Vec3f& wi) const;
  float pdf(const Vec3f& wo, const Vec3f& wi) const;
  // uc chooses the lobe (and, remapped, the azimuth), u the longitude.
  bool sample(const Vec3f& wo, float uc, Point2f u, Vec3f* wi, float* pdf, Rgbf* weight) const;
  // The attenuations A0..A3 for wo (σa = 0 sums to 1: energy conservation).
  void attenuations(const Vec3f& wo, Rgbf a[4]) const;
  float h() const { return h_; }
  // Mean reflectance-like colour for the albedo AOV (A summed at normal incidence).
  Rgbf albedo_estimate() const;

 private:
  void lobe_pdfs(const Vec3f& wo, float pdf[4]) const;
  // Lobe p's longitude of wo after the scale tilt.
  void tilt(int p, float sin_t, float cos_t, float* sin_o, float* cos_o) const;
  // γt: the azimuthal angle of the refracted ray inside the fibre.
  float refracted_gamma(float sin_t, float cos_t) const;
  HairParameters p_;
  float h_ = 0, gamma_o_ = 0;
  float v_[4] = {};               // longitudinal variances per lobe
  float s_ = 0;                   // azimuthal logistic scale
  float sin2k_[3] = {}, cos2k_[3] = {};  // sin/cos of α, 2α, 4α
};

// The fibre's local frame for a hit: tangent (unit, along the fibre), the surface normal
// of the round curve at the hit (world, unit) and the outgoing direction wo (world,
// unit, toward the viewer). Returns the frame and the offset h in [-1, 1] (sign: the
// R lobe leaves at φ = -2·asin(h), the mirror of wo about `normal`).
Frame hair_frame(const Vec3f& tangent, const Vec3f& normal, const Vec3f& wo, float* h);

}  // namespace facefarm
