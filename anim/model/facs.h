#pragma once
// FACS Action Units as bone displacements: the AU table (anim/data/action_units.toml or a
// user file) gives, per AU, the displacement of every bone it moves at full intensity,
// in face units (1 = inter-pupillary distance) in the face frame (+X subject's left,
// -Y out of the face, +Z up). An AU reference such as "L12C" scales and masks it.
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "anim/model/bones.h"
#include "anim/core/input_error.h"
#include "anim/core/vec3.h"

namespace facefarm::anim {

// One offset per bone, index order = kBoneNames; face units.
using BoneDisplacements = std::array<Vec3, kBoneCount>;

struct ActionUnit {
  int number = 0;            // FACS number: 12
  std::string name;          // FACS descriptor: "Lip Corner Puller"
  bool sided = true;         // may be scored unilaterally (L12 / R12)
  BoneDisplacements displacement{};  // at full intensity (E), face units
  SourceLocation where;      // the [AU12] table, for messages
};

// A scored AU: "12", "12C", "L12", "R12B" (side prefix L/R = subject's left/right,
// FACS intensity letter A-E).
struct ActionUnitRef {
  int number = 0;
  int side = 0;          // 0 both sides, +1 subject's left only, -1 right only
  char intensity = 'E';  // 'A'..'E'; no letter = 'E' (the table's full displacement)
  std::string code;      // as written
  double fraction() const;
};

// FACS intensity letter -> fraction of the full (E) displacement. FACS scores intensity
// on an ordinal five-step scale, A trace, B slight, C marked/pronounced, D severe/extreme,
// E maximum; we map the steps linearly, A 0.2, B 0.4, C 0.6, D 0.8, E 1.0, so E is the
// table's displacement and equal letter steps are equal displacement steps.
double intensity_fraction(char letter);

// Parses an AU code; throws InputError(where, field, ...) on a malformed code.
ActionUnitRef parse_action_unit_code(std::string_view code, const SourceLocation& where,
                                     const std::string& field);

class ActionUnitTable {
 public:
  // Parses TOML text; `file` names it in messages. Throws InputError on bad content.
  static ActionUnitTable parse(std::string_view text, const std::string& file);
  // The built-in anim/data/action_units.toml.
  static const ActionUnitTable& builtin();
  // A user's file (the scene key animation.action_units_table).
  static ActionUnitTable load(const std::filesystem::path& file);

  const std::map<int, ActionUnit>& units() const { return units_; }
  const ActionUnit* find(int number) const;

  // The displacements of a scored AU: table displacement x intensity fraction, masked to
  // one side for L/R (midline bones get half: one of the two paired muscles acts).
  // Throws InputError for an unknown AU or a side prefix on an AU that is not sided.
  BoneDisplacements displacement(const ActionUnitRef& ref, const SourceLocation& where,
                                 const std::string& field) const;
  // Convenience: displacement(parse_action_unit_code(code)).
  BoneDisplacements action_unit(std::string_view code) const;

  const std::string& file() const { return file_; }
  const std::string& text() const { return text_; }

 private:
  std::map<int, ActionUnit> units_;
  std::string file_;
  std::string text_;
};

// Reads a whole text file; throws InputError naming `path` if it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace facefarm::anim
