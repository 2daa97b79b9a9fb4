// Hair strands in the renderer: a brow close-up is bit-identical for 1 and 2 threads,
// the strands change the image, and a scene without hair renders as before (no curves:
// the geometry with its curves removed gives the very same pixels as hair off).
#include <gtest/gtest.h>

#include <cstring>

#include "anim/rig/face_pipeline.h"
#include "renderer/scene/scene_parser.h"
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

}  // namespace
}  // namespace facefarm
