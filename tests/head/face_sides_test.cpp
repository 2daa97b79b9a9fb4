// The built-in face must not read as a mask laid on a head (issue 11), measured on the
// skin's level-2 limit surface against the ICT-FaceKit scan aligned at the eyes
// (tests/head/head_sections.h):
// - under the eye the lower lid meets the cheek in a gentle slope, not a lit shelf;
// - in profile the side of the face between the cheekbone and the ear is as full as the
//   scan's, not a flat plane;
// - a broad or narrow identity keeps its face inside the cranium (no box under an egg).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "anim/head/head_builder.h"
#include "anim/rig/face_pipeline.h"
#include "tests/head/head_sections.h"
#include "tests/head/ict_head.h"
#include "tests/rig/rig_test_util.h"

namespace facefarm::anim {
namespace {

using test::Tri;

std::vector<Tri> builtin_tris(const IdentitySpec& id = {}) {
  const FaceModel model = build_default_head(id);
  for (const auto& c : model.meshes)
    if (c.name == "skin") return test::limit_triangles(c, 2);
  return {};
}

// Front-most y (metres, -Y out of the face) of the vertical section x = const at height z.
double front_y(const std::vector<test::Seg2>& sagittal, double z) {
  return 0.3 - test::ray_reach(sagittal, 0.3, z, -1.0, 0.0);
}

// Radius of a horizontal section's outline seen from (0, 20 mm) at theta degrees from
// straight ahead towards +x (90 = sideways; the ears start past 125 on the scan).
double outline_radius(const std::vector<test::Seg2>& horizontal, int deg) {
  const double t = deg * M_PI / 180;
  return test::ray_reach(horizontal, 0.0, 0.020, std::sin(t), -std::cos(t));
}

// The steepest forward step of the front profile over 5 mm of height through the pupil
// (x = 31.5 mm) from 10 to 30 mm under the eye: where the lower lid meets the cheek.
double steepest_step_under_the_eye(const std::vector<Tri>& tris) {
  const auto s = test::section(tris, 0, 0.0315);
  double worst = 0;
  for (double z = -0.010; z > -0.0251; z -= 0.005) {
    const double step = front_y(s, z) - front_y(s, z - 0.005);  // > 0: the lower point stands out
    std::printf("  x 31.5 mm, z %+.0f..%+.0f mm: %.1f mm forward\n", z * 1e3, (z - 0.005) * 1e3, step * 1e3);
    worst = std::max(worst, step);
  }
  return worst;
}

// The socket's carve left a shelf: the cheek stood 4.3 mm in front of the skin 5 mm
// above it (15 -> 20 mm under the eye), lit by the key light over a step - the pale band
// under the eyes of the 1024² front frame. The scan's steepest 5 mm there: 1.5 mm.
TEST(FaceSides, NoShelfUnderTheEye) {
  const double worst = steepest_step_under_the_eye(builtin_tris());
  std::printf("built-in steepest %.1f mm\n", worst * 1e3);
  EXPECT_LT(worst, 0.0030);
}

TEST(FaceSides, IctScanHasNoShelfUnderTheEye) {
  FACEFARM_REQUIRE_ICT();
  const double worst = steepest_step_under_the_eye(test::ict_skin_triangles());
  std::printf("ICT steepest %.1f mm\n", worst * 1e3);
  EXPECT_NEAR(worst, 0.0015, 0.0003);
}

// Between the cheekbone and the ear (80..115 degrees from straight ahead; the scan's
// tragus starts at 120, the built-in's ear is a separate mesh) the outline of
// the horizontal sections at the zygoma (15 mm under the eyes), under it (30 mm) and at
// the mouth (66 mm) within 2.5 mm of the scan's. Before: the zygoma stood 5.3 mm out at
// 80 degrees with the side behind it 2.2 mm flat (the broad flat plane of the profile),
// at 30 mm 3.2 mm flat, at the mouth 2.9 mm.
TEST(FaceSides, SideOfTheFaceIsAsFullAsTheScanFromTheCheekToTheEar) {
  FACEFARM_REQUIRE_ICT();
  const auto b = builtin_tris(), i = test::ict_skin_triangles();
  for (double z : {-0.015, -0.030, -0.066}) {
    const auto sb = test::section(b, 2, z), si = test::section(i, 2, z);
    double worst = 0;
    std::printf("z %+.0f mm, built-in - ICT:", z * 1e3);
    for (int deg = 80; deg <= 115; deg += 5) {
      const double rb = outline_radius(sb, deg), ri = outline_radius(si, deg);
      ASSERT_GT(rb, 0);
      ASSERT_GT(ri, 0);
      std::printf(" %d: %+.1f", deg, (rb - ri) * 1e3);
      worst = std::max(worst, std::abs(rb - ri));
    }
    std::printf(" mm\n");
    EXPECT_LT(worst, 0.0025) << "at z " << z * 1e3 << " mm";
  }
}

// A broad face (face_width 1.1, jaw_width 1.25) and a narrow one (0.9, 0.8): the widest
// horizontal section of the face (the cheeks and jaw, 0..50 mm under the eyes) stays
// inside the cranium's (20..60 mm above). Before, the cranium scaled by half of
// face_width: the broad face stood 5.1 mm past it on each side.
TEST(FaceSides, BroadAndNarrowFacesStayInsideTheCranium) {
  IdentitySpec broad, narrow;
  broad.face_width = 1.1;
  broad.jaw_width = 1.25;
  narrow.face_width = 0.9;
  narrow.jaw_width = 0.8;
  for (const IdentitySpec& id : {IdentitySpec{}, broad, narrow}) {
    const auto t = builtin_tris(id);
    double face = 0, cranium = 0;
    for (double z = -0.050; z <= 0.0; z += 0.005) face = std::max(face, test::half_width_at(t, z));
    for (double z = 0.020; z <= 0.060; z += 0.005) cranium = std::max(cranium, test::half_width_at(t, z));
    std::printf("face_width %.2f jaw_width %.2f: face %.1f mm, cranium %.1f mm half width\n", id.face_width,
                id.jaw_width, face * 1e3, cranium * 1e3);
    EXPECT_LT(face, cranium) << "face_width " << id.face_width;
  }
}

}  // namespace
}  // namespace facefarm::anim
