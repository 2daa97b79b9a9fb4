// The animation timeline: a chain of segments, each moving every bone coordinate from
// the state the previous segment reached to its target state with the paper's q̂.
//
// Decisions the paper leaves open (documented in docs/animation.md):
// - Displacement: a segment from state A (the offsets actually reached) to target B
//   uses u = B - A per bone coordinate, and eq. 1's alpha scales it: the segment ends
//   at A + alpha (B - A). alpha = 1 reaches B exactly.
// - Timing table: moving toward an emotion uses the target's (t_d, t_s); moving toward
//   neutral uses the timing of the state being left (the face releases the expression
//   with the same regions leading); neutral -> neutral uses neutral's own defaults.
// - Blends (weighted targets): u = sum of w_i u_i; each coordinate's t_d and t_s are
//   averages weighted by w_i |u_i| (the components that actually move that coordinate
//   decide its timing), falling back to w_i where no component moves it. A weighted
//   average of valid timings is valid (the valid set is convex).
// - AU components (action_units = ["L12C"]) have no timing of their own: they use the
//   emotion table's "neutral" defaults.
// - Hold: no motion; the state's label and timing carry over.
#include "anim/model/timeline.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "anim/core/hash.h"

namespace facefarm::anim {

namespace {

using TimingTable = std::array<std::array<std::pair<double, double>, 3>, kBoneCount>;

// A state of the face as tables define it: a target offset per bone coordinate and
// the timing used when a segment moves toward (or away from) it.
struct State {
  std::string label = "neutral";
  bool neutral = true;
  BoneDisplacements target{};
  TimingTable timing{};
};

TimingTable timing_of(const Emotion& e) {
  TimingTable t{};
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) t[b][k] = {e.coord[b][k].t_d, e.coord[b][k].t_s};
  return t;
}

std::string component_label(const TargetComponentSpec& c) {
  const std::string name = c.emotion.empty() ? c.action_unit : c.emotion;
  return c.weight == 1.0 ? name : fmt::format("{:g}*{}", c.weight, name);
}

State neutral_state(const EmotionTable& emotions) {
  State s;
  s.timing = timing_of(*emotions.find("neutral"));
  return s;
}

// The target state of a segment: a weighted mix of emotions and AUs.
State target_state(const SegmentSpec& seg, int index, const EmotionTable& emotions,
                   const ActionUnitTable& aus) {
  if (seg.target.empty()) return neutral_state(emotions);
  State s;
  s.label.clear();
  const Emotion& neutral = *emotions.find("neutral");
  struct Part {
    double w;
    BoneDisplacements u;
    TimingTable timing;
  };
  std::vector<Part> parts;
  for (std::size_t i = 0; i < seg.target.size(); ++i) {
    const TargetComponentSpec& c = seg.target[i];
    const std::string field = fmt::format("timeline[{}].to", index);
    if (!std::isfinite(c.weight) || c.weight < 0)
      throw InputError(seg.where, field, fmt::format("blend weights must be finite and >= 0, got {}", c.weight));
    Part p{c.weight, {}, {}};
    if (!c.emotion.empty()) {
      const Emotion& e = emotions.get(c.emotion, seg.where, field);
      for (int b = 0; b < kBoneCount; ++b)
        for (int k = 0; k < 3; ++k) p.u[b][k] = e.coord[b][k].u;
      p.timing = timing_of(e);
      if (c.emotion != "neutral") s.neutral = false;
    } else {
      const std::string au_field = fmt::format("timeline[{}].action_units", index);
      p.u = aus.displacement(parse_action_unit_code(c.action_unit, seg.where, au_field), seg.where, au_field);
      p.timing = timing_of(neutral);
      s.neutral = false;
    }
    s.label += (s.label.empty() ? "" : "+") + component_label(c);
    parts.push_back(p);
  }
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      double moving = 0, all = 0, td_m = 0, ts_m = 0, td_a = 0, ts_a = 0;
      for (const Part& p : parts) {
        s.target[b][k] += p.w * p.u[b][k];
        const double wm = p.w * std::abs(p.u[b][k]);
        moving += wm;
        td_m += wm * p.timing[b][k].first;
        ts_m += wm * p.timing[b][k].second;
        all += p.w;
        td_a += p.w * p.timing[b][k].first;
        ts_a += p.w * p.timing[b][k].second;
      }
      if (moving > 0)
        s.timing[b][k] = {td_m / moving, ts_m / moving};
      else if (all > 0)
        s.timing[b][k] = {td_a / all, ts_a / all};
      else
        s.timing[b][k] = {neutral.coord[b][k].t_d, neutral.coord[b][k].t_s};
    }
  return s;
}

}  // namespace

struct Timeline::Impl {
  AnimationSpec spec;
  ActionUnitTable aus;
  EmotionTable emotions;
  std::vector<SegmentMotion> segments;
  double duration = 0;
  std::string hash;
};

Timeline::Timeline(const AnimationSpec& spec) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.spec = spec;
  if (!std::isfinite(spec.fps) || spec.fps <= 0)
    throw InputError({}, "animation.fps", fmt::format("expected frames per second > 0, got {}", spec.fps));
  // Tables: built-in or the user's files; then the scene-wide overrides.
  m.aus = spec.action_units_table.empty() ? ActionUnitTable::builtin()
                                          : ActionUnitTable::load(spec.action_units_table);
  m.emotions = spec.emotions_table.empty() ? EmotionTable::builtin(m.aus)
                                           : EmotionTable::load(spec.emotions_table, m.aus);
  for (const auto& o : spec.overrides) m.emotions.apply_override(o);

  // Segments: chain the states, each segment starting where the previous one ended.
  State state = neutral_state(m.emotions);
  BoneDisplacements current{};
  double t0 = 0;
  for (std::size_t i = 0; i < spec.timeline.size(); ++i) {
    const SegmentSpec& seg = spec.timeline[i];
    const int index = static_cast<int>(i);
    if (!std::isfinite(seg.duration_s) || seg.duration_s <= 0)
      throw InputError(seg.where, fmt::format("timeline[{}].duration", i),
                       fmt::format("expected a duration > 0 s, got {}", seg.duration_s));
    if (!std::isfinite(seg.alpha) || seg.alpha < 0)
      throw InputError(seg.where, fmt::format("timeline[{}].alpha", i),
                       fmt::format("expected alpha >= 0, got {}", seg.alpha));
    SegmentMotion sm;
    sm.kind = seg.kind;
    sm.start_s = t0;
    sm.duration_s = seg.duration_s;
    sm.alpha = seg.alpha;
    sm.from_state = state.label;
    for (int b = 0; b < kBoneCount; ++b)
      for (int k = 0; k < 3; ++k) sm.coord[b][k].start = current[b][k];
    if (seg.kind == "hold") {
      if (!seg.overrides.empty())
        throw InputError(seg.overrides.front().where, fmt::format("timeline[{}].overrides", i),
                         "a hold segment has no motion to override");
      sm.to_state = sm.timing_from = state.label;
    } else if (seg.kind == "emotion") {
      const State target = target_state(seg, index, m.emotions, m.aus);
      const State& timing = target.neutral ? state : target;
      sm.to_state = target.label;
      sm.timing_from = timing.label;
      CoordinateTable table{};
      for (int b = 0; b < kBoneCount; ++b)
        for (int k = 0; k < 3; ++k)
          table[b][k] = {timing.timing[b][k].first, timing.timing[b][k].second,
                         target.target[b][k] - current[b][k]};
      for (const auto& o : seg.overrides) {
        const CoordinateSelection sel =
            select_coordinates(o.scope, o.name, o.coordinate, o.where, fmt::format("timeline[{}].overrides", i));
        apply_to_selection(table, nullptr, sel, o, sm.timing_from);
      }
      for (int b = 0; b < kBoneCount; ++b)
        for (int k = 0; k < 3; ++k) {
          validate_trajectory(table[b][k], seg.where, coordinate_field(sm.timing_from, b, k));
          sm.coord[b][k].p = table[b][k];
          current[b][k] = sm.end_offset(b, k);
        }
      state = target;
    } else {
      throw InputError(seg.where, fmt::format("timeline[{}].kind", i),
                       "expected \"emotion\" or \"hold\", got \"" + seg.kind + "\"");
    }
    m.segments.push_back(sm);
    t0 += seg.duration_s;
  }
  m.duration = t0;

  // Fingerprint of everything that determines the motion.
  std::string text = m.emotions.canonical_text();
  for (const auto& s : m.segments) {
    text += fmt::format("segment {} {} {} {:.17g} {:.17g} {:.17g}\n", s.kind, s.from_state, s.to_state,
                        s.start_s, s.duration_s, s.alpha);
    for (const auto& row : s.coord)
      for (const auto& c : row)
        text += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", c.start, c.p.t_d, c.p.t_s, c.p.u);
  }
  m.hash = hex64(fnv1a64(text));
}

Timeline::~Timeline() = default;
Timeline::Timeline(Timeline&&) noexcept = default;
Timeline& Timeline::operator=(Timeline&&) noexcept = default;

double Timeline::duration_seconds() const { return impl_->duration; }
double Timeline::fps() const { return impl_->spec.fps; }
const std::vector<SegmentMotion>& Timeline::segments() const { return impl_->segments; }
const ActionUnitTable& Timeline::action_units() const { return impl_->aus; }
const EmotionTable& Timeline::emotions() const { return impl_->emotions; }
std::string Timeline::tables_hash() const { return impl_->hash; }

namespace {

// The segment containing `seconds` (clamped) and the normalised time within it.
std::pair<int, double> locate(const std::vector<SegmentMotion>& segs, double duration, double seconds) {
  if (segs.empty()) return {0, 0.0};
  if (!(seconds > 0)) seconds = 0;  // also maps NaN to 0
  seconds = std::min(seconds, duration);
  // Last segment whose start is <= seconds.
  auto it = std::upper_bound(segs.begin(), segs.end(), seconds,
                             [](double s, const SegmentMotion& m) { return s < m.start_s; });
  const int i = std::max(0, static_cast<int>(it - segs.begin()) - 1);
  const double t = std::clamp((seconds - segs[i].start_s) / segs[i].duration_s, 0.0, 1.0);
  return {i, t};
}

}  // namespace

BonePose Timeline::pose_at(double seconds) const {
  BonePose pose;
  const auto& segs = impl_->segments;
  if (segs.empty()) return pose;
  const auto [i, t] = locate(segs, impl_->duration, seconds);
  const SegmentMotion& s = segs[i];
  // Eq. 1: position = start + alpha * q̂(t; t_d, t_s, u), per bone and coordinate.
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const CoordinateMotion& c = s.coord[b][k];
      pose.offset[b][k] = c.start + s.alpha * q_hat(t, c.p);
    }
  return pose;
}

TimelineSample Timeline::sample(double seconds) const {
  TimelineSample out;
  const auto& segs = impl_->segments;
  if (segs.empty()) return out;
  const auto [i, t] = locate(segs, impl_->duration, seconds);
  out.segment = i;
  out.from_state = segs[i].from_state;
  out.to_state = segs[i].to_state;
  out.t = t;
  out.alpha = segs[i].alpha;
  return out;
}

}  // namespace facefarm::anim
