// Caps over a walked mesh's openings (walk_caps.h): found where the mesh is open and
// nowhere else (split seams weld), wound outward, seen by walk rays only, and moved with
// a deforming mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "render_test_util.h"
#include "anim/rig/face_pipeline.h"
#include "tests/rig/rig_test_util.h"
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

// The cap warnings a scene of `g` reports at build.
std::vector<std::string> cap_warnings_of(const anim::FrameGeometry& g) {
  EmbreeScene scene;
  build(scene, g);
  return scene.walk_cap_warnings();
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

// A box of 2 × 2 quads per face (CCW from outside, every face its own vertices: welded by
// position), the bottom's cells listed in `holes` (i along +y, j along +x) left out.
anim::FrameGeometry gridded_box(std::initializer_list<std::pair<int, int>> holes) {
  anim::FrameMesh m;
  m.name = "slab";
  m.deforming = false;
  const float x0 = -kHalf, x1 = kHalf, z0 = -kDepth, z1 = 0, w = 2 * kHalf;
  auto face = [&](Vec3f a, Vec3f u, Vec3f v, bool bottom) {
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        if (bottom && std::find(holes.begin(), holes.end(), std::make_pair(i, j)) != holes.end()) continue;
        const Vec3f c = a + u * (0.5f * i) + v * (0.5f * j);
        const auto base = static_cast<std::uint32_t>(m.positions.size() / 3);
        for (const Vec3f& p : {c, c + u * 0.5f, c + u * 0.5f + v * 0.5f, c + v * 0.5f})
          m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
        m.triangles.insert(m.triangles.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        m.parts.insert(m.parts.end(), 2, anim::SurfacePart::Skin);
      }
  };
  face({x0, x0, z1}, {w, 0, 0}, {0, w, 0}, false);            // top +z
  face({x0, x0, z0}, {0, w, 0}, {w, 0, 0}, true);             // bottom
  face({x0, x0, z0}, {w, 0, 0}, {0, 0, kDepth}, false);       // -y
  face({x1, x1, z0}, {-w, 0, 0}, {0, 0, kDepth}, false);      // +y
  face({x0, x1, z0}, {0, -w, 0}, {0, 0, kDepth}, false);      // -x
  face({x1, x0, z0}, {0, w, 0}, {0, 0, kDepth}, false);       // +x
  m.normals.assign(m.positions.size(), 0.0f);
  anim::FrameGeometry g;
  g.meshes.push_back(std::move(m));
  return g;
}

// Two square holes in the bottom that meet at its centre (a pinch vertex): each is a loop
// of its own with its own centroid. Chained by lowest index the two were one figure-8
// loop whose single centroid, the pinch vertex itself, fanned across both holes; chained
// by the triangle fan (each loop staying in one sheet) each loop ran half round each hole.
TEST(WalkCaps, TwoHolesSharingAVertexGetOneCapEach) {
  const anim::FrameGeometry g = gridded_box({{0, 0}, {1, 1}});
  const WalkCaps caps = caps_of(g);
  ASSERT_EQ(caps.loop_count(), 2u);
  EXPECT_EQ(caps.problems.pinch_vertices, 1u);
  EXPECT_EQ(caps.problems.describe(), "");
  std::vector<float> placed(4 * caps.vertex_count());
  place_walk_cap_vertices(caps, g.meshes[0].positions, placed.data());
  for (std::size_t l = 0; l < 2; ++l) {
    EXPECT_EQ(caps.loop_begin[l + 1] - caps.loop_begin[l], 4u) << "loop " << l;
    const Vec3f c = cap_vertex(caps, placed, static_cast<std::uint32_t>(caps.loop_vertices.size() + l));
    EXPECT_NEAR(std::fabs(c.x), kHalf / 2, 1e-7) << "loop " << l;  // a hole's centre, ±5 mm
    EXPECT_NEAR(c.x, c.y, 1e-7) << "loop " << l;
  }
  // A walk ray down through each hole's centre meets that hole's cap.
  EmbreeScene scene;
  build(scene, g);
  for (const float s : {-1.0f, 1.0f}) {
    SurfaceHit hit;
    ASSERT_TRUE(scene.intersect_geometry(Ray{{s * kHalf / 2, s * kHalf / 2, -0.005f}, {0, 0, -1}}, 0, &hit));
    EXPECT_NE(hit.geometry, 0u);
    EXPECT_NEAR(hit.p.z, -kDepth, 1e-6);
  }
  EXPECT_TRUE(scene.walk_cap_warnings().empty());
}

// What caps cannot close is said in one line naming the mesh: boundary chains that do
// not close, a mesh without positions to weld by (a deforming one without rest
// positions), a fan that crosses the mesh.
TEST(WalkCaps, ProblemsAreNamedInOneLine) {
  // Two triangles sharing edge 0 → 1 the same way round (one is flipped): two open
  // chains of two edges each.
  const std::vector<std::uint32_t> flipped{0, 1, 2, 0, 1, 3};
  const std::vector<float> four{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0};
  const WalkCaps chains = find_walk_caps(flipped, 4, four);
  EXPECT_EQ(chains.problems.open_chains, 2u);
  EXPECT_EQ(chains.problems.describe(),
            "2 open boundary chains (capped across their gaps); 2 boundary loops of fewer than 3 edges (left open)");
  const anim::FrameMesh box = skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true).meshes[0];
  EXPECT_TRUE(find_walk_caps(box.triangles, box.vertex_count(), {}).problems.unwelded);

  // A deforming walked mesh without rest positions is not welded (welded in the building
  // frame's pose its caps would depend on the frame): one warning line.
  anim::FrameGeometry deforming = skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true);
  deforming.meshes[0].deforming = true;
  const std::vector<std::string> unwelded = cap_warnings_of(deforming);
  ASSERT_EQ(unwelded.size(), 1u);
  EXPECT_EQ(unwelded[0],
            "mesh 'slab': skin walk caps: no rest positions to weld by (a deforming mesh needs reference_positions): "
            "every normal or UV seam is an opening");

  // A closed cube of the same mesh around the bottom's centroid: the fan crosses it.
  anim::FrameGeometry crossed = skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true);
  const anim::FrameMesh cube = skin_box({-0.002f, -0.002f, -kDepth - 0.002f}, {0.002f, 0.002f, -kDepth + 0.002f}).meshes[0];
  anim::FrameMesh& m = crossed.meshes[0];
  const auto offset = static_cast<std::uint32_t>(m.vertex_count());
  m.positions.insert(m.positions.end(), cube.positions.begin(), cube.positions.end());
  m.normals.insert(m.normals.end(), cube.normals.begin(), cube.normals.end());
  for (const std::uint32_t v : cube.triangles) m.triangles.push_back(v + offset);
  m.parts.insert(m.parts.end(), cube.parts.begin(), cube.parts.end());
  const std::vector<std::string> crossing = cap_warnings_of(crossed);
  ASSERT_EQ(crossing.size(), 1u);
  EXPECT_EQ(crossing[0],
            "mesh 'slab': skin walk caps: 1 cap whose fan from the loop's centroid crosses the mesh (walks crossing it "
            "are lost)");
  // The clean open box says nothing.
  EXPECT_TRUE(cap_warnings_of(skin_box({-kHalf, -kHalf, -kDepth}, {kHalf, kHalf, 0}, true)).empty());
}

// The real heads: the ICT skin (mesh 0, welded in its rest pose as the scene does) has
// one opening, the neck, 216 vertices at level 2, and nothing to warn about; the
// built-in head is closed.
TEST(WalkCaps, IctSkinHasOneNeckLoopAndTheBuiltInHeadNone) {
  for (const bool ict : {false, true}) {
    if (ict && !test::have_ict()) GTEST_SKIP() << "ICT-FaceKit head not found at " << test::ict_obj();
    anim::FacePipeline p(ict ? test::ict_face_spec(2) : test::builtin_face_spec(2), {});
    const anim::FrameGeometry g = p.geometry_for_pose(anim::BonePose{});
    const anim::FrameMesh& skin = g.meshes[0];
    const WalkCaps caps = find_walk_caps(skin.triangles, skin.vertex_count(),
                                         skin.reference_positions.empty() ? skin.positions : skin.reference_positions);
    EXPECT_EQ(caps.problems.describe(), "") << (ict ? "ICT" : "built-in");
    if (!ict) {
      EXPECT_EQ(caps.loop_count(), 0u);
      continue;
    }
    ASSERT_EQ(caps.loop_count(), 1u);
    EXPECT_EQ(caps.loop_vertices.size(), 216u);
    EXPECT_EQ(caps.problems.pinch_vertices, 0u);
  }
}

}  // namespace
}  // namespace facefarm
