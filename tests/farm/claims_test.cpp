// Frame claims: exclusive, taken over only when stale (dead local process, or a remote
// claim not refreshed within the timeout), never over a finished frame.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "renderer/farm/claims.h"
#include "renderer/farm/worker_identity.h"
#include "tests/support/scratch_dir.h"

namespace {

namespace fs = std::filesystem;
using namespace facefarm;

class Claims : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("claims");
    frame_ = dir_ / "frame.0003.exr";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A claim file as another worker would have written it.
  void write_claim(const std::string& host, long pid, std::time_t claimed_at, std::uint64_t ticks = 0) {
    std::ofstream(claim_path(frame_)) << "{\"host\":\"" << host << "\",\"pid\":" << pid << ",\"start_ticks\":" << ticks
                                      << ",\"claimed_at\":" << claimed_at << "}\n";
    const struct timespec times[2] = {{claimed_at, 0}, {claimed_at, 0}};
    ::utimensat(AT_FDCWD, claim_path(frame_).c_str(), times, 0);
  }
  fs::path dir_, frame_;
};

// A pid that is certainly not running: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

TEST_F(Claims, NameIsHiddenBesideTheFrame) {
  EXPECT_EQ(claim_path(frame_), dir_ / ".frame.0003.exr.claim");
}

TEST_F(Claims, ClaimRecordsThisProcessAndReleaseRemovesIt) {
  const ClaimAttempt a = claim_frame(frame_, 600, std::nullopt);
  EXPECT_EQ(a.outcome, ClaimOutcome::claimed);
  EXPECT_FALSE(a.other);
  const auto c = read_claim(claim_path(frame_));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->host, this_host());
  EXPECT_EQ(c->pid, ::getpid());
  EXPECT_EQ(c->start_ticks, process_start_ticks(::getpid()));
  EXPECT_NEAR(double(c->claimed_at), double(std::time(nullptr)), 5);
  release_claim(frame_);
  EXPECT_FALSE(fs::exists(claim_path(frame_)));
}

TEST_F(Claims, LiveClaimOfAnotherProcessIsHeld) {
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    const bool ok = claim_frame(frame_, 600, std::nullopt).outcome == ClaimOutcome::claimed;
    char c = ok ? 'y' : 'n';
    (void)!::write(ready[1], &c, 1);
    ::pause();  // hold the claim until killed
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y');
  const ClaimAttempt a = claim_frame(frame_, 600, std::nullopt);
  EXPECT_EQ(a.outcome, ClaimOutcome::held);
  ASSERT_TRUE(a.other);
  EXPECT_EQ(a.other->pid, child);
  // Releasing someone else's claim is a no-op.
  release_claim(frame_);
  EXPECT_TRUE(fs::exists(claim_path(frame_)));
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  // Now the holder is dead: taken over.
  const ClaimAttempt b = claim_frame(frame_, 600, std::nullopt);
  EXPECT_EQ(b.outcome, ClaimOutcome::claimed);
  ASSERT_TRUE(b.other);
  EXPECT_EQ(b.other->pid, child);
  EXPECT_EQ(read_claim(claim_path(frame_))->pid, ::getpid());
}

TEST_F(Claims, DeadLocalPidAndReusedPidAreStale) {
  write_claim(this_host(), dead_pid(), std::time(nullptr));
  EXPECT_EQ(claim_frame(frame_, 1e6, std::nullopt).outcome, ClaimOutcome::claimed);
  // Our own pid with another start time: the pid was reused, the claimer is gone.
  write_claim(this_host(), ::getppid(), std::time(nullptr), process_start_ticks(::getppid()) + 12345);
  const ClaimAttempt a = claim_frame(frame_, 1e6, std::nullopt);
  EXPECT_EQ(a.outcome, ClaimOutcome::claimed);
  ASSERT_TRUE(a.other);
  EXPECT_EQ(a.other->pid, ::getppid());
}

TEST_F(Claims, RemoteClaimIsTakenOverOnlyAfterTheTimeout) {
  const std::time_t now = std::time(nullptr);
  write_claim("some-other-node", 1, now - 1000);
  EXPECT_EQ(claim_frame(frame_, 5000, std::nullopt).outcome, ClaimOutcome::held);
  const ClaimAttempt a = claim_frame(frame_, 600, std::nullopt);
  EXPECT_EQ(a.outcome, ClaimOutcome::claimed);
  ASSERT_TRUE(a.other);
  EXPECT_EQ(a.other->host, "some-other-node");
  // A refreshed (heartbeat) remote claim stands even though it was made long ago.
  write_claim("some-other-node", 1, now - 1000);
  ::utimensat(AT_FDCWD, claim_path(frame_).c_str(), nullptr, 0);
  EXPECT_EQ(claim_frame(frame_, 600, std::nullopt).outcome, ClaimOutcome::held);
}

// A worker killed after writing its frame but before removing the claim leaves a claim
// beside a finished frame, which no later worker looks at (finished frames are never
// claimed): the start of the next job removes it; a live or remote claim stays.
TEST_F(Claims, DeadClaimOfAFinishedFrameIsRemoved) {
  std::ofstream(frame_) << "exr";
  write_claim(this_host(), dead_pid(), std::time(nullptr));
  EXPECT_EQ(remove_dead_claims_of_finished_frames(dir_), 1);
  EXPECT_FALSE(fs::exists(claim_path(frame_)));
  write_claim(this_host(), ::getppid(), std::time(nullptr), process_start_ticks(::getppid()));
  EXPECT_EQ(remove_dead_claims_of_finished_frames(dir_), 0);
  EXPECT_TRUE(fs::exists(claim_path(frame_))) << "the claimer lives";
  write_claim("some-other-node", 1, std::time(nullptr) - 100000);
  EXPECT_EQ(remove_dead_claims_of_finished_frames(dir_), 0);
  EXPECT_TRUE(fs::exists(claim_path(frame_))) << "another host's claim is judged by its timeout when claimed";
  fs::remove(frame_);
  write_claim(this_host(), dead_pid(), std::time(nullptr));
  EXPECT_EQ(remove_dead_claims_of_finished_frames(dir_), 0);
  EXPECT_TRUE(fs::exists(claim_path(frame_))) << "an unfinished frame's stale claim is taken over by claim_frame";
}

TEST_F(Claims, UnreadableClaimIsStale) {
  std::ofstream(claim_path(frame_)) << "{\"host\": ";  // a claimer killed mid-write
  EXPECT_EQ(claim_frame(frame_, 600, std::nullopt).outcome, ClaimOutcome::claimed);
}

TEST_F(Claims, FinishedFrameIsNeverClaimed) {
  std::ofstream(frame_) << "exr";
  EXPECT_EQ(claim_frame(frame_, 600, std::nullopt).outcome, ClaimOutcome::finished);
  EXPECT_FALSE(fs::exists(claim_path(frame_)));
  // --overwrite: a frame written before the job started is claimed again, one written
  // after it (by a parallel worker of the same job) is finished.
  const auto before = fs::last_write_time(frame_);
  EXPECT_EQ(claim_frame(frame_, 600, before + std::chrono::seconds(1)).outcome, ClaimOutcome::claimed);
  release_claim(frame_);
  EXPECT_EQ(claim_frame(frame_, 600, before - std::chrono::seconds(1)).outcome, ClaimOutcome::finished);
}

// Sixteen processes race for one frame, released at once by closing a pipe, and hold
// on until all have tried: exactly one wins.
TEST_F(Claims, ExactlyOneOfManyRacingProcessesWins) {
  constexpr int kRacers = 16;
  int start[2], results[2], hold[2];
  ASSERT_EQ(::pipe(start), 0);
  ASSERT_EQ(::pipe(results), 0);
  ASSERT_EQ(::pipe(hold), 0);
  std::vector<pid_t> kids;
  for (int i = 0; i < kRacers; ++i) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(start[1]);
      ::close(hold[1]);
      char c;
      (void)!::read(start[0], &c, 1);  // returns at EOF: the start signal
      c = claim_frame(frame_, 600, std::nullopt).outcome == ClaimOutcome::claimed ? 'w' : 'l';
      (void)!::write(results[1], &c, 1);
      (void)!::read(hold[0], &c, 1);  // alive until the parent has every answer
      ::_exit(0);
    }
    kids.push_back(pid);
  }
  ::close(start[0]);
  ::close(start[1]);
  int winners = 0, losers = 0;
  for (int i = 0; i < kRacers; ++i) {
    char c = 0;
    ASSERT_EQ(::read(results[0], &c, 1), 1);
    (c == 'w' ? winners : losers)++;
  }
  ::close(hold[1]);
  for (pid_t k : kids) ::waitpid(k, nullptr, 0);
  EXPECT_EQ(winners, 1);
  EXPECT_EQ(losers, kRacers - 1);
}

}  // namespace
