// The upper lip's roll under the lip raisers (issue 8): in the ICT light-stage scans the
// raised upper lip turns outward (everts) about the labrale: its lower edge comes forward
// against the labrale and its front-view height grows. The built-in head's rig must do
// the same (anim/rig/lip_roll.h). Scan figures: the ICT shapes at the midline, vertex 0
// (ICT's lip.upper landmark, the labrale) over 5532 (the upper lip's lowest vertex below
// it), docs/expressions/lip_roll.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "anim/model/bones.h"
#include "anim/rig/face_pipeline.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

using facefarm::test::aus_pose;

fa::FaceSpec builtin_spec(bool lip_roll) {
  fa::FaceSpec f = facefarm::test::builtin_face_spec(0);
  f.lip_roll = lip_roll;
  return f;
}

struct Builtin {
  explicit Builtin(bool lip_roll) : pipeline(builtin_spec(lip_roll), {}) {}
  fa::FacePipeline pipeline;
  std::vector<fa::CageMesh> rest = pipeline.cage_for_pose({});
};

Builtin& builtin(bool lip_roll = true) {
  static Builtin with(true), without(false);
  return lip_roll ? with : without;
}

// The upper lip's front profile in the sagittal plane at a lip landmark: the segment from
// the lip's lowest red vertex below the landmark (the edge over the teeth) up to the
// landmark's vertex.
struct LipProfile {
  int landmark = -1, edge = -1;
};

LipProfile profile_at(Builtin& h, const char* bone) {
  const fa::CageMesh& skin = h.rest[0];
  const Vec3 l = h.pipeline.model().landmarks[*fa::bone_index(bone)];
  LipProfile p;
  for (std::size_t v = 0; v < skin.positions.size(); ++v)
    if (p.landmark < 0 || length(skin.positions[v] - l) < length(skin.positions[p.landmark] - l))
      p.landmark = static_cast<int>(v);
  const Vec3 top = skin.positions[p.landmark];
  // Red (Lips-part) vertices in the landmark's 2 mm column, below it and at most 12 mm
  // lower, in front of the mouth (within 8 mm behind it): the lowest is the lip's edge.
  const std::vector<char> red = facefarm::test::vertices_on_part(skin, fa::SurfacePart::Lips);
  // The upper lip's vertices are those that rise with it (over half the landmark's rise
  // under AU11, as the scan's were picked under mouthUpperUp).
  const auto raised = h.pipeline.cage_for_pose(aus_pose({"11"}));
  const double lip_rise = raised[0].positions[p.landmark].z - top.z;
  for (std::size_t v = 0; v < skin.positions.size(); ++v) {
    const Vec3& q = skin.positions[v];
    if (!red[v] || std::abs(q.x - top.x) > 0.001 || q.z > top.z || q.z < top.z - 0.012 || q.y > top.y + 0.008) continue;
    if (raised[0].positions[v].z - q.z < 0.5 * lip_rise) continue;  // the lower lip
    if (p.edge < 0 || q.z < skin.positions[p.edge].z) p.edge = static_cast<int>(v);
  }
  return p;
}

struct Roll {
  double eversion_deg = 0;  // the segment turned toward the vertical: edge forward of the landmark
  double height_ratio = 0;  // front-view height edge -> landmark, posed / rest
  double edge_share = 0;    // the edge's rise / the landmark's rise
};

Roll roll_of(Builtin& h, const LipProfile& p, const std::vector<fa::CageMesh>& posed) {
  const Vec3 r = h.rest[0].positions[p.landmark] - h.rest[0].positions[p.edge];
  const Vec3 q = posed[0].positions[p.landmark] - posed[0].positions[p.edge];
  // Forward is -Y; the angle of the segment from the vertical, toward the front at its top.
  const double a0 = std::atan2(-r.y, r.z), a1 = std::atan2(-q.y, q.z);
  Roll out;
  out.eversion_deg = (a0 - a1) * 180 / M_PI;
  out.height_ratio = q.z / r.z;
  const double lm_rise = posed[0].positions[p.landmark].z - h.rest[0].positions[p.landmark].z;
  const double edge_rise = posed[0].positions[p.edge].z - h.rest[0].positions[p.edge].z;
  out.edge_share = edge_rise / lm_rise;
  return out;
}

}  // namespace

TEST(LipRoll, BuiltinProfileIsFoundOnTheUpperLip) {
  Builtin& h = builtin(false);
  for (const char* bone : {"lip.upper", "lip.upper.l"}) {
    const LipProfile p = profile_at(builtin(false), bone);
    ASSERT_GE(p.edge, 0) << bone;
    const Vec3 r = h.rest[0].positions[p.landmark] - h.rest[0].positions[p.edge];
    std::printf("%s: landmark v%d, edge v%d, edge -> landmark %.2f mm up, %.2f mm forward\n", bone, p.landmark,
                p.edge, r.z * 1000, -r.y * 1000);
    // The built-in landmark sits 3 mm above the lip's edge (the scan's 8.4 mm).
    EXPECT_GT(r.z, 0.002) << bone;
  }
}

TEST(LipRoll, BuiltinUpperLipEvertsAsTheScansDo) {
  Builtin& h = builtin();
  struct Case {
    std::vector<const char*> aus;
    double scan_eversion_deg, scan_height_ratio;
  };
  // The scan at the midline (ICT vertex 0 over 5532): AU11 mouthUpperUp_L+R 3.8 deg, x1.053;
  // AU10 mouthShrugUpper 4.4 deg, x1.069; AU9 noseSneer_L+R 5.4 deg, x1.098; AU9+10 9.6 deg, x1.167.
  const std::vector<Case> cases = {
      {{"11"}, 3.8, 1.053}, {{"10"}, 4.4, 1.069}, {{"9"}, 5.4, 1.098}, {{"9", "10"}, 9.6, 1.167}};
  // Picked on the bones' own motion, so both runs measure the same two vertices.
  const LipProfile p = profile_at(builtin(false), "lip.upper");
  ASSERT_GE(p.edge, 0);
  Builtin& bones = builtin(false);
  for (const Case& c : cases) {
    const Roll r = roll_of(h, p, h.pipeline.cage_for_pose(aus_pose(c.aus)));
    const Roll b = roll_of(bones, p, bones.pipeline.cage_for_pose(aus_pose(c.aus)));
    std::string name;
    for (const char* a : c.aus) name += std::string(name.empty() ? "AU" : "+") + a;
    std::printf("%s, bones alone (face.lip_roll = false): eversion %.1f deg, height x%.3f, edge share %.2f\n",
                name.c_str(), b.eversion_deg, b.height_ratio, b.edge_share);
    std::printf("%s: eversion %.1f deg (scan %.1f), height x%.3f (scan x%.3f), edge rise / landmark rise %.2f\n",
                name.c_str(), r.eversion_deg, c.scan_eversion_deg, r.height_ratio, c.scan_height_ratio,
                r.edge_share);
    // Before (the bones alone): -0.6 to +0.5 deg, the lip lifted as a block; height x0.97-1.02.
    // The corrective turns at one rate per mm of rise (the scans' 0.48-0.77 deg/mm), so each
    // AU lands within 2 deg of its own scan.
    EXPECT_NEAR(r.eversion_deg, c.scan_eversion_deg, 2.0) << name;
    EXPECT_NEAR(r.height_ratio, c.scan_height_ratio, 0.5 * (c.scan_height_ratio - 1)) << name;
  }
}

TEST(LipRoll, SmileAndJawDropLeaveTheLipAlone) {
  // A smile lifts both lips (AU12 raises lip.bottom more than lip.upper) and a jaw drop
  // lowers the upper lip: neither is a raised upper lip, so the cage stays the bones' own
  // (before the phase-in and the lower lip's rise were read: joy 5.0 mm; now joy 0.08 mm,
  // where 12E + 25C opens the lateral lip 3.5-4 mm above, the phase-in's foot).
  for (const char* emotion : {"joy", "surprise", "fear", "sadness"}) {
    const fa::BonePose pose = facefarm::test::prototype_pose(emotion);
    const auto with = builtin(true).pipeline.cage_for_pose(pose);
    const auto without = builtin(false).pipeline.cage_for_pose(pose);
    double worst = 0;
    for (std::size_t v = 0; v < with[0].positions.size(); ++v)
      worst = std::max(worst, length(with[0].positions[v] - without[0].positions[v]));
    EXPECT_LT(worst, 1e-4) << emotion << ": the lip roll moved the skin " << worst * 1000 << " mm";
  }
}
