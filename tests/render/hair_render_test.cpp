// Hair strands in the renderer: a brow close-up is bit-identical for 1 and 2 threads,
// the strands change the image, and a scene without hair renders as before (no curves:
// the geometry with its curves removed gives the very same pixels as hair off).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "anim/rig/face_pipeline.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/frame_renderer.h"

namespace facefarm {
namespace {

SceneSpec brow_scene(bool hair) {
  return parse_scene("", "hair.toml", ".",
                     {"render.resolution=[36,24]", "render.spp=4", "face.subdivision_level=1",
                      "camera.position=[0.036,-0.17,0.018]", "camera.look_at=[0.033,0,0.018]",
                      std::string("hair.enabled=") + (hair ? "true" : "false")});
}

bool same(const Image& a, const Image& b) {
  return a.data.size() == b.data.size() && std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

TEST(HairRender, BitIdenticalForOneAndTwoThreadsAndStrandsShow) {
  const SceneSpec s = brow_scene(true);
  anim::FacePipeline face(s.face, s.animation);
  anim::FrameGeometry g = face.geometry_at(0);
  ASSERT_EQ(g.curves.size(), 2u);
  FrameRenderer r(s);
  r.set_geometry(g);
  r.set_thread_count(1);
  const Image one = r.render(0);
  r.set_thread_count(2);
  const Image two = r.render(0);
  EXPECT_TRUE(same(one, two));
  // Without the curves the image differs (the brows are in view) ...
  g.curves.clear();
  FrameRenderer bare(s);
  bare.set_geometry(g);
  const Image without = bare.render(0);
  EXPECT_FALSE(same(one, without));
  // ... and equals the hair-off scene's render bit for bit.
  const SceneSpec off = brow_scene(false);
  anim::FacePipeline face_off(off.face, off.animation);
  const anim::FrameGeometry g_off = face_off.geometry_at(0);
  EXPECT_TRUE(g_off.curves.empty());
  FrameRenderer r_off(off);
  r_off.set_geometry(g_off);
  EXPECT_TRUE(same(without, r_off.render(0)));
}

// Scalp hair off (the default) renders bit for bit as a scene without the scalp keys,
// whatever they say; on, the hairline seen from the front changes and darkens.
Image hairline_view(const std::vector<std::string>& extra) {
  std::vector<std::string> keys = {"render.resolution=[36,24]", "render.spp=4", "face.subdivision_level=1",
                                   "camera.position=[0,-0.30,0.08]", "camera.look_at=[0,0,0.08]", "hair.enabled=true"};
  keys.insert(keys.end(), extra.begin(), extra.end());
  const SceneSpec s = parse_scene("", "scalp.toml", ".", keys);
  anim::FacePipeline face(s.face, s.animation);
  FrameRenderer r(s);
  r.set_geometry(face.geometry_at(0));
  return r.render(0);
}

double mean_luminance(const Image& im) {
  double sum = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const float* p = &im.data[(static_cast<std::size_t>(y) * im.width + x) * im.channels.size()];
      sum += 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    }
  return sum / (im.width * im.height);
}

TEST(HairRender, ScalpOffIsBitIdenticalAndOnDarkensTheHairline) {
  const Image plain = hairline_view({});
  const Image keyed_off = hairline_view({"hair.scalp=false", "hair.scalp_density=200", "hair.scalp_length=40",
                                         "hair.scalp_thickness=0.3", "materials.scalp_hair.eumelanin=0.2"});
  EXPECT_TRUE(same(plain, keyed_off));
  const Image on = hairline_view({"hair.scalp=true"});
  EXPECT_FALSE(same(plain, on));
  const double off_l = mean_luminance(plain), on_l = mean_luminance(on);
  std::printf("hairline view mean luminance: scalp off %.4f, on %.4f\n", off_l, on_l);
  EXPECT_LT(on_l, 0.8 * off_l);
}

// A frontal close-up of the left eye, brows off: lashes on or off. 0.6 mm per pixel
// at the lid; row 18 is at the camera's height, z = 6 mm, just above the upper margin.
Image eye_closeup(bool lashes) {
  const SceneSpec s = parse_scene("", "lashes.toml", ".",
                                  {"render.resolution=[48,36]", "render.spp=8", "face.subdivision_level=1",
                                   "camera.position=[0.032,-0.16,0.006]", "camera.look_at=[0.032,0,0.006]",
                                   "camera.focal_length=200", "hair.enabled=true", "hair.brows=false",
                                   std::string("hair.lashes=") + (lashes ? "true" : "false")});
  anim::FacePipeline face(s.face, s.animation);
  FrameRenderer r(s);
  r.set_geometry(face.geometry_at(0));
  return r.render(0);
}

// Mean luminance of rows [y0, y1) of the beauty channels.
double band_luminance(const Image& im, int y0, int y1) {
  const std::size_t nc = im.channel_count();
  double sum = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < im.width; ++x) {
      const float* p = &im.data[(static_cast<std::size_t>(y) * im.width + x) * nc];
      sum += 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    }
  return sum / ((y1 - y0) * im.width);
}

// Black upper lashes over the lid read as a dark fringe from the front: the band from
// the margin up to 2 mm above it (where the roots crowd) loses at least 27 % of its
// light, the band up to 4 mm at least 21 %. With 120 lashes of 0.10 mm they took
// 22.5 % and 17.8 %: a sparse comb over the bright lid, read as a pale grey fringe in
// the 1024² close-up (the lashes themselves are dark: without their cuticle highlight,
// ior 1.01, 23.8 %). Earlier still the lashes curled up and tapered less: 9.7 % and
// 6.5 % (margin..+4 mm, +2..+4 mm).
TEST(HairRender, UpperLashesDarkenTheLidSeenFromTheFront) {
  const Image with = eye_closeup(true), without = eye_closeup(false);
  // Row 18 − k is 0.6·k mm above z = 6 mm: rows 11..17 = margin..+4 mm, 11..14 = +2..+4 mm.
  // Rows 15..17 = margin..+2 mm.
  const double roots_on = band_luminance(with, 15, 18), roots_off = band_luminance(without, 15, 18);
  const double near_on = band_luminance(with, 11, 18), near_off = band_luminance(without, 11, 18);
  const double far_on = band_luminance(with, 11, 15), far_off = band_luminance(without, 11, 15);
  std::printf("margin..+2 mm: %.1f %%; margin..+4 mm: %.4f -> %.4f (%.1f %%); +2..+4 mm: %.4f -> %.4f (%.1f %%)\n",
              100 * (1 - roots_on / roots_off), near_off, near_on, 100 * (1 - near_on / near_off), far_off, far_on,
              100 * (1 - far_on / far_off));
  EXPECT_LT(roots_on, 0.73 * roots_off);
  EXPECT_LT(near_on, 0.79 * near_off);
  EXPECT_LT(far_on, 0.9 * far_off);
}

// Motion blur with hair: shutter 0 ignores the close geometry (strands and skin) bit for
// bit, even when the brows move between open and close.
TEST(HairRender, ShutterZeroWithHairIsBitIdenticalToNoBlur) {
  const SceneSpec s = parse_scene("", "hair.toml", ".",
                                  {"render.resolution=[36,24]", "render.spp=4", "face.subdivision_level=1",
                                   "camera.position=[0.036,-0.17,0.018]", "camera.look_at=[0.033,0,0.018]",
                                   "hair.enabled=true", "animation.timeline=[{to = \"surprise\", duration = 1.0}]"});
  ASSERT_EQ(s.render.shutter, 0.0);
  anim::FacePipeline face(s.face, s.animation);
  const anim::FrameGeometry open = face.geometry_at(0.5), close = face.geometry_at(0.9);
  ASSERT_EQ(open.curves.size(), 2u);
  ASSERT_NE(open.curves[0].points, close.curves[0].points);  // the brows do move
  FrameRenderer still(s), blurred(s);
  still.set_geometry(open);
  blurred.set_motion_geometry(open, close);
  EXPECT_TRUE(same(still.render(0), blurred.render(0)));
}

// With a shutter the strands are two Embree time steps: a ray finds a moving strand
// where it is at the ray's time (linear between open and close), and not where it was.
TEST(HairRender, MovingStrandIsHitWhereItIsAtTheRayTime) {
  auto strand_at = [](float x) {
    anim::FrameGeometry g;
    anim::CurveSet c;
    c.name = "eyelashes";
    c.part = anim::SurfacePart::Eyelash;
    c.points.resize(16);  // four control points x, y, z, radius [m]
    for (int k = 0; k < 4; ++k) {
      c.points[4 * k + 0] = x;
      c.points[4 * k + 1] = 0.0f;
      c.points[4 * k + 2] = -0.01f + 0.02f * k / 3.0f;
      c.points[4 * k + 3] = 0.5e-3f;
    }
    g.curves.push_back(c);
    return g;
  };
  EmbreeScene scene;
  const auto material = [](const anim::FrameMesh&, anim::SurfacePart) { return 0; };
  scene.set_motion_geometry(strand_at(-0.01f), strand_at(0.01f), material);
  SurfaceHit hit;
  for (float time : {0.0f, 0.25f, 0.5f, 1.0f}) {
    const float x = -0.01f + 0.02f * time;
    EXPECT_TRUE(scene.intersect(Ray{{x, -1, 0}, {0, 1, 0}, INFINITY, time}, &hit)) << time;
    EXPECT_TRUE(hit.hair);
    EXPECT_NEAR(hit.t, 1.0f - 0.5e-3f, 2e-5f) << time;
    EXPECT_NEAR(hit.tangent.z, 1.0f, 1e-4f);
    // 2 mm beside it (four radii) there is nothing at that time.
    EXPECT_FALSE(scene.intersect(Ray{{x + 0.002f, -1, 0}, {0, 1, 0}, INFINITY, time}, &hit)) << time;
    EXPECT_EQ(scene.occluded({x, -1, 0}, {0, 1, 0}, 2.0f, time), true) << time;
  }
}

}  // namespace
}  // namespace facefarm
