// The timeline: segments A -> B with u = B - A, alpha scaling, which timing applies,
// blends, AU targets, holds, purity in time, group driving, hashing and errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include "anim_test_util.h"

#include <filesystem>
#include <fstream>
#include <functional>

#include "anim/model/timeline.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm::anim {
namespace {

using test::bone;
using test::error_of;
using test::builtin_emotions;


SegmentSpec to(std::string emotion, double duration = 1.0, double alpha = 1.0) {
  SegmentSpec s;
  if (emotion != "neutral") s.target.push_back({emotion, "", 1.0});
  s.duration_s = duration;
  s.alpha = alpha;
  return s;
}

SegmentSpec hold(double duration) {
  SegmentSpec s;
  s.kind = "hold";
  s.duration_s = duration;
  return s;
}

AnimationSpec spec_of(std::vector<SegmentSpec> segs) {
  AnimationSpec a;
  a.fps = 24;
  a.timeline = std::move(segs);
  return a;
}

TEST(Timeline, NeutralToEmotionFollowsEquationOne) {
  const Timeline tl(spec_of({to("joy", 2.0)}));
  EXPECT_DOUBLE_EQ(tl.duration_seconds(), 2.0);
  const int lc = bone("lip.corner.l");
  const TrajectoryParams p = builtin_emotions().find("joy")->coord[lc][2];  // t_d 0, t_s 0.15
  EXPECT_EQ(tl.pose_at(0).offset[lc].z, 0.0);
  EXPECT_DOUBLE_EQ(tl.pose_at(2.0).offset[lc].z, p.u);
  // Normalised t = seconds / 2; at the movement midpoint the bone is half way.
  const double mid_t = p.t_d + (1 - p.t_d - p.t_s) / 2;
  EXPECT_NEAR(tl.pose_at(2.0 * mid_t).offset[lc].z, p.u / 2, 1e-15);
  for (double s : {0.1, 0.7, 1.3, 1.9})
    for (int b = 0; b < kBoneCount; ++b)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(tl.pose_at(s).offset[b][k], q_hat(s / 2.0, builtin_emotions().find("joy")->coord[b][k]), 1e-15);
  // After the end the pose stays at the target (clamped).
  EXPECT_EQ(tl.pose_at(5.0).offset[lc], tl.pose_at(2.0).offset[lc]);
  EXPECT_EQ(tl.pose_at(-1.0).offset[lc], Vec3{});
}

TEST(Timeline, AlphaScalesTheSegmentsDisplacement) {
  const Timeline tl(spec_of({to("surprise", 1.0, 0.5), to("neutral", 1.0)}));
  const int jaw = bone("jaw");
  const double u = builtin_emotions().find("surprise")->coord[jaw][2].u;
  EXPECT_DOUBLE_EQ(tl.pose_at(1.0).offset[jaw].z, 0.5 * u);
  EXPECT_DOUBLE_EQ(tl.segments()[1].coord[jaw][2].start, 0.5 * u);
  EXPECT_DOUBLE_EQ(tl.segments()[1].coord[jaw][2].p.u, -0.5 * u);  // back from where it got
  EXPECT_DOUBLE_EQ(tl.pose_at(2.0).offset[jaw].z, 0.0);
  EXPECT_DOUBLE_EQ(tl.sample(0.5).alpha, 0.5);
}

// A -> B moves each coordinate by u = B - A with B's timing; B -> neutral with B's.
TEST(Timeline, EmotionToEmotionAndBackToNeutral) {
  const Timeline tl(spec_of({to("joy"), to("surprise"), to("neutral")}));
  const auto& segs = tl.segments();
  ASSERT_EQ(segs.size(), 3u);
  const int lc = bone("lip.corner.l");
  const Emotion& joy = *builtin_emotions().find("joy");
  const Emotion& sur = *builtin_emotions().find("surprise");
  EXPECT_EQ(segs[1].from_state, "joy");
  EXPECT_EQ(segs[1].to_state, "surprise");
  EXPECT_EQ(segs[1].timing_from, "surprise");
  EXPECT_DOUBLE_EQ(segs[1].coord[lc][2].start, joy.coord[lc][2].u);
  EXPECT_DOUBLE_EQ(segs[1].coord[lc][2].p.u, sur.coord[lc][2].u - joy.coord[lc][2].u);
  EXPECT_DOUBLE_EQ(segs[1].coord[lc][2].p.t_d, sur.coord[lc][2].t_d);
  EXPECT_DOUBLE_EQ(tl.pose_at(2.0).offset[lc].z, sur.coord[lc][2].u);
  EXPECT_EQ(segs[2].timing_from, "surprise");  // leaving surprise toward neutral
  EXPECT_DOUBLE_EQ(segs[2].coord[lc][2].p.t_s, sur.coord[lc][2].t_s);
  EXPECT_NEAR(tl.pose_at(3.0).offset[lc].z, 0.0, 1e-17);
  const TimelineSample s = tl.sample(1.25);
  EXPECT_EQ(s.segment, 1);
  EXPECT_EQ(s.from_state, "joy");
  EXPECT_EQ(s.to_state, "surprise");
  EXPECT_DOUBLE_EQ(s.t, 0.25);
}

TEST(Timeline, HoldDoesNotMove) {
  const Timeline tl(spec_of({to("fear", 1.0), hold(0.5), to("neutral", 1.0)}));
  const BonePose apex = tl.pose_at(1.0);
  for (double s = 1.0; s <= 1.5; s += 0.05)
    for (int b = 0; b < kBoneCount; ++b) EXPECT_EQ(tl.pose_at(s).offset[b], apex.offset[b]) << s;
  EXPECT_EQ(tl.sample(1.2).from_state, "fear");
  EXPECT_EQ(tl.sample(1.2).to_state, "fear");
  EXPECT_EQ(tl.segments()[2].timing_from, "fear");  // the hold keeps fear's timing
}

// Blend target: u = sum w_i u_i; timing per coordinate weighted by w_i |u_i|.
TEST(Timeline, BlendsMixTargetsAndTimings) {
  SegmentSpec blend;
  blend.target = {{"joy", "", 0.7}, {"surprise", "", 0.3}};
  const Timeline tl(spec_of({blend}));
  const Emotion& j = *builtin_emotions().find("joy");
  const Emotion& s = *builtin_emotions().find("surprise");
  EXPECT_EQ(tl.segments()[0].to_state, "0.7*joy+0.3*surprise");
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const auto& c = tl.segments()[0].coord[b][k].p;
      EXPECT_NEAR(c.u, 0.7 * j.coord[b][k].u + 0.3 * s.coord[b][k].u, 1e-15);
      const double wj = 0.7 * std::abs(j.coord[b][k].u), ws = 0.3 * std::abs(s.coord[b][k].u);
      if (wj + ws > 0) {
        EXPECT_NEAR(c.t_d, (wj * j.coord[b][k].t_d + ws * s.coord[b][k].t_d) / (wj + ws), 1e-15);
        EXPECT_NEAR(c.t_s, (wj * j.coord[b][k].t_s + ws * s.coord[b][k].t_s) / (wj + ws), 1e-15);
      } else {
        EXPECT_NEAR(c.t_d, 0.7 * j.coord[b][k].t_d + 0.3 * s.coord[b][k].t_d, 1e-15);  // plain weights
      }
    }
  // The brows move mostly in surprise (joy's AU6 lowers them 0.4 mm): surprise's timing dominates.
  const double blended = tl.segments()[0].coord[bone("brow.inner.l")][2].p.t_d;
  EXPECT_LT(std::abs(blended - s.coord[bone("brow.inner.l")][2].t_d),
            std::abs(blended - j.coord[bone("brow.inner.l")][2].t_d));
}

// AU targets: L12C moves the left corner only, with neutral's timing.
TEST(Timeline, ActionUnitTargets) {
  SegmentSpec seg;
  seg.target = {{"", "L12C", 1.0}};
  const Timeline tl(spec_of({seg}));
  const int l = bone("lip.corner.l"), r = bone("lip.corner.r");
  EXPECT_DOUBLE_EQ(tl.pose_at(1.0).offset[l].x, 0.6 * ActionUnitTable::builtin().find(12)->displacement[l].x);
  EXPECT_EQ(tl.pose_at(1.0).offset[r], Vec3{});
  EXPECT_EQ(tl.segments()[0].to_state, "L12C");
  EXPECT_DOUBLE_EQ(tl.segments()[0].coord[l][0].p.t_d, builtin_emotions().find("neutral")->coord[l][0].t_d);
}

// The pose is a pure function of time: any frame, any order, any instance.
TEST(Timeline, PoseIsAPureFunctionOfTime) {
  const auto spec = spec_of({to("anger", 0.8), hold(0.3), to("disgust", 1.1), to("neutral", 0.9)});
  const Timeline a(spec), b(spec);
  const int frames = static_cast<int>(a.duration_seconds() * 24);
  std::vector<BonePose> forward;
  for (int f = 0; f <= frames; ++f) forward.push_back(a.pose_at(f / 24.0));
  for (int f = frames; f >= 0; f -= 7)
    for (int i = 0; i < kBoneCount; ++i) EXPECT_EQ(b.pose_at(f / 24.0).offset[i], forward[f].offset[i]) << f;
  EXPECT_EQ(a.tables_hash(), b.tables_hash());
  EXPECT_EQ(a.tables_hash().size(), 16u);
}

// Segment boundaries are continuous: each segment starts where the previous ended.
TEST(Timeline, SegmentsJoinContinuously) {
  const Timeline tl(spec_of({to("sadness", 1.0, 0.8), to("anger", 0.7), hold(0.2), to("joy", 1.0)}));
  for (double boundary : {1.0, 1.7, 1.9})
    for (int b = 0; b < kBoneCount; ++b)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(tl.pose_at(boundary - 1e-9).offset[b][k], tl.pose_at(boundary + 1e-9).offset[b][k], 1e-9);
}

// Driving a group with one function equals driving each member with it.
TEST(Timeline, GroupDrivingEqualsDrivingEachMember) {
  TimingOverrideSpec g;
  g.emotion = "joy";
  g.scope = "group";
  g.name = "3";
  g.t_d = 0.2;
  g.t_s = 0.3;
  AnimationSpec by_group = spec_of({to("joy"), to("neutral")});
  by_group.overrides.push_back(g);
  AnimationSpec by_member = spec_of({to("joy"), to("neutral")});
  for (int b : group_bones(2)) {
    TimingOverrideSpec o = g;
    o.scope = "bone";
    o.name = std::string(kBoneNames[b]);
    by_member.overrides.push_back(o);
  }
  const Timeline a(by_group), m(by_member), plain(spec_of({to("joy"), to("neutral")}));
  for (int i = 0; i <= 200; ++i)
    for (int b = 0; b < kBoneCount; ++b) EXPECT_EQ(a.pose_at(i / 100.0).offset[b], m.pose_at(i / 100.0).offset[b]);
  EXPECT_EQ(a.tables_hash(), m.tables_hash());
  EXPECT_NE(a.tables_hash(), plain.tables_hash());
  // The group moves as one function: at the member's midpoint 0.45 every member is at u/2.
  for (int b : group_bones(2))
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a.pose_at(0.45).offset[b][k], builtin_emotions().find("joy")->coord[b][k].u / 2, 1e-15);
}

TEST(Timeline, SegmentOverrides) {
  SegmentSpec seg = to("joy");
  TimingOverrideSpec o;
  o.scope = "bone";
  o.name = "jaw";
  o.coordinate = "z";
  o.u = -0.1;
  o.t_d = 0.5;
  o.t_s = 0.0;
  seg.overrides.push_back(o);
  const Timeline tl(spec_of({seg, to("neutral")}));
  const int jaw = bone("jaw");
  EXPECT_EQ(tl.pose_at(0.5).offset[jaw].z, 0.0);
  EXPECT_DOUBLE_EQ(tl.pose_at(0.75).offset[jaw].z, -0.05);
  EXPECT_DOUBLE_EQ(tl.pose_at(1.0).offset[jaw].z, -0.1);
  EXPECT_NEAR(tl.pose_at(2.0).offset[jaw].z, 0.0, 1e-17);  // the next segment returns from the reached pose
}

TEST(Timeline, Errors) {
  SegmentSpec seg = to("joy");
  seg.where = {"scene.toml", 20, 1};
  TimingOverrideSpec o;
  o.scope = "bone";
  o.name = "lip.corner.l";
  o.coordinate = "z";
  o.t_d = 0.9;
  o.where = {"scene.toml", 23, 1};
  seg.overrides.push_back(o);
  EXPECT_EQ(error_of([&] { Timeline t(spec_of({seg})); }),
            "scene.toml:23:1: joy.lip.corner.l.z: t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > 0), "
            "got t_d = 0.9 and t_s = 0.15");
  EXPECT_EQ(error_of([&] { Timeline t(spec_of({to("glee")})); }),
            "timeline[0].to: unknown emotion \"glee\"; emotions.toml defines anger, disgust, fear, joy, neutral, "
            "sadness, surprise");
  SegmentSpec h = hold(1.0);
  h.overrides.push_back(o);
  EXPECT_EQ(error_of([&] { Timeline t(spec_of({h})); }),
            "scene.toml:23:1: timeline[0].overrides: a hold segment has no motion to override");
  EXPECT_EQ(error_of([&] { Timeline t(spec_of({to("joy", 0.0)})); }),
            "timeline[0].duration: expected a duration > 0 s, got 0");
  EXPECT_EQ(error_of([&] { Timeline t(spec_of({to("joy", 1.0, -1.0)})); }),
            "timeline[0].alpha: expected alpha >= 0, got -1");
  SegmentSpec au;
  au.target = {{"", "L26", 1.0}};
  EXPECT_NE(error_of([&] { Timeline t(spec_of({au})); }).find("AU26 (Jaw Drop) acts on the midline"),
            std::string::npos);
  AnimationSpec missing = spec_of({to("joy")});
  missing.emotions_table = "/nonexistent/emotions.toml";
  EXPECT_EQ(error_of([&] { Timeline t(missing); }), "/nonexistent/emotions.toml: cannot open the file for reading");
}

// Through the scene parser: the [animation] section's keys reach the timeline.
TEST(Timeline, FromSceneText) {
  const auto scene = parse_scene(R"(
[animation]
fps = 30
[[animation.overrides]]
emotion = "joy"
group = 3
t_d = 0.2
t_s = 0.3
[[animation.timeline]]
to = { joy = 0.5, surprise = 0.5 }
duration = 2
alpha = 0.8
[[animation.timeline]]
kind = "hold"
duration = 0.5
[[animation.timeline]]
action_units = ["R12C"]
duration = 1
)",
                                 "scene.toml", ".");
  const Timeline tl(scene.animation);
  EXPECT_DOUBLE_EQ(tl.fps(), 30);
  EXPECT_DOUBLE_EQ(tl.duration_seconds(), 3.5);
  EXPECT_EQ(tl.segments()[0].to_state, "0.5*joy+0.5*surprise");
  EXPECT_DOUBLE_EQ(tl.segments()[0].alpha, 0.8);
  EXPECT_EQ(tl.segments()[2].to_state, "R12C");
  EXPECT_DOUBLE_EQ(tl.emotions().find("joy")->coord[bone("cheek2.l")][0].t_d, 0.2);
  EXPECT_DOUBLE_EQ(tl.emotions().find("joy")->coord[bone("cheek2.r")][0].t_d, 0.04);  // group 3 only
  EXPECT_EQ(tl.pose_at(3.5).offset[bone("lip.corner.l")].x, 0.0);  // R12 leaves the left side at rest
  EXPECT_DOUBLE_EQ(tl.pose_at(3.5).offset[bone("lip.corner.r")].x, -0.6 * 0.1118);
}

// The scene keys action_units_table / emotions_table replace the built-in tables.
TEST(Timeline, UserTablesReplaceTheBuiltIns) {
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_user_tables_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "aus.toml") << "[AU10]\nname = \"Upper Lip Raiser\"\n"
                                       "\"lip.upper.l\" = [0, 0, 0.05]\n\"lip.upper.r\" = [0, 0, 0.05]\n";
    std::ofstream(dir / "emotions.toml") << "[contempt]\naction_units = [\"R10C\"]\nt_d = 0.1\nt_s = 0.3\n";
  }
  AnimationSpec a = spec_of({to("contempt")});
  a.action_units_table = dir / "aus.toml";
  a.emotions_table = dir / "emotions.toml";
  const Timeline tl(a);
  EXPECT_EQ(tl.action_units().units().size(), 1u);
  EXPECT_EQ(tl.emotions().emotions().size(), 2u);  // contempt + the implicit neutral
  EXPECT_DOUBLE_EQ(tl.pose_at(1.0).offset[bone("lip.upper.r")].z, 0.6 * 0.05);
  EXPECT_EQ(tl.pose_at(1.0).offset[bone("lip.upper.l")].z, 0.0);
  EXPECT_EQ(tl.pose_at(0.1).offset[bone("lip.upper.r")].z, 0.0);  // t_d = 0.1
  EXPECT_DOUBLE_EQ(tl.pose_at(0.7).offset[bone("lip.upper.r")].z, 0.03);  // 1 - t_s = 0.7
  EXPECT_NE(tl.tables_hash(), Timeline(spec_of({to("joy")})).tables_hash());
  // A built-in emotion is not in the user's table.
  AnimationSpec b = a;
  b.timeline = {to("joy")};
  EXPECT_NE(error_of([&] { Timeline t(b); }).find("unknown emotion \"joy\""), std::string::npos);
}

}  // namespace
}  // namespace facefarm::anim
