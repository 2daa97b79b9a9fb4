#pragma once
// The emotion table (anim/data/emotions.toml or a user file): each emotion is a FACS
// prototype (AUs with intensity letters) plus a timing (t_d, t_s) per bone coordinate.
// An emotion's displacement u per bone coordinate is the intensity-weighted sum of its
// AUs' displacements (face units); its timing comes from ordered rules (defaults, then
// region / group / side / coordinate / bone rules, later rules win).
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "anim/model/animation_spec.h"
#include "anim/model/bones.h"
#include "anim/model/facs.h"
#include "anim/model/trajectory.h"

namespace facefarm::anim {

inline constexpr std::array<char, 3> kCoordinateNames = {'x', 'y', 'z'};

// The paper's two initiating regions: eyes = groups 1, 2, 5, 6 (brows, upper and lower
// lids, cheek1); mouth = groups 3, 4, 7, 8 (lip corners, cheek2, lips, jaw).
enum class Region { eyes, mouth };
Region bone_region(int bone);
const char* region_name(Region r);

// "joy.lip.corner.l.z": the field name every message about one coordinate uses.
std::string coordinate_field(const std::string& emotion, int bone, int coordinate);

// Per bone, per coordinate (x, y, z) trajectory parameters.
using CoordinateTable = std::array<std::array<TrajectoryParams, 3>, kBoneCount>;
using CoordinateWhere = std::array<std::array<SourceLocation, 3>, kBoneCount>;

struct Emotion {
  std::string name;
  std::vector<ActionUnitRef> action_units;  // the prototype, e.g. 6C 12E 25B
  CoordinateTable coord{};                  // t_d, t_s (normalised), u (face units)
  CoordinateWhere where{};                  // what last set each coordinate, for messages
  SourceLocation location;                  // the [emotion] table
};

// The intensity-weighted sum of the AUs' displacements (face units).
BoneDisplacements action_unit_sum(const std::vector<ActionUnitRef>& aus,
                                  const ActionUnitTable& table, const SourceLocation& where,
                                  const std::string& field);

class EmotionTable {
 public:
  // Parses TOML text (`file` names it in messages); AUs resolve against `aus`.
  // Throws InputError naming emotion, bone and coordinate for invalid timing.
  static EmotionTable parse(std::string_view text, const std::string& file,
                            const ActionUnitTable& aus);
  static EmotionTable builtin(const ActionUnitTable& aus);  // anim/data/emotions.toml
  static EmotionTable load(const std::filesystem::path& file, const ActionUnitTable& aus);

  const std::map<std::string, Emotion>& emotions() const { return emotions_; }
  // nullptr if unknown.
  const Emotion* find(const std::string& name) const;
  // Like find, but throws InputError(where, field) listing the known names.
  const Emotion& get(const std::string& name, const SourceLocation& where,
                     const std::string& field) const;

  // Applies one scene override to the emotion it names (or to all for emotion == ""):
  // t_d / t_s / u replace the table values of every bone coordinate the override
  // selects (scope all / group / bone, coordinate x / y / z / all). Driving a group =
  // one (t_d, t_s) for all its bones, each keeping its own u. Validates the result.
  void apply_override(const TimingOverrideSpec& o);
  // The paper's group driving (Fig. 5): every bone of group 1..8 gets one (t_d, t_s)
  // for all three coordinates, keeping its own u. Same as a group override.
  void drive_group(const std::string& emotion, int group, double t_d, double t_s,
                   const SourceLocation& where = {});

  // A canonical dump of every value (for tables_hash and tests).
  std::string canonical_text() const;
  const std::string& file() const { return file_; }

 private:
  std::map<std::string, Emotion> emotions_;
  std::string file_;
};

// The (bone, coordinate) pairs an override / rule selects.
struct CoordinateSelection {
  std::array<std::array<bool, 3>, kBoneCount> on{};
  int count() const;
};
// scope "all" | "group" (name "1".."8") | "bone" (name = bone name); coordinate "" (all),
// "x", "y", "z". Throws InputError for an unknown group or bone.
CoordinateSelection select_coordinates(const std::string& scope, const std::string& name,
                                       const std::string& coordinate,
                                       const SourceLocation& where, const std::string& field);

// Sets t_d / t_s / u of every selected coordinate of `table` (the given optionals), then
// validates those coordinates with fields "<label>.<bone>.<coord>" at `where`.
void apply_to_selection(CoordinateTable& table, CoordinateWhere* where_table,
                        const CoordinateSelection& sel, const TimingOverrideSpec& o,
                        const std::string& label);

}  // namespace facefarm::anim
