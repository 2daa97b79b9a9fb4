// Camera and pixel-filter tests: field of view from focal length and sensor width, thin
// lens focusing, filter offsets distributed as the filter profile.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/core/rng.h"
#include "renderer/trace/camera.h"
#include "renderer/trace/film.h"

namespace facefarm {
namespace {

// 85 mm on a 36 mm sensor: the ray through the right edge of the middle row makes
// atan(18/85) = 11.957° with the view axis; the centre ray is the view axis; +X is to the
// right from the default camera (looking along +Y, up +Z).
TEST(Camera, FieldOfViewFromFocalLengthAndSensor) {
  CameraSpec spec;  // default: (0, -0.72, -0.015) looking along +Y
  const Camera cam(spec, 64, 48);
  const Ray centre = cam.generate_ray(32, 24, {0.5f, 0.5f});
  EXPECT_NEAR(centre.dir.y, 1.0f, 1e-6f);
  const Ray edge = cam.generate_ray(64, 24, {0.5f, 0.5f});
  EXPECT_NEAR(std::atan2(edge.dir.x, edge.dir.y), std::atan(18.0 / 85.0), 1e-6);
  EXPECT_GT(edge.dir.x, 0);
  // Vertical: the sensor height is 36 · 48/64 = 27 mm; the top row looks up (+Z).
  const Ray top = cam.generate_ray(32, 0, {0.5f, 0.5f});
  EXPECT_NEAR(std::atan2(top.dir.z, top.dir.y), std::atan(13.5 / 85.0), 1e-6);
  EXPECT_NEAR(cam.horizontal_fov_radians(), 2 * std::atan(18.0 / 85.0), 1e-6);
}

// Thin lens at f/2: aperture radius 85/2/2 mm = 21.25 mm; every ray through a film point
// passes through the same point at the focus distance, whatever the lens sample.
TEST(Camera, ThinLensRaysMeetOnTheFocalPlane) {
  CameraSpec spec;
  spec.position = {0, -0.6, 0.02};
  spec.look_at = {0, 0, 0.02};
  spec.f_stop = 2;
  spec.focus_distance_m = 0.5;
  const Camera cam(spec, 64, 48);
  EXPECT_NEAR(cam.aperture_radius(), 0.02125f, 1e-7f);
  EXPECT_NEAR(cam.focus_distance(), 0.5f, 1e-7f);
  Vec3f reference;
  for (int i = 0; i < 16; ++i) {
    const Point2f u{(i % 4 + 0.5f) / 4, (i / 4 + 0.5f) / 4};
    const Ray r = cam.generate_ray(10.5f, 30.25f, u);
    const float t = (0.5f) / dot(r.dir, cam.forward()) - dot(r.origin - cam.position(), cam.forward()) / dot(r.dir, cam.forward());
    const Vec3f p = r.origin + r.dir * t;
    if (i == 0) reference = p;
    EXPECT_LT(length(p - reference), 1e-5f);
    EXPECT_LE(length(r.origin - cam.position()), 0.02125f + 1e-6f);
  }
  // Focus distance 0 = distance to look_at (0.6 m).
  spec.focus_distance_m = 0;
  EXPECT_NEAR(Camera(spec, 64, 48).focus_distance(), 0.6f, 1e-6f);
}

// Filter importance sampling: offsets lie in [−r, r] and their variance equals the
// profile's second moment ∫x²f / ∫f (numerically, 1e5-point midpoint rule) within 4σ of
// the sample variance's standard error (σ ≈ sqrt((m4 − m2²)/N)); box is uniform.
TEST(PixelFilter, OffsetsFollowTheFilterProfile) {
  for (const char* type : {"box", "gaussian", "blackman-harris"}) {
    const float radius = 1.5f;
    const PixelFilter f(type, radius);
    double w = 0, m2 = 0, m4 = 0;
    const int steps = 100000;
    for (int i = 0; i < steps; ++i) {
      const double x = -radius + 2.0 * radius * (i + 0.5) / steps;
      const double p = f.profile(static_cast<float>(x));
      w += p;
      m2 += p * x * x;
      m4 += p * x * x * x * x;
    }
    m2 /= w;
    m4 /= w;
    const int n = 200000;
    double s2 = 0;
    for (int i = 0; i < n; ++i) {
      const std::uint64_t h = hash_values(5, static_cast<std::uint64_t>(i));
      const Point2f o = f.sample({u32_to_unit_float(static_cast<std::uint32_t>(h)),
                                  u32_to_unit_float(static_cast<std::uint32_t>(h >> 32))});
      ASSERT_LE(std::fabs(o.x), radius);
      ASSERT_LE(std::fabs(o.y), radius);
      s2 += o.x * o.x;
    }
    s2 /= n;
    const double sigma = std::sqrt((m4 - m2 * m2) / n);
    // The 256-bin table is piecewise constant: its second moment differs from the exact
    // profile's by at most (bin width)²/12 = (3/256)²/12 ≈ 1.1e-5.
    EXPECT_NEAR(s2, m2, 4 * sigma + 1.2e-5) << type;
  }
  EXPECT_NEAR(PixelFilter("box", 0.5f).profile(0.4f), 1.0f, 0);
  EXPECT_EQ(PixelFilter("gaussian", 1.5f).profile(1.6f), 0.0f);
}

}  // namespace
}  // namespace facefarm
