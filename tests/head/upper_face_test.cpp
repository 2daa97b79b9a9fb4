// The built-in upper face against the ICT-FaceKit scan aligned at the eyes (issue 11):
// the skin from the upper lid to the brow rises gently, without a pit or a down-facing band;
// measured on the skin's level-2 limit surface (tests/head/head_sections.h).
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

const std::vector<Tri>& builtin_tris() {
  static const std::vector<Tri> t = [] {
    const FaceModel model = build_default_head(IdentitySpec{});
    for (const auto& c : model.meshes)
      if (c.name == "skin") return test::limit_triangles(c, 2);
    return std::vector<Tri>{};
  }();
  return t;
}

const std::vector<Tri>& ict_tris() {
  static const std::vector<Tri> t = test::ict_skin_triangles();
  return t;
}

// Front-most y (metres, -Y out of the face) of the vertical section x = const at height z.
double front_y(const std::vector<test::Seg2>& sagittal, double z) {
  return 0.3 - test::ray_reach(sagittal, 0.3, z, -1.0, 0.0);
}

// The forward rise of the front profile over 4 mm of height on the vertical section
// x = const, from 6 mm above the eye centre (over the upper lid's margin) to 22 mm (the
// brow): skin that comes forward fast going up faces down, away from the key light; skin
// that goes back (a negative rise) is a pit. Metres.
struct LidToBrowRise { double steepest = -1, least = 1; };
LidToBrowRise rise_lid_to_brow(const std::vector<Tri>& tris, double x) {
  const auto s = test::section(tris, 0, x);
  LidToBrowRise r;
  std::printf("  x %.1f mm:", x * 1e3);
  for (double z = 0.006; z < 0.0181; z += 0.001) {
    const double rise = front_y(s, z) - front_y(s, z + 0.004);  // > 0: the upper point stands out
    std::printf(" %+.0f:%.1f", z * 1e3, rise * 1e3);
    r.steepest = std::max(r.steepest, rise);
    r.least = std::min(r.least, rise);
  }
  std::printf(" mm\n");
  return r;
}

// The scan's upper lid runs from the margin to the brow in one gentle slope: at most
// 2.5 mm forward per 4 mm of height through the pupil (x 31.5 mm), 3.5 mm over the inner
// third of the eye (x 24 mm, under the brow's head) and 2.1 mm over the outer third (x 40 mm).
TEST(UpperFace, IctScanRisesGentlyFromTheLidToTheBrow) {
  FACEFARM_REQUIRE_ICT();
  const auto pupil = rise_lid_to_brow(ict_tris(), 0.0315), inner = rise_lid_to_brow(ict_tris(), 0.024);
  EXPECT_NEAR(pupil.steepest, 0.0024, 0.0003);
  EXPECT_NEAR(inner.steepest, 0.0035, 0.0003);
  EXPECT_GT(pupil.least, 0.0);
}

// The skin from the upper lid's crease to the brow faced down: the crease row 1.6 mm off
// the globe sank into a pit (the skin went 1.9 mm back from 6 to 10 mm above the eye
// centre) and the skin over it rose 5.2 mm in 4 mm through the pupil (7.8 mm over the
// inner third) - the dark band over each eye of the 1024² front frame. The crease row
// and the tarsal row above the margin now stand up to 4 and 1.4 mm in front of the globe's
// skin over the pupil (head_builder.cpp), with a fat fill in the field over the crease
// (head_field.cpp); the inner third stays steeper than the scan's (the brow's head is pulled onto it in anger: skin crossings, ApexIntersections).
TEST(UpperFace, NoPitOrDownFacingBandFromTheLidToTheBrow) {
  const auto pupil = rise_lid_to_brow(builtin_tris(), 0.0315), inner = rise_lid_to_brow(builtin_tris(), 0.024);
  EXPECT_LT(pupil.steepest, 0.0040);
  EXPECT_LT(inner.steepest, 0.0070);
  EXPECT_GT(pupil.least, -0.0005) << "a pit over the upper lid";
}

}  // namespace
}  // namespace facefarm::anim
