#include "renderer/farm/manifest.h"

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "anim/core/hash.h"
#include "anim/core/input_error.h"
#include "renderer/farm/shot_lock.h"
#include "anim/core/atomic_file.h"

namespace facefarm {

using nlohmann::json;

std::filesystem::path manifest_path(const std::filesystem::path& shot_dir) {
  return shot_dir / "manifest.json";
}

namespace {

nlohmann::ordered_json frame_to_json(const ManifestFrame& f) {
  nlohmann::ordered_json j = {{"status", f.status},     {"render_seconds", f.render_seconds},
            {"spp", f.spp},           {"host", f.host},
            {"pid", f.pid},           {"finished_at", f.finished_at},
            {"started_at", f.started_at}, {"scene_hash", f.scene_hash}};
  if (!f.facefarm_version.empty()) j["facefarm_version"] = f.facefarm_version;
  if (!f.error.empty()) j["error"] = f.error;
  return j;
}

// Typed access that names the file and the field of a malformed manifest.
class JsonFields {
 public:
  JsonFields(const json& j, std::string file, std::string prefix)
      : j_(j), file_(std::move(file)), prefix_(std::move(prefix)) {}

  template <class T>
  T get(const std::string& key, const char* expected, bool required = true) const {
    const auto it = j_.find(key);
    if (it == j_.end()) {
      if (!required) return T{};
      fail(key, std::string("missing; expected ") + expected);
    }
    try {
      return it->get<T>();
    } catch (const json::exception&) {
      fail(key, std::string("expected ") + expected + ", got " + it->dump());
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError({file_, 0, 0}, prefix_ + key, what);
  }

 private:
  const json& j_;
  std::string file_, prefix_;
};

// nlohmann's parse_error text, "[json.exception.parse_error.101] parse error at line L,
// column C: what", as a location and the part after it.
std::pair<SourceLocation, std::string> located_parse_error(const std::string& file, const std::string& message) {
  static const std::regex at(R"(line (\d+), column (\d+): (.*))");
  std::smatch m;
  if (!std::regex_search(message, m, at)) return {{file, 0, 0}, message};
  return {{file, std::stoi(m[1]), std::stoi(m[2])}, m[3]};
}

}  // namespace

std::string manifest_to_json(const Manifest& m) {
  // Keys in insertion order: frames in numeric order ("2" before "10"), fields as documented.
  nlohmann::ordered_json ordered_frames = nlohmann::ordered_json::object();
  for (const auto& [number, f] : m.frames) ordered_frames[std::to_string(number)] = frame_to_json(f);
  nlohmann::ordered_json j;
  j["facefarm_version"] = m.facefarm_version;
  j["command_line"] = m.command_line;
  j["scene_file"] = m.scene_file;
  j["scene_hash"] = m.scene_hash;
  j["tables_hash"] = m.tables_hash;
  j["seed"] = m.seed;
  j["spp"] = m.spp;
  j["resolution"] = {m.width, m.height};
  j["host"] = m.host;
  j["head_file_hash"] = m.head_file_hash;
  j["scene_dir"] = m.scene_dir;
  j["input_hashes"] = m.input_hashes;
  j["shot_frames"] = m.shot_frames;
  j["resolved_scene"] = m.resolved_scene;
  j["frames"] = ordered_frames;
  return j.dump(2) + "\n";
}

Manifest read_manifest(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::stringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::parse_error& e) {
    const auto [where, what] = located_parse_error(file.string(), e.what());
    throw InputError(where, "manifest", "expected JSON: " + what);
  }
  if (!j.is_object()) throw InputError({file.string(), 0, 0}, "manifest", "expected a JSON object");
  const JsonFields top(j, file.string(), "");
  Manifest m;
  m.facefarm_version = top.get<std::string>("facefarm_version", "a string");
  m.command_line = top.get<std::string>("command_line", "a string");
  m.scene_file = top.get<std::string>("scene_file", "a string");
  m.scene_hash = top.get<std::string>("scene_hash", "a string");
  m.tables_hash = top.get<std::string>("tables_hash", "a string");
  m.seed = top.get<std::uint64_t>("seed", "a non-negative integer");
  m.spp = top.get<int>("spp", "an integer");
  const auto res = top.get<std::vector<int>>("resolution", "[width, height] in pixels");
  if (res.size() != 2) top.fail("resolution", "expected [width, height] in pixels");
  m.width = res[0];
  m.height = res[1];
  m.host = top.get<std::string>("host", "a string");
  m.resolved_scene = top.get<std::string>("resolved_scene", "TOML text");
  m.head_file_hash = top.get<std::string>("head_file_hash", "a hash or \"builtin\"");
  m.scene_dir = top.get<std::string>("scene_dir", "a folder", false);
  m.input_hashes = top.get<std::map<std::string, std::string>>("input_hashes", "an object of scene key -> hash", false);
  m.shot_frames = top.get<std::vector<int>>("shot_frames", "a list of frame numbers", false);
  const auto frames = j.find("frames");
  if (frames == j.end() || !frames->is_object()) top.fail("frames", "expected an object of frame number -> record");
  for (const auto& [key, value] : frames->items()) {
    std::size_t used = 0;
    int number = -1;
    try {
      number = std::stoi(key, &used);
    } catch (const std::exception&) {
    }
    if (number < 0 || used != key.size()) top.fail("frames." + key, "expected a frame number as key");
    if (!value.is_object()) top.fail("frames." + key, "expected an object");
    const JsonFields fr(value, file.string(), "frames." + key + ".");
    ManifestFrame f;
    f.status = fr.get<std::string>("status", "\"done\", \"failed\" or \"rendering\"");
    if (f.status != "done" && f.status != "failed" && f.status != "rendering")
      fr.fail("status", "expected \"done\", \"failed\" or \"rendering\", got \"" + f.status + "\"");
    f.render_seconds = fr.get<double>("render_seconds", "seconds");
    f.spp = fr.get<int>("spp", "an integer");
    f.host = fr.get<std::string>("host", "a string");
    f.pid = fr.get<long>("pid", "an integer");
    f.finished_at = fr.get<std::string>("finished_at", "an ISO 8601 time");
    f.started_at = fr.get<std::string>("started_at", "an ISO 8601 time", false);
    f.scene_hash = fr.get<std::string>("scene_hash", "a string", false);
    // Older manifests name only the last writer's version: each frame inherits it, so it is
    // kept per frame when this manifest is rewritten (a later resume still knows it).
    f.facefarm_version = fr.get<std::string>("facefarm_version", "a string", false);
    if (f.facefarm_version.empty()) f.facefarm_version = m.facefarm_version;
    f.error = fr.get<std::string>("error", "a string", false);
    m.frames[number] = f;
  }
  return m;
}

void update_manifest_locked(const std::filesystem::path& shot_dir, const Manifest& header,
                            const std::map<int, ManifestFrame>& frames) {
  const std::filesystem::path file = manifest_path(shot_dir);
  Manifest merged = header;
  merged.frames.clear();
  std::set<int> shot_frames(header.shot_frames.begin(), header.shot_frames.end());
  if (std::filesystem::exists(file)) {
    // A manifest this cannot read (hand-edited, older format) is replaced, not fatal:
    // the EXRs on disk stay the truth about which frames are finished.
    try {
      const Manifest old = read_manifest(file);
      merged.frames = old.frames;
      shot_frames.insert(old.shot_frames.begin(), old.shot_frames.end());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "facefarm: warning: replacing unreadable %s (%s)\n", file.string().c_str(), e.what());
    }
  }
  merged.shot_frames.assign(shot_frames.begin(), shot_frames.end());
  for (const auto& [number, f] : frames) merged.frames[number] = f;
  const std::string json = manifest_to_json(merged);
  write_bytes_atomically(file, json.data(), json.size());
}

void update_manifest(const std::filesystem::path& shot_dir, const Manifest& header,
                     const std::map<int, ManifestFrame>& frames) {
  const ShotLock lock(shot_dir);
  update_manifest_locked(shot_dir, header, frames);
}

ManifestOutput manifest_output(const Manifest& manifest) {
  ManifestOutput out;
  if (manifest.resolved_scene.empty()) return out;
  try {
    const toml::table doc = toml::parse(manifest.resolved_scene);
    const auto o = doc["output"];
    if (auto v = o["name"].value<std::string>()) out.name = *v;
    if (auto v = o["tone_map"].value<std::string>()) out.tone_map = *v;
    if (auto v = o["preview_exposure"].value<double>()) out.preview_exposure = *v;
    if (auto v = o["claim_timeout"].value<double>()) out.claim_timeout_s = *v;
  } catch (const toml::parse_error&) {
    // A resolved scene this cannot parse says nothing; the callers keep their defaults.
  }
  return out;
}

std::string hash_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::uint64_t h = fnv1a64("");
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0)
    h = fnv1a64(std::string_view(buffer, static_cast<std::size_t>(in.gcount())), h);
  return hex64(h);
}

}  // namespace facefarm
