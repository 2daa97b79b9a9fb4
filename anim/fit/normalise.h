#pragma once
// From recorded tracks to bone offsets the fit can use: head motion removed (rigid
// alignment of the stable landmarks to the neutral face, Horn/Umeyama), converted to
// the face frame and face units (1 = inter-pupillary distance), and the neutral and
// onset-to-apex segment found (or taken from the user).
#include <array>
#include <optional>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/fit/landmark_map.h"
#include "anim/fit/tracks.h"
#include "anim/model/bones.h"

namespace facefarm::fit {

// A rotation and translation: q = R p + t.
struct RigidTransform {
  std::array<std::array<double, 3>, 3> R{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  Vec3 t;
  Vec3 apply(const Vec3& p) const {
    return Vec3{R[0][0] * p.x + R[0][1] * p.y + R[0][2] * p.z, R[1][0] * p.x + R[1][1] * p.y + R[1][2] * p.z,
                R[2][0] * p.x + R[2][1] * p.y + R[2][2] * p.z} + t;
  }
};

// The least-squares rigid transform taking src[i] onto dst[i] (Horn's quaternion
// solution, equivalent to Kabsch/Umeyama without scale; never a reflection).
// Needs >= 3 non-collinear points.
RigidTransform rigid_align(const std::vector<Vec3>& src, const std::vector<Vec3>& dst);

// The onset-to-apex segment, seconds in the track's clock.
struct Segment {
  double t0 = 0, t1 = 0;
  bool automatic = false;
};

// Bone offsets from the neutral pose per frame: face units, face frame.
struct NormalisedTrack {
  std::vector<double> time_s;
  std::vector<std::array<Vec3, anim::kBoneCount>> offsets;
  Segment segment;
  int neutral_frames = 0;      // frames before t0 averaged into the neutral pose
  double ipd = 1;              // inter-pupillary distance in the input's units
  double alignment_rms = 0;    // stable-point residual after alignment, face units
  double head_rotation_deg = 0;  // largest head rotation removed
};

struct NormaliseOptions {
  std::optional<Segment> segment;  // given times; otherwise detected
  double ipd = 1;                  // bones CSV only: IPD in the file's units
};

NormalisedTrack normalise_landmarks(const LandmarkTrack& track, const NormaliseOptions& options);
NormalisedTrack normalise_bones(const BoneTrack& track, const NormaliseOptions& options);

// Onset and apex from the overall motion m(t) = |all 63 offsets| (offsets from a
// provisional neutral, the first frames): t0 = the last frame before the peak still
// within the neutral noise, t1 = the first frame that reaches the apex plateau (peak
// minus the same margin). Throws std::runtime_error if nothing moves.
Segment detect_segment(const std::vector<double>& time_s,
                       const std::vector<std::array<Vec3, anim::kBoneCount>>& offsets);

}  // namespace facefarm::fit
