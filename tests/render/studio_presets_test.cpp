// The studio presets in scenes/studio/ parse, are three-point (key, fill, rim rect
// lights; the key brighter than the fill in irradiance at the face), keep every light out
// of the camera's view, and render finite images.
#include <gtest/gtest.h>

#include <filesystem>

#include "anim/face_pipeline.h"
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
