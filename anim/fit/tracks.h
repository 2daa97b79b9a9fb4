#pragma once
// Recorded face tracks as facefarm fit reads them: per frame either the 68 Multi-PIE
// landmarks (OpenFace 2.x: mm, camera frame) or the 21 bones (a plain bones CSV or
// facefarm's own trajectory CSV: face frame). Readers drop unusable rows and count
// them; a malformed file is an InputError naming file, line and column.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/model/bones.h"

namespace facefarm::fit {

inline constexpr int kLandmarkCount = 68;

// Why rows were left out (counted, never silently).
struct DroppedRows {
  int failed = 0;          // OpenFace success = 0
  int low_confidence = 0;  // OpenFace confidence below the threshold
  int not_finite = 0;      // NaN / Inf in a coordinate
  int incomplete = 0;      // bones CSV: a time without all 21 bones
  int total() const { return failed + low_confidence + not_finite + incomplete; }
};

// 68 landmarks per frame, camera frame of the tracker (OpenFace: mm, +x image right,
// +y image down, +z away from the camera).
struct LandmarkTrack {
  std::vector<double> time_s;
  std::vector<std::array<Vec3, kLandmarkCount>> points;
  DroppedRows dropped;
};

// 21 bones per frame in the face frame (+X subject's left, -Y out of the face, +Z up).
// `offsets` true: values are offsets from rest already (facefarm trajectory CSV);
// false: positions, rest still to be found (bones CSV).
struct BoneTrack {
  std::vector<double> time_s;
  std::vector<std::array<Vec3, anim::kBoneCount>> bones;
  bool offsets = false;
  DroppedRows dropped;
};

// OpenFace 2.x FeatureExtraction CSV: needs columns timestamp, success, confidence and
// X_0..X_67, Y_0..Y_67, Z_0..Z_67 (header names may carry a leading space, as OpenFace
// writes them). Rows with success = 0, confidence < min_confidence or a non-finite
// coordinate are dropped and counted.
LandmarkTrack read_openface_csv(const std::filesystem::path& file, double min_confidence = 0.8);

// Plain bones CSV: header `time,bone,x,y,z` (any column order), one row per bone and
// time; positions in the face frame in any length unit. Times missing a bone are dropped.
BoneTrack read_bones_csv(const std::filesystem::path& file);

// facefarm's trajectory CSV (`facefarm trajectory`, `trajectory.csv` of a render):
// `time_s,<bone>.x,<bone>.y,<bone>.z,...` offsets from rest in face units. Bones the
// file leaves out stay 0.
BoneTrack read_facefarm_csv(const std::filesystem::path& file);

}  // namespace facefarm::fit
