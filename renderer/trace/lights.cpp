#include "renderer/trace/lights.h"

namespace facefarm {

AreaLight::AreaLight(const LightSpec& spec) : name_(spec.name) {
  type_ = spec.type == "sphere" ? LightType::Sphere : spec.type == "disc" ? LightType::Disc : LightType::Rect;
  centre_ = Vec3f(spec.position);
  radiance_ = to_rgbf(spec.colour) * static_cast<float>(spec.intensity);
  two_sided_ = spec.two_sided;
  radius_ = static_cast<float>(spec.radius_m);
  if (type_ != LightType::Sphere) {
    normal_ = normalize(Vec3f(spec.look_at) - centre_);
    // Width runs horizontally (perpendicular to +Z) unless the light faces straight up/down.
    Vec3f up{0, 0, 1};
    if (std::fabs(normal_.z) > 0.999f) up = {0, 1, 0};
    axis_u_ = normalize(cross(up, normal_));
    axis_v_ = cross(normal_, axis_u_);
  }
  switch (type_) {
    case LightType::Rect:
      axis_u_ *= static_cast<float>(spec.width_m * 0.5);
      axis_v_ *= static_cast<float>(spec.height_m * 0.5);
      area_ = static_cast<float>(spec.width_m * spec.height_m);
      inv_u2_ = 1.0f / length_squared(axis_u_);
      inv_v2_ = 1.0f / length_squared(axis_v_);
      break;
    case LightType::Disc: area_ = kPi * radius_ * radius_; break;
    case LightType::Sphere: area_ = 4.0f * kPi * radius_ * radius_; break;
  }
}

float AreaLight::power() const {
  const float sides = (type_ != LightType::Sphere && two_sided_) ? 2.0f : 1.0f;
  return luminance(radiance_) * area_ * kPi * sides;
}

Rgbf AreaLight::emitted(const Vec3f& light_normal, const Vec3f& toward_receiver) const {
  if (type_ == LightType::Sphere || two_sided_ || dot(light_normal, toward_receiver) > 0) return radiance_;
  return {};
}

float cone_one_minus_cos(float sin2_max) {
  // 1 − sqrt(1 − x) = x / (1 + sqrt(1 − x)): no cancellation for small x (in float the
  // direct form is +7 % off at r/d = 1e-3 and 0 below 1e-4).
  return sin2_max / (1.0f + safe_sqrt(1.0f - sin2_max));
}

bool AreaLight::sample(const Vec3f& ref, Point2f u, LightSample* out) const {
  Vec3f p, n;
  if (type_ == LightType::Sphere) {
    const Vec3f to_centre = centre_ - ref;
    const float d2 = length_squared(to_centre);
    const float r2 = radius_ * radius_;
    if (d2 > r2 * 1.0001f) {
      // Outside: uniform in the cone the sphere subtends (exact solid-angle density).
      const float d = std::sqrt(d2);
      const float one_minus_cos_max = cone_one_minus_cos(r2 / d2);
      const Frame frame(to_centre / d);
      // Uniform in the cone, from 1 − cos θ = u (1 − cos θmax) without forming cos θ
      // (sin²θ = (1 − cos θ)(1 + cos θ)), so tiny cones keep their spread.
      const float omc = u.x * one_minus_cos_max;
      const float sin_theta = safe_sqrt(omc * (2.0f - omc)), phi = 2.0f * kPi * u.y;
      const Vec3f wi = frame.to_world({sin_theta * std::cos(phi), sin_theta * std::sin(phi), 1.0f - omc});
      // Distance to the near intersection; at the silhouette use the tangent point.
      const float b = dot(wi, to_centre);
      const float disc = b * b - (d2 - r2);
      const float t = b - safe_sqrt(disc);
      out->wi = wi;
      out->distance = t;
      out->radiance = radiance_;
      out->pdf = 1.0f / (2.0f * kPi * one_minus_cos_max);
      return out->pdf > 0 && std::isfinite(out->pdf);
    }
    // Inside: uniform over the area, converted to solid angle.
    n = square_to_uniform_sphere(u);
    p = centre_ + n * radius_;
  } else if (type_ == LightType::Rect) {
    p = centre_ + axis_u_ * (2.0f * u.x - 1.0f) + axis_v_ * (2.0f * u.y - 1.0f);
    n = normal_;
  } else {
    const Point2f d = square_to_concentric_disc(u);
    p = centre_ + (axis_u_ * d.x + axis_v_ * d.y) * radius_;
    n = normal_;
  }
  const Vec3f to_light = p - ref;
  const float dist2 = length_squared(to_light);
  if (dist2 <= 0) return false;
  const float dist = std::sqrt(dist2);
  const Vec3f wi = to_light / dist;
  const float cos_light = absdot(n, wi);
  if (cos_light <= 0) return false;
  out->wi = wi;
  out->distance = dist;
  out->radiance = emitted(n, -wi);
  out->pdf = dist2 / (cos_light * area_);
  return !is_black(out->radiance) && std::isfinite(out->pdf);
}

float AreaLight::pdf(const Vec3f& ref, const Vec3f& wi, float distance) const {
  if (type_ == LightType::Sphere) {
    const Vec3f to_centre = centre_ - ref;
    const float d2 = length_squared(to_centre);
    const float r2 = radius_ * radius_;
    if (d2 > r2 * 1.0001f) {
      return 1.0f / (2.0f * kPi * cone_one_minus_cos(r2 / d2));
    }
    const Vec3f p = ref + wi * distance;
    const Vec3f n = normalize(p - centre_);
    const float c = absdot(n, wi);
    return c > 0 ? distance * distance / (c * area_) : 0.0f;
  }
  const float c = absdot(normal_, wi);
  return c > 0 ? distance * distance / (c * area_) : 0.0f;
}

bool AreaLight::intersect(const Ray& ray, float* t_hit, Rgbf* radiance) const {
  // A light that emits nothing is not there at all (as a black rect or disc already is).
  if (is_black(radiance_)) return false;
  if (type_ == LightType::Sphere) {
    const Vec3f oc = ray.origin - centre_;
    const float b = dot(oc, ray.dir);
    const float c = length_squared(oc) - radius_ * radius_;
    const float disc = b * b - c;
    if (disc < 0) return false;
    const float s = std::sqrt(disc);
    float t = -b - s;
    if (t <= 0) t = -b + s;
    if (t <= 0 || t >= ray.tmax) return false;
    *t_hit = t;
    *radiance = radiance_;
    return true;
  }
  const float denom = dot(normal_, ray.dir);
  // One-sided lights are invisible from behind: reject before any other work.
  if (denom == 0 || (!two_sided_ && denom > 0)) return false;
  const float t = dot(centre_ - ray.origin, normal_) / denom;
  if (!(t > 0) || t >= ray.tmax) return false;
  const Vec3f q = ray.origin + ray.dir * t - centre_;
  if (type_ == LightType::Rect) {
    const float a = dot(q, axis_u_) * inv_u2_;
    const float b = dot(q, axis_v_) * inv_v2_;
    if (std::fabs(a) > 1.0f || std::fabs(b) > 1.0f) return false;
  } else if (length_squared(q) > radius_ * radius_) {
    return false;
  }
  const Rgbf le = emitted(normal_, -ray.dir);
  if (is_black(le)) return false;  // back faces are not seen (they do not block either)
  *t_hit = t;
  *radiance = le;
  return true;
}

}  // namespace facefarm
