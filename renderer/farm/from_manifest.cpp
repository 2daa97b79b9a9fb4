#include "renderer/farm/from_manifest.h"

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "anim/calibrate/calibrate.h"
#include "anim/core/hash.h"
#include "anim/core/input_error.h"
#include "anim/import/mesh_io.h"
#include "anim/model/timeline.h"
#include "renderer/farm/frame_range.h"
#include "renderer/farm/manifest.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm {

namespace fs = std::filesystem;

std::string scene_dir_of(const SceneSpec& scene) {
  const fs::path dir = scene.base_dir.empty() ? fs::current_path() : fs::absolute(scene.base_dir);
  return dir.lexically_normal().string();
}

std::map<std::string, fs::path> input_files(const SceneSpec& scene) {
  std::map<std::string, fs::path> files;
  if (scene.environment.type == "map") files["environment.map"] = scene.environment.map_path;
  if (!scene.face.landmarks_file.empty()) files["face.landmarks_file"] = scene.face.landmarks_file;
  // A .gltf head's geometry lives in its buffers: the head file's own hash misses them.
  if (scene.face.source == "gltf") {
    const std::vector<fs::path> buffers = anim::gltf_external_buffers(scene.face.mesh_path);
    for (std::size_t i = 0; i < buffers.size(); ++i) files[fmt::format("face.mesh.buffers[{}]", i)] = buffers[i];
  }
  // The scan correctives' shapes shape every frame: the mapping and each shape it names.
  const anim::FaceSpec& f = scene.face;
  if (f.scan_correctives) {
    if (!f.expression_mapping.empty()) files["face.expression_mapping"] = f.expression_mapping;
    if (fs::is_directory(f.expression_shapes)) {
      const anim::ShapeMapping mapping =
          f.expression_mapping.empty() ? anim::ict_shape_mapping() : anim::load_shape_mapping(f.expression_mapping);
      for (const auto& e : mapping.entries)
        for (const auto& s : e.shapes)  // a missing one is the pipeline's located error, not a hash failure
          if (fs::exists(f.expression_shapes / (s.name + ".obj")))
            files["face.expression_shapes/" + s.name + ".obj"] = f.expression_shapes / (s.name + ".obj");
    } else if (!f.expression_shapes.empty()) {
      files["face.expression_shapes"] = f.expression_shapes;
    }
  }
  return files;
}

std::map<std::string, std::string> input_file_hashes(const SceneSpec& scene) {
  std::map<std::string, std::string> hashes;
  for (const auto& [key, file] : input_files(scene)) hashes[key] = hash_file(file);
  return hashes;
}

namespace {

const char* const kRefusal = "refusing to render a different frame";

std::string toml_string(const std::string& s) {
  std::ostringstream quoted;  // a TOML string literal, whatever the folder is called
  quoted << toml::value<std::string>(s);
  return quoted.str();
}

// The resolved scene as recorded, its paths read from the recorded scene folder, its
// output sent to `out` (the only scene key that changes; threads never change a pixel).
SceneSpec recorded_scene(const Manifest& m, const fs::path& manifest_file, const fs::path& out, int threads) {
  const std::string hash = hex64(fnv1a64(m.resolved_scene));
  if (hash != m.scene_hash)
    throw InputError({manifest_file.string(), 0, 0}, "resolved_scene",
                     fmt::format("hashes to {}, the manifest's scene_hash is {}: the manifest was edited; {}", hash,
                                 m.scene_hash, kRefusal));
  // Manifests before scene_dir: the scene file's folder as given, from the working folder.
  const fs::path base = !m.scene_dir.empty() ? fs::path(m.scene_dir) : fs::path(m.scene_file).parent_path();
  std::vector<std::string> overrides = {"output.directory=" + toml_string(out.string())};
  if (threads >= 0) overrides.push_back("render.threads=" + std::to_string(threads));
  SceneSpec s = parse_scene(m.resolved_scene, manifest_file.string() + " (resolved_scene)", base, overrides);
  s.output.directory = out;  // frames directly in `out`, not in a shot folder below it
  s.output.shot.clear();
  s.source_file = m.scene_file;  // the re-render's own manifest names the same scene
  s.resolved_toml = m.resolved_scene;
  s.source_hash = m.scene_hash;
  return s;
}

// Seed, spp and resolution are in the resolved scene and, redundantly, in the header.
void check_render_settings(const Manifest& m, const SceneSpec& s, const fs::path& manifest_file) {
  const auto differ = [&](const char* field, const std::string& recorded, const std::string& scene) {
    if (recorded != scene)
      throw InputError({manifest_file.string(), 0, 0}, field,
                       fmt::format("is {}, its resolved_scene says {}: the manifest was edited; {}", recorded, scene,
                                   kRefusal));
  };
  differ("seed", std::to_string(m.seed), std::to_string(s.render.seed));
  differ("spp", std::to_string(m.spp), std::to_string(s.render.spp));
  differ("resolution", fmt::format("[{}, {}]", m.width, m.height),
         fmt::format("[{}, {}]", s.render.width, s.render.height));
}

// The head, the tables and the other input files are what they were.
void check_input_files(const Manifest& m, const SceneSpec& s, const fs::path& manifest_file) {
  const bool builtin = s.face.source == "builtin";
  if ((m.head_file_hash == "builtin") != builtin)
    throw InputError({manifest_file.string(), 0, 0}, "head_file_hash",
                     fmt::format("is \"{}\", its resolved_scene's face.source is \"{}\": the manifest was edited; {}",
                                 m.head_file_hash, s.face.source, kRefusal));
  if (!builtin) {
    const std::string now = hash_file(s.face.mesh_path);
    if (now != m.head_file_hash)
      throw InputError({s.face.mesh_path.string(), 0, 0}, "face.mesh",
                       fmt::format("the head file hashes to {}, the manifest's head_file_hash is {} (in {}): it "
                                   "changed since the shot was rendered; {}",
                                   now, m.head_file_hash, manifest_file.string(), kRefusal));
  }
  // Each file listed once (a .gltf head's buffer list is parsed once), hashed once.
  const std::map<std::string, fs::path> files = input_files(s);
  for (const auto& [key, recorded] : m.input_hashes) {
    const auto it = files.find(key);
    // A scan shape the scene still maps but that is gone from its folder was deleted, not
    // edited out of the manifest: say which file is missing.
    const std::string shapes_key = "face.expression_shapes/";
    if (it == files.end() && key.rfind(shapes_key, 0) == 0 && s.face.scan_correctives) {
      const fs::path missing = s.face.expression_shapes / key.substr(shapes_key.size());
      throw InputError({missing.string(), 0, 0}, key,
                       fmt::format("the file is missing; the manifest's input_hashes.{} is {} (in {}): it was "
                                   "deleted since the shot was rendered; {}",
                                   key, recorded, manifest_file.string(), kRefusal));
    }
    if (it == files.end())
      throw InputError({manifest_file.string(), 0, 0}, "input_hashes." + key,
                       fmt::format("is recorded, but the resolved_scene uses no {}: the manifest was edited; {}", key,
                                   kRefusal));
    const std::string now = hash_file(it->second);
    if (now != recorded) {
      throw InputError({it->second.string(), 0, 0}, key,
                       fmt::format("the file hashes to {}, the manifest's input_hashes.{} is {} (in {}): it changed "
                                   "since the shot was rendered; {}",
                                   now, key, recorded, manifest_file.string(), kRefusal));
    }
  }
  const std::string tables = anim::Timeline(s.animation).tables_hash();
  if (tables != m.tables_hash) {
    const auto name = [](const fs::path& p, const char* builtin_name) {
      return p.empty() ? std::string(builtin_name) + " (built in)" : p.string();
    };
    throw InputError({manifest_file.string(), 0, 0}, "tables_hash",
                     fmt::format("is {}, the AU/emotion tables ({}, {}) with the timeline now hash to {}: they "
                                 "changed since the shot was rendered; {}",
                                 m.tables_hash, name(s.animation.action_units_table, "anim/data/action_units.toml"),
                                 name(s.animation.emotions_table, "anim/data/emotions.toml"), tables, kRefusal));
  }
}

// The frames asked for, each one of the shot's and rendered from the embedded scene
// (a resumed shot may hold frames of an earlier scene: the header is the last writer's).
std::vector<int> frames_to_render(const Manifest& m, const FromManifestOptions& o) {
  std::vector<int> frames;
  if (!o.frames.empty()) {
    frames = parse_frame_range(o.frames, "--frames");
  } else {
    for (const auto& [number, f] : m.frames)
      if (f.status == "done") frames.push_back(number);
    if (frames.empty())
      throw InputError({o.manifest.string(), 0, 0}, "frames", "records no finished frame; expected --frames");
  }
  const std::set<int> shot(m.shot_frames.begin(), m.shot_frames.end());
  for (int f : frames) {
    if (!shot.empty() && !shot.count(f))
      throw InputError({}, "--frames",
                       fmt::format("frame {} is not one of the shot's frames ({} to {}, in shot_frames of {})", f,
                                   *shot.begin(), *shot.rbegin(), o.manifest.string()));
    const auto it = m.frames.find(f);
    if (it != m.frames.end() && !it->second.scene_hash.empty() && it->second.scene_hash != m.scene_hash)
      throw InputError({o.manifest.string(), 0, 0}, fmt::format("frames.{}.scene_hash", f),
                       fmt::format("frame {} was rendered from scene {}, the embedded resolved_scene is {} (the shot "
                                   "was resumed with other settings): it cannot be rendered again from this manifest",
                                   f, it->second.scene_hash, m.scene_hash));
  }
  return frames;
}

}  // namespace

ManifestRender plan_render_from_manifest(const FromManifestOptions& o) {
  std::error_code ec;
  if (!fs::is_regular_file(o.manifest, ec))
    throw InputError({o.manifest.string(), 0, 0}, "--from-manifest", "cannot read the manifest (no such file)");
  const Manifest m = read_manifest(o.manifest);
  ManifestRender plan;
  if (m.facefarm_version != FACEFARM_VERSION) {
    if (!o.any_version)
      throw InputError({o.manifest.string(), 0, 0}, "facefarm_version",
                       fmt::format("written by facefarm {}, this is facefarm {}: pixels are reproducible only by "
                                   "the same version; run facefarm {}, or pass --any-version to render anyway",
                                   m.facefarm_version, FACEFARM_VERSION, m.facefarm_version));
    plan.warning = fmt::format("{} was written by facefarm {}, this is facefarm {}: the frames may differ from the "
                               "shot's",
                               o.manifest.string(), m.facefarm_version, FACEFARM_VERSION);
  }
  const fs::path out = o.out.empty() ? o.manifest.parent_path() / "from_manifest" : o.out;
  plan.scene = recorded_scene(m, o.manifest, out, o.threads);
  check_render_settings(m, plan.scene, o.manifest);
  check_input_files(m, plan.scene, o.manifest);

  std::string list;
  for (int f : frames_to_render(m, o)) list += (list.empty() ? "" : ",") + std::to_string(f);
  plan.job.frames = list;
  plan.job.chunk = o.chunk;
  plan.job.overwrite = o.overwrite;
  plan.job.command_line = o.command_line;
  plan.job.export_trajectories = false;  // the shot's own trajectory files stay the record
  return plan;
}

int render_from_manifest(const FromManifestOptions& options) {
  const ManifestRender plan = plan_render_from_manifest(options);
  if (!plan.warning.empty()) std::fprintf(stderr, "facefarm: warning: %s\n", plan.warning.c_str());
  return run_render_job(plan.scene, plan.job);
}

}  // namespace facefarm
