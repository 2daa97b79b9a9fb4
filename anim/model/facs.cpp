#include "anim/model/facs.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "anim/model/embedded_data.h"
#include "anim/model/table_toml.h"

namespace facefarm::anim {

namespace tt = table_toml;

double intensity_fraction(char letter) {
  if (letter < 'A' || letter > 'E') return 0.0;
  return (letter - 'A' + 1) / 5.0;
}

double ActionUnitRef::fraction() const { return intensity_fraction(intensity); }

ActionUnitRef parse_action_unit_code(std::string_view code, const SourceLocation& where,
                                     const std::string& field) {
  const auto bad = [&](const std::string& why) -> InputError {
    return InputError(where, field,
                      fmt::format("bad action unit \"{}\": {}; expected [L|R]number[A-E], "
                                  "e.g. \"12\", \"12C\", \"L12B\"", code, why));
  };
  ActionUnitRef r;
  r.code = std::string(code);
  std::size_t i = 0;
  if (i < code.size() && (code[i] == 'L' || code[i] == 'R')) r.side = code[i++] == 'L' ? 1 : -1;
  if (code.substr(i).starts_with("AU")) i += 2;  // "AU12C" is accepted too
  const std::size_t digits = i;
  while (i < code.size() && code[i] >= '0' && code[i] <= '9') ++i;
  if (i == digits) throw bad("no AU number");
  if (i - digits > 3) throw bad("AU number too long");
  r.number = std::stoi(std::string(code.substr(digits, i - digits)));
  if (i < code.size()) {
    if (code[i] < 'A' || code[i] > 'E') throw bad("intensity must be a letter A-E");
    r.intensity = code[i++];
  }
  if (i != code.size()) throw bad("unexpected characters after the intensity letter");
  return r;
}

const ActionUnit* ActionUnitTable::find(int number) const {
  auto it = units_.find(number);
  return it == units_.end() ? nullptr : &it->second;
}

BoneDisplacements ActionUnitTable::displacement(const ActionUnitRef& ref,
                                                const SourceLocation& where,
                                                const std::string& field) const {
  const ActionUnit* au = find(ref.number);
  if (!au) {
    std::string known;
    for (const auto& [n, _] : units_) known += (known.empty() ? "" : " ") + std::to_string(n);
    throw InputError(where, field,
                     fmt::format("unknown action unit {} in \"{}\"; {} defines AUs {}", ref.number,
                                 ref.code, file_, known));
  }
  if (ref.side != 0 && !au->sided)
    throw InputError(where, field,
                     fmt::format("AU{} ({}) acts on the midline and cannot be scored on one side "
                                 "(\"{}\"); drop the L/R prefix", au->number, au->name, ref.code));
  BoneDisplacements out{};
  const double f = ref.fraction();
  for (int b = 0; b < kBoneCount; ++b) {
    // Unilateral AU: only the scored side's muscle contracts; a midline bone sits
    // between the two muscles of the pair, so it gets half.
    double mask = 1.0;
    if (ref.side != 0) {
      const int s = bone_side(b);
      mask = s == 0 ? 0.5 : (s == ref.side ? 1.0 : 0.0);
    }
    out[b] = au->displacement[b] * (f * mask);
  }
  return out;
}

BoneDisplacements ActionUnitTable::action_unit(std::string_view code) const {
  const SourceLocation none{};
  return displacement(parse_action_unit_code(code, none, "action_unit"), none, "action_unit");
}

ActionUnitTable ActionUnitTable::parse(std::string_view text, const std::string& file) {
  ActionUnitTable t;
  t.file_ = file;
  t.text_ = std::string(text);
  const toml::table doc = tt::parse(text, file);
  for (const auto& [key, node] : doc) {
    const std::string k(key.str());
    const SourceLocation where = tt::location(file, node);
    // Top-level keys are AU tables named "AU<number>".
    int number = 0;
    try {
      const ActionUnitRef r = parse_action_unit_code(k, where, k);
      if (!k.starts_with("AU") || r.side != 0 || r.code.back() < '0' || r.code.back() > '9')
        throw std::invalid_argument("");
      number = r.number;
    } catch (const std::exception&) {
      throw InputError(where, k, "expected an action unit table named AU<number>, e.g. [AU12]");
    }
    const toml::table* au_table = node.as_table();
    if (!au_table) throw InputError(where, k, "expected a table [" + k + "]");
    ActionUnit au;
    au.number = number;
    au.where = where;
    for (const auto& [field_key, value] : *au_table) {
      const std::string f(field_key.str());
      const std::string field = k + "." + f;
      if (f == "name") {
        if (!value.is_string()) throw InputError(tt::location(file, value), field, "expected a string");
        au.name = value.as_string()->get();
      } else if (f == "sided") {
        if (!value.is_boolean()) throw InputError(tt::location(file, value), field, "expected true or false");
        au.sided = value.as_boolean()->get();
      } else if (auto bone = bone_index(f)) {
        // "bone.name" = [dx, dy, dz] in face units at full intensity.
        const toml::array* a = value.as_array();
        if (!a || a->size() != 3)
          throw InputError(tt::location(file, value), field,
                           "expected [dx, dy, dz] in face units (1 = inter-pupillary distance)");
        Vec3 d;
        for (int c = 0; c < 3; ++c) {
          d[c] = tt::number(*a->get(c), file, field);
          if (!std::isfinite(d[c]) || std::abs(d[c]) > 1.0)
            throw InputError(tt::location(file, *a->get(c)), field,
                             "expected a finite displacement in [-1, 1] face units");
        }
        au.displacement[*bone] = d;
      } else {
        throw InputError(tt::location(file, value), field,
                         "unknown key; expected name, sided or one of the 21 bone names "
                         "(e.g. \"lip.corner.l\")");
      }
    }
    if (au.name.empty()) throw InputError(where, k + ".name", "every AU needs its FACS name");
    t.units_[number] = std::move(au);
  }
  if (t.units_.empty()) throw InputError({file, 0, 0}, "", "the AU table defines no action units");
  return t;
}

const ActionUnitTable& ActionUnitTable::builtin() {
  static const ActionUnitTable table = [] {
    auto text = embedded_file("action_units.toml");
    if (!text) throw std::runtime_error("built-in action_units.toml is missing from the build");
    return parse(*text, "action_units.toml");
  }();
  return table;
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path.string(), 0, 0}, "", "cannot open the file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ActionUnitTable ActionUnitTable::load(const std::filesystem::path& file) {
  return parse(read_text_file(file), file.string());
}

}  // namespace facefarm::anim
