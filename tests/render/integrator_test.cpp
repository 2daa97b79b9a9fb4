// Analytic integrator tests in the style of pbrt's integrators_test: each scene has a
// closed-form pixel value, stated with its derivation. Tolerances are statistical: every
// pixel of these scenes is an independent estimate of (nearly) the same value, so the
// image mean has standard error σ = spread / √pixels, and a test accepts |mean − exact|
// < 4σ (a false alarm once in ~16,000 runs; deterministic seeds make it reproducible) plus
// any stated deterministic bias (tessellation, pixel footprint).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "render_test_util.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/environment.h"
#include "renderer/trace/integrator.h"
#include "renderer/trace/lights.h"
#include "renderer/trace/sampler.h"

namespace facefarm {
namespace {

using test::channel_mean;
using test::channel_standard_error;

// A scene with no lights, no environment, the test geometry in part "other".
SceneSpec bare_scene(int w, int h, int spp) {
  SceneSpec s = parse_scene("", "analytic.toml", ".",
                            {"render.resolution=[" + std::to_string(w) + "," + std::to_string(h) + "]",
                             "render.spp=" + std::to_string(spp), "render.filter=\"box\"",
                             "render.filter_radius=0.5"});
  s.lights.clear();
  s.environment.type = "none";
  s.materials["other"].type = "diffuse";
  s.materials["other"].albedo = {0.5, 0.5, 0.5};
  return s;
}

struct Measured {
  double mean, sigma;
};
// Image mean of channel G (all channels are equal in these grey scenes) and its σ.
Measured measure(const Image& img) { return {channel_mean(img, 1), channel_standard_error(img, 1)}; }
// One line per check in the test log: measured mean ± σ against the exact value.
void report(const std::string& what, const Measured& m, double expected) {
  std::printf("  %-28s mean %.5f ± %.5f (σ)  exact %.5f  (%+.2f σ)\n", what.c_str(), m.mean, m.sigma, expected,
              m.sigma > 0 ? (m.mean - expected) / m.sigma : 0.0);
}

Image render(const SceneSpec& s, const anim::FrameGeometry& g, RenderStats* stats = nullptr, int frame = 0) {
  FrameRenderer r(s);
  r.set_geometry(g);
  return r.render(frame, {}, stats);
}

// White furnace: a sphere of albedo 1 inside a uniform environment L = 0.5 reflects
// exactly the environment (a convex object sees only the environment), so every pixel,
// on the sphere or not, has expected value 0.5. Checked with MIS on and off.
TEST(Integrator, WhiteFurnaceSphereEqualsEnvironment) {
  for (bool mis : {true, false}) {
    SceneSpec s = bare_scene(32, 32, 16);
    s.render.mis = mis;
    s.environment.type = "constant";
    s.environment.colour = {0.5, 0.5, 0.5};
    s.materials["other"].albedo = {1, 1, 1};
    s.camera.position = {0, -0.6, 0};
    s.camera.look_at = {0, 0, 0};
    s.camera.focal_length_mm = 50;  // the sphere fills most of the frame
    const Image img = render(s, test::single(test::uv_sphere(0.12f, {0, 0, 0}, 64, 32, false)));
    test::maybe_write_preview(img, mis ? "furnace_mis" : "furnace_nomis");
    EXPECT_EQ(img.at(16, 16, 3), 1.0f);  // the centre is on the sphere
    const Measured m = measure(img);
    report(std::string("furnace mis=") + (mis ? "on" : "off"), m, 0.5);
    EXPECT_NEAR(m.mean, 0.5, 4 * m.sigma) << "mis=" << mis;
    EXPECT_NEAR(m.mean, 0.5, 0.005) << "mis=" << mis;  // the 1 % bound
  }
}

// Vertex colours replace the material by a Lambertian of that albedo (debug views): a
// convex sphere coloured (1, 0, 0) in a uniform environment 0.5 reflects R = 0.5 and
// G = B = 0 exactly, whatever its material says (here a conductor).
TEST(Integrator, VertexColoursAreTheDiffuseAlbedo) {
  SceneSpec s = bare_scene(16, 16, 16);
  s.environment.type = "constant";
  s.environment.colour = {0.5, 0.5, 0.5};
  s.environment.visible_to_camera = false;
  s.materials["other"].type = "conductor";
  s.camera.position = {0, -0.6, 0};
  s.camera.look_at = {0, 0, 0};
  auto sphere = test::uv_sphere(0.12f, {0, 0, 0}, 48, 24, false);
  for (std::size_t i = 0; i < sphere.vertex_count(); ++i) sphere.vertex_colours.insert(sphere.vertex_colours.end(), {1, 0, 0});
  const Image img = render(s, test::single(sphere));
  ASSERT_EQ(img.at(8, 8, 3), 1.0f);
  EXPECT_NEAR(img.at(8, 8, 0), 0.5f, 0.05f);  // one pixel's estimate; the image mean below is tight
  EXPECT_EQ(img.at(8, 8, 1), 0.0f);
  EXPECT_EQ(img.at(8, 8, 2), 0.0f);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y, 3) == 1.0f) {
        sum += img.at(x, y, 0);
        ++n;
      }
  EXPECT_NEAR(sum / n, 0.5, 0.005);  // ≈ 4σ: the 162 sphere pixels spread with σ(mean) = 0.0013
}

// Glass furnace: a near-smooth dielectric sphere (ior 1.5, α = 0.002) absorbs nothing,
// and refraction's 1/η² radiance scaling going in is undone coming out, so inside a
// uniform environment L = 0.5 every pixel again sees 0.5. This exercises the dielectric's
// orientation handling, total internal reflection, ray offsets and roulette with the
// η² correction. Allowed bias 0.5 %: GGX single scattering loses < 0.1 % at this α and
// paths truncated at 64 vertices or stuck in total internal reflection carry < 0.1 %.
TEST(Integrator, GlassFurnaceSphereEqualsEnvironment) {
  SceneSpec s = bare_scene(32, 32, 32);
  s.render.max_depth = 64;
  s.environment.type = "constant";
  s.environment.colour = {0.5, 0.5, 0.5};
  s.materials["other"].type = "dielectric";
  s.materials["other"].ior = 1.5;
  s.materials["other"].roughness = 0.045;  // α = 0.002
  s.camera.position = {0, -0.6, 0};
  s.camera.look_at = {0, 0, 0};
  s.camera.focal_length_mm = 50;
  const Image img = render(s, test::single(test::uv_sphere(0.12f, {0, 0, 0}, 96, 48, false)));
  test::maybe_write_preview(img, "glass_furnace");
  const Measured m = measure(img);
  report("glass furnace", m, 0.5);
  EXPECT_NEAR(m.mean, 0.5, 4 * m.sigma + 0.0025);
}

// Inside-out emitting sphere: a closed diffuse enclosure of albedo ρ = 0.5 whose walls
// emit Le = 1 everywhere has uniform radiance L = Le + ρL, so L = Le / (1 − ρ) = 2
// (pbrt's "inside an emissive sphere" test). Max depth 100 truncates ρ^100 ≈ 1e-30.
TEST(Integrator, InsideEmissiveDiffuseSphere) {
  SceneSpec s = bare_scene(24, 24, 32);
  s.render.max_depth = 100;
  s.materials["other"].emission = {1, 1, 1};
  s.camera.position = {0, 0, 0};
  s.camera.look_at = {0, 1, 0};
  const Image img = render(s, test::single(test::uv_sphere(1.0f, {0, 0, 0}, 48, 24, true)));
  const Measured m = measure(img);
  report("emissive enclosure", m, 2.0);
  EXPECT_NEAR(m.mean, 2.0, 4 * m.sigma);
  EXPECT_NEAR(m.mean, 2.0, 0.02);
}

// A sphere light (radius r, radiance Le) at the centre of a closed diffuse sphere of
// radius R and albedo ρ. From any wall point the light covers form factor s = (r/R)², the
// rest of the wall 1 − s, so the (uniform) wall radiance obeys L = ρ(Le·s + L(1 − s)):
// L = ρ Le s / (1 − ρ(1 − s)). R = 1, r = 0.3, ρ = 0.5, Le = 4: L = 0.18/0.545 = 0.33028.
// The light is a black absorber for wall-to-wall light, as the formula assumes.
// MIS on and off must both converge to it. Tessellation (96×48) moves wall points inward
// by ≤ 1 − cos(π/96) ≈ 5e-4 of R: ≤ 0.2 % bias, allowed for.
TEST(Integrator, SphereLightInsideDiffuseSphereMatchesClosedForm) {
  const double rho = 0.5, le = 4, r = 0.3, R = 1, sf = (r / R) * (r / R);
  const double expected = rho * le * sf / (1 - rho * (1 - sf));
  for (bool mis : {true, false}) {
    SceneSpec s = bare_scene(24, 24, 32);
    s.render.mis = mis;
    s.render.max_depth = 64;
    LightSpec l;
    l.type = "sphere";
    l.position = {0, 0, 0};
    l.radius_m = r;
    l.intensity = le;
    s.lights = {l};
    s.camera.position = {0, -0.5, 0};
    s.camera.look_at = {0, -1, 0};  // looking at the wall, away from the light
    const Image img = render(s, test::single(test::uv_sphere(1.0f, {0, 0, 0}, 96, 48, true)));
    const Measured m = measure(img);
    report(std::string("sphere light in sphere mis=") + (mis ? "on" : "off"), m, expected);
    EXPECT_NEAR(m.mean, expected, 4 * m.sigma + 0.002 * expected) << "mis=" << mis;
  }
}

// Adaptive sampling must not bias the image. A closed diffuse sphere (R = 1, ρ = 0.5) lit
// only by an emissive mesh sphere at its centre (radius r, radiance Le, black): no light
// sampling reaches it, so most paths carry nothing and many pixels see a run of zero
// samples before the first hit. Closed form as above: L = ρ Le s / (1 − ρ(1 − s)),
// s = (r/R)² (tessellation shrinks the lamp's area ~1 %, the same for both runs).
struct AdaptiveRun {
  Measured uniform, adaptive;
  int zero_pixels;
  double samples_per_pixel;
};
AdaptiveRun render_small_emitter(float r, float le, double threshold) {
  anim::FrameGeometry g = test::single(test::uv_sphere(1.0f, {0, 0, 0}, 48, 24, true));
  g.meshes.push_back(test::uv_sphere(r, {0, 0, 0}, 32, 16, false, anim::SurfacePart::Teeth));
  const double expected = 0.5 * le * r * r / (1 - 0.5 * (1 - r * r));
  AdaptiveRun run{};
  for (int adaptive : {0, 1}) {
    SceneSpec s = bare_scene(48, 48, 256);
    s.render.max_depth = 16;
    s.render.adaptive_threshold = adaptive ? threshold : 0.0;
    s.materials["lamp"].type = "diffuse";
    s.materials["lamp"].albedo = {0, 0, 0};
    s.materials["lamp"].emission = {le, le, le};
    s.part_materials["teeth"] = "lamp";
    s.camera.position = {0, -0.5, 0};
    s.camera.look_at = {0, -1, 0};
    RenderStats stats;
    const Image img = render(s, g, &stats);
    (adaptive ? run.adaptive : run.uniform) = measure(img);
    report(fmt::format("r={} threshold={}", r, adaptive ? threshold : 0.0), adaptive ? run.adaptive : run.uniform,
           expected);
    if (!adaptive) continue;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) run.zero_pixels += img.at(x, y, 1) == 0.0f;
    run.samples_per_pixel = static_cast<double>(stats.camera_samples) / (img.width * img.height);
    std::printf("    %d of %d pixels exactly 0, %.1f samples per pixel\n", run.zero_pixels,
                img.width * img.height, run.samples_per_pixel);
  }
  return run;
}

// The scene: r = 0.1, Le = 40 (0.39604), threshold 0.05, 256 spp. Before the fix
// adaptive gave 0.22005 ± 0.0050 against 0.39919 ± 0.0031 uniform, with 1110 black
// pixels that had stopped on an all-zero prefix.
TEST(Integrator, AdaptiveSamplingIsUnbiasedUnderASmallEmitter) {
  const AdaptiveRun run = render_small_emitter(0.1f, 40, 0.05);
  EXPECT_EQ(run.zero_pixels, 0);
  EXPECT_NEAR(run.adaptive.mean, run.uniform.mean, 4 * std::hypot(run.adaptive.sigma, run.uniform.sigma));
}

// Where pixels do stop (r = 0.2, Le = 10: 0.38462; threshold 0.3 stops most pixels well
// before 256 samples), adaptive and uniform must agree within 3σ of their difference
// (σ of each image mean from its pixel spread; both use the same sampler stream, so the
// true σ of the difference is smaller and the test is conservative). A stopping rule that
// looks at the samples it keeps is biased (stopping is likelier when the running mean is
// high): the previous rule gave +4.0 %.
TEST(Integrator, AdaptiveSamplingAtACoarseThresholdIsUnbiased) {
  const AdaptiveRun run = render_small_emitter(0.2f, 10, 0.3);
  EXPECT_EQ(run.zero_pixels, 0);
  EXPECT_LT(run.samples_per_pixel, 200);
  const double sigma = std::hypot(run.adaptive.sigma, run.uniform.sigma);
  std::printf("    adaptive / uniform %.4f, difference %+.2f σ\n", run.adaptive.mean / run.uniform.mean,
              (run.adaptive.mean - run.uniform.mean) / sigma);
  EXPECT_NEAR(run.adaptive.mean, run.uniform.mean, 3 * sigma);
}

// Direct light on a diffuse floor (albedo ρ = 0.5, the plane z = 0) from one light above
// the viewed point at height h = 0.5, looking straight down; a long lens (2000 mm) at 45°
// sees only a ±5 mm patch, where irradiance varies by < 0.05 %. Floor radiance ρE/π with
//  rect w×w: E = πLe·4F(w/2h, w/2h), F(X,Y) the corner form factor
//            (1/2π)[X/√(1+X²)·atan(Y/√(1+X²)) + Y/√(1+Y²)·atan(X/√(1+Y²))];
//  disc radius a: E = πLe a²/(h² + a²);   sphere radius a, centre at h: E = πLe (a/h)².
double corner_form_factor(double X, double Y) {
  const double sx = std::sqrt(1 + X * X), sy = std::sqrt(1 + Y * Y);
  return (X / sx * std::atan(Y / sx) + Y / sy * std::atan(X / sy)) / (2 * M_PI);
}

anim::FrameMesh floor_quad(float half) {
  anim::FrameMesh m;
  m.name = "floor";
  m.positions = {-half, -half, 0, half, -half, 0, half, half, 0, -half, half, 0};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.triangles = {0, 1, 2, 0, 2, 3};
  m.parts = {anim::SurfacePart::Other, anim::SurfacePart::Other};
  return m;
}

SceneSpec floor_scene(int spp) {
  SceneSpec s = bare_scene(16, 16, spp);
  s.camera.position = {0, -0.5, 0.5};
  s.camera.look_at = {0, 0, 0};
  s.camera.focal_length_mm = 2000;
  s.render.max_depth = 4;
  return s;
}

TEST(Integrator, EveryLightTypeMatchesClosedFormWithAndWithoutMis) {
  const double rho = 0.5, le = 3, h = 0.5;
  struct Case {
    const char* type;
    double size;
    double irradiance_over_pi_le;
  } cases[] = {
      {"rect", 0.6, 4 * corner_form_factor(0.3 / h, 0.3 / h)},
      {"disc", 0.3, 0.09 / (h * h + 0.09)},
      {"sphere", 0.2, (0.2 / h) * (0.2 / h)},
  };
  for (const Case& c : cases) {
    const double expected = rho * le * c.irradiance_over_pi_le;
    double means[2];
    for (bool mis : {true, false}) {
      SceneSpec s = floor_scene(64);
      s.render.mis = mis;
      LightSpec l;
      l.type = c.type;
      l.position = {0, 0, h};
      l.look_at = {0, 0, 0};
      l.width_m = l.height_m = c.size;
      l.radius_m = c.size;
      l.intensity = le;
      s.lights = {l};
      const Image img = render(s, test::single(floor_quad(2)));
      const Measured m = measure(img);
      means[mis] = m.mean;
      report(std::string(c.type) + " mis=" + (mis ? "on" : "off"), m, expected);
      EXPECT_NEAR(m.mean, expected, 4 * m.sigma + 5e-4 * expected) << c.type << " mis=" << mis;
    }
    RecordProperty(std::string(c.type) + "_mis_on_off", std::to_string(means[1]) + " " + std::to_string(means[0]));
  }
}

// Several lights at once (every emitter sampled per vertex): the same floor under the
// 0.6 m rect light above and a sphere light of radius a = 0.1 m off to the side at
// (0.4, 0, 0.3) — distance d = 0.5, cos θ = 0.6, fully above the horizon, so its
// irradiance is exactly πLe (a/d)² cos θ; neither light occludes the other from the
// patch. Floor radiance = ρ·Le·(4F(0.6, 0.6) + 0.024), with MIS on and off.
TEST(Integrator, TwoLightsAddUpWithAndWithoutMis) {
  const double rho = 0.5, le = 3, h = 0.5;
  const double expected = rho * le * (4 * corner_form_factor(0.3 / h, 0.3 / h) + 0.04 * 0.6);
  for (bool mis : {true, false}) {
    SceneSpec s = floor_scene(64);
    s.render.mis = mis;
    LightSpec rect;
    rect.type = "rect";
    rect.position = {0, 0, h};
    rect.look_at = {0, 0, 0};
    rect.width_m = rect.height_m = 0.6;
    rect.intensity = le;
    LightSpec sphere;
    sphere.type = "sphere";
    sphere.position = {0.4, 0, 0.3};
    sphere.radius_m = 0.1;
    sphere.intensity = le;
    s.lights = {rect, sphere};
    const Measured m = measure(render(s, test::single(floor_quad(2))));
    report(std::string("rect + sphere mis=") + (mis ? "on" : "off"), m, expected);
    EXPECT_NEAR(m.mean, expected, 4 * m.sigma + 5e-4 * expected) << "mis=" << mis;
  }
}

// The shadow-ray roulette decides per sample, not per point: the same camera ray (no
// filter, no lens) hits the same floor point in every sample of one pixel, lit by the
// rect light and the sphere light of the test above (the sphere ≈ 7 % of the total, so
// its shadow ray is kept with probability ≈ 0.7). Hashed from the position alone, every
// sample made the same choice and the pixel converged to the key alone or to the key plus
// the sphere over its keep probability. Now the choice varies between samples, and the
// point's mean with both lights is the mean with each light alone, summed.
TEST(Integrator, ShadowRouletteDecidesPerSampleNotPerPoint) {
  EmbreeScene scene;
  scene.set_geometry(test::single(floor_quad(2)), [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  std::vector<Material> materials(1);
  materials[0].bsdf.albedo = Rgbf(0.5f);
  EnvironmentSpec none;
  none.type = "none";
  const Environment environment(none);
  LightSpec rect;
  rect.type = "rect";
  rect.position = {0, 0, 0.5};
  rect.look_at = {0, 0, 0};
  rect.width_m = rect.height_m = 0.6;
  rect.intensity = 3;
  LightSpec sphere;
  sphere.type = "sphere";
  sphere.position = {0.4, 0, 0.3};
  sphere.radius_m = 0.1;
  sphere.intensity = 3;
  constexpr int kSamples = 4096;
  struct PointMean {
    double mean = 0, sigma = 0;
    int sphere_rays = 0;  // samples that traced one shadow ray more than the fewest
    std::vector<double> values;
  };
  auto at_point = [&](const std::vector<LightSpec>& specs) {
    std::vector<AreaLight> lights;
    for (const LightSpec& l : specs) lights.emplace_back(l);
    const Integrator integrator(scene, lights, environment, materials, PathSettings{});
    std::vector<double> values;
    std::vector<std::uint64_t> rays_of;
    for (int i = 0; i < kSamples; ++i) {
      PixelSampler sampler(7, 0, 3, 5, i);
      sampler.set_dimension(kCameraDimensions);
      PrimaryHit primary;
      std::uint64_t rays = 0;
      values.push_back(integrator.trace(Ray{{0.05f, 0.02f, 1.0f}, {0, 0, -1}}, sampler, &primary, &rays).y);
      rays_of.push_back(rays);
    }
    PointMean m;
    double sum2 = 0;
    for (const double v : values) m.mean += v, sum2 += v * v;
    m.mean /= kSamples;
    m.sigma = std::sqrt(std::max(0.0, sum2 / kSamples - m.mean * m.mean) / kSamples);
    const std::uint64_t fewest = *std::min_element(rays_of.begin(), rays_of.end());
    for (const std::uint64_t r : rays_of) m.sphere_rays += r > fewest;
    m.values = std::move(values);
    return m;
  };
  const PointMean both = at_point({rect, sphere}), key = at_point({rect}), faint = at_point({sphere});
  // The sphere's share as both − key per sample: the key's light point is the first
  // dimensions in both, so most of the key's noise cancels.
  double added = 0, added2 = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double d = both.values[i] - key.values[i];
    added += d;
    added2 += d * d;
  }
  added /= kSamples;
  const double added_sigma = std::sqrt(std::max(0.0, added2 / kSamples - added * added) / kSamples);
  std::printf("  one point: both %.5f, key %.5f; both - key %.5f ± %.5f against the sphere alone %.5f ± %.5f; "
              "its shadow ray in %d of %d samples\n",
              both.mean, key.mean, added, added_sigma, faint.mean, faint.sigma, both.sphere_rays, kSamples);
  EXPECT_GT(both.sphere_rays, kSamples / 4);
  EXPECT_LT(both.sphere_rays, kSamples - kSamples / 20);
  EXPECT_NEAR(added, faint.mean, 4 * (added_sigma + faint.sigma));
}

// Environment-map lighting of the same floor: a lat-long map that varies only with
// longitude (one bright 1/8 sector of 40, the rest 0.25) irradiates an upward plane with
// E = ∫∫ L(φ) cos θ sin θ dθ dφ = π·mean_φ(L) (bilinear filtering in φ keeps the mean),
// so the floor radiance is ρ·mean_φ(L) = 0.5·(40/8 + 0.25·7/8) = 2.609375. The map's
// importance sampling (MIS on) and BSDF sampling alone (MIS off) must both reach it.
std::filesystem::path write_sector_map() {
  const auto path = std::filesystem::temp_directory_path() / ("facefarm_sector_map_" + std::to_string(::getpid()) + ".exr");
  const int w = 64, h = 32;
  std::vector<float> px(w * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) px[(y * w + x) * 3 + c] = (x >= 16 && x < 24) ? 40.0f : 0.25f;
  auto out = OIIO::ImageOutput::create(path.string());
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::FLOAT);
  EXPECT_TRUE(out && out->open(path.string(), spec));
  out->write_image(OIIO::TypeDesc::FLOAT, px.data());
  out->close();
  return path;
}

TEST(Integrator, EnvironmentMapLightingMatchesClosedForm) {
  const auto map = write_sector_map();
  const double expected = 0.5 * (40.0 / 8 + 0.25 * 7 / 8);
  for (bool mis : {true, false}) {
    SceneSpec s = floor_scene(mis ? 64 : 256);
    s.render.mis = mis;
    s.environment.type = "map";
    s.environment.map_path = map;
    s.environment.visible_to_camera = false;
    const Image img = render(s, test::single(floor_quad(2)));
    const Measured m = measure(img);
    report(std::string("env map mis=") + (mis ? "on" : "off"), m, expected);
    EXPECT_NEAR(m.mean, expected, 4 * m.sigma) << "mis=" << mis;
    EXPECT_NEAR(m.mean, expected, 0.02 * expected) << "mis=" << mis;
  }
}

// NaN guard: an enclosure whose walls emit NaN makes every camera sample non-finite.
// None may reach the film (all pixels stay finite, 0, with 0 samples) and the count is
// exact: width × height × spp.
TEST(Integrator, NonFiniteSamplesAreCountedNeverAccumulated) {
  SceneSpec s = bare_scene(8, 6, 3);
  s.render.aovs = {"samples"};
  s.materials["other"].emission = {std::nan(""), 1, 1};
  s.camera.position = {0, 0, 0};
  s.camera.look_at = {0, 1, 0};
  RenderStats stats;
  const Image img = render(s, test::single(test::uv_sphere(1.0f, {0, 0, 0}, 16, 8, true)), &stats);
  EXPECT_EQ(stats.nonfinite_samples, 8u * 6u * 3u);
  for (float v : img.data) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(img.at(3, 3, 0), 0.0f);
  EXPECT_EQ(img.at(3, 3, img.channel("samples")), 0.0f);
}

// Clamping (render.clamp, off by default): every sample's luminance is capped, so in
// the emissive enclosure (true radiance 2, grey) with clamp = 1.5 no pixel exceeds 1.5
// and the mean drops below the unclamped 2 — the documented bias.
TEST(Integrator, ClampCapsSampleLuminance) {
  SceneSpec s = bare_scene(16, 16, 8);
  s.render.max_depth = 100;
  s.render.clamp = 1.5;
  s.materials["other"].emission = {1, 1, 1};
  s.camera.position = {0, 0, 0};
  s.camera.look_at = {0, 1, 0};
  const Image img = render(s, test::single(test::uv_sphere(1.0f, {0, 0, 0}, 32, 16, true)));
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) EXPECT_LE(img.at(x, y, 1), 1.5f + 1e-5f);
  EXPECT_LT(measure(img).mean, 1.9);
  EXPECT_EQ(SceneSpec{}.render.clamp, 0.0);  // off by default
}

// Seeds: another seed gives other noise (the images differ) with the same mean (the
// difference of the two means is within 4σ of the difference, σ² = σ₁² + σ₂²).
TEST(Integrator, DifferentSeedsDifferentNoiseSameMean) {
  SceneSpec s = bare_scene(24, 24, 8);
  s.render.max_depth = 100;
  s.materials["other"].emission = {1, 1, 1};
  s.camera.position = {0, 0, 0};
  s.camera.look_at = {0, 1, 0};
  const auto g = test::single(test::uv_sphere(1.0f, {0, 0, 0}, 32, 16, true));
  const Image a = render(s, g);
  s.render.seed = 2;
  const Image b = render(s, g);
  EXPECT_NE(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0);
  const Measured ma = measure(a), mb = measure(b);
  report("seed 1", ma, 2.0);
  report("seed 2", mb, 2.0);
  EXPECT_NEAR(ma.mean, mb.mean, 4 * std::hypot(ma.sigma, mb.sigma));
  EXPECT_GT(ma.sigma, 0);
}

}  // namespace
}  // namespace facefarm
