// Short scalp hair (hair.scalp, anim/head/scalp_groom): roots on the deformed skin in
// every frame, none below the hairline (forehead, face and ears bare), no control point
// inside the skin, the density the key asks for, and nothing changed when it is off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "anim/core/geometry.h"
#include "anim/core/constants.h"
#include "anim/core/hash.h"
#include "anim/head/hair_groom.h"
#include "anim/head/hair_strand.h"
#include "anim/head/scalp_groom.h"
#include "anim/model/bones.h"
#include "anim/rig/face_model.h"
#include "anim/rig/face_pipeline.h"
#include "tests/rig/rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

fa::FaceSpec scalped(fa::FaceSpec spec) {
  spec.hair.enabled = true;
  spec.hair.scalp = true;
  return spec;
}

Vec3 point(const std::vector<float>& p, std::size_t i) { return {p[i], p[i + 1], p[i + 2]}; }

const fa::CurveSet& scalp_set(const fa::FrameGeometry& g) {
  for (const fa::CurveSet& c : g.curves)
    if (c.part == fa::SurfacePart::ScalpHair) return c;
  ADD_FAILURE() << "no scalp hair";
  return g.curves.at(0);
}

// Signed distance from p to the skin (brute force over skin triangles within 2 cm): the
// nearest point's offset along that triangle's outward face normal.
double signed_distance_to_skin(const fa::FrameMesh& skin, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity(), sign = 1;
  for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
    if (skin.parts[t] != fa::SurfacePart::Skin) continue;
    const Vec3 a = point(skin.positions, 3 * skin.triangles[3 * t]), b = point(skin.positions, 3 * skin.triangles[3 * t + 1]),
               c = point(skin.positions, 3 * skin.triangles[3 * t + 2]);
    if (length(a - p) > 0.02) continue;
    const Vec3 w = facefarm::closest_point_barycentric(p, a, b, c);
    const Vec3 q = a * w.x + b * w.y + c * w.z;
    const double d = length(p - q);
    if (d < best) best = d, sign = dot(p - q, cross(b - a, c - a)) >= 0 ? 1 : -1;
  }
  return sign * best;
}

// Poses that move the scalp's neighbours: brows up and down (the forehead under the
// front hairline), the jaw open (the sideburns).
std::vector<fa::BonePose> posed_sequence() {
  std::vector<fa::BonePose> poses;
  for (double k : {0.0, 1.0, -0.6}) {
    fa::BonePose pose;
    for (const char* b : {"brow.inner.l", "brow.inner.r", "brow.outer.l", "brow.outer.r"})
      pose.offset[*fa::bone_index(b)] = {0.0, -0.02 * k, 0.12 * k};
    pose.offset[*fa::bone_index("jaw")] = {0, 0, -0.2 * std::fabs(k)};
    poses.push_back(pose);
  }
  return poses;
}

// Every 40th root within 0.1 mm of the deformed skin, every control point at least its
// radius outside it, in every pose.
void expect_on_and_outside_the_skin(fa::FacePipeline& face, const char* head) {
  for (const fa::BonePose& pose : posed_sequence()) {
    const fa::FrameGeometry g = face.geometry_for_pose(pose);
    const fa::CurveSet& set = scalp_set(g);
    ASSERT_GT(set.strand_count(), 10000u);
    double worst_root = 0, worst_clearance = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < set.strand_count(); s += 40) {
      worst_root = std::max(worst_root, std::fabs(signed_distance_to_skin(g.meshes[0], point(set.points, 16 * s))));
      for (int k = 1; k < 4; ++k) {
        const double clearance = signed_distance_to_skin(g.meshes[0], point(set.points, 16 * s + 4 * k)) -
                                 set.points[16 * s + 4 * k + 3];
        worst_clearance = std::min(worst_clearance, clearance);
      }
    }
    std::printf("%s: worst root %.4f mm off the skin, least control-point clearance %.3f mm over its radius\n", head,
                worst_root * 1e3, worst_clearance * 1e3);
    EXPECT_LT(worst_root, 1e-4) << head;
    EXPECT_GE(worst_clearance, 0.0) << head;
  }
}

// No root on the face, the forehead below the hairline or the ears, by measures taken
// from the head itself: the brows' landmarks, the eyes, and the auricle as the skin
// standing out beyond the skull's side.
void expect_bare_face_and_ears(fa::FacePipeline& face, const char* head) {
  const fa::FrameGeometry g = face.geometry_for_pose({});
  const fa::CurveSet& set = scalp_set(g);
  const fa::FaceModel& m = face.model();
  auto lm = [&](const char* n) { return m.landmarks[static_cast<std::size_t>(*fa::bone_index(n))]; };
  const Vec3 brows[] = {lm("brow.inner.l"), lm("brow.inner.r"), lm("brow.outer.l"), lm("brow.outer.r")};
  const double brow_z = 0.5 * (brows[0].z + brows[1].z), eye_y = 0.5 * (m.eye_centre_l.y + m.eye_centre_r.y);
  // Auricle: skin vertices behind the eyes between the mouth and a little over the brows
  // more lateral than any skin 25 mm above the brows (the skull's side over the ear).
  const fa::FrameMesh& skin = g.meshes[0];
  double skull_half_width = 0;
  for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
    const Vec3 p = point(skin.positions, 3 * v);
    if (p.z > brow_z + 0.025 && p.z < brow_z + 0.035) skull_half_width = std::max(skull_half_width, std::fabs(p.x));
  }
  // The built-in head's auricles are their own mesh ("ears"): all of it.
  std::vector<Vec3> auricle;
  for (const fa::FrameMesh& mesh : g.meshes)
    if (mesh.name == "ears")
      for (std::size_t v = 0; v < mesh.vertex_count(); ++v) auricle.push_back(point(mesh.positions, 3 * v));
  const bool named_ears = !auricle.empty();
  for (std::size_t v = 0; v < skin.vertex_count() && !named_ears; ++v) {
    const Vec3 p = point(skin.positions, 3 * v);
    if (p.y > eye_y + 0.035 && p.z > lm("lip.corner.l").z && p.z < brow_z + 0.01 && std::fabs(p.x) > skull_half_width + 0.004)
      auricle.push_back(p);
  }
  ASSERT_GT(auricle.size(), 20u) << head;
  double nearest_brow = 1, nearest_ear = 1, lowest_front = 1;
  std::size_t on_face = 0;
  for (std::size_t s = 0; s < set.strand_count(); ++s) {
    const Vec3 r = point(set.points, 16 * s);
    for (const Vec3& b : brows) nearest_brow = std::min(nearest_brow, length(r - b));
    if (s % 4 == 0)
      for (const Vec3& a : auricle) nearest_ear = std::min(nearest_ear, length(r - a));
    // The face: in front of the ears' front and below 3 cm over the brows.
    if (r.y < eye_y + 0.03 && r.z < brow_z + 0.03 && on_face++ < 5)
      std::printf("  on the face: root at (%.1f, %.1f, %.1f) mm (the face: y < %.1f, z < %.1f mm)\n", r.x * 1e3,
                  r.y * 1e3, r.z * 1e3, (eye_y + 0.03) * 1e3, (brow_z + 0.03) * 1e3);
    if (std::fabs(r.x) < 0.02 && r.y < eye_y + 0.03) lowest_front = std::min(lowest_front, r.z - brow_z);
  }
  std::printf("%s: %zu scalp strands; nearest brow landmark %.1f mm, nearest auricle skin %.1f mm (%zu points), "
              "front hairline %.1f mm over the brows, %zu roots on the face\n",
              head, set.strand_count(), nearest_brow * 1e3, nearest_ear * 1e3, auricle.size(), lowest_front * 1e3, on_face);
  EXPECT_GT(nearest_brow, 0.015) << head;
  EXPECT_GT(nearest_ear, 0.004) << head;
  EXPECT_EQ(on_face, 0u) << head;
  EXPECT_GT(lowest_front, 0.035) << head;
  EXPECT_LT(lowest_front, 0.06) << head;  // a forehead, not a tonsure
}

TEST(ScalpHair, RootsOnTheDeformedSkinAndStrandsOutsideItBuiltinHead) {
  fa::FacePipeline face(scalped(facefarm::test::builtin_face_spec(1)), {});
  expect_on_and_outside_the_skin(face, "built-in");
}

TEST(ScalpHair, RootsOnTheDeformedSkinAndStrandsOutsideItIctHead) {
  FACEFARM_REQUIRE_ICT();
  fa::FacePipeline face(scalped(facefarm::test::ict_face_spec(1)), {});
  expect_on_and_outside_the_skin(face, "ICT");
}

TEST(ScalpHair, NoRootOnTheFaceForeheadOrEarsBuiltinHead) {
  fa::FacePipeline face(scalped(facefarm::test::builtin_face_spec(1)), {});
  expect_bare_face_and_ears(face, "built-in");
}

TEST(ScalpHair, NoRootOnTheFaceForeheadOrEarsIctHead) {
  FACEFARM_REQUIRE_ICT();
  fa::FacePipeline face(scalped(facefarm::test::ict_face_spec(1)), {});
  expect_bare_face_and_ears(face, "ICT");
}

// Roots per cm² in 12 mm discs on the crown, the back and the side over an ear, against
// the skin area inside each ball (by sub-triangles): within 10 % of the key.
TEST(ScalpHair, DensityIsTheRequestedOne) {
  for (double density : {40.0, 120.0}) {
    fa::FaceSpec spec = scalped(facefarm::test::builtin_face_spec(1));
    spec.hair.scalp_density_per_cm2 = density;
    fa::FacePipeline face(spec, {});
    const fa::FrameGeometry g = face.geometry_for_pose({});
    const fa::CurveSet& set = scalp_set(g);
    const fa::FrameMesh& skin = g.meshes[0];
    Vec3 crown{0, 0, -1}, back{0, -1, 0}, side{-1, 0, 0};
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
      if (skin.positions[3 * v + 2] > crown.z) crown = point(skin.positions, 3 * v);
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
      const Vec3 p = point(skin.positions, 3 * v);
      if (std::fabs(p.x) < 0.003 && p.z > crown.z - 0.09 && p.z < crown.z - 0.07 && p.y > back.y) back = p;
      if (std::fabs(p.y - crown.y) < 0.003 && p.z > crown.z - 0.06 && p.z < crown.z - 0.05 && p.x > side.x) side = p;
    }
    for (const Vec3& c : {crown, back, side}) {
      const double r = 0.012;
      double area_cm2 = 0;
      for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
        const Vec3 a = point(skin.positions, 3 * skin.triangles[3 * t]), b = point(skin.positions, 3 * skin.triangles[3 * t + 1]),
                   d = point(skin.positions, 3 * skin.triangles[3 * t + 2]);
        if (length(a - c) > r + 0.02) continue;
        // The triangle's area inside the ball, by its 64 sub-triangles' centres.
        const int n = 8;
        const double sub = 0.5 * length(cross(b - a, d - a)) * 1e4 / (n * n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; i + j < n; ++j) {
            const Vec3 up = a + (b - a) * ((i + 1.0 / 3) / n) + (d - a) * ((j + 1.0 / 3) / n);
            area_cm2 += sub * (length(up - c) < r);
            if (i + j + 1 < n) {
              const Vec3 down = a + (b - a) * ((i + 2.0 / 3) / n) + (d - a) * ((j + 2.0 / 3) / n);
              area_cm2 += sub * (length(down - c) < r);
            }
          }
      }
      std::size_t roots = 0;
      for (std::size_t s = 0; s < set.strand_count(); ++s) roots += length(point(set.points, 16 * s) - c) < r;
      const double measured = roots / area_cm2;
      std::printf("density %.0f: %zu roots on %.2f cm² at (%.0f, %.0f, %.0f) mm: %.1f per cm²\n", density, roots, area_cm2,
                  c.x * 1e3, c.y * 1e3, c.z * 1e3, measured);
      EXPECT_NEAR(measured, density, 0.1 * density);
    }
  }
}

// Off (the default) grows no scalp hair and leaves every other strand and the skin's
// albedo exactly as they were, whatever the scalp keys say.
TEST(ScalpHair, OffChangesNothing) {
  const fa::FaceSpec brows_only = [] {
    fa::FaceSpec s = facefarm::test::builtin_face_spec(1);
    s.hair.enabled = true;
    return s;
  }();
  fa::FaceSpec keyed = brows_only;
  keyed.hair.scalp_density_per_cm2 = 200;
  keyed.hair.scalp_length_mm = 40;
  keyed.hair.scalp_thickness_mm = 0.3;
  fa::FacePipeline a(brows_only, {}), b(keyed, {});
  const fa::FrameGeometry ga = a.geometry_for_pose({}), gb = b.geometry_for_pose({});
  ASSERT_EQ(ga.curves.size(), 2u);
  ASSERT_EQ(gb.curves.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(ga.curves[i].points, gb.curves[i].points);
  EXPECT_EQ(ga.meshes[0].albedo_scale, gb.meshes[0].albedo_scale);
  // On: the brows and lashes are the same strands, the scalp a third set and darker skin.
  fa::FacePipeline c(scalped(brows_only), {});
  const fa::FrameGeometry gc = c.geometry_for_pose({});
  ASSERT_EQ(gc.curves.size(), 3u);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(ga.curves[i].points, gc.curves[i].points);
  ASSERT_EQ(gc.meshes[0].albedo_scale.size(), ga.meshes[0].albedo_scale.size());
  std::size_t darker = 0;
  for (std::size_t i = 0; i < ga.meshes[0].albedo_scale.size(); ++i)
    darker += gc.meshes[0].albedo_scale[i] < 0.5f * ga.meshes[0].albedo_scale[i];
  EXPECT_GT(darker, ga.meshes[0].albedo_scale.size() / 10);  // the scalp is a good part of the skin
}

// The grooms' bits: FNV-1a of every curve point of each set against the values of the
// commit named below (brows and lashes: the shared skin locator must not move a single
// strand; the scalp's value moves with each intended change of its groom).
std::uint64_t curve_hash(const fa::CurveSet& c) {
  return facefarm::fnv1a64({reinterpret_cast<const char*>(c.points.data()), c.points.size() * sizeof(float)});
}
// Expected: brows and lashes as the old per-groom locators grow them on the same head
// (checked on main 5264af9, the upper-lid change's head, before the shared locator was
// merged: the same values; on f49ab7b's head they were 3d88f31a7ac6ff22 / b0e7ad18d6b672a6);
// the scalp as grown with the hairline ramp, wobble, clumps, the fringe kept off the
// temples and the wobble faded out at the back midline (its f49ab7b values
// 66547d257a3797fe / 59ba11c2047c6b11 held through the locator's change). The built-in
// lashes moved with the lid-edge rows at the eye corners (docs/expressions/eye_corners.md;
// before: bb6b1db6e8ee89b4); its brows and scalp did not.
void expect_groom_hashes(const fa::FaceSpec& spec, const char* head, const char* brows, const char* lashes,
                         const char* scalp) {
  fa::FacePipeline face(scalped(spec), {});
  const fa::FrameGeometry g = face.geometry_for_pose({});
  ASSERT_EQ(g.curves.size(), 3u);
  const char* expected[] = {brows, lashes, scalp};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string hash = facefarm::hex64(curve_hash(g.curves[i]));
    std::printf("%s %s: %zu strands, hash %s\n", head, g.curves[i].name.c_str(), g.curves[i].strand_count(), hash.c_str());
    EXPECT_EQ(hash, expected[i]) << head << " " << g.curves[i].name;
  }
}
TEST(ScalpHair, GroomBitsArePinnedBuiltinHead) {
  expect_groom_hashes(facefarm::test::builtin_face_spec(1), "built-in", "f5b970b9e8cb98f5", "0303c33406c0541f",
                      "e8c02a78559195ee");
}
TEST(ScalpHair, GroomBitsArePinnedIctHead) {
  FACEFARM_REQUIRE_ICT();
  expect_groom_hashes(facefarm::test::ict_face_spec(1), "ICT", "5ca112b4b21fe130", "0b379bdc59eaa081",
                      "23c25a60badb7b18");
}

// The one skin locator every groom uses (hair::SkinGrid) answers as a linear scan over all
// skin triangles in index order does (the brows' and lashes' locator before it): the
// same triangle and the same barycentric bits, for points on, near, 3 cm and 30 cm off the
// skin (far points visit only the occupied part of each ring: milliseconds, not minutes).
TEST(ScalpHair, SkinGridIsTheLinearScan) {
  fa::FacePipeline face(facefarm::test::builtin_face_spec(1), {});
  const fa::FrameGeometry g = face.geometry_for_pose({});
  const fa::FrameMesh& skin = g.meshes[0];
  const fa::hair::SkinGrid grid(skin);
  fa::hair::Jitter jitter{7};
  std::size_t checked = 0, same = 0;
  for (std::size_t v = 0; v < skin.vertex_count(); v += skin.vertex_count() / 300) {
    const double reach = checked % 4 == 0 ? 0.002 : checked % 4 == 1 ? 0.012 : checked % 4 == 2 ? 0.03 : 0.3;
    const Vec3 q = point(skin.positions, 3 * v) +
                   Vec3{jitter.in(-reach, reach), jitter.in(-reach, reach), jitter.in(-reach, reach)};
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t tri = 0;
    Vec3 weights;
    for (std::uint32_t t = 0; t < skin.triangle_count(); ++t) {
      if (skin.parts[t] != fa::SurfacePart::Skin) continue;
      const Vec3 a = point(skin.positions, 3 * skin.triangles[3 * t]), b = point(skin.positions, 3 * skin.triangles[3 * t + 1]),
                 c = point(skin.positions, 3 * skin.triangles[3 * t + 2]);
      const Vec3 w = facefarm::closest_point_barycentric(q, a, b, c);
      const double d = length(a * w.x + b * w.y + c * w.z - q);
      if (d < best) best = d, tri = t, weights = w;
    }
    const fa::hair::SkinPoint found = grid.nearest(q);
    ++checked;
    same += found.triangle == tri && found.weights.x == weights.x && found.weights.y == weights.y &&
            found.weights.z == weights.z && found.distance == best;
  }
  std::printf("%zu of %zu nearest skin points the linear scan's\n", same, checked);
  EXPECT_GT(checked, 250u);
  EXPECT_EQ(same, checked);
  // A mesh without skin triangles: no point, an infinite distance (callers keep their own).
  fa::FrameMesh bare = skin;
  std::fill(bare.parts.begin(), bare.parts.end(), fa::SurfacePart::Teeth);
  EXPECT_TRUE(std::isinf(fa::hair::SkinGrid(bare).nearest(Vec3{0, 0, 0}).distance));
}

// The front hairline is no helmet edge. Over the forehead (8 columns of 8 mm across the
// middle), roots and skin area in 1 mm height bands at 200 strands/cm²: each column's
// hairline height is where the missing roots would have been (the band's deficit against
// the column's full density, integrated upward, unclipped so noise cancels), the density in the bands 2–3 mm below and above it shows
// the ramp (a step gives 0 and 1), and the heights wander ≥ 2 mm about the forehead's
// smooth rise (before: 0.26 / 0.96 of the key, see docs/hair.md).
TEST(ScalpHair, FrontHairlineRampsAndWanders) {
  fa::FaceSpec spec = scalped(facefarm::test::builtin_face_spec(1));
  const double key = 200;
  spec.hair.scalp_density_per_cm2 = key;
  fa::FacePipeline face(spec, {});
  const fa::FrameGeometry g = face.geometry_for_pose({});
  const fa::CurveSet& set = scalp_set(g);
  const fa::FrameMesh& skin = g.meshes[0];
  const fa::FaceModel& m = face.model();
  auto lm = [&](const char* n) { return m.landmarks[static_cast<std::size_t>(*fa::bone_index(n))]; };
  const double brow_z = 0.5 * (lm("brow.inner.l").z + lm("brow.inner.r").z);
  const double eye_y = 0.5 * (m.eye_centre_l.y + m.eye_centre_r.y);
  constexpr int kColumns = 8, kBands = 50;
  // From 25 mm over the brows (above their 22 mm bare discs) up.
  const double z0 = brow_z + 0.025, band = 0.001, width = 0.008;
  auto column_of = [&](const Vec3& p) {
    if (p.y > eye_y + 0.03) return -1;
    const int c = static_cast<int>(std::floor((p.x + 0.5 * kColumns * width) / width));
    return c >= 0 && c < kColumns ? c : -1;
  };
  auto band_of = [&](const Vec3& p) {
    const int b = static_cast<int>(std::floor((p.z - z0) / band));
    return b >= 0 && b < kBands ? b : -1;
  };
  std::vector<double> area(kColumns * kBands, 0), roots(kColumns * kBands, 0);
  for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
    if (skin.parts[t] != fa::SurfacePart::Skin) continue;
    const Vec3 a = point(skin.positions, 3 * skin.triangles[3 * t]), b = point(skin.positions, 3 * skin.triangles[3 * t + 1]),
               d = point(skin.positions, 3 * skin.triangles[3 * t + 2]);
    if (a.y > eye_y + 0.04 || std::fabs(a.x) > 0.05 || a.z < z0 - 0.01 || a.z > z0 + 0.06) continue;
    const int n = 8;  // 64 sub-triangles per triangle, each counted at its centre
    const double sub = 0.5 * length(cross(b - a, d - a)) * 1e4 / (n * n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j)
        for (int half = 0; half < (i + j + 1 < n ? 2 : 1); ++half) {
          const double f = half ? 2.0 / 3 : 1.0 / 3;
          const Vec3 q = a + (b - a) * ((i + f) / n) + (d - a) * ((j + f) / n);
          const int c = column_of(q), k = band_of(q);
          if (c >= 0 && k >= 0) area[c * kBands + k] += sub;
        }
  }
  for (std::size_t s = 0; s < set.strand_count(); ++s) {
    const Vec3 r = point(set.points, 16 * s);
    const int c = column_of(r), k = band_of(r);
    if (c >= 0 && k >= 0) roots[c * kBands + k] += 1;
  }
  double below = 0, below_area = 0, above = 0, above_area = 0;
  std::vector<double> heights, xs;
  // Full density: the column's top 12 bands (60–75 mm over the brows, past any ramp).
  double full_roots = 0, full_area = 0;
  for (int c = 0; c < kColumns; ++c)
    for (int k = kBands - 12; k < kBands; ++k) full_roots += roots[c * kBands + k], full_area += area[c * kBands + k];
  const double full = full_roots / full_area;
  for (int c = 0; c < kColumns; ++c) {
    double line = z0;
    for (int k = 0; k < kBands; ++k)
      if (area[c * kBands + k] > 0) line += band * (1 - roots[c * kBands + k] / area[c * kBands + k] / full);
    heights.push_back(line), xs.push_back((c + 0.5 - 0.5 * kColumns) * width);
    for (int k = 0; k < kBands; ++k) {
      const double mid = z0 + (k + 0.5) * band - line;
      if (mid > -0.003 && mid < -0.002) below += roots[c * kBands + k], below_area += area[c * kBands + k];
      if (mid > 0.002 && mid < 0.003) above += roots[c * kBands + k], above_area += area[c * kBands + k];
    }
  }
  // The wander: what is left of the heights after the forehead's smooth rise to the
  // temples (least squares a + b·x²).
  double s0 = 0, s2 = 0, s4 = 0, h0 = 0, h2 = 0;
  for (std::size_t c = 0; c < xs.size(); ++c) {
    const double x2 = xs[c] * xs[c];
    s0 += 1, s2 += x2, s4 += x2 * x2, h0 += heights[c], h2 += heights[c] * x2;
  }
  const double b2 = (s0 * h2 - s2 * h0) / (s0 * s4 - s2 * s2), a0 = (h0 - b2 * s2) / s0;
  double lowest = 1, highest = -1;
  for (std::size_t c = 0; c < xs.size(); ++c) {
    const double wander = heights[c] - (a0 + b2 * xs[c] * xs[c]);
    lowest = std::min(lowest, wander), highest = std::max(highest, wander);
    std::printf("column %zu: hairline %.1f mm over the brows, %+.1f mm off the smooth rise\n", c,
                (heights[c] - brow_z) * 1e3, wander * 1e3);
  }
  const double below_fraction = below / below_area / full, above_fraction = above / above_area / full;
  std::printf("full density %.1f per cm² (key %.0f); hairline wander range %.2f mm; density 2-3 mm under it %.2f, "
              "2-3 mm over it %.2f of full\n", full, key, (highest - lowest) * 1e3, below_fraction, above_fraction);
  EXPECT_GE(highest - lowest, 0.002);
  EXPECT_GT(below_fraction, 0.05);
  EXPECT_LT(above_fraction, 0.85);
}

// Clumps read: the tips of neighbouring strands lie closer together than without clumps
// (the strands of a clump converge toward its guide).
double median_tip_to_root_spread(const fa::CurveSet& set) {
  std::vector<double> ratios;
  for (std::size_t s = 0; s < set.strand_count(); s += 23) {
    const Vec3 r = point(set.points, 16 * s);
    double best = 0.0025;
    std::size_t nearest = s;
    for (std::size_t o = 0; o < set.strand_count(); ++o) {
      const double d = length(point(set.points, 16 * o) - r);
      if (o != s && d < best && d > 0.0003) best = d, nearest = o;
    }
    if (nearest == s) continue;
    ratios.push_back(length(point(set.points, 16 * s + 12) - point(set.points, 16 * nearest + 12)) / best);
  }
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  return ratios[ratios.size() / 2];
}
TEST(ScalpHair, TipsConvergeInClumps) {
  fa::FaceSpec spec = scalped(facefarm::test::builtin_face_spec(1));
  spec.hair.scalp_density_per_cm2 = 40;
  fa::FacePipeline clumped(spec, {});
  spec.hair.scalp_clump_radius_mm = 0;
  fa::FacePipeline loose(spec, {});
  const double with = median_tip_to_root_spread(scalp_set(clumped.geometry_for_pose({})));
  const double without = median_tip_to_root_spread(scalp_set(loose.geometry_for_pose({})));
  std::printf("median tip distance / root distance of nearest neighbours: clumps %.2f, none %.2f\n", with, without);
  // Measured 1.58 with, 2.35 without (the tips of neighbours spread apart by their own
  // turn and length; a clump pulls them a third of the way back together).
  EXPECT_LT(with, 0.8 * without);
}

// The scalp under the hair takes the hair's colour: blond lighter and yellower than the
// default dark brown, black hair darkest; the skin's albedo scale follows the material.
TEST(ScalpHair, ScalpTintFollowsTheHairMelanin) {
  const Vec3 brown = fa::scalp_tint(2.5, 0.5), blond = fa::scalp_tint(0.3, 0.2), black = fa::scalp_tint(8, 0);
  std::printf("tint brown (%.3f %.3f %.3f) blond (%.3f %.3f %.3f) black (%.3f %.3f %.3f)\n", brown.x, brown.y, brown.z,
              blond.x, blond.y, blond.z, black.x, black.y, black.z);
  EXPECT_NEAR(brown.x, 0.26, 0.01);  // the red of the one tint it replaces
  EXPECT_GT(blond.x, 2.5 * brown.x);
  EXPECT_GT(blond.x - blond.z, brown.x - brown.z);  // yellower
  EXPECT_LT(black.x, brown.x);
  EXPECT_LT(black.y, brown.y);
  fa::FaceSpec spec = scalped(facefarm::test::builtin_face_spec(1));
  fa::FacePipeline dark(spec, {});
  spec.hair.scalp_eumelanin = 0.3, spec.hair.scalp_pheomelanin = 0.2;
  fa::FacePipeline light(spec, {});
  const fa::FrameGeometry gd = dark.geometry_for_pose({}), gl = light.geometry_for_pose({});
  const std::vector<float>& d = gd.meshes[0].albedo_scale;
  const std::vector<float>& l = gl.meshes[0].albedo_scale;
  ASSERT_EQ(d.size(), l.size());
  std::size_t lighter = 0, darker = 0;
  for (std::size_t i = 0; i < d.size(); ++i) lighter += l[i] > d[i] + 0.1f, darker += l[i] < d[i];
  EXPECT_GT(lighter, d.size() / 10);
  EXPECT_EQ(darker, 0u);
}

}  // namespace

// The line's wobble is read along the signed arc, so its ends meet at the back midline:
// the nape's hairline is one line there, no step (seeds 1–20, a plausible head).
TEST(ScalpHair, NapeHairlineMeetsItselfAtTheBackMidline) {
  fa::Hairline line;
  line.front_z = 0.06, line.sideburn_z = 0.0, line.nape_z = -0.04;
  line.corner_azimuth = 0.8, line.ear_front_azimuth = 1.3, line.ear_back_azimuth = 2.1, line.half_width = 0.075;
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    line.seed = seed;
    const double left = line.height_at(fa::kPi - 1e-6), right = line.height_at(-fa::kPi + 1e-6);
    worst = std::max(worst, std::fabs(left - right));
  }
  std::printf("largest step at the back midline over 20 seeds: %.3f mm\n", worst * 1e3);
  EXPECT_LT(worst, 1e-4);
}
