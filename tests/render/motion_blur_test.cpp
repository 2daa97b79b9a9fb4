// Deformation motion blur: shutter 0 is bit-identical to no blur whatever the close
// geometry; a sphere moving across the frame covers each pixel for the fraction of the
// shutter the analytic silhouette says (alpha = coverage); hits report the mesh where
// it is at the ray's time.
#include <gtest/gtest.h>

#include <cstring>

#include "render_test_util.h"
#include "renderer/trace/embree_scene.h"

namespace facefarm {
namespace {

constexpr float kRadius = 0.05f, kDistance = 1.0f, kTravel = 0.15f;  // metres
constexpr int kWidth = 128, kHeight = 17;

SceneSpec sphere_scene(double shutter, int spp) {
  return parse_scene("", "blur.toml", ".",
                     {"render.resolution=[" + std::to_string(kWidth) + "," + std::to_string(kHeight) + "]",
                      "render.spp=" + std::to_string(spp), "render.filter=\"box\"", "render.filter_radius=0.5",
                      "render.shutter=" + std::to_string(shutter), "camera.position=[0, -1, 0]",
                      "camera.look_at=[0, 0, 0]", "camera.focal_length=50", "camera.sensor_width=36",
                      "environment.type=\"none\"",
                      "lights=[{name = \"key\", position = [0.3, -2, 0.5], look_at = [0, 0, 0], width = 0.3, "
                      "height = 0.3, intensity = 4.0}]"});
}

anim::FrameGeometry sphere_at(float x) {
  anim::FrameMesh m = test::uv_sphere(kRadius, {x, 0, 0}, 96, 48, false);
  return test::single(std::move(m));
}

TEST(MotionBlur, ShutterZeroIsBitIdenticalToNoBlur) {
  const SceneSpec s = sphere_scene(0.0, 8);
  FrameRenderer still(s), blurred(s);
  still.set_geometry(sphere_at(-kTravel));
  blurred.set_motion_geometry(sphere_at(-kTravel), sphere_at(kTravel));
  const Image a = still.render(3), b = blurred.render(3);
  ASSERT_EQ(a.data.size(), b.data.size());
  EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0);
}

// Fraction of the shutter during which the pixel column at u (pixels from the image
// centre, on the centre row) sees the sphere moving from -kTravel to +kTravel in x:
// covered while the ray's angle is within the silhouette's angular radius of the
// centre's direction; averaged over the pixel's width (box filter) and over time.
double analytic_coverage(double u0) {
  const double f_px = 50.0 / 36.0 * kWidth;
  const int nx = 16, nt = 4000;
  double covered = 0;
  for (int i = 0; i < nx; ++i) {
    const double theta = std::atan((u0 - 0.5 + (i + 0.5) / nx) / f_px);
    for (int k = 0; k < nt; ++k) {
      const double xc = -kTravel + 2.0 * kTravel * (k + 0.5) / nt;
      const double centre = std::atan(xc / kDistance);
      const double half = std::asin(kRadius / std::sqrt(xc * xc + double(kDistance) * kDistance));
      if (std::fabs(theta - centre) < half) covered += 1;
    }
  }
  return covered / (nx * nt);
}

TEST(MotionBlur, MovingSphereCoverageMatchesAnalytic) {
  const SceneSpec s = sphere_scene(1.0, 256);
  FrameRenderer r(s);
  r.set_motion_geometry(sphere_at(-kTravel), sphere_at(kTravel));
  const Image img = r.render(0);
  test::maybe_write_preview(img, "motion_blur_sphere");
  const int row = kHeight / 2;  // its centre is the image centre: the sphere's path
  double worst = 0, peak = 0;
  for (int x = 0; x < kWidth; ++x) {
    const double expected = analytic_coverage(x + 0.5 - 0.5 * kWidth);
    const double alpha = img.at(x, row, 3);
    worst = std::max(worst, std::fabs(alpha - expected));
    peak = std::max(peak, alpha);
    EXPECT_NEAR(alpha, expected, 0.03) << "column " << x;
  }
  // The blur really spreads the sphere: no pixel is covered for the whole shutter.
  EXPECT_LT(peak, 0.5);
  EXPECT_GT(peak, 0.25);
}

TEST(MotionBlur, HitsAreWhereTheMeshIsAtTheRayTime) {
  EmbreeScene scene;
  scene.set_motion_geometry(sphere_at(-kTravel), sphere_at(kTravel),
                            [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  for (float time : {0.0f, 0.25f, 0.5f, 1.0f}) {
    const float xc = -kTravel + 2 * kTravel * time;
    SurfaceHit hit;
    Ray ray{{xc, -1, 0}, {0, 1, 0}, INFINITY, time};
    ASSERT_TRUE(scene.intersect(ray, &hit)) << time;
    EXPECT_NEAR(hit.t, kDistance - kRadius, 1e-3f) << time;
    EXPECT_NEAR(hit.p.x, xc, 1e-3f) << time;
    EXPECT_NEAR(hit.p.y, -kRadius, 1e-3f) << time;
    EXPECT_GT(-hit.ns.y, 0.99f) << time;
    // A ray where the sphere is not at that time misses.
    Ray away{{xc + 3 * kRadius, -1, 0}, {0, 1, 0}, INFINITY, time};
    EXPECT_FALSE(scene.intersect(away, &hit)) << time;
    EXPECT_TRUE(scene.occluded({xc, -1, 0}, {0, 1, 0}, 2.0f, time));
  }
}

}  // namespace
}  // namespace facefarm
