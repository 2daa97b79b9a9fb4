// Smoke and determinism tests of the whole FrameRenderer on the default scene's head.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include <filesystem>
#include <fstream>

#include <OpenImageIO/imageio.h>

#include "anim/rig/face_pipeline.h"
#include "renderer/io/exr_writer.h"
#include "render_test_util.h"
#include "renderer/trace/skin_slab.h"

namespace facefarm {
namespace {

SceneSpec small_head_scene(int w, int h, int spp, const std::vector<std::string>& extra = {}) {
  // The scene is stated here, not inherited from the parser's defaults: camera 0.6 m in
  // front of the head, constant environment 0.05, key + fill rect lights.
  std::vector<std::string> o = {"render.resolution=[" + std::to_string(w) + "," + std::to_string(h) + "]",
                                "render.spp=" + std::to_string(spp),
                                "camera.position=[0, -0.6, 0.02]", "camera.look_at=[0, 0, 0.02]",
                                "environment.colour=0.05",
                                "lights=[{name = \"key\", position = [0.45, -0.75, 0.45], look_at = [0, 0, 0.02], "
                                "width = 0.6, height = 0.6, intensity = 6.0}, {name = \"fill\", position = "
                                "[-0.7, -0.6, 0.1], look_at = [0, 0, 0.02], width = 0.6, height = 0.6, intensity = 1.5}]"};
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
  // Lit: well above the 0.05 environment (a block mean: skin's walk is noisy at 4 spp).
  EXPECT_GT(test::channel_mean(img, 0, 21, 13, 27, 19), 0.08);
  EXPECT_EQ(img.at(0, 0, 3), 0.0f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(0, 0, c), 0.05f, 1e-6f);
  EXPECT_EQ(stats.camera_samples, 48u * 32u * 4u);
  EXPECT_GT(stats.rays, stats.camera_samples);
  EXPECT_EQ(stats.nonfinite_samples, 0u);
  EXPECT_EQ(stats.leaked_walks, 0u);  // the built-in head is closed
}

// Walks that leave a skin mesh through an opening no cap closes are lost light: the frame
// says how many. A 2 mm skin slab seen from above, open underneath: welded (caps built)
// nothing leaks; deforming without rest positions (left unwelded, so uncapped) the walks
// reaching the open bottom leave and are counted.
TEST(FrameRenderer, CountsWalksLostThroughAnUncappedOpening) {
  SceneSpec s = parse_scene("", "slab.toml", ".", {"render.resolution=[16,16]", "render.spp=4"});
  s.camera.position = {0, -0.03, 0.03};
  s.camera.look_at = {0, 0, 0};
  auto leaked = [&](bool deforming) {
    anim::FrameGeometry g = test::skin_box({-0.01f, -0.01f, -0.002f}, {0.01f, 0.01f, 0}, true);
    g.meshes[0].deforming = deforming;
    FrameRenderer r(s);
    r.set_geometry(g);
    RenderStats stats;
    r.render(0, {}, &stats);
    return stats.leaked_walks;
  };
  const std::uint64_t capped = leaked(false), uncapped = leaked(true);
  std::printf("leaked walks: capped %llu, uncapped %llu\n", static_cast<unsigned long long>(capped),
              static_cast<unsigned long long>(uncapped));
  EXPECT_EQ(capped, 0u);
  EXPECT_GT(uncapped, 16u);
}

// Progress: one call per tile, in order 1..total, total = ceil(w/16)·ceil(h/16).
// The thin-skin slab table (skin_slab.h, 4.5 ms) is built when a renderer with a
// subsurface material is set up, not lazily at the first skin hit inside the first
// frame's render phase, where the other render threads would wait on it (issue 13, row 7).
TEST(FrameRenderer, SkinSceneBuildsItsSlabTableAtSetupNotInTheFirstFrame) {
  ASSERT_FALSE(slab_inversion_prepared());  // each test runs in its own process
  const SceneSpec s = small_head_scene(8, 8, 1);
  ASSERT_TRUE(std::any_of(s.materials.begin(), s.materials.end(), [](const auto& m) { return m.second.type == "skin"; }));
  FrameRenderer r(s);
  EXPECT_TRUE(slab_inversion_prepared());
}

TEST(FrameRenderer, ProgressCountsTilesInOrder) {
  const SceneSpec s = small_head_scene(40, 20, 1);
  FrameRenderer r(s);
  r.set_geometry(head_geometry(s));
  std::vector<int> calls;
  r.render(0, [&](int done, int total) {
    EXPECT_EQ(total, 3 * 2);
    calls.push_back(done);
  });
  EXPECT_EQ(calls, (std::vector<int>{1, 2, 3, 4, 5, 6}));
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

std::vector<float> read_exr_pixels(const std::filesystem::path& path, int* channels) {
  auto in = OIIO::ImageInput::open(path.string());
  EXPECT_TRUE(in) << path;
  if (!in) return {};
  const auto& spec = in->spec();
  *channels = spec.nchannels;
  std::vector<float> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data());
  return px;
}

// Through the project's EXR writer (float32 and the default half): the files written
// from a 1-thread and a 2-thread render hold bit-identical pixels in every channel.
TEST(FrameRenderer, ExrPixelsIdenticalForOneAndTwoThreads) {
  const SceneSpec s = small_head_scene(32, 24, 4, {"render.aovs=[\"albedo\",\"Z\",\"variance\"]"});
  FrameRenderer r(s);
  r.set_geometry(head_geometry(s));
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_render_determinism_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (bool half : {false, true}) {
    ExrOptions options;
    options.half = half;
    r.set_thread_count(1);
    write_exr_atomic(dir / "one.exr", r.render(1), options);
    r.set_thread_count(2);
    write_exr_atomic(dir / "two.exr", r.render(1), options);
    int ca = 0, cb = 0;
    const auto a = read_exr_pixels(dir / "one.exr", &ca), b = read_exr_pixels(dir / "two.exr", &cb);
    ASSERT_EQ(ca, 9);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "half=" << half;
  }
  std::filesystem::remove_all(dir);
}

// Autofocus: with camera.autofocus_eyes the focus distance is the view-axis distance to
// the centroid of the pupil triangles: two "pupil" spheres at y = −0.05 m, camera at
// y = −0.6 m looking along +Y → 0.55 m; without pupils it falls back to the spec.
TEST(FrameRenderer, AutofocusOnThePupils) {
  SceneSpec s = small_head_scene(8, 8, 1, {"camera.autofocus_eyes=true", "camera.f_stop=2.8"});
  FrameRenderer r(s);
  anim::FrameGeometry g;
  g.meshes.push_back(test::uv_sphere(0.01f, {-0.03, -0.05, 0.02}, 8, 4, false, anim::SurfacePart::Pupil));
  g.meshes.push_back(test::uv_sphere(0.01f, {0.03, -0.05, 0.02}, 8, 4, false, anim::SurfacePart::Pupil));
  r.set_geometry(g);
  RenderStats stats;
  r.render(0, {}, &stats);
  EXPECT_NEAR(stats.focus_distance_m, 0.55, 1e-4);
  r.set_geometry(test::single(test::uv_sphere(0.1f, {0, 0, 0}, 8, 4, false)));
  r.render(0, {}, &stats);
  EXPECT_NEAR(stats.focus_distance_m, 0.6, 1e-6);  // distance to look_at
}

// Geometry the renderer cannot use is a runtime error (exit code 1 in the CLI), never
// a crash inside Embree: an index past the vertex count, a missing part per triangle.
TEST(FrameRenderer, InconsistentMeshIsARuntimeError) {
  const SceneSpec s = small_head_scene(8, 8, 1);
  FrameRenderer r(s);
  auto bad_index = test::uv_sphere(0.1f, {0, 0, 0}, 8, 4, false);
  bad_index.triangles[5] = 10000;
  EXPECT_THROW(r.set_geometry(test::single(bad_index)), std::runtime_error);
  auto missing_part = test::uv_sphere(0.1f, {0, 0, 0}, 8, 4, false);
  missing_part.parts.pop_back();
  EXPECT_THROW(r.set_geometry(test::single(missing_part)), std::runtime_error);
  // The renderer still works with good geometry afterwards.
  r.set_geometry(test::single(test::uv_sphere(0.1f, {0, 0, 0.02}, 8, 4, false)));
  EXPECT_EQ(r.render(0).at(4, 4, 3), 1.0f);
}

// Moving the vertices with unchanged topology refits; new topology rebuilds. A sphere
// of radius 0.1 m in front of the camera covers the centre; moved 1 m to the side by a
// refit it must leave the view entirely (the BVH follows the vertices).
TEST(FrameRenderer, RefitWhenTopologyIsUnchanged) {
  const SceneSpec s = small_head_scene(16, 16, 1);
  FrameRenderer r(s);
  auto g = test::single(test::uv_sphere(0.1f, {0, 0, 0.02}, 32, 16, false));
  r.set_geometry(g);
  RenderStats stats;
  EXPECT_EQ(r.render(0, {}, &stats).at(8, 8, 3), 1.0f);
  EXPECT_FALSE(stats.refit);
  for (std::size_t i = 0; i < g.meshes[0].positions.size(); i += 3) g.meshes[0].positions[i] += 1.0f;
  r.set_geometry(g);
  const Image moved = r.render(0, {}, &stats);
  EXPECT_TRUE(stats.refit);
  for (int y = 0; y < moved.height; ++y)
    for (int x = 0; x < moved.width; ++x) EXPECT_EQ(moved.at(x, y, 3), 0.0f);
  g.meshes[0].triangles.resize(g.meshes[0].triangles.size() - 3);
  g.meshes[0].parts.pop_back();
  r.set_geometry(g);
  r.render(0, {}, &stats);
  EXPECT_FALSE(stats.refit);
  // The head's own meshes refit too (same topology frame to frame).
  const auto head = head_geometry(s);
  r.set_geometry(head);
  r.set_geometry(head);
  r.render(0, {}, &stats);
  EXPECT_TRUE(stats.refit);
}

}  // namespace
}  // namespace facefarm

namespace facefarm {
namespace {

// Adaptive sampling (render.adaptive_threshold): a pixel whose samples all agree (the
// constant environment, zero variance) stops at the minimum max(16, spp/8) = 16 of
// spp = 64; with the threshold off every pixel takes all 64; a noisy enclosure pixel at
// a strict threshold takes more than the minimum. Camera-sample counts add up.
TEST(FrameRenderer, AdaptiveSamplingStopsConvergedPixels) {
  SceneSpec s = small_head_scene(12, 12, 64, {"render.aovs=[\"samples\"]"});
  FrameRenderer off(s);
  off.set_geometry(head_geometry(s));
  RenderStats stats;
  const Image full = off.render(0, {}, &stats);
  EXPECT_EQ(full.at(0, 0, full.channel("samples")), 64.0f);
  EXPECT_EQ(stats.camera_samples, 12u * 12u * 64u);
  s.render.adaptive_threshold = 0.002;
  FrameRenderer on(s);
  on.set_geometry(head_geometry(s));
  const Image adaptive = on.render(0, {}, &stats);
  const int c = adaptive.channel("samples");
  EXPECT_EQ(adaptive.at(0, 0, c), 16.0f);   // background: the minimum, the pilot's count
  EXPECT_GT(adaptive.at(6, 6, c), 16.0f);   // the lit head needs more
  double total = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x) total += adaptive.at(x, y, c);
  // The work is the final samples plus the discarded pilot (16 per pixel at 64 spp).
  // At this strict threshold most head pixels need all 64, so the pilot costs more than
  // the budget saves (10224 camera samples vs 9216); the final estimates use fewer.
  EXPECT_EQ(static_cast<double>(stats.camera_samples), total + 12 * 12 * 16);
  EXPECT_LT(total, 12.0 * 12.0 * 64.0);
}

}  // namespace
}  // namespace facefarm

namespace facefarm {
namespace {

// A frame depends only on (scene, geometry, seed, frame), not on the BVH's history: the
// geometry of frame 30 rendered after frames 10 and 20 (BVH refit twice) and by a fresh
// renderer (BVH built once) gives bit-identical EXR pixels, as a farm job gives the same
// frames however it is chunked or resumed. Hits tied at exactly the same distance (shared
// edges between triangles and parts) must not be broken by traversal order.
void expect_history_independent(const SceneSpec& s, const std::string& what) {
  anim::FacePipeline pipeline(s.face, s.animation);
  const double fps = s.animation.fps;
  std::vector<anim::FrameGeometry> g;
  for (int f : {10, 20, 30}) g.push_back(pipeline.geometry_at(f / fps));
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_history_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  RenderStats stats;
  FrameRenderer refit(s);
  for (const auto& geometry : g) refit.set_geometry(geometry);
  write_exr_atomic(dir / "refit.exr", refit.render(30, {}, &stats), ExrOptions{});
  EXPECT_TRUE(stats.refit) << what;
  FrameRenderer fresh(s);
  fresh.set_geometry(g[2]);
  write_exr_atomic(dir / "fresh.exr", fresh.render(30), ExrOptions{});
  FrameRenderer chunked(s);  // "--frames 20-30": one refit
  chunked.set_geometry(g[1]);
  chunked.set_geometry(g[2]);
  write_exr_atomic(dir / "chunked.exr", chunked.render(30), ExrOptions{});
  int ca = 0, cb = 0, cc = 0;
  const auto a = read_exr_pixels(dir / "refit.exr", &ca), b = read_exr_pixels(dir / "fresh.exr", &cb),
             c = read_exr_pixels(dir / "chunked.exr", &cc);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  ASSERT_FALSE(a.empty());
  int differ = 0, differ_chunked = 0;
  float worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    differ += a[i] != b[i];
    differ_chunked += c[i] != b[i];
    worst = std::max(worst, std::abs(a[i] - b[i]));
  }
  EXPECT_EQ(differ, 0) << what << ": refit vs fresh build, largest difference " << worst;
  EXPECT_EQ(differ_chunked, 0) << what << ": one refit vs fresh build";
}

TEST(FrameRenderer, FrameDoesNotDependOnBvhHistoryDefaultHead) {
  expect_history_independent(small_head_scene(100, 125, 16, {"render.aovs=[\"N\",\"Z\",\"material\"]"}),
                             "default head");
}

TEST(FrameRenderer, FrameDoesNotDependOnBvhHistoryIctHead) {
  const std::filesystem::path scene = std::filesystem::path(FACEFARM_SOURCE_DIR) / "scenes" / "ict.toml";
  const std::filesystem::path obj = std::filesystem::path(FACEFARM_SHARED_DIR) / "assets/ict-facekit/generic_neutral_mesh.obj";
  if (!std::filesystem::exists(obj)) GTEST_SKIP() << "ICT-FaceKit head not found at " << obj;
  std::ifstream in(scene);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const SceneSpec s = parse_scene(text, scene.string(), scene.parent_path(),
                                  {"render.resolution=[100,125]", "render.spp=16", "render.aovs=[\"N\",\"Z\",\"material\"]"});
  expect_history_independent(s, "ICT head");
}

}  // namespace
}  // namespace facefarm

namespace facefarm {
namespace {

// Exact ties on purpose: one deforming mesh holds a grid of quads twice, copy A as skin,
// copy B as lips. At "frame 10" copy B lies 0.5 m behind copy A (the BVH groups the
// copies apart); at "frame 30" both coincide, so every ray hitting the grid finds two
// triangles at exactly the same distance. Which part is seen must not depend on whether
// the BVH was refit from frame 10 or built at frame 30.
anim::FrameGeometry doubled_grid(float offset_of_copy_b) {
  anim::FrameMesh m;
  m.name = "grid";
  constexpr int kN = 24;
  for (int copy = 0; copy < 2; ++copy) {
    const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size() / 3);
    for (int j = 0; j <= kN; ++j)
      for (int i = 0; i <= kN; ++i) {
        m.positions.insert(m.positions.end(), {-0.1f + 0.2f * i / kN, (copy ? offset_of_copy_b : 0.0f),
                                               -0.08f + 0.2f * j / kN});
        m.normals.insert(m.normals.end(), {0, -1, 0});
      }
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        const std::uint32_t a = base + j * (kN + 1) + i, b = a + 1, c = a + kN + 1, d = c + 1;
        m.triangles.insert(m.triangles.end(), {a, b, c, b, d, c});
        const auto part = copy ? anim::SurfacePart::Lips : anim::SurfacePart::Skin;
        m.parts.insert(m.parts.end(), {part, part});
      }
  }
  return test::single(std::move(m));
}

TEST(FrameRenderer, ExactTiesDoNotDependOnBvhHistory) {
  SceneSpec s = small_head_scene(48, 48, 4, {"render.aovs=[\"material\"]"});
  s.materials["lips"].albedo = {0.9, 0.1, 0.1};
  s.materials["skin"].albedo = {0.1, 0.9, 0.1};
  FrameRenderer refit(s), fresh(s);
  refit.set_geometry(doubled_grid(0.5f));
  refit.set_geometry(doubled_grid(0.0f));
  fresh.set_geometry(doubled_grid(0.0f));
  RenderStats stats;
  const Image a = refit.render(30, {}, &stats);
  ASSERT_TRUE(stats.refit);
  const Image b = fresh.render(30);
  int differ = 0, lips = 0;
  const int mc = a.channel("material");
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      differ += a.at(x, y, mc) != b.at(x, y, mc);
      lips += b.at(x, y, mc) == static_cast<float>(std::distance(s.materials.begin(), s.materials.find("lips")));
    }
  EXPECT_EQ(differ, 0) << "pixels whose material differs between refit and fresh build (" << lips
                       << " show lips in the fresh build)";
  EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace facefarm
