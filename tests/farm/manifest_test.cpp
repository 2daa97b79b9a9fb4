// manifest.json: the writer/reader round trip, malformed manifests named by field, and
// many processes updating one manifest at once without losing a frame or tearing it.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "anim/core/input_error.h"
#include "renderer/farm/manifest.h"

namespace {

namespace fs = std::filesystem;
using namespace facefarm;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facefarm_manifest_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Manifest sample_header() {
  Manifest m;
  m.facefarm_version = "9.9.9";
  m.command_line = "facefarm render a.toml --set render.spp=4";
  m.scene_file = "a.toml";
  m.scene_hash = "0123456789abcdef";
  m.tables_hash = "fedcba9876543210";
  m.seed = 18446744073709551615ull;  // the full uint64 range survives JSON
  m.spp = 4;
  m.width = 32;
  m.height = 24;
  m.host = "nodeA";
  m.resolved_scene = "[render]\nspp = 4\nresolution = [ 32, 24 ]\n\"quoted\" = 'x'\n";
  m.head_file_hash = "builtin";
  m.shot_frames = {0, 1, 2, 10};
  return m;
}

ManifestFrame done_frame(long pid, double seconds) {
  ManifestFrame f;
  f.status = "done";
  f.render_seconds = seconds;
  f.spp = 4;
  f.host = "nodeA";
  f.pid = pid;
  f.started_at = "2026-12-15T04:00:00Z";
  f.finished_at = "2026-12-15T04:00:01Z";
  f.scene_hash = "0123456789abcdef";
  return f;
}

TEST(Manifest, RoundTripKeepsEveryField) {
  const fs::path dir = scratch("roundtrip");
  update_manifest(dir, sample_header(), {{2, done_frame(42, 1.25)}, {10, done_frame(43, 0.5)}});
  const Manifest m = read_manifest(manifest_path(dir));
  const Manifest h = sample_header();
  EXPECT_EQ(m.facefarm_version, h.facefarm_version);
  EXPECT_EQ(m.command_line, h.command_line);
  EXPECT_EQ(m.scene_hash, h.scene_hash);
  EXPECT_EQ(m.tables_hash, h.tables_hash);
  EXPECT_EQ(m.seed, h.seed);
  EXPECT_EQ(m.spp, 4);
  EXPECT_EQ(m.width, 32);
  EXPECT_EQ(m.height, 24);
  EXPECT_EQ(m.resolved_scene, h.resolved_scene);
  EXPECT_EQ(m.head_file_hash, "builtin");
  EXPECT_EQ(m.shot_frames, h.shot_frames);
  ASSERT_EQ(m.frames.size(), 2u);
  EXPECT_EQ(m.frames.at(2).pid, 42);
  EXPECT_DOUBLE_EQ(m.frames.at(2).render_seconds, 1.25);
  EXPECT_EQ(m.frames.at(10).status, "done");
  EXPECT_EQ(m.frames.at(10).finished_at, "2026-12-15T04:00:01Z");
  // Frames in numeric order in the text: "2" before "10".
  std::ifstream in(manifest_path(dir));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_LT(text.find("\"2\": {"), text.find("\"10\": {"));
  EXPECT_NE(text.find("\"resolution\": [\n    32,\n    24\n  ]"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(Manifest, UpdatesMergeFramesAndShotFrames) {
  const fs::path dir = scratch("merge");
  update_manifest(dir, sample_header(), {{0, done_frame(1, 1)}});
  Manifest other = sample_header();
  other.shot_frames = {11};
  other.command_line = "second";
  ManifestFrame failed = done_frame(2, 0);
  failed.status = "failed";
  failed.error = "disk full";
  update_manifest(dir, other, {{1, failed}});
  const Manifest m = read_manifest(manifest_path(dir));
  EXPECT_EQ(m.command_line, "second");  // the header is the last writer's
  EXPECT_EQ(m.shot_frames, (std::vector<int>{0, 1, 2, 10, 11}));
  ASSERT_EQ(m.frames.size(), 2u);
  EXPECT_EQ(m.frames.at(0).status, "done");
  EXPECT_EQ(m.frames.at(1).status, "failed");
  EXPECT_EQ(m.frames.at(1).error, "disk full");
  fs::remove_all(dir);
}

TEST(Manifest, MalformedManifestNamesFileAndField) {
  const fs::path dir = scratch("malformed");
  update_manifest(dir, sample_header(), {{0, done_frame(1, 1)}});
  std::ifstream in(manifest_path(dir));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const auto pos = text.find("\"status\": \"done\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 16, "\"status\": \"finished\"");
  std::ofstream(manifest_path(dir)) << text;
  try {
    read_manifest(manifest_path(dir));
    FAIL() << "accepted a bad status";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "frames.0.status");
    EXPECT_EQ(e.where().file, manifest_path(dir).string());
    EXPECT_NE(std::string(e.what()).find("finished"), std::string::npos);
  }
  std::ofstream(manifest_path(dir)) << "{\"facefarm_version\": 3";
  EXPECT_THROW(read_manifest(manifest_path(dir)), InputError);
  fs::remove_all(dir);
}

// Eight processes each record 25 frames of their own, one update per frame, all at once:
// every one of the 200 frames is in the final manifest, and every read in between saw a
// whole file (a torn file would throw).
TEST(Manifest, ConcurrentWritersLoseNothingAndNeverTear) {
  const fs::path dir = scratch("concurrent");
  constexpr int kWriters = 8, kFramesEach = 25;
  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int bad_reads = 0;
      for (int i = 0; i < kFramesEach; ++i) {
        update_manifest(dir, sample_header(), {{w * kFramesEach + i, done_frame(::getpid(), i)}});
        try {
          read_manifest(manifest_path(dir));
        } catch (...) {
          ++bad_reads;
        }
      }
      ::_exit(bad_reads == 0 ? 0 : 3);
    }
    children.push_back(pid);
  }
  for (pid_t c : children) {
    int status = 0;
    ::waitpid(c, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a writer saw a torn manifest";
  }
  const Manifest m = read_manifest(manifest_path(dir));
  EXPECT_EQ(m.frames.size(), std::size_t(kWriters * kFramesEach));
  for (int f = 0; f < kWriters * kFramesEach; ++f) EXPECT_EQ(m.frames.count(f), 1u) << f;
  // No temporaries left behind.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

}  // namespace
