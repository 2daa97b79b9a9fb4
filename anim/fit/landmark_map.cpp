#include "anim/fit/landmark_map.h"

#include <stdexcept>

namespace facefarm::fit {

namespace {

// Left-side recipe with the mirrored (right-side) landmark indices alongside.
struct SideRecipe {
  const char* left;
  const char* right;
  BoneRecipe l, r;
};

BoneRecipe mid(int a, int b) { return {{a, 0.5}, {b, 0.5}}; }

std::array<BoneRecipe, anim::kBoneCount> build_recipes() {
  std::array<BoneRecipe, anim::kBoneCount> out{};
  const std::vector<SideRecipe> sides = {
      {"brow.inner.l", "brow.inner.r", mid(22, 23), mid(21, 20)},
      {"brow.outer.l", "brow.outer.r", {{25, 1.0}}, {{18, 1.0}}},
      {"upperlid.l", "upperlid.r", mid(43, 44), mid(38, 37)},
      {"lowerlid.l", "lowerlid.r", mid(46, 47), mid(41, 40)},
      {"cheek1.l", "cheek1.r", {{46, 0.15}, {47, 0.15}, {45, 0.4}, {54, 0.3}},
       {{41, 0.15}, {40, 0.15}, {36, 0.4}, {48, 0.3}}},
      {"cheek2.l", "cheek2.r", {{54, 0.75}, {46, 0.075}, {47, 0.075}, {13, 0.10}},
       {{48, 0.75}, {41, 0.075}, {40, 0.075}, {3, 0.10}}},
      {"lip.corner.l", "lip.corner.r", {{54, 1.0}}, {{48, 1.0}}},
      {"lip.upper.l", "lip.upper.r", mid(52, 53), mid(50, 49)},
      {"lip.bottom.l", "lip.bottom.r", mid(55, 56), mid(58, 59)},
  };
  for (const auto& s : sides) {
    out[*anim::bone_index(s.left)] = s.l;
    out[*anim::bone_index(s.right)] = s.r;
  }
  out[*anim::bone_index("lip.upper")] = {{51, 1.0}};
  out[*anim::bone_index("lip.bottom")] = {{57, 1.0}};
  out[*anim::bone_index("jaw")] = {{8, 1.0}};
  return out;
}

Vec3 mean_of(const std::array<Vec3, kLandmarkCount>& p, int first, int last) {
  Vec3 s;
  for (int i = first; i <= last; ++i) s += p[i];
  return s / (last - first + 1);
}

}  // namespace

const std::array<BoneRecipe, anim::kBoneCount>& bone_recipes() {
  static const auto recipes = build_recipes();
  return recipes;
}

std::array<Vec3, anim::kBoneCount> bones_from_landmarks(const std::array<Vec3, kLandmarkCount>& p) {
  std::array<Vec3, anim::kBoneCount> out{};
  const auto& recipes = bone_recipes();
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (const auto& [i, w] : recipes[b]) out[b] += w * p[i];
  return out;
}

const std::vector<int>& stable_landmarks() {
  static const std::vector<int> s = {39, 42, 27, 28, 29, 30};
  return s;
}

Vec3 pupil_right(const std::array<Vec3, kLandmarkCount>& p) { return mean_of(p, 36, 41); }
Vec3 pupil_left(const std::array<Vec3, kLandmarkCount>& p) { return mean_of(p, 42, 47); }

FaceFrame face_frame_from_landmarks(const std::array<Vec3, kLandmarkCount>& n) {
  FaceFrame f;
  const Vec3 pl = pupil_left(n), pr = pupil_right(n);
  f.origin = (pl + pr) * 0.5;
  f.ipd = length(pl - pr);
  if (!(f.ipd > 0)) throw std::runtime_error("the neutral face has coincident pupils (inter-pupillary distance 0)");
  f.x = (pl - pr) / f.ipd;
  const Vec3 mouth = (n[48] + n[54]) * 0.5;
  const Vec3 up = f.origin - mouth;
  f.z = normalize(up - f.x * dot(up, f.x));
  f.y = cross(f.z, f.x);
  return f;
}

}  // namespace facefarm::fit
