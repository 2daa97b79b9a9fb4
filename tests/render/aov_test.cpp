// AOV channels: names and order, and exact values on a known scene: a diffuse sphere of
// radius 0.1 m at the origin seen by the default-orientation camera from y = −0.6 m.
// At the image centre the camera ray hits (0, −0.1, 0): depth Z = 0.5 m along the view
// axis, position P = (0, −0.1, 0), outward normal N = (0, −1, 0), albedo = the
// material's albedo; off the sphere all surface AOVs are 0 and A = 0.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "render_test_util.h"
#include "renderer/io/exr_writer.h"
#include "renderer/core/math.h"

namespace facefarm {
namespace {

TEST(Aovs, ChannelNamesAndExactValuesOnASphere) {
  SceneSpec s = parse_scene("", "aov.toml", ".",
                            {"render.resolution=[33,33]", "render.spp=4", "render.filter=\"box\"",
                             "render.filter_radius=0.5",
                             "render.aovs=[\"variance\",\"albedo\",\"N\",\"Z\",\"P\",\"material\",\"samples\"]"});
  s.camera.position = {0, -0.6, 0};
  s.camera.look_at = {0, 0, 0};
  s.materials["other"].albedo = {0.25, 0.5, 0.75};
  FrameRenderer r(s);
  r.set_geometry(test::single(test::uv_sphere(0.1f, {0, 0, 0}, 128, 64, false)));
  const Image img = r.render(0);
  // Canonical order whatever order the scene lists them in.
  EXPECT_EQ(img.channels, (std::vector<std::string>{"R", "G", "B", "A", "albedo.R", "albedo.G", "albedo.B", "N.X",
                                                    "N.Y", "N.Z", "Z", "P.X", "P.Y", "P.Z", "material", "samples",
                                                    "variance"}));
  const int c = 16;  // centre pixel; its samples land within ±0.5 px (±0.13 mm on the sphere)
  EXPECT_EQ(img.at(c, c, 3), 1.0f);
  EXPECT_NEAR(img.at(c, c, img.channel("Z")), 0.5f, 2e-4f);  // flat-triangle tessellation: < 0.1 mm
  EXPECT_NEAR(img.at(c, c, img.channel("P.Y")), -0.1f, 2e-4f);
  EXPECT_NEAR(img.at(c, c, img.channel("P.X")), 0.0f, 5e-4f);
  EXPECT_NEAR(img.at(c, c, img.channel("N.Y")), -1.0f, 1e-3f);
  EXPECT_NEAR(img.at(c, c, img.channel("albedo.R")), 0.25f, 1e-6f);
  EXPECT_NEAR(img.at(c, c, img.channel("albedo.B")), 0.75f, 1e-6f);
  // Material ids index the name-sorted material table.
  int other_id = 0;
  for (const auto& [name, m] : s.materials) {
    if (name == "other") break;
    ++other_id;
  }
  EXPECT_EQ(img.at(c, c, img.channel("material")), static_cast<float>(other_id));
  EXPECT_EQ(img.at(c, c, img.channel("samples")), 4.0f);
  EXPECT_GE(img.at(c, c, img.channel("variance")), 0.0f);
  // A corner sees only the environment.
  EXPECT_EQ(img.at(0, 0, 3), 0.0f);
  EXPECT_EQ(img.at(0, 0, img.channel("Z")), 0.0f);
  EXPECT_EQ(img.at(0, 0, img.channel("material")), -1.0f);
  // The constant environment has zero variance.
  EXPECT_EQ(img.at(0, 0, img.channel("variance")), 0.0f);
}

// The variance AOV is the i.i.d. estimate of the variance of the pixel mean (sample
// variance of the luminance / sample count). With Owen-scrambled Sobol samples the
// real error of the mean is smaller than the i.i.d. estimate (stratification), so over
// an image whose pixels are estimates of one value (the emissive enclosure: radiance 2
// everywhere) the AOV's average must bound the actual pixel-to-pixel variance from
// above — measured ≈ 3× here at 16 spp — and stay within 10× of it (missing the
// division by the count would give ≈ 50×). The 0.75 allows for the ±6 % sampling error
// of a variance over 576 pixels.
TEST(Aovs, VarianceBoundsThePixelSpread) {
  SceneSpec s = parse_scene("", "aov.toml", ".", {"render.resolution=[24,24]", "render.spp=16",
                                                 "render.aovs=[\"variance\"]", "render.max_depth=100"});
  s.lights.clear();
  s.environment.type = "none";
  s.materials["other"].albedo = {0.5, 0.5, 0.5};
  s.materials["other"].emission = {1, 1, 1};
  s.camera.position = {0, 0, 0};
  s.camera.look_at = {0, 1, 0};
  FrameRenderer r(s);
  r.set_geometry(test::single(test::uv_sphere(1.0f, {0, 0, 0}, 32, 16, true)));
  const Image img = r.render(0);
  double mean_variance = 0, mean = 0, spread = 0;
  const int n = img.width * img.height, v = img.channel("variance");
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      mean_variance += img.at(x, y, v) / n;
      mean += luminance(Rgbf{img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)}) / n;
    }
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double l = luminance(Rgbf{img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)});
      spread += (l - mean) * (l - mean) / (n - 1);
    }
  EXPECT_GE(mean_variance, 0.75 * spread);
  EXPECT_LE(mean_variance, 10 * spread);
  std::printf("  variance AOV mean %.5f, pixel spread %.5f (ratio %.2f)\n", mean_variance, spread, mean_variance / spread);
}

}  // namespace
}  // namespace facefarm

namespace facefarm {
namespace {

// Through the EXR writer with its default (half) option: colour channels (R G B A,
// albedo) are half floats, data AOVs (Z, P, N, samples, variance, material) 32-bit
// floats, so a sample count above 65504 survives and depth keeps float precision.
TEST(Aovs, DataAovsAreFloat32InTheExr) {
  Image img(2, 1, {"R", "G", "B", "A", "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y", "N.Z", "Z", "P.X", "P.Y",
                   "P.Z", "material", "samples", "variance"});
  for (int c = 0; c < static_cast<int>(img.channel_count()); ++c) img.at(0, 0, c) = 0.7123457f;
  img.at(1, 0, img.channel("samples")) = 1048576.0f;  // render.spp may go to 2^20
  img.at(1, 0, img.channel("variance")) = 3.3e-9f;     // below half's smallest normal
  const auto path = std::filesystem::temp_directory_path() / ("facefarm_aov_" + std::to_string(::getpid()) + ".exr");
  write_exr_atomic(path, img, ExrOptions{});
  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  ASSERT_EQ(spec.nchannels, 17);
  for (int c = 0; c < spec.nchannels; ++c) {
    const std::string& name = spec.channelnames[c];
    const bool colour = name == "R" || name == "G" || name == "B" || name == "A" || name.rfind("albedo.", 0) == 0;
    EXPECT_EQ(spec.channelformat(c), colour ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT) << name;
  }
  std::vector<float> px(2 * 17);
  ASSERT_TRUE(in->read_image(0, 0, 0, 17, OIIO::TypeDesc::FLOAT, px.data()));
  in->close();
  std::filesystem::remove(path);
  // The file's channel order (OpenEXR sorts names) is looked up, not assumed.
  auto at = [&](int x, const char* name) { return px[x * 17 + spec.channelindex(name)]; };
  EXPECT_EQ(at(0, "Z"), 0.7123457f);  // half would give 0.7124 (0.5 mm steps)
  EXPECT_EQ(at(0, "P.Y"), 0.7123457f);
  EXPECT_EQ(at(0, "N.Z"), 0.7123457f);
  EXPECT_EQ(at(0, "material"), 0.7123457f);
  EXPECT_EQ(at(1, "samples"), 1048576.0f);  // half: inf
  EXPECT_EQ(at(1, "variance"), 3.3e-9f);
  EXPECT_NEAR(at(0, "R"), 0.7123457f, 4e-4f);  // half: 11 significant bits
  EXPECT_NEAR(at(0, "albedo.G"), 0.7123457f, 4e-4f);
}

}  // namespace
}  // namespace facefarm
