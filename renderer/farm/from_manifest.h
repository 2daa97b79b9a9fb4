#pragma once
// `facefarm render --from-manifest SHOT_DIR/manifest.json`: renders frames of a shot
// again from what its manifest recorded — the resolved scene embedded in it, checked
// against its scene_hash; the head file, the AU/emotion tables and every other input
// file checked against their recorded hashes; seed, spp and resolution as recorded; the
// same facefarm version. Any difference is an InputError naming the file and both
// hashes, raised before anything is written: never a silently different frame.
#include <filesystem>
#include <map>
#include <string>

#include "renderer/farm/render_job.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

struct FromManifestOptions {
  std::filesystem::path manifest;  // SHOT_DIR/manifest.json
  std::string frames;              // "" = every frame the manifest records as done
  std::string chunk;               // "" = all, else "K/N" of those frames
  std::filesystem::path out;       // "" = SHOT_DIR/from_manifest; frames go directly in it
  int threads = -1;                // -1 = as recorded (the count never changes a pixel)
  bool overwrite = false;          // re-render frames that already exist in `out`
  bool any_version = false;        // render even if another facefarm version wrote the manifest
  std::string command_line;
};

// The scene and job that re-render the requested frames into the output folder, after
// every check; throws InputError (exit 2) for a malformed or mismatching manifest.
struct ManifestRender {
  SceneSpec scene;
  RenderJobOptions job;
  std::string warning;  // "" or one line (another version, with any_version)
};
ManifestRender plan_render_from_manifest(const FromManifestOptions& options);

// Plans, prints the warning if any, renders; returns the number of frames rendered.
int render_from_manifest(const FromManifestOptions& options);

// What a manifest records about a scene's inputs, so the checks above can be made:
// the absolute folder its relative paths are read from, and the hashes of the input
// files other than the head and the tables (environment map, landmark sidecar).
std::string scene_dir_of(const SceneSpec& scene);
std::map<std::string, std::string> input_file_hashes(const SceneSpec& scene);

}  // namespace facefarm
