// Preview tone mapping: the filmic curve keeps mid-grey, is monotonic, rolls highlights
// off below white instead of clipping, stays neutral on greys; "srgb" is the clamp;
// exposure is a power of two before the curve; the scene key parses.
#include <gtest/gtest.h>

#include "renderer/io/preview.h"

namespace facefarm {
namespace {

TEST(ToneMap, FilmicKeepsMidGreyAndRollsOffHighlights) {
  EXPECT_NEAR(tone_curve(Rgbf(0.18f), ToneCurve::Filmic).y, 0.18f, 0.002f);
  float previous = -1;
  for (float x = 0.0f; x < 64.0f; x = x * 1.2f + 0.001f) {
    const Rgbf d = tone_curve(Rgbf(x), ToneCurve::Filmic);
    EXPECT_GE(d.y, previous) << x;
    EXPECT_NEAR(d.x, d.y, 0.01f) << "greys stay grey at " << x;
    EXPECT_NEAR(d.z, d.y, 0.01f) << "greys stay grey at " << x;
    previous = d.y;
  }
  // Scene 1.0 is not clipped (the clamp would give 1), 16 is close to white.
  EXPECT_NEAR(tone_curve(Rgbf(1.0f), ToneCurve::Filmic).y, 0.73f, 0.02f);
  EXPECT_GT(tone_curve(Rgbf(16.0f), ToneCurve::Filmic).y, 0.95f);
  EXPECT_LE(tone_curve(Rgbf(1e6f), ToneCurve::Filmic).y, 1.0f);
  EXPECT_EQ(tone_curve(Rgbf(-1.0f), ToneCurve::Filmic).y, 0.0f);
}

TEST(ToneMap, SrgbIsTheClamp) {
  EXPECT_EQ(tone_curve(Rgbf{0.25f, 2.0f, -1.0f}, ToneCurve::Srgb), (Rgbf{0.25f, 1.0f, 0.0f}));
}

TEST(ToneMap, ExposureScalesBeforeTheCurve) {
  Image linear(1, 1, {"R", "G", "B"});
  linear.at(0, 0, 0) = linear.at(0, 0, 1) = linear.at(0, 0, 2) = 0.09f;
  ToneMapping tm;
  tm.curve = ToneCurve::Filmic;
  tm.exposure_stops = 1.0;
  const Image d = tone_map_to_display(linear, tm);
  EXPECT_NEAR(d.at(0, 0, 1), linear_to_srgb(tone_curve(Rgbf(0.18f), ToneCurve::Filmic).y), 1e-6f);
  EXPECT_EQ(d.at(0, 0, 3), 1.0f);
}

TEST(ToneMap, SceneKeySelectsTheCurve) {
  OutputSpec o;
  EXPECT_EQ(preview_tone_mapping(o).curve, ToneCurve::Filmic);  // the default
  o.tone_map = "srgb";
  o.preview_exposure = -0.5;
  EXPECT_EQ(preview_tone_mapping(o).curve, ToneCurve::Srgb);
  EXPECT_EQ(preview_tone_mapping(o).exposure_stops, -0.5);
  ToneCurve c;
  EXPECT_FALSE(parse_tone_curve("aces", &c));
}

}  // namespace
}  // namespace facefarm
