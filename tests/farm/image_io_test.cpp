// facefarm's own image readers and writers (renderer/io: OpenEXR, libpng, RGBE) against
// OpenImageIO reading or writing the same files: texel for texel, byte for byte.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "renderer/io/exr_reader.h"
#include "renderer/io/exr_writer.h"
#include "renderer/io/hdr_reader.h"
#include "renderer/io/png_writer.h"

namespace facefarm {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("facefarm_image_io_" + std::to_string(::getpid()) + "_" + name);
}

// Texels spanning RGBE's exponents (1e-3 .. 5e2), a zero and a run of equal pixels.
std::vector<float> test_texels(int w, int h) {
  std::vector<float> px(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        px[(static_cast<std::size_t>(y) * w + x) * 3 + c] =
            x < 10 ? 0.25f : x == 10 ? 0.0f : std::pow(10.0f, -3.0f + 5.7f * ((x * 7 + y * 13 + c * 3) % 29) / 28.0f);
  return px;
}

// Both RLE (OIIO writes run-length scanlines for widths >= 8) and values decode exactly
// as OpenImageIO decodes them.
TEST(HdrReader, MatchesOpenImageIoTexelForTexel) {
  const int w = 40, h = 7;
  const fs::path path = scratch("map.hdr");
  const std::vector<float> px = test_texels(w, h);
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out && out->open(path.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
  std::vector<float> theirs(px.size());
  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in && in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, theirs.data()));
  const Image ours = read_hdr_file(path);
  ASSERT_EQ(ours.width, w);
  ASSERT_EQ(ours.height, h);
  ASSERT_EQ(ours.channel_count(), 3u);
  for (std::size_t i = 0; i < px.size(); ++i) ASSERT_EQ(ours.data[i], theirs[i]) << "texel value " << i;
  EXPECT_EQ(ours.data[3 * 10], 0.0f);
  // Truncated: an error naming the scanline, never a partial image.
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 20);
  try {
    read_hdr_file(path);
    ADD_FAILURE() << "a truncated .hdr was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scanline 6"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

// The EXR reader gives OpenImageIO's values for every channel, half and float, and the
// string attributes the writer put in.
TEST(ExrReader, ReadsWhatTheWriterWroteAsOpenImageIoReadsIt) {
  Image img(9, 5, {"R", "G", "B", "A", "Z"});
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = 0.001f * static_cast<float>(i * i) + 0.1f;
  const fs::path path = scratch("f.exr");
  ExrOptions options;
  options.metadata = {{"facefarm:fps", "24"}};
  write_exr_atomic(path, img, options);
  const ExrContents back = read_exr_file(path, {"R", "G", "B", "A", "Z"});
  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in);
  const int nc = in->spec().nchannels;
  std::vector<float> theirs(static_cast<std::size_t>(9 * 5 * nc));
  ASSERT_TRUE(in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, theirs.data()));
  for (int c = 0; c < nc; ++c) {
    const int ours_c = back.image.channel(in->spec().channelnames[c]);
    ASSERT_GE(ours_c, 0) << in->spec().channelnames[c];
    for (int p = 0; p < 45; ++p) ASSERT_EQ(back.image.data[p * 5 + ours_c], theirs[p * nc + c]);
  }
  // Z stays float32: exact; colour is half: within half's precision.
  EXPECT_EQ(back.image.at(8, 4, 4), img.at(8, 4, 4));
  EXPECT_NEAR(back.image.at(8, 4, 0), img.at(8, 4, 0), 1e-3 * img.at(8, 4, 0));
  EXPECT_EQ(back.string_attribute("facefarm:fps"), "24");
  EXPECT_EQ(read_exr_string_attribute(path, "facefarm:fps"), "24");
  EXPECT_EQ(read_exr_string_attribute(path, "absent"), "");
  EXPECT_THROW(read_exr_file(scratch("missing.exr")), std::runtime_error);
  fs::remove(path);
}

// PNG: OpenImageIO reads back exactly the RGB8 bytes written.
TEST(PngWriter, RoundTripsBytesThroughOpenImageIo) {
  const int w = 13, h = 6;
  std::vector<std::uint8_t> rgb(w * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 37 % 256);
  const fs::path path = scratch("p.png");
  write_png_rgb8_atomic(path, w, h, rgb.data());
  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in);
  ASSERT_EQ(in->spec().width, w);
  ASSERT_EQ(in->spec().nchannels, 3);
  std::vector<std::uint8_t> back(rgb.size());
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, back.data()));
  EXPECT_EQ(back, rgb);
  fs::remove(path);
}

}  // namespace
}  // namespace facefarm
