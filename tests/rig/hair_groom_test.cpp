// Brows and lashes (anim/head/hair_groom): the roots stay on the deformed skin in every
// frame of a posed sequence, the strands follow the brow and lid bones, and the groom
// is a pure function of the face and [hair].
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "anim/core/geometry.h"
#include "anim/head/hair_groom.h"
#include "anim/model/bones.h"
#include "anim/rig/face_model.h"
#include "anim/rig/face_pipeline.h"
#include "anim/rig/lid_slide.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

fa::FaceSpec hairy(fa::FaceSpec spec) {
  spec.hair.enabled = true;
  return spec;
}

Vec3 point(const std::vector<float>& p, std::size_t i) { return {p[i], p[i + 1], p[i + 2]}; }

// Distance from p to the nearest skin triangle (brute force over triangles near p).
double distance_to_skin(const fa::FrameMesh& skin, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
    const Vec3 a = point(skin.positions, 3 * skin.triangles[3 * t]), b = point(skin.positions, 3 * skin.triangles[3 * t + 1]),
               c = point(skin.positions, 3 * skin.triangles[3 * t + 2]);
    if (length(a - p) > 0.01) continue;  // triangles are < 1 cm across
    best = std::min(best, facefarm::point_triangle_distance(p, a, b, c));
  }
  return best;
}

// A sequence of poses as the face units of the brow (AU1/2 up, AU4 down), lid and jaw bones.
std::vector<fa::BonePose> posed_sequence() {
  std::vector<fa::BonePose> poses;
  for (double k : {0.0, 0.5, 1.0, -0.6, 0.3}) {
    fa::BonePose pose;
    for (const char* b : {"brow.inner.l", "brow.inner.r", "brow.outer.l", "brow.outer.r"})
      pose.offset[*fa::bone_index(b)] = {0.0, -0.02 * k, 0.12 * k};
    for (const char* b : {"upperlid.l", "upperlid.r"}) pose.offset[*fa::bone_index(b)] = {0, 0, -0.05 * std::fabs(k)};
    pose.offset[*fa::bone_index("jaw")] = {0, 0, -0.2 * std::fabs(k)};
    poses.push_back(pose);
  }
  return poses;
}

void expect_roots_on_skin(fa::FacePipeline& face) {
  for (const fa::BonePose& pose : posed_sequence()) {
    const fa::FrameGeometry g = face.geometry_for_pose(pose);
    ASSERT_FALSE(g.curves.empty());
    double worst = 0;
    std::size_t n = 0;
    for (const fa::CurveSet& set : g.curves)
      for (std::size_t s = 0; s < set.strand_count(); ++s, ++n) worst = std::max(worst, distance_to_skin(g.meshes[0], point(set.points, 16 * s)));
    EXPECT_LT(worst, 1e-4) << n << " roots, worst " << worst * 1e3 << " mm off the skin";
  }
}

TEST(HairGroom, RootsStayOnTheDeformedSkinBuiltinHead) {
  fa::FacePipeline face(hairy(facefarm::test::builtin_face_spec(1)), {});
  expect_roots_on_skin(face);
}

TEST(HairGroom, RootsStayOnTheDeformedSkinIctHead) {
  FACEFARM_REQUIRE_ICT();
  fa::FacePipeline face(hairy(facefarm::test::ict_face_spec(1)), {});
  expect_roots_on_skin(face);
}

// Distance from p to a polyline.
double distance_to_polyline(const std::vector<Vec3>& line, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Vec3 e = line[i] - line[i - 1];
    const double t = std::clamp(dot(p - line[i - 1], e) / std::max(dot(e, e), 1e-30), 0.0, 1.0);
    best = std::min(best, length(line[i - 1] + e * t - p));
  }
  return best;
}

// The ICT head names no lid margins: they are derived from the rest skin (the rim of each
// eye's aperture) and the lashes grow from them, upper and lower on both eyes, rooted on
// the lid edge, on the skin at the apexes, and never through the eyeball.
TEST(HairGroom, IctHeadGrowsLashesFromItsDerivedLidMargins) {
  FACEFARM_REQUIRE_ICT();
  const fa::FaceSpec spec = hairy(facefarm::test::ict_face_spec(1));
  fa::FacePipeline face(spec, {});
  const fa::FrameGeometry rest = face.geometry_for_pose({});
  ASSERT_EQ(rest.curves.size(), 2u) << "brows and lashes";
  ASSERT_EQ(rest.curves[1].name, "eyelashes");
  // Lashes in the groom's order: left upper, left lower, right upper, right lower.
  const int upper_n = spec.hair.lash_count, lower_n = static_cast<int>(std::lround(0.4 * upper_n));
  ASSERT_EQ(rest.curves[1].strand_count(), static_cast<std::size_t>(2 * (upper_n + lower_n)));
  const fa::FaceModel& model = face.model();
  std::size_t strand = 0;
  for (bool left : {true, false}) {
    const fa::LidMargins m = fa::lid_margins(model, rest.meshes[0], spec.position, left);
    ASSERT_GE(m.upper.size(), 8u);
    ASSERT_GE(m.lower.size(), 8u);
    const Vec3 eye = (left ? model.eye_centre_l : model.eye_centre_r) + spec.position;
    const double radius = fa::globe_radius(model, left ? model.eye_centre_l : model.eye_centre_r);
    // The aperture: canthi 25-35 mm apart (adult palpebral fissure), the lids 7-14 mm apart at the middle.
    const double fissure = length(m.upper.back() - m.upper.front());
    EXPECT_GT(fissure, 0.022);
    EXPECT_LT(fissure, 0.036);
    const double opening = m.upper[m.upper.size() / 2].z - m.lower[m.lower.size() / 2].z;
    EXPECT_GT(opening, 0.006) << "lid opening " << opening * 1e3 << " mm";
    EXPECT_LT(opening, 0.015) << "lid opening " << opening * 1e3 << " mm";
    for (int lid = 0; lid < 2; ++lid) {
      const std::vector<Vec3>& margin = lid == 0 ? m.upper : m.lower;
      double worst_margin = 0, deepest = std::numeric_limits<double>::infinity();
      for (int i = 0; i < (lid == 0 ? upper_n : lower_n); ++i, ++strand) {
        const auto& pts = rest.curves[1].points;
        worst_margin = std::max(worst_margin, distance_to_polyline(margin, point(pts, 16 * strand)));
        // The Bézier sampled densely: every point outside the globe.
        for (int k = 0; k <= 32; ++k) {
          const double t = k / 32.0, u = 1 - t;
          const Vec3 p = point(pts, 16 * strand) * (u * u * u) + point(pts, 16 * strand + 4) * (3 * u * u * t) +
                         point(pts, 16 * strand + 8) * (3 * u * t * t) + point(pts, 16 * strand + 12) * (t * t * t);
          deepest = std::min(deepest, length(p - eye) - radius);
        }
      }
      EXPECT_LT(worst_margin, 0.0015) << (left ? "left " : "right ") << (lid == 0 ? "upper" : "lower")
                                      << ": a root " << worst_margin * 1e3 << " mm from the lid margin";
      EXPECT_GT(deepest, 0.0) << (left ? "left " : "right ") << (lid == 0 ? "upper" : "lower")
                              << ": a lash " << -deepest * 1e3 << " mm inside the eyeball";
    }
  }
  // Roots on the deformed skin at apexes that move the lids most.
  for (const char* emotion : {"surprise", "joy", "anger"}) {
    const fa::FrameGeometry g = face.geometry_for_pose(facefarm::test::apex_pose(emotion, 1.0));
    double worst = 0;
    for (std::size_t s = 0; s < g.curves[1].strand_count(); ++s)
      worst = std::max(worst, distance_to_skin(g.meshes[0], point(g.curves[1].points, 16 * s)));
    EXPECT_LT(worst, 1e-4) << emotion << ": a lash root " << worst * 1e3 << " mm off the skin";
  }
}

// Raising the brow bones lifts the brow roots (by a good part of the bone's own motion)
// and turns the strands with the skin: the root-to-tip vectors keep their length.
TEST(HairGroom, BrowsFollowTheBrowBonesAndLashesTheLids) {
  fa::FacePipeline face(hairy(facefarm::test::builtin_face_spec(1)), {});
  const auto poses = posed_sequence();
  const fa::FrameGeometry rest = face.geometry_for_pose(poses[0]), up = face.geometry_for_pose(poses[2]);
  ASSERT_EQ(rest.curves.size(), 2u);
  ASSERT_EQ(rest.curves[0].name, "eyebrows");
  const auto& a = rest.curves[0].points;
  const auto& b = up.curves[0].points;
  double rise = 0, stretch = 0;
  const std::size_t n = rest.curves[0].strand_count();
  for (std::size_t s = 0; s < n; ++s) {
    rise += (b[16 * s + 2] - a[16 * s + 2]) / n;
    const double la = length(point(a, 16 * s + 12) - point(a, 16 * s)), lb = length(point(b, 16 * s + 12) - point(b, 16 * s));
    stretch = std::max(stretch, std::fabs(lb / la - 1));
  }
  const double bone_rise = 0.12 * face.model().reference_length_m;
  EXPECT_GT(rise, 0.3 * bone_rise) << "brow roots rose " << rise * 1e3 << " mm, bones " << bone_rise * 1e3 << " mm";
  EXPECT_LT(stretch, 0.25);
  // Upper lashes come down with the upper lid.
  const auto& la = rest.curves[1].points;
  const auto& lb = up.curves[1].points;
  double drop = 0;
  for (std::size_t s = 0; s < rest.curves[1].strand_count(); ++s) drop += la[16 * s + 2] - lb[16 * s + 2];
  EXPECT_GT(drop, 0) << "lash roots did not follow the lids";
}

TEST(HairGroom, CountsFollowTheKeysAndTheGroomIsDeterministic) {
  fa::FaceSpec spec = hairy(facefarm::test::builtin_face_spec(1));
  fa::FacePipeline a(spec, {}), b(spec, {});
  const auto ga = a.geometry_for_pose({}), gb = b.geometry_for_pose({});
  ASSERT_EQ(ga.curves.size(), 2u);
  EXPECT_EQ(ga.curves[0].points, gb.curves[0].points);
  EXPECT_EQ(ga.curves[1].points, gb.curves[1].points);
  // Lashes: lash_count upper + 40 % lower, both eyes.
  EXPECT_EQ(ga.curves[1].strand_count(), 2u * (160 + 64));
  const std::size_t brows = ga.curves[0].strand_count();
  spec.hair.brow_density_per_cm2 *= 2;
  spec.hair.lashes = false;
  fa::FacePipeline c(spec, {});
  const auto gc = c.geometry_for_pose({});
  ASSERT_EQ(gc.curves.size(), 1u);
  EXPECT_NEAR(static_cast<double>(gc.curves[0].strand_count()) / brows, 2.0, 0.02);
  // A brow band is a few cm²: hundreds of hairs per brow at the default density.
  EXPECT_GT(brows, 2u * 150);
  EXPECT_LT(brows, 2u * 600);
  // Radii: the root diameter is brow_thickness_mm (±15 % jitter).
  EXPECT_NEAR(ga.curves[0].points[3] * 2e3, spec.hair.brow_thickness_mm, 0.16 * spec.hair.brow_thickness_mm);
}

TEST(HairGroom, OffGrowsNothing) {
  fa::FacePipeline face(facefarm::test::builtin_face_spec(1), {});
  EXPECT_TRUE(face.geometry_for_pose({}).curves.empty());
}

}  // namespace
