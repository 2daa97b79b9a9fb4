// The AU table: the paper's 15 AUs, FACS directions, mirror symmetry, intensity
// letters, L/R scoring, and the errors for bad codes and bad table files.
#include <gtest/gtest.h>

#include "anim_test_util.h"

#include <set>

#include "anim/model/facs.h"

namespace facefarm::anim {
namespace {

using test::bone;
using test::error_of;

// The paper's 15 AUs, and the other AUs ICT-FaceKit's scans measure (anim/data/ict_au_shapes.toml).
TEST(Facs, BuiltinHasThePapersFifteenAUsAndTheScannedOnes) {
  const auto& t = ActionUnitTable::builtin();
  std::set<int> numbers;
  for (const auto& [n, au] : t.units()) numbers.insert(n);
  EXPECT_EQ(numbers, (std::set<int>{1, 2, 4, 5, 6, 7, 9, 10, 11, 12, 14, 15, 16, 17, 18, 20, 22, 23, 24, 25, 26, 27,
                                    28, 29, 33, 45}));
  EXPECT_EQ(t.find(12)->name, "Lip Corner Puller");
  EXPECT_EQ(t.find(26)->name, "Jaw Drop");
  EXPECT_FALSE(t.find(26)->sided);
  EXPECT_TRUE(t.find(12)->sided);
}

TEST(Facs, IntensityLettersMapLinearly) {
  EXPECT_DOUBLE_EQ(intensity_fraction('A'), 0.2);
  EXPECT_DOUBLE_EQ(intensity_fraction('B'), 0.4);
  EXPECT_DOUBLE_EQ(intensity_fraction('C'), 0.6);
  EXPECT_DOUBLE_EQ(intensity_fraction('D'), 0.8);
  EXPECT_DOUBLE_EQ(intensity_fraction('E'), 1.0);
  const auto& t = ActionUnitTable::builtin();
  const int c = bone("lip.corner.l");
  const Vec3 full = t.find(12)->displacement[c];
  EXPECT_DOUBLE_EQ(t.action_unit("12C")[c].z, 0.6 * full.z);
  EXPECT_DOUBLE_EQ(t.action_unit("12")[c].x, full.x);  // no letter = full (E)
  EXPECT_DOUBLE_EQ(t.action_unit("AU12A")[c].x, 0.2 * full.x);
}

TEST(Facs, ParsesCodes) {
  const auto r = parse_action_unit_code("L12C", {}, "f");
  EXPECT_EQ(r.number, 12);
  EXPECT_EQ(r.side, 1);
  EXPECT_EQ(r.intensity, 'C');
  EXPECT_EQ(parse_action_unit_code("R4", {}, "f").side, -1);
  EXPECT_EQ(parse_action_unit_code("26E", {}, "f").number, 26);
  const SourceLocation at{"scene.toml", 7, 16};
  EXPECT_EQ(error_of([&] { parse_action_unit_code("12F", at, "timeline[0].action_units"); }),
            "scene.toml:7:16: timeline[0].action_units: bad action unit \"12F\": intensity must be a letter "
            "A-E; expected [L|R]number[A-E], e.g. \"12\", \"12C\", \"L12B\"");
  EXPECT_NE(error_of([&] { parse_action_unit_code("X12", at, "f"); }).find("no AU number"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_action_unit_code("12CC", at, "f"); }).find("unexpected characters"),
            std::string::npos);
}

TEST(Facs, UnknownAndUnsidedAUsAreRejected) {
  const auto& t = ActionUnitTable::builtin();
  EXPECT_NE(error_of([&] { t.action_unit("13"); }).find("unknown action unit 13"), std::string::npos);
  EXPECT_NE(error_of([&] { t.action_unit("L26"); }).find("AU26 (Jaw Drop) acts on the midline"),
            std::string::npos);
}

// L12 moves only the subject's left lip corner (+X side); midline bones get half.
TEST(Facs, SidePrefixMasksOneSide) {
  const auto& t = ActionUnitTable::builtin();
  const auto l = t.action_unit("L12");
  const auto both = t.action_unit("12");
  EXPECT_EQ(l[bone("lip.corner.l")], both[bone("lip.corner.l")]);
  EXPECT_EQ(l[bone("lip.corner.r")], Vec3{});
  const auto r9 = t.action_unit("R9");
  EXPECT_DOUBLE_EQ(r9[bone("lip.upper")].z, 0.5 * t.action_unit("9")[bone("lip.upper")].z);
  EXPECT_EQ(r9[bone("cheek1.l")], Vec3{});
  EXPECT_NE(r9[bone("cheek1.r")], Vec3{});
}

// Every AU is mirror-symmetric: the .r bone is the .l bone with x negated; midline
// bones do not move sideways.
TEST(Facs, EveryAUIsMirrorSymmetric) {
  for (const auto& [n, au] : ActionUnitTable::builtin().units()) {
    for (int b = 0; b < kBoneCount; ++b) {
      const Vec3 d = au.displacement[b];
      const Vec3 m = au.displacement[mirror_bone(b)];
      EXPECT_DOUBLE_EQ(d.x, -m.x) << "AU" << n << " " << kBoneNames[b];
      EXPECT_DOUBLE_EQ(d.y, m.y) << "AU" << n << " " << kBoneNames[b];
      EXPECT_DOUBLE_EQ(d.z, m.z) << "AU" << n << " " << kBoneNames[b];
    }
  }
}

// The FACS appearance changes, as signs of the main bone's displacement
// (+x lateral on .l, +z up, -y forward).
TEST(Facs, DirectionsFollowFacsDescriptions) {
  const auto& t = ActionUnitTable::builtin();
  const auto d = [&](int au, std::string_view b) { return t.find(au)->displacement[bone(b)]; };
  EXPECT_GT(d(1, "brow.inner.l").z, 0.08);                // inner brow up (scan: 5.7 mm)
  EXPECT_GT(d(1, "brow.inner.l").z, 3 * d(1, "brow.outer.l").z);
  EXPECT_GT(d(2, "brow.outer.l").z, 1.5 * d(2, "brow.inner.l").z);  // outer brow up (the scan drags the inner half as far)
  EXPECT_LT(d(4, "brow.inner.l").z, 0);                   // brow down ...
  EXPECT_LT(d(4, "brow.inner.l").x, 0);                   // ... and medial
  EXPECT_GT(d(5, "upperlid.l").z, 0);                     // lid up
  EXPECT_GT(d(6, "cheek1.l").z, 0);                       // cheek up
  EXPECT_GT(d(7, "lowerlid.l").z, 0);                     // lower lid up
  EXPECT_GT(d(9, "lip.upper").z, 0);                      // upper lip up
  EXPECT_LT(d(9, "brow.inner.l").z, 0);                   // medial brow down
  EXPECT_GT(d(12, "lip.corner.l").x, 0);                  // corner lateral ...
  EXPECT_GT(d(12, "lip.corner.l").z, 0);                  // ... and up
  EXPECT_LT(d(15, "lip.corner.l").z, 0);                  // corner down
  EXPECT_GT(d(17, "lip.bottom").z, 0);                    // lower lip up ...
  EXPECT_LT(d(17, "lip.bottom").y, 0);                    // ... and out
  EXPECT_GT(d(20, "lip.corner.l").x, 2 * std::abs(d(20, "lip.corner.l").z));  // sideways ...
  EXPECT_LT(d(20, "lip.corner.l").z, 0);                  // ... not up
  EXPECT_LT(d(23, "lip.corner.l").x, 0);                  // mouth narrows
  EXPECT_LT(d(24, "lip.upper").z, 0);                     // lips pressed together
  EXPECT_GT(d(24, "lip.bottom").z, 0);
  EXPECT_LT(d(25, "lip.bottom").z, 0);                    // lips part
  EXPECT_LT(d(26, "jaw").z, -0.15);                       // jaw drops
  // AU12's lip corner is the largest displacement of the smile (paper: most active).
  for (int b = 0; b < kBoneCount; ++b)
    EXPECT_LE(length(t.find(12)->displacement[b]), length(d(12, "lip.corner.l")));
}

TEST(Facs, TableFromTextAndErrors) {
  const auto t = ActionUnitTable::parse(
      "[AU12]\nname = \"Lip Corner Puller\"\n\"lip.corner.l\" = [0.1, 0, 0.2]\n", "mine.toml");
  EXPECT_EQ(t.units().size(), 1u);
  EXPECT_DOUBLE_EQ(t.action_unit("12")[bone("lip.corner.l")].z, 0.2);
  EXPECT_EQ(error_of([] { ActionUnitTable::parse("[AU12]\nname = \"x\"\n\"lip.corner\" = [0, 0, 1]\n", "m.toml"); }),
            "m.toml:3:16: AU12.lip.corner: unknown key; expected name, sided or one of the 21 bone names "
            "(e.g. \"lip.corner.l\")");
  EXPECT_EQ(error_of([] { ActionUnitTable::parse("[AU12]\nname = \"x\"\n\"jaw\" = [0, 1]\n", "m.toml"); }),
            "m.toml:3:9: AU12.jaw: expected [dx, dy, dz] in face units (1 = inter-pupillary distance)");
  EXPECT_NE(error_of([] { ActionUnitTable::parse("[AU12]\nname = \"x\"\n\"jaw\" = [0, nan, 0]\n", "m.toml"); })
                .find("m.toml:3:13: AU12.jaw: expected a finite displacement"),
            std::string::npos);
  EXPECT_EQ(error_of([] { ActionUnitTable::parse("[smile]\nname = \"x\"\n", "m.toml"); }),
            "m.toml:1:1: smile: expected an action unit table named AU<number>, e.g. [AU12]");
  EXPECT_NE(error_of([] { ActionUnitTable::parse("[AU12\n", "m.toml"); }).find("m.toml:1:"), std::string::npos);
}

}  // namespace
}  // namespace facefarm::anim
