// The fine AU-driven wrinkles of anim/rig/wrinkles: which AUs and apexes drive them,
// where the height field has its lines and how deep, on both heads, and that a frame
// carries them to the renderer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "anim/model/bones.h"
#include "anim/model/emotions.h"
#include "anim/model/facs.h"
#include "anim/rig/face_pipeline.h"
#include "anim/rig/wrinkles.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

using facefarm::test::au_pose;
using facefarm::test::prototype_pose;

std::size_t index_of(const fa::WrinkleField& field, const std::string& name) {
  for (std::size_t i = 0; i < field.wrinkles.size(); ++i)
    if (field.wrinkles[i].name == name) return i;
  ADD_FAILURE() << "no wrinkle " << name;
  return 0;
}

double activation(const fa::WrinkleField& field, const std::string& name, const fa::BonePose& pose) {
  return fa::wrinkle_activations(field, pose)[index_of(field, name)];
}

// The height of one wrinkle alone at full activation (metres).
double height_of(const fa::WrinkleField& field, const std::string& name, Vec3 p, Vec3 n = {0, -1, 0}) {
  std::vector<float> a(field.wrinkles.size(), 0.0f);
  a[index_of(field, name)] = 1.0f;
  return field.height(p, n, a.data());
}

Vec3 landmark(const fa::FaceModel& m, const char* bone) { return m.landmarks[*fa::bone_index(bone)]; }

void expect_lines_where_they_belong(const fa::FaceSpec& spec) {
  fa::FacePipeline pipeline(spec, {});
  const fa::FaceModel& m = pipeline.model();
  const fa::WrinkleField field = fa::paint_wrinkles(m, fa::ActionUnitTable::builtin());
  ASSERT_EQ(field.wrinkles.size(), 7u);  // forehead medial and lateral l/r, crow's feet l/r, chin
  const double ipd = m.reference_length_m;
  {
    // Forehead inside the inner brow: three furrows 0.7 mm deep at 0.20, 0.31, 0.42 IPD
    // above it, bunching between, nothing 5 mm above the brow nor 0.6 IPD up; the
    // lateral half is flat there. Seen from behind (a normal facing back) nothing.
    const Vec3 bi = landmark(m, "brow.inner.l");
    const auto at = [&](double k) { return Vec3{0.6 * bi.x, bi.y, bi.z + k * ipd}; };
    for (double k : {0.20, 0.31, 0.42}) {
      EXPECT_NEAR(height_of(field, "forehead.medial.l", at(k)), -0.0007 * 0.75, 0.0007 * 0.25) << k;
      EXPECT_GT(height_of(field, "forehead.medial.l", at(k)), -0.0007 - 1e-9) << k;
      EXPECT_EQ(height_of(field, "forehead.medial.l", at(k), {0, 1, 0}), 0.0) << k;
    }
    EXPECT_GT(height_of(field, "forehead.medial.l", at(0.255)), 0.0001);
    EXPECT_NEAR(height_of(field, "forehead.medial.l", Vec3{0.6 * bi.x, bi.y, bi.z + 0.005}), 0.0, 1e-7);
    EXPECT_EQ(height_of(field, "forehead.medial.l", at(0.6)), 0.0);
    EXPECT_NEAR(height_of(field, "forehead.lateral.l", at(0.20)), 0.0, 0.00005);
    // Over the outer brow the lateral half carries the line, the medial half not.
    const Vec3 bo = landmark(m, "brow.outer.l");
    const Vec3 outer{0.5 * (bi.x + bo.x) + 0.01, bo.y, 0.0};
    const double brow_z = bi.z + std::clamp((outer.x - bi.x) / (bo.x - bi.x), 0.0, 1.0) * (bo.z - bi.z);
    const Vec3 on_line{outer.x, outer.y, brow_z + 0.20 * ipd};
    EXPECT_LT(height_of(field, "forehead.lateral.l", on_line), -0.0005);
    EXPECT_GT(height_of(field, "forehead.medial.l", on_line), -0.0001);
    // The right side's wrinkles are the mirror image.
    EXPECT_NEAR(height_of(field, "forehead.lateral.r", {-on_line.x, on_line.y, on_line.z}),
                height_of(field, "forehead.lateral.l", on_line), 0.00002);
  }
  {
    // Crow's feet: on the horizontal ray 10 mm beside the outer eye corner a 0.5 mm line,
    // half-way between two rays (12.5 degrees) much less; facing into the socket none.
    const Vec3 eye = m.eye_centre_l;
    const Vec3 corner{eye.x + 0.18 * ipd, eye.y - 0.004, eye.z - 0.02 * ipd};
    const Vec3 out{1, -1, 0};
    const Vec3 n = out / length(out);
    const Vec3 on_ray = corner + Vec3{0.010, 0, 0};
    const double a = 12.5 * M_PI / 180.0;
    const Vec3 between = corner + Vec3{0.010 * std::cos(a), 0, 0.010 * std::sin(a)};
    if (length(on_ray - eye) > 0.0155) {
      EXPECT_NEAR(height_of(field, "crows_feet.l", on_ray, n), -0.0005, 0.00007);
      EXPECT_GT(height_of(field, "crows_feet.l", between, n), -0.0005 * 0.5);
      EXPECT_EQ(height_of(field, "crows_feet.l", on_ray, Vec3{-1, 0, 0}), 0.0);
    } else {
      ADD_FAILURE() << "the eye corner ray starts inside the orbit";
    }
    EXPECT_EQ(height_of(field, "crows_feet.l", {-on_ray.x, on_ray.y, on_ray.z}, n), 0.0);  // the other side
  }
  {
    // Chin: the sulcus 0.35 of the way from the lower lip to the chin landmark on the
    // midline (-0.9 mm, plus the boss's tail), the boss bulging at 0.72 between pits.
    const Vec3 lip = landmark(m, "lip.bottom"), chin = landmark(m, "jaw");
    const double span = lip.z - chin.z;
    EXPECT_LT(height_of(field, "chin", {0, lip.y, lip.z - 0.35 * span}), -0.0006);
    EXPECT_GT(height_of(field, "chin", {0.003, lip.y, lip.z - 0.72 * span}), 0.00015);
    EXPECT_LT(height_of(field, "chin", {0.0, lip.y, lip.z - 0.72 * span}), height_of(field, "chin", {0.003, lip.y, lip.z - 0.72 * span}));
    EXPECT_EQ(height_of(field, "chin", {0, lip.y, chin.z - 0.2 * span}), 0.0);   // under the chin
    EXPECT_EQ(height_of(field, "chin", {0.03, lip.y, lip.z - 0.5 * span}), 0.0);  // the cheek
  }
}

}  // namespace

// A wrinkle's activation is its AU's: 1 at E, the letter's fraction below, 0 at rest and
// for AUs that move its key bones the other way.
TEST(Wrinkles, ActivationIsTheAuIntensityRecoveredFromItsKeyBones) {
  fa::FacePipeline p(facefarm::test::builtin_face_spec(1), {});
  const fa::WrinkleField field = fa::paint_wrinkles(p.model(), fa::ActionUnitTable::builtin());
  struct Family { const char* prefix; const char* full; const char* part; double fraction; const char* opposite; };
  const Family families[] = {{"forehead.medial", "1", "1C", 0.6, "4"}, {"forehead.lateral", "2", "2C", 0.6, "4"},
                             {"crows_feet", "6", "6C", 0.6, "26"},     {"chin", "17", "17D", 0.8, "26"}};
  ASSERT_EQ(field.wrinkles.size(), 7u);
  for (std::size_t i = 0; i < field.wrinkles.size(); ++i) {
    const std::string& name = field.wrinkles[i].name;
    const Family* fam = nullptr;
    for (const Family& c : families)
      if (name.rfind(c.prefix, 0) == 0) fam = &c;
    ASSERT_NE(fam, nullptr) << name;
    EXPECT_NEAR(activation(field, name, au_pose(fam->full)), 1.0, 1e-6) << name;
    EXPECT_NEAR(activation(field, name, au_pose(fam->part)), fam->fraction, 1e-6) << name;
    EXPECT_EQ(activation(field, name, {}), 0.0) << name;
    EXPECT_EQ(activation(field, name, au_pose(fam->opposite)), 0.0) << name;
  }
}

// The apexes drive them as FACS says: surprise (1E 2E) furrows the whole forehead,
// sadness (1C against 4D) only its middle and weakly; joy (6C 12E) makes crow's feet,
// surprise and sadness none, anger (7C with the bared upper lip) partial ones; sadness (17D) raises the chin, joy and
// surprise do not. One-sided AUs wrinkle their own side.
TEST(Wrinkles, ApexesDriveTheWrinklesTheirAusMake) {
  fa::FacePipeline p(facefarm::test::builtin_face_spec(1), {});
  const fa::WrinkleField field = fa::paint_wrinkles(p.model(), fa::ActionUnitTable::builtin());
  for (const char* s : {"l", "r"}) {
    const std::string m = std::string("forehead.medial.") + s, l = std::string("forehead.lateral.") + s,
                      c = std::string("crows_feet.") + s;
    EXPECT_GT(activation(field, m, prototype_pose("surprise")), 0.9) << s;
    EXPECT_GT(activation(field, l, prototype_pose("surprise")), 0.9) << s;
    EXPECT_GT(activation(field, m, prototype_pose("sadness")), 0.1) << s;  // 4D pulls the inner brow back down: ~0.16
    EXPECT_GT(activation(field, m, prototype_pose("sadness")), activation(field, l, prototype_pose("sadness"))) << s;
    for (const char* e : {"joy", "anger", "disgust"}) EXPECT_LT(activation(field, m, prototype_pose(e)), 0.15) << s << " " << e;
    EXPECT_GT(activation(field, c, prototype_pose("joy")), 0.5) << s;
    for (const char* e : {"surprise", "sadness"}) EXPECT_LT(activation(field, c, prototype_pose(e)), 0.15) << s << " " << e;
    // Anger bares the upper lip (10E 11E: cheeks raised) and tightens the lids (7C): the
    // orbit crinkles at least as much as its lids' letter (C = 0.6; measured 0.74 with the
    // cheeks), short of joy's and disgust's full crinkle.
    EXPECT_GT(activation(field, c, prototype_pose("anger")), 0.6) << s;
    EXPECT_LT(activation(field, c, prototype_pose("anger")), 0.9) << s;
  }
  EXPECT_GT(activation(field, "chin", prototype_pose("sadness")), 0.7);
  for (const char* e : {"joy", "surprise"}) EXPECT_EQ(activation(field, "chin", prototype_pose(e)), 0.0) << e;
  EXPECT_EQ(activation(field, "forehead.medial.r", au_pose("L1")), 0.0);
  EXPECT_EQ(activation(field, "crows_feet.r", au_pose("L6")), 0.0);
  EXPECT_NEAR(activation(field, "crows_feet.l", au_pose("L6")), 1.0, 1e-6);
}

TEST(Wrinkles, LinesWhereTheyBelongOnTheBuiltinHead) {
  expect_lines_where_they_belong(facefarm::test::builtin_face_spec(1));
}

TEST(Wrinkles, LinesWhereTheyBelongOnTheIctHead) {
  FACEFARM_REQUIRE_ICT();
  expect_lines_where_they_belong(facefarm::test::ict_face_spec(1));
}

// Every frame's skin carries the shot's wrinkles with that frame's activations: none at
// rest, the surprise apex's forehead lines; face.folds 0 turns them off.
TEST(Wrinkles, FramesCarryTheFieldAndTheirActivations) {
  fa::FaceSpec spec = facefarm::test::builtin_face_spec(1);
  fa::FacePipeline with(spec, {});
  const auto rest = with.geometry_for_pose({});
  ASSERT_NE(rest.meshes[0].wrinkles, nullptr);
  ASSERT_EQ(rest.meshes[0].wrinkle_activation.size(), rest.meshes[0].wrinkles->wrinkles.size());
  for (float a : rest.meshes[0].wrinkle_activation) EXPECT_EQ(a, 0.0f);
  const auto surprise = with.geometry_for_pose(prototype_pose("surprise"));
  EXPECT_GT(surprise.meshes[0].wrinkle_activation[index_of(*surprise.meshes[0].wrinkles, "forehead.lateral.l")], 0.9f);
  for (std::size_t m = 1; m < surprise.meshes.size(); ++m) EXPECT_EQ(surprise.meshes[m].wrinkles, nullptr) << m;
  spec.folds = 0;
  fa::FacePipeline without(spec, {});
  EXPECT_EQ(without.geometry_for_pose(prototype_pose("surprise")).meshes[0].wrinkles, nullptr);
}
