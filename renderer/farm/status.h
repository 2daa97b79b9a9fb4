#pragma once
// `facefarm status JOB_DIR`: per shot which frames are done, in progress, failed or
// missing, from what is on disk (the EXRs are the truth about finished frames), the
// shot's manifest.json (which frames the shot is meant to have, which failed) and the
// frame claims (who is rendering what right now).
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace facefarm {

struct ShotStatus {
  std::filesystem::path dir;
  bool has_manifest = false;
  std::vector<int> expected;     // every frame the shot is meant to have
  std::vector<int> done;         // the EXR exists
  std::vector<int> rendering;    // not done, held by a live claim
  std::vector<int> failed;       // not done, the manifest says failed
  std::vector<int> missing;      // not done and nobody on it (never started, killed, stale claim)
  double render_seconds = 0;     // sum of the manifest's render times of the done frames
  std::vector<std::string> notes;  // "frame 3: rendering on nodeA pid 123", first failure reason, ...
  bool complete() const { return !expected.empty() && done.size() == expected.size(); }
};

// A shot folder holds manifest.json or frame EXRs.
bool is_shot_dir(const std::filesystem::path& dir);

// The status of one shot folder.
ShotStatus shot_status(const std::filesystem::path& dir);

// The shots of JOB_DIR: itself if it is a shot folder, else the shot folders below it
// (any depth up to 3, in name order). Throws InputError when there are none.
std::vector<std::filesystem::path> find_shots(const std::filesystem::path& job_dir);

// Prints one line per shot and a summary; returns the exit code: 0 when every shot is
// complete, 3 while any frame is not done.
int print_job_status(const std::filesystem::path& job_dir, std::ostream& out);

// "0-4,7,9-10": ascending frame numbers as ranges.
std::string format_frame_list(const std::vector<int>& frames);

}  // namespace facefarm
