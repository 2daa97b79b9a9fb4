#include "anim/model/emotions.h"

#include <cmath>

#include <fmt/format.h>

#include "anim/model/embedded_data.h"
#include "anim/model/table_toml.h"

namespace facefarm::anim {

namespace tt = table_toml;

Region bone_region(int bone) {
  const std::string_view name = kBoneNames[bone];
  for (int g : {0, 1, 4, 5})
    for (auto member : kBoneGroups[g])
      if (member == name) return Region::eyes;
  return Region::mouth;
}

const char* region_name(Region r) { return r == Region::eyes ? "eyes" : "mouth"; }

std::string coordinate_field(const std::string& emotion, int bone, int coordinate) {
  return fmt::format("{}.{}.{}", emotion, kBoneNames[bone], kCoordinateNames[coordinate]);
}

int CoordinateSelection::count() const {
  int n = 0;
  for (const auto& b : on)
    for (bool c : b) n += c;
  return n;
}

namespace {

int coordinate_index(const std::string& c) { return c == "x" ? 0 : c == "y" ? 1 : c == "z" ? 2 : -1; }

}  // namespace

CoordinateSelection select_coordinates(const std::string& scope, const std::string& name,
                                       const std::string& coordinate,
                                       const SourceLocation& where, const std::string& field) {
  CoordinateSelection sel;
  std::vector<int> bones;
  if (scope == "all" || scope.empty()) {
    for (int b = 0; b < kBoneCount; ++b) bones.push_back(b);
  } else if (scope == "group") {
    int g = 0;
    try {
      g = std::stoi(name);
    } catch (...) {
    }
    if (g < 1 || g > kGroupCount)
      throw InputError(where, field, fmt::format("expected a group number 1..8 (Fig. 5), got \"{}\"", name));
    bones = group_bones(g - 1);
  } else if (scope == "bone") {
    auto b = bone_index(name);
    if (!b)
      throw InputError(where, field,
                       fmt::format("expected one of the 21 bone names (e.g. \"lip.corner.l\"), got \"{}\"", name));
    bones.push_back(*b);
  } else {
    throw InputError(where, field, fmt::format("expected scope all, group or bone, got \"{}\"", scope));
  }
  const int c = coordinate.empty() ? -1 : coordinate_index(coordinate);
  if (!coordinate.empty() && c < 0)
    throw InputError(where, field, fmt::format("expected coordinate x, y or z, got \"{}\"", coordinate));
  for (int b : bones)
    for (int k = 0; k < 3; ++k)
      if (c < 0 || c == k) sel.on[b][k] = true;
  return sel;
}

void apply_to_selection(CoordinateTable& table, CoordinateWhere* where_table,
                        const CoordinateSelection& sel, const TimingOverrideSpec& o,
                        const std::string& label) {
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      if (!sel.on[b][k]) continue;
      TrajectoryParams& p = table[b][k];
      if (o.t_d) p.t_d = *o.t_d;
      if (o.t_s) p.t_s = *o.t_s;
      if (o.u) p.u = *o.u;
      if (where_table) (*where_table)[b][k] = o.where;
      validate_trajectory(p, o.where, coordinate_field(label, b, k));
    }
}

BoneDisplacements action_unit_sum(const std::vector<ActionUnitRef>& aus,
                                  const ActionUnitTable& table, const SourceLocation& where,
                                  const std::string& field) {
  BoneDisplacements sum{};
  for (const auto& ref : aus) {
    const BoneDisplacements d = table.displacement(ref, where, field);
    for (int b = 0; b < kBoneCount; ++b) sum[b] += d[b];
  }
  return sum;
}

namespace {

// One timing rule of an emotion: a selector (AND of the keys given) and t_d / t_s.
struct TimingRule {
  std::optional<Region> region;
  std::optional<int> group;  // 0-based
  std::optional<int> bone;
  std::optional<int> side;   // +1 left, -1 right, 0 midline
  int coordinate = -1;
  std::optional<double> t_d, t_s;
  std::optional<double> u;  // face units; replaces the AU sum (fitted tables set it)
  SourceLocation where;

  bool selects(int b, int k) const {
    if (region && bone_region(b) != *region) return false;
    if (group) {
      bool in = false;
      for (auto m : kBoneGroups[*group]) in |= m == kBoneNames[b];
      if (!in) return false;
    }
    if (bone && *bone != b) return false;
    if (side && bone_side(b) != *side) return false;
    return coordinate < 0 || coordinate == k;
  }
};

TimingRule parse_rule(const toml::table& t, const std::string& file, const std::string& prefix) {
  TimingRule r;
  r.where = tt::location(file, t);
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const std::string field = prefix + "." + k;
    const SourceLocation at = tt::location(file, value);
    // A plain reference: lambdas capturing structured bindings need clang >= 16 (the fuzz build is clang 14).
    const toml::node& node = value;
    const auto text = [&]() -> std::string {
      if (!node.is_string()) throw InputError(at, field, "expected a string");
      return node.as_string()->get();
    };
    if (k == "region") {
      const std::string v = text();
      if (v != "eyes" && v != "mouth") throw InputError(at, field, "expected \"eyes\" or \"mouth\", got \"" + v + "\"");
      r.region = v == "eyes" ? Region::eyes : Region::mouth;
    } else if (k == "group") {
      const auto g = value.value<int64_t>();
      if (!g || *g < 1 || *g > kGroupCount) throw InputError(at, field, "expected a group number 1..8 (Fig. 5)");
      r.group = static_cast<int>(*g) - 1;
    } else if (k == "bone") {
      const std::string v = text();
      r.bone = bone_index(v);
      if (!r.bone)
        throw InputError(at, field, "expected one of the 21 bone names (e.g. \"lip.corner.l\"), got \"" + v + "\"");
    } else if (k == "side") {
      const std::string v = text();
      if (v != "left" && v != "right" && v != "midline")
        throw InputError(at, field, "expected \"left\", \"right\" or \"midline\", got \"" + v + "\"");
      r.side = v == "left" ? 1 : v == "right" ? -1 : 0;
    } else if (k == "coordinate") {
      const std::string v = text();
      r.coordinate = coordinate_index(v);
      if (r.coordinate < 0) throw InputError(at, field, "expected \"x\", \"y\" or \"z\", got \"" + v + "\"");
    } else if (k == "t_d" || k == "t_s") {
      (k == "t_d" ? r.t_d : r.t_s) = tt::number(value, file, field);
    } else if (k == "u") {
      r.u = tt::number(value, file, field);
    } else {
      throw InputError(at, field, "unknown key; expected region, group, bone, side, coordinate, t_d, t_s, u");
    }
  }
  if (!r.t_d && !r.t_s && !r.u) throw InputError(r.where, prefix, "a timing rule needs t_d, t_s and/or u");
  return r;
}

Emotion parse_emotion(const std::string& name, const toml::table& t, const std::string& file,
                      const ActionUnitTable& aus) {
  Emotion e;
  e.name = name;
  e.location = tt::location(file, t);
  std::vector<TimingRule> rules;
  std::optional<double> t_d, t_s;
  SourceLocation aus_where = e.location;
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const std::string field = name + "." + k;
    const SourceLocation at = tt::location(file, value);
    if (k == "action_units") {
      const toml::array* a = value.as_array();
      if (!a) throw InputError(at, field, "expected a list of AU codes, e.g. [\"6C\", \"12E\"]");
      aus_where = at;
      for (const auto& item : *a) {
        if (!item.is_string())
          throw InputError(tt::location(file, item), field, "expected AU codes as strings, e.g. \"12E\"");
        e.action_units.push_back(
            parse_action_unit_code(item.as_string()->get(), tt::location(file, item), field));
      }
    } else if (k == "t_d" || k == "t_s") {
      (k == "t_d" ? t_d : t_s) = tt::number(value, file, field);
    } else if (k == "description") {
      if (!value.is_string()) throw InputError(at, field, "expected a string");
    } else if (k == "timing") {
      const toml::array* a = value.as_array();
      if (!a) throw InputError(at, field, "expected a list of timing rules { region = \"eyes\", t_d = 0.2 }");
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* rt = a->get(i)->as_table();
        const std::string rf = fmt::format("{}[{}]", field, i);
        if (!rt) throw InputError(tt::location(file, *a->get(i)), rf, "expected a table { ... }");
        rules.push_back(parse_rule(*rt, file, rf));
      }
    } else {
      throw InputError(at, field, "unknown key; expected action_units, t_d, t_s, timing, description");
    }
  }
  if (!t_d || !t_s)
    throw InputError(e.location, name + (t_d ? ".t_s" : ".t_d"),
                     "every emotion needs default t_d and t_s (normalised segment time)");
  // u = intensity-weighted AU sum; timing = defaults, then the rules in order.
  const BoneDisplacements u = action_unit_sum(e.action_units, aus, aus_where, name + ".action_units");
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      e.coord[b][k] = {*t_d, *t_s, u[b][k]};
      e.where[b][k] = e.location;
    }
  for (const auto& r : rules) {
    int selected = 0;
    for (int b = 0; b < kBoneCount; ++b)
      for (int k = 0; k < 3; ++k) {
        if (!r.selects(b, k)) continue;
        ++selected;
        if (r.t_d) e.coord[b][k].t_d = *r.t_d;
        if (r.t_s) e.coord[b][k].t_s = *r.t_s;
        if (r.u) e.coord[b][k].u = *r.u;
        e.where[b][k] = r.where;
      }
    if (selected == 0)
      throw InputError(r.where, name + ".timing", "this rule selects no bone coordinate");
  }
  for (int b = 0; b < kBoneCount; ++b)
    for (int k = 0; k < 3; ++k)
      validate_trajectory(e.coord[b][k], e.where[b][k], coordinate_field(name, b, k));
  return e;
}

}  // namespace

EmotionTable EmotionTable::parse(std::string_view text, const std::string& file,
                                 const ActionUnitTable& aus) {
  EmotionTable t;
  t.file_ = file;
  const toml::table doc = tt::parse(text, file);
  for (const auto& [key, node] : doc) {
    const std::string name(key.str());
    const toml::table* et = node.as_table();
    if (!et) throw InputError(tt::location(file, node), name, "expected an emotion table [" + name + "]");
    t.emotions_[name] = parse_emotion(name, *et, file, aus);
  }
  if (!t.emotions_.count("neutral")) {
    // The rest pose; its timing is used for AU-only targets (see timeline.cpp).
    Emotion n;
    n.name = "neutral";
    n.location = {file, 0, 0};
    t.emotions_["neutral"] = n;
  }
  const Emotion& neutral = t.emotions_["neutral"];
  for (const auto& row : neutral.coord)
    for (const auto& p : row)
      if (p.u != 0)
        throw InputError(neutral.location, "neutral.action_units",
                         "neutral is the rest pose and must have no action units");
  return t;
}

EmotionTable EmotionTable::builtin(const ActionUnitTable& aus) {
  auto text = embedded_file("emotions.toml");
  if (!text) throw std::runtime_error("built-in emotions.toml is missing from the build");
  return parse(*text, "emotions.toml", aus);
}

EmotionTable EmotionTable::load(const std::filesystem::path& file, const ActionUnitTable& aus) {
  return parse(read_text_file(file), file.string(), aus);
}

const Emotion* EmotionTable::find(const std::string& name) const {
  auto it = emotions_.find(name);
  return it == emotions_.end() ? nullptr : &it->second;
}

const Emotion& EmotionTable::get(const std::string& name, const SourceLocation& where,
                                 const std::string& field) const {
  if (const Emotion* e = find(name)) return *e;
  std::string known;
  for (const auto& [n, _] : emotions_) known += (known.empty() ? "" : ", ") + n;
  throw InputError(where, field,
                   fmt::format("unknown emotion \"{}\"; {} defines {}", name, file_, known));
}

void EmotionTable::apply_override(const TimingOverrideSpec& o) {
  const std::string field = o.emotion.empty() ? "overrides" : o.emotion;
  const CoordinateSelection sel = select_coordinates(o.scope, o.name, o.coordinate, o.where, field);
  std::vector<Emotion*> targets;
  if (o.emotion.empty()) {
    for (auto& [_, e] : emotions_) targets.push_back(&e);
  } else {
    get(o.emotion, o.where, "overrides.emotion");
    targets.push_back(&emotions_[o.emotion]);
  }
  for (Emotion* e : targets) {
    TimingOverrideSpec scoped = o;
    if (e->name == "neutral") {
      // The rest pose has no displacement; only its timing can be changed.
      if (o.u && !o.emotion.empty())
        throw InputError(o.where, "neutral", "neutral is the rest pose: its u cannot be overridden");
      scoped.u.reset();
      if (!scoped.t_d && !scoped.t_s) continue;
    }
    apply_to_selection(e->coord, &e->where, sel, scoped, e->name);
  }
}

void EmotionTable::drive_group(const std::string& emotion, int group, double t_d, double t_s,
                               const SourceLocation& where) {
  TimingOverrideSpec o;
  o.emotion = emotion;
  o.scope = "group";
  o.name = std::to_string(group);
  o.t_d = t_d;
  o.t_s = t_s;
  o.where = where;
  apply_override(o);
}

std::string EmotionTable::canonical_text() const {
  std::string out;
  for (const auto& [name, e] : emotions_) {
    out += "[" + name + "]";
    for (const auto& au : e.action_units) out += " " + au.code;
    out += "\n";
    for (int b = 0; b < kBoneCount; ++b)
      for (int k = 0; k < 3; ++k) {
        const auto& p = e.coord[b][k];
        out += fmt::format("{}.{} {:.17g} {:.17g} {:.17g}\n", kBoneNames[b], kCoordinateNames[k], p.t_d,
                           p.t_s, p.u);
      }
  }
  return out;
}

}  // namespace facefarm::anim
