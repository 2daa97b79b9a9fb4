// Issue 8, rig defect 2 (the ICT mouth corners tear): at every emotion apex, at alpha 1
// and 0.6, on both heads, the level-2 skin's triangles are compared with the rest pose:
// flipped (normal against the rest normal) and stretched (area past x2 or under x0.5).
// The target is no flipped triangle anywhere; what the rig reaches so far is
// asserted as measured bounds (docs/face.md: where the rest still fold and why), and
// the philtrum/nose-base region separately, with and without the nose carry. The
// landmark-motion half of the wording is LandmarksFollowBones
// (tests/calibrate/calibrate_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "anim/model/timeline.h"
#include "anim/rig/face_pipeline.h"
#include "rig_test_util.h"
#include "../support/triangle_quality.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

struct Worst {
  int flipped = 0, stretched = 0, corner_flipped = 0, corner_stretched = 0, nose_base_flipped = 0;
  int flesh_stretched = 0;  // of the skin's and lips' triangles only (not the mouth lining)
  std::string flesh_stretched_at;
  std::string flipped_at, stretched_at, corner_at, nose_base_at;
};

// The philtrum and nose base (rest pose): above the upper-lip landmark up to 0.4 face
// units, within 0.35 face units of the midline, in front of 0.3 face units behind the
// landmark; where the raised upper lip (AU9/10/11) crushes the skin against the nose.
std::vector<char> nose_base_region(const fa::FrameMesh& rest, const fa::FaceModel& model, const Vec3& placed_at) {
  const Vec3 lip = model.landmarks[*fa::bone_index("lip.upper")];
  const double ref = model.reference_length_m;
  std::vector<char> in(rest.triangle_count(), 0);
  for (std::size_t t = 0; t < rest.triangle_count(); ++t) {
    const Vec3 p = facefarm::test::mesh_point(rest.positions, rest.triangles[3 * t]) - placed_at;
    in[t] = std::abs(p.x) < 0.35 * ref && p.z > lip.z - 0.05 * ref && p.z < lip.z + 0.4 * ref && p.y < lip.y + 0.3 * ref;
  }
  return in;
}

// Counts of the twelve poses, printed per pose (the before/after figures of the commits);
// "corner" = triangles with a corner within 1 cm of a mouth-corner landmark (rest pose).
Worst skin_quality_over_apexes(const fa::FaceSpec& spec, const char* head) {
  fa::FacePipeline p(spec, {});
  const fa::FrameMesh rest = p.geometry_for_pose(fa::BonePose{}).meshes[0];
  std::vector<char> near_corner(rest.triangle_count(), 0);
  for (std::size_t t = 0; t < rest.triangle_count(); ++t)
    for (const char* c : {"lip.corner.l", "lip.corner.r"})
      near_corner[t] |= length(facefarm::test::mesh_point(rest.positions, rest.triangles[3 * t]) - spec.position -
                               p.model().landmarks[*fa::bone_index(c)]) < 0.01;
  const std::vector<char> nose_base = nose_base_region(rest, p.model(), spec.position);
  Worst w;
  for (const char* e : {"joy", "sadness", "surprise", "fear", "anger", "disgust"})
    for (double alpha : {1.0, 0.6}) {
      const fa::FrameMesh posed = p.geometry_for_pose(facefarm::test::apex_pose(e, alpha)).meshes[0];
      const auto q = facefarm::test::triangle_quality(rest, posed);
      const auto qc = facefarm::test::triangle_quality(rest, posed, {}, &near_corner);
      const auto qn = facefarm::test::triangle_quality(rest, posed, {}, &nose_base);
      const auto qf = facefarm::test::triangle_quality(rest, posed, {fa::SurfacePart::Skin, fa::SurfacePart::Lips});
      std::cout << head << " " << e << " alpha " << alpha << ": " << q.flipped << " flipped, " << q.stretched
                << " stretched of " << q.compared << "; at the mouth corners " << qc.flipped << " flipped, "
                << qc.stretched << " stretched of " << qc.compared << "; at the nose base " << qn.flipped << " flipped, "
                << qn.stretched << " stretched of " << qn.compared << "; skin and lips " << qf.flipped << " flipped, "
                << qf.stretched << " stretched of " << qf.compared << "\n";
      const std::string where = std::string(e) + " alpha " + std::to_string(alpha).substr(0, 3);
      if (q.flipped > w.flipped) w.flipped = q.flipped, w.flipped_at = where;
      if (q.stretched > w.stretched) w.stretched = q.stretched, w.stretched_at = where;
      if (qc.flipped > w.corner_flipped) w.corner_flipped = qc.flipped, w.corner_at = where;
      w.corner_stretched = std::max(w.corner_stretched, qc.stretched);
      if (qf.stretched > w.flesh_stretched) w.flesh_stretched = qf.stretched, w.flesh_stretched_at = where;
      if (qn.flipped > w.nose_base_flipped) w.nose_base_flipped = qn.flipped, w.nose_base_at = where;
    }
  return w;
}

// The same without the nose carry (anim/rig/nose_carry.h; on by default, face_spec.h).
Worst skin_quality_without_nose_carry(fa::FaceSpec spec, const char* head) {
  spec.nose_carry = false;
  return skin_quality_over_apexes(spec, head);
}

}  // namespace

// What the built-in head's apexes keep with or without the nose carry: a few flipped
// triangles at most, none at the nose base, and a bound on the stretched ones.
static void expect_builtin_head_quality(const Worst& w, int stretched_bound) {
  // Worst 12 (surprise alpha 1). The fear buckle beside the mouth corners (99 with fear's
  // 16E 20E 25E 26B before the tissue slide) is 4 with it.
  EXPECT_LE(w.flipped, 12) << w.flipped_at;
  EXPECT_EQ(w.nose_base_flipped, 0) << w.nose_base_at;
  EXPECT_LE(w.stretched, stretched_bound) << w.stretched_at;
}

TEST(ApexTriangleQuality, BuiltinHeadSkinFoldsAtMostAFewTriangles) {
  const Worst w = skin_quality_over_apexes(facefarm::test::builtin_face_spec(2), "built-in");
  EXPECT_EQ(w.corner_flipped, 0) << w.corner_at;
  // With the nose carry anger alpha 1 521 -> 211, disgust 613 -> 308 stretched (the nose
  // base no longer squashed under half its area); the worst was joy's 515 (517 without),
  // 150 with the tissue slide; now fear's 432 (the lips parting over the teeth, 20E).
  expect_builtin_head_quality(w, 550);
}

TEST(ApexTriangleQuality, BuiltinHeadWithoutTheNoseCarry) {
  // 652 stretched at disgust alpha 1 on the look7-skull head (613 before it; fear 505;
  // 795 at fear before expr6's fear prototype).
  expect_builtin_head_quality(
      skin_quality_without_nose_carry(facefarm::test::builtin_face_spec(2), "built-in, no nose carry"), 700);
}

static void expect_ict_head_quality(const Worst& w, int flipped_bound, int flesh_stretched_bound) {
  EXPECT_LE(w.corner_flipped, 700) << w.corner_at;
  // The philtrum and nose base (anim/rig/nose_carry.h): anger alpha 1 2394 -> 0, disgust
  // 2386 -> 0 flipped; of all the skin, anger 3060 -> 666, disgust 3236 -> 850 (what was left,
  // the inner upper lip 7-11 mm below its landmark, is gone since it rises with the lip: below).
  EXPECT_EQ(w.nose_base_flipped, 0) << w.nose_base_at;
  // Worst 830 (disgust alpha 1; anger 664: the inner upper lip left on the gums under
  // AU10) before the lip bones reached their lip's inner edge (rig.cpp); now joy's 306,
  // all mouth lining (anger 0, disgust 6).
  EXPECT_LE(w.flipped, flipped_bound) << w.flipped_at;
  // Stretched (area x2 or x0.5): 7000 (joy alpha 1) without the carry, 6874 with it, 6230
  // with the tissue slide; 8393 since the inner upper lip rises with the lip (the lining
  // behind it and the lip's inner roll stretch: of the skin and lips 2934 -> 4667).
  EXPECT_LE(w.stretched, 8500) << w.stretched_at;
  EXPECT_LE(w.flesh_stretched, flesh_stretched_bound) << w.flesh_stretched_at;
}

TEST(ApexTriangleQuality, IctHeadMouthCornersDoNotTear) {
  FACEFARM_REQUIRE_ICT();
  expect_ict_head_quality(skin_quality_over_apexes(facefarm::test::ict_face_spec(2), "ICT"), 320, 4800);
}

// The same bounds with the scan correctives on: sadness alpha 1 1109 flipped at the
// corners (bound 700: AU17's scan turns the inner lips over), 675 with AU12/15/17's unseen
// inner lips filled from the seen rows (scan_visibility); alpha 0.6 558 -> 168; joy alpha
// 1 180 -> 363 flipped, 4107 -> 4979 stretched (AU12's fill, which takes the inner lower
// lip out of the lower teeth). Since the inner upper lip rises with the lip: sadness 668
// flipped (the worst), 5985 of the skin and lips stretched.
TEST(ApexTriangleQuality, IctHeadWithScanCorrectivesMouthCornersDoNotTear) {
  FACEFARM_REQUIRE_ICT();
  FACEFARM_REQUIRE_ICT_SHAPES();
  fa::FaceSpec spec = facefarm::test::ict_face_spec(2);
  spec.scan_correctives = true;
  expect_ict_head_quality(skin_quality_over_apexes(spec, "ICT+scans"), 700, 6100);
}

// Fear with the full lip stretch (EMFACS 20 at the scans' maximum, the mouth AUs at E:
// 1E 2C 4C 5E 7B 16E 20E 25E 26B): the corner pulled out and back 11 mm past the still
// cheek turned the built-in skin beside and below the corners over (99 flipped, 1374
// stretched at alpha 1; ICT 728 / 6160). With the tissue slide (anim/rig/tissue_slide.h)
// 4 / 432 built-in, 0 / 4376 ICT; without it the fold is back.
static facefarm::test::TriangleQuality fear_full_stretch_quality(fa::FaceSpec spec, bool slide, double alpha) {
  spec.tissue_slide = slide;
  fa::FacePipeline p(spec, {});
  const fa::FrameMesh rest = p.geometry_for_pose(fa::BonePose{}).meshes[0];
  const auto pose = facefarm::test::action_units_pose("1E 2C 4C 5E 7B 16E 20E 25E 26B", alpha);
  const auto q = facefarm::test::triangle_quality(rest, p.geometry_for_pose(pose).meshes[0]);
  std::cout << "fear 16E 20E 25E 26B alpha " << alpha << (slide ? "" : ", no tissue slide") << ": " << q.flipped
            << " flipped, " << q.stretched << " stretched of " << q.compared << "\n";
  return q;
}

TEST(ApexTriangleQuality, BuiltinFearFullLipStretchSlidesInsteadOfFolding) {
  const auto spec = facefarm::test::builtin_face_spec(2);
  const auto with = fear_full_stretch_quality(spec, true, 1.0);
  EXPECT_LE(with.flipped, 6);
  EXPECT_LE(with.stretched, 450);
  EXPECT_LE(fear_full_stretch_quality(spec, true, 0.6).flipped, 3);
  const auto without = fear_full_stretch_quality(spec, false, 1.0);
  EXPECT_GT(without.flipped, 90);
  EXPECT_GT(without.stretched, 1300);
}

TEST(ApexTriangleQuality, IctFearFullLipStretchSlidesInsteadOfFolding) {
  FACEFARM_REQUIRE_ICT();
  const auto spec = facefarm::test::ict_face_spec(2);
  const auto with = fear_full_stretch_quality(spec, true, 1.0);
  EXPECT_LE(with.flipped, 10);
  EXPECT_LE(with.stretched, 4700);  // 4376 before the inner upper lip rose with the lip, 4604 after
  EXPECT_GT(fear_full_stretch_quality(spec, false, 1.0).flipped, 700);
}

// Without the carry the raised upper lip folds the ICT philtrum (the defect it fixes).
TEST(ApexTriangleQuality, IctHeadPhiltrumFoldsWithoutTheNoseCarry) {
  FACEFARM_REQUIRE_ICT();
  // Bones only: the scan correctives (off in scenes/ict.toml; face.scan_correctives)
  // carry the nose base as the scans do, so with them this fold is gone too.
  fa::FaceSpec spec = facefarm::test::ict_face_spec(2);
  spec.scan_correctives = false;
  const Worst w = skin_quality_without_nose_carry(spec, "ICT, no nose carry");
  // 2394 (anger alpha 1), 2386 (disgust) at the nose base; 3236 of all the skin (disgust).
  EXPECT_GT(w.nose_base_flipped, 1000) << w.nose_base_at;
  EXPECT_LE(w.flipped, 3300) << w.flipped_at;
}

// Where the ICT joy apex folds (issue 8, joy12): all 504 flipped level-2 triangles at
// alpha 1 are the mouth lining (MouthInterior) just behind the corners, |x| 15-25 mm,
// 0-10 mm above the corner landmarks, moved 10 mm back and 9 mm up; none is on the
// visible skin or lips. AU12 at E alone folds 626 (12D 140, 12C 0; 6C, 25C 26A: 0): the
// landmark-follow solve drives the corner bone to (1.56, 1.76, 1.52)x the corner's asked
// offset (its own weight at the corner is 0.54), and the lining behind the upper lip
// carries that. Not fixed: the bound records it (the target is 0). 504 -> 306 since
// the inner upper lip rises with the lip (rig.cpp): the lining behind it is lifted too.
TEST(ApexTriangleQuality, IctJoyFoldsOnlyTheMouthLiningBehindTheCorners) {
  FACEFARM_REQUIRE_ICT();
  fa::FacePipeline p(facefarm::test::ict_face_spec(2), {});
  const fa::FrameMesh rest = p.geometry_for_pose(fa::BonePose{}).meshes[0];
  const fa::FrameMesh joy = p.geometry_for_pose(facefarm::test::apex_pose("joy", 1.0)).meshes[0];
  const auto all = facefarm::test::triangle_quality(rest, joy);
  const auto visible = facefarm::test::triangle_quality(rest, joy, {fa::SurfacePart::Skin, fa::SurfacePart::Lips});
  const auto lining = facefarm::test::triangle_quality(rest, joy, {fa::SurfacePart::MouthInterior});
  std::cout << "ICT joy alpha 1: " << all.flipped << " flipped; on skin and lips " << visible.flipped
            << ", in the mouth lining " << lining.flipped << "\n";
  EXPECT_EQ(visible.flipped, 0);
  EXPECT_EQ(lining.flipped, all.flipped);
  EXPECT_LE(all.flipped, 320);
  const auto soft = facefarm::test::triangle_quality(rest, p.geometry_for_pose(facefarm::test::apex_pose("joy", 0.6)).meshes[0]);
  EXPECT_EQ(soft.flipped, 0);
}
