#pragma once
// Frame claims: several facefarm processes on one output (overlapping chunks, several
// machines on one shared folder) never render the same frame at once. Before rendering
// frame F a worker creates the hidden claim file `.<name>.<F>.exr.claim` beside it with
// an exclusive create (O_CREAT|O_EXCL) under the shot lock, holding its host, pid,
// process start time and claim time; it removes the claim when the frame is written, or
// when it stops (exception, SIGINT, SIGTERM). A claim whose local process is gone (or
// whose pid now belongs to another process) is taken over at once; a claim of another
// host is taken over only when it has not been refreshed for `timeout` seconds (the
// holder refreshes its claim's mtime while it renders).
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>

namespace facefarm {

struct FrameClaim {
  std::string host;
  long pid = 0;
  std::uint64_t start_ticks = 0;  // process start time (see process_start_ticks)
  std::time_t claimed_at = 0;     // seconds since the epoch
  std::time_t refreshed_at = 0;   // the claim file's mtime (last heartbeat)
};

// .<frame file name>.claim beside the frame.
std::filesystem::path claim_path(const std::filesystem::path& frame_file);

// The claim file's content, or nothing when there is no readable claim.
std::optional<FrameClaim> read_claim(const std::filesystem::path& claim_file);

enum class ClaimLiveness { live, dead_local, expired_remote };
// Whether a claim still stands: local claims by whether their process lives, remote
// ones by the age of their last refresh against `timeout_s`.
ClaimLiveness claim_liveness(const FrameClaim& claim, double timeout_s, std::time_t now);

enum class ClaimOutcome {
  claimed,   // this process holds the frame now
  finished,  // the frame file exists (and is not to be overwritten): nothing to do
  held,      // another live worker holds it
};
struct ClaimAttempt {
  ClaimOutcome outcome = ClaimOutcome::claimed;
  std::optional<FrameClaim> other;  // held: the holder; claimed: the stale claim taken over
};

// Tries to claim one frame, under the shot lock. `finished_before`: an existing frame
// file counts as finished unless it is older than this time (for --overwrite: frames
// written before the job started are rendered again, frames a parallel worker wrote
// during this job are not); std::nullopt = any existing file is finished.
ClaimAttempt claim_frame(const std::filesystem::path& frame_file, double timeout_s,
                         std::optional<std::filesystem::file_time_type> finished_before);

// Refreshes the claim's mtime (the heartbeat remote workers judge it by).
void refresh_claim(const std::filesystem::path& frame_file);

// Removes this process's claim (under the shot lock, only if it is still ours).
void release_claim(const std::filesystem::path& frame_file);

// Claims beside finished frames whose local claimer is gone (killed after writing the
// frame, before removing the claim; unreadable ones too): removed under the shot lock,
// since no worker claims a finished frame again. Returns how many were removed.
int remove_dead_claims_of_finished_frames(const std::filesystem::path& shot_dir);

}  // namespace facefarm
