#pragma once
// The animation timeline: segments neutral -> emotion -> ... evaluated with the
// paper's trajectory q̂ (eq. 1-2) per bone coordinate. A pure function of time.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "anim/model/animation_spec.h"
#include "anim/model/bones.h"
#include "anim/model/emotions.h"
#include "anim/rig/face_pipeline.h"
#include "anim/model/facs.h"
#include "anim/model/trajectory.h"
#include "anim/core/vec3.h"

namespace facefarm::anim {

// Bone offsets from rest, face units (1 = inter-pupillary distance), face frame
// (+X subject's left, -Y out of the face, +Z up). Index order = kBoneNames.
struct BonePose {
  std::array<Vec3, kBoneCount> offset{};
};

// One bone coordinate in one segment: it starts at `start` (face units, offset from
// rest) and moves by alpha * q̂(t; t_d, t_s, u) over the segment's normalised time t.
struct CoordinateMotion {
  double start = 0;
  TrajectoryParams p;
};

// A resolved segment: what pose_at evaluates. A hold has u = 0 everywhere.
struct SegmentMotion {
  std::string kind;          // "emotion" | "hold"
  std::string from_state;    // label of the state the segment leaves
  std::string to_state;      // label of the state it moves to
  std::string timing_from;   // label whose timing table applies (see timeline.cpp)
  double start_s = 0;        // seconds from the start of the timeline
  double duration_s = 0;     // seconds
  double alpha = 1;          // strength of eq. 1
  std::array<std::array<CoordinateMotion, 3>, kBoneCount> coord{};
  double end_offset(int bone, int c) const { return coord[bone][c].start + alpha * coord[bone][c].p.u; }
};

class Timeline {
 public:
  // Loads the AU and emotion tables (built-in or the spec's files), applies overrides,
  // and validates everything; throws InputError naming emotion, bone and coordinate.
  explicit Timeline(const AnimationSpec& spec);
  ~Timeline();
  Timeline(Timeline&&) noexcept;
  Timeline& operator=(Timeline&&) noexcept;

  double duration_seconds() const;
  BonePose pose_at(double seconds) const;  // clamped to [0, duration]
  TimelineSample sample(double seconds) const;
  std::string tables_hash() const;

  // Introspection for trajectory export, plots and tests.
  double fps() const;                               // frames per second of the spec
  const std::vector<SegmentMotion>& segments() const;
  const ActionUnitTable& action_units() const;      // after loading
  const EmotionTable& emotions() const;             // after scene-wide overrides

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facefarm::anim
