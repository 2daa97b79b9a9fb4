#pragma once
// Area lights: rectangles and discs (studio softboxes, emitting on the side facing
// look_at unless two-sided) and spheres (emitting outward). Emitted radiance is
// colour × intensity in W·sr⁻¹·m⁻² per channel, uniform over the surface. Lights are
// intersected analytically (not in the Embree scene): they are seen by camera and BSDF
// rays, and do not block shadow rays toward other lights.
#include <string>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/sampling.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

enum class LightType { Rect, Disc, Sphere };

struct LightSample {
  Vec3f wi;          // unit direction from the reference point to the light
  float distance = 0;
  Rgbf radiance;     // emitted radiance toward the reference point
  float pdf = 0;     // per solid angle at the reference point
};

// 1 − cos θmax of the cone a sphere subtends, from sin²θmax = r²/d² (dimensionless),
// accurate down to tiny cones.
float cone_one_minus_cos(float sin2_max);

class AreaLight {
 public:
  explicit AreaLight(const LightSpec& spec);

  // Samples a point on the light as seen from `ref` (world, metres).
  bool sample(const Vec3f& ref, Point2f u, LightSample* out) const;
  // Solid-angle density with which sample() would produce direction wi from ref,
  // given that the ray hits the light at distance `distance`.
  float pdf(const Vec3f& ref, const Vec3f& wi, float distance) const;
  // Nearest hit in (0, tmax): distance and the radiance leaving toward the ray origin.
  bool intersect(const Ray& ray, float* t, Rgbf* radiance) const;
  // Emitted power estimate (W), for choosing among lights.
  float power() const;
  float area() const { return area_; }
  LightType type() const { return type_; }
  const std::string& name() const { return name_; }

 private:
  Rgbf emitted(const Vec3f& light_normal, const Vec3f& toward_receiver) const;
  std::string name_;
  LightType type_;
  Vec3f centre_, normal_, axis_u_, axis_v_;  // axis_u/v: half extents (rect) or unit (disc)
  float radius_ = 0, area_ = 0;
  float inv_u2_ = 0, inv_v2_ = 0;  // rect: 1 / |axis|², to get the axis coordinates
  Rgbf radiance_;
  bool two_sided_ = false;
};

}  // namespace facefarm
