#pragma once
// Shared fixtures of the rig tests: the ICT-FaceKit scene's face spec (skips when the
// shared asset is absent), a cube cage, a hand-made expression pose.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <string>
#include <vector>

#include "anim/model/emotions.h"
#include "anim/model/facs.h"
#include "anim/rig/face_model.h"
#include "anim/rig/face_spec.h"
#include "anim/model/timeline.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm::test {

inline std::filesystem::path ict_obj() {
  return std::filesystem::path(FACEFARM_SHARED_DIR "/assets/ict-facekit/") / "generic_neutral_mesh.obj";
}
inline bool have_ict() { return std::filesystem::exists(ict_obj()); }
#define FACEFARM_REQUIRE_ICT()                                                                      \
  if (!facefarm::test::have_ict())                                                                  \
  GTEST_SKIP() << "ICT-FaceKit head not found at " << facefarm::test::ict_obj()                     \
               << " (it lives in ../shared/assets beside the repository; see DEPENDENCIES.md)"

// The [face] section of scenes/ict.toml, parsed the way the CLI parses it.
inline anim::FaceSpec ict_face_spec(int level = 2) {
  const std::filesystem::path scene = std::filesystem::path(FACEFARM_SOURCE_DIR) / "scenes" / "ict.toml";
  std::ifstream in(scene);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  anim::FaceSpec f = parse_scene(text, scene.string(), scene.parent_path(), {}).face;
  f.subdivision_level = level;
  return f;
}

// The pose of a one-segment timeline that blends into `emotion` at intensity `alpha`,
// at the segment's end (the apex).
inline anim::BonePose apex_pose(const std::string& emotion, double alpha) {
  anim::AnimationSpec a;
  anim::SegmentSpec s;
  s.target.push_back({emotion, "", 1.0});
  s.alpha = alpha;
  a.timeline.push_back(s);
  return anim::Timeline(a).pose_at(1.0);
}

inline anim::FaceSpec builtin_face_spec(int level = 2) {
  anim::FaceSpec f;
  f.subdivision_level = level;
  return f;
}

// Per vertex of `cage`, 1 when a face of part `part` uses it (a cage vertex may border
// several parts: the lips' rim is on Lips and Skin faces).
inline std::vector<char> vertices_on_part(const anim::CageMesh& cage, anim::SurfacePart part) {
  std::vector<char> on(cage.positions.size(), 0);
  std::size_t start = 0;
  for (std::size_t f = 0; f < cage.face_count(); ++f) {
    if (cage.face_parts[f] == part)
      for (int k = 0; k < cage.face_sizes[f]; ++k) on[cage.face_indices[start + k]] = 1;
    start += cage.face_sizes[f];
  }
  return on;
}

// The pose of one AU code of the built-in table ("12", "L6", "4B"), face units.
inline anim::BonePose au_pose(const char* code) {
  anim::BonePose p;
  p.offset = anim::ActionUnitTable::builtin().action_unit(code);
  return p;
}

// The apex pose of a list of AU codes of the built-in table ("16E 20E 25E") at intensity
// alpha: their sum times alpha, as a timeline's apex is (face units).
inline anim::BonePose action_units_pose(const std::string& codes, double alpha) {
  anim::BonePose p;
  std::size_t at = 0;
  while (at < codes.size()) {
    const std::size_t end = std::min(codes.find(' ', at), codes.size());
    if (end > at) {
      const auto d = anim::ActionUnitTable::builtin().action_unit(codes.substr(at, end - at));
      for (int b = 0; b < anim::kBoneCount; ++b) p.offset[b] += d[b] * alpha;
    }
    at = end + 1;
  }
  return p;
}

// The sum of AU codes of the built-in table ({"10", "11"}), face units.
inline anim::BonePose aus_pose(const std::vector<const char*>& codes) {
  std::string joined;
  for (const char* c : codes) joined += std::string(c) + " ";
  return action_units_pose(joined, 1.0);
}

// A built-in emotion's prototype at alpha 1: its AUs' sum (no timeline).
inline anim::BonePose prototype_pose(const char* emotion) {
  const auto& aus = anim::ActionUnitTable::builtin();
  anim::BonePose p;
  p.offset = anim::action_unit_sum(anim::EmotionTable::builtin(aus).find(emotion)->action_units, aus, {}, "test");
  return p;
}

// A cube [-1, 1]^3 of 6 quads, CCW from outside, two parts (top = lips, rest skin).
inline anim::CageMesh cube_cage() {
  anim::CageMesh c;
  c.name = "cube";
  for (int i = 0; i < 8; ++i) c.positions.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    c.face_sizes.push_back(4);
    c.face_indices.insert(c.face_indices.end(), quads[f], quads[f] + 4);
    c.face_parts.push_back(f == 1 ? anim::SurfacePart::Lips : anim::SurfacePart::Skin);
  }
  return c;
}

// A joy-like pose by hand (face units): lip corners up and out, cheeks up, jaw a
// little down; used until the real timeline is merged.
inline anim::BonePose hand_pose() {
  anim::BonePose p;
  auto set = [&](const char* bone, Vec3 d) { p.offset[*anim::bone_index(bone)] = d; };
  set("lip.corner.l", {0.06, 0.02, 0.08});
  set("lip.corner.r", {-0.06, 0.02, 0.08});
  set("cheek1.l", {0.0, -0.02, 0.06});
  set("cheek1.r", {0.0, -0.02, 0.06});
  set("brow.inner.l", {0.0, 0.0, 0.07});
  set("brow.inner.r", {0.0, 0.0, 0.07});
  set("lip.bottom", {0.0, 0.0, -0.05});
  set("jaw", {0.0, 0.0, -0.10});
  return p;
}

struct Triangle {
  Vec3 a, b, c;
  anim::SurfacePart part;
};

// Fan-triangulated faces of the cages with a corner in the box (metres).
inline std::vector<Triangle> triangles_in_box(const std::vector<anim::CageMesh>& cages, const Vec3& lo, const Vec3& hi) {
  std::vector<Triangle> out;
  auto inside = [&](const Vec3& p) {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  };
  for (const anim::CageMesh& m : cages) {
    std::size_t start = 0;
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      const int n = m.face_sizes[f];
      const anim::SurfacePart part = f < m.face_parts.size() ? m.face_parts[f] : anim::SurfacePart::Skin;
      bool any = false;
      for (int k = 0; k < n; ++k) any = any || inside(m.positions[m.face_indices[start + k]]);
      if (any)
        for (int k = 1; k + 1 < n; ++k)
          out.push_back({m.positions[m.face_indices[start]], m.positions[m.face_indices[start + k]],
                         m.positions[m.face_indices[start + k + 1]], part});
      start += n;
    }
  }
  return out;
}

// Distance along the ray to the triangle (Moller-Trumbore), or infinity.
inline double hit(const Triangle& t, const Vec3& o, const Vec3& d) {
  const Vec3 e1 = t.b - t.a, e2 = t.c - t.a, p = cross(d, e2);
  const double det = dot(e1, p);
  if (std::abs(det) < 1e-18) return std::numeric_limits<double>::infinity();
  const Vec3 s = o - t.a;
  const double u = dot(s, p) / det;
  if (u < 0 || u > 1) return std::numeric_limits<double>::infinity();
  const Vec3 q = cross(s, e1);
  const double v = dot(d, q) / det;
  if (v < 0 || u + v > 1) return std::numeric_limits<double>::infinity();
  const double dist = dot(e2, q) / det;
  return dist > 0 ? dist : std::numeric_limits<double>::infinity();
}

}  // namespace facefarm::test
