// Full disks and failing targets: `ulimit -f` (EFBIG), /dev/full as a side file, a
// read-only folder, a tmpfs filled to the brim. Each gives exit 1 and one line naming
// the file, no partial frame (nor a preview without its frame), and the frames written
// before stay valid. The tmpfs and read-only-mount cases need root and skip otherwise.
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <sys/stat.h>

#include <cstdlib>

#include "tests/reliability/process_util.h"

namespace facefarm::reliability {
namespace {

const std::string kScene = std::string(FACEFARM_TEST_DATA) + "/tiny.toml";

std::vector<std::string> job(const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> a = {"render", kScene, "--out", out.string(), "--no-trajectories"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The failing write names its file: the frame (or preview) being written, or the shot's
// manifest.json when its per-frame update is the write that meets the full disk first.
::testing::AssertionResult names_failed_file(const std::string& line, const fs::path& frame_file,
                                             const fs::path& shot, const std::string& reason) {
  for (const fs::path& f : {frame_file, shot / "manifest.json"})
    if (line == "facefarm: failed: cannot write " + f.string() + ": " + reason) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "unexpected last line: " << line;
}

// A small tmpfs of `kib` KiB at `at` (root only); false if it cannot be mounted here.
bool mount_tmpfs(const fs::path& at, int kib, bool read_only = false) {
  fs::create_directories(at);
  const std::string opts = "size=" + std::to_string(kib) + "k";
  return ::mount("tmpfs", at.c_str(), "tmpfs", read_only ? MS_RDONLY : 0, opts.c_str()) == 0;
}

TEST(IoErrors, FileSizeLimitFailsTheFrameAndKeepsTheEarlierOnes) {
  const fs::path dir = scratch_dir("fsize"), out = dir / "out", shot = out / "tiny";
  ASSERT_EQ(run_facefarm(dir, job(out, {"--frames", "0-1"})).exit_code, 0);
  // 2 KiB per file: the probe and a preview fit, a frame (~4 KiB) does not.
  for (const bool preview : {false, true}) {
    const ProcessResult r = run_facefarm(
        dir, job(out, {"--frames", "2-4", "--set", std::string("output.preview=") + (preview ? "true" : "false")}),
        {.file_size_limit_bytes = preview ? 1024 : 2048, .cwd = {}});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    const std::string file = (shot / (preview ? "frame.0002.png" : "frame.0002.exr")).string();
    EXPECT_TRUE(names_failed_file(last_line(r.err), file, shot, "File too large"));
    EXPECT_FALSE(fs::exists(shot / "frame.0002.exr"));
    EXPECT_FALSE(fs::exists(shot / "frame.0002.png"));
    EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  }
  EXPECT_TRUE(frame_is_complete(shot / "frame.0000.exr"));
  EXPECT_TRUE(frame_is_complete(shot / "frame.0001.exr"));
  fs::remove_all(dir);
}

TEST(IoErrors, DevFullAsASideFileIsAFailureAndStaysADevice) {
  const fs::path dir = scratch_dir("devfull");
  if (!fs::is_character_file("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const ProcessResult csv = run_facefarm(dir, {"trajectory", kScene, "--csv", "/dev/full"});
  EXPECT_EQ(csv.exit_code, 1);
  EXPECT_EQ(csv.err, "facefarm: failed: cannot write /dev/full: No space left on device\n");
  const ProcessResult obj = run_facefarm(dir, {"mesh", kScene, "--frame", "1", "--out", "/dev/full"});
  EXPECT_EQ(obj.exit_code, 1);
  EXPECT_EQ(obj.err, "facefarm: failed: cannot write /dev/full: No space left on device\n");
  EXPECT_TRUE(fs::is_character_file("/dev/full"));  // written in place, never renamed over
  fs::remove_all(dir);
}

TEST(IoErrors, ReadOnlyOutputFolderFailsBeforeAnyRendering) {
  const fs::path dir = scratch_dir("readonly"), ro = dir / "ro";
  bool mounted = false;
  if (::geteuid() == 0) {
    // Root ignores permission bits: a read-only mount is the read-only folder.
    mounted = mount_tmpfs(ro, 64, /*read_only=*/true);
    if (!mounted) GTEST_SKIP() << "cannot mount a read-only tmpfs here (no CAP_SYS_ADMIN)";
  } else {
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const ProcessResult r = run_facefarm(dir, job(ro, {"--spp", "4096"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "facefarm: failed: cannot create the output folder " + (ro / "tiny").string() + ": " +
                       (mounted ? "Read-only file system" : "Permission denied") + "\n");
  if (mounted) ::umount(ro.c_str());
  else fs::permissions(ro, fs::perms::owner_all);
  fs::remove_all(dir);
}

TEST(IoErrors, FullTmpfsFailsTheFrameAndKeepsTheEarlierOnes) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
  const fs::path dir = scratch_dir("tmpfs"), disk = dir / "disk", shot = disk / "tiny";
  if (!mount_tmpfs(disk, 256)) GTEST_SKIP() << "cannot mount a tmpfs here (no CAP_SYS_ADMIN)";
  ASSERT_EQ(run_facefarm(dir, job(disk, {"--frames", "0-1"})).exit_code, 0);
  // Fill to the brim, keeping one spare page: the folder probe passes, the preview
  // takes the page, the frame finds the disk full.
  { std::ofstream(disk / "spare", std::ios::binary) << std::string(4096, 's'); }
  {
    std::ofstream filler(disk / "filler", std::ios::binary);
    const std::string block(4096, 'f');
    while (filler.write(block.data(), block.size()) && filler.flush()) {
    }
  }
  fs::remove(disk / "spare");
  const ProcessResult r = run_facefarm(dir, job(disk, {"--frames", "2-4"}));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(names_failed_file(last_line(r.err), shot / "frame.0002.exr", shot, "No space left on device"));
  EXPECT_FALSE(fs::exists(shot / "frame.0002.exr"));
  EXPECT_FALSE(fs::exists(shot / "frame.0002.png"));  // the preview of the failed frame is removed
  EXPECT_TRUE(leftovers(disk).empty()) << leftovers(disk).front();
  EXPECT_TRUE(frame_is_complete(shot / "frame.0000.exr"));
  EXPECT_TRUE(frame_is_complete(shot / "frame.0001.exr"));

  // Not even the probe fits: the job stops before rendering, naming the folder.
  { std::ofstream more(disk / "filler2", std::ios::binary); more << std::string(1 << 16, 'f'); }
  const ProcessResult full = run_facefarm(dir, job(disk, {"--frames", "2-4"}));
  EXPECT_EQ(full.exit_code, 1);
  EXPECT_EQ(full.err, "facefarm: failed: cannot write to the output folder " + shot.string() +
                          ": No space left on device\n");
  ::umount(disk.c_str());
  fs::remove_all(dir);
}

// A shot folder that is a symbolic link out of the output root is refused (exit 2);
// one that stays inside the root is followed.
TEST(IoErrors, SymlinkedShotFolderEscapingTheRootIsRefused) {
  const fs::path dir = scratch_dir("symlink"), out = dir / "out", elsewhere = dir / "elsewhere";
  fs::create_directories(out);
  fs::create_directories(elsewhere);
  fs::create_directory_symlink(elsewhere, out / "tiny");
  const ProcessResult r = run_facefarm(dir, job(out, {"--frames", "0"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "facefarm: error: " + (out / "tiny").string() +
                       ": output.shot: the shot folder is a symbolic link to \"" + elsewhere.string() +
                       "\", outside the output root \"" + out.string() + "\"; refusing to write there\n");
  EXPECT_TRUE(fs::is_empty(elsewhere));
  fs::remove(out / "tiny");
  fs::create_directories(out / "real");
  fs::create_directory_symlink(out / "real", out / "tiny");
  EXPECT_EQ(run_facefarm(dir, job(out, {"--frames", "0"})).exit_code, 0);
  EXPECT_TRUE(frame_is_complete(out / "real" / "frame.0000.exr"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace facefarm::reliability
