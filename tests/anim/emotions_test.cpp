// The emotion table: prototypes, u = intensity-weighted AU sum, timing rules, the
// paper's depth observation, overrides (emotion / group / bone / coordinate) and
// every error case with its message.
#include <gtest/gtest.h>

#include "anim_test_util.h"

#include <functional>

#include "anim/model/emotions.h"

namespace facefarm::anim {
namespace {

using test::bone;
using test::error_of;
using test::builtin_emotions;


const std::vector<std::string> kSix = {"joy", "sadness", "surprise", "fear", "anger", "disgust"};

TEST(Emotions, BuiltinHasSixEmotionsAndNeutral) {
  EXPECT_EQ(builtin_emotions().emotions().size(), 7u);
  for (const auto& e : kSix) EXPECT_NE(builtin_emotions().find(e), nullptr) << e;
  const Emotion& n = *builtin_emotions().find("neutral");
  EXPECT_TRUE(n.action_units.empty());
  for (const auto& row : n.coord)
    for (const auto& p : row) EXPECT_EQ(p.u, 0.0);
}

// The prototypes of DESIGN.md §3 (the required AUs; intensities are the table's).
TEST(Emotions, PrototypesContainTheirAUs) {
  const std::map<std::string, std::vector<int>> required = {
      {"joy", {6, 12}},        {"sadness", {1, 4, 15}},          {"surprise", {1, 2, 5, 26}},
      {"fear", {1, 2, 4, 5, 7, 20, 26}}, {"anger", {4, 5, 7, 23}}, {"disgust", {9, 15}}};
  for (const auto& [name, aus] : required) {
    std::set<int> have;
    for (const auto& r : builtin_emotions().find(name)->action_units) have.insert(r.number);
    for (int au : aus) EXPECT_TRUE(have.count(au)) << name << " lacks AU" << au;
  }
}

// u per bone coordinate = sum over the prototype of AU displacement x intensity
// fraction, recomputed here from the raw AU table.
TEST(Emotions, EveryEmotionsUIsItsAUSum) {
  const ActionUnitTable& aus = ActionUnitTable::builtin();
  for (const auto& [name, e] : builtin_emotions().emotions()) {
    for (int b = 0; b < kBoneCount; ++b)
      for (int k = 0; k < 3; ++k) {
        double sum = 0;
        for (const auto& r : e.action_units) {
          ASSERT_EQ(r.side, 0) << name;  // the built-in prototypes are bilateral
          sum += aus.find(r.number)->displacement[b][k] * intensity_fraction(r.intensity);
        }
        EXPECT_DOUBLE_EQ(e.coord[b][k].u, sum) << coordinate_field(name, b, k);
      }
  }
  // One value by hand: joy = 6C 12E 25C 26A,
  // lip.corner.l.z = 0.6*0.0087 + 1.0*0.1661 + 0.6*(-0.005) + 0.2*(-0.0728).
  EXPECT_DOUBLE_EQ(builtin_emotions().find("joy")->coord[bone("lip.corner.l")][2].u,
                   0.6 * 0.0087 + 1.0 * 0.1661 + 0.6 * -0.005 + 0.2 * -0.0728);
}

// The paper found "very small" depth (Y) values in its tracked markers; the light-stage
// scans behind the AU table show real depth: the smile's corners slide back around the
// teeth arch (~9 mm at 12E), and no emotion moves a bone much more in depth than across:
// at most the scans' own AU20 ratio (fear's 20E: the corners 7.0 mm back, 6.6 mm out,
// 3.1 mm down in the scans), i.e. depth <= 1.25 x the largest lateral/vertical motion.
TEST(Emotions, DepthFollowsTheScans) {
  for (const auto& name : kSix) {
    double max_y = 0, max_xz = 0;
    for (const auto& row : builtin_emotions().find(name)->coord) {
      max_y = std::max(max_y, std::abs(row[1].u));
      max_xz = std::max({max_xz, std::abs(row[0].u), std::abs(row[2].u)});
    }
    EXPECT_GT(max_xz, 0.05) << name;
    EXPECT_LE(max_y, 1.25 * max_xz) << name;
  }
  EXPECT_GT(builtin_emotions().find("joy")->coord[bone("lip.corner.l")][1].u, 0.1);  // > 6 mm back
}

TEST(Emotions, RegionsFollowTheGroups) {
  EXPECT_EQ(bone_region(bone("brow.inner.l")), Region::eyes);
  EXPECT_EQ(bone_region(bone("cheek1.r")), Region::eyes);
  EXPECT_EQ(bone_region(bone("upperlid.r")), Region::eyes);
  EXPECT_EQ(bone_region(bone("cheek2.l")), Region::mouth);
  EXPECT_EQ(bone_region(bone("jaw")), Region::mouth);
  EXPECT_EQ(bone_region(bone("lip.upper")), Region::mouth);
}

// Rules apply in order; later wins; keys combine.
TEST(Emotions, TimingRulesApplyInOrder) {
  const auto t = EmotionTable::parse(R"(
[smile]
action_units = ["12C"]
t_d = 0.1
t_s = 0.2
timing = [
  { region = "mouth", t_d = 0.05 },
  { side = "right", coordinate = "z", t_s = 0.3 },
  { bone = "lip.corner.r", t_d = 0.0 },
]
)",
                                     "e.toml", ActionUnitTable::builtin());
  const Emotion& e = *t.find("smile");
  EXPECT_DOUBLE_EQ(e.coord[bone("brow.inner.l")][0].t_d, 0.1);
  EXPECT_DOUBLE_EQ(e.coord[bone("lip.corner.l")][2].t_d, 0.05);
  EXPECT_DOUBLE_EQ(e.coord[bone("lip.corner.l")][2].t_s, 0.2);
  EXPECT_DOUBLE_EQ(e.coord[bone("lip.corner.r")][2].t_s, 0.3);
  EXPECT_DOUBLE_EQ(e.coord[bone("lip.corner.r")][0].t_s, 0.2);
  EXPECT_DOUBLE_EQ(e.coord[bone("lip.corner.r")][0].t_d, 0.0);
  EXPECT_DOUBLE_EQ(e.coord[bone("lip.corner.r")][0].u, -0.6 * 0.1118);
  EXPECT_NE(t.find("neutral"), nullptr);  // implicit rest pose
}

// Every invalid timing names the emotion, bone and coordinate and the rule's place.
TEST(Emotions, TableErrorsNameEmotionBoneAndCoordinate) {
  const auto& aus = ActionUnitTable::builtin();
  const auto parse = [&](const std::string& text) {
    return error_of([&] { EmotionTable::parse(text, "emotions.toml", aus); });
  };
  EXPECT_EQ(parse("[joy]\naction_units = [\"12\"]\nt_d = 0.1\nt_s = 0.2\ntiming = [\n"
                  "  { bone = \"lip.corner.l\", coordinate = \"z\", t_d = 0.9 },\n]\n"),
            "emotions.toml:6:3: joy.lip.corner.l.z: t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > "
            "0), got t_d = 0.9 and t_s = 0.2");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = -0.1\nt_s = 0.2\n"),
            "emotions.toml:1:1: joy.brow.inner.l.x: t_d (initial delay, normalised time) must be >= 0, got -0.1");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = 0.1\nt_s = 0.2\ntiming = [ { coordinate = \"y\", t_s = -0.5 } ]\n"),
            "emotions.toml:5:12: joy.brow.inner.l.y: t_s (saturation duration, normalised time) must be >= 0, "
            "got -0.5");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = nan\nt_s = 0.2\n"),
            "emotions.toml:1:1: joy.brow.inner.l.x: t_d, t_s and u must be finite numbers, got t_d = nan, "
            "t_s = 0.2, u = 0");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = 0.1\nt_s = inf\n"),
            "emotions.toml:1:1: joy.brow.inner.l.x: t_d, t_s and u must be finite numbers, got t_d = 0.1, "
            "t_s = inf, u = 0");
  EXPECT_EQ(parse("[joy]\naction_units = [\"13\"]\nt_d = 0.1\nt_s = 0.2\n"),
            "emotions.toml:2:16: joy.action_units: unknown action unit 13 in \"13\"; action_units.toml defines AUs "
            "1 2 4 5 6 7 9 10 11 12 14 15 16 17 18 20 22 23 24 25 26 27 28 29 33 45");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = 0.1\n"),
            "emotions.toml:1:1: joy.t_s: every emotion needs default t_d and t_s (normalised segment time)");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = 0.1\nt_s = 0.1\nspeed = 2\n"),
            "emotions.toml:5:9: joy.speed: unknown key; expected action_units, t_d, t_s, timing, description");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = 0.1\nt_s = 0.1\ntiming = [ { region = \"eyes\", bone = \"jaw\", t_d = 0 } ]\n"),
            "emotions.toml:5:12: joy.timing: this rule selects no bone coordinate");
  EXPECT_EQ(parse("[joy]\naction_units = []\nt_d = 0.1\nt_s = 0.1\ntiming = [ { region = \"nose\", t_d = 0 } ]\n"),
            "emotions.toml:5:23: joy.timing[0].region: expected \"eyes\" or \"mouth\", got \"nose\"");
  EXPECT_EQ(parse("[neutral]\naction_units = [\"12\"]\nt_d = 0.1\nt_s = 0.1\n"),
            "emotions.toml:1:1: neutral.action_units: neutral is the rest pose and must have no action units");
}

TEST(Emotions, OverridesPerEmotionGroupBoneCoordinate) {
  EmotionTable t = builtin_emotions();
  const int lc = bone("lip.corner.l");
  TimingOverrideSpec o;
  o.emotion = "joy";
  o.scope = "bone";
  o.name = "lip.corner.l";
  o.coordinate = "z";
  o.t_d = 0.3;
  o.u = 0.2;
  t.apply_override(o);
  EXPECT_DOUBLE_EQ(t.find("joy")->coord[lc][2].t_d, 0.3);
  EXPECT_DOUBLE_EQ(t.find("joy")->coord[lc][2].u, 0.2);
  EXPECT_DOUBLE_EQ(t.find("joy")->coord[lc][0].t_d, builtin_emotions().find("joy")->coord[lc][0].t_d);  // x untouched
  EXPECT_DOUBLE_EQ(t.find("sadness")->coord[lc][2].t_d, builtin_emotions().find("sadness")->coord[lc][2].t_d);
  EXPECT_NE(t.canonical_text(), builtin_emotions().canonical_text());

  // A group: one (t_d, t_s) for every member, each keeping its own u.
  TimingOverrideSpec g;
  g.emotion = "";
  g.scope = "group";
  g.name = "3";
  g.t_d = 0.05;
  g.t_s = 0.25;
  t.apply_override(g);
  for (const auto& e : kSix)
    for (int b : group_bones(2))
      for (int k = 0; k < 3; ++k) {
        EXPECT_DOUBLE_EQ(t.find(e)->coord[b][k].t_d, 0.05);
        EXPECT_DOUBLE_EQ(t.find(e)->coord[b][k].t_s, 0.25);
      }
  EXPECT_DOUBLE_EQ(t.find("fear")->coord[bone("cheek2.l")][0].u, builtin_emotions().find("fear")->coord[bone("cheek2.l")][0].u);
  EXPECT_DOUBLE_EQ(t.find("fear")->coord[bone("lip.corner.l")][1].t_s, 0.25);  // y too: coordinate = all
}

// drive_group = the same (t_d, t_s) set on each member bone separately.
TEST(Emotions, DriveGroupEqualsDrivingEachMember) {
  for (int g = 1; g <= kGroupCount; ++g) {
    EmotionTable by_group = builtin_emotions(), by_member = builtin_emotions();
    by_group.drive_group("surprise", g, 0.25, 0.35);
    for (int b : group_bones(g - 1)) {
      TimingOverrideSpec o;
      o.emotion = "surprise";
      o.scope = "bone";
      o.name = std::string(kBoneNames[b]);
      o.t_d = 0.25;
      o.t_s = 0.35;
      by_member.apply_override(o);
    }
    EXPECT_EQ(by_group.canonical_text(), by_member.canonical_text()) << g;
    EXPECT_NE(by_group.canonical_text(), builtin_emotions().canonical_text()) << g;
    for (int b : group_bones(g - 1))
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(by_group.find("surprise")->coord[b][k].u, builtin_emotions().find("surprise")->coord[b][k].u);
  }
  EmotionTable t = builtin_emotions();
  EXPECT_EQ(error_of([&] { t.drive_group("joy", 2, 0.6, 0.5); }),
            "joy.lowerlid.l.x: t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > 0), got t_d = 0.6 and "
            "t_s = 0.5");
}

TEST(Emotions, OverrideErrorsNameEmotionBoneAndCoordinate) {
  EmotionTable t = builtin_emotions();
  TimingOverrideSpec o;
  o.emotion = "joy";
  o.scope = "bone";
  o.name = "lip.corner.l";
  o.coordinate = "z";
  o.t_d = 0.9;  // with joy's t_s = 0.15 for lip.corner.l.z: 1.05 >= 1
  o.where = {"scene.toml", 12, 1};
  EXPECT_EQ(error_of([&] { t.apply_override(o); }),
            "scene.toml:12:1: joy.lip.corner.l.z: t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > 0), "
            "got t_d = 0.9 and t_s = 0.15");
  o.emotion = "happiness";
  o.t_d = 0.1;
  EXPECT_EQ(error_of([&] { t.apply_override(o); }),
            "scene.toml:12:1: overrides.emotion: unknown emotion \"happiness\"; emotions.toml defines anger, disgust, "
            "fear, joy, neutral, sadness, surprise");
  o.emotion = "neutral";
  o.t_d.reset();
  o.u = 0.1;
  EXPECT_EQ(error_of([&] { t.apply_override(o); }),
            "scene.toml:12:1: neutral: neutral is the rest pose: its u cannot be overridden");
  o.emotion = "joy";
  o.scope = "group";
  o.name = "9";
  EXPECT_EQ(error_of([&] { t.apply_override(o); }),
            "scene.toml:12:1: joy: expected a group number 1..8 (Fig. 5), got \"9\"");
  o.scope = "all";
  o.u = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { t.apply_override(o); }),
            "scene.toml:12:1: joy.brow.inner.l.z: t_d, t_s and u must be finite numbers, got t_d = 0.18, "
            "t_s = 0.15, u = nan");
}

}  // namespace
}  // namespace facefarm::anim
