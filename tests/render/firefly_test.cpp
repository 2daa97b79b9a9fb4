// Fireflies: white specks on the fill-lit cheek of the 1024² three-point figure at low
// spp. A crop of the figure's view (the subject's right cheek and the chin beside it,
// at the figure's pixel density) is rendered at 20 spp; a speck is a pixel brighter
// than k times the median of its 5×5 neighbourhood. Diagnosed by switching parts off:
// none with diffuse skin, with the skin's ior 1.01 (no specular layer) or without the
// pore bump; 70 with the rim light alone; 3 when NEE skips the skin's specular lobes;
// none at 80 spp (noise, not pore glints). Cause: the pore-tilted specular lobe toward
// the grazing rim light, a sharp peak that only NEE sampled well, because the path's
// lobe-or-walk choice (p ≥ 0.1) cut the lobe strategy's MIS density tenfold. Before
// the lobe sample of its own (integrator lobe_light_sample): 13 pixels > 3×, 30 > 2×.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "anim/rig/face_pipeline.h"
#include "render_test_util.h"

namespace facefarm {
namespace {

constexpr int kCrop = 96;

Image cheek_crop(const std::vector<std::string>& extra) {
  // The figure camera (scripts/render_figures), narrowed to 96 of its 1024 pixels.
  std::vector<std::string> keys = {"render.resolution=[96,96]", "render.spp=20", "render.seed=1",
                                   "face.subdivision_level=2", "hair.enabled=true",
                                   "camera.position=[0.0, -0.95, -0.05]", "camera.look_at=[-0.040, 0.0, -0.071]",
                                   "camera.focal_length=906.7", "camera.sensor_width=36.0"};
  keys.insert(keys.end(), extra.begin(), extra.end());
  const SceneSpec s = parse_scene("", "cheek.toml", ".", keys);
  anim::FacePipeline pipeline(s.face, s.animation);
  FrameRenderer r(s);
  r.set_geometry(pipeline.geometry_at(0.0));
  return r.render(0, {});
}

// Pixels whose luminance exceeds k × the median luminance of their 5×5 neighbourhood
// (the image border excluded).
int specks(const Image& img, float k) {
  auto lum = [&](int x, int y) {
    return 0.2126f * img.at(x, y, 0) + 0.7152f * img.at(x, y, 1) + 0.0722f * img.at(x, y, 2);
  };
  int n = 0;
  std::vector<float> window;
  for (int y = 2; y < img.height - 2; ++y)
    for (int x = 2; x < img.width - 2; ++x) {
      window.clear();
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) window.push_back(lum(x + dx, y + dy));
      std::nth_element(window.begin(), window.begin() + 12, window.end());
      if (lum(x, y) > k * window[12] && window[12] > 0) ++n;
    }
  return n;
}

TEST(FireflyRender, FillLitCheekHasNoSpecks) {
  const Image img = cheek_crop({});
  const int n3 = specks(img, 3.0f), n2 = specks(img, 2.0f);
  std::printf("cheek crop %dx%d, 20 spp: %d pixels > 3x the local median, %d > 2x\n", kCrop, kCrop, n3, n2);
  test::maybe_write_preview(img, "cheek_specks");
  EXPECT_LE(n3, 6);
  // 15 > 2x with the mentum blended at 15 mm, 30 at 30 mm: the filled groove under the
  // mouth corner (tests/head/lower_face_test.cpp) turns that skin toward the grazing rim
  // light, whose pore-tilted specular glints speckle it at 20 spp (> 3x: 3 -> 2).
  // 30 -> 50 with the bust's reshaped lower face (issue 11: the face blended into the skull
  // at 26 mm, the gonion 5 mm further in, the neck leaning): the jaw's side, turned
  // towards the rim light, now fills the crop's lower-left corner beside the dark
  // background, where the specks are (> 3x: 2 -> 4; with the old gonion 45 > 2x).
  EXPECT_LE(n2, 55);
}

}  // namespace
}  // namespace facefarm
