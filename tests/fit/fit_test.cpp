// The fit against known answers: q̂ parameters recovered exactly without noise, the
// rigid alignment, round trips through synthetic bone and landmark recordings (noise,
// dropped frames, head motion), the segment detection, group fits, and the emotion
// table the fit writes loading back with the same values.
#include <gtest/gtest.h>

#include <sstream>

#include <fmt/format.h>

#include "anim/fit/fit_output.h"
#include "anim/fit/trajectory_fit.h"
#include "anim/model/emotions.h"
#include "anim/model/facs.h"
#include "fit_test_util.h"

namespace facefarm::fit {
namespace {

using test::Params;
using test::Recording;

CoordinateSamples sampled(const anim::TrajectoryParams& p, int n) {
  CoordinateSamples s;
  for (int i = 0; i < n; ++i) {
    s.t.push_back(static_cast<double>(i) / (n - 1));
    s.y.push_back(anim::q_hat(s.t.back(), p));
  }
  return s;
}

TEST(TrajectoryFit, RecoversExactParametersWithoutNoise) {
  for (const anim::TrajectoryParams truth : {anim::TrajectoryParams{0.1, 0.2, 0.08}, {0.0, 0.4, -0.05},
                                             {0.33, 0.0, 0.12}, {0.217, 0.123, 0.031}}) {
    const CoordinateFit f = fit_coordinate(sampled(truth, 31));
    EXPECT_NEAR(f.p.t_d, truth.t_d, 1e-4);
    EXPECT_NEAR(f.p.t_s, truth.t_s, 1e-4);
    EXPECT_NEAR(f.p.u, truth.u, 1e-6);
    EXPECT_LT(f.rmse, 1e-6);
    EXPECT_GT(f.r2, 0.999999);
    EXPECT_TRUE(f.moving);
  }
}

TEST(TrajectoryFit, StaticCoordinateIsFlagged) {
  CoordinateSamples s = sampled({0.1, 0.1, 0.0}, 31);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.001);
  for (double& y : s.y) y += n(rng);
  const CoordinateFit f = fit_coordinate(s);
  EXPECT_FALSE(f.moving);
  EXPECT_LT(std::abs(f.p.u), 0.003);
}

TEST(RigidAlign, RecoversAKnownRotationAndTranslation) {
  // 25 degrees about (1, 2, 3), shifted by (10, -4, 600): the residual is rounding only.
  const auto face = test::neutral_face_mm();
  const Vec3 axis = normalize(Vec3{1, 2, 3});
  const double a = 25 * std::numbers::pi / 180;
  std::vector<Vec3> src, dst;
  for (int i : stable_landmarks()) {
    const Vec3 v = face[i];
    src.push_back(v);
    dst.push_back(v * std::cos(a) + cross(axis, v) * std::sin(a) + axis * dot(axis, v) * (1 - std::cos(a)) +
                  Vec3{10, -4, 600});
  }
  const RigidTransform r = rigid_align(src, dst);
  for (std::size_t i = 0; i < src.size(); ++i) EXPECT_LT(length(r.apply(src[i]) - dst[i]), 1e-9);
  EXPECT_NEAR((r.R[0][0] + r.R[1][1] + r.R[2][2] - 1) / 2, std::cos(a), 1e-12);
}

TEST(FaceFrame, NeutralFaceGivesAxesAndUnits) {
  // The synthetic face is built in the face frame with pupils 63 mm apart at the origin.
  const FaceFrame f = face_frame_from_landmarks(test::neutral_face_mm());
  EXPECT_NEAR(f.ipd, test::kIpdMm, 1e-9);
  EXPECT_NEAR(length(f.origin), 0, 1e-9);
  EXPECT_NEAR(f.x.x, 1, 1e-12);
  EXPECT_NEAR(f.y.y, 1, 1e-12);
  EXPECT_NEAR(f.z.z, 1, 1e-12);
}

struct RoundTripError {
  double td = 0, ts = 0, u_rel = 0;  // worst |Δt_d|, |Δt_s|, |Δu|/|u| over moving coordinates
  int checked = 0;
};

// Compares a fit with the truth on coordinates that move by at least `min_u` face units
// (the cheeks through their derived expected motion, skipped when `skip_cheeks`).
RoundTripError compare(const FitResult& fit, const Params& truth, double min_u, bool skip_cheeks) {
  RoundTripError e;
  for (int b = 0; b < anim::kBoneCount; ++b) {
    if (skip_cheeks && test::is_cheek(b)) continue;
    for (int k = 0; k < 3; ++k) {
      const auto& p = truth[b][k];
      if (std::abs(p.u) < min_u) continue;
      const auto& f = fit.coord[b][k].p;
      e.td = std::max(e.td, std::abs(f.t_d - p.t_d));
      e.ts = std::max(e.ts, std::abs(f.t_s - p.t_s));
      e.u_rel = std::max(e.u_rel, std::abs(f.u - p.u) / std::abs(p.u));
      ++e.checked;
    }
  }
  return e;
}

FitResult fit_bones(const Params& truth, const Recording& r, FitScope scope = FitScope::bone) {
  NormaliseOptions o;
  o.segment = Segment{r.t0(), r.t1(), false};
  const NormalisedTrack n = normalise_bones(test::synthesise_bones(truth, r), o);
  return fit_emotion(segment_samples(n.time_s, n.offsets, r.t0(), r.t1()), scope);
}

TEST(RoundTrip, BonesWithLowNoiseAndDroppedFrames) {
  // 30 fps, 1 s onset, 10 % of frames lost, noise 0.02 mm (IPD 63 mm): every moving
  // coordinate (|u| >= 0.03 face units, ~2 mm: signal/noise >= 95) back within
  // |Δt| < 0.02, |Δu| < 2 %. (Precision scales with noise / |u|: docs/fitting.md.)
  Recording r;
  r.noise_mm = 0.02;
  r.drop = 0.1;
  for (unsigned seed : {1u, 2u, 3u}) {
    r.seed = seed;
    const Params truth = test::random_params(seed);
    const RoundTripError e = compare(fit_bones(truth, r), truth, 0.03, false);
    EXPECT_GT(e.checked, 30);
    EXPECT_LT(e.td, 0.02) << "seed " << seed;
    EXPECT_LT(e.ts, 0.02) << "seed " << seed;
    EXPECT_LT(e.u_rel, 0.02) << "seed " << seed;
  }
}

TEST(RoundTrip, LandmarksWithHeadMotionNoiseAndDroppedFrames) {
  // The same through 68 camera-frame landmarks, the head turning ±8° and swaying ±15 mm;
  // the rigid alignment of the stable points removes it (cheeks are derived: skipped).
  Recording r;
  r.noise_mm = 0.02;
  r.drop = 0.1;
  r.head_deg = 8;
  r.head_mm = 15;
  for (unsigned seed : {4u, 5u}) {
    r.seed = seed;
    Params truth = test::random_params(seed);
    // The stable points do not move with an expression in this recording.
    NormaliseOptions o;
    o.segment = Segment{r.t0(), r.t1(), false};
    const NormalisedTrack n = normalise_landmarks(test::synthesise_landmarks(truth, r), o);
    EXPECT_GT(n.head_rotation_deg, 7.5);
    EXPECT_NEAR(n.ipd, test::kIpdMm, 0.1);
    const FitResult fit = fit_emotion(segment_samples(n.time_s, n.offsets, r.t0(), r.t1()), FitScope::bone);
    const RoundTripError e = compare(fit, truth, 0.03, true);
    EXPECT_GT(e.checked, 25);
    EXPECT_LT(e.td, 0.02) << "seed " << seed;
    EXPECT_LT(e.ts, 0.02) << "seed " << seed;
    EXPECT_LT(e.u_rel, 0.02) << "seed " << seed;
  }
}

TEST(Segment, DetectedAroundTheWholeMovement) {
  // The detected segment holds the whole movement (a little neutral before, a little
  // apex after, which the fit absorbs into t_d and t_s), and the fit in it reproduces
  // the true motion in absolute time: onset t0 + t_d D and saturation t0 + (1 - t_s) D.
  Recording r;
  r.noise_mm = 0.02;
  const Params truth = test::random_params(7);
  double first = 1, last = 0;
  for (const auto& b : truth)
    for (const auto& c : b)
      if (c.u != 0) {
        first = std::min(first, c.t_d);
        last = std::max(last, 1 - c.t_s);
      }
  const NormalisedTrack n = normalise_bones(test::synthesise_bones(truth, r), {});
  EXPECT_TRUE(n.segment.automatic);
  EXPECT_LE(n.segment.t0, r.t0() + first * r.segment_s + 0.5 / r.fps);
  EXPECT_GE(n.segment.t0, r.t0() - 0.2);
  EXPECT_GE(n.segment.t1, r.t0() + last * r.segment_s - 0.5 / r.fps);
  EXPECT_LE(n.segment.t1, r.t1() + 0.2);
  const double D = n.segment.t1 - n.segment.t0;
  const FitResult fit = fit_emotion(segment_samples(n.time_s, n.offsets, n.segment.t0, n.segment.t1), FitScope::bone);
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const auto& p = truth[b][k];
      if (std::abs(p.u) < 0.03) continue;
      const auto& f = fit.coord[b][k].p;
      EXPECT_NEAR(n.segment.t0 + f.t_d * D, r.t0() + p.t_d * r.segment_s, 0.03) << anim::kBoneNames[b] << k;
      EXPECT_NEAR(n.segment.t0 + (1 - f.t_s) * D, r.t0() + (1 - p.t_s) * r.segment_s, 0.03);
      EXPECT_NEAR(f.u, p.u, 0.02 * std::abs(p.u));
    }
}

TEST(GroupFit, ExactWhenTheGroupSharesTimingAndNeverBetterThanPerBone) {
  // Truth with one (t_d, t_s) per Fig. 5 group: the group fit recovers it and matches
  // the per-bone RMSE; on free timing it is worse, and the report says by how much.
  Params grouped = test::random_params(11);
  for (int g = 0; g < anim::kGroupCount; ++g) {
    const auto bones = anim::group_bones(g);
    for (int b : bones)
      for (auto& c : grouped[b]) {
        c.t_d = 0.05 + 0.03 * g;
        c.t_s = 0.3 - 0.02 * g;
      }
  }
  Recording r;
  r.noise_mm = 0.05;
  const FitResult exact = fit_bones(grouped, r, FitScope::group);
  const RoundTripError e = compare(exact, grouped, 0.03, false);
  EXPECT_LT(e.td, 0.01);
  EXPECT_LT(e.ts, 0.01);
  EXPECT_LT(exact.rmse, exact.rmse_per_bone * 1.05);
  const FitResult free = fit_bones(test::random_params(11), r, FitScope::group);
  EXPECT_GT(free.rmse, 3 * free.rmse_per_bone);
  EXPECT_GE(free.rmse, free.rmse_per_bone);
}

TEST(RoundTrip, ToleranceDegradesGracefullyWithNoise) {
  // The table of docs/fitting.md: errors over 4 recordings per noise level (30 fps, 1 s
  // onset, 10 % dropped frames, coordinates with |u| >= 0.03 face units), median and worst.
  struct Row {
    double mm, td_med, td_max, ts_med, ts_max, u_med, u_max;
  };
  std::vector<Row> rows;
  for (double mm : {0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    std::vector<double> td, ts, du;
    for (unsigned seed = 20; seed < 24; ++seed) {
      Recording r;
      r.noise_mm = mm;
      r.drop = 0.1;
      r.seed = seed;
      const Params truth = test::random_params(seed);
      const FitResult fit = fit_bones(truth, r);
      for (int b = 0; b < anim::kBoneCount; ++b)
        for (int k = 0; k < 3; ++k) {
          const auto& p = truth[b][k];
          if (std::abs(p.u) < 0.03) continue;
          td.push_back(std::abs(fit.coord[b][k].p.t_d - p.t_d));
          ts.push_back(std::abs(fit.coord[b][k].p.t_s - p.t_s));
          du.push_back(std::abs(fit.coord[b][k].p.u - p.u) / std::abs(p.u));
        }
    }
    auto med = [](std::vector<double> v) { std::sort(v.begin(), v.end()); return v[v.size() / 2]; };
    auto max = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
    rows.push_back({mm, med(td), max(td), med(ts), max(ts), med(du), max(du)});
    std::printf("| %.2f mm | %.4f | %.4f / %.4f | %.4f / %.4f | %.2f / %.2f %% |\n", mm, mm / test::kIpdMm,
                rows.back().td_med, rows.back().td_max, rows.back().ts_med, rows.back().ts_max,
                100 * rows.back().u_med, 100 * rows.back().u_max);
  }
  // Graceful: the median error grows with the noise, roughly in proportion, no jumps.
  EXPECT_LT(rows[0].td_max, 0.02);
  EXPECT_LT(rows[0].u_max, 0.02);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_GT(rows[i].td_med + rows[i].ts_med, 0.8 * (rows[i - 1].td_med + rows[i - 1].ts_med));
    EXPECT_LT(rows[i].td_med, 0.6 * rows[i].mm + 0.01) << rows[i].mm << " mm";
  }
}

TEST(EmotionTableOutput, LoadsBackWithTheFittedValues) {
  Recording r;
  r.noise_mm = 0.05;
  const Params truth = test::random_params(31);
  NormaliseOptions o;
  o.segment = Segment{r.t0(), r.t1(), false};
  const NormalisedTrack n = normalise_bones(test::synthesise_bones(truth, r), o);
  const FitResult fit = fit_emotion(segment_samples(n.time_s, n.offsets, r.t0(), r.t1()), FitScope::bone);
  std::ostringstream text;
  write_emotion_table(text, "smile", fit, n, {"rec.csv", "bones", 0, {}});
  const auto table = anim::EmotionTable::parse(text.str(), "fit.toml", anim::ActionUnitTable::builtin());
  const anim::Emotion* e = table.find("smile");
  ASSERT_NE(e, nullptr);
  ASSERT_NE(table.find("neutral"), nullptr);
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const CoordinateFit& c = fit.coord[b][k];
      const auto& got = e->coord[b][k];
      EXPECT_NEAR(got.u, c.p.u, 1e-6 * std::max(1.0, std::abs(c.p.u)));
      EXPECT_NEAR(got.t_d, c.moving ? c.p.t_d : fit.default_t_d, 1e-5);
      EXPECT_NEAR(got.t_s, c.moving ? c.p.t_s : fit.default_t_s, 1e-5);
    }
}

}  // namespace
}  // namespace facefarm::fit
