// The EXR writer: pixels and metadata round-trip; writes are atomic (a temporary that
// never ends in .exr, renamed into place); stale temporaries of dead processes go away.
#include <gtest/gtest.h>

#include <unistd.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <chrono>
#include <fstream>

#include "anim/core/host_name.h"
#include "renderer/io/exr_writer.h"

namespace facefarm {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("facefarm_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(ExrWriter, RoundTripsPixelsChannelsAndMetadata) {
  const auto dir = fresh_dir("roundtrip");
  Image img(5, 3, {"R", "G", "B", "A", "Z"});
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = 0.25f * (i % 7);  // exact in half
  ExrOptions opt;
  opt.metadata = {{"facefarm:frame", "12"}, {"facefarm:seed", "99"}};
  const auto path = dir / "f.0012.exr";
  write_exr_atomic(path, img, opt);

  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, 5);
  EXPECT_EQ(spec.height, 3);
  EXPECT_EQ(spec.channelnames, img.channels);
  // Colour half, data (Z) float32.
  for (int c = 0; c < 4; ++c) EXPECT_EQ(spec.channelformat(c), OIIO::TypeDesc::HALF) << c;
  EXPECT_EQ(spec.channelformat(4), OIIO::TypeDesc::FLOAT);
  EXPECT_EQ(spec.get_string_attribute("compression"), "zip");
  EXPECT_EQ(spec.get_string_attribute("facefarm:frame"), "12");
  EXPECT_EQ(spec.get_string_attribute("facefarm:seed"), "99");
  std::vector<float> back(img.data.size());
  ASSERT_TRUE(in->read_image(0, 0, 0, 5, OIIO::TypeDesc::FLOAT, back.data()));
  EXPECT_EQ(back, img.data);
  // Nothing but the final file is left in the folder.
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) ++files, (void)e;
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

TEST(ExrWriter, TemporaryNameIsHiddenAndNotExr) {
  const auto tmp = temporary_path_for("/x/out/frame.0001.exr");
  EXPECT_EQ(tmp.parent_path(), "/x/out");
  EXPECT_EQ(tmp.filename().string().front(), '.');
  EXPECT_NE(tmp.extension(), ".exr");
  // Host and pid name the writer: pids repeat across the hosts of a shared folder.
  EXPECT_EQ(tmp.filename().string(), ".frame.0001.exr.tmp-" + this_host() + "-" + std::to_string(::getpid()));
}

TEST(ExrWriter, FailureLeavesNoFile) {
  Image img(2, 2, {"R", "G", "B", "A"});
  const std::filesystem::path path = "/nonexistent_dir_facefarm/frame.0001.exr";
  EXPECT_THROW(write_exr_atomic(path, img, {}), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ExrWriter, RemovesStaleTemporariesOfDeadProcessesOnly) {
  const auto dir = fresh_dir("stale");
  // pid 2^22+7 is above Linux's pid_max default range for a live process in tests.
  const auto dead = dir / ".frame.0003.exr.tmp-4194311";
  const auto mine = dir / (".frame.0004.exr.tmp-" + std::to_string(::getpid()));
  const auto other_name = dir / ".plate.0003.exr.tmp-4194311";
  for (const auto& p : {dead, mine, other_name}) std::ofstream(p) << "partial";
  remove_stale_temporaries(dir, "frame");
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(mine));        // a live writer (us) is left alone
  EXPECT_TRUE(std::filesystem::exists(other_name));  // another sequence's files too
  std::filesystem::remove_all(dir);
}

TEST(ExrWriter, KeepsTheTemporariesOfAnotherHostsWritersUntilADayOld) {
  // On a folder shared by several hosts, a pid says nothing about another host's process:
  // its temporary is kept unless untouched for a day (no writer keeps one that long).
  const auto dir = fresh_dir("stale_hosts");
  const std::string here = this_host();
  const auto remote = dir / ".frame.0005.exr.tmp-render-node-3-4194311";  // a host name with '-'
  const auto remote_old = dir / ".frame.0006.exr.tmp-render-node-3-4194312";
  const auto local_dead = dir / (".frame.0007.exr.tmp-" + here + "-4194311");
  const auto local_live = dir / (".frame.0008.exr.tmp-" + here + "-" + std::to_string(::getpid()));
  for (const auto& p : {remote, remote_old, local_dead, local_live}) std::ofstream(p) << "partial";
  std::filesystem::last_write_time(remote_old,
                                   std::filesystem::file_time_type::clock::now() - std::chrono::hours(25));
  remove_stale_temporaries(dir, "frame");
  EXPECT_TRUE(std::filesystem::exists(remote));
  EXPECT_FALSE(std::filesystem::exists(remote_old));
  EXPECT_FALSE(std::filesystem::exists(local_dead));
  EXPECT_TRUE(std::filesystem::exists(local_live));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace facefarm
