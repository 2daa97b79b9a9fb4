#include "anim/calibrate/calibrate.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>

#include <fmt/format.h>

#include "anim/core/atomic_file.h"
#include "anim/core/geometry.h"
#include "anim/import/mesh_io.h"
#include "anim/model/embedded_data.h"
#include "anim/model/table_toml.h"

namespace facefarm::anim {

namespace tt = table_toml;

// ---------------------------------------------------------------------------------------
// The mapping file

ShapeMapping parse_shape_mapping(std::string_view text, const std::string& file) {
  ShapeMapping m;
  m.file = file;
  const toml::table doc = tt::parse(text, file);
  std::map<int, AuShapeEntry> by_number;
  for (const auto& [key, node] : doc) {
    const std::string k(key.str());
    const SourceLocation where = tt::location(file, node);
    const toml::table* t = node.as_table();
    int number = 0;
    const bool named = k.size() > 2 && k.starts_with("AU") && k.size() <= 5 &&
                       k.find_first_not_of("0123456789", 2) == std::string::npos;
    if (!named || !t) throw InputError(where, k, "expected an action unit table named AU<number>, e.g. [AU12]");
    number = std::stoi(k.substr(2));
    AuShapeEntry e;
    e.number = number;
    e.where = where;
    bool has_shapes = false;
    for (const auto& [fk, value] : *t) {
      const std::string f(fk.str()), field = k + "." + f;
      const SourceLocation at = tt::location(file, value);
      if (f == "name") {
        if (!value.is_string()) throw InputError(at, field, "expected a string (the FACS name)");
        e.name = value.as_string()->get();
      } else if (f == "sided") {
        if (!value.is_boolean()) throw InputError(at, field, "expected true or false");
        e.sided = value.as_boolean()->get();
      } else if (f == "from_base") {
        if (!value.is_boolean()) throw InputError(at, field, "expected true or false");
        e.from_base = value.as_boolean()->get();
      } else if (f == "note") {
        if (!value.is_string()) throw InputError(at, field, "expected a string");
        e.note = value.as_string()->get();
      } else if (f == "shapes") {
        const toml::table* s = value.as_table();
        if (!s) throw InputError(at, field, "expected a table of shape name = weight, e.g. { mouthSmile_L = 1.0 }");
        has_shapes = true;
        for (const auto& [sk, w] : *s) {
          const SourceLocation wat = tt::location(file, w);
          const auto v = w.value<double>();
          if (!v || !std::isfinite(*v) || std::abs(*v) > 10)
            throw InputError(wat, field + "." + std::string(sk.str()), "expected a weight, a number in [-10, 10]");
          e.shapes.push_back({std::string(sk.str()), *v, wat});
        }
      } else {
        throw InputError(at, field, "unknown key; expected name, sided, shapes, from_base or note");
      }
    }
    if (e.name.empty()) throw InputError(where, k + ".name", "every AU needs its FACS name");
    if (e.from_base == (has_shapes && !e.shapes.empty()))
      throw InputError(where, k, "expected either shapes = { name = weight, ... } or from_base = true");
    by_number[number] = std::move(e);
  }
  if (by_number.empty()) throw InputError({file, 0, 0}, "", "the mapping defines no action units");
  for (auto& [n, e] : by_number) m.entries.push_back(std::move(e));
  return m;
}

ShapeMapping load_shape_mapping(const std::filesystem::path& file) {
  return parse_shape_mapping(read_text_file(file), file.string());
}

const ShapeMapping& ict_shape_mapping() {
  static const ShapeMapping m = [] {
    auto text = embedded_file("ict_au_shapes.toml");
    if (!text) throw std::runtime_error("built-in ict_au_shapes.toml is missing from the build");
    return parse_shape_mapping(*text, "ict_au_shapes.toml");
  }();
  return m;
}

// ---------------------------------------------------------------------------------------
// Shapes and sites

namespace {

// A bone site as barycentric weights over head vertices (one vertex with weight 1 for a
// landmark given by index).
struct Site {
  std::vector<std::pair<int, double>> vertex_weights;
};

// The displacement of every head vertex for one shape, file units.
using ShapeDeltas = std::vector<Vec3>;

class ShapeSet {
 public:
  ShapeSet(const CalibrationOptions& o, const ImportedMesh& head) : head_(head) {
    const bool gltf_file = !o.shapes.empty() && o.shapes.extension() != "" && !std::filesystem::is_directory(o.shapes);
    if (o.shapes.empty() || gltf_file) {
      if (o.shapes.empty() && head.morph_targets.empty())
        throw InputError(o.face.where, "face.mesh",
                         "the head has no morph targets; give the expression shapes with " + o.shapes_field +
                             " DIR|FILE.gltf");
      if (!o.shapes.empty()) {
        const ImportedMesh g = read_gltf(o.shapes);
        check_topology(g, o.shapes);
        targets_ = g.morph_targets;
      } else {
        targets_ = head.morph_targets;
      }
      description_ = fmt::format("{} glTF morph targets of {}", targets_.size(),
                                 (o.shapes.empty() ? o.face.mesh_path : o.shapes).generic_string());
    } else {
      if (!std::filesystem::is_directory(o.shapes))
        throw InputError(o.shapes_where.file.empty() ? SourceLocation{o.shapes.string(), 0, 0} : o.shapes_where,
                         o.shapes_field, "expected a folder of OBJ shapes or a .gltf/.glb file, got " + o.shapes.string());
      dir_ = o.shapes;
      int count = 0;
      for (const auto& e : std::filesystem::directory_iterator(dir_)) count += e.path().extension() == ".obj";
      description_ = fmt::format("{} OBJ shapes in {}", count, dir_.generic_string());
    }
  }

  // The deltas of shape `name`; throws InputError at `where` when the set lacks it.
  const ShapeDeltas& get(const std::string& name, const SourceLocation& where) {
    if (auto it = cache_.find(name); it != cache_.end()) return it->second;
    ShapeDeltas d;
    if (!dir_.empty()) {
      const std::filesystem::path file = dir_ / (name + ".obj");
      if (!std::filesystem::is_regular_file(file))
        throw InputError(where, "shapes." + name,
                         fmt::format("no shape \"{}\": expected the file {}", name, file.generic_string()));
      const ImportedMesh s = read_obj(file);
      check_topology(s, file);
      d.resize(s.positions.size());
      for (std::size_t v = 0; v < d.size(); ++v) d[v] = s.positions[v] - head_.positions[v];
    } else {
      const ImportedMesh::MorphTarget* t = nullptr;
      for (const auto& m : targets_) t = m.name == name ? &m : t;
      if (!t) {
        std::string known;
        for (const auto& m : targets_) known += (known.empty() ? "" : ", ") + m.name;
        throw InputError(where, "shapes." + name, fmt::format("no morph target \"{}\"; the glTF has: {}", name, known));
      }
      d = t->deltas;
    }
    return cache_.emplace(name, std::move(d)).first->second;
  }
  const std::string& description() const { return description_; }

 private:
  // A shape must be the head with moved vertices: same vertex count, same faces.
  void check_topology(const ImportedMesh& s, const std::filesystem::path& file) const {
    if (s.positions.size() != head_.positions.size())
      throw InputError({file.string(), 0, 0}, "topology",
                       fmt::format("{} vertices, but the head {} has {}: expected the head's topology",
                                   s.positions.size(), head_.file.generic_string(), head_.positions.size()));
    if (s.face_sizes != head_.face_sizes || s.face_indices != head_.face_indices) {
      std::size_t f = 0, k = 0;
      while (f < s.face_sizes.size() && f < head_.face_sizes.size() && s.face_sizes[f] == head_.face_sizes[f] &&
             std::equal(s.face_indices.begin() + k, s.face_indices.begin() + k + s.face_sizes[f],
                        head_.face_indices.begin() + k))
        k += s.face_sizes[f++];
      throw InputError({file.string(), 0, 0}, "topology",
                       fmt::format("face {} (0-based) differs from the head {}'s: expected the head's topology", f,
                                   head_.file.generic_string()));
    }
  }

  const ImportedMesh& head_;
  std::filesystem::path dir_;
  std::vector<ImportedMesh::MorphTarget> targets_;
  std::map<std::string, ShapeDeltas> cache_;
  std::string description_;
};

// The closest point of the head's surface (every face, fan-triangulated) to p.
Site closest_surface_site(const ImportedMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  Site site;
  for (std::size_t f = 0, k = 0; f < m.face_sizes.size(); k += m.face_sizes[f++]) {
    for (int j = 1; j + 1 < m.face_sizes[f]; ++j) {
      const int a = m.face_indices[k], b = m.face_indices[k + j], c = m.face_indices[k + j + 1];
      const Vec3 w = closest_point_barycentric(p, m.positions[a], m.positions[b], m.positions[c]);
      const double d = length(p - (m.positions[a] * w.x + m.positions[b] * w.y + m.positions[c] * w.z));
      if (d < best) best = d, site.vertex_weights = {{a, w.x}, {b, w.y}, {c, w.z}};
    }
  }
  return site;
}

double norm63(const BoneDisplacements& d) {
  double s = 0;
  for (const auto& v : d) s += dot(v, v);
  return std::sqrt(s);
}

// The face frame mirrors x -> -x: bone b's mirror image as seen from its mirror bone.
BoneDisplacements mirrored(const BoneDisplacements& d) {
  BoneDisplacements m{};
  for (int b = 0; b < kBoneCount; ++b) {
    const Vec3 v = d[mirror_bone(b)];
    m[b] = {-v.x, v.y, v.z};
  }
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Measurement

namespace {

// The shapes are in an imported head's topology: any other face.source is refused, located.
void require_imported_head(const CalibrationOptions& o) {
  if (o.face.source != "obj" && o.face.source != "gltf")
    throw InputError(o.face.where, "face.source",
                     "calibrate needs an imported head (source = \"obj\" or \"gltf\") whose topology the shapes share");
}

}  // namespace

Calibration calibrate(const CalibrationOptions& o) {
  require_imported_head(o);
  const ShapeMapping mapping = o.mapping ? load_shape_mapping(*o.mapping) : ict_shape_mapping();
  const ActionUnitTable base = o.base_table ? ActionUnitTable::load(*o.base_table) : ActionUnitTable::builtin();
  const FaceModel model = import_face(o.face);  // validates the head; gives the face unit
  const ImportedMesh head = o.face.source == "gltf" ? read_gltf(o.face.mesh_path) : read_obj(o.face.mesh_path);
  const AxisConversion axes = axis_conversion(o.face);

  Calibration c;
  c.reference_length_m = model.reference_length_m;
  c.mapping_file = mapping.file;
  c.base_file = base.file();

  // The bone sites: the same landmarks, in the same precedence, as the importer's.
  const LandmarkSource lm = read_landmarks(o.face);
  std::array<Site, kBoneCount> sites;
  for (int b = 0; b < kBoneCount; ++b) {
    if (lm.vertex[b] >= 0) {
      int v = lm.vertex[b];
      if (!head.file_vertex_to_welded.empty()) v = head.file_vertex_to_welded.at(v);
      sites[b].vertex_weights = {{v, 1.0}};
      c.sites[b] = fmt::format("vertex {}", lm.vertex[b]);
    } else {
      sites[b] = closest_surface_site(head, lm.position[b]);
      const Vec3& p = lm.position[b];
      c.sites[b] = fmt::format("surface point nearest [{:g}, {:g}, {:g}]", p.x, p.y, p.z);
    }
  }

  ShapeSet shapes(o, head);
  c.shapes_description = shapes.description();
  for (const AuShapeEntry& e : mapping.entries) {
    AuMeasurement m;
    m.number = e.number;
    m.name = e.name;
    m.sided = e.sided;
    m.note = e.note;
    const ActionUnit* b = base.find(e.number);
    if (e.from_base) {
      if (!b)
        throw InputError(e.where, "AU" + std::to_string(e.number) + ".from_base",
                         fmt::format("the base table {} has no AU{}", base.file(), e.number));
      m.displacement = b->displacement;
      m.source = "kept from " + base.file() + " (no scan)";
    } else {
      m.measured = true;
      for (const auto& s : e.shapes) {
        const ShapeDeltas& d = shapes.get(s.name, s.where);
        m.source += (m.source.empty() ? "" : " + ") + (s.weight == 1.0 ? "" : fmt::format("{:g} x ", s.weight)) + s.name;
        for (int bone = 0; bone < kBoneCount; ++bone) {
          Vec3 sum;
          for (const auto& [v, w] : sites[bone].vertex_weights) sum += d[v] * w;
          m.displacement[bone] += axes.apply(sum) * (s.weight / c.reference_length_m);
        }
      }
      const BoneDisplacements mir = mirrored(m.displacement);
      BoneDisplacements diff{};
      for (int bone = 0; bone < kBoneCount; ++bone) diff[bone] = m.displacement[bone] - mir[bone];
      const double size = norm63(m.displacement);
      m.asymmetry = size > 0 ? 0.5 * norm63(diff) / size : 0;
      if (o.symmetrize)
        for (int bone = 0; bone < kBoneCount; ++bone) m.displacement[bone] = (m.displacement[bone] + mir[bone]) * 0.5;
    }
    m.cosine_to_base = m.size_ratio_to_base = std::numeric_limits<double>::quiet_NaN();
    if (b) {
      double ab = 0;
      for (int bone = 0; bone < kBoneCount; ++bone) ab += dot(m.displacement[bone], b->displacement[bone]);
      const double na = norm63(m.displacement), nb = norm63(b->displacement);
      if (na > 0 && nb > 0) m.cosine_to_base = ab / (na * nb), m.size_ratio_to_base = na / nb;
    }
    c.units.push_back(std::move(m));
  }
  // AUs of the base table that the mapping leaves out stay available to scenes.
  for (const auto& [n, au] : base.units()) {
    bool listed = false;
    for (const auto& u : c.units) listed |= u.number == n;
    if (listed) continue;
    AuMeasurement m;
    m.number = n;
    m.name = au.name;
    m.sided = au.sided;
    m.displacement = au.displacement;
    m.source = "kept from " + base.file() + " (not in the mapping)";
    m.cosine_to_base = 1, m.size_ratio_to_base = 1;
    c.units.push_back(std::move(m));
  }
  std::sort(c.units.begin(), c.units.end(), [](const auto& a, const auto& b) { return a.number < b.number; });
  return c;
}

std::vector<ScannedActionUnit> scanned_action_units(const CalibrationOptions& o) {
  require_imported_head(o);
  const ShapeMapping mapping = o.mapping ? load_shape_mapping(*o.mapping) : ict_shape_mapping();
  const ImportedMesh head = o.face.source == "gltf" ? read_gltf(o.face.mesh_path) : read_obj(o.face.mesh_path);
  const AxisConversion axes = axis_conversion(o.face);
  ShapeSet shapes(o, head);
  std::vector<ScannedActionUnit> out;
  for (const AuShapeEntry& e : mapping.entries) {
    if (e.from_base) continue;
    ScannedActionUnit u{e.number, e.sided, std::vector<Vec3>(head.positions.size())};
    for (const auto& s : e.shapes) {
      const ShapeDeltas& d = shapes.get(s.name, s.where);
      for (std::size_t v = 0; v < d.size(); ++v) u.displacement_m[v] += axes.apply(d[v]) * s.weight;
    }
    out.push_back(std::move(u));
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Output

namespace {

// Rounded to the table's precision, with no "-0.0000".
std::string fixed4(double v) {
  const double r = std::round(v * 1e4) / 1e4;
  return fmt::format("{:7.4f}", r == 0 ? 0.0 : r);
}

void comment_lines(std::string& out, const std::string& text) {
  std::size_t i = 0;
  while (i <= text.size() && !text.empty()) {
    const std::size_t nl = std::min(text.find('\n', i), text.size());
    const std::string line = text.substr(i, nl - i);
    out += line.empty() ? "#\n" : "# " + line + "\n";
    i = nl + 1;
  }
}

}  // namespace

std::string format_action_unit_table(const Calibration& c, const CalibrationOptions& o) {
  std::string out;
  out += "# facefarm Action Unit table, measured by `facefarm calibrate` from expression shapes\n";
  out += "# of a head (regenerate it with the command below; comments are the mapping's notes).\n#\n";
  if (!o.command_line.empty()) out += "# Command: " + o.command_line + "\n";
  out += fmt::format("# Head:    {} ({} mm between the eyeball centres = 1 face unit)\n",
                     o.face.mesh_path.lexically_normal().generic_string(), fmt::format("{:.2f}", c.reference_length_m * 1000));
  out += "# Shapes:  " + c.shapes_description + "\n";
  out += "# Mapping: " + c.mapping_file + " (AU -> shapes and weights)\n";
  out += "# Base:    " + c.base_file + " (AUs without a scan are kept from it)\n";
  out += fmt::format("# Sites:   the head's 21 bone landmarks, where the rig puts its bones{}:\n",
                     o.face.landmarks_file.empty() ? "" : " (" + o.face.landmarks_file.generic_string() + ")");
  for (int b = 0; b < kBoneCount; ++b) out += fmt::format("#   {:<13} {}\n", kBoneNames[b], c.sites[b]);
  out += fmt::format("# Each AU is the weighted sum of its shapes' displacements at the sites{}.\n",
                     o.symmetrize ? ", averaged with its mirror image (left/right symmetric)" : "");
  out += "#\n"
         "# Format (the scene key animation.action_units_table takes a file like this):\n"
         "#   [AU<number>]\n"
         "#   name  = \"FACS descriptor\"\n"
         "#   sided = true | false        # may the AU be scored on one side (L12, R12)?\n"
         "#   \"bone.name\" = [dx, dy, dz]  # displacement at full intensity (FACS E)\n"
         "# Bones not listed do not move. Units are face units: 1 = the inter-pupillary\n"
         "# distance (0.016 ~ 1 mm on a 63 mm IPD). Axes are the face frame: +X = subject's\n"
         "# left, -Y = out of the face (forward), +Z = up. Intensity letters scale linearly:\n"
         "# A 0.2, B 0.4, C 0.6, D 0.8, E 1.0.\n";
  for (const AuMeasurement& m : c.units) {
    out += "\n";
    comment_lines(out, m.note);
    out += fmt::format("# AU{}: {}", m.number, m.source);
    if (m.measured) out += fmt::format("; left/right asymmetry of the scan {:.1f} %", 100 * m.asymmetry);
    out += "\n";
    out += fmt::format("[AU{}]\nname = \"{}\"\nsided = {}\n", m.number, m.name, m.sided ? "true" : "false");
    for (int b = 0; b < kBoneCount; ++b) {
      const Vec3& d = m.displacement[b];
      if (fixed4(d.x) == fixed4(0) && fixed4(d.y) == fixed4(0) && fixed4(d.z) == fixed4(0)) continue;
      out += fmt::format("{:<14} = [{}, {}, {}]\n", "\"" + std::string(kBoneNames[b]) + "\"", fixed4(d.x), fixed4(d.y),
                         fixed4(d.z));
    }
  }
  return out;
}

void print_calibration_report(const Calibration& c, std::ostream& out) {
  out << fmt::format("calibrate: {}; 1 face unit = {:.2f} mm\n", c.shapes_description, c.reference_length_m * 1000);
  out << fmt::format("{:<6} {:<26} {:>8} {:>7} {:>7}  {}\n", "AU", "name", "size mm", "cos", "ratio",
                     "largest bone motions (mm, face frame)  <- source");
  for (const AuMeasurement& m : c.units) {
    // The three bones that move most, in mm.
    std::array<int, kBoneCount> order;
    for (int b = 0; b < kBoneCount; ++b) order[b] = b;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return length(m.displacement[a]) > length(m.displacement[b]); });
    std::string largest;
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = m.displacement[order[k]] * (c.reference_length_m * 1000);
      if (length(d) < 0.05) break;
      largest += fmt::format("{}{} [{:.1f} {:.1f} {:.1f}]", k ? ", " : "", kBoneNames[order[k]], d.x, d.y, d.z);
    }
    out << fmt::format("AU{:<4} {:<26} {:>8.2f} {:>7.3f} {:>7.2f}  {}  <- {}\n", m.number, m.name,
                       norm63(m.displacement) * c.reference_length_m * 1000, m.cosine_to_base, m.size_ratio_to_base,
                       largest, m.source);
  }
  out << "cos, ratio: against the base table " << c.base_file
      << " (cosine of the 21 bones' displacements, size |measured| / |base|)\n";
}

void run_calibrate(const CalibrationOptions& o, const std::filesystem::path& out_file, std::ostream& report) {
  const Calibration c = calibrate(o);
  const std::string text = format_action_unit_table(c, o);
  ActionUnitTable::parse(text, out_file.string());  // what we write must load
  write_file_atomically(out_file, [&](std::ostream& f) { f << text; });
  print_calibration_report(c, report);
}

}  // namespace facefarm::anim
