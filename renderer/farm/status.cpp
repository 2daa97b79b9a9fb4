#include "renderer/farm/status.h"

#include <algorithm>
#include <ctime>
#include <map>
#include <regex>
#include <set>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "anim/core/input_error.h"
#include "renderer/farm/claims.h"
#include "renderer/farm/manifest.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

namespace fs = std::filesystem;

namespace {

// Frame files and claims of a shot: <name>.<frame>.exr and .<name>.<frame>.exr.claim.
const std::regex kFrameFile(R"(^([^.].*)\.([0-9]+)\.exr$)");
const std::regex kClaimFile(R"(^\.(.+)\.([0-9]+)\.exr\.claim$)");

}  // namespace

std::string format_frame_list(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    out += (out.empty() ? "" : ",") +
           (j == i ? std::to_string(frames[i]) : fmt::format("{}-{}", frames[i], frames[j]));
    i = j + 1;
  }
  return out;
}

bool is_shot_dir(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(manifest_path(dir), ec)) return true;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, kFrameFile)) return true;
  }
  return false;
}

ShotStatus shot_status(const fs::path& dir) {
  ShotStatus s;
  s.dir = dir;
  Manifest m;
  std::string name;  // "" = any frame name
  if (fs::exists(manifest_path(dir))) {
    try {
      m = read_manifest(manifest_path(dir));
      s.has_manifest = true;
      // output.name ("frame" by default), so a folder that also holds other EXRs is read right.
      name = manifest_output(m).name.value_or("frame");
    } catch (const std::exception& e) {
      s.notes.push_back(std::string("unreadable manifest: ") + e.what());
    }
  } else {
    s.notes.push_back("no manifest.json: only frames on disk are known");
  }

  std::set<int> on_disk;
  std::map<int, FrameClaim> claims;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string file = e.path().filename().string();
    std::smatch match;
    if (std::regex_match(file, match, kFrameFile) && (name.empty() || match[1] == name)) {
      on_disk.insert(std::stoi(match[2]));
    } else if (std::regex_match(file, match, kClaimFile) && (name.empty() || match[1] == name)) {
      if (auto c = read_claim(e.path())) claims[std::stoi(match[2])] = *c;
    }
  }

  std::set<int> expected(m.shot_frames.begin(), m.shot_frames.end());
  for (const auto& [f, record] : m.frames) expected.insert(f);
  expected.insert(on_disk.begin(), on_disk.end());
  s.expected.assign(expected.begin(), expected.end());

  // Remote claims are judged by the shot's own output.claim_timeout, as workers judge them.
  double claim_timeout = OutputSpec{}.claim_timeout_s;
  if (s.has_manifest) claim_timeout = manifest_output(m).claim_timeout_s.value_or(claim_timeout);
  const std::time_t now = std::time(nullptr);
  for (int f : s.expected) {
    if (on_disk.count(f)) {
      s.done.push_back(f);
      if (const auto r = m.frames.find(f); r != m.frames.end()) s.render_seconds += r->second.render_seconds;
      continue;
    }
    const auto claim = claims.find(f);
    if (claim != claims.end() && claim_liveness(claim->second, claim_timeout, now) == ClaimLiveness::live) {
      s.rendering.push_back(f);
      s.notes.push_back(fmt::format("frame {}: rendering on {} pid {}", f, claim->second.host, claim->second.pid));
      continue;
    }
    const auto record = m.frames.find(f);
    if (record != m.frames.end() && record->second.status == "failed") {
      s.failed.push_back(f);
      s.notes.push_back(fmt::format("frame {}: failed on {} at {}: {}", f, record->second.host,
                                    record->second.finished_at, record->second.error));
      continue;
    }
    s.missing.push_back(f);
    if (claim != claims.end())
      s.notes.push_back(fmt::format("frame {}: stale claim of {} pid {} (will be taken over)", f,
                                    claim->second.host, claim->second.pid));
    else if (record != m.frames.end() && record->second.status == "rendering")
      s.notes.push_back(fmt::format("frame {}: interrupted ({} pid {} stopped while rendering it)", f,
                                    record->second.host, record->second.pid));
  }
  return s;
}

std::vector<fs::path> find_shots(const fs::path& job_dir) {
  std::error_code ec;
  if (!fs::is_directory(job_dir, ec))
    throw InputError({}, "JOB_DIR", "expected a shot or job folder, \"" + job_dir.string() + "\" is not a folder");
  if (is_shot_dir(job_dir)) return {job_dir};
  std::vector<fs::path> shots;
  for (auto it = fs::recursive_directory_iterator(job_dir, ec); it != fs::recursive_directory_iterator(); ++it) {
    if (!it->is_directory()) continue;
    if (it->path().filename().string().front() == '.' || it.depth() >= 3) {
      it.disable_recursion_pending();
      continue;
    }
    if (is_shot_dir(it->path())) {
      shots.push_back(it->path());
      it.disable_recursion_pending();  // a shot's own subfolders are not shots
    }
  }
  if (shots.empty())
    throw InputError({}, "JOB_DIR", "expected a shot folder (manifest.json or frame EXRs) or a folder of them, found none in \"" +
                                        job_dir.string() + "\"");
  std::sort(shots.begin(), shots.end());
  return shots;
}

int print_job_status(const fs::path& job_dir, std::ostream& out) {
  const auto shots = find_shots(job_dir);
  std::size_t frames = 0, done = 0, incomplete = 0;
  for (const auto& dir : shots) {
    const ShotStatus s = shot_status(dir);
    frames += s.expected.size();
    done += s.done.size();
    if (!s.complete()) ++incomplete;
    std::string line = fmt::format("{:<40} {:>5}/{:<5} done", dir.string(), s.done.size(), s.expected.size());
    auto part = [&](const char* what, const std::vector<int>& list) {
      if (!list.empty()) line += fmt::format(", {} {} [{}]", list.size(), what, format_frame_list(list));
    };
    part("rendering", s.rendering);
    part("failed", s.failed);
    part("missing", s.missing);
    fmt::print(out, "{}{}\n", s.complete() ? "ok         " : "INCOMPLETE ", line);
    for (const auto& note : s.notes) fmt::print(out, "           {}\n", note);
  }
  fmt::print(out, "{} shot(s), {}/{} frames done{}\n", shots.size(), done, frames,
             incomplete ? fmt::format(", {} shot(s) incomplete", incomplete) : std::string(", complete"));
  return incomplete ? 3 : 0;
}

}  // namespace facefarm
