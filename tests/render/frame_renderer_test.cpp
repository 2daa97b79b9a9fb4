// Smoke and determinism tests of the whole FrameRenderer on the default scene's head.
#include <gtest/gtest.h>

#include <cstring>

#include "anim/face_pipeline.h"
#include "render_test_util.h"

namespace facefarm {
namespace {

SceneSpec small_head_scene(int w, int h, int spp, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {"render.resolution=[" + std::to_string(w) + "," + std::to_string(h) + "]",
                                "render.spp=" + std::to_string(spp)};
  o.insert(o.end(), extra.begin(), extra.end());
  return parse_scene("", "head.toml", ".", o);
}

anim::FrameGeometry head_geometry(const SceneSpec& s) {
  anim::FacePipeline pipeline(s.face, s.animation);
  return pipeline.geometry_at(0.0);
}

// Default scene (constant environment 0.05, key + fill rect lights): the head covers the
// centre (A = 1, lit, brighter than the environment); a corner pixel sees only the
// constant environment, so every sample there is exactly 0.05 and so is the mean.
TEST(FrameRenderer, HeadIsLitAndBackgroundIsTheEnvironment) {
  const SceneSpec s = small_head_scene(48, 32, 4);
  FrameRenderer r(s);
  r.set_geometry(head_geometry(s));
  RenderStats stats;
  const Image img = r.render(0, {}, &stats);
  test::maybe_write_preview(img, "head_smoke");
  ASSERT_EQ(img.channels, (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(img.at(24, 16, 3), 1.0f);
  EXPECT_GT(img.at(24, 16, 0), 0.1f);
  EXPECT_EQ(img.at(0, 0, 3), 0.0f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(0, 0, c), 0.05f, 1e-6f);
  EXPECT_EQ(stats.camera_samples, 48u * 32u * 4u);
  EXPECT_GT(stats.rays, stats.camera_samples);
  EXPECT_EQ(stats.nonfinite_samples, 0u);
}

// The image is a pure function of (scene, geometry, seed, frame): 1 and 2 threads, and
// different tile sizes, give the same bits.
TEST(FrameRenderer, BitIdenticalForAnyThreadCountAndTileSize) {
  SceneSpec s = small_head_scene(40, 28, 4, {"render.aovs=[\"albedo\",\"N\",\"Z\",\"variance\"]"});
  const auto geometry = head_geometry(s);
  FrameRenderer a(s);
  a.set_geometry(geometry);
  a.set_thread_count(1);
  const Image one = a.render(3);
  a.set_thread_count(2);
  const Image two = a.render(3);
  s.render.tile_size = 7;
  FrameRenderer b(s);
  b.set_geometry(geometry);
  const Image tiled = b.render(3);
  ASSERT_EQ(one.data.size(), two.data.size());
  EXPECT_EQ(std::memcmp(one.data.data(), two.data.data(), one.data.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(one.data.data(), tiled.data.data(), one.data.size() * sizeof(float)), 0);
  // Another frame index is other noise.
  const Image other = a.render(4);
  EXPECT_NE(std::memcmp(one.data.data(), other.data.data(), one.data.size() * sizeof(float)), 0);
}

// Moving the vertices with unchanged topology refits; new topology rebuilds.
TEST(FrameRenderer, RefitWhenTopologyIsUnchanged) {
  const SceneSpec s = small_head_scene(16, 16, 1);
  FrameRenderer r(s);
  auto g = head_geometry(s);
  r.set_geometry(g);
  RenderStats stats;
  r.render(0, {}, &stats);
  EXPECT_FALSE(stats.refit);
  for (std::size_t i = 0; i < g.meshes[0].positions.size(); i += 3) g.meshes[0].positions[i] *= 1.01f;
  r.set_geometry(g);
  r.render(0, {}, &stats);
  EXPECT_TRUE(stats.refit);
  g.meshes[0].triangles.resize(g.meshes[0].triangles.size() - 3);
  g.meshes[0].parts.pop_back();
  r.set_geometry(g);
  r.render(0, {}, &stats);
  EXPECT_FALSE(stats.refit);
}

}  // namespace
}  // namespace facefarm
