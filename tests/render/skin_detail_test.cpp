// Pores stick to the skin: the relief is evaluated at the rest-pose (reference) position
// each vertex carries, so a deformed frame shows the same pores at the same places on
// the skin. Rendered: a patch of bumpy skin moved (and its camera and light with it)
// renders the same image when it carries its rest positions, a different one when the
// relief is evaluated at the world hit point (the old behaviour: pores sliding). And the
// built-in head's back-lit ear glows red (thin auricle meshes, the skin's random walk).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "anim/rig/face_pipeline.h"
#include "anim/rig/wrinkles.h"
#include "render_test_util.h"
#include "renderer/core/math.h"
#include "renderer/trace/skin_detail.h"

namespace facefarm {
namespace {

// A 12 mm square of skin in the plane y = oy, facing -Y (towards the camera), 8×8 quads.
anim::FrameMesh skin_patch(const Vec3f& offset) {
  anim::FrameMesh m;
  m.name = "patch";
  const int n = 8;
  const float half = 0.006f;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = -half + 2 * half * i / n, z = -half + 2 * half * j / n;
      m.positions.insert(m.positions.end(), {x + offset.x, offset.y, z + offset.z});
      m.normals.insert(m.normals.end(), {0, -1, 0});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});  // CCW seen from -Y
      m.parts.insert(m.parts.end(), {anim::SurfacePart::Skin, anim::SurfacePart::Skin});
    }
  return m;
}

// The patch seen from 25 mm, lit at a grazing angle so the relief shows, everything
// (camera, light) shifted by `offset`; diffuse skin with a strong bump.
Image render_patch(const anim::FrameMesh& mesh, const Vec3f& offset) {
  auto vec = [&](float x, float y, float z) {
    return "[" + std::to_string(x + offset.x) + ", " + std::to_string(y + offset.y) + ", " + std::to_string(z + offset.z) + "]";
  };
  const std::vector<std::string> o = {
      "render.resolution=[48,48]", "render.spp=2", "render.seed=3",
      "camera.position=" + vec(0, -0.025f, 0), "camera.look_at=" + vec(0, 0, 0),
      "environment.colour=0", "materials.skin.type=\"diffuse\"", "materials.skin.bump=1.5",
      "materials.skin.bump_scale=0.35",
      "lights=[{name = \"key\", position = " + vec(0.3f, -0.06f, 0.05f) + ", look_at = " + vec(0, 0, 0) +
          ", width = 0.05, height = 0.05, intensity = 40.0}]"};
  const SceneSpec s = parse_scene("", "patch.toml", ".", o);
  FrameRenderer r(s);
  r.set_geometry(test::single(mesh));
  return r.render(0, {});
}

double mean_relative_difference(const Image& a, const Image& b) {
  double diff = 0, sum = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    diff += std::abs(a.data[i] - b.data[i]);
    sum += std::abs(a.data[i]);
  }
  return diff / std::max(sum, 1e-30);
}

TEST(SkinDetailRender, PoresFollowTheSkinWhenItMoves) {
  const Vec3f zero{0, 0, 0};
  // 1.3 mm across the skin's plane: several pore sizes, so sliding pores change the image.
  const Vec3f moved{0.0013f, 0.0f, 0.0009f};
  anim::FrameMesh rest = skin_patch(zero);
  const Image before = render_patch(rest, zero);
  anim::FrameMesh deformed = skin_patch(moved);
  const Image sliding = render_patch(deformed, moved);  // no rest positions: world-space relief
  deformed.reference_positions = rest.positions;
  const Image sticking = render_patch(deformed, moved);
  const double d_stick = mean_relative_difference(before, sticking);
  const double d_slide = mean_relative_difference(before, sliding);
  // Only float rounding of the shifted hit points differs when the pores stick.
  EXPECT_LT(d_stick, 0.01) << "sliding: " << d_slide;
  EXPECT_GT(d_slide, 0.05) << "the relief is too faint for this test to tell";
  std::printf("moved patch vs rest: %.5f with rest positions, %.5f without\n", d_stick, d_slide);
  test::maybe_write_preview(sticking, "pores_sticking");
  test::maybe_write_preview(sliding, "pores_sliding");
}

// Wrinkles (anim/rig/wrinkles.h) are shading detail: a horizontal furrow across the
// patch, 0.5 mm deep and 1.5 mm wide, lit from above, darkens the rows of its upper wall
// (facing down, away from the light) and brightens its lower wall; at activation 0 the
// frame is bit-identical to one without the field, and the normal's tilt on the wall
// is the height field's slope.
TEST(SkinDetailRender, WrinklesTiltTheShadingNormalByTheirSlope) {
  anim::WrinkleField field;
  field.wrinkles.push_back({"furrow", {}, {-1, -1, -1}, {1, 1, 1}, [](const Vec3& p, const Vec3&) {
                              return -0.0005 * std::exp(-(p.z * p.z) / (0.0015 * 0.0015));
                            }});
  const auto shared = std::make_shared<const anim::WrinkleField>(field);
  // The slope on the upper wall (z = w): dh/dz = 0.0005 e^-1 2/w = 0.2453.
  const float one = 1.0f, off = 0.0f;
  const Vec3f up = perturb_normal_by_wrinkles({0, -1, 0}, {0, 0, 0.0015f}, field, &one);
  EXPECT_NEAR(up.z, -0.2453 / std::sqrt(1 + 0.2453 * 0.2453), 0.002);
  const Vec3f flat = perturb_normal_by_wrinkles({0, -1, 0}, {0, 0, 0.0015f}, field, &off);
  EXPECT_EQ(flat.x, 0.0f);
  EXPECT_EQ(flat.y, -1.0f);
  EXPECT_EQ(flat.z, 0.0f);

  // Rendered: lit from above (a light over the patch), no pores.
  const auto render = [](const anim::FrameMesh& mesh) {
    const SceneSpec s = parse_scene(
        "", "patch.toml", ".",
        {"render.resolution=[48,48]", "render.spp=8", "render.seed=3", "camera.position=[0, -0.025, 0]",
         "camera.look_at=[0, 0, 0]", "environment.colour=0", "materials.skin.type=\"diffuse\"", "materials.skin.bump=0",
         "lights=[{name = \"key\", position = [0.0, -0.03, 0.3], look_at = [0, 0, 0], width = 0.05, height = 0.05, "
         "intensity = 40.0}]"});
    FrameRenderer r(s);
    r.set_geometry(test::single(mesh));
    return r.render(0, {});
  };
  anim::FrameMesh plain = skin_patch({0, 0, 0});
  const Image without = render(plain);
  anim::FrameMesh wrinkled = plain;
  wrinkled.wrinkles = shared;
  wrinkled.wrinkle_activation = {0.0f};
  EXPECT_EQ(render(wrinkled).data, without.data);
  wrinkled.wrinkle_activation = {1.0f};
  const Image with = render(wrinkled);
  // Rows: the image's +Z is up (row 0 at the top); the 12 mm patch fills about 38 of the
  // 48 rows at 25 mm, so a row is ~0.3 mm: the walls are ~5 rows above and below the middle.
  const auto row_mean = [&](const Image& img, int row) { return test::channel_mean(img, 0, 16, row, 32, row + 2); };
  const double upper = row_mean(with, 24 - 6) / row_mean(without, 24 - 6);
  const double lower = row_mean(with, 24 + 4) / row_mean(without, 24 + 4);
  const double far = row_mean(with, 4) / row_mean(without, 4);
  std::printf("furrow lit from above: upper wall %.3f, lower wall %.3f, far row %.3f of the unwrinkled\n", upper, lower, far);
  EXPECT_LT(upper, 0.9);
  EXPECT_GT(lower, 1.02);
  EXPECT_NEAR(far, 1.0, 0.01);
  test::maybe_write_preview(with, "wrinkle_furrow");
}

// The face pipeline gives the built-in skin its rest-pose positions in every frame, so a
// frame with the jaw dropped evaluates the relief where its skin was at rest.
TEST(SkinDetailRender, PipelineCarriesTheRestPositionsIntoDeformedFrames) {
  const SceneSpec s = parse_scene("", "jaw.toml", ".",
                                  {"animation.timeline=[{to = \"surprise\", duration = 0.5}]",
                                   "face.subdivision_level=1"});
  anim::FacePipeline pipeline(s.face, s.animation);
  const anim::FrameGeometry rest = pipeline.geometry_at(0.0);
  const anim::FrameGeometry open = pipeline.geometry_at(0.5);
  const auto& ref = open.meshes[0].reference_positions;
  ASSERT_EQ(ref.size(), open.meshes[0].positions.size());
  EXPECT_EQ(ref, rest.meshes[0].reference_positions);
  // The chin moved (millimetres) while its reference did not; at rest the two agree.
  double moved = 0, rest_offset = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    moved = std::max(moved, double(std::abs(open.meshes[0].positions[i] - ref[i])));
    rest_offset = std::max(rest_offset, double(std::abs(rest.meshes[0].positions[i] - ref[i])));
  }
  EXPECT_GT(moved, 0.005);
  EXPECT_LT(rest_offset, 0.001);
}

// Ears: the built-in head's auricle, back-lit (a softbox behind the head, nothing in
// front), glows red: the light that reaches the camera through it has lost its green
// and blue in the skin's volume. Measured over the ear's middle (8×8 of 48×48 pixels):
// red/green 7.97 with the auricle of anim/head/ear.h (7.57 before its front edge was
// smoothed), 5.3 with the flat leaf before it, 1.56 with the earlier ear (a plate of the
// head's field, 11 mm thick, lit only round its rim).
TEST(EarRender, BackLitEarGlowsRed) {
  const SceneSpec s = parse_scene(
      "", "ear.toml", ".",
      {"render.resolution=[48,48]", "render.spp=16", "render.seed=1", "camera.position=[0.40, 0.085, -0.01]",
       "camera.look_at=[0.0, 0.085, -0.01]", "environment.colour=0",
       "lights=[{name = \"back\", position = [0.12, 0.5, 0.0], look_at = [0.07, 0.08, -0.01], width = 0.3, "
       "height = 0.3, intensity = 30.0}]"});
  anim::FacePipeline pipeline(s.face, s.animation);
  FrameRenderer r(s);
  r.set_geometry(pipeline.geometry_at(0.0));
  const Image img = r.render(0, {});
  const double red = test::channel_mean(img, 0, 20, 20, 28, 28), green = test::channel_mean(img, 1, 20, 20, 28, 28);
  std::printf("back-lit ear: red %.3f green %.3f ratio %.2f\n", red, green, red / green);
  EXPECT_GT(red, 0.2) << "the ear is dark: no light comes through";
  EXPECT_GT(red / green, 3.0);
  test::maybe_write_preview(img, "ear_backlit");
}

// Thin skin keeps its colour (ears were pale grey leaves): a 2 mm slab of the default
// skin, lit and seen from the front with nothing behind it, renders the colour of a
// 20 mm block of it within 5 % per channel (the centre 16×16 of 32×32 pixels, 32 spp).
// With the half-space medium everywhere the slab's red was 0.78 of the block's.
Rgbf front_lit_colour(float depth) {
  const SceneSpec s = parse_scene(
      "", "slab.toml", ".",
      {"render.resolution=[32,32]", "render.spp=32", "render.seed=3", "camera.position=[0.0, -0.06, 0.0]",
       "camera.look_at=[0.0, 0.0, 0.0]", "camera.focal_length=85.0", "environment.colour=0",
       "lights=[{name = \"key\", position = [0.2, -0.5, 0.2], look_at = [0.0, 0.0, 0.0], width = 0.6, "
       "height = 0.6, intensity = 8.0}]"});
  FrameRenderer r(s);
  r.set_geometry(test::skin_box({-0.02f, 0.0f, -0.02f}, {0.02f, depth, 0.02f}));
  const Image img = r.render(0, {});
  Rgbf c;
  for (int k = 0; k < 3; ++k) c[k] = static_cast<float>(test::channel_mean(img, k, 8, 8, 24, 24));
  return c;
}

TEST(SkinRender, ThinSlabRendersTheColourOfThickSkin) {
  const Rgbf thin = front_lit_colour(2e-3f), thick = front_lit_colour(20e-3f);
  std::printf("2 mm slab %.4f %.4f %.4f, 20 mm block %.4f %.4f %.4f, ratio %.3f %.3f %.3f\n", thin.x, thin.y,
              thin.z, thick.x, thick.y, thick.z, thin.x / thick.x, thin.y / thick.y, thin.z / thick.z);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(thin[c] / thick[c], 1.0f, 0.05f) << "channel " << c;
}

// Skin grain: a 40 mm block of the default skin under a studio softbox, rendered at
// 16 spp with two seeds; the noise (RMS of the difference / √2, relative to the mean,
// per channel) against the same block as diffuse skin of the same colour. One random
// walk per pixel sample, whose distances follow one hero channel, serves mostly that
// channel: red/green grain, ≈ 6× the diffuse noise on the default head. Measured on
// this block: see the message below (main: one walk per sample).
struct Noise {
  Rgbf relative;  // per channel: RMS(seed 1 − seed 2)/√2 over the mean
  double seconds = 0;
};
struct BlockRenders {
  Noise noise;
  Rgbf mean;  // per channel, both seeds
};
BlockRenders block_renders(const std::string& skin_type, int camera_walks = 3) {
  BlockRenders out;
  Noise& n = out.noise;
  Image img[2];
  for (int k = 0; k < 2; ++k) {
    const SceneSpec s = parse_scene(
        "", "block.toml", ".",
        {"render.resolution=[32,32]", "render.spp=16", "render.seed=" + std::to_string(k + 1),
         "render.skin_camera_walks=" + std::to_string(camera_walks),
         "camera.position=[0.0, -0.06, 0.0]", "camera.look_at=[0.0, 0.0, 0.0]", "camera.focal_length=85.0",
         "materials.skin.type=\"" + skin_type + "\"", "environment.colour=[0.02, 0.02, 0.025]",
         "lights=[{name = \"key\", position = [0.35, -0.45, 0.35], look_at = [0.0, 0.0, 0.0], width = 0.6, "
         "height = 0.6, intensity = 8.0}]"});
    FrameRenderer r(s);
    r.set_geometry(test::skin_box({-0.02f, 0.0f, -0.02f}, {0.02f, 0.02f, 0.02f}));
    const auto start = std::chrono::steady_clock::now();
    img[k] = r.render(0, {});
    n.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  for (int c = 0; c < 3; ++c) {
    double d2 = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) d2 += sqr(double(img[0].at(x, y, c)) - img[1].at(x, y, c));
    const double mean = 0.5 * (test::channel_mean(img[0], c) + test::channel_mean(img[1], c));
    n.relative[c] = static_cast<float>(std::sqrt(d2 / (32 * 32) / 2) / mean);
    out.mean[c] = static_cast<float>(mean);
  }
  test::maybe_write_preview(img[0], "block_" + skin_type);
  return out;
}
Noise block_noise(const std::string& skin_type) { return block_renders(skin_type).noise; }

TEST(SkinNoise, WalkGrainStaysNearTheDiffuseNoise) {
  const Noise skin = block_noise("skin"), diffuse = block_noise("diffuse");
  float worst = 0;
  for (int c = 0; c < 3; ++c) worst = std::max(worst, skin.relative[c] / diffuse.relative[c]);
  std::printf("block noise: skin %.4f %.4f %.4f (%.2f s), diffuse %.4f %.4f %.4f (%.2f s); worst ratio %.2f\n",
              skin.relative.x, skin.relative.y, skin.relative.z, skin.seconds, diffuse.relative.x,
              diffuse.relative.y, diffuse.relative.z, diffuse.seconds, worst);
  EXPECT_LT(worst, 4.5f);
}

// render.skin_camera_walks: one walk at the camera vertex (hero channel at random, the
// one-sample balance heuristic over the channels) against three (one per hero). On the
// row-6 head (docs/tracer_throughput.md) one walk was 1.5-1.6x noisier in every channel
// for 0.65x the CPU time, which is why three are the default. Here, on the block: the
// same mean within the noise, and one walk noisier in every channel.
TEST(SkinNoise, OneCameraWalkIsNoisierInEveryChannel) {
  const BlockRenders three = block_renders("skin", 3), one = block_renders("skin", 1);
  std::printf("block, 3 walks: noise %.4f %.4f %.4f mean %.4f %.4f %.4f; 1 walk: noise %.4f %.4f %.4f mean %.4f %.4f %.4f\n",
              three.noise.relative.x, three.noise.relative.y, three.noise.relative.z, three.mean.x, three.mean.y,
              three.mean.z, one.noise.relative.x, one.noise.relative.y, one.noise.relative.z, one.mean.x, one.mean.y,
              one.mean.z);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(one.noise.relative[c], 1.2f * three.noise.relative[c]) << "channel " << c;
    // The means of 2 x 1024 pixels at 16 spp: the pixel filter correlates neighbours (about
    // 4 pixels' worth), so the ratio's standard error is about the 1-walk noise / 19; ±3.5 of them.
    EXPECT_NEAR(one.mean[c] / three.mean[c], 1.0f, 6.0f * one.noise.relative[c] / 32.0f) << "channel " << c;
  }
}

}  // namespace
}  // namespace facefarm
