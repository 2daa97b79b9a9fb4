#pragma once
// Distant illumination: none, a constant radiance, or a lat-long HDR map (EXR/HDR via
// OpenImageIO) importance-sampled by (3×3-dilated) luminance × sin θ. Map convention
// (+Z up): row 0 is straight up (+Z); the map's horizontal centre (u = 0.5) is the +Y direction — what
// the default camera sees behind the head — and u grows toward +X (to the image's right
// from the default camera). `rotation` turns the map about +Z in degrees; positive angles carry
// the map's centre from +Y toward +X (clockwise seen from above, i.e. −rotation by the
// right-hand rule).
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/sampling.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

class Environment {
 public:
  // Throws InputError (field environment.map) when the map cannot be read.
  explicit Environment(const EnvironmentSpec& spec);

  bool active() const { return active_; }
  bool visible_to_camera() const { return visible_to_camera_; }
  // Radiance arriving from direction `dir` (unit, pointing away from the scene).
  Rgbf eval(const Vec3f& dir) const;
  bool sample(Point2f u, Vec3f* wi, Rgbf* radiance, float* pdf) const;
  float pdf(const Vec3f& dir) const;
  // Mean radiance luminance over the sphere, for choosing between lights.
  float mean_luminance() const { return mean_luminance_; }
  bool is_map() const { return !texels_.empty(); }

  // Direction <-> map coordinates (u, v in [0,1)); exposed for tests.
  Point2f direction_to_uv(const Vec3f& dir) const;
  Vec3f uv_to_direction(Point2f uv) const;

 private:
  bool active_ = false, visible_to_camera_ = true;
  Rgbf constant_;
  float rotation_rad_ = 0, mean_luminance_ = 0;
  int width_ = 0, height_ = 0;
  std::vector<Rgbf> texels_;
  Distribution2D distribution_;
  Rgbf texel(int x, int y) const;
};

}  // namespace facefarm
