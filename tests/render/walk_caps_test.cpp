// Caps over a walked mesh's openings (walk_caps.h): found where the mesh is open and
// nowhere else (split seams weld), wound outward, seen by walk rays only, and moved with
// a deforming mesh.
#include <gtest/gtest.h>

#include <cmath>

#include "render_test_util.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/walk_caps.h"

namespace facefarm {
namespace {

using test::skin_box;

constexpr float kHalf = 0.01f, kDepth = 0.02f;  // the box: 20 mm wide, z from −20 mm to 0

WalkCaps caps_of(const anim::FrameGeometry& g) {
  return find_walk_caps(g.meshes[0].triangles, g.meshes[0].vertex_count(), g.meshes[0].positions);
}

Vec3f cap_vertex(const WalkCaps& caps, const std::vector<float>& placed, std::uint32_t i) {
  (void)caps;
  return {placed[4 * i], placed[4 * i + 1], placed[4 * i + 2]};
}

TEST(WalkCaps, ClosedMeshHasNoneAndSplitSeamsWeld) {
  // skin_box gives every face its own four vertices: closed only once they weld.
  EXPECT_TRUE(caps_of(skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0})).triangles.empty());
  // A UV sphere closes at its seam and poles once they coincide exactly (its sin(2π)
  // is 1e-16, not 0: rounded to 2⁻²⁰ m here); left as computed they are openings.
  anim::FrameMesh sphere = test::uv_sphere(1.0f, {0, 0, 0}, 24, 12, false);
  EXPECT_FALSE(caps_of(test::single(sphere)).triangles.empty());
  for (float& x : sphere.positions) x = std::round(x * 1048576.0f) / 1048576.0f;
  EXPECT_TRUE(caps_of(test::single(sphere)).triangles.empty());
  // Not welded (no positions to weld by), every face of the box is its own opening.
  const anim::FrameMesh box = skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}).meshes[0];
  EXPECT_EQ(find_walk_caps(box.triangles, box.vertex_count(), {}).loop_count(), 6u);
}

TEST(WalkCaps, OpenBottomIsOneLoopWoundOutward) {
  const anim::FrameGeometry g = skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true);
  const WalkCaps caps = caps_of(g);
  ASSERT_EQ(caps.loop_count(), 1u);
  EXPECT_EQ(caps.loop_vertices.size(), 4u);  // the bottom's four corners
  ASSERT_EQ(caps.triangles.size(), 12u);     // one fan triangle per boundary edge
  std::vector<float> placed(4 * caps.vertex_count());
  place_walk_cap_vertices(caps, g.meshes[0].positions, placed.data());
  const Vec3f centroid = cap_vertex(caps, placed, 4);
  EXPECT_NEAR(centroid.x, 0, 1e-7);
  EXPECT_NEAR(centroid.y, 0, 1e-7);
  EXPECT_FLOAT_EQ(centroid.z, -kDepth);
  for (std::size_t t = 0; t < 4; ++t) {
    const Vec3f a = cap_vertex(caps, placed, caps.triangles[3 * t]), b = cap_vertex(caps, placed, caps.triangles[3 * t + 1]),
                c = cap_vertex(caps, placed, caps.triangles[3 * t + 2]);
    EXPECT_FLOAT_EQ(a.z, -kDepth);
    const Vec3f n = cross(b - a, c - a);
    EXPECT_LT(n.z, 0) << "cap triangle " << t << " faces into the box";
  }
}

// The open box as a scene whose material 0 is walked.
void build(EmbreeScene& scene, const anim::FrameGeometry& g) {
  scene.set_subsurface_materials({true});
  scene.set_geometry(g, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
}

TEST(WalkCaps, OnlyWalkRaysMeetTheCap) {
  EmbreeScene scene;
  build(scene, skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true));
  const Ray down{{0, 0, -0.005f}, {0, 0, -1}};
  SurfaceHit hit;
  // A walk ray from inside reaches the opening: a cap hit, facing out of the box.
  ASSERT_TRUE(scene.intersect_geometry(down, 0, &hit));
  EXPECT_NE(hit.geometry, 0u);
  EXPECT_NEAR(hit.t, kDepth - 0.005f, 1e-6);
  EXPECT_NEAR(hit.p.z, -kDepth, 1e-6);
  EXPECT_LT(hit.ng.z, -0.999f);
  // Camera and bounce rays pass the opening; shadow rays too.
  EXPECT_FALSE(scene.intersect(down, &hit));
  const Ray up{{0, 0, -0.05f}, {0, 0, 1}};
  ASSERT_TRUE(scene.intersect(up, &hit));
  EXPECT_EQ(hit.geometry, 0u);
  EXPECT_NEAR(hit.p.z, 0, 1e-6);  // the top face, seen from inside through the opening
  EXPECT_FALSE(scene.occluded({0, 0, -0.05f}, {0, 0, 1}, 0.04f));
  // Without walked materials there is no cap at all.
  EmbreeScene plain;
  plain.set_geometry(skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true),
                     [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  EXPECT_FALSE(plain.intersect_geometry(down, 0, &hit));
}

// A deforming mesh welds in its rest pose (reference_positions): its caps are a property
// of the mesh, the same whichever frame built the scene (FrameRenderer.ExactTies...).
TEST(WalkCaps, CapFollowsTheDeformingMesh) {
  anim::FrameGeometry g = skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true);
  g.meshes[0].deforming = true;
  g.meshes[0].reference_positions = g.meshes[0].positions;
  EmbreeScene scene;
  build(scene, g);
  // Stretch the box 1.5× downwards: a refit (same topology) must move the cap with it.
  for (std::size_t v = 2; v < g.meshes[0].positions.size(); v += 3) g.meshes[0].positions[v] *= 1.5f;
  EXPECT_TRUE(scene.set_geometry(g, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; }));
  SurfaceHit hit;
  ASSERT_TRUE(scene.intersect_geometry(Ray{{0.002f, 0.001f, -0.005f}, {0, 0, -1}}, 0, &hit));
  EXPECT_NE(hit.geometry, 0u);
  EXPECT_NEAR(hit.p.z, -1.5f * kDepth, 1e-6);
}

}  // namespace
}  // namespace facefarm
