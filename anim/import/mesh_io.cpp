#include "anim/import/mesh_io.h"
#include "anim/core/geometry.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "anim/rig/rig.h"


namespace facefarm::anim {

namespace {

[[noreturn]] void fail_at(const std::filesystem::path& file, int line, const std::string& field,
                          const std::string& what) {
  throw InputError({file.string(), line, 0}, field, what);
}

// ---------------------------------------------------------------------------------------
// OBJ

// Splits a line into whitespace-separated tokens (views into the line).
std::vector<std::string_view> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

double parse_double(std::string_view t, const std::filesystem::path& file, int line,
                    const std::string& field) {
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
    fail_at(file, line, field, "expected a finite number, got \"" + std::string(t) + "\"");
  return v;
}

// OBJ index (1-based, or negative = relative to the end) -> 0-based, range-checked.
int resolve_index(std::string_view t, int count, const std::filesystem::path& file, int line,
                  const char* what) {
  long v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size() || v == 0)
    fail_at(file, line, "f", std::string("expected a non-zero ") + what + " index, got \"" +
                                 std::string(t) + "\"");
  const long i = v > 0 ? v - 1 : count + v;
  if (i < 0 || i >= count)
    fail_at(file, line, "f",
            std::string(what) + " index " + std::to_string(v) + " out of range (the file has " +
                std::to_string(count) + " " + (std::string_view(what) == "vertex" ? "vertices" : std::string(what) + "s") +
                " so far)");
  return static_cast<int>(i);
}


}  // namespace

void check_face_geometry(const ImportedMesh& m) {
  Vec3 lo = m.positions.front(), hi = lo;
  for (const Vec3& p : m.positions)
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  const double min_area = 1e-14 * std::max(1e-300, dot(hi - lo, hi - lo));
  const bool obj = !m.face_lines.empty();
  auto where = [&](std::size_t f) {
    return obj ? std::string("f") : fmt::format("faces[{}]", f);
  };
  std::unordered_map<std::uint64_t, int> edge_faces;
  std::size_t start = 0;
  for (std::size_t f = 0; f < m.face_sizes.size(); ++f) {
    const int n = m.face_sizes[f];
    const int line = obj ? m.face_lines[f] : 0;
    Vec3 newell;  // twice the polygon's vector area
    for (int k = 0; k < n; ++k)
      newell += cross(m.positions[m.face_indices[start + k]], m.positions[m.face_indices[start + (k + 1) % n]]);
    if (!(0.5 * length(newell) > min_area))
      fail_at(m.file, line, where(f), "a face of zero area (its corners are collinear or coincide)");
    for (int k = 0; k < n; ++k) {
      const int a = m.face_indices[start + k], b = m.face_indices[start + (k + 1) % n];
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
      if (++edge_faces[key] > 2)
        fail_at(m.file, line, where(f),
                fmt::format("the edge between vertices {} and {} joins more than two faces (non-manifold)",
                            std::min(a, b) + 1, std::max(a, b) + 1));
    }
    start += n;
  }
}

ImportedMesh read_obj(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail_at(file, 0, "mesh", "cannot open the OBJ file");
  ImportedMesh m;
  m.file = file;
  std::map<std::string, int> group_ids;
  int current_group = -1;
  bool have_usemtl = false;
  auto use_group = [&](const std::string& name, int line) {
    auto it = group_ids.find(name);
    if (it == group_ids.end()) {
      it = group_ids.emplace(name, static_cast<int>(m.group_names.size())).first;
      m.group_names.push_back(name);
      m.group_lines.push_back(line);
    }
    current_group = it->second;
  };
  bool any_uv_face = false, any_plain_face = false;
  std::string line_text;
  int line = 0;
  std::vector<int> fv, fuv;
  while (std::getline(in, line_text)) {
    ++line;
    const auto t = tokens(line_text);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string_view key = t[0];
    if (key == "v" || key == "vn") {
      if (t.size() < 4) fail_at(file, line, std::string(key), "expected 3 coordinates");
      const Vec3 p{parse_double(t[1], file, line, std::string(key)),
                   parse_double(t[2], file, line, std::string(key)),
                   parse_double(t[3], file, line, std::string(key))};
      (key == "v" ? m.positions : m.normals).push_back(p);
    } else if (key == "vt") {
      if (t.size() < 2) fail_at(file, line, "vt", "expected at least 1 texture coordinate");
      m.uvs.push_back(static_cast<float>(parse_double(t[1], file, line, "vt")));
      m.uvs.push_back(t.size() > 2 ? static_cast<float>(parse_double(t[2], file, line, "vt")) : 0.f);
    } else if (key == "usemtl") {
      if (t.size() < 2) fail_at(file, line, "usemtl", "expected a material name");
      have_usemtl = true;
      use_group(std::string(t[1]), line);
    } else if ((key == "g" || key == "o") && !have_usemtl) {
      // Groups name the parts only in files without materials.
      use_group(t.size() > 1 ? std::string(t[1]) : "default", line);
    } else if (key == "f") {
      if (t.size() < 4) fail_at(file, line, "f", "a face needs at least 3 vertices");
      fv.clear();
      fuv.clear();
      for (std::size_t k = 1; k < t.size(); ++k) {
        const std::string_view c = t[k];
        const auto s1 = c.find('/');
        fv.push_back(resolve_index(c.substr(0, s1), static_cast<int>(m.positions.size()), file, line,
                                   "vertex"));
        if (s1 != std::string_view::npos) {
          const auto rest = c.substr(s1 + 1);
          const auto s2 = rest.find('/');
          const auto uvt = rest.substr(0, s2);
          if (!uvt.empty())
            fuv.push_back(resolve_index(uvt, static_cast<int>(m.uvs.size() / 2), file, line,
                                        "texture-coordinate"));
          if (s2 != std::string_view::npos && !rest.substr(s2 + 1).empty())
            resolve_index(rest.substr(s2 + 1), static_cast<int>(m.normals.size()), file, line, "normal");
        }
      }
      // A polygon visits each vertex once (OpenSubdiv and triangulation rely on it) and
      // has at most 64 corners, the most the subdivider triangulates.
      if (fv.size() > 64)
        fail_at(file, line, "f", "a face has " + std::to_string(fv.size()) + " vertices; at most 64 are supported");
      for (std::size_t k = 0; k < fv.size(); ++k)
        for (std::size_t j = k + 1; j < fv.size(); ++j)
          if (fv[k] == fv[j])
            fail_at(file, line, "f", "a face uses vertex " + std::to_string(fv[k] + 1) +
                                         " twice (degenerate polygon)");
      if (!fuv.empty() && fuv.size() != fv.size())
        fail_at(file, line, "f", "either every corner of a face has a texture coordinate or none");
      if (current_group < 0) use_group("default", line);
      m.face_sizes.push_back(static_cast<int>(fv.size()));
      m.face_indices.insert(m.face_indices.end(), fv.begin(), fv.end());
      m.face_groups.push_back(current_group);
      m.face_lines.push_back(line);
      if (fuv.empty()) {
        any_plain_face = true;
        fuv.assign(fv.size(), -1);
      } else {
        any_uv_face = true;
      }
      m.face_uv_indices.insert(m.face_uv_indices.end(), fuv.begin(), fuv.end());
    }
    // Everything else (mtllib, s, l, p, curves) carries nothing the face needs.
  }
  if (m.face_sizes.empty()) fail_at(file, line, "f", "the OBJ file has no faces");
  check_face_geometry(m);
  if (!any_uv_face) {
    m.face_uv_indices.clear();
  } else if (any_plain_face) {
    // Faces without UVs get a shared (0, 0) so the face-varying channel stays complete.
    const int zero = static_cast<int>(m.uvs.size() / 2);
    m.uvs.insert(m.uvs.end(), {0.f, 0.f});
    for (int& i : m.face_uv_indices)
      if (i < 0) i = zero;
  }
  return m;
}


// ---------------------------------------------------------------------------------------
// Axes, landmarks, parts

AxisConversion axis_conversion(const FaceSpec& spec) {
  auto axis = [&](const std::string& s, const char* field) {
    const bool neg = !s.empty() && s[0] == '-';
    const char c = s.empty() ? 'z' : s.back();
    Vec3 a{c == 'x' ? 1.0 : 0.0, c == 'y' ? 1.0 : 0.0, c == 'z' ? 1.0 : 0.0};
    if (c != 'x' && c != 'y' && c != 'z') throw InputError(spec.where, field, "expected an axis such as \"+z\"");
    return neg ? -a : a;
  };
  AxisConversion a;
  a.z_axis = axis(spec.up_axis, "face.up_axis");
  const Vec3 forward = axis(spec.forward_axis, "face.forward_axis");
  if (std::abs(dot(forward, a.z_axis)) > 0.5)
    throw InputError(spec.where, "face.forward_axis",
                     "must be perpendicular to up_axis \"" + spec.up_axis + "\", got \"" + spec.forward_axis + "\"");
  a.y_axis = -forward;                      // the face looks along -Y
  a.x_axis = cross(a.y_axis, a.z_axis);     // right-handed: X = Y x Z (subject's left)
  a.scale = spec.units_to_metres;
  return a;
}

LandmarkSource read_landmarks(const FaceSpec& spec) {
  LandmarkSource out;
  out.vertex.fill(-2);  // -2 = not given
  if (!spec.landmarks_file.empty()) {
    const std::string fname = spec.landmarks_file.string();
    toml::table doc;
    try {
      doc = toml::parse_file(fname);
    } catch (const toml::parse_error& e) {
      throw InputError({fname, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column)},
                       "landmarks", std::string(e.description()));
    }
    const toml::table* table = doc["landmarks"].as_table();
    if (!table) throw InputError({fname, 1, 0}, "landmarks", "expected a [landmarks] table of bone = vertex index or [x, y, z]");
    for (const auto& [key, node] : *table) {
      const SourceLocation at{fname, static_cast<int>(node.source().begin.line),
                              static_cast<int>(node.source().begin.column)};
      const auto b = bone_index(key.str());
      if (!b) throw InputError(at, "landmarks." + std::string(key.str()), "unknown bone name; expected one of the 21 bones");
      if (auto i = node.value<std::int64_t>(); i && node.is_integer()) {
        if (*i < 0) throw InputError(at, "landmarks." + std::string(key.str()), "expected a vertex index >= 0");
        out.vertex[*b] = static_cast<int>(*i);
      } else if (const auto* arr = node.as_array(); arr && arr->size() == 3) {
        Vec3 p;
        for (int c = 0; c < 3; ++c) {
          auto v = (*arr)[c].value<double>();
          if (!v) throw InputError(at, "landmarks." + std::string(key.str()), "expected [x, y, z] numbers");
          p[c] = *v;
        }
        out.vertex[*b] = -1;
        out.position[*b] = p;
      } else {
        throw InputError(at, "landmarks." + std::string(key.str()),
                         "expected a vertex index (integer) or a position [x, y, z] in file units");
      }
      out.where[*b] = at;
    }
  }
  // Scene keys win over the sidecar file.
  for (const auto& [name, p] : spec.landmark_positions) {
    const auto b = bone_index(name);
    if (!b) throw InputError(spec.where, "face.landmarks." + name, "unknown bone name");
    out.vertex[*b] = -1;
    out.position[*b] = p;
    out.where[*b] = spec.where;
  }
  for (const auto& [name, v] : spec.landmark_vertices) {
    const auto b = bone_index(name);
    if (!b) throw InputError(spec.where, "face.landmarks." + name, "unknown bone name");
    out.vertex[*b] = v;
    out.where[*b] = spec.where;
  }
  for (int b = 0; b < kBoneCount; ++b)
    if (out.vertex[b] == -2)
      throw InputError(spec.landmarks_file.empty() ? spec.where : SourceLocation{spec.landmarks_file.string(), 0, 0},
                       "landmarks." + std::string(kBoneNames[b]),
                       "missing landmark for bone \"" + std::string(kBoneNames[b]) +
                           "\": give a vertex index or [x, y, z] in [face.landmarks] or the landmarks file");
  return out;
}

namespace {

bool is_eye_part(SurfacePart p) {
  return p == SurfacePart::Sclera || p == SurfacePart::Iris || p == SurfacePart::Pupil || p == SurfacePart::Cornea;
}

}  // namespace

FaceModel import_face(const FaceSpec& spec) {
  ImportedMesh raw = spec.source == "gltf" ? read_gltf(spec.mesh_path) : read_obj(spec.mesh_path);
  const AxisConversion axes = axis_conversion(spec);
  const int nv = static_cast<int>(raw.positions.size());
  const int nf = static_cast<int>(raw.face_sizes.size());
  std::vector<int> face_start(nf + 1, 0);
  for (int f = 0; f < nf; ++f) face_start[f + 1] = face_start[f] + raw.face_sizes[f];

  // Parts per face from the material map.
  std::vector<SurfacePart> group_part(raw.group_names.size(), SurfacePart::Skin);
  std::vector<char> group_dropped(raw.group_names.size(), 0);  // mapped to "none"
  if (!spec.part_map.empty()) {
    for (std::size_t g = 0; g < raw.group_names.size(); ++g) {
      const auto it = spec.part_map.find(raw.group_names[g]);
      if (it == spec.part_map.end()) {
        std::string known;
        for (const auto& n : raw.group_names) known += (known.empty() ? "" : ", ") + n;
        throw InputError({raw.file.string(), raw.group_lines[g], 0}, "face.parts",
                         "material \"" + raw.group_names[g] + "\" has no entry in [face.parts] (the file's materials: " +
                             known + ")");
      }
      if (it->second == "none") {
        group_dropped[g] = 1;
        continue;
      }
      if (!parse_surface_part(it->second, &group_part[g]))
        throw InputError(spec.where, "face.parts." + it->first, "unknown surface part \"" + it->second + "\"");
    }
  }

  // Per face: its part and whether it is left out; index ranges override materials.
  std::vector<SurfacePart> face_part(nf);
  std::vector<char> face_dropped(nf);
  for (int f = 0; f < nf; ++f) {
    face_part[f] = group_part[raw.face_groups[f]];
    face_dropped[f] = group_dropped[raw.face_groups[f]];
  }
  for (const auto& range : spec.part_ranges) {
    if (range.last >= nf)
      throw InputError(range.where, "face.part_ranges", "face index " + std::to_string(range.last) +
                                                            " out of range (the mesh has " + std::to_string(nf) + " faces, 0-based)");
    SurfacePart part = SurfacePart::Skin;
    const bool drop = range.part == "none";
    if (!drop && !parse_surface_part(range.part, &part))
      throw InputError(range.where, "face.part_ranges.part", "unknown surface part \"" + range.part + "\"");
    for (long f = range.first; f <= range.last; ++f) face_part[f] = part, face_dropped[f] = drop;
  }

  // Landmarks: vertex indices (file order) or file-unit positions, then to the face frame.
  const LandmarkSource lm = read_landmarks(spec);
  std::array<Vec3, kBoneCount> landmarks{};
  for (int b = 0; b < kBoneCount; ++b) {
    int v = lm.vertex[b];
    if (v >= 0) {
      const int count = raw.file_vertex_to_welded.empty() ? nv : static_cast<int>(raw.file_vertex_to_welded.size());
      if (v >= count)
        throw InputError(lm.where[b], "landmarks." + std::string(kBoneNames[b]),
                         "vertex index " + std::to_string(v) + " out of range (the mesh has " + std::to_string(count) +
                             " vertices, 0-based)");
      if (!raw.file_vertex_to_welded.empty()) v = raw.file_vertex_to_welded[v];
      landmarks[b] = axes.apply(raw.positions[v]);
    } else {
      landmarks[b] = axes.apply(lm.position[b]);
    }
  }

  // Connected components over shared vertices (union-find), so each piece moves as one.
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  auto dropped = [&](int f) { return face_dropped[f] != 0; };
  for (int f = 0; f < nf; ++f)
    for (int k = face_start[f] + 1; k < face_start[f + 1] && !dropped(f); ++k) {
      const int a = find(raw.face_indices[face_start[f]]), b = find(raw.face_indices[k]);
      if (a != b) parent[a] = b;
    }
  std::vector<Vec3> frame_pos(nv);
  for (int v = 0; v < nv; ++v) frame_pos[v] = axes.apply(raw.positions[v]);

  struct Component {
    bool skin = false, eye = false, teeth = false, mouth = false, other = false;
    Vec3 sum;
    int count = 0;
    std::vector<int> faces;
  };
  std::map<int, Component> comps;
  for (int f = 0; f < nf; ++f) {
    if (dropped(f)) continue;
    Component& c = comps[find(raw.face_indices[face_start[f]])];
    const SurfacePart p = face_part[f];
    c.skin |= p == SurfacePart::Skin || p == SurfacePart::Lips;
    c.eye |= is_eye_part(p);
    c.teeth |= p == SurfacePart::Teeth;
    c.mouth |= p == SurfacePart::MouthInterior;
    c.other |= p == SurfacePart::Other;
    c.faces.push_back(f);
    for (int k = face_start[f]; k < face_start[f + 1]; ++k) {
      c.sum += frame_pos[raw.face_indices[k]];
      ++c.count;
    }
  }

  // Eye centres: sphere fits of the eye pieces on each side. The side is decided against
  // the face's own midline (the mean X of the four lid landmarks), not the file's origin,
  // so a head placed anywhere in its file gets the same eyes.
  FaceModel model;
  const int upl = *bone_index("upperlid.l"), lol = *bone_index("lowerlid.l");
  const int upr = *bone_index("upperlid.r"), lor = *bone_index("lowerlid.r");
  const double midline_x = (landmarks[upl].x + landmarks[lol].x + landmarks[upr].x + landmarks[lor].x) / 4.0;
  // Sclera vertices lie on the eyeball sphere; the cornea and the iris bulge, so the
  // iris is used only without a sclera part and the cornea only without either.
  std::vector<Vec3> eye_pts[2], sclera_pts[2], iris_pts[2];
  for (const auto& [root, c] : comps) {
    if (!c.eye || c.skin) continue;
    const int side = c.sum.x / c.count > midline_x ? 0 : 1;
    for (int f : c.faces) {
      const SurfacePart p = face_part[f];
      for (int k = face_start[f]; k < face_start[f + 1]; ++k) {
        eye_pts[side].push_back(frame_pos[raw.face_indices[k]]);
        if (p == SurfacePart::Sclera) sclera_pts[side].push_back(frame_pos[raw.face_indices[k]]);
        if (p == SurfacePart::Iris || p == SurfacePart::Pupil) iris_pts[side].push_back(frame_pos[raw.face_indices[k]]);
      }
    }
  }
  for (int s = 0; s < 2; ++s) {
    if (sclera_pts[s].size() >= 8) eye_pts[s] = sclera_pts[s];
    else if (iris_pts[s].size() >= 8) eye_pts[s] = iris_pts[s];
  }
  const bool any_eye_part = !eye_pts[0].empty() || !eye_pts[1].empty();
  if (any_eye_part) {
    // Eye parts were mapped: both sides must fit, near their lids (an eyeball is
    // 24 mm across; its centre within 25 mm of the lid landmarks' midpoint).
    const char* side_name[2] = {"left", "right"};
    const Vec3 lids[2] = {(landmarks[upl] + landmarks[lol]) * 0.5, (landmarks[upr] + landmarks[lor]) * 0.5};
    Vec3* centre[2] = {&model.eye_centre_l, &model.eye_centre_r};
    for (int s = 0; s < 2; ++s) {
      if (eye_pts[s].size() < 8)
        throw InputError(spec.where, "face.parts",
                         std::string("the subject's ") + side_name[s] +
                             " eye has no eye surface (sclera, iris, pupil or cornea) to fit: map its materials, "
                             "or map no eye part at all");
      *centre[s] = fit_sphere_centre(eye_pts[s]);
      const double off_m = length(*centre[s] - lids[s]);
      if (!std::isfinite(off_m) || off_m > 0.025)
        throw InputError(spec.where, "face.parts",
                         std::string("the sphere fit of the subject's ") + side_name[s] +
                             " eye lies " + fmt::format("{:.1f}", off_m * 1000.0) +
                             " mm from its lid landmarks (expected within 25 mm): check the eye parts and landmarks");
    }
  } else {
    // No sclera: behind the lid landmarks by a typical eyeball radius (12 mm).
    model.eye_centre_l = (landmarks[upl] + landmarks[lol]) * 0.5 + Vec3{0, 0.012, 0};
    model.eye_centre_r = (landmarks[upr] + landmarks[lor]) * 0.5 + Vec3{0, 0.012, 0};
  }
  const Vec3 origin = (model.eye_centre_l + model.eye_centre_r) * 0.5;
  model.eye_centre_l -= origin;
  model.eye_centre_r -= origin;
  model.reference_length_m = length(model.eye_centre_l - model.eye_centre_r);
  if (!(model.reference_length_m > 1e-4))
    throw InputError(spec.where, "face.landmarks", "the two eyes coincide: check the eye landmarks and parts");
  if (model.eye_centre_l.x < model.eye_centre_r.x)
    throw InputError(spec.where, "face.forward_axis",
                     "the subject's left eye came out at -X: check up_axis / forward_axis (or the .l/.r landmarks)");
  for (auto& l : landmarks) l -= origin;
  for (auto& p : frame_pos) p -= origin;
  model.landmarks = landmarks;

  // Which cage each component goes to: skin (geodesic weights), eyes (rigid), teeth
  // above / below the lip line (rigid / jaw), tongue+gums (jaw blend), the rest
  // (lashes, lacrimal film, ...: skinned by weight transfer, not subdivided).
  enum Cage { kSkin, kEyes, kTeethUpper, kTeethLower, kMouth, kOther, kCageCount };
  const char* cage_names[kCageCount] = {"skin", "eyes", "teeth.upper", "teeth.lower", "mouth", "other"};
  const CageMesh::Motion motions[kCageCount] = {CageMesh::Motion::Skinned, CageMesh::Motion::Rigid,
                                                CageMesh::Motion::Rigid,   CageMesh::Motion::Jaw,
                                                CageMesh::Motion::JawBlend, CageMesh::Motion::Skinned};
  std::vector<int> face_cage(nf, -1);
  for (const auto& [root, c] : comps) {
    const Vec3 centroid = c.sum / c.count - origin;
    int cage = kOther;
    if (c.skin) cage = kSkin;
    else if (c.eye) cage = kEyes;
    else if (c.teeth && !c.mouth) cage = centroid.z > mouth_seam_height(model, centroid.x) ? kTeethUpper : kTeethLower;
    else if (c.mouth || c.teeth) cage = kMouth;
    for (int f : c.faces) face_cage[f] = cage;
  }

  std::vector<CageMesh> cages(kCageCount);
  for (int c = 0; c < kCageCount; ++c) {
    cages[c].name = cage_names[c];
    cages[c].motion = motions[c];
    cages[c].subdivide = c != kOther;
  }
  std::vector<int> local_v(nv, -1), local_uv(raw.uvs.size() / 2, -1);
  std::vector<int> owner_v(nv, -1), owner_uv(raw.uvs.size() / 2, -1);
  for (int f = 0; f < nf; ++f) {
    const int c = face_cage[f];
    if (c < 0) continue;  // dropped
    CageMesh& cm = cages[c];
    cm.face_sizes.push_back(raw.face_sizes[f]);
    cm.face_parts.push_back(face_part[f]);
    for (int k = face_start[f]; k < face_start[f + 1]; ++k) {
      const int v = raw.face_indices[k];
      if (owner_v[v] != c) {  // a vertex belongs to one component, hence one cage
        owner_v[v] = c;
        local_v[v] = static_cast<int>(cm.positions.size());
        cm.positions.push_back(frame_pos[v]);
        cm.source_vertices.push_back(v);
      }
      cm.face_indices.push_back(local_v[v]);
      if (!raw.face_uv_indices.empty()) {
        const int t = raw.face_uv_indices[k];
        if (owner_uv[t] != c) {
          owner_uv[t] = c;
          local_uv[t] = static_cast<int>(cm.uvs.size() / 2);
          cm.uvs.push_back(raw.uvs[2 * t]);
          cm.uvs.push_back(raw.uvs[2 * t + 1]);
        }
        cm.face_uv_indices.push_back(local_uv[t]);
      }
    }
  }
  // Some heads (ICT-FaceKit, after Unreal's digital humans) model the eye as a clear
  // outer shell over an inner ball that carries the iris only as a texture. When a part
  // mapped to "iris" wraps its eyeball, split it by the angle from the eye's forward
  // axis (-Y): pupil within 0.15 rad (3.6 mm wide on a 12 mm eyeball), iris within
  // 0.50 rad (11.5 mm), sclera beyond; so it renders without the texture.
  {
    CageMesh& eyes = cages[kEyes];
    std::vector<double> angle(eyes.face_count());
    std::size_t start = 0;
    double widest[2] = {0, 0};
    for (std::size_t f = 0; f < eyes.face_count(); ++f) {
      Vec3 c;
      for (int k = 0; k < eyes.face_sizes[f]; ++k) c += eyes.positions[eyes.face_indices[start + k]];
      c = c / eyes.face_sizes[f];
      const int side = c.x > 0 ? 0 : 1;
      const Vec3 d = normalize(c - (side == 0 ? model.eye_centre_l : model.eye_centre_r));
      angle[f] = std::acos(std::clamp(-d.y, -1.0, 1.0));
      if (eyes.face_parts[f] == SurfacePart::Iris) widest[side] = std::max(widest[side], angle[f]);
      start += eyes.face_sizes[f];
    }
    for (std::size_t f = 0; f < eyes.face_count(); ++f) {
      if (eyes.face_parts[f] != SurfacePart::Iris || std::max(widest[0], widest[1]) < 1.2) continue;
      eyes.face_parts[f] = angle[f] < 0.15 ? SurfacePart::Pupil : angle[f] < 0.50 ? SurfacePart::Iris : SurfacePart::Sclera;
    }
  }
  if (cages[kSkin].face_sizes.empty())
    throw InputError(spec.where, "face.parts", "no face of the mesh is mapped to \"skin\" or \"lips\"");
  // A landmark must lie on the skin: a typo'd index or a position in the wrong units
  // would otherwise rig a bone to nothing. Distance to the skin's surface (its polygons
  // fanned into triangles), so a point inside a large face of a coarse cage is on it.
  const CageMesh& skin = cages[kSkin];
  for (int b = 0; b < kBoneCount; ++b) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t start = 0;
    for (std::size_t f = 0; f < skin.face_count(); ++f) {
      const Vec3& a = skin.positions[skin.face_indices[start]];
      for (int k = 1; k + 1 < skin.face_sizes[f]; ++k)
        best = std::min(best, point_triangle_distance(landmarks[b], a, skin.positions[skin.face_indices[start + k]],
                                                   skin.positions[skin.face_indices[start + k + 1]]));
      start += skin.face_sizes[f];
    }
    if (best > 0.15 * model.reference_length_m)
      throw InputError(lm.where[b], "landmarks." + std::string(kBoneNames[b]),
                       fmt::format("the landmark is {:.1f} mm from the skin surface; expected a point on the "
                                   "skin (vertex indices are 0-based; positions are in the file's units and axes)",
                                   best * 1000));
  }
  for (auto& c : cages)
    if (!c.face_sizes.empty()) model.meshes.push_back(std::move(c));
  return model;
}

}  // namespace facefarm::anim
