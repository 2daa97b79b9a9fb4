#pragma once
// manifest.json of a shot folder: what was rendered, from what, by whom. It records the
// resolved scene (after every --set) as TOML text and the hashes of the scene, the
// data tables and the head file, so one frame can be re-rendered from the manifest
// alone; and per frame its status, render time, spp, host, pid and finish time.
// Several processes (and hosts) may update one shot's manifest: every update is a
// read-merge-write under the shot lock, written to a temporary and renamed, so a
// reader always sees a whole file.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace facefarm {

struct ManifestFrame {
  std::string status;          // "done" | "failed" | "rendering"
  double render_seconds = 0;   // wall time of the render (not posing or writing); 0 while rendering
  int spp = 0;                 // samples per pixel it was rendered with
  std::string host;            // short host name
  long pid = 0;                // process id on that host
  std::string finished_at;     // ISO 8601 UTC; "" while rendering
  std::string started_at;      // ISO 8601 UTC
  std::string scene_hash;      // resolved scene it was rendered from (a resumed shot may mix)
  std::string facefarm_version;  // of the process that rendered it; "" in older manifests
  std::string error;           // "failed" only: why
};

struct Manifest {
  std::string facefarm_version;
  std::string command_line;    // of the process that last wrote the manifest
  std::string scene_file;      // as given on the command line
  std::string scene_hash;      // FNV-1a 64 of resolved_scene, 16 hex digits
  std::string tables_hash;     // the emotion/AU tables the timeline used
  std::uint64_t seed = 0;
  int spp = 0;
  int width = 0, height = 0;   // pixels
  std::string host;            // of the last writer
  std::string resolved_scene;  // TOML text
  std::string head_file_hash;  // FNV-1a 64 of the imported head file, or "builtin"
  // The absolute folder the resolved scene's relative paths are read from (the scene
  // file's folder); "" in manifests written before it was recorded.
  std::string scene_dir;
  // The other files the frames depend on, by scene key ("environment.map",
  // "face.landmarks_file") -> FNV-1a 64 of their bytes; only those the scene uses.
  std::map<std::string, std::string> input_hashes;
  // Every frame the shot is meant to have (before --chunk), merged over all writers,
  // so `facefarm status` knows what is missing even for chunks that never started.
  std::vector<int> shot_frames;
  std::map<int, ManifestFrame> frames;  // by frame number
};

// <shot_dir>/manifest.json
std::filesystem::path manifest_path(const std::filesystem::path& shot_dir);

// Reads a manifest; throws InputError naming the file and the field for a malformed
// one, std::runtime_error when it cannot be read.
Manifest read_manifest(const std::filesystem::path& file);

// The manifest as JSON text (two-space indented, frames in numeric order).
std::string manifest_to_json(const Manifest& manifest);

// Under the shot lock: reads the shot's manifest if there is one, replaces its header
// by `header`'s, unites shot_frames, sets the entries of `frames` (others are kept),
// writes it atomically. `header.frames` is ignored.
void update_manifest(const std::filesystem::path& shot_dir, const Manifest& header,
                     const std::map<int, ManifestFrame>& frames);

// The same for a caller that already holds the shot lock.
void update_manifest_locked(const std::filesystem::path& shot_dir, const Manifest& header,
                            const std::map<int, ManifestFrame>& frames);

// The resolved scene's [output] keys read back by `status` and `encode`: the frames'
// file name, the preview exposure [stops], the tone curve ("filmic" | "srgb") and the
// claim timeout [s]; each unset when the resolved scene does not say or does not parse.
struct ManifestOutput {
  std::optional<std::string> name, tone_map;
  std::optional<double> preview_exposure, claim_timeout_s;
};
ManifestOutput manifest_output(const Manifest& manifest);

// FNV-1a 64 of a file's bytes as 16 hex digits; throws std::runtime_error if unreadable.
std::string hash_file(const std::filesystem::path& file);

}  // namespace facefarm
