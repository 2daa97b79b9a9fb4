// The studio presets in scenes/studio/ parse, are three-point (key, fill, rim rect
// lights; the key brighter than the fill in irradiance at the face), keep every light out
// of the camera's view (geometrically, and in a render without the head), and render.
#include <gtest/gtest.h>

#include <filesystem>

#include "anim/rig/face_pipeline.h"
#include "render_test_util.h"
#include "renderer/trace/lights.h"

namespace facefarm {
namespace {

// Irradiance at the origin from a rect light, estimated as L·A·cos θ_l·cos θ_r / d² with
// the receiver facing the light (a point-source approximation, fine at 0.8 m).
double approx_irradiance(const LightSpec& l) {
  const Vec3 d = l.position - Vec3{0, 0, 0.02};
  const double dist = length(d);
  const double cos_l = dot(normalize(l.look_at - l.position), normalize(d * -1.0));
  return l.intensity * l.width_m * l.height_m * cos_l / (dist * dist);
}

// True when some point of the rect light (a 41 × 41 grid over it, edges included) lies
// inside the camera's field of view at the preset's own resolution: the light would be
// in the picture.
bool rect_light_in_view(const CameraSpec& cam, int width, int height, const LightSpec& l) {
  const Vec3 forward = normalize(cam.look_at - cam.position);
  const Vec3 right = normalize(cross(forward, cam.up));
  const Vec3 up_cam = cross(right, forward);
  const double tan_x = cam.sensor_width_mm / (2 * cam.focal_length_mm);
  const double tan_y = tan_x * height / width;
  const Vec3 n = normalize(l.look_at - l.position);
  const Vec3 world_up = std::fabs(n.z) > 0.999 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  const Vec3 u = normalize(cross(world_up, n)), v = cross(n, u);
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      const Vec3 p = l.position + u * (l.width_m * (i / 40.0 - 0.5)) + v * (l.height_m * (j / 40.0 - 0.5));
      const Vec3 d = p - cam.position;
      const double z = dot(d, forward);
      if (z > 0 && std::fabs(dot(d, right) / z) <= tan_x && std::fabs(dot(d, up_cam) / z) <= tan_y) return true;
    }
  return false;
}

double channel_sum(const Image& img) {
  double s = 0;
  for (float v : img.data) s += v;
  return s;
}

TEST(StudioPresets, ThreePointPresetsParseAndRender) {
  const std::filesystem::path dir = std::filesystem::path(FACEFARM_SOURCE_DIR) / "scenes" / "studio";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    const SceneSpec full = load_scene(entry.path());
    for (const auto& l : full.lights)
      EXPECT_FALSE(rect_light_in_view(full.camera, full.render.width, full.render.height, l)) << l.name;
    SceneSpec s = load_scene(entry.path(), {"render.resolution=[24,24]", "render.spp=2"});
    ASSERT_EQ(s.lights.size(), 3u);
    EXPECT_EQ(s.lights[0].name, "key");
    EXPECT_EQ(s.lights[1].name, "fill");
    EXPECT_EQ(s.lights[2].name, "rim");
    for (const auto& l : s.lights) EXPECT_EQ(l.type, "rect");
    EXPECT_GT(approx_irradiance(s.lights[0]), 1.5 * approx_irradiance(s.lights[1]));
    EXPECT_GT(s.lights[2].position.y, 0.0);  // the rim is behind the head

    anim::FacePipeline pipeline(s.face, s.animation);
    FrameRenderer r(s);
    r.set_geometry(pipeline.geometry_at(0.0));
    RenderStats stats;
    const Image img = r.render(0, {}, &stats);
    EXPECT_EQ(stats.nonfinite_samples, 0u);
    EXPECT_GT(channel_sum(img), 0.0);
    // No light in view: without the head every camera ray sees only the environment.
    FrameRenderer empty(s);
    const Image bare = empty.render(0);
    const double env = s.environment.colour[1] * s.environment.intensity;
    for (int y = 0; y < bare.height; ++y)
      for (int x = 0; x < bare.width; ++x) {
        EXPECT_EQ(bare.at(x, y, 3), 0.0f) << x << "," << y;
        EXPECT_NEAR(bare.at(x, y, 1), env, 1e-5) << x << "," << y;
      }
  }
  EXPECT_GE(count, 3);
}

}  // namespace
}  // namespace facefarm
