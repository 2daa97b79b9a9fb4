#pragma once
// The 68 Multi-PIE landmarks (0-based, the order of OpenFace, dlib and face-api) mapped
// to the paper's 21 bones. Subject's left = the points on the image's right (22-26,
// 42-47, 52-56). Each bone is a fixed weighted sum of landmarks (weights sum to 1):
//   brow.inner.l = (22 + 23)/2     brow.outer.l = 25        (right: 21+20, 18)
//   upperlid.l   = (43 + 44)/2     lowerlid.l  = (46 + 47)/2 (right: 37+38, 40+41)
//   lip.corner.l = 54   lip.upper.l = (52 + 53)/2   lip.upper = 51
//   lip.bottom.l = (55 + 56)/2     lip.bottom = 57   jaw = 8 (chin)
// The cheeks have no Multi-PIE point; they are estimated from neighbours:
//   cheek1.l = 0.3 lowerlid.l + 0.4 (45, outer eye corner) + 0.3 (54, lip corner)
//   cheek2.l = 0.75 (54) + 0.15 lowerlid.l + 0.10 (13, jaw line)
// (weights chosen so the estimate lands on the hand-made ICT-FaceKit cheek sites,
// scenes/ict/landmarks.toml; mirrored for .r with 36, 48, 3).
#include <array>
#include <utility>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/fit/tracks.h"
#include "anim/model/bones.h"

namespace facefarm::fit {

// (landmark index, weight) terms of one bone.
using BoneRecipe = std::vector<std::pair<int, double>>;
const std::array<BoneRecipe, anim::kBoneCount>& bone_recipes();

// The bone positions (same units and frame as the landmarks).
std::array<Vec3, anim::kBoneCount> bones_from_landmarks(const std::array<Vec3, kLandmarkCount>& p);

// Stable points for removing head motion: inner eye corners (39, 42) and the nose
// bridge (27-30). Expressions move them least.
const std::vector<int>& stable_landmarks();

// Pupil centres: the mean of each eye's six contour points (right 36-41, left 42-47).
Vec3 pupil_right(const std::array<Vec3, kLandmarkCount>& p);
Vec3 pupil_left(const std::array<Vec3, kLandmarkCount>& p);

// The face frame of a neutral face: origin midway between the pupils, +X toward the
// subject's left pupil, +Z up (from the mouth toward the eyes, orthogonal to X), and
// Y = Z x X (into the head, so -Y points out of the face); scale 1 / inter-pupillary
// distance, so face_point() returns face units.
struct FaceFrame {
  Vec3 origin;
  Vec3 x, y, z;     // unit axes in the tracker's frame
  double ipd = 1;   // inter-pupillary distance in the tracker's units
  Vec3 face_point(const Vec3& p) const {
    const Vec3 d = p - origin;
    return Vec3{dot(d, x), dot(d, y), dot(d, z)} / ipd;
  }
};
FaceFrame face_frame_from_landmarks(const std::array<Vec3, kLandmarkCount>& neutral);

}  // namespace facefarm::fit
