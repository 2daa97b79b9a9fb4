// PLACEHOLDER until issue 3 lands: every pose is neutral.
#include "anim/timeline.h"

#include <algorithm>

namespace facefarm::anim {

struct Timeline::Impl {
  AnimationSpec spec;
};

Timeline::Timeline(const AnimationSpec& spec) : impl_(std::make_unique<Impl>()) { impl_->spec = spec; }
Timeline::~Timeline() = default;
Timeline::Timeline(Timeline&&) noexcept = default;
Timeline& Timeline::operator=(Timeline&&) noexcept = default;

double Timeline::duration_seconds() const {
  double d = 0;
  for (const auto& s : impl_->spec.timeline) d += s.duration_s;
  return d;
}
BonePose Timeline::pose_at(double) const { return {}; }
TimelineSample Timeline::sample(double seconds) const {
  TimelineSample out;
  out.t = std::clamp(seconds / std::max(duration_seconds(), 1e-9), 0.0, 1.0);
  return out;
}
std::string Timeline::tables_hash() const { return "placeholder"; }

}  // namespace facefarm::anim
