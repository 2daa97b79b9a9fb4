#include <fmt/format.h>

#include "anim/model/bones.h"
#include "renderer/scene/sections.h"

namespace facefarm {

namespace {

// One override table: { emotion?, group? | bone?, coordinate?, t_d?, t_s?, u? }.
anim::TimingOverrideSpec parse_override(TomlReader& r, bool allow_emotion) {
  anim::TimingOverrideSpec o;
  o.where = r.location("");
  if (allow_emotion) o.emotion = r.string("emotion", "");
  if (r.has("group") && r.has("bone")) r.fail("bone", "give either group or bone, not both");
  if (r.has("group")) {
    o.scope = "group";
    o.name = std::to_string(r.integer("group", 1, 1, anim::kGroupCount));
  } else if (r.has("bone")) {
    o.scope = "bone";
    o.name = r.string("bone", "");
    if (!anim::bone_index(o.name))
      r.fail("bone", "expected one of the 21 bone names (e.g. \"lip.corner.l\"), got \"" + o.name + "\"");
  }
  const std::string c = r.choice("coordinate", "all", {"x", "y", "z", "all"});
  o.coordinate = c == "all" ? "" : c;
  if (r.has("t_d")) o.t_d = r.number("t_d", 0, 0, 0.999);
  if (r.has("t_s")) o.t_s = r.number("t_s", 0, 0, 0.999);
  if (r.has("u")) o.u = r.number("u", 0, -1, 1, "face units");
  if (!o.t_d && !o.t_s && !o.u) r.fail("", "an override needs at least one of t_d, t_s, u");
  if (o.t_d && o.t_s && *o.t_d + *o.t_s >= 1.0)
    r.fail("t_s", fmt::format("t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > 0), got "
                              "t_d = {} and t_s = {}", *o.t_d, *o.t_s));
  r.finish();
  return o;
}

// Target of a segment: `to = "joy"`, `to = { joy = 0.7, surprise = 0.3 }`,
// and/or `action_units = ["6C", "12E", "L12B"]`.
void parse_target(TomlReader& r, anim::SegmentSpec& s) {
  if (const toml::node* n = r.node("to")) {
    if (n->is_string()) {
      s.target.push_back({n->as_string()->get(), "", 1.0});
    } else if (n->is_table()) {
      TomlReader blend = *r.table("to");
      for (const auto& key : blend.keys())
        s.target.push_back({key, "", blend.number(key, 0, 0, 10)});
      blend.finish();
      if (s.target.empty()) r.fail("to", "expected at least one emotion weight");
    } else {
      r.fail_at(n, "to", "expected an emotion name (\"joy\") or a table of weights "
                         "({ joy = 0.5, surprise = 0.5 }), got " + describe_toml_value(*n));
    }
  }
  for (const auto& au : r.string_list("action_units", {})) s.target.push_back({"", au, 1.0});
}

}  // namespace

// [animation]: fps, tables, timeline segments and overrides.
void parse_animation_section(TomlReader& r, anim::AnimationSpec& a) {
  a.fps = r.number("fps", a.fps, 1, 240, "frames/s");
  if (r.has("action_units_table")) a.action_units_table = r.path("action_units_table", {}, true);
  if (r.has("emotions_table")) a.emotions_table = r.path("emotions_table", {}, true);
  for (auto& o : r.table_array("overrides")) a.overrides.push_back(parse_override(o, true));
  for (auto& seg : r.table_array("timeline")) {
    anim::SegmentSpec s;
    s.where = seg.location("");
    s.kind = seg.choice("kind", "emotion", {"emotion", "hold"});
    s.duration_s = seg.number("duration", 1.0, 1e-3, 3600, "s");
    s.alpha = seg.number("alpha", 1.0, 0, 10);
    if (s.kind == "emotion") {
      parse_target(seg, s);
    } else if (seg.has("to") || seg.has("action_units")) {
      seg.fail(seg.has("to") ? "to" : "action_units", "a hold segment has no target");
    }
    for (auto& o : seg.table_array("overrides")) s.overrides.push_back(parse_override(o, false));
    seg.finish();
    a.timeline.push_back(std::move(s));
  }
  if (a.timeline.empty()) {
    anim::SegmentSpec neutral;
    neutral.kind = "hold";
    a.timeline.push_back(neutral);
  }
  r.finish();
}

}  // namespace facefarm
