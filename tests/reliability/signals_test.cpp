// Interrupted and killed renders: SIGINT/SIGTERM abandon the frame in progress with one
// line and exit 130/143; SIGKILL at random points (inside a frame, inside the EXR or
// preview write, inside the trajectory CSV/plot writing) leaves no file that looks
// finished; a rerun completes the job with frames bit-identical to an uninterrupted run.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <regex>
#include <thread>

#include "tests/reliability/process_util.h"

namespace facefarm::reliability {
namespace {

const std::string kScene = std::string(FACEFARM_TEST_DATA) + "/tiny.toml";

std::vector<std::string> job(const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> a = {"render", kScene, "--out", out.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

int finished_frames(const fs::path& shot) {
  int n = 0;
  if (!fs::exists(shot)) return 0;
  for (const auto& e : fs::directory_iterator(shot)) n += e.path().extension() == ".exr";
  return n;
}

// Everything in the shot folder that looks finished is finished: frames read whole,
// previews decode, every preview has its frame, CSVs have all their rows.
void expect_only_finished_files(const fs::path& shot, int frame_count) {
  if (!fs::exists(shot)) return;
  for (const auto& e : fs::directory_iterator(shot)) {
    const fs::path p = e.path();
    const std::string n = p.filename().string();
    if (n.front() == '.') continue;  // hidden temporaries of a killed process: not finished-looking
    if (p.extension() == ".exr") {
      EXPECT_TRUE(frame_is_complete(p)) << p;
    }
    if (p.extension() == ".png") {
      EXPECT_TRUE(frame_is_complete(p)) << p;
    }
    if (n == "trajectory.csv") {
      const std::string text = slurp(p);
      EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), frame_count + 1) << "truncated " << p;
    }
  }
}

// The uninterrupted reference sequence, rendered once per test binary run.
const std::vector<std::vector<float>>& reference(const std::vector<std::string>& extra, const fs::path& dir) {
  static std::map<std::vector<std::string>, std::vector<std::vector<float>>> cache;
  auto it = cache.find(extra);
  if (it != cache.end()) return it->second;
  const fs::path out = dir / "reference";
  const ProcessResult r = run_facefarm(dir, job(out, extra));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::vector<float>> frames;
  for (int f = 0; f <= 4; ++f) frames.push_back(exr_pixels(out / "tiny" / frame_name(f)));
  return cache[extra] = frames;
}

void expect_matches_reference(const fs::path& shot, const std::vector<std::vector<float>>& ref) {
  for (int f = 0; f <= 4; ++f) {
    const std::vector<float> px = exr_pixels(shot / frame_name(f));
    ASSERT_FALSE(px.empty()) << f;
    EXPECT_TRUE(px == ref[f]) << "frame " << f << " differs from the uninterrupted run";
  }
}

class Interrupt : public ::testing::TestWithParam<int> {};

TEST_P(Interrupt, AbandonsTheFrameInProgressAndResumesBitIdentically) {
  const int signal = GetParam();
  const fs::path dir = scratch_dir(signal == SIGINT ? "sigint" : "sigterm");
  // ~0.3-1 s per frame: the signal lands inside frame 1 or later.
  const std::vector<std::string> extra = {"--spp", "256", "--res", "48x48", "--frames", "0-4"};
  const fs::path out = dir / "out", shot = out / "tiny";
  const pid_t pid = spawn_facefarm(dir, job(out, extra));
  for (int i = 0; i < 6000 && finished_frames(shot) < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  kill(pid, signal);
  const ProcessResult r = wait_facefarm(dir, pid);
  EXPECT_EQ(r.exit_code, 128 + signal) << r.err;
  // The last line names the signal and the abandoned frame (or says none was).
  const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
  const std::string name = signal == SIGINT ? "SIGINT" : "SIGTERM";
  const std::regex line("facefarm: interrupted by " + name +
                        "(: frame [0-9]+ abandoned \\(nothing of it written\\)| between frames: no frame abandoned); "
                        "[0-9] of 5 frame\\(s\\) finished; run the same command again to resume\n");
  EXPECT_TRUE(std::regex_match(last, line)) << last;
  EXPECT_LT(finished_frames(shot), 5) << "the signal came too late to interrupt anything";
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  expect_only_finished_files(shot, 5);
  for (const auto& e : fs::directory_iterator(shot))
    if (e.path().extension() == ".png") {
      fs::path exr = e.path();
      EXPECT_TRUE(fs::exists(exr.replace_extension(".exr"))) << "a preview of an abandoned frame: " << e.path();
    }

  const ProcessResult again = run_facefarm(dir, job(out, extra));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  expect_matches_reference(shot, reference(extra, dir));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupt, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& info) { return std::string(info.param == SIGINT ? "SIGINT" : "SIGTERM"); });

// SIGKILL after random delays spread over the whole job, from start-up to the plot
// script: whatever instant it lands, nothing that looks finished is incomplete.
TEST(Kill, RandomSigkillsLeaveNothingThatLooksFinishedAndARerunIsBitIdentical) {
  const fs::path dir = scratch_dir("kill");
  const std::vector<std::string> extra = {"--spp", "16", "--frames", "0-4"};
  const fs::path out = dir / "out", shot = out / "tiny";
  // Measure the uninterrupted job once, so the kills cover all of it.
  const auto start = std::chrono::steady_clock::now();
  const auto& ref = reference(extra, dir);
  const double job_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> at(0.0, 1.05);
  for (int round = 0; round < 8; ++round) {
    if (round % 3 == 0) fs::remove_all(out);  // kills early in fresh jobs as well as late in resumed ones
    const pid_t pid = spawn_facefarm(dir, job(out, extra));
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(at(rng) * job_ms * 1000)));
    kill(pid, SIGKILL);
    wait_facefarm(dir, pid);
    expect_only_finished_files(shot, 5);
  }
  const ProcessResult r = run_facefarm(dir, job(out, extra));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();  // stale temporaries removed
  expect_matches_reference(shot, ref);
  EXPECT_TRUE(fs::exists(shot / "trajectory.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace facefarm::reliability
