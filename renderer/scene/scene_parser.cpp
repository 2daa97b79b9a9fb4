#include "renderer/scene/scene_parser.h"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "anim/rig/frame_mesh.h"
#include "anim/core/hash.h"
#include "renderer/scene/sections.h"

namespace facefarm {

// [camera]
void parse_camera_section(TomlReader& r, CameraSpec& c) {
  c.position = r.vec3("position", c.position);
  c.look_at = r.vec3("look_at", c.look_at);
  c.up = r.vec3("up", c.up);
  c.focal_length_mm = r.number("focal_length", c.focal_length_mm, 1, 2000, "mm");
  c.sensor_width_mm = r.number("sensor_width", c.sensor_width_mm, 1, 200, "mm");
  c.f_stop = r.number("f_stop", c.f_stop, 0, 128);
  c.focus_distance_m = r.number("focus_distance", c.focus_distance_m, 0, 1e4, "m");
  c.autofocus_eyes = r.boolean("autofocus_eyes", c.autofocus_eyes);
  if (length(c.look_at - c.position) < 1e-9)
    r.fail("look_at", "expected a point different from camera.position");
  if (length(cross(normalize(c.look_at - c.position), c.up)) < 1e-6)
    r.fail("up", "expected a vector not parallel to the viewing direction");
  r.finish();
}

// [[lights]]
void parse_light(TomlReader& r, LightSpec& l) {
  l.name = r.string("name", l.name);
  l.type = r.choice("type", l.type, {"rect", "disc", "sphere"});
  l.position = r.vec3("position", l.position);
  l.look_at = r.vec3("look_at", l.look_at);
  l.width_m = r.number("width", l.width_m, 1e-4, 100, "m");
  l.height_m = r.number("height", l.height_m, 1e-4, 100, "m");
  l.radius_m = r.number("radius", l.radius_m, 1e-4, 100, "m");
  l.colour = r.colour("colour", l.colour);
  l.intensity = r.number("intensity", l.intensity, 0, 1e7);
  l.two_sided = r.boolean("two_sided", l.two_sided);
  if (l.type != "sphere" && length(l.look_at - l.position) < 1e-9)
    r.fail("look_at", "expected a point different from the light's position");
  // A size key of another shape is a mistake the user should hear about.
  const std::vector<std::pair<const char*, std::vector<std::string>>> used_by = {
      {"width", {"rect"}}, {"height", {"rect"}}, {"radius", {"disc", "sphere"}},
      {"look_at", {"rect", "disc"}}, {"two_sided", {"rect", "disc"}}};
  for (const auto& [key, types] : used_by)
    if (r.has(key) && std::find(types.begin(), types.end(), l.type) == types.end())
      r.fail(key, "not used by a " + l.type + " light (only by " + fmt::format("{}", fmt::join(types, ", ")) + ")");
  r.finish();
}

// [environment]
void parse_environment_section(TomlReader& r, EnvironmentSpec& e) {
  e.type = r.choice("type", e.type, {"constant", "map", "none"});
  e.colour = r.colour("colour", e.colour);
  if (e.type == "map") {
    if (!r.has("map")) r.fail("map", "required when type = \"map\" (a lat-long .exr or .hdr)");
    e.map_path = r.path("map", {}, true);
  } else if (r.has("map")) {
    r.fail("map", "only used with type = \"map\"");
  }
  e.intensity = r.number("intensity", e.intensity, 0, 1e6);
  e.rotation_deg = r.number("rotation", e.rotation_deg, -360, 360, "degrees");
  e.visible_to_camera = r.boolean("visible_to_camera", e.visible_to_camera);
  r.finish();
}

// [materials.NAME]
void parse_material(TomlReader& r, MaterialSpec& m) {
  m.type = r.choice("type", m.type, {"diffuse", "conductor", "dielectric", "skin", "hair"});
  m.albedo = r.colour("albedo", m.albedo);
  if (m.albedo[0] > 1 || m.albedo[1] > 1 || m.albedo[2] > 1)
    r.fail("albedo", "expected reflectances in [0, 1]");
  m.roughness = r.number("roughness", m.roughness, 0, 1);
  m.ior = r.number("ior", m.ior, 1.0, 4.0);
  m.eta = r.colour("eta", m.eta);
  m.k = r.colour("k", m.k);
  m.mean_free_path_mm = r.colour("mean_free_path", m.mean_free_path_mm);
  if (m.mean_free_path_mm[0] <= 0 || m.mean_free_path_mm[1] <= 0 || m.mean_free_path_mm[2] <= 0 ||
      m.mean_free_path_mm[0] > 100 || m.mean_free_path_mm[1] > 100 || m.mean_free_path_mm[2] > 100)
    r.fail("mean_free_path", "expected mean free paths in (0, 100] mm per channel");
  m.emission = r.colour("emission", m.emission);
  m.pattern = r.choice("pattern", m.pattern, {"none", "iris", "sclera"});
  m.shadow_transparent = r.boolean("shadow_transparent", m.shadow_transparent);
  m.bump = r.number("bump", m.bump, 0, 2);
  m.bump_scale_mm = r.number("bump_scale", m.bump_scale_mm, 1e-3, 10, "mm");
  // Hair fibres (type = "hair"): melanin concentrations and the azimuthal roughness and
  // scale tilt of Chiang et al. (`roughness` is the longitudinal one).
  m.eumelanin = r.number("eumelanin", m.eumelanin, 0, 50);
  m.pheomelanin = r.number("pheomelanin", m.pheomelanin, 0, 50);
  m.azimuthal_roughness = r.number("azimuthal_roughness", m.azimuthal_roughness, 0, 1);
  m.tilt_deg = r.number("tilt", m.tilt_deg, -10, 10, "degrees");
  r.finish();
}

// [render]
void parse_render_section(TomlReader& r, RenderSpec& s) {
  if (r.has("resolution")) {
    const toml::node* n = r.node("resolution");
    const auto* a = n->as_array();
    if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer())
      r.fail("resolution", "expected [width, height] in pixels, got " + describe_toml_value(*n));
    // Range-check the 64-bit values before narrowing them.
    const std::int64_t w = a->get(0)->as_integer()->get(), h = a->get(1)->as_integer()->get();
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
      r.fail("resolution", "expected width and height in [1, 16384] pixels");
    s.width = static_cast<int>(w);
    s.height = static_cast<int>(h);
  }
  s.spp = static_cast<int>(r.integer("spp", s.spp, 1, 1 << 20));
  s.max_depth = static_cast<int>(r.integer("max_depth", s.max_depth, 1, 1024));
  s.rr_start_depth = static_cast<int>(r.integer("rr_start_depth", s.rr_start_depth, 1, 1024));
  s.skin_camera_walks = static_cast<int>(r.integer("skin_camera_walks", s.skin_camera_walks, 1, 3));
  if (s.skin_camera_walks == 2) r.fail("skin_camera_walks", "expected 1 or 3 walks");
  s.clamp = r.number("clamp", s.clamp, 0, 1e9);
  s.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<std::int64_t>(s.seed), 0,
                                                std::numeric_limits<std::int64_t>::max()));
  s.threads = static_cast<int>(r.integer("threads", s.threads, 0, 1024));
  s.tile_size = static_cast<int>(r.integer("tile_size", s.tile_size, 4, 256));
  s.filter = r.choice("filter", s.filter, {"box", "gaussian", "blackman-harris"});
  s.filter_radius_px = r.number("filter_radius", s.filter_radius_px, 0.5, 4, "pixels");
  s.mis = r.boolean("mis", s.mis);
  s.aovs = r.string_list("aovs", s.aovs);
  for (const auto& a : s.aovs) {
    static const std::vector<std::string> known = {"albedo", "N", "Z", "P", "material", "samples", "variance"};
    if (std::find(known.begin(), known.end(), a) == known.end())
      r.fail("aovs", "unknown AOV \"" + a + "\"; expected any of albedo, N, Z, P, material, samples, variance");
  }
  s.adaptive_threshold = r.number("adaptive_threshold", s.adaptive_threshold, 0, 1);
  s.shutter = r.number("shutter", s.shutter, 0, 1, "fraction of the frame interval");
  r.finish();
}

// [output]
namespace {

// The first control character (NUL, newline, escape, DEL, ...) in `s`, or -1.
int first_control_character(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7f) return c;
  return -1;
}

// A scene file writes only below the working folder: output.directory from a file is a
// relative path without "..". The command line (--out, --set) may point anywhere.
void check_output_directory(const TomlReader& r, const std::filesystem::path& dir) {
  const std::string text = dir.string();
  if (const int c = first_control_character(text); c >= 0)
    r.fail("directory", fmt::format("expected a path without control characters, got byte 0x{:02x}", c));
  if (r.location("directory").file == "--set") return;
  if (dir.is_absolute())
    r.fail("directory", "expected a folder relative to the working folder (a scene file writes only below it; "
                        "use --out for another place), got \"" + text + "\"");
  for (const auto& part : dir)
    if (part == "..")
      r.fail("directory", "expected a folder without \"..\" (a scene file writes only below the working folder; "
                          "use --out for another place), got \"" + text + "\"");
}

}  // namespace

void parse_output_section(TomlReader& r, OutputSpec& o) {
  if (r.has("directory")) {
    o.directory = r.string("directory", "");
    if (o.directory.empty()) r.fail("directory", "expected a non-empty folder");
    check_output_directory(r, o.directory);
  }
  o.shot = r.string("shot", o.shot);
  o.name = r.string("name", o.name);
  for (const auto* key : {"shot", "name"}) {
    const std::string& v = std::string(key) == "shot" ? o.shot : o.name;
    // A file-name component that stays inside the output folder and is not hidden.
    if (const int c = first_control_character(v); c >= 0)
      r.fail(key, fmt::format("expected a name without control characters, got byte 0x{:02x}", c));
    if (v.empty() || v.front() == '.' || v.find_first_of("/\\ ") != std::string::npos)
      r.fail(key, "expected a non-empty name without spaces or slashes, not starting with '.'");
  }
  o.compression = r.choice("compression", o.compression, {"zip", "piz", "dwaa", "none"});
  o.frames = r.string("frames", o.frames);
  o.preview = r.boolean("preview", o.preview);
  o.preview_exposure = r.number("preview_exposure", o.preview_exposure, -20, 20, "stops");
  o.tone_map = r.choice("tone_map", o.tone_map, {"filmic", "srgb"});
  o.claim_timeout_s = r.number("claim_timeout", o.claim_timeout_s, 1, 1e7, "seconds");
  r.finish();
}

void parse_sweep_section(TomlReader& r, SweepSpec& o) {
  for (auto& axis : r.table_array("vary")) {
    SweepAxisSpec a;
    a.key = axis.string("key", "");
    if (a.key.empty()) axis.fail("key", "expected the scene key to vary, e.g. \"animation.timeline[0].alpha\"");
    const toml::node* values = axis.node("values");
    if (!values || !values->is_array() || values->as_array()->empty())
      axis.fail("values", "expected a non-empty array of values, e.g. [0.5, 1.0]");
    for (const auto& v : *values->as_array()) {
      std::ostringstream text;
      if (v.is_table()) text << *v.as_table();
      else if (v.is_array()) text << *v.as_array();
      else v.visit([&](const auto& x) { text << x; });
      a.values.push_back(text.str());
    }
    axis.finish();
    o.vary.push_back(a);
  }
  o.sample = static_cast<int>(r.integer("sample", o.sample, 0, 1000000));
  o.frame = static_cast<int>(r.integer("frame", o.frame, -1, 10000000));
  o.bones = r.string_list("bones", o.bones);
  r.finish();
}

namespace {

// The materials every scene has, so a bare scene renders a plausible face.
std::map<std::string, MaterialSpec> default_materials() {
  std::map<std::string, MaterialSpec> m;
  auto add = [&](const std::string& name, const std::string& type, Rgb albedo, double rough) {
    MaterialSpec s;
    s.name = name;
    s.type = type;
    s.albedo = albedo;
    s.roughness = rough;
    m[name] = s;
  };
  add("skin", "skin", {0.62, 0.43, 0.34}, 0.45);
  add("lips", "skin", {0.55, 0.27, 0.25}, 0.4);
  m["lips"].mean_free_path_mm = {0.9, 0.35, 0.2};  // thinner, more vascular than skin
  m["skin"].bump = 0.25;
  m["lips"].bump = 0.12;
  m["lips"].bump_scale_mm = 0.25;
  // The sclera a little brighter than skin, not paper white: without lashes and their
  // shadow a 0.8 albedo made every eye look wide open (issue 8: the rest face read as
  // surprised .65 -> neutral .93 with 0.6, brows and lash line at 1).
  add("sclera", "diffuse", {0.60, 0.58, 0.55}, 0.3);
  m["sclera"].pattern = "sclera";
  add("iris", "diffuse", {0.20, 0.12, 0.06}, 0.5);
  m["iris"].pattern = "iris";
  add("pupil", "diffuse", {0.01, 0.01, 0.01}, 0.5);
  add("cornea", "dielectric", {1, 1, 1}, 0.02);
  m["cornea"].ior = 1.376;
  m["cornea"].shadow_transparent = true;
  add("mouth", "diffuse", {0.25, 0.06, 0.06}, 0.5);
  add("teeth", "diffuse", {0.85, 0.82, 0.72}, 0.3);
  add("other", "diffuse", {0.5, 0.5, 0.5}, 0.5);
  add("garment", "diffuse", {0.055, 0.06, 0.075}, 0.8);  // charcoal knit
  m["garment"].bump = 0.35;
  m["garment"].bump_scale_mm = 1.2;
  // Dark brown brows, near-black lashes (eumelanin per fibre radius, Chiang et al.).
  add("eyebrow", "hair", {0.5, 0.5, 0.5}, 0.3);
  m["eyebrow"].eumelanin = 3.5;
  m["eyebrow"].pheomelanin = 0.4;
  m["eyebrow"].ior = 1.55;
  add("eyelash", "hair", {0.5, 0.5, 0.5}, 0.25);
  m["eyelash"].eumelanin = 8.0;
  m["eyelash"].ior = 1.55;
  add("scalp_hair", "hair", {0.5, 0.5, 0.5}, 0.3);  // medium-dark brown
  m["scalp_hair"].eumelanin = 2.5;
  m["scalp_hair"].pheomelanin = 0.5;
  m["scalp_hair"].ior = 1.55;
  return m;
}

// The lights of a scene without [[lights]]: the three-point studio portrait of
// scenes/studio/three_point.toml (key:fill about 4:1, a rim from behind).
std::vector<LightSpec> default_three_point_lights() {
  auto softbox = [](const char* name, Vec3 position, Vec3 look_at, double w, double h, double intensity) {
    LightSpec l;
    l.name = name;
    l.position = position;
    l.look_at = look_at;
    l.width_m = w;
    l.height_m = h;
    l.intensity = intensity;
    return l;
  };
  return {softbox("key", {0.50, -0.58, 0.50}, {0, 0, 0.03}, 0.6, 0.6, 8.0),
          softbox("fill", {-0.65, -0.70, 0.05}, {0, 0, 0.02}, 0.9, 0.9, 1.0),
          softbox("rim", {-0.40, 0.55, 0.35}, {0, 0, 0.06}, 0.25, 0.8, 14.0)};
}

// Splits "a.b[2].c" into path elements; integers in brackets index arrays.
struct PathElement {
  std::string key;
  int index = -1;
};
std::vector<PathElement> split_key_path(const std::string& path, const std::string& arg) {
  std::vector<PathElement> out;
  std::size_t i = 0;
  while (i < path.size()) {
    std::size_t j = path.find_first_of(".[", i);
    std::string key = path.substr(i, j == std::string::npos ? std::string::npos : j - i);
    if (key.empty()) throw InputError({"--set", 0, 0}, arg, "expected key.path=value (empty key)");
    out.push_back({key, -1});
    if (j == std::string::npos) break;
    if (path[j] == '[') {
      const std::size_t close = path.find(']', j);
      if (close == std::string::npos)
        throw InputError({"--set", 0, 0}, arg, "expected ']' after an array index");
      try {
        out.back().index = std::stoi(path.substr(j + 1, close - j - 1));
      } catch (...) {
        throw InputError({"--set", 0, 0}, arg, "expected an integer array index");
      }
      j = close + 1;
      if (j < path.size() && path[j] != '.')
        throw InputError({"--set", 0, 0}, arg, "expected '.' after ']'");
    }
    i = j + 1;
  }
  return out;
}

// Applies one --set override to the parsed document, creating tables as needed.
void apply_override(toml::table& doc, const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError({"--set", 0, 0}, arg, "expected key.path=value");
  const std::string key = arg.substr(0, eq);
  const std::string text = arg.substr(eq + 1);
  // Read the value as TOML; a bare word (not valid TOML) is taken as a string.
  toml::table holder;
  try {
    holder = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    holder.insert_or_assign("v", text);
  }
  toml::node* value = holder.get("v");
  const auto path = split_key_path(key, arg);
  toml::table* t = &doc;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const bool last = i + 1 == path.size();
    const PathElement& e = path[i];
    if (e.index >= 0) {
      toml::array* a = t->get_as<toml::array>(e.key);
      if (!a || e.index >= static_cast<int>(a->size()) || !a->get(e.index)->is_table())
        throw InputError({"--set", 0, 0}, key,
                         "no such array element (indices start at 0 and must exist in the scene)");
      toml::table* elem = a->get(e.index)->as_table();
      if (last) throw InputError({"--set", 0, 0}, key, "expected a key after the array index");
      t = elem;
      continue;
    }
    if (last) {
      value->visit([&](auto&& v) { t->insert_or_assign(e.key, v); });
      break;
    }
    toml::node* next = t->get(e.key);
    if (!next) {
      t->insert_or_assign(e.key, toml::table{});
      next = t->get(e.key);
    }
    if (!next->is_table())
      throw InputError({"--set", 0, 0}, key, "\"" + e.key + "\" is not a table");
    t = next->as_table();
  }
}

SceneSpec build_scene(const toml::table& doc, const std::string& name,
                      const std::filesystem::path& base_dir) {
  SceneSpec s;
  s.materials = default_materials();
  TomlReader top(doc, "", name, base_dir);
  if (auto r = top.table("camera")) parse_camera_section(*r, s.camera);
  if (top.has("lights")) {
    for (auto& r : top.table_array("lights")) {
      LightSpec l;
      l.name = "light" + std::to_string(s.lights.size());
      parse_light(r, l);
      s.lights.push_back(l);
    }
  } else {
    s.lights = default_three_point_lights();
  }
  if (auto r = top.table("environment")) parse_environment_section(*r, s.environment);
  if (auto r = top.table("materials")) {
    for (const auto& key : r->keys()) {
      MaterialSpec m = s.materials.count(key) ? s.materials[key] : MaterialSpec{};
      m.name = key;
      auto sub = r->table(key);
      parse_material(*sub, m);
      s.materials[key] = m;
    }
    r->finish();
  }
  for (const auto& part : anim::surface_part_names()) s.part_materials[part] = part;
  if (auto r = top.table("parts")) {
    const auto names = anim::surface_part_names();
    std::string part_list;  // "skin, lips, ... or other"
    for (std::size_t i = 0; i < names.size(); ++i)
      part_list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    for (const auto& key : r->keys()) {
      if (!s.part_materials.count(key))
        r->fail(key, "unknown surface part; expected " + part_list);
      const std::string mat = r->string(key, "");
      if (!s.materials.count(mat)) r->fail(key, "no material named \"" + mat + "\" in [materials]");
      s.part_materials[key] = mat;
    }
    r->finish();
  }
  if (auto r = top.table("face")) parse_face_section(*r, s.face);
  if (auto r = top.table("hair")) parse_hair_section(*r, s.face.hair);
  // The scalp's tint under the hair follows the scalp hair's colour (anim/ sees no materials).
  const MaterialSpec& scalp_hair = s.materials.at(s.part_materials.at("scalp_hair"));
  s.face.hair.scalp_eumelanin = scalp_hair.eumelanin;
  s.face.hair.scalp_pheomelanin = scalp_hair.pheomelanin;
  if (auto r = top.table("animation")) parse_animation_section(*r, s.animation);
  else parse_animation_section(*std::make_unique<TomlReader>(toml::table{}, "animation", name, base_dir), s.animation);
  if (auto r = top.table("render")) parse_render_section(*r, s.render);
  if (auto r = top.table("output")) parse_output_section(*r, s.output);
  if (auto r = top.table("sweep")) parse_sweep_section(*r, s.sweep);
  top.finish();

  std::ostringstream resolved;
  resolved << doc;
  s.resolved_toml = resolved.str();
  s.source_hash = hex64(fnv1a64(s.resolved_toml));
  return s;
}

}  // namespace

SceneSpec parse_scene(const std::string& text, const std::string& display_name,
                      const std::filesystem::path& base_dir,
                      const std::vector<std::string>& overrides) {
  toml::table doc;
  try {
    doc = toml::parse(text, display_name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError({display_name, static_cast<int>(b.line), static_cast<int>(b.column)}, "",
                     "TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(doc, o);
  SceneSpec s = build_scene(doc, display_name, base_dir);
  s.source_file = display_name;
  s.base_dir = base_dir;
  return s;
}

SceneSpec load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file))
    throw InputError({file.string(), 0, 0}, "", "cannot read the scene file (no such file)");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_scene(buf.str(), file.string(), file.parent_path(), overrides);
}

}  // namespace facefarm
