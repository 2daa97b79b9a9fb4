#include "renderer/trace/hair_bsdf.h"

#include <cmath>

namespace facefarm {

namespace {

constexpr int kLobes = 3;  // R, TT, TRT; the residual is lobe 3

// Modified Bessel function of the first kind, order 0, by its power series (converges
// for every x; used for x <= 1/0.1 = 10 only, where 40 terms reach double precision).
double bessel_i0(double x) {
  const double q = 0.25 * x * x;
  double term = 1, sum = 1;
  for (int i = 1; i < 40 && term > 1e-17 * sum; ++i) {
    term *= q / (static_cast<double>(i) * i);
    sum += term;
  }
  return sum;
}

// log I0(x): the series below 12, the asymptotic expansion above.
double log_bessel_i0(double x) {
  if (x > 12) return x + 0.5 * (-std::log(2 * M_PI) + std::log(1 / x) + 1 / (8 * x));
  return std::log(bessel_i0(x));
}

// d'Eon et al.'s normalised longitudinal scattering: ∫ Mp cos θi dθi = 1. The log form
// for small variances keeps exp() in range.
float longitudinal(float cos_i, float cos_o, float sin_i, float sin_o, float v) {
  const double a = static_cast<double>(cos_i) * cos_o / v, b = static_cast<double>(sin_i) * sin_o / v;
  if (v <= 0.1f)
    return static_cast<float>(std::exp(log_bessel_i0(a) - b - 1 / static_cast<double>(v) + M_LN2 +
                                       std::log(1 / (2 * static_cast<double>(v)))));
  return static_cast<float>(std::exp(-b) * bessel_i0(a) / (std::sinh(1 / static_cast<double>(v)) * 2 * v));
}

float logistic(float x, float s) {
  x = std::fabs(x);
  const float e = std::exp(-x / s);
  return e / (s * sqr(1 + e));
}
float logistic_cdf(float x, float s) { return 1 / (1 + std::exp(-x / s)); }
// The logistic restricted to [-π, π] and renormalised there.
float trimmed_logistic(float x, float s) {
  return logistic(x, s) / (logistic_cdf(kPi, s) - logistic_cdf(-kPi, s));
}
float sample_trimmed_logistic(float u, float s) {
  const float k = logistic_cdf(kPi, s) - logistic_cdf(-kPi, s);
  const float x = -s * std::log(1 / (u * k + logistic_cdf(-kPi, s)) - 1);
  return clampf(x, -kPi, kPi);
}

// Exit azimuth of lobe p relative to φo (Chiang et al. eq. 9 sign convention).
float exit_azimuth(int p, float gamma_o, float gamma_t) {
  return 2.0f * p * gamma_t - 2.0f * gamma_o + p * kPi;
}
float wrap_angle(float a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

struct Angles {
  float sin_t, cos_t, phi;
};
Angles angles_of(const Vec3f& w) {
  const float s = clampf(w.x, -1.0f, 1.0f);
  return {s, safe_sqrt(1 - s * s), std::atan2(w.y, w.z)};
}

// Dielectric Fresnel reflectance from outside (η = keratin / air).
float fresnel(float cos_i, float eta) {
  cos_i = clampf(cos_i, 0.0f, 1.0f);
  const float sin2_t = (1 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1) return 1;
  const float cos_t = safe_sqrt(1 - sin2_t);
  const float r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}

}  // namespace

Rgbf melanin_absorption(float eumelanin, float pheomelanin) {
  const Rgbf eu{0.419f, 0.697f, 1.37f}, pheo{0.187f, 0.4f, 1.05f};
  return eu * eumelanin + pheo * pheomelanin;
}

HairBsdf::HairBsdf(const HairParameters& params, float h) : p_(params), h_(clampf(h, -1.0f, 1.0f)) {
  gamma_o_ = std::asin(h_);
  // Roughness → variance / scale: Chiang et al.'s fits (eq. 7, 8).
  const float bm = p_.beta_m, bn = p_.beta_n;
  v_[0] = sqr(0.726f * bm + 0.812f * bm * bm + 3.7f * std::pow(bm, 20.0f));
  v_[1] = 0.25f * v_[0];
  v_[2] = 4 * v_[0];
  v_[3] = v_[2];
  s_ = std::sqrt(kPi / 8) * (0.265f * bn + 1.194f * bn * bn + 5.372f * std::pow(bn, 22.0f));
  sin2k_[0] = std::sin(p_.alpha);
  cos2k_[0] = safe_sqrt(1 - sqr(sin2k_[0]));
  for (int i = 1; i < 3; ++i) {
    sin2k_[i] = 2 * cos2k_[i - 1] * sin2k_[i - 1];
    cos2k_[i] = sqr(cos2k_[i - 1]) - sqr(sin2k_[i - 1]);
  }
}

void HairBsdf::tilt(int p, float sin_t, float cos_t, float* sin_o, float* cos_o) const {
  // The scales tilt lobe p's longitudinal peak: R by 2α, TT by -α, TRT by -4α.
  const int k = p == 0 ? 1 : p == 1 ? 0 : 2;
  const float sign = p == 0 ? -1.0f : 1.0f;
  *sin_o = sin_t * cos2k_[k] + sign * cos_t * sin2k_[k];
  *cos_o = std::fabs(cos_t * cos2k_[k] - sign * sin_t * sin2k_[k]);
}

float HairBsdf::refracted_gamma(float sin_t, float cos_t) const {
  // Bravais' modified index for the azimuthal projection of the refraction.
  const float etap = std::sqrt(std::max(0.0f, p_.eta * p_.eta - sqr(sin_t))) / std::max(cos_t, 1e-6f);
  return std::asin(clampf(h_ / etap, -1.0f, 1.0f));
}

void HairBsdf::attenuations(const Vec3f& wo, Rgbf a[4]) const {
  const Angles o = angles_of(wo);
  // Inside the fibre: the refracted longitudinal and azimuthal angles, then Beer
  // absorption along the chord.
  const float sin_tt = o.sin_t / p_.eta, cos_tt = safe_sqrt(1 - sqr(sin_tt));
  const float cos_gt = std::cos(refracted_gamma(o.sin_t, o.cos_t));
  const float chord = 2 * cos_gt / std::max(cos_tt, 1e-6f);
  const Rgbf t{std::exp(-p_.sigma_a.x * chord), std::exp(-p_.sigma_a.y * chord), std::exp(-p_.sigma_a.z * chord)};
  const float f = fresnel(o.cos_t * safe_sqrt(1 - h_ * h_), p_.eta);
  a[0] = Rgbf(f);
  a[1] = t * sqr(1 - f);
  a[2] = a[1] * t * f;
  const Rgbf tf = t * f;
  a[3] = a[2] * tf / (Rgbf(1.0f) - vmin(tf, Rgbf(0.9999f)));
}

Rgbf HairBsdf::eval(const Vec3f& wo, const Vec3f& wi) const {
  const Angles o = angles_of(wo), i = angles_of(wi);
  const float gamma_t = refracted_gamma(o.sin_t, o.cos_t);
  Rgbf a[4];
  attenuations(wo, a);
  const float phi = i.phi - o.phi;
  Rgbf sum;
  for (int p = 0; p < kLobes; ++p) {
    float sin_o, cos_o;
    tilt(p, o.sin_t, o.cos_t, &sin_o, &cos_o);
    sum += a[p] * (longitudinal(i.cos_t, cos_o, i.sin_t, sin_o, v_[p]) *
                   trimmed_logistic(wrap_angle(phi - exit_azimuth(p, gamma_o_, gamma_t)), s_));
  }
  sum += a[3] * (longitudinal(i.cos_t, o.cos_t, i.sin_t, o.sin_t, v_[3]) * (0.5f * kInvPi));
  return sum;
}

void HairBsdf::lobe_pdfs(const Vec3f& wo, float pdf[4]) const {
  Rgbf a[4];
  attenuations(wo, a);
  float total = 0;
  for (int p = 0; p < 4; ++p) total += pdf[p] = (a[p].x + a[p].y + a[p].z) / 3;
  for (int p = 0; p < 4; ++p) pdf[p] = total > 0 ? pdf[p] / total : 0.25f;
}

float HairBsdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  const Angles o = angles_of(wo), i = angles_of(wi);
  const float gamma_t = refracted_gamma(o.sin_t, o.cos_t);
  float ap[4];
  lobe_pdfs(wo, ap);
  const float phi = i.phi - o.phi;
  float sum = 0;
  for (int p = 0; p < kLobes; ++p) {
    float sin_o, cos_o;
    tilt(p, o.sin_t, o.cos_t, &sin_o, &cos_o);
    sum += ap[p] * longitudinal(i.cos_t, cos_o, i.sin_t, sin_o, v_[p]) *
           trimmed_logistic(wrap_angle(phi - exit_azimuth(p, gamma_o_, gamma_t)), s_);
  }
  sum += ap[3] * longitudinal(i.cos_t, o.cos_t, i.sin_t, o.sin_t, v_[3]) * (0.5f * kInvPi);
  return sum;
}

bool HairBsdf::sample(const Vec3f& wo, float uc, Point2f u, Vec3f* wi, float* pdf_out, Rgbf* weight) const {
  const Angles o = angles_of(wo);
  float ap[4];
  lobe_pdfs(wo, ap);
  // Choose the lobe; uc is reused (rescaled into the chosen interval) for the azimuth.
  int p = 0;
  while (p < 3 && uc >= ap[p]) {
    uc -= ap[p];
    ++p;
  }
  uc = clampf(ap[p] > 0 ? uc / ap[p] : 0.5f, 0.0f, 0.99999994f);

  float sin_o = o.sin_t, cos_o = o.cos_t;
  if (p < kLobes) tilt(p, o.sin_t, o.cos_t, &sin_o, &cos_o);
  // Longitude: a von Mises-Fisher direction around the mirrored (tilted) wo, whose
  // longitudinal marginal is exactly Mp.
  const float v = v_[p];
  const float u0 = std::max(u.x, 1e-5f);
  const float cos_theta = 1 + v * std::log(u0 + (1 - u0) * std::exp(-2 / v));
  const float sin_theta = safe_sqrt(1 - cos_theta * cos_theta);
  const float cos_phi = std::cos(2 * kPi * u.y);
  const float sin_i = clampf(-cos_theta * sin_o + sin_theta * cos_phi * cos_o, -1.0f, 1.0f);
  const float cos_i = safe_sqrt(1 - sin_i * sin_i);

  // Azimuth: around the lobe's exit angle, or uniform for the residual.
  const float gamma_t = refracted_gamma(o.sin_t, o.cos_t);
  const float dphi = p < 3 ? exit_azimuth(p, gamma_o_, gamma_t) + sample_trimmed_logistic(uc, s_) : 2 * kPi * uc;
  const float phi_i = o.phi + dphi;
  *wi = {sin_i, cos_i * std::sin(phi_i), cos_i * std::cos(phi_i)};
  *pdf_out = pdf(wo, *wi);
  if (!(*pdf_out > 0)) return false;
  *weight = eval(wo, *wi) / *pdf_out;
  return true;
}

Rgbf HairBsdf::albedo_estimate() const {
  Rgbf a[4];
  attenuations(Vec3f{0, 0, 1}, a);
  return a[0] + a[1] + a[2] + a[3];
}

Frame hair_frame(const Vec3f& tangent, const Vec3f& normal, const Vec3f& wo, float* h) {
  Frame f;
  f.s = normalize(tangent);
  Vec3f z = wo - f.s * dot(wo, f.s);
  if (length_squared(z) < 1e-12f) z = normal - f.s * dot(normal, f.s);
  if (length_squared(z) < 1e-12f) z = Frame(f.s).s;
  f.n = normalize(z);
  f.t = cross(f.n, f.s);
  // γ of the hit normal measured from z toward y; the model's γo is its negative.
  Vec3f np = normal - f.s * dot(normal, f.s);
  np = length_squared(np) > 0 ? normalize(np) : f.n;
  *h = clampf(-dot(np, f.t), -1.0f, 1.0f);
  return f;
}

}  // namespace facefarm
