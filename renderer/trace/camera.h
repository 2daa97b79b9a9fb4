#pragma once
// Perspective camera with a thin lens. Units: positions in metres (world = face frame);
// focal length and sensor width in millimetres as on a real camera: the horizontal field
// of view is 2·atan(sensor_width / (2·focal_length)), the sensor height follows the image
// aspect. f_stop N gives the aperture diameter focal_length / N (0 = pinhole). Film
// coordinates are pixels: x to the right, y down, (0,0) the top-left corner.
#include "renderer/core/math.h"
#include "renderer/core/sampling.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

class Camera {
 public:
  // focus_distance_m > 0 overrides the spec (autofocus); else the spec's distance, or
  // the distance to look_at along the view axis when that is 0.
  Camera(const CameraSpec& spec, int width, int height, float focus_distance_m = 0.0f);

  // Primary ray through film point (film_x, film_y) in pixels; lens_u in [0,1)^2.
  Ray generate_ray(float film_x, float film_y, Point2f lens_u) const;

  const Vec3f& position() const { return position_; }
  const Vec3f& forward() const { return forward_; }
  float focus_distance() const { return focus_distance_; }
  float aperture_radius() const { return lens_radius_; }
  float horizontal_fov_radians() const { return 2.0f * std::atan(tan_half_x_); }

 private:
  Vec3f position_, forward_, right_, up_;
  float tan_half_x_ = 0, tan_half_y_ = 0;
  float lens_radius_ = 0, focus_distance_ = 1;
  int width_ = 1, height_ = 1;
};

}  // namespace facefarm
