#pragma once
// The animation timeline: segments neutral -> emotion -> ... evaluated with the
// paper's trajectory q̂ (eq. 1-2) per bone coordinate. A pure function of time.
#include <array>
#include <memory>
#include <string>

#include "anim/animation_spec.h"
#include "anim/bones.h"
#include "anim/face_pipeline.h"
#include "anim/vec3.h"

namespace facefarm::anim {

// Bone offsets from rest, face units (1 = inter-pupillary distance), face frame
// (+X subject's left, -Y out of the face, +Z up). Index order = kBoneNames.
struct BonePose {
  std::array<Vec3, kBoneCount> offset{};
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facefarm::anim
