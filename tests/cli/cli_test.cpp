// The facefarm program end to end: exit codes, one-line errors with nothing written,
// a tiny render, resume as a no-op, --overwrite, --chunk, and kill -9 mid-render.
#include <gtest/gtest.h>

#include <signal.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/reliability/process_util.h"  // spawning the binary, reading frames
#include "renderer/farm/manifest.h"
#include "tests/support/scratch_dir.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

using facefarm::reliability::frame_is_complete;
using facefarm::reliability::ProcessResult;
using facefarm::reliability::slurp;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("cli");
  }
  void TearDown() override { fs::remove_all(dir_); }

  pid_t spawn(std::vector<std::string> args) { return facefarm::reliability::spawn_facefarm(dir_, std::move(args)); }
  ProcessResult wait_for(pid_t pid) { return facefarm::reliability::wait_facefarm(dir_, pid); }
  ProcessResult run(std::vector<std::string> args) { return wait_for(spawn(std::move(args))); }

  std::vector<std::string> render_args(std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"render", std::string(FACEFARM_TEST_DATA) + "/tiny.toml",
                                  "--out", (dir_ / "out").string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  fs::path frame(int f) const {
    char name[32];
    std::snprintf(name, sizeof name, "frame.%04d.exr", f);
    return dir_ / "out" / "tiny" / name;
  }
  fs::path dir_;
};

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST_F(Cli, VersionAndHelp) {
  ProcessResult v = run({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out, "facefarm " FACEFARM_VERSION "\n");
  ProcessResult h = run({"--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("render"), std::string::npos);
  EXPECT_NE(h.out.find("info"), std::string::npos);
}

TEST_F(Cli, UsageErrorsExitTwoWithOneLine) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {}, {"paint"}, {"render"}, {"render", "x.toml", "--spp", "zero"}}) {
    ProcessResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("facefarm: error: ", 0), 0u) << r.err;
  }
}

TEST_F(Cli, BadSceneInputExitsTwoAndWritesNothing) {
  std::ofstream(dir_ / "bad.toml") << "[render]\nspp = -3\n";
  ProcessResult r = run({"render", (dir_ / "bad.toml").string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "facefarm: error: " + (dir_ / "bad.toml").string() +
                       ":2:7: render.spp: expected an integer in [1, 1048576], got -3\n");
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  ProcessResult f = run(render_args({"--frames", "3-1"}));
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_EQ(f.err, "facefarm: error: --frames: expected a frame range like 1-100, 1-100x2 or 1,5,10-20; "
                   "\"3-1\" ends before it starts\n");
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  ProcessResult s = run(render_args({"--set", "camera.fov=40"}));
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_EQ(count_lines(s.err), 1);
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  ProcessResult m = run({"render", (dir_ / "missing.toml").string()});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_EQ(count_lines(m.err), 1);
}

// Input that only a later stage can judge is still rejected up front by `info` and
// `render` alike (exit 2, one line, nothing written).
TEST_F(Cli, LateStageInputErrorsAreCaughtBeforeWriting) {
  std::ofstream(dir_ / "not_an_image.exr") << "plain text";
  std::ofstream(dir_ / "env.toml") << "[environment]\ntype = \"map\"\nmap = \"not_an_image.exr\"\n";
  for (const char* cmd : {"info", "render"}) {
    ProcessResult r = run({cmd, (dir_ / "env.toml").string(), "--out", (dir_ / "out").string()});
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
  }
  // A glTF whose node hierarchy is a cycle.
  std::ofstream(dir_ / "cycle.gltf") << R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],)"
                                        R"("nodes":[{"children":[1]},{"children":[0]}]})";
  std::ofstream(dir_ / "cycle.toml") << "[face]\nsource = \"gltf\"\nmesh = \"cycle.gltf\"\n";
  ProcessResult g = run({"info", (dir_ / "cycle.toml").string()});
  EXPECT_EQ(g.exit_code, 2) << g.err;
  EXPECT_NE(g.err.find("the node hierarchy has a cycle"), std::string::npos) << g.err;
  // An OBJ polygon that revisits a vertex.
  std::ofstream(dir_ / "degenerate.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 1 3\n";
  std::ofstream(dir_ / "degenerate.toml") << "[face]\nsource = \"obj\"\nmesh = \"degenerate.obj\"\n";
  ProcessResult o = run({"info", (dir_ / "degenerate.toml").string()});
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find("degenerate.obj:5: f: a face uses vertex 1 twice (degenerate polygon)"), std::string::npos) << o.err;
  // --res with trailing junk.
  ProcessResult res = run(render_args({"--res", "64x64junk"}));
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Cli, TinyRenderWritesSequenceWithMetadataAndResumes) {
  ProcessResult r = run(render_args());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 1 s at 4 fps: frames 0..4.
  for (int f = 0; f <= 4; ++f) {
    ASSERT_TRUE(frame_is_complete(frame(f))) << frame(f);
  }
  EXPECT_FALSE(fs::exists(frame(5)));
  auto in = OIIO::ImageInput::open(frame(2).string());
  ASSERT_TRUE(in);
  const auto& spec = in->spec();
  EXPECT_EQ(spec.width, 32);
  EXPECT_EQ(spec.height, 32);
  EXPECT_EQ(spec.format, OIIO::TypeDesc::HALF);
  EXPECT_EQ(spec.get_string_attribute("compression"), "zip");
  EXPECT_EQ(spec.get_string_attribute("facefarm:frame"), "2");
  EXPECT_EQ(spec.get_string_attribute("facefarm:time"), "0.500000");
  EXPECT_EQ(spec.get_string_attribute("facefarm:spp"), "2");
  EXPECT_EQ(spec.get_string_attribute("facefarm:seed"), "1");
  EXPECT_EQ(spec.get_string_attribute("facefarm:leaked_walks"), "0");
  EXPECT_EQ(spec.get_string_attribute("facefarm:version"), FACEFARM_VERSION);
  EXPECT_EQ(spec.get_string_attribute("facefarm:scene_hash").size(), 16u);
  EXPECT_NE(spec.get_string_attribute("facefarm:command_line").find("render"), std::string::npos);
  // Not a TTY: one line per frame plus a summary.
  EXPECT_EQ(count_lines(r.err), 6) << r.err;
  // The shot's bone trajectories and their plot lie next to the frames.
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny" / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny" / "trajectory.png"));
  // manifest.json: the resolved scene, its hash, and every frame done by this process.
  const facefarm::Manifest m = facefarm::read_manifest(dir_ / "out" / "tiny" / "manifest.json");
  EXPECT_EQ(m.scene_hash, spec.get_string_attribute("facefarm:scene_hash"));
  EXPECT_EQ(m.head_file_hash, "builtin");
  EXPECT_EQ(m.spp, 2);
  EXPECT_EQ(m.width, 32);
  EXPECT_NE(m.resolved_scene.find("shot = 'tiny'"), std::string::npos) << m.resolved_scene;
  EXPECT_EQ(m.shot_frames, (std::vector<int>{0, 1, 2, 3, 4}));
  ASSERT_EQ(m.frames.size(), 5u);
  for (const auto& [f, rec] : m.frames) {
    EXPECT_EQ(rec.status, "done") << f;
    EXPECT_GT(rec.render_seconds, 0) << f;
    EXPECT_EQ(rec.spp, 2);
    EXPECT_FALSE(rec.host.empty());
    EXPECT_GT(rec.pid, 0);
    EXPECT_EQ(rec.finished_at.size(), 20u) << rec.finished_at;  // 2026-12-15T04:00:00Z
  }

  // The second run is a no-op: nothing is rewritten.
  const auto before = fs::last_write_time(frame(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ProcessResult again = run(render_args());
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_EQ(fs::last_write_time(frame(2)), before);
  EXPECT_NE(again.err.find("frame 2 skipped"), std::string::npos) << again.err;

  // A resumed job with nothing to render restores missing trajectory files.
  fs::remove(dir_ / "out" / "tiny" / "trajectory.csv");
  ASSERT_EQ(run(render_args()).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny" / "trajectory.csv"));
  EXPECT_EQ(fs::last_write_time(frame(2)), before);

  // --overwrite renders again.
  ProcessResult over = run(render_args({"--overwrite", "--frames", "2"}));
  EXPECT_EQ(over.exit_code, 0);
  EXPECT_NE(fs::last_write_time(frame(2)), before);
}

TEST_F(Cli, ChunksCoverTheRangeOnce) {
  ASSERT_EQ(run(render_args({"--chunk", "1/2"})).exit_code, 0);
  EXPECT_TRUE(fs::exists(frame(0)));
  EXPECT_TRUE(fs::exists(frame(1)));
  EXPECT_FALSE(fs::exists(frame(2)));
  ASSERT_EQ(run(render_args({"--chunk", "2/2"})).exit_code, 0);
  for (int f = 0; f <= 4; ++f) EXPECT_TRUE(frame_is_complete(frame(f))) << f;
}

// kill -9 in the middle of a run: each time after one more frame is finished (so the
// kill lands while a later frame renders or is written), every *.exr present is
// complete, and a rerun finishes the sequence with no temporaries left behind.
TEST_F(Cli, KilledRenderLeavesNoPartialFrame) {
  // 512 spp makes a frame take ~0.5-1 s, long against the 30-90 ms kill delay, so the
  // kill always lands inside a later frame however fast the machine is.
  const auto args = render_args({"--spp", "512", "--res", "48x48", "--frames", "0-4"});
  auto finished = [&] {
    int n = 0;
    if (!fs::exists(dir_ / "out" / "tiny")) return 0;
    for (const auto& e : fs::directory_iterator(dir_ / "out" / "tiny")) n += e.path().extension() == ".exr";
    return n;
  };
  for (int round = 1; round <= 3; ++round) {
    const int target = finished() + 1;
    pid_t pid = spawn(args);
    // Wait (up to 60 s) for one more finished frame, then kill soon after.
    for (int i = 0; i < 6000 && finished() < target; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(30 * round));
    kill(pid, SIGKILL);
    wait_for(pid);
    EXPECT_GE(finished(), target);
    for (const auto& e : fs::directory_iterator(dir_ / "out" / "tiny")) {
      if (e.path().extension() == ".exr") {
        EXPECT_TRUE(frame_is_complete(e.path())) << e.path();
      }
    }
  }
  EXPECT_LT(finished(), 5) << "every kill came too late to interrupt the job";
  ProcessResult r = run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int exr = 0, png = 0, other = 0;
  std::string others;
  for (const auto& e : fs::directory_iterator(dir_ / "out" / "tiny")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("trajectory", 0) == 0 || name == "manifest.json" || name == ".facefarm.lock") continue;
    (e.path().extension() == ".exr" ? exr : e.path().extension() == ".png" ? png : other)++;
    if (e.path().extension() != ".exr" && e.path().extension() != ".png") others += " " + name;
  }
  EXPECT_EQ(exr, 5);
  EXPECT_EQ(png, 5);    // a preview per frame
  EXPECT_EQ(other, 0) << "left:" << others;  // stale temporaries cleaned up
  for (int f = 0; f <= 4; ++f) EXPECT_TRUE(frame_is_complete(frame(f)));
}

TEST_F(Cli, TrajectoryExportsCsvForABoneGroup) {
  const auto csv = dir_ / "t.csv";
  ProcessResult r = run({"trajectory", std::string(FACEFARM_TEST_DATA) + "/tiny.toml", "--group", "3",
                         "--csv", csv.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(csv);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "time_s,lip.corner.l.x,lip.corner.l.y,lip.corner.l.z,cheek2.l.x,cheek2.l.y,cheek2.l.z");
  EXPECT_EQ(first, "0,0,0,0,0,0,0");  // neutral at t = 0
  int rows = 1;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 5);  // 1 s at 4 fps: frames 0..4

  ProcessResult bad = run({"trajectory", std::string(FACEFARM_TEST_DATA) + "/tiny.toml", "--bones", "nose",
                           "--csv", (dir_ / "bad.csv").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(count_lines(bad.err), 1);
  EXPECT_FALSE(fs::exists(dir_ / "bad.csv"));
}

// `mesh` writes an OBJ of one frame: the cage at level 0 has the cage's face count, the
// limit surface at level 1 has four quads per cage quad; bad input writes nothing.
TEST_F(Cli, MeshExportsCageAndSubdividedSurface) {
  const std::string scene = std::string(FACEFARM_TEST_DATA) + "/tiny.toml";
  ASSERT_EQ(run({"mesh", scene, "--frame", "2", "--level", "0", "--out", (dir_ / "cage.obj").string()}).exit_code, 0);
  ASSERT_EQ(run({"mesh", scene, "--frame", "2", "--level", "1", "--out", (dir_ / "l1.obj").string()}).exit_code, 0);
  auto count = [](const fs::path& p, const std::string& prefix) {
    std::ifstream in(p);
    int n = 0;
    for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
    return n;
  };
  const int cage_faces = count(dir_ / "cage.obj", "f ");
  EXPECT_GT(cage_faces, 1000);
  EXPECT_GT(count(dir_ / "l1.obj", "f "), 3 * cage_faces);
  EXPECT_EQ(count(dir_ / "l1.obj", "vn "), count(dir_ / "l1.obj", "v "));
  EXPECT_GT(count(dir_ / "l1.obj", "usemtl "), 0);

  ProcessResult bad = run({"mesh", scene, "--frame", "2", "--level", "9", "--out", (dir_ / "bad.obj").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(count_lines(bad.err), 1);
  EXPECT_FALSE(fs::exists(dir_ / "bad.obj"));
}

TEST_F(Cli, InfoSummarisesWithoutWriting) {
  ProcessResult r = run({"info", std::string(FACEFARM_TEST_DATA) + "/tiny.toml", "--out", (dir_ / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("5 frame(s), 0..4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("32x32, 2 spp"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("21 bones"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// A shorthand given twice takes the later value, so a wrapper's defaults can be overridden
// by appending (scripts/demo --res 400x500 --spp 64).
TEST_F(Cli, RepeatedShorthandTakesTheLastValue) {
  ProcessResult r = run({"info", std::string(FACEFARM_TEST_DATA) + "/tiny.toml", "--res", "16x16", "--spp", "3",
                         "--res", "48x40", "--spp", "7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("48x40, 7 spp"), std::string::npos) << r.out;
}

}  // namespace
