#include "renderer/farm/claims.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "renderer/farm/shot_lock.h"
#include "renderer/farm/worker_identity.h"

namespace facefarm {

namespace fs = std::filesystem;

fs::path claim_path(const fs::path& frame_file) {
  return frame_file.parent_path() / ("." + frame_file.filename().string() + ".claim");
}

std::optional<FrameClaim> read_claim(const fs::path& claim_file) {
  std::ifstream in(claim_file);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  FrameClaim c;
  try {
    const auto j = nlohmann::json::parse(text.str());
    c.host = j.at("host").get<std::string>();
    c.pid = j.at("pid").get<long>();
    c.start_ticks = j.at("start_ticks").get<std::uint64_t>();
    c.claimed_at = j.at("claimed_at").get<std::time_t>();
  } catch (const std::exception&) {
    return std::nullopt;
  }
  struct stat st {};
  c.refreshed_at = ::stat(claim_file.c_str(), &st) == 0 ? st.st_mtime : c.claimed_at;
  return c;
}

ClaimLiveness claim_liveness(const FrameClaim& claim, double timeout_s, std::time_t now) {
  if (claim.host == this_host())
    return local_process_alive(static_cast<pid_t>(claim.pid), claim.start_ticks) ? ClaimLiveness::live
                                                                               : ClaimLiveness::dead_local;
  const std::time_t last = std::max(claim.claimed_at, claim.refreshed_at);
  return double(now - last) > timeout_s ? ClaimLiveness::expired_remote : ClaimLiveness::live;
}

namespace {

bool frame_is_finished(const fs::path& frame_file, std::optional<fs::file_time_type> finished_before) {
  std::error_code ec;
  const auto written = fs::last_write_time(frame_file, ec);
  if (ec) return false;  // no such file
  return !finished_before || written >= *finished_before;
}

// Exclusive create: fails (false) if any claim file exists, whoever wrote it.
bool create_claim_file(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return false;
    throw std::runtime_error("cannot create claim " + file.string() + ": " + std::strerror(errno));
  }
  const std::time_t now = std::time(nullptr);
  const nlohmann::json j = {{"host", this_host()},
                            {"pid", static_cast<long>(::getpid())},
                            {"start_ticks", process_start_ticks(::getpid())},
                            {"claimed_at", now},
                            {"claimed_at_utc", utc_timestamp(now)}};
  const std::string text = j.dump() + "\n";
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!ok) {
    ::unlink(file.c_str());
    throw std::runtime_error("cannot write claim " + file.string());
  }
  return true;
}

bool is_mine(const std::optional<FrameClaim>& c) {
  return c && c->host == this_host() && c->pid == static_cast<long>(::getpid());
}

}  // namespace

ClaimAttempt claim_frame(const fs::path& frame_file, double timeout_s,
                         std::optional<fs::file_time_type> finished_before) {
  const ShotLock lock(frame_file.parent_path());
  ClaimAttempt attempt;
  if (frame_is_finished(frame_file, finished_before)) {
    attempt.outcome = ClaimOutcome::finished;
    return attempt;
  }
  const fs::path file = claim_path(frame_file);
  if (create_claim_file(file)) return attempt;

  // Someone's claim is there. Under the lock nobody writes claims, so an unreadable one
  // is the remains of a crash in the middle of writing it: stale.
  const auto other = read_claim(file);
  if (other && claim_liveness(*other, timeout_s, std::time(nullptr)) == ClaimLiveness::live &&
      !is_mine(other)) {
    attempt.outcome = ClaimOutcome::held;
    attempt.other = other;
    return attempt;
  }
  attempt.other = other;
  ::unlink(file.c_str());
  if (!create_claim_file(file)) throw std::runtime_error("claim " + file.string() + " reappeared under the shot lock");
  return attempt;
}

void refresh_claim(const fs::path& frame_file) {
  ::utimensat(AT_FDCWD, claim_path(frame_file).c_str(), nullptr, 0);  // now; best effort
}

void release_claim(const fs::path& frame_file) {
  const ShotLock lock(frame_file.parent_path());
  const fs::path file = claim_path(frame_file);
  if (is_mine(read_claim(file))) ::unlink(file.c_str());
}

int remove_dead_claims_of_finished_frames(const fs::path& shot_dir) {
  std::error_code ec;
  if (!fs::is_directory(shot_dir, ec)) return 0;
  const ShotLock lock(shot_dir);
  int removed = 0;
  const std::string suffix = ".claim";
  for (const auto& e : fs::directory_iterator(shot_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= 1 + suffix.size() || name.front() != '.' || !name.ends_with(suffix)) continue;
    const fs::path frame = shot_dir / name.substr(1, name.size() - 1 - suffix.size());
    if (!fs::exists(frame, ec)) continue;
    const auto claim = read_claim(e.path());
    if (claim && claim->host != this_host()) continue;
    if (claim && claim_liveness(*claim, 0, std::time(nullptr)) == ClaimLiveness::live) continue;
    if (::unlink(e.path().c_str()) == 0) ++removed;
  }
  return removed;
}

}  // namespace facefarm
