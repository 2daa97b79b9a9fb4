// The upper lip raiser on the built-in head (issue 8): the lip rises off the upper teeth
// while the gums and palate stay on the skull and the lower lip stays on the lower teeth,
// so the front view sees teeth in the opening, not the dark mouth bag. Bounds from the
// ICT scan's mouthUpperUp_L + R (our AU11): lip.upper 8.0 mm up, lip.bottom 0.36 mm, the
// scan's gums (M_GumsTongue) 0.00 mm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "anim/model/bones.h"
#include "anim/rig/face_pipeline.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

using facefarm::test::aus_pose;
using facefarm::test::hit;
using facefarm::test::Triangle;
using facefarm::test::triangles_in_box;

struct FrontView {
  int teeth = 0, gums = 0, dark = 0;  // rays (0.5 mm apart) by what they meet first
};

// Rays straight back (+Y) from in front of the mouth over |x| <= 12 mm and 12 mm below to
// 16 mm above the rest stomion: teeth; gums (the mouth bag within 4 mm behind the upper
// teeth's front, `teeth_front_y`); or the dark of the mouth (the bag deeper in, or nothing).
FrontView front_view(const std::vector<fa::CageMesh>& cages, const Vec3& stomion, double teeth_front_y) {
  const auto tris = triangles_in_box(cages, stomion + Vec3{-0.03, -0.05, -0.03}, stomion + Vec3{0.03, 0.12, 0.03});
  FrontView out;
  for (double x = -0.012; x <= 0.012 + 1e-9; x += 0.0005)
    for (double z = -0.012; z <= 0.016 + 1e-9; z += 0.0005) {
      const Vec3 o = stomion + Vec3{x, -0.05, z}, d{0, 1, 0};
      double best = std::numeric_limits<double>::infinity();
      fa::SurfacePart part = fa::SurfacePart::MouthInterior;
      for (const Triangle& t : tris) {
        const double h = hit(t, o, d);
        if (h < best) best = h, part = t.part;
      }
      if (part == fa::SurfacePart::Teeth) ++out.teeth;
      if (part == fa::SurfacePart::MouthInterior) ++(o.y + best <= teeth_front_y + 0.004 ? out.gums : out.dark);
    }
  return out;
}

const fa::CageMesh& mesh_named(const std::vector<fa::CageMesh>& cages, const std::string& name) {
  for (const auto& m : cages)
    if (m.name == name) return m;
  throw std::runtime_error("no mesh " + name);
}

struct Builtin {
  fa::FacePipeline pipeline{facefarm::test::builtin_face_spec(0), {}};
  std::vector<fa::CageMesh> rest = pipeline.cage_for_pose({});
};

Builtin& builtin() {
  static Builtin b;
  return b;
}

}  // namespace

TEST(Snarl, BuiltinUpperLipRisesOffTheTeethAndTheLowerLipStays) {
  Builtin& h = builtin();
  const auto posed = h.pipeline.cage_for_pose(aus_pose({"11"}));
  const fa::FaceModel& model = h.pipeline.model();
  auto landmark_motion = [&](const char* bone) {
    const Vec3 l = model.landmarks[*fa::bone_index(bone)];
    int best = 0;
    for (std::size_t v = 0; v < h.rest[0].positions.size(); ++v)
      if (length(h.rest[0].positions[v] - l) < length(h.rest[0].positions[best] - l)) best = static_cast<int>(v);
    return posed[0].positions[best] - h.rest[0].positions[best];
  };
  // The scan: the upper lip 8.0 mm up, the lower lip 0.36 mm.
  EXPECT_GT(landmark_motion("lip.upper").z, 0.007);
  EXPECT_LT(length(landmark_motion("lip.bottom")), 0.001);
}

TEST(Snarl, BuiltinGumsAndPalateStayOnTheSkullUnderTheUpperLipRaiser) {
  Builtin& h = builtin();
  // The mouth bag above the upper teeth, behind their labial face (the gum line in front
  // of it is the vestibule's fold, which moves with the lining) and within 15 mm of the
  // midline (incisors and canines; farther out the cheek's lining rises with the corners):
  // gums and palate.
  const fa::CageMesh& teeth = mesh_named(h.rest, "teeth.upper");
  double top = -1e9, front = 1e9;
  for (const Vec3& p : teeth.positions) top = std::max(top, p.z), front = std::min(front, p.y);
  const fa::CageMesh& skin = h.rest[0];
  const std::vector<char> interior = facefarm::test::vertices_on_part(skin, fa::SurfacePart::MouthInterior);
  for (const auto& codes : {std::vector<const char*>{"11"}, std::vector<const char*>{"10", "11"}}) {
    const fa::BonePose pose = aus_pose(codes);
    const auto posed = h.pipeline.cage_for_pose(pose);
    double worst = 0;
    int counted = 0;
    for (std::size_t v = 0; v < skin.positions.size(); ++v) {
      const Vec3& p = skin.positions[v];
      if (!interior[v] || p.z < top - 0.001 || std::abs(p.x) > 0.012 || p.y < front + 0.003) continue;
      worst = std::max(worst, length(posed[0].positions[v] - p));
      ++counted;
    }
    EXPECT_GE(counted, 10);
    // Before: 7.9 mm (AU11) and 12.5 mm (AU10 + AU11), the whole bag rose with the lip. The
    // scan's gums do not move; what is left here is the lip corners' share (AU11 raises
    // them 4.4 mm and a smile must still draw the lining back): 2.4 / 2.6 mm.
    EXPECT_LT(worst, 0.003) << codes.size() << " AUs: the gums and palate moved " << worst * 1000 << " mm";
  }
}

TEST(Snarl, BuiltinFrontViewSeesTeethAndGumsWhereTheUpperLipRises) {
  Builtin& h = builtin();
  const fa::FaceModel& model = h.pipeline.model();
  const Vec3 upper = model.landmarks[*fa::bone_index("lip.upper")];
  const Vec3 lower = model.landmarks[*fa::bone_index("lip.bottom")];
  const Vec3 stomion{0, std::min(upper.y, lower.y), 0.5 * (upper.z + lower.z)};
  double front = 1e9;
  for (const Vec3& p : mesh_named(h.rest, "teeth.upper").positions) front = std::min(front, p.y);
  const FrontView rest = front_view(h.rest, stomion, front);
  EXPECT_EQ(rest.teeth + rest.gums + rest.dark, 0) << "the closed lips show the inside of the mouth";
  for (const auto& codes : {std::vector<const char*>{"11"}, std::vector<const char*>{"10", "11"}}) {
    const FrontView v = front_view(h.pipeline.cage_for_pose(aus_pose(codes)), stomion, front);
    std::printf("AU%s: rays on teeth %d, gums %d, dark %d\n", codes.size() == 1 ? "11" : "10+11", v.teeth, v.gums,
                v.dark);
    // The scan's raised lip bares the upper teeth and gum, no dark gap above them. Before:
    // AU10 + AU11 778 teeth, 0 gums, 461 dark (35 %); after 836 / 347 / 116 (9 %).
    EXPECT_GT(v.teeth, 600) << codes.size();
    EXPECT_LT(v.dark, 0.12 * (v.teeth + v.gums + v.dark)) << codes.size();
  }
}
