// Kills and signals inside the writing of everything beside the frames: the trajectory
// CSVs and plots, the manifest, and videos (`facefarm encode`, with its ffmpeg child).
// SIGKILL at random instants of jobs made of little else leaves nothing that looks
// finished (a manifest always reads whole, every frame it calls done is there, CSVs have
// every row, PNG/PDF plots are whole, an MP4 is one ffprobe decodes); a rerun completes
// with the same bytes (CSVs) or a valid video of every frame. SIGINT/SIGTERM during an
// encode kill ffmpeg, remove its temporaries and exit 130/143 with one line.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <regex>
#include <thread>

#include "renderer/farm/manifest.h"
#include "renderer/farm/subprocess.h"
#include "tests/reliability/process_util.h"

namespace facefarm::reliability {
namespace {

const std::string kScene = std::string(FACEFARM_TEST_DATA) + "/tiny.toml";

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

// Spawns, sleeps a random part (0-105 %) of `job_ms`, SIGKILLs, reaps.
void kill_at_random(const fs::path& dir, const std::vector<std::string>& args, double job_ms, std::mt19937& rng) {
  std::uniform_real_distribution<double> at(0.0, 1.05);
  const pid_t pid = spawn_facefarm(dir, args);
  std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(at(rng) * job_ms * 1000)));
  kill(pid, SIGKILL);
  wait_facefarm(dir, pid);
}

// A manifest that exists reads whole, and every frame it records as done is on disk.
void expect_manifest_whole(const fs::path& shot) {
  const fs::path m = shot / "manifest.json";
  if (!fs::exists(m)) return;
  Manifest manifest;
  ASSERT_NO_THROW(manifest = read_manifest(m)) << slurp(m);
  for (const auto& [f, record] : manifest.frames)
    if (record.status == "done") {
      EXPECT_TRUE(frame_is_complete(shot / frame_name(f))) << "done but missing: " << f;
    }
}

int csv_rows(const fs::path& p) {
  const std::string text = slurp(p);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// The trajectory files that exist are whole.
void expect_trajectory_files_whole(const fs::path& shot, const std::string& csv, const std::string& segments) {
  if (fs::exists(shot / "trajectory.csv")) {
    EXPECT_EQ(slurp(shot / "trajectory.csv"), csv) << "torn trajectory.csv";
  }
  if (fs::exists(shot / "trajectory_segments.csv")) {
    EXPECT_EQ(slurp(shot / "trajectory_segments.csv"), segments) << "torn trajectory_segments.csv";
  }
  if (fs::exists(shot / "trajectory.png")) {
    EXPECT_TRUE(frame_is_complete(shot / "trajectory.png"));
  }
  if (fs::exists(shot / "trajectory.pdf")) {
    const std::string pdf = slurp(shot / "trajectory.pdf");
    EXPECT_NE(pdf.find("%%EOF", pdf.size() > 32 ? pdf.size() - 32 : 0), std::string::npos) << "torn trajectory.pdf";
  }
}

// The frames are rendered once; then the job is only the trajectory export (CSVs and
// the plot script) and the manifest: every kill lands inside that writing.
TEST(KillSideFiles, InsideTrajectoryCsvAndPlotWritingNothingLooksFinishedAndARerunRestoresThem) {
  const fs::path dir = scratch_dir("kill_traj"), out = dir / "out", shot = out / "tiny";
  const std::vector<std::string> job = {"render", kScene, "--out", out.string(), "--frames", "0-4"};
  ASSERT_EQ(run_facefarm(dir, job).exit_code, 0);
  const std::string csv = slurp(shot / "trajectory.csv"), segments = slurp(shot / "trajectory_segments.csv");
  ASSERT_EQ(csv_rows(shot / "trajectory.csv"), 6);  // header + frames 0-4
  ASSERT_TRUE(fs::exists(shot / "trajectory.png")) << "the plot script did not run (python3-matplotlib?)";
  const auto remove_trajectories = [&] {
    for (const char* f : {"trajectory.csv", "trajectory_segments.csv", "trajectory.png", "trajectory.pdf"})
      fs::remove(shot / f);
  };
  remove_trajectories();
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run_facefarm(dir, job).exit_code, 0);
  const double job_ms = elapsed_ms(start);
  std::mt19937 rng(7);
  for (int round = 0; round < 8; ++round) {
    if (round % 2 == 0) remove_trajectories();  // some kills meet a half-restored set
    kill_at_random(dir, job, job_ms, rng);
    expect_trajectory_files_whole(shot, csv, segments);
    expect_manifest_whole(shot);
  }
  const ProcessResult r = run_facefarm(dir, job);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  EXPECT_EQ(slurp(shot / "trajectory.csv"), csv);
  EXPECT_EQ(slurp(shot / "trajectory_segments.csv"), segments);
  EXPECT_TRUE(frame_is_complete(shot / "trajectory.png"));
  fs::remove_all(dir);
}

// A plot script still running when facefarm is SIGKILLed must not live on and write into
// the shot afterwards (under load an orphaned plot used to land its temporary in the
// next run's folder): it ends within a moment, through its own clean-up. The stand-in
// script marks its start, then sleeps for 8 s unless something stops it.
TEST(KillSideFiles, APlotScriptEndsWithAKilledFacefarmAndCleansUp) {
  const fs::path dir = scratch_dir("plot_orphan"), out = dir / "out";
  const fs::path script = dir / "slow_plot.py";
  {
    std::ofstream s(script);
    s << "import os, sys, time\n"
         "d = os.path.dirname(os.path.abspath(__file__))\n"
         "open(os.path.join(d, 'started'), 'w').close()\n"
         "try:\n"
         "    for _ in range(160):\n"
         "        time.sleep(0.05)\n"
         "    open(os.path.join(d, 'finished'), 'w').close()\n"
         "finally:\n"
         "    open(os.path.join(d, 'cleaned'), 'w').close()\n";
  }
  ASSERT_EQ(setenv("FACEFARM_PLOT_SCRIPT", script.c_str(), 1), 0);
  const pid_t pid = spawn_facefarm(dir, {"render", kScene, "--out", out.string(), "--frames", "0-1"});
  unsetenv("FACEFARM_PLOT_SCRIPT");
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(dir / "started") && elapsed_ms(start) < 120000)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(dir / "started")) << slurp(dir / "stderr");
  kill(pid, SIGKILL);
  wait_facefarm(dir, pid);
  const auto killed = std::chrono::steady_clock::now();
  while (!fs::exists(dir / "cleaned") && elapsed_ms(killed) < 4000)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(fs::exists(dir / "cleaned")) << "the plot script outlived facefarm by 4 s";
  EXPECT_FALSE(fs::exists(dir / "finished")) << "the orphaned plot script ran to its end";
  // Let a surviving script (the failure) finish before the folder goes.
  while (!fs::exists(dir / "cleaned") && elapsed_ms(killed) < 10000)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  fs::remove_all(dir);
}

// A kill after trajectory.csv but before the segment table or the plots: the rerun, with
// every frame done, must still restore what is missing (it used to look at the CSV only).
TEST(KillSideFiles, ARerunRestoresTrajectoryFilesAKillLeftMissing) {
  const fs::path dir = scratch_dir("traj_missing"), out = dir / "out", shot = out / "tiny";
  const std::vector<std::string> job = {"render", kScene, "--out", out.string(), "--frames", "0-1"};
  ASSERT_EQ(run_facefarm(dir, job).exit_code, 0);
  for (const char* missing : {"trajectory_segments.csv", "trajectory.png", "trajectory.pdf"}) {
    fs::remove(shot / missing);
    const ProcessResult r = run_facefarm(dir, job);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(shot / missing)) << missing << " was not restored";
  }
  fs::remove_all(dir);
}

// 8x8 pixels at 1 spp: a frame costs about as much as the two manifest updates around
// it, so random kills land inside manifest writes often.
TEST(KillSideFiles, InsideManifestUpdatesTheManifestAlwaysReadsWholeAndARerunIsBitIdentical) {
  const fs::path dir = scratch_dir("kill_manifest"), out = dir / "out", shot = out / "tiny";
  const std::vector<std::string> job = {"render", kScene, "--out", out.string(), "--frames", "0-4", "--res", "8x8",
                                        "--spp", "1", "--no-trajectories"};
  const fs::path ref = dir / "reference";
  std::vector<std::string> ref_job = job;
  ref_job[3] = ref.string();
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run_facefarm(dir, ref_job).exit_code, 0);
  const double job_ms = elapsed_ms(start);
  std::mt19937 rng(21);
  for (int round = 0; round < 10; ++round) {
    if (round % 3 == 0) fs::remove_all(out);
    kill_at_random(dir, job, job_ms, rng);
    expect_manifest_whole(shot);
  }
  const ProcessResult r = run_facefarm(dir, job);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  const Manifest m = read_manifest(shot / "manifest.json");
  for (int f = 0; f <= 4; ++f) {
    EXPECT_EQ(m.frames.at(f).status, "done") << f;
    const auto px = exr_pixels(shot / frame_name(f));
    ASSERT_FALSE(px.empty()) << f;
    EXPECT_TRUE(px == exr_pixels(ref / "tiny" / frame_name(f))) << "frame " << f << " differs";
  }
  fs::remove_all(dir);
}

// ffprobe's count of decodable video frames (0: not a video it can read).
int decoded_frames(const fs::path& video) {
  const auto ffprobe = find_program("ffprobe");
  if (!ffprobe || !fs::exists(video)) return 0;
  const fs::path log = video.parent_path() / "probe.txt";
  if (run_process({ffprobe->string(), "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                   "stream=nb_read_frames", "-of", "csv=p=0", video.string()},
                  log) != 0)
    return 0;
  const int n = std::atoi(slurp(log).c_str());
  fs::remove(log);
  return n;
}

// A shot of `count` frames to encode: one rendered frame, copied (encoding reads EXRs).
fs::path make_encode_shot(const fs::path& dir, int count) {
  const fs::path out = dir / "out", shot = out / "tiny";
  const ProcessResult r = run_facefarm(
      dir, {"render", kScene, "--out", out.string(), "--frames", "4", "--res", "160x120", "--no-trajectories"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (int f = 0; f < count; ++f)
    if (f != 4) fs::copy_file(shot / frame_name(4), shot / frame_name(f));
  return shot;
}

// Processes whose command line mentions `needle` (an orphaned ffmpeg writing our temporary).
int processes_mentioning(const std::string& needle) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    n += cmd.find(needle) != std::string::npos && cmd.find("ffmpeg") != std::string::npos;
  }
  return n;
}

TEST(KillSideFiles, InsideAnEncodeNoVideoLooksFinishedAndARerunWritesAValidOne) {
  if (!find_program("ffmpeg") || !find_program("ffprobe")) GTEST_SKIP() << "needs ffmpeg and ffprobe";
  const fs::path dir = scratch_dir("kill_encode");
  const int count = 60;
  const fs::path shot = make_encode_shot(dir, count), mp4 = shot / "tiny.mp4";
  const std::vector<std::string> encode = {"encode", shot.string(), "--lossless", "png"};
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run_facefarm(dir, encode).exit_code, 0);
  const double job_ms = elapsed_ms(start);
  ASSERT_EQ(decoded_frames(mp4), count);
  std::mt19937 rng(5);
  for (int round = 0; round < 6; ++round) {
    if (round % 2 == 0) {  // kills of a first encode as well as of one replacing a finished video
      fs::remove(mp4);
      fs::remove_all(shot / "tiny_png");
    }
    kill_at_random(dir, encode, job_ms, rng);
    if (fs::exists(mp4)) {
      EXPECT_EQ(decoded_frames(mp4), count) << "round " << round;
    }
    if (fs::exists(shot / "tiny_png")) {
      int pngs = 0;
      for (const auto& e : fs::directory_iterator(shot / "tiny_png")) pngs += frame_is_complete(e.path());
      EXPECT_EQ(pngs, count) << "a PNG sequence with frames missing, round " << round;
    }
  }
  for (int i = 0; i < 200 && processes_mentioning(dir.string()) > 0; ++i)  // orphaned ffmpegs end at EOF
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const ProcessResult r = run_facefarm(dir, encode);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(decoded_frames(mp4), count);
  EXPECT_TRUE(leftovers(shot).empty()) << leftovers(shot).front();  // stale temporaries removed
  fs::remove_all(dir);
}

class EncodeInterrupt : public ::testing::TestWithParam<int> {};

TEST_P(EncodeInterrupt, KillsFfmpegRemovesTheTemporariesAndExitsWithOneLine) {
  if (!find_program("ffmpeg") || !find_program("ffprobe")) GTEST_SKIP() << "needs ffmpeg and ffprobe";
  const int signal = GetParam();
  const fs::path dir = scratch_dir(signal == SIGINT ? "encode_sigint" : "encode_sigterm");
  const int count = 150;
  const fs::path shot = make_encode_shot(dir, count), mp4 = shot / "tiny.mp4";
  const std::vector<std::string> encode = {"encode", shot.string()};
  const pid_t pid = spawn_facefarm(dir, encode);
  // ffmpeg has opened its temporary output: the encode is under way.
  const auto temporary_exists = [&] {
    for (const auto& e : fs::directory_iterator(shot))
      if (e.path().filename().string().rfind(".tiny.mp4.tmp-", 0) == 0) return true;
    return false;
  };
  for (int i = 0; i < 3000 && !temporary_exists(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_TRUE(temporary_exists()) << "the encode finished before the signal could be sent";
  kill(pid, signal);
  const ProcessResult r = wait_facefarm(dir, pid);
  EXPECT_EQ(r.exit_code, 128 + signal) << r.err;
  EXPECT_EQ(r.err, std::string("facefarm: interrupted by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") +
                       " while encoding " + fs::weakly_canonical(mp4).string() +
                       ": nothing of it written; run the same command again\n");
  EXPECT_FALSE(fs::exists(mp4));
  EXPECT_TRUE(leftovers(shot).empty()) << leftovers(shot).front();
  EXPECT_EQ(processes_mentioning(dir.string()), 0) << "ffmpeg is still running";
  const ProcessResult again = run_facefarm(dir, encode);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(decoded_frames(mp4), count);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Signals, EncodeInterrupt, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& info) { return std::string(info.param == SIGINT ? "SIGINT" : "SIGTERM"); });

}  // namespace
}  // namespace facefarm::reliability
