#include "renderer/trace/camera.h"

namespace facefarm {

Camera::Camera(const CameraSpec& spec, int width, int height, float focus_distance_m)
    : width_(width), height_(height) {
  position_ = Vec3f(spec.position);
  forward_ = normalize(Vec3f(spec.look_at) - position_);
  right_ = normalize(cross(forward_, Vec3f(spec.up)));
  up_ = cross(right_, forward_);
  tan_half_x_ = static_cast<float>(spec.sensor_width_mm / (2.0 * spec.focal_length_mm));
  tan_half_y_ = tan_half_x_ * static_cast<float>(height) / static_cast<float>(width);
  if (spec.f_stop > 0) lens_radius_ = static_cast<float>(spec.focal_length_mm * 1e-3 / spec.f_stop / 2.0);
  if (focus_distance_m > 0) focus_distance_ = focus_distance_m;
  else if (spec.focus_distance_m > 0) focus_distance_ = static_cast<float>(spec.focus_distance_m);
  else focus_distance_ = dot(Vec3f(spec.look_at) - position_, forward_);
}

Ray Camera::generate_ray(float film_x, float film_y, Point2f lens_u) const {
  // Point on the plane at unit distance along the view axis.
  const float sx = (2.0f * film_x / static_cast<float>(width_) - 1.0f) * tan_half_x_;
  const float sy = (1.0f - 2.0f * film_y / static_cast<float>(height_)) * tan_half_y_;
  const Vec3f pinhole_dir = forward_ + right_ * sx + up_ * sy;
  Ray ray;
  if (lens_radius_ <= 0) {
    ray.origin = position_;
    ray.dir = normalize(pinhole_dir);
    return ray;
  }
  // Thin lens: every ray through the lens meets the pinhole ray on the focal plane.
  const Point2f d = square_to_concentric_disc(lens_u);
  const Vec3f lens_point = position_ + right_ * (d.x * lens_radius_) + up_ * (d.y * lens_radius_);
  const Vec3f focus_point = position_ + pinhole_dir * focus_distance_;
  ray.origin = lens_point;
  ray.dir = normalize(focus_point - lens_point);
  return ray;
}

}  // namespace facefarm
