// Eye tests: the cornea's refraction against Snell's law and its energy (a furnace-like
// check of the dielectric at IOR 1.376), shadow rays through shadow-transparent
// materials, the procedural iris and sclera patterns, and renders of the built-in
// head's eye: the iris lit (not black, not glowing, darker than the sclera) and its
// noise with the shadow-ray rule well below the noise without it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "anim/rig/face_pipeline.h"
#include "render_test_util.h"
#include "renderer/core/noise.h"
#include "renderer/core/rng.h"
#include "renderer/trace/bsdfs.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/eye_pattern.h"
#include "renderer/trace/skin_detail.h"

namespace facefarm {
namespace {

constexpr float kCorneaIor = 1.376f;

Bsdf cornea_bsdf() {
  Bsdf b;
  b.type = BsdfType::Dielectric;
  b.eta = kCorneaIor;
  b.ggx.alpha = kMinAlpha;
  return b;
}

// Transmitted directions obey n1 sin θ1 = n2 sin θ2 (from outside and from inside),
// and the refracted ray lies in the plane of incidence, on the other side of the normal.
TEST(Cornea, RefractionFollowsSnellsLaw) {
  const Bsdf b = cornea_bsdf();
  for (float theta_deg : {0.0f, 15.0f, 35.0f, 60.0f}) {
    for (bool inside : {false, true}) {
      if (inside && theta_deg > 40) continue;  // total internal reflection beyond 46.6°
      const float th = theta_deg * kPi / 180;
      const Vec3f wo{std::sin(th), 0, inside ? -std::cos(th) : std::cos(th)};
      int transmitted = 0;
      for (int i = 0; i < 400; ++i) {
        BsdfSample bs;
        const float uc = (i + 0.5f) / 400;
        if (!b.sample(wo, uc, Point2f{0.37f, 0.61f}, &bs) || !bs.transmission) continue;
        ++transmitted;
        const float n_o = inside ? kCorneaIor : 1.0f, n_i = inside ? 1.0f : kCorneaIor;
        const float sin_o = std::sqrt(std::max(0.0f, 1 - wo.z * wo.z));
        const float sin_i = std::sqrt(std::max(0.0f, 1 - bs.wi.z * bs.wi.z));
        EXPECT_NEAR(n_o * sin_o, n_i * sin_i, 0.01f) << theta_deg << " inside " << inside;
        EXPECT_LT(bs.wi.z * wo.z, 0.0f);
        if (theta_deg > 0) {
          EXPECT_LT(bs.wi.x * wo.x, 0.0f);  // opposite side of the normal
        }
      }
      EXPECT_GT(transmitted, 300) << theta_deg;  // Fresnel: mostly transmitted
    }
  }
}

// Furnace-like energy check: reflected + transmitted weight (radiance scaling of
// refraction undone) sums to 1 within 1 % at every angle, and the reflected share is
// the Fresnel reflectance.
TEST(Cornea, EnergyIsConservedAndFresnelSplitsIt) {
  Bsdf b = cornea_bsdf();
  // Also with the cornea's reflection floor (a third of the samples reflect): the
  // weights must still split the energy by Fresnel.
  for (float floor : {0.0f, 0.35f})
  for (float theta_deg : {0.0f, 30.0f, 60.0f, 80.0f}) {
    b.reflect_floor = floor;
    const float th = theta_deg * kPi / 180;
    const Vec3f wo{std::sin(th), 0, std::cos(th)};
    const int n = 20000;
    double energy = 0, reflected = 0;
    for (int i = 0; i < n; ++i) {
      const std::uint64_t h = hash_values(static_cast<std::uint64_t>(i), 7u);
      BsdfSample bs;
      const float uc = (i + 0.5f) / n;
      const Point2f u{u32_to_unit_float(static_cast<std::uint32_t>(h)), u32_to_unit_float(static_cast<std::uint32_t>(h >> 32))};
      if (!b.sample(wo, uc, u, &bs)) continue;
      const double w = bs.weight[1] * (bs.transmission ? bs.eta * bs.eta : 1.0f);
      energy += w;
      if (!bs.transmission) reflected += w;
    }
    EXPECT_NEAR(energy / n, 1.0, 0.01) << theta_deg << " floor " << floor;
    EXPECT_NEAR(reflected / n, fresnel_dielectric(wo.z, kCorneaIor), 0.01) << theta_deg << " floor " << floor;
  }
}

anim::FrameMesh quad_at_z(float z, float half, anim::SurfacePart part) {
  anim::FrameMesh m;
  m.name = "quad";
  m.deforming = false;
  m.positions = {-half, -half, z, half, -half, z, half, half, z, -half, half, z};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.triangles = {0, 1, 2, 0, 2, 3};
  m.parts = {part, part};
  return m;
}

// A shadow ray passes a shadow-transparent mesh (and says so) but not an opaque one.
TEST(Cornea, ShadowRaysPassShadowTransparentMaterials) {
  auto material_of = [](const anim::FrameMesh&, anim::SurfacePart p) { return p == anim::SurfacePart::Cornea ? 1 : 0; };
  anim::FrameGeometry g;
  g.meshes.push_back(quad_at_z(0.5f, 1, anim::SurfacePart::Cornea));
  EmbreeScene scene;
  scene.set_shadow_transparent_materials({false, true});
  scene.set_geometry(g, material_of);
  bool crossed = false;
  EXPECT_FALSE(scene.occluded({0, 0, 0}, {0, 0, 1}, 2.0f, 0.0f, &crossed));
  EXPECT_TRUE(crossed);
  EXPECT_FALSE(scene.occluded({0, 0, 0}, {0, 0, -1}, 2.0f, 0.0f, &crossed));
  EXPECT_FALSE(crossed);
  // The camera and BSDF rays still hit it.
  SurfaceHit hit;
  EXPECT_TRUE(scene.intersect(Ray{{0, 0, 0}, {0, 0, 1}, 2.0f}, &hit));
  // Opaque: the same quad blocks when its material is not in the list.
  EmbreeScene opaque;
  opaque.set_shadow_transparent_materials({false, false});
  opaque.set_geometry(g, material_of);
  EXPECT_TRUE(opaque.occluded({0, 0, 0}, {0, 0, 1}, 2.0f, 0.0f, &crossed));
  // Per triangle: one mesh holding a transparent and an opaque quad (the ICT eyes hold
  // the corneal shell and the iris in one mesh).
  {
    anim::FrameMesh both = quad_at_z(0.5f, 1, anim::SurfacePart::Cornea);
    const anim::FrameMesh second = quad_at_z(-0.5f, 1, anim::SurfacePart::Skin);
    for (float v : second.positions) both.positions.push_back(v);
    for (float v : second.normals) both.normals.push_back(v);
    for (std::uint32_t i : second.triangles) both.triangles.push_back(i + 4);
    both.parts.insert(both.parts.end(), second.parts.begin(), second.parts.end());
    EmbreeScene mixed;
    mixed.set_shadow_transparent_materials({false, true});
    mixed.set_geometry(test::single(both), material_of);
    EXPECT_FALSE(mixed.occluded({0, 0, 0}, {0, 0, 1}, 2.0f, 0.0f, &crossed));
    EXPECT_TRUE(crossed);
    EXPECT_TRUE(mixed.occluded({0, 0, 0}, {0, 0, -1}, 2.0f, 0.0f, &crossed));
  }
  // Behind a transparent quad an opaque one still blocks.
  g.meshes.push_back(quad_at_z(0.8f, 1, anim::SurfacePart::Skin));
  scene.set_geometry(g, material_of);
  EXPECT_TRUE(scene.occluded({0, 0, 0}, {0, 0, 1}, 2.0f, 0.0f, &crossed));
}

// The iris pattern is structured (radial fibres: more variation around the circle than
// along a short radial step), bounded, and darker at the limbus than mid-iris; the
// sclera's veins are absent at the limbus and cover a small share of the periphery.
TEST(EyePattern, IrisAndScleraPatterns) {
  double mid = 0, limbus = 0, around = 0, radial = 0;
  const int n = 720;
  for (int i = 0; i < n; ++i) {
    const float a = 2 * kPi * i / n;
    const float v = iris_pattern(0.6f, a);
    EXPECT_GE(v, 0.25f);
    EXPECT_LE(v, 1.6f);
    mid += iris_pattern(0.5f, a);
    limbus += iris_pattern(0.97f, a);
    around += std::abs(iris_pattern(0.6f, a) - iris_pattern(0.6f, a + 0.02f));
    radial += std::abs(iris_pattern(0.6f, a) - iris_pattern(0.62f, a));
  }
  EXPECT_LT(limbus / n, 0.7 * mid / n);
  EXPECT_GT(around, 1.3 * radial);
  double sd = 0, mean = mid / n;
  for (int i = 0; i < n; ++i) sd += sqr(iris_pattern(0.5f, 2 * kPi * i / n) - static_cast<float>(mean));
  EXPECT_GT(std::sqrt(sd / n), 0.05);  // not a flat colour
  const float limbus_theta = 0.5f;
  int veined = 0, total = 0;
  for (int i = 0; i < n; ++i) {
    const float phi = 2 * kPi * i / n;
    EXPECT_EQ(sclera_veins(limbus_theta + 0.02f, phi, limbus_theta), 0.0f);
    for (float th : {1.3f, 1.5f, 1.7f}) {
      ++total;
      veined += sclera_veins(th, phi, limbus_theta) > 0.3f;
    }
  }
  EXPECT_GT(veined, total / 50);
  EXPECT_LT(veined, total / 2);
}

TEST(SkinDetail, BumpOffIsExactAndOnTiltsTheNormal) {
  const Vec3f n = normalize(Vec3f{0.2f, -0.9f, 0.3f});
  const Vec3f p{0.01f, -0.08f, 0.02f};
  const Vec3f same = perturb_normal(n, p, 0.0f, 0.35e-3f);
  EXPECT_EQ(std::memcmp(&same, &n, sizeof n), 0);
  double tilt = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec3f q = p + Vec3f{i * 1.3e-4f, 0, i * 0.7e-4f};
    const Vec3f b = perturb_normal(n, q, 0.25f, 0.35e-3f);
    EXPECT_NEAR(length(b), 1.0f, 1e-5f);
    EXPECT_GT(dot(b, n), 0.5f);
    tilt += std::acos(std::min(1.0f, dot(b, n)));
  }
  EXPECT_GT(tilt / 200, 0.01);  // a visible relief: mean tilt > 0.6°
}

// The noise's definition, written out: each lattice corner's gradient is one of 12
// cube-edge directions chosen by hash_values(x, y, z, seed) % 12; quintic fade;
// trilinear blend. gradient_noise (which hashes shared prefixes once and keeps the last
// cell's gradients) must give exactly these values, cached or not.
float reference_noise(const Vec3f& p, std::uint32_t seed) {
  const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y)), z = static_cast<int>(std::floor(p.z));
  const float dx = p.x - std::floor(p.x), dy = p.y - std::floor(p.y), dz = p.z - std::floor(p.z);
  auto fade = [](float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); };
  auto corner = [&](int i, int j, int k) {
    const float a = dx - i, b = dy - j, c = dz - k;
    const float d[12] = {a + b, -a + b, a - b, -a - b, a + c, -a + c, a - c, -a - c, b + c, -b + c, b - c, -b - c};
    return d[hash_values(static_cast<std::uint32_t>(x + i), static_cast<std::uint32_t>(y + j),
                         static_cast<std::uint32_t>(z + k), seed) % 12];
  };
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  const float u = fade(dx), v = fade(dy), w = fade(dz);
  return lerp(lerp(lerp(corner(0, 0, 0), corner(1, 0, 0), u), lerp(corner(0, 1, 0), corner(1, 1, 0), u), v),
              lerp(lerp(corner(0, 0, 1), corner(1, 0, 1), u), lerp(corner(0, 1, 1), corner(1, 1, 1), u), v), w);
}

TEST(SkinDetail, CachedNoiseIsBitIdenticalToItsDefinition) {
  NoiseCell cell;
  int same_cell = 0;
  for (int i = 0; i < 20000; ++i) {
    // Pairs of nearby points (as a central difference takes them), negative coordinates too.
    const std::uint64_t h = hash_values(7, static_cast<std::uint64_t>(i));
    const Vec3f p{(u32_to_unit_float(static_cast<std::uint32_t>(h)) - 0.5f) * 40.0f,
                  (u32_to_unit_float(static_cast<std::uint32_t>(h >> 32)) - 0.5f) * 40.0f,
                  (u32_to_unit_float(static_cast<std::uint32_t>(mix64(h))) - 0.5f) * 40.0f};
    const std::uint32_t seed = 101u + 2u * static_cast<std::uint32_t>(i % 3);
    for (const Vec3f& q : {p, p + Vec3f{0.05f, -0.03f, 0.02f}}) {
      const int before_x = cell.x, before_y = cell.y, before_z = cell.z;
      const bool was_valid = cell.valid;
      const float cached = gradient_noise(q, seed, &cell), plain = gradient_noise(q, seed), ref = reference_noise(q, seed);
      same_cell += was_valid && before_x == cell.x && before_y == cell.y && before_z == cell.z;
      ASSERT_EQ(std::memcmp(&cached, &ref, sizeof ref), 0) << "cached, at " << q.x << " " << q.y << " " << q.z;
      ASSERT_EQ(std::memcmp(&plain, &ref, sizeof ref), 0) << "uncached, at " << q.x << " " << q.y << " " << q.z;
    }
  }
  EXPECT_GT(same_cell, 10000);  // the cache was exercised (the second point of most pairs)
}

// The noise's analytic gradient is its slope: central differences 1e-3 lattice units
// wide agree with it (the quintic fade makes the noise C², also across cell faces), and
// its value is gradient_noise's to float rounding.
TEST(SkinDetail, NoiseGradientIsTheNoiseSlope) {
  double max_error = 0, mean_norm = 0;
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t h = hash_values(11, static_cast<std::uint64_t>(i));
    const Vec3f p{(u32_to_unit_float(static_cast<std::uint32_t>(h)) - 0.5f) * 40.0f,
                  (u32_to_unit_float(static_cast<std::uint32_t>(h >> 32)) - 0.5f) * 40.0f,
                  (u32_to_unit_float(static_cast<std::uint32_t>(mix64(h))) - 0.5f) * 40.0f};
    const std::uint32_t seed = 101u + 2u * static_cast<std::uint32_t>(i % 3);
    Vec3f g;
    const float value = gradient_noise_with_gradient(p, seed, &g);
    ASSERT_NEAR(value, gradient_noise(p, seed), 2e-6f) << p.x << " " << p.y << " " << p.z;
    constexpr float e = 1e-3f;
    const Vec3f axes[3] = {{e, 0, 0}, {0, e, 0}, {0, 0, e}};
    const float analytic[3] = {g.x, g.y, g.z};
    for (int a = 0; a < 3; ++a) {
      const float fd = (gradient_noise(p + axes[a], seed) - gradient_noise(p - axes[a], seed)) / (2 * e);
      max_error = std::max(max_error, static_cast<double>(std::fabs(fd - analytic[a])));
    }
    mean_norm += length(g) / n;
  }
  EXPECT_LT(max_error, 5e-3);
  EXPECT_GT(mean_norm, 0.5);  // a real slope, not a zero field agreeing with itself
}

// The pore bump is the central difference of pore_height a tenth of the feature size
// wide along the shading frame's tangents (its definition, written out), evaluated with
// the wrinkle and mottle layers linearised: within 0.03 rad (1.7°) of it at 99 % of the
// points, 0.015 rad rms. (The exact gradient would not do: it is steeper at the pits'
// rims, 0.17 rad rms from this, and darkens the default frame by 0.8 %.)
TEST(SkinDetail, PoreBumpIsTheReliefsCentralDifference) {
  const float scale = 0.35e-3f, amplitude = 0.25f;
  int agree = 0, tilted = 0;
  double squared = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t h = hash_values(13, static_cast<std::uint64_t>(i));
    const Vec3f p = Vec3f{u32_to_unit_float(static_cast<std::uint32_t>(h)), u32_to_unit_float(static_cast<std::uint32_t>(h >> 32)),
                          u32_to_unit_float(static_cast<std::uint32_t>(mix64(h)))} * 0.05f;
    const Vec3f ns = normalize(Vec3f{0.2f, -0.9f, 0.3f} + Vec3f{0.3f * std::sin(0.1f * i), 0, 0.3f * std::cos(0.07f * i)});
    const Frame frame(ns);
    const float e = 0.1f * scale;
    const float dt = (pore_height(p + frame.s * e, scale) - pore_height(p - frame.s * e, scale)) / (2 * e);
    const float db = (pore_height(p + frame.t * e, scale) - pore_height(p - frame.t * e, scale)) / (2 * e);
    const Vec3f reference = normalize(ns - (frame.s * dt + frame.t * db) * (amplitude * scale));
    const Vec3f bumped = perturb_normal(ns, p, amplitude, scale);
    const double angle = std::acos(std::min(1.0f, dot(bumped, reference)));
    agree += angle < 0.03;
    squared += angle * angle / n;
    tilted += std::acos(std::min(1.0f, dot(bumped, ns))) > 0.01f;
  }
  EXPECT_GT(agree, n * 99 / 100);
  EXPECT_LT(std::sqrt(squared), 0.015);
  EXPECT_GT(tilted, n / 2);
}

// A close-up of the built-in head's left eye under a key and a fill light.
SceneSpec eye_scene(int spp, std::uint64_t seed, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {"render.resolution=[40,40]", "render.spp=" + std::to_string(spp),
                                "render.seed=" + std::to_string(seed),
                                "camera.position=[0.0315, -0.10, 0.0]", "camera.look_at=[0.0315, 0, 0]",
                                "environment.colour=0.02",
                                "lights=[{name = \"key\", position = [0.45, -0.75, 0.45], look_at = [0, 0, 0.02], "
                                "width = 0.6, height = 0.6, intensity = 6.0}, {name = \"fill\", position = "
                                "[-0.7, -0.6, 0.1], look_at = [0, 0, 0.02], width = 0.6, height = 0.6, intensity = 1.5}]"};
  o.insert(o.end(), extra.begin(), extra.end());
  return parse_scene("", "eye.toml", ".", o);
}

Image render_eye(const SceneSpec& s) {
  anim::FacePipeline pipeline(s.face, s.animation);
  FrameRenderer r(s);
  r.set_geometry(pipeline.geometry_at(0.0));
  return r.render(0, {});
}

// Pixels of the iris annulus (between the pupil and the limbus) of the close-up.
template <typename F>
void for_iris_pixels(F f) {
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      const double r = std::hypot(x + 0.5 - 20, y + 0.5 - 20);
      if (r > 2.8 && r < 5.2) f(x, y);
    }
}

double luminance_at(const Image& img, int x, int y) {
  return 0.2126 * img.at(x, y, 0) + 0.7152 * img.at(x, y, 1) + 0.0722 * img.at(x, y, 2);
}

TEST(EyeRender, IrisIsLitNeitherBlackNorGlowing) {
  const Image img = render_eye(eye_scene(32, 1));
  test::maybe_write_preview(img, "eye_closeup");
  double iris = 0;
  int n = 0;
  for_iris_pixels([&](int x, int y) { iris += luminance_at(img, x, y); ++n; });
  iris /= n;
  // The sclera beside the iris (nasal and temporal sides, at the pupil's height).
  double sclera = 0;
  for (int x : {10, 11, 28, 29})
    for (int y = 19; y <= 20; ++y) sclera += luminance_at(img, x, y) / 8;
  EXPECT_GT(iris, 0.01);   // lit, not a black hole
  EXPECT_LT(iris, 0.25);   // a brown iris, not glowing
  EXPECT_GT(sclera, 1.5 * iris);
  EXPECT_LT(sclera, 0.9);
}

// RMS difference between two seeds over the iris: the noise. With shadow rays through
// the cornea the iris is lit by next-event estimation; without, only caustic paths
// through the cornea reach the lights.
double iris_noise(const std::vector<std::string>& extra) {
  const Image a = render_eye(eye_scene(8, 1, extra)), b = render_eye(eye_scene(8, 2, extra));
  double s = 0;
  int n = 0;
  // The catch light's pixels (the key's reflection, many times brighter) are left out:
  // their noise is the cornea's Fresnel lobe choice, not the iris's lighting.
  for_iris_pixels([&](int x, int y) {
    const double la = luminance_at(a, x, y), lb = luminance_at(b, x, y);
    if (la + lb > 1.0) return;
    s += sqr(static_cast<float>(la - lb));
    ++n;
  });
  EXPECT_GT(n, 30);
  return std::sqrt(s / n);
}

TEST(EyeRender, ShadowRaysThroughTheCorneaRemoveTheIrisNoise) {
  const double with_rule = iris_noise({});
  const double without = iris_noise({"materials.cornea.shadow_transparent=false"});
  RecordProperty("iris_rms_with_rule", std::to_string(with_rule));
  RecordProperty("iris_rms_without", std::to_string(without));
  std::printf("iris RMS (two seeds, 8 spp): %.4f with shadow rays through the cornea, %.4f without\n", with_rule,
              without);
  EXPECT_LT(with_rule, 0.5 * without);
}

// Bump off: bit-identical images whatever the (then unused) feature size.
TEST(SkinDetailRender, BumpOffIsBitIdentical) {
  const std::vector<std::string> base = {"camera.position=[0.0, -0.35, -0.03]", "camera.look_at=[0, 0, -0.03]"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.end(), base.begin(), base.end());
    return render_eye(eye_scene(2, 1, extra));
  };
  const Image a = with({"materials.skin.bump=0", "materials.skin.bump_scale=0.2"});
  const Image b = with({"materials.skin.bump=0", "materials.skin.bump_scale=3"});
  const Image c = with({"materials.skin.bump=0.5"});
  ASSERT_EQ(a.data.size(), b.data.size());
  EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0);
  EXPECT_NE(std::memcmp(a.data.data(), c.data.data(), a.data.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace facefarm
