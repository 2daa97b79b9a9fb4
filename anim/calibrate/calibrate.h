#pragma once
// `facefarm calibrate`: an Action Unit table measured from expression shapes of a head.
// Each shape (an OBJ file with the head's topology, or a glTF morph target) is sampled at
// the head's 21 bone sites, the landmarks the rig puts its bones on (a vertex index, or
// the closest point of the surface to a landmark position); an AU is the weighted sum of
// its shapes (an AU -> shapes mapping file, ICT-FaceKit's table by default); the result
// is written in the format of anim/data/action_units.toml: face units (1 = the head's
// inter-pupillary distance) in the face frame (+X subject's left, -Y out of the face,
// +Z up). AUs the mapping does not measure are copied from a base table.
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "anim/core/input_error.h"
#include "anim/model/facs.h"
#include "anim/rig/face_spec.h"

namespace facefarm::anim {

// One AU of a mapping file: [AU12] name, sided, shapes = { mouthSmile_L = 1.0, ... }, or
// from_base = true (kept from the base table, no scan); note = comment for the table.
struct AuShapeEntry {
  struct Shape {
    std::string name;      // file stem / morph target name
    double weight = 1.0;   // the shape's share of the AU at intensity E
    SourceLocation where;  // the key in the mapping file
  };
  int number = 0;
  std::string name;
  bool sided = true;
  std::vector<Shape> shapes;
  bool from_base = false;
  std::string note;  // written as comment lines above the AU
  SourceLocation where;
};

struct ShapeMapping {
  std::vector<AuShapeEntry> entries;  // in AU-number order
  std::string file;
};
// Parses a mapping file; throws InputError (file:line:col, field) on bad content.
ShapeMapping parse_shape_mapping(std::string_view text, const std::string& file);
ShapeMapping load_shape_mapping(const std::filesystem::path& file);
// ICT-FaceKit's FACS table (anim/data/ict_au_shapes.toml, compiled in).
const ShapeMapping& ict_shape_mapping();

struct CalibrationOptions {
  FaceSpec face;                       // the head the shapes belong to (source obj or gltf)
  std::filesystem::path shapes;        // folder of NAME.obj, or a .gltf/.glb; empty = the head's own morph targets
  std::optional<std::filesystem::path> mapping;     // default: ict_shape_mapping()
  std::optional<std::filesystem::path> base_table;  // default: the built-in AU table
  bool symmetrize = true;  // average each bone with its mirror image (scans are never exactly symmetric)
  std::string command_line;  // for the provenance header
  // Where the shapes were given, for messages: the CLI's --shapes, or a scene key.
  std::string shapes_field = "--shapes";
  SourceLocation shapes_where;  // empty file: the shapes path itself
};

struct AuMeasurement {
  int number = 0;
  std::string name;
  bool sided = true;
  bool measured = false;             // false: copied from the base table
  std::string source;                // "mouthSmile_L + mouthSmile_R", or the base table
  std::string note;
  BoneDisplacements displacement{};  // face units, intensity E
  double asymmetry = 0;              // |d - mirror(d)| / |d| before symmetrising
  // Against the base table's AU of the same number (NaN when it has none): cosine of the
  // two 63-vectors and size ratio |measured| / |base|.
  double cosine_to_base = 0, size_ratio_to_base = 0;
};

struct Calibration {
  std::vector<AuMeasurement> units;  // AU-number order
  double reference_length_m = 0;     // the head's inter-pupillary distance
  std::array<std::string, kBoneCount> sites;  // "vertex 3646" or "surface point near [x, y, z]"
  std::string shapes_description;             // "47 OBJ shapes in DIR" / "12 morph targets of FILE"
  std::string mapping_file, base_file;
};

// One measured AU of the mapping over the whole head: every vertex's scanned displacement
// at intensity E, the weighted sum of its shapes (metres, face frame, the head file's
// vertex order: ImportedMesh::positions, welded for glTF; not symmetrised).
struct ScannedActionUnit {
  int number = 0;
  bool sided = true;
  std::vector<Vec3> displacement_m;
};
// Every AU of the mapping that has shapes (from_base entries left out). Same loaders and
// InputErrors as calibrate(): a face.source other than obj / gltf, bad mapping, missing
// shape, unreadable file, topology mismatch.
std::vector<ScannedActionUnit> scanned_action_units(const CalibrationOptions& options);

// Measures every AU of the mapping. Throws InputError for a bad mapping, a shape the
// mapping names but the set lacks, an unreadable shape file or a topology mismatch.
Calibration calibrate(const CalibrationOptions& options);
// The table as TOML text (the format of anim/data/action_units.toml), with a provenance
// header; values rounded to 1e-4 face units (~6 um).
std::string format_action_unit_table(const Calibration& c, const CalibrationOptions& options);
// Per AU: the source shapes, the largest bone motions in mm, the comparison with the base.
void print_calibration_report(const Calibration& c, std::ostream& out);
// calibrate + write `out_file` (through a temporary, renamed when complete) + report.
void run_calibrate(const CalibrationOptions& options, const std::filesystem::path& out_file, std::ostream& report);

}  // namespace facefarm::anim
