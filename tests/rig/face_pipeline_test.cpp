#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>

#include "anim/rig/face_model.h"
#include "anim/rig/face_pipeline.h"
#include "anim/import/mesh_export.h"
#include "anim/import/mesh_io.h"
#include "anim/model/timeline.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;

TEST(FacePipeline, BuiltinHeadFrameHasNormalsUvsAndParts) {
  fa::FacePipeline p(facefarm::test::builtin_face_spec(1), {});
  const fa::FrameGeometry g = p.geometry_at(0);
  ASSERT_FALSE(g.meshes.empty());
  const fa::FaceStats st = p.stats();
  std::size_t verts = 0, tris = 0;
  for (const auto& m : g.meshes) {
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.parts.size(), m.triangle_count());
    if (!m.uvs.empty()) {
      EXPECT_EQ(m.uvs.size(), 2 * m.vertex_count());
    }
    for (auto i : m.triangles) ASSERT_LT(i, m.vertex_count());
    verts += m.vertex_count();
    tris += m.triangle_count();
  }
  EXPECT_EQ(st.render_vertices, verts);
  EXPECT_EQ(st.render_triangles, tris);
  EXPECT_EQ(st.bones, 21);
  EXPECT_NEAR(st.reference_length_m, 0.063, 0.01);
}

TEST(FacePipeline, ZeroPoseIsTheRestSurfaceAndPositionOffsets) {
  fa::FaceSpec spec = facefarm::test::builtin_face_spec(1);
  fa::FacePipeline rest(spec, {});
  spec.position = {0.1, 0, 0};
  fa::FacePipeline moved(spec, {});
  const auto a = rest.geometry_for_pose({}), b = moved.geometry_for_pose({});
  for (std::size_t i = 0; i < a.meshes[0].vertex_count(); ++i)
    ASSERT_NEAR(b.meshes[0].positions[3 * i] - a.meshes[0].positions[3 * i], 0.1, 1e-6);
}

TEST(FacePipeline, DebugWeightsColourTheSkinByTheBoneWeight) {
  fa::FaceSpec spec = facefarm::test::builtin_face_spec(1);
  spec.debug_weights_bone = "jaw";
  fa::FacePipeline p(spec, {});
  const auto g = p.geometry_at(0);
  const auto& skin = g.meshes[0];
  ASSERT_EQ(skin.vertex_colours.size(), 3 * skin.vertex_count());
  // Ramp ends: weight 0 is dark blue (0.02, 0.04, 0.40); weight 1 red (0.80, 0.05, 0.02).
  bool saw_blue = false, saw_warm = false;
  for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
    const float r = skin.vertex_colours[3 * v], bl = skin.vertex_colours[3 * v + 2];
    saw_blue |= std::abs(r - 0.02f) < 1e-6 && std::abs(bl - 0.40f) < 1e-6;
    saw_warm |= r > 0.5f;
  }
  EXPECT_TRUE(saw_blue);
  EXPECT_TRUE(saw_warm);
}

TEST(FacePipeline, IctHeadAtLevelOneWithEveryCage) {
  FACEFARM_REQUIRE_ICT();
  fa::FacePipeline p(facefarm::test::ict_face_spec(1), {});
  const auto g = p.geometry_for_pose(facefarm::test::hand_pose());
  ASSERT_EQ(g.meshes.size(), p.model().meshes.size());
  for (const auto& m : g.meshes) {
    for (float x : m.positions) ASSERT_TRUE(std::isfinite(x)) << m.name;
    for (float x : m.normals) ASSERT_TRUE(std::isfinite(x)) << m.name;
  }
  EXPECT_FALSE(g.meshes[1].deforming);  // eyes are rigid
}

TEST(MeshExport, ObjRoundTripsCageAndSubdividedMesh) {
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_rig_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const fa::FaceSpec spec = facefarm::test::builtin_face_spec(1);
  fa::FacePipeline p(spec, {});
  // Level 0: the cage's own polygons.
  fa::export_mesh_obj(spec, {}, 0.0, 0, dir / "cage.obj");
  const auto cage = fa::read_obj(dir / "cage.obj");
  std::size_t cage_verts = 0, cage_faces = 0;
  for (const auto& c : p.model().meshes) cage_verts += c.positions.size(), cage_faces += c.face_count();
  EXPECT_EQ(cage.positions.size(), cage_verts);
  EXPECT_EQ(cage.face_sizes.size(), cage_faces);
  EXPECT_EQ(cage.normals.size(), cage_verts);
  // Level 1: triangles of the limit surface, one usemtl per part.
  fa::export_mesh_obj(spec, {}, 0.0, 1, dir / "level1.obj");
  const auto sub = fa::read_obj(dir / "level1.obj");
  const auto g = p.geometry_at(0);
  std::size_t verts = 0, tris = 0;
  for (const auto& m : g.meshes) verts += m.vertex_count(), tris += m.triangle_count();
  EXPECT_EQ(sub.positions.size(), verts);
  EXPECT_EQ(sub.face_sizes.size(), tris);
  ASSERT_FALSE(sub.group_names.empty());
  EXPECT_EQ(sub.group_names[0], "skin");
  EXPECT_NEAR(sub.positions[0].x, g.meshes[0].positions[0], 1e-6);
  EXPECT_FALSE(std::filesystem::exists(dir / "level1.obj.tmp"));
}

TEST(FacePipeline, SceneBoneRadiiOverrideTheTable) {
  const auto parse = [](const std::string& face) {
    return facefarm::parse_scene("[face]\n" + face, "radii.toml", ".", {}).face;
  };
  const fa::FaceSpec spec = parse("[face.bone_radii]\njaw = 0.5\n");
  EXPECT_DOUBLE_EQ(spec.bone_radii.at("jaw"), 0.5);
  EXPECT_THROW(parse("[face.bone_radii]\nchin = 0.5\n"), facefarm::InputError);
  EXPECT_THROW(parse("[face.bone_radii]\njaw = 9\n"), facefarm::InputError);
  // A smaller jaw radius reaches fewer skin vertices.
  auto reached = [](const fa::FaceSpec& s) {
    fa::FacePipeline p(s, {});
    fa::BonePose pose;
    pose.offset[*fa::bone_index("jaw")] = {0, 0, -0.1};
    const auto cage = p.cage_for_pose(pose);
    int moved = 0;
    for (std::size_t v = 0; v < cage[0].positions.size(); ++v)
      moved += cage[0].positions[v].z != p.model().meshes[0].positions[v].z;
    return moved;
  };
  fa::FaceSpec small = spec;
  fa::FaceSpec big = spec;
  big.bone_radii["jaw"] = 1.5;
  EXPECT_LT(reached(small), reached(big));
}
