// Same scene, seed and version -> bit-identical EXR pixels, through the CLI, whatever the
// thread count, tile size, chunking, resumption or process: every variant's frames are
// compared pixel by pixel (every channel, as stored) with one reference run.
#include <gtest/gtest.h>

#include <cstring>

#include "tests/reliability/process_util.h"

namespace facefarm::reliability {
namespace {

const std::string kScene = std::string(FACEFARM_TEST_DATA) + "/tiny.toml";
// 40x40 is not a multiple of the tile sizes, so partial tiles are covered too.
const std::vector<std::string> kBase = {"--spp", "8", "--res", "40x40", "--no-trajectories"};

class Reproducibility : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_dir("repro"); }
  void TearDown() override { fs::remove_all(dir_); }

  // Renders into out/<variant> with extra options (one process per call).
  void render(const std::string& variant, std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", kScene, "--out", (dir_ / variant).string()};
    a.insert(a.end(), kBase.begin(), kBase.end());
    a.insert(a.end(), extra.begin(), extra.end());
    if (std::find(extra.begin(), extra.end(), "--frames") == extra.end()) a.insert(a.end(), {"--frames", "0-4"});
    const ProcessResult r = run_facefarm(dir_, a);
    ASSERT_EQ(r.exit_code, 0) << variant << ": " << r.err;
  }
  void expect_same_as_reference(const std::string& variant, std::vector<int> frames = {0, 1, 2, 3, 4}) {
    for (int f : frames) {
      const auto ref = exr_pixels(dir_ / "reference" / "tiny" / frame_name(f));
      const auto px = exr_pixels(dir_ / variant / "tiny" / frame_name(f));
      ASSERT_FALSE(ref.empty());
      ASSERT_EQ(px.size(), ref.size()) << variant << " frame " << f;
      std::size_t differing = 0;
      for (std::size_t i = 0; i < px.size(); ++i) differing += std::memcmp(&px[i], &ref[i], sizeof(float)) != 0;
      EXPECT_EQ(differing, 0u) << variant << " frame " << f << ": " << differing << " of " << px.size()
                               << " channel values differ";
    }
  }
  fs::path dir_;
};

TEST_F(Reproducibility, ThreadCountsAndTileSizesGiveTheSamePixels) {
  render("reference", {"--threads", "1"});
  render("threads2_tile4", {"--threads", "2", "--set", "render.tile_size=4"});
  render("threads1_tile64", {"--threads", "1", "--set", "render.tile_size=64"});
  for (const char* v : {"threads2_tile4", "threads1_tile64"}) expect_same_as_reference(v);
}

// Chunks start from a fresh process and a fresh BVH at their first frame; a resumed job
// skips frames; frames rendered alone are separate processes. None may change a pixel.
TEST_F(Reproducibility, ChunksResumedJobsAndSeparateProcessesGiveTheSamePixels) {
  render("reference", {});
  for (const char* k : {"1/3", "2/3", "3/3"}) render("chunked", {"--chunk", k});
  render("resumed", {"--frames", "0-1"});
  render("resumed", {});
  for (const char* f : {"3", "1"}) render("one_by_one", {"--frames", f});  // out of order, each its own process
  for (const char* v : {"chunked", "resumed"}) expect_same_as_reference(v);
  expect_same_as_reference("one_by_one", {1, 3});
}

}  // namespace
}  // namespace facefarm::reliability
