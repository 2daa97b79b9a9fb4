// The farm through the facefarm program: two workers on one job render every frame
// exactly once, a stale claim of a dead pid is taken over, SIGTERM drops the claim, and
// `facefarm status` reports done / in-progress / failed / missing frames with its exit code.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "renderer/farm/claims.h"
#include "renderer/farm/manifest.h"
#include "renderer/farm/worker_identity.h"
#include "tests/support/facefarm_process.h"
#include "tests/support/scratch_dir.h"

namespace {

namespace fs = std::filesystem;
using namespace facefarm;
using facefarm::test::slurp;

class FarmCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("farmcli");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Starts facefarm with stdout/stderr into <dir>/<log>.out / .err.
  pid_t spawn(std::vector<std::string> args, const std::string& log) {
    return facefarm::test::spawn_facefarm(std::move(args), dir_ / (log + ".out"), dir_ / (log + ".err"));
  }
  int wait_exit(pid_t pid) { return facefarm::test::wait_exit(pid); }
  int run(std::vector<std::string> args, const std::string& log = "run") { return wait_exit(spawn(std::move(args), log)); }

  std::vector<std::string> render_args(std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"render", std::string(FACEFARM_TEST_DATA) + "/tiny.toml", "--out", (dir_ / "out").string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  fs::path shot() const { return dir_ / "out" / "tiny"; }
  fs::path frame(int f) const {
    char name[32];
    std::snprintf(name, sizeof name, "frame.%04d.exr", f);
    return shot() / name;
  }
  fs::path dir_;
};

// The frame numbers a worker's log says it rendered ("frame N (i/n) done in ...").
std::vector<int> frames_rendered(const std::string& log) {
  std::vector<int> frames;
  const std::regex done(R"(^frame ([0-9]+) \([0-9]+/[0-9]+\) done in )");
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, done)) frames.push_back(std::stoi(m[1]));
  }
  return frames;
}

std::vector<fs::path> claim_files(const fs::path& dir) {
  std::vector<fs::path> claims;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".claim") claims.push_back(e.path());
  return claims;
}

TEST_F(FarmCli, TwoWorkersOnOneJobRenderEveryFrameExactlyOnce) {
  // 12 frames of enough work (~0.1-0.3 s each) that the two workers overlap all along.
  const auto args = render_args({"--frames", "0-11", "--spp", "64", "--res", "48x48", "--threads", "1",
                                 "--no-trajectories"});
  const pid_t a = spawn(args, "a");
  const pid_t b = spawn(args, "b");
  ASSERT_EQ(wait_exit(a), 0) << slurp(dir_ / "a.err");
  ASSERT_EQ(wait_exit(b), 0) << slurp(dir_ / "b.err");
  const auto by_a = frames_rendered(slurp(dir_ / "a.err"));
  const auto by_b = frames_rendered(slurp(dir_ / "b.err"));
  std::multiset<int> all(by_a.begin(), by_a.end());
  all.insert(by_b.begin(), by_b.end());
  EXPECT_EQ(all.size(), 12u) << slurp(dir_ / "a.err") << slurp(dir_ / "b.err");
  for (int f = 0; f < 12; ++f) EXPECT_EQ(all.count(f), 1u) << "frame " << f;
  EXPECT_FALSE(by_a.empty());
  EXPECT_FALSE(by_b.empty()) << "the second worker found nothing to do; the test shows nothing";

  // The manifest agrees: 12 frames done, each by the worker whose log says so.
  const Manifest m = read_manifest(manifest_path(shot()));
  ASSERT_EQ(m.frames.size(), 12u);
  for (int f : by_a) EXPECT_EQ(m.frames.at(f).pid, a) << f;
  for (int f : by_b) EXPECT_EQ(m.frames.at(f).pid, b) << f;
  for (const auto& [f, rec] : m.frames) EXPECT_EQ(rec.status, "done") << f;
  EXPECT_TRUE(claim_files(shot()).empty());
}

TEST_F(FarmCli, StaleClaimOfADeadPidIsTakenOver) {
  fs::create_directories(shot());
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  std::ofstream(claim_path(frame(2))) << "{\"host\":\"" << this_host() << "\",\"pid\":" << dead
                                      << ",\"start_ticks\":0,\"claimed_at\":" << std::time(nullptr) << "}\n";
  ASSERT_EQ(run(render_args({"--no-trajectories"})), 0) << slurp(dir_ / "run.err");
  const std::string err = slurp(dir_ / "run.err");
  EXPECT_NE(err.find("frame 2: took over the stale claim of " + this_host() + " pid " + std::to_string(dead)),
            std::string::npos) << err;
  EXPECT_EQ(frames_rendered(err), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(claim_files(shot()).empty());
}

TEST_F(FarmCli, LiveRemoteClaimIsSkippedAndResumeRendersIt) {
  fs::create_directories(shot());
  std::ofstream(claim_path(frame(3))) << "{\"host\":\"other-node\",\"pid\":4242,\"start_ticks\":0,\"claimed_at\":"
                                      << std::time(nullptr) << "}\n";
  ASSERT_EQ(run(render_args({"--no-trajectories"})), 0);
  const std::string err = slurp(dir_ / "run.err");
  EXPECT_EQ(frames_rendered(err), (std::vector<int>{0, 1, 2, 4}));
  EXPECT_NE(err.find("frame 3 skipped: being rendered by other-node pid 4242"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(frame(3)));

  // status: 4 done, frame 3 in progress on the other node; exit 3 while it is not done.
  EXPECT_EQ(run({"status", shot().string()}, "status"), 3);
  std::string out = slurp(dir_ / "status.out");
  EXPECT_NE(out.find("4/5     done, 1 rendering [3]"), std::string::npos) << out;
  EXPECT_NE(out.find("frame 3: rendering on other-node pid 4242"), std::string::npos) << out;

  // The claim goes stale (no heartbeat within output.claim_timeout): taken over.
  const struct timespec old[2] = {{std::time(nullptr) - 100, 0}, {std::time(nullptr) - 100, 0}};
  ::utimensat(AT_FDCWD, claim_path(frame(3)).c_str(), old, 0);
  std::ofstream(claim_path(frame(3))) << "{\"host\":\"other-node\",\"pid\":4242,\"start_ticks\":0,\"claimed_at\":"
                                      << std::time(nullptr) - 100 << "}\n";
  ::utimensat(AT_FDCWD, claim_path(frame(3)).c_str(), old, 0);
  ASSERT_EQ(run(render_args({"--no-trajectories", "--claim-timeout", "50"})), 0);
  EXPECT_EQ(frames_rendered(slurp(dir_ / "run.err")), (std::vector<int>{3}));
  EXPECT_EQ(run({"status", (dir_ / "out").string()}, "status"), 0);  // the job folder: one complete shot
  out = slurp(dir_ / "status.out");
  EXPECT_NE(out.find("5/5     done"), std::string::npos) << out;
  EXPECT_NE(out.find("1 shot(s), 5/5 frames done, complete"), std::string::npos) << out;
}

// Resume keeps every finished frame, but a frame the manifest records as rendered from
// another resolved scene (the shot re-run with other settings) is named in one warning
// line, so a mixed shot is never silent; the same scene again warns about nothing.
TEST_F(FarmCli, ResumeNamesFramesKeptFromAnotherSceneInOneWarning) {
  ASSERT_EQ(run(render_args({"--no-trajectories", "--frames", "0-1"})), 0);
  ASSERT_EQ(run(render_args({"--no-trajectories", "--frames", "0-2"})), 0);
  std::string err = slurp(dir_ / "run.err");
  EXPECT_EQ(frames_rendered(err), (std::vector<int>{2}));
  EXPECT_EQ(err.find("warning"), std::string::npos) << err;

  ASSERT_EQ(run(render_args({"--no-trajectories", "--set", "render.spp=3"})), 0);
  err = slurp(dir_ / "run.err");
  EXPECT_EQ(frames_rendered(err), (std::vector<int>{3, 4}));
  const std::regex warning(R"(facefarm: warning: [^\n]*tiny: frames 0-2 were rendered from another scene [^\n]*--overwrite[^\n]*\n)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, warning)) << err;
  EXPECT_EQ(err.find("warning", m.position(0) + m.length(0)), std::string::npos) << "one line only:\n" << err;
}

// Frames from an older facefarm stay named on every resume, not only the first: the
// version is the frame's own, not the manifest header's (which each run rewrites).
TEST_F(FarmCli, ResumeNamesFramesOfAnotherVersionOnEveryResume) {
  ASSERT_EQ(run(render_args({"--no-trajectories", "--frames", "0-1"})), 0);
  {
    std::string text = slurp(manifest_path(shot()));
    text = std::regex_replace(text, std::regex(R"("facefarm_version": "[^"]*")"), R"("facefarm_version": "0.0.1")");
    std::ofstream(manifest_path(shot())) << text;
  }
  const std::regex warning(R"(facefarm: warning: [^\n]*tiny: frames 0-1 are kept from a run of facefarm 0.0.1 [^\n]*\n)");
  for (const char* frames : {"0-2", "0-3"}) {
    ASSERT_EQ(run(render_args({"--no-trajectories", "--frames", frames})), 0);
    const std::string err = slurp(dir_ / "run.err");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(err, m, warning)) << "resume of " << frames << ":\n" << err;
    EXPECT_EQ(err.find("warning", m.position(0) + m.length(0)), std::string::npos) << "one line only:\n" << err;
  }
}

// A manifest from before frames recorded their version (only the header names one): its
// frames keep that version through the first resume's rewrite, so the second still warns.
TEST_F(FarmCli, ResumeNamesFramesOfAnOlderManifestWithoutPerFrameVersions) {
  ASSERT_EQ(run(render_args({"--no-trajectories", "--frames", "0-1"})), 0);
  {
    std::string text = slurp(manifest_path(shot()));
    text = std::regex_replace(text, std::regex(R"(,\s*"facefarm_version": "[^"]*")"), "");
    text = std::regex_replace(text, std::regex(R"("facefarm_version": "[^"]*")"), R"("facefarm_version": "0.0.1")");
    ASSERT_EQ(text.find("facefarm_version"), text.rfind("facefarm_version")) << "one version left, the header's";
    std::ofstream(manifest_path(shot())) << text;
  }
  const std::regex warning(R"(facefarm: warning: [^\n]*tiny: frames 0-1 are kept from a run of facefarm 0.0.1 [^\n]*\n)");
  for (const char* frames : {"0-2", "0-3"}) {
    ASSERT_EQ(run(render_args({"--no-trajectories", "--frames", frames})), 0);
    const std::string err = slurp(dir_ / "run.err");
    EXPECT_TRUE(std::regex_search(err, warning)) << "resume of " << frames << ":\n" << err;
  }
}

TEST_F(FarmCli, SigtermDropsTheClaimAndStatusShowsTheFrameMissing) {
  const pid_t pid = spawn(render_args({"--spp", "4096", "--res", "48x48", "--threads", "1", "--no-trajectories"}), "w");
  // Wait until frame 0 is claimed and recorded as rendering, then stop the worker.
  auto rendering = [&] {
    if (!fs::exists(shot()) || claim_files(shot()).empty() || !fs::exists(manifest_path(shot()))) return false;
    const Manifest m = read_manifest(manifest_path(shot()));
    return m.frames.count(0) && m.frames.at(0).status == "rendering";
  };
  for (int i = 0; i < 3000 && !rendering(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_FALSE(claim_files(shot()).empty());
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 128 + SIGTERM);
  EXPECT_TRUE(claim_files(shot()).empty()) << "the claim outlived its worker";

  EXPECT_EQ(run({"status", shot().string()}, "status"), 3);
  const std::string out = slurp(dir_ / "status.out");
  EXPECT_NE(out.find("INCOMPLETE"), std::string::npos) << out;
  EXPECT_NE(out.find("missing [0-4]"), std::string::npos) << out;
  EXPECT_NE(out.find("frame 0: interrupted"), std::string::npos) << out;
}

// GLIBC_TUNABLES as a running process was exec'd with (/proc/<pid>/environ), "(unset)"
// when absent. glibc 2.36 parses the variable in place, writing a NUL over each ':', so
// the pieces after the first are re-joined here.
std::string exec_tunables(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
  std::string value = "(unset)";
  bool in_tunables = false;
  for (std::string e; std::getline(in, e, '\0');) {
    if (e.rfind("GLIBC_TUNABLES=", 0) == 0) {
      value = e.substr(15);
      in_tunables = true;
    } else if (in_tunables && e.rfind("glibc.", 0) == 0) {
      value += ":" + e;
    } else {
      in_tunables = false;
    }
  }
  return value;
}

TEST_F(FarmCli, RenderReExecutesItselfOnceWithTheAllocatorTuned) {
  // The worker re-executes itself (same pid) with glibc's tunables appended, unless told
  // not to or already tuned; read from the running render's own environment.
  auto tunables_of_a_running_render = [&](const std::vector<std::string>& env) {
    fs::remove_all(dir_ / "out");
    const pid_t pid = facefarm::test::spawn_facefarm(
        render_args({"--spp", "4096", "--res", "48x48", "--threads", "1", "--no-trajectories"}), dir_ / "w.out",
        dir_ / "w.err", env);
    // Claiming frame 0 happens after start-up, so the final image is the one running.
    for (int i = 0; i < 3000 && !(fs::exists(shot()) && !claim_files(shot()).empty()); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const std::string tunables = exec_tunables(pid);
    ::kill(pid, SIGTERM);
    EXPECT_EQ(wait_exit(pid), 128 + SIGTERM) << slurp(dir_ / "w.err");
    return tunables;
  };
  EXPECT_EQ(tunables_of_a_running_render({"GLIBC_TUNABLES=", "FACEFARM_MALLOC_TUNING=on"}),
            "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=1073741824");
  EXPECT_EQ(tunables_of_a_running_render({"GLIBC_TUNABLES=glibc.malloc.hugetlb=0", "FACEFARM_MALLOC_TUNING=on"}),
            "glibc.malloc.hugetlb=0");  // the user's own setting is left as it is
  EXPECT_EQ(tunables_of_a_running_render({"GLIBC_TUNABLES=glibc.malloc.arena_max=2", "FACEFARM_MALLOC_TUNING=off"}),
            "glibc.malloc.arena_max=2");
}

TEST_F(FarmCli, StatusNamesFailedFramesAndRejectsAFolderWithoutShots) {
  ASSERT_EQ(run(render_args({"--frames", "0-1", "--no-trajectories"})), 0);
  // The shot is meant to have frames 0-4 (the whole timeline); mark frame 3 failed as a
  // worker that hit a full disk would have.
  Manifest m = read_manifest(manifest_path(shot()));
  m.shot_frames = {0, 1, 2, 3, 4};
  ManifestFrame failed = m.frames.at(0);
  failed.status = "failed";
  failed.error = "cannot write frame.0003.exr: No space left on device";
  update_manifest(shot(), m, {{3, failed}});
  EXPECT_EQ(run({"status", shot().string()}, "status"), 3);
  const std::string out = slurp(dir_ / "status.out");
  EXPECT_NE(out.find("2/5     done, 1 failed [3], 2 missing [2,4]"), std::string::npos) << out;
  EXPECT_NE(out.find("No space left on device"), std::string::npos) << out;

  fs::create_directories(dir_ / "empty");
  EXPECT_EQ(run({"status", (dir_ / "empty").string()}, "status"), 2);
  const std::string err = slurp(dir_ / "status.err");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("found none"), std::string::npos) << err;
}

}  // namespace

namespace {

// The seconds of `facefarm info`'s estimate line: "estimate     ~3.2s (3.2 s) for ...".
double estimated_seconds(const std::string& info) {
  std::smatch m;
  const std::regex line(R"(estimate +~\S+ \(([0-9.]+) s\) for ([0-9]+) frame)");
  return std::regex_search(info, m, line) ? std::stod(m[1]) : -1;
}

TEST_F(FarmCli, InfoEstimateFromAMeasuredProbeHoldsForARealRender) {
  // 5 frames at 64x64, 32 spp: the estimate, then the render itself, timed the same way
  // (the whole process, scene setup included), on the same (possibly busy) machine.
  const std::vector<std::string> settings = {"--res", "64x64", "--spp", "32", "--threads", "1"};
  std::vector<std::string> info = {"info", std::string(FACEFARM_TEST_DATA) + "/tiny.toml"};
  info.insert(info.end(), settings.begin(), settings.end());
  auto args = render_args({"--no-trajectories"});
  args.insert(args.end(), settings.begin(), settings.end());
  // The fixed constant it replaces was off by 8x on the demo; a measured probe must land
  // within a factor of 3 either way. Both are wall-clock on a shared machine, so a load
  // change between the probe and the render can break one pairing: the estimate passes
  // when one of two pairings lands (a wrong estimate misses both).
  std::string last;
  bool landed = false;
  for (int attempt = 0; attempt < 2 && !landed; ++attempt) {
    ASSERT_EQ(run(info, "info"), 0) << slurp(dir_ / "info.err");
    const std::string text = slurp(dir_ / "info.out");
    const double estimate = estimated_seconds(text);
    ASSERT_GT(estimate, 0) << text;
    // The basis is printed: the measured rate and what the estimate multiplies.
    EXPECT_NE(text.find("samples/s measured"), std::string::npos) << text;
    EXPECT_NE(text.find("64x64 = 4096 pixels x 32 spp"), std::string::npos) << text;
    EXPECT_NE(text.find("for 5 frame(s) on 1 thread(s)"), std::string::npos) << text;
    fs::remove_all(dir_ / "out");  // finished frames would be skipped, not rendered again
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(run(args), 0);
    const double actual = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    landed = estimate > actual / 3 && estimate < actual * 3;
    last = text + "actual " + std::to_string(actual) + " s";
    std::printf("attempt %d: estimate %.2f s, actual %.2f s (ratio %.2f)\n", attempt + 1, estimate, actual,
                estimate / actual);
  }
  EXPECT_TRUE(landed) << last;
}

}  // namespace

namespace {

// scripts/plot_trajectories.py --out: a file name writes that file, a prefix writes both.
TEST_F(FarmCli, PlotScriptOutIsAFileNameOrAPrefix) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no matplotlib";
  const fs::path csv = dir_ / "t.csv";
  ASSERT_EQ(run({"trajectory", std::string(FACEFARM_TEST_DATA) + "/tiny.toml", "--group", "3", "--csv", csv.string()}), 0);
  const std::string script = std::string(FACEFARM_SOURCE_DIR) + "/scripts/plot_trajectories.py";
  auto plot = [&](const fs::path& out) {
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + csv.string() + "' --out '" + out.string() + "' >/dev/null 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(plot(dir_ / "trajectory.png"), 0);
  EXPECT_TRUE(fs::exists(dir_ / "trajectory.png"));
  EXPECT_FALSE(fs::exists(dir_ / "trajectory.png.png"));
  EXPECT_FALSE(fs::exists(dir_ / "trajectory.pdf"));
  ASSERT_EQ(plot(dir_ / "fig.pdf"), 0);
  EXPECT_TRUE(fs::exists(dir_ / "fig.pdf"));
  EXPECT_FALSE(fs::exists(dir_ / "fig.png"));
  ASSERT_EQ(plot(dir_ / "run1.5"), 0);  // a prefix that happens to contain a dot
  EXPECT_TRUE(fs::exists(dir_ / "run1.5.png"));
  EXPECT_TRUE(fs::exists(dir_ / "run1.5.pdf"));
  // A real PNG: the signature.
  std::ifstream png(dir_ / "trajectory.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}

}  // namespace
