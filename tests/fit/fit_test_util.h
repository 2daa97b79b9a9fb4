#pragma once
// Synthetic recordings with a known answer for the fit tests: a 68-point neutral face
// (hand-made anthropometric layout, mm, face frame), bone motions from known q̂
// parameters, a rigid head motion, noise and dropped frames.
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "anim/fit/landmark_map.h"
#include "anim/fit/normalise.h"
#include "anim/fit/tracks.h"
#include "anim/model/bones.h"
#include "anim/model/trajectory.h"

namespace facefarm::fit::test {

using Params = std::array<std::array<anim::TrajectoryParams, 3>, anim::kBoneCount>;
constexpr double kIpdMm = 63.0;

// Face frame mm: +X subject's left, +Y into the head, +Z up; origin between the pupils
// (the pupils and the lip corners share a depth, so the eye-mouth line is the Z axis).
inline std::array<Vec3, kLandmarkCount> neutral_face_mm() {
  std::array<Vec3, kLandmarkCount> p{};
  for (int i = 0; i <= 16; ++i) {  // jaw line, subject's right ear to left ear
    const double a = std::numbers::pi * i / 16;
    p[i] = {-68 * std::cos(a), 40 - 35 * std::sin(a), -5 - 110 * std::sin(a) * std::sin(a)};
  }
  const double brow_x[5] = {-58, -47, -36, -24, -13}, brow_z[5] = {18, 23, 25, 25, 23};
  for (int i = 0; i < 5; ++i) {
    p[17 + i] = {brow_x[i], -4 + 0.05 * std::abs(brow_x[i]), brow_z[i]};
    p[26 - i] = {-brow_x[i], p[17 + i].y, brow_z[i]};
  }
  for (int i = 0; i < 4; ++i) p[27 + i] = {0, -10.0 - 7 * i, 4.0 - 11 * i};
  const double nos_x[5] = {-13, -7, 0, 7, 13}, nos_y[5] = {-14, -18, -20, -18, -14};
  for (int i = 0; i < 5; ++i) p[31 + i] = {nos_x[i], nos_y[i], -30};
  const double eye_x[6] = {-45, -36, -27, -18, -27, -36}, eye_z[6] = {0, 4, 4, 0, -4, -4};
  const double eye_y[6] = {5, -2, -2, 1, -1, -1};
  for (int i = 0; i < 6; ++i) {
    p[36 + i] = {eye_x[i], eye_y[i], eye_z[i]};
    // Left eye: 42 inner corner, 43-44 upper lid, 45 outer corner, 46-47 lower lid.
    const int mirror[6] = {45, 44, 43, 42, 47, 46};
    p[mirror[i]] = {-eye_x[i], eye_y[i], eye_z[i]};
  }
  const double lip_x[12] = {-25, -16, -7, 0, 7, 16, 25, 16, 7, 0, -7, -16};
  const double lip_z[12] = {-67, -60, -58, -59, -58, -60, -67, -74, -77, -78, -77, -74};
  const double lip_y[12] = {0, -8, -12, -13, -12, -8, 0, -8, -11, -12, -11, -8};
  for (int i = 0; i < 12; ++i) p[48 + i] = {lip_x[i], lip_y[i], lip_z[i]};
  const double in_x[8] = {-21, -8, 0, 8, 21, 8, 0, -8}, in_z[8] = {-67, -65, -65, -65, -67, -69, -69, -69};
  for (int i = 0; i < 8; ++i) p[60 + i] = {in_x[i], -9, in_z[i]};
  return p;
}

// Random but plausible parameters: a third of the coordinates static (u = 0).
inline Params random_params(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> td(0.0, 0.35), ts(0.0, 0.35), mag(0.03, 0.15), unit(0, 1);
  Params p{};
  for (auto& bone : p)
    for (auto& c : bone) {
      c.t_d = td(rng);
      c.t_s = ts(rng);
      c.u = unit(rng) < 0.33 ? 0.0 : (unit(rng) < 0.5 ? -1 : 1) * mag(rng);
    }
  return p;
}

// The landmarks of a face whose bones follow `params` (face units) at normalised time t:
// every landmark of a bone's recipe moves with that bone (the cheeks are derived and
// follow the blend of their recipe's moving landmarks).
inline std::array<Vec3, kLandmarkCount> face_at(const Params& params, double t) {
  auto p = neutral_face_mm();
  const auto& recipes = bone_recipes();
  const std::vector<int> derived = {*anim::bone_index("cheek1.l"), *anim::bone_index("cheek1.r"),
                                    *anim::bone_index("cheek2.l"), *anim::bone_index("cheek2.r")};
  std::array<bool, kLandmarkCount> moved{};
  for (int b = 0; b < anim::kBoneCount; ++b) {
    if (std::find(derived.begin(), derived.end(), b) != derived.end()) continue;
    for (const auto& [i, w] : recipes[b]) {
      if (moved[i]) continue;
      moved[i] = true;
      for (int k = 0; k < 3; ++k) p[i][k] += kIpdMm * anim::q_hat(t, params[b][k]);
    }
  }
  return p;
}

// Expected offsets (face units) of every bone at t, through the same landmark recipes.
inline std::array<Vec3, anim::kBoneCount> expected_offsets(const Params& params, double t) {
  const auto moved = bones_from_landmarks(face_at(params, t));
  const auto rest = bones_from_landmarks(neutral_face_mm());
  std::array<Vec3, anim::kBoneCount> out{};
  for (int b = 0; b < anim::kBoneCount; ++b) out[b] = (moved[b] - rest[b]) / kIpdMm;
  return out;
}

struct Recording {
  double fps = 30;
  double neutral_s = 0.4;   // neutral before the segment
  double segment_s = 1.0;   // onset to apex
  double apex_s = 0.4;      // held after
  double noise_mm = 0;      // Gaussian, per landmark coordinate
  double drop = 0;          // fraction of frames lost
  double head_deg = 0;      // amplitude of the head rotation (about all three axes)
  double head_mm = 0;       // amplitude of the head translation
  unsigned seed = 1;
  double t0() const { return neutral_s; }
  double t1() const { return neutral_s + segment_s; }
};

// The recording in an OpenFace-like camera frame (mm, +x image right, +y down, +z away
// from the camera, the face 600 mm in front of it), head moving rigidly throughout.
inline LandmarkTrack synthesise_landmarks(const Params& params, const Recording& r) {
  std::mt19937 rng(r.seed);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  LandmarkTrack track;
  const int frames = static_cast<int>(std::lround((r.neutral_s + r.segment_s + r.apex_s) * r.fps));
  for (int f = 0; f <= frames; ++f) {
    const double time = f / r.fps;
    if (unit(rng) < r.drop) continue;
    const double t = (time - r.t0()) / r.segment_s;
    auto face = face_at(params, t);
    // Head pose: slow rotation about a tilted axis, a sway in translation.
    const double w = 2 * std::numbers::pi * time / 1.7;
    const double angle = r.head_deg * std::numbers::pi / 180 * std::sin(w);
    const Vec3 axis = normalize(Vec3{0.3, 1, 0.5});
    const Vec3 shift{r.head_mm * std::sin(0.7 * w), r.head_mm * std::cos(w), r.head_mm * std::sin(1.3 * w)};
    std::array<Vec3, kLandmarkCount> cam{};
    for (int i = 0; i < kLandmarkCount; ++i) {
      const Vec3 v = face[i];
      const Vec3 rot = v * std::cos(angle) + cross(axis, v) * std::sin(angle) + axis * dot(axis, v) * (1 - std::cos(angle));
      const Vec3 q = rot + shift;
      cam[i] = Vec3{q.x, -q.z, q.y + 600} + Vec3{noise(rng), noise(rng), noise(rng)} * r.noise_mm;
    }
    track.time_s.push_back(time);
    track.points.push_back(cam);
  }
  return track;
}

// The same recording as 21 bone positions in the face frame, face units.
inline BoneTrack synthesise_bones(const Params& params, const Recording& r) {
  std::mt19937 rng(r.seed);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  BoneTrack track;
  const int frames = static_cast<int>(std::lround((r.neutral_s + r.segment_s + r.apex_s) * r.fps));
  const auto rest = bones_from_landmarks(neutral_face_mm());
  for (int f = 0; f <= frames; ++f) {
    const double time = f / r.fps;
    if (unit(rng) < r.drop) continue;
    const double t = (time - r.t0()) / r.segment_s;
    std::array<Vec3, anim::kBoneCount> bones{};
    for (int b = 0; b < anim::kBoneCount; ++b)
      for (int k = 0; k < 3; ++k)
        bones[b][k] = rest[b][k] / kIpdMm + anim::q_hat(t, params[b][k]) + noise(rng) * r.noise_mm / kIpdMm;
    track.time_s.push_back(time);
    track.bones.push_back(bones);
  }
  return track;
}

inline bool is_cheek(int b) { return anim::kBoneNames[b].substr(0, 5) == "cheek"; }

}  // namespace facefarm::fit::test
