#include "renderer/trace/bsdfs.h"

#include <complex>

namespace facefarm {

namespace {
inline float cos2_theta(const Vec3f& w) { return w.z * w.z; }
inline float tan2_theta(const Vec3f& w) {
  const float c2 = cos2_theta(w);
  return c2 > 0 ? std::max(0.0f, 1.0f - c2) / c2 : INFINITY;
}
inline bool same_hemisphere(const Vec3f& a, const Vec3f& b) { return a.z * b.z > 0; }
inline Vec3f reflect(const Vec3f& wo, const Vec3f& n) { return -wo + n * (2.0f * dot(wo, n)); }

// Refraction of wi about n (both pointing away from the surface on wi's side or not);
// eta = η_t/η_i for n's side. Returns false on total internal reflection.
bool refract(const Vec3f& wi, Vec3f n, float eta, float* etap, Vec3f* wt) {
  float cos_i = dot(n, wi);
  if (cos_i < 0) {
    eta = 1.0f / eta;
    cos_i = -cos_i;
    n = -n;
  }
  const float sin2_i = std::max(0.0f, 1.0f - cos_i * cos_i);
  const float sin2_t = sin2_i / (eta * eta);
  if (sin2_t >= 1.0f) return false;
  const float cos_t = std::sqrt(1.0f - sin2_t);
  *wt = -wi / eta + n * (cos_i / eta - cos_t);
  *etap = eta;
  return true;
}
}  // namespace

float GgxDistribution::d(const Vec3f& m) const {
  if (m.z <= 0) return 0;
  const float a2 = alpha * alpha;
  const float c2 = m.z * m.z;
  const float denom = c2 * (a2 - 1.0f) + 1.0f;
  return a2 / (kPi * denom * denom);
}

float GgxDistribution::lambda(const Vec3f& w) const {
  const float t2 = tan2_theta(w);
  if (!std::isfinite(t2)) return INFINITY;
  return (std::sqrt(1.0f + alpha * alpha * t2) - 1.0f) * 0.5f;
}

float GgxDistribution::visible_pdf(const Vec3f& w, const Vec3f& m) const {
  if (w.z == 0) return 0;
  return g1(w) * std::max(0.0f, dot(w, m)) * d(m) / std::fabs(w.z);
}

Vec3f GgxDistribution::sample_visible(const Vec3f& w_in, Point2f u) const {
  // Stretch to the unit-roughness configuration, sample the projected hemisphere of
  // visible normals, unstretch (Heitz 2018).
  Vec3f w = w_in.z < 0 ? -w_in : w_in;
  const Vec3f vh = normalize(Vec3f{alpha * w.x, alpha * w.y, w.z});
  const float len2 = vh.x * vh.x + vh.y * vh.y;
  const Vec3f t1 = len2 > 0 ? Vec3f{-vh.y, vh.x, 0} / std::sqrt(len2) : Vec3f{1, 0, 0};
  const Vec3f t2 = cross(vh, t1);
  const float r = std::sqrt(u.x);
  const float phi = 2.0f * kPi * u.y;
  const float p1 = r * std::cos(phi);
  float p2 = r * std::sin(phi);
  const float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * safe_sqrt(1.0f - p1 * p1) + s * p2;
  const Vec3f nh = t1 * p1 + t2 * p2 + vh * safe_sqrt(1.0f - p1 * p1 - p2 * p2);
  return normalize(Vec3f{alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)});
}

float fresnel_dielectric(float cos_i, float eta) {
  cos_i = clampf(cos_i, -1.0f, 1.0f);
  if (cos_i < 0) {
    eta = 1.0f / eta;
    cos_i = -cos_i;
  }
  const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) return 1.0f;
  const float cos_t = safe_sqrt(1.0f - sin2_t);
  const float r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}

float fresnel_conductor(float cos_i, float eta_re, float k) {
  using C = std::complex<float>;
  cos_i = clampf(cos_i, 0.0f, 1.0f);
  const C eta(eta_re, k);
  const float sin2_i = 1.0f - cos_i * cos_i;
  const C sin2_t = sin2_i / (eta * eta);
  const C cos_t = std::sqrt(C(1.0f) - sin2_t);
  const C r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const C r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5f * (std::norm(r_parl) + std::norm(r_perp));
}

Rgbf Bsdf::eval(const Vec3f& wo, const Vec3f& wi) const {
  switch (type) {
    case BsdfType::Diffuse:
      if (!same_hemisphere(wo, wi)) return {};
      return albedo * (kInvPi * std::fabs(wi.z));
    case BsdfType::Conductor: {
      if (!same_hemisphere(wo, wi) || wo.z == 0) return {};
      // Two-sided: mirror both directions into the upper hemisphere.
      const float sign = wo.z > 0 ? 1.0f : -1.0f;
      const Vec3f o{wo.x, wo.y, wo.z * sign}, i{wi.x, wi.y, wi.z * sign};
      Vec3f m = o + i;
      if (length_squared(m) == 0) return {};
      m = normalize(m);
      const float c = dot(o, m);
      const Rgbf f{fresnel_conductor(c, conductor_eta.x, conductor_k.x),
                   fresnel_conductor(c, conductor_eta.y, conductor_k.y),
                   fresnel_conductor(c, conductor_eta.z, conductor_k.z)};
      return f * (ggx.d(m) * ggx.g(o, i) / (4.0f * o.z));
    }
    case BsdfType::Dielectric: {
      const float cos_o = wo.z, cos_i = wi.z;
      if (cos_o == 0 || cos_i == 0) return {};
      const bool reflect_event = cos_o * cos_i > 0;
      const float etap = reflect_event ? 1.0f : (cos_o > 0 ? eta : 1.0f / eta);
      Vec3f m = wi * etap + wo;
      if (length_squared(m) == 0) return {};
      m = normalize(m);
      if (m.z < 0) m = -m;
      // Microfacets seen from behind by either direction carry nothing.
      if (dot(m, wi) * cos_i < 0 || dot(m, wo) * cos_o < 0) return {};
      const float f = fresnel_dielectric(dot(wo, m), eta);
      if (reflect_event)
        return Rgbf(ggx.d(m) * ggx.g(wo, wi) * f / (4.0f * std::fabs(cos_o)));
      const float denom = sqr(dot(wi, m) + dot(wo, m) / etap);
      const float ft = ggx.d(m) * (1.0f - f) * ggx.g(wo, wi) *
                       std::fabs(dot(wi, m) * dot(wo, m) / (denom * cos_o)) / (etap * etap);
      return Rgbf(ft);
    }
    case BsdfType::SkinSpecular: return Rgbf(skin.eval(wo, wi));
  }
  return {};
}

float Bsdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  switch (type) {
    case BsdfType::Diffuse:
      return same_hemisphere(wo, wi) ? std::fabs(wi.z) * kInvPi : 0.0f;
    case BsdfType::Conductor: {
      if (!same_hemisphere(wo, wi)) return 0;
      const float sign = wo.z > 0 ? 1.0f : -1.0f;
      const Vec3f o{wo.x, wo.y, wo.z * sign}, i{wi.x, wi.y, wi.z * sign};
      Vec3f m = o + i;
      if (length_squared(m) == 0) return 0;
      m = normalize(m);
      return ggx.visible_pdf(o, m) / (4.0f * std::fabs(dot(o, m)));
    }
    case BsdfType::Dielectric: {
      const float cos_o = wo.z, cos_i = wi.z;
      if (cos_o == 0 || cos_i == 0) return 0;
      const bool reflect_event = cos_o * cos_i > 0;
      const float etap = reflect_event ? 1.0f : (cos_o > 0 ? eta : 1.0f / eta);
      Vec3f m = wi * etap + wo;
      if (length_squared(m) == 0) return 0;
      m = normalize(m);
      if (m.z < 0) m = -m;
      if (dot(m, wi) * cos_i < 0 || dot(m, wo) * cos_o < 0) return 0;
      const float r = reflect_choice(fresnel_dielectric(dot(wo, m), eta));
      // Visible normals are sampled for wo mirrored into the upper hemisphere.
      const Vec3f wo_up = cos_o > 0 ? wo : -wo;
      const float pm = ggx.visible_pdf(wo_up, m);
      if (reflect_event) return pm / (4.0f * std::fabs(dot(wo, m))) * r;
      const float dwm_dwi = std::fabs(dot(wi, m)) / sqr(dot(wi, m) + dot(wo, m) / etap);
      return pm * dwm_dwi * (1.0f - r);
    }
    case BsdfType::SkinSpecular: return skin.pdf(wo, wi);
  }
  return 0;
}

bool Bsdf::sample(const Vec3f& wo, float uc, Point2f u, BsdfSample* out) const {
  switch (type) {
    case BsdfType::Diffuse: {
      if (wo.z == 0) return false;
      Vec3f wi = square_to_cosine_hemisphere(u);
      if (wo.z < 0) wi.z = -wi.z;
      out->wi = wi;
      out->pdf = cosine_hemisphere_pdf(std::fabs(wi.z));
      if (out->pdf <= 0) return false;
      out->weight = albedo;
      out->transmission = false;
      out->eta = 1;
      return true;
    }
    case BsdfType::Conductor: {
      if (wo.z == 0) return false;
      const float sign = wo.z > 0 ? 1.0f : -1.0f;
      const Vec3f o{wo.x, wo.y, wo.z * sign};
      const Vec3f m = ggx.sample_visible(o, u);
      Vec3f i = reflect(o, m);
      if (i.z <= 0) return false;
      out->wi = {i.x, i.y, i.z * sign};
      out->pdf = pdf(wo, out->wi);
      if (!(out->pdf > 0)) return false;
      out->weight = eval(wo, out->wi) / out->pdf;
      out->transmission = false;
      out->eta = 1;
      return true;
    }
    case BsdfType::Dielectric: {
      if (wo.z == 0) return false;
      const Vec3f m = ggx.sample_visible(wo, u);
      const float r = reflect_choice(fresnel_dielectric(dot(wo, m), eta));
      if (uc < r) {
        const Vec3f wi = reflect(wo, m);
        if (!same_hemisphere(wo, wi)) return false;
        out->wi = wi;
        out->transmission = false;
        out->eta = 1;
      } else {
        float etap;
        Vec3f wi;
        if (!refract(wo, m, eta, &etap, &wi) || same_hemisphere(wo, wi) || wi.z == 0) return false;
        out->wi = normalize(wi);
        out->transmission = true;
        out->eta = etap;
      }
      out->pdf = pdf(wo, out->wi);
      if (!(out->pdf > 0)) return false;
      out->weight = eval(wo, out->wi) / out->pdf;
      return true;
    }
    case BsdfType::SkinSpecular: {
      float weight;
      if (!skin.sample(wo, uc, u, &out->wi, &out->pdf, &weight)) return false;
      out->weight = Rgbf(weight);
      out->transmission = false;
      out->eta = 1;
      return true;
    }
  }
  return false;
}

Rgbf Bsdf::albedo_estimate() const {
  switch (type) {
    case BsdfType::Diffuse: return albedo;
    case BsdfType::Conductor:
      return {fresnel_conductor(1.0f, conductor_eta.x, conductor_k.x),
              fresnel_conductor(1.0f, conductor_eta.y, conductor_k.y),
              fresnel_conductor(1.0f, conductor_eta.z, conductor_k.z)};
    case BsdfType::Dielectric: return Rgbf(1.0f);
    case BsdfType::SkinSpecular: return albedo;  // the base colour under the layer
  }
  return {};
}

}  // namespace facefarm
