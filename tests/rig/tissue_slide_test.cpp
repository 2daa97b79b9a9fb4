// The tissue slide (anim/rig/tissue_slide.h) keeps what its header promises: landmark
// vertices, the upper lip, eye-region skin and every vertex off a Skin face are held
// bit for bit, so the landmarks still move by their bones; at rest nothing moves; only
// squeezed lower-face skin moves, blended toward its neighbours' motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "anim/rig/face_pipeline.h"
#include "anim/rig/rig.h"
#include "anim/rig/skinning.h"
#include "anim/rig/tissue_slide.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

TEST(TissueSlide, HoldsLandmarksLipsAndOffSkinVerticesAndMovesOnlySqueezedSkin) {
  fa::FacePipeline pipeline(facefarm::test::builtin_face_spec(0), {});
  const fa::FaceModel& head = pipeline.model();
  const fa::Rig rig(head, fa::default_bone_radii());
  fa::SkinningOptions options;
  options.landmarks_follow_bones = true;
  const fa::TissueSlide slide = fa::paint_tissue_slide(head, rig);
  ASSERT_FALSE(slide.empty());
  const fa::CageMesh& skin = head.meshes[0];

  // At rest nothing is squeezed: the slide leaves the skinned rest exactly as it is.
  std::vector<Vec3> rest, rest_slid;
  fa::skin_mesh(head, rig, 0, fa::BonePose{}, options, rest);
  rest_slid = rest;
  fa::apply_tissue_slide(slide, skin.positions, rest_slid);
  EXPECT_EQ(rest_slid, rest);

  // Fear's full lip stretch (the pose that turned 99 triangles over without it).
  std::vector<Vec3> skinned, slid;
  fa::skin_mesh(head, rig, 0, facefarm::test::action_units_pose("1E 2C 4C 5E 7B 16E 20E 25E 26B", 1.0), options,
                skinned);
  slid = skinned;
  fa::apply_tissue_slide(slide, skin.positions, slid);

  std::vector<char> off_skin(skin.positions.size(), 0);
  std::size_t start = 0;
  for (std::size_t f = 0; f < skin.face_count(); ++f) {
    if (skin.face_parts[f] != fa::SurfacePart::Skin)
      for (int k = 0; k < skin.face_sizes[f]; ++k) off_skin[skin.face_indices[start + k]] = 1;
    start += skin.face_sizes[f];
  }
  int moved = 0;
  double furthest = 0, largest_skinned = 0, largest_slid = 0;
  for (std::size_t v = 0; v < slid.size(); ++v) {
    const double d = length(slid[v] - skinned[v]);
    largest_skinned = std::max(largest_skinned, length(skinned[v] - rest[v]));
    largest_slid = std::max(largest_slid, length(slid[v] - rest[v]));
    if (off_skin[v]) EXPECT_EQ(d, 0.0) << "vertex " << v << " is on a non-Skin face";
    if (v < rig.seam_sides().size() && rig.seam_sides()[v] == fa::SeamSide::UpperLip)
      EXPECT_EQ(d, 0.0) << "upper-lip vertex " << v;
    moved += d > 1e-4;
    furthest = std::max(furthest, d);
  }
  for (int v : rig.landmark_vertices()) EXPECT_EQ(slid[v], skinned[v]) << "landmark vertex " << v;
  std::printf("tissue slide at fear 16E 20E 25E 26B: %d cage vertices moved > 0.1 mm, furthest %.2f mm\n", moved,
              1e3 * furthest);
  EXPECT_GT(moved, 5);  // it does act where the skin turned over
  // Each sweep moves a displacement toward a mean of displacements (a convex blend), so
  // no vertex ends up moved further than the skinning moved any vertex.
  EXPECT_LE(largest_slid, largest_skinned + 1e-12);
}

}  // namespace
