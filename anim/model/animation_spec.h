#pragma once
// The scene's [animation] section as anim/ consumes it: a timeline of segments and
// the tables (AU and emotion) with per-scene overrides. Parsed and validated in
// renderer/scene; anim/ re-validates what only it can check (table contents).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "anim/core/input_error.h"

namespace facefarm::anim {

// A timing / displacement override: applies to every bone coordinate it selects.
// scope "all" | "group" | "bone";  name = group number "1".."8" or bone name;
// coordinate "x" | "y" | "z" | "" (all three).
struct TimingOverrideSpec {
  std::string emotion;     // "" = every emotion
  std::string scope = "all";
  std::string name;
  std::string coordinate;
  std::optional<double> t_d;  // normalised segment time [0, 1)
  std::optional<double> t_s;  // normalised saturation duration [0, 1)
  std::optional<double> u;    // face units (1 = inter-pupillary distance)
  SourceLocation where;       // for error messages
};

// One weighted component of a segment's target state.
struct TargetComponentSpec {
  std::string emotion;  // "joy", ..., "neutral"; or "" when action_unit is set
  std::string action_unit;  // "12", "L12", "R12", "12C" (FACS intensity letter)
  double weight = 1.0;
};

struct SegmentSpec {
  // "emotion": move to target; "hold": keep the current state for duration_s.
  std::string kind = "emotion";
  std::vector<TargetComponentSpec> target;  // blend of emotions / AUs; empty = neutral
  double duration_s = 1.0;                  // seconds, > 0
  double alpha = 1.0;                       // strength of eq. 1, >= 0
  std::vector<TimingOverrideSpec> overrides;
  SourceLocation where;
};

struct AnimationSpec {
  double fps = 24.0;  // frames per second; frame f is at time f / fps
  std::vector<SegmentSpec> timeline;
  std::filesystem::path action_units_table;  // empty = built-in anim/data/action_units.toml
  std::filesystem::path emotions_table;      // empty = built-in anim/data/emotions.toml
  std::vector<TimingOverrideSpec> overrides;  // scene-wide, per emotion/group/bone/coord
};

}  // namespace facefarm::anim
