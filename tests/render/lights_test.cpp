// Light and environment sampling: chi-square of the sampled directions against pdf()
// (which uses intersect() to find the hit distance, so the two must agree), and
// closed-form checks of area and power.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "chi2_util.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/trace/environment.h"
#include "renderer/trace/lights.h"

namespace facefarm {
namespace {

void expect_light_sampling_matches_pdf(const AreaLight& light, const Vec3f& ref, const std::string& what) {
  const std::uint64_t n = 300000;
  const auto r = test::chi2_sphere_test(
      [&](std::uint64_t i, Vec3f* d) {
        LightSample s;
        if (!light.sample(ref, test::hashed_pair(31, i), &s)) return false;
        *d = s.wi;
        return true;
      },
      [&](const Vec3f& wi) {
        float t;
        Rgbf le;
        if (!light.intersect(Ray{ref, wi, INFINITY}, &t, &le)) return 0.0;
        return static_cast<double>(light.pdf(ref, wi, t));
      },
      n, 64, 128);
  EXPECT_GT(r.p_value, 1e-4) << what << ": " << r.describe();
  // The density integrates to 1 over the directions that see the light (all samples
  // succeed here), up to the integration error at the light's silhouette (0.3 %).
  EXPECT_NEAR(r.observed_total, static_cast<double>(n), 1.0) << what;
  EXPECT_NEAR(r.expected_total, static_cast<double>(n), 0.003 * n) << what;
}

LightSpec spec(const char* type, Vec3 position, Vec3 look_at) {
  LightSpec l;
  l.type = type;
  l.position = position;
  l.look_at = look_at;
  l.width_m = 0.8;
  l.height_m = 0.4;
  l.radius_m = 0.3;
  l.intensity = 2;
  return l;
}

TEST(Lights, RectSamplingMatchesPdf) {
  expect_light_sampling_matches_pdf(AreaLight(spec("rect", {0, 0, 0.3}, {0, 0, 0})), {0.1f, 0.05f, 0}, "rect");
  expect_light_sampling_matches_pdf(AreaLight(spec("rect", {0.2, -0.3, 0.1}, {0, 0, 0})), {0, 0, 0}, "tilted rect");
}

TEST(Lights, DiscSamplingMatchesPdf) {
  expect_light_sampling_matches_pdf(AreaLight(spec("disc", {0, 0, 0.25}, {0.1, 0, 0})), {0, 0, 0}, "disc");
}

TEST(Lights, SphereSamplingMatchesPdfOutsideAndInside) {
  expect_light_sampling_matches_pdf(AreaLight(spec("sphere", {0, 0, 0.5}, {0, 0, 0})), {0, 0, 0}, "sphere outside");
  expect_light_sampling_matches_pdf(AreaLight(spec("sphere", {0, 0, 0.5}, {0, 0, 0})), {0.05f, 0.1f, 0.45f},
                                    "sphere inside");
}

// A small sphere light seen from distance d subtends the solid angle 2π(1 − cos θmax),
// sin²θmax = (r/d)²; in float, 1 − sqrt(1 − r²/d²) cancels (+7 % at r/d = 1e-3, nothing
// at 1e-4). Checked against the closed form in double down to r/d = 1e-5: the pdf of a
// sample, and the irradiance estimate Σ Le cos θ / pdf / n against E = π Le (r/d)² on a
// surface facing the light.
TEST(Lights, SmallSphereLightMatchesClosedForm) {
  for (double ratio : {1e-1, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5}) {
    LightSpec l = spec("sphere", {0, 0, 2}, {0, 0, 0});
    l.radius_m = 2 * ratio;
    const AreaLight light(l);
    const double x = ratio * ratio;
    const double solid_angle = 2 * M_PI * x / (1 + std::sqrt(1 - x));
    double e = 0, worst_pdf = 0, worst_pdf_eval = 0;
    const int n = 256;
    for (int i = 0; i < n; ++i) {
      LightSample s;
      if (!light.sample({0, 0, 0}, test::hashed_pair(5, i), &s)) continue;  // contributes 0
      worst_pdf = std::max(worst_pdf, std::abs(1.0 / s.pdf / solid_angle - 1));
      worst_pdf_eval = std::max(worst_pdf_eval, std::abs(light.pdf({0, 0, 0}, s.wi, s.distance) / s.pdf - 1.0));
      e += s.radiance.y * s.wi.z / s.pdf / n;
    }
    const double exact = M_PI * 2 * x;  // intensity 2
    EXPECT_LT(worst_pdf, 1e-5) << "r/d=" << ratio << ": 1/pdf off the solid angle";
    EXPECT_LT(worst_pdf_eval, 1e-6) << "r/d=" << ratio << ": pdf() disagrees with sample()";
    EXPECT_NEAR(e / exact, 1.0, 1e-4) << "r/d=" << ratio << ": irradiance";
  }
}

// One-sided rect lights emit only toward look_at; two-sided both ways. Area and power
// (Φ = π·L·A per emitting side, in luminance) are the closed forms.
TEST(Lights, OneSidedEmissionAreaAndPower) {
  LightSpec l = spec("rect", {0, 0, 1}, {0, 0, 0});
  const AreaLight one(l);
  float t;
  Rgbf le;
  EXPECT_TRUE(one.intersect(Ray{{0, 0, 0}, {0, 0, 1}, INFINITY}, &t, &le));
  EXPECT_NEAR(t, 1.0f, 1e-6f);
  EXPECT_NEAR(le.y, 2.0f, 1e-6f);
  EXPECT_FALSE(one.intersect(Ray{{0, 0, 2}, {0, 0, -1}, INFINITY}, &t, &le));
  EXPECT_FALSE(one.intersect(Ray{{0.5f, 0, 0}, {0, 0, 1}, INFINITY}, &t, &le));  // beyond the 0.4 half-width
  l.two_sided = true;
  const AreaLight two(l);
  EXPECT_TRUE(two.intersect(Ray{{0, 0, 2}, {0, 0, -1}, INFINITY}, &t, &le));
  EXPECT_NEAR(one.area(), 0.32f, 1e-6f);
  EXPECT_NEAR(one.power(), kPi * 2 * 0.32f, 1e-5f);
  EXPECT_NEAR(two.power(), 2 * kPi * 2 * 0.32f, 1e-5f);
  EXPECT_NEAR(AreaLight(spec("sphere", {0, 0, 0}, {0, 0, 1})).area(), 4 * kPi * 0.09f, 1e-5f);
  EXPECT_NEAR(AreaLight(spec("disc", {0, 0, 0}, {0, 0, 1})).area(), kPi * 0.09f, 1e-6f);
}

std::filesystem::path write_test_map(int w, int h) {
  const auto path = std::filesystem::temp_directory_path() / ("facefarm_lights_test_map_" + std::to_string(::getpid()) + ".exr");
  std::vector<float> px(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // A sun-like hot spot, a sky gradient, a dark ground and some texture.
      const float sky = y < h / 2 ? 1.0f + 2.0f * y / h : 0.1f;
      const float hot = (std::abs(x - w / 3) <= 1 && std::abs(y - h / 4) <= 1) ? 500.0f : 0.0f;
      const float texture = 0.5f + 0.5f * static_cast<float>((x * 7 + y * 13) % 5) / 4.0f;
      for (int c = 0; c < 3; ++c) px[(static_cast<std::size_t>(y) * w + x) * 3 + c] = sky * texture + hot + 0.02f * c;
    }
  auto out = OIIO::ImageOutput::create(path.string());
  OIIO::ImageSpec is(w, h, 3, OIIO::TypeDesc::FLOAT);
  EXPECT_TRUE(out && out->open(path.string(), is));
  out->write_image(OIIO::TypeDesc::FLOAT, px.data());
  out->close();
  return path;
}

EnvironmentSpec map_spec(const std::filesystem::path& path, double rotation) {
  EnvironmentSpec e;
  e.type = "map";
  e.map_path = path;
  e.rotation_deg = rotation;
  return e;
}

// Environment importance sampling against its pdf, with and without rotation.
TEST(Environment, MapSamplingMatchesPdf) {
  const auto path = write_test_map(48, 24);
  for (double rotation : {0.0, 75.0}) {
    const Environment env(map_spec(path, rotation));
    ASSERT_TRUE(env.is_map());
    const std::uint64_t n = 400000;
    const auto r = test::chi2_sphere_test(
        [&](std::uint64_t i, Vec3f* d) {
          Rgbf le;
          float pdf;
          return env.sample(test::hashed_pair(37, i), d, &le, &pdf);
        },
        [&](const Vec3f& wi) { return static_cast<double>(env.pdf(wi)); }, n, 64, 128);
    EXPECT_GT(r.p_value, 1e-4) << "rotation " << rotation << ": " << r.describe();
    // ∫ pdf = 1 exactly; the map density has an integrable 1/sin θ peak at the poles
    // that the cell integration resolves to about half a percent.
    EXPECT_NEAR(r.expected_total, static_cast<double>(n), 0.006 * n);
  }
}

// Map orientation: u = 0.5 is +Y, u = 0.75 is +X, row 0 is +Z; rotation turns about +Z.
TEST(Environment, MapConventionAndRotation) {
  const auto path = write_test_map(48, 24);
  const Environment env(map_spec(path, 0));
  auto near = [](const Vec3f& a, const Vec3f& b) { return length(a - b) < 1e-5f; };
  EXPECT_TRUE(near(env.uv_to_direction({0.5f, 0.5f}), {0, 1, 0}));
  EXPECT_TRUE(near(env.uv_to_direction({0.75f, 0.5f}), {1, 0, 0}));
  EXPECT_NEAR(env.uv_to_direction({0.3f, 0.0f}).z, 1.0f, 1e-6f);
  const Environment turned(map_spec(path, 90));
  EXPECT_TRUE(near(turned.uv_to_direction({0.5f, 0.5f}), {1, 0, 0}));
  for (std::uint64_t i = 0; i < 100; ++i) {
    const Point2f uv = test::hashed_pair(41, i);
    const Point2f back = turned.direction_to_uv(turned.uv_to_direction(uv));
    EXPECT_NEAR(back.x, uv.x, 1e-4f);
    EXPECT_NEAR(back.y, uv.y, 1e-4f);
  }
}

// Radiance .hdr (RGBE) maps load as well as EXR: the same texels written both ways give
// the same mean radiance within RGBE's 8-bit mantissa (< 1 %).
TEST(Environment, HdrAndExrMapsAgree) {
  const auto exr = write_test_map(48, 24);
  const auto hdr = exr.parent_path() / "facefarm_lights_test_map.hdr";
  {
    auto in = OIIO::ImageInput::open(exr.string());
    ASSERT_TRUE(in);
    std::vector<float> px(48 * 24 * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data());
    auto out = OIIO::ImageOutput::create(hdr.string());
    ASSERT_TRUE(out && out->open(hdr.string(), OIIO::ImageSpec(48, 24, 3, OIIO::TypeDesc::FLOAT)));
    out->write_image(OIIO::TypeDesc::FLOAT, px.data());
    out->close();
  }
  const Environment a(map_spec(exr, 0)), b(map_spec(hdr, 0));
  ASSERT_TRUE(b.is_map());
  EXPECT_NEAR(b.mean_luminance(), a.mean_luminance(), 0.01 * a.mean_luminance());
}

// A missing map is an InputError naming environment.map.
TEST(Environment, UnreadableMapIsInputError) {
  EXPECT_THROW(Environment(map_spec("/nonexistent/map.exr", 0)), InputError);
}

}  // namespace
}  // namespace facefarm

namespace facefarm {
namespace {

// A light key that its shape does not use is an InputError naming the key.
TEST(Lights, KeysOfAnotherShapeAreRejected) {
  EXPECT_THROW(parse_scene("[[lights]]\ntype = \"sphere\"\nwidth = 0.3\n", "l.toml", "."), InputError);
  EXPECT_THROW(parse_scene("[[lights]]\ntype = \"rect\"\nradius = 0.3\n", "l.toml", "."), InputError);
  EXPECT_THROW(parse_scene("[[lights]]\ntype = \"disc\"\nheight = 0.3\n", "l.toml", "."), InputError);
  try {
    parse_scene("[[lights]]\ntype = \"sphere\"\nposition = [0, 0, 1]\nlook_at = [0, 0, 0]\n", "l.toml", ".");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "lights[0].look_at");
    EXPECT_EQ(e.where().line, 4);
  }
  EXPECT_NO_THROW(parse_scene("[[lights]]\ntype = \"disc\"\nradius = 0.3\ntwo_sided = true\n", "l.toml", "."));
}

}  // namespace
}  // namespace facefarm
