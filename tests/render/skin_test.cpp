// Skin tests: the albedo inversion against the H-function's closed-form moment, the
// random walk's total diffuse reflectance of a thick slab against the requested base
// colour (2 % for 0.1–0.95), energy bounds (thin and open slabs, the weight bound), and
// chi-square of the two-lobe specular layer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "chi2_util.h"
#include "render_test_util.h"
#include "renderer/trace/bsdfs.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/skin.h"
#include "renderer/trace/skin_slab.h"

namespace facefarm {
namespace {

using test::skin_box;

struct WalkStats {
  Rgbf mean, sigma;   // per channel: mean exit weight and its standard error
  float max_weight = 0;
};

// n walks entering at `entry` (metres) through a face of outward normal `normal` (by
// default the origin of the top face, z = 0, normal +Z); f(exit) for each walk that
// leaves the volume.
template <typename F>
void for_each_walk(const EmbreeScene& scene, const SubsurfaceMedium& medium, int n, std::uint64_t key, F f,
                   const Vec3f& entry = {0, 0, 0}, const Vec3f& normal = {0, 0, 1}) {
  std::uint64_t rays = 0;
  for (int i = 0; i < n; ++i) {
    WalkExit exit;
    const Point2f u = test::hashed_pair(key, static_cast<std::uint64_t>(i));
    const float uc = test::hashed_float(key + 1, static_cast<std::uint64_t>(i));
    if (random_walk(scene, 0, entry, normal, medium, u, uc, hash_values(key, i), &exit, &rays)) f(exit);
  }
}

WalkStats run_walks(const EmbreeScene& scene, const SubsurfaceMedium& medium, int n, std::uint64_t key,
                    const Vec3f& entry = {0, 0, 0}, const Vec3f& normal = {0, 0, 1}) {
  double sum[3] = {}, sum2[3] = {};
  WalkStats s;
  for_each_walk(scene, medium, n, key, [&](const WalkExit& exit) {
    for (int c = 0; c < 3; ++c) {
      sum[c] += exit.weight[c];
      sum2[c] += double(exit.weight[c]) * exit.weight[c];
      s.max_weight = std::max(s.max_weight, exit.weight[c]);
    }
  }, entry, normal);
  for (int c = 0; c < 3; ++c) {
    s.mean[c] = static_cast<float>(sum[c] / n);
    s.sigma[c] = static_cast<float>(std::sqrt(std::max(0.0, sum2[c] / n - sqr(s.mean[c])) / n));
  }
  return s;
}

EmbreeScene& scene_of(const anim::FrameGeometry& g, EmbreeScene& scene) {
  scene.set_subsurface_materials({true});  // material 0 is walked: openings get caps
  scene.set_geometry(g, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  return scene;
}

TEST(SkinAlbedo, HFunctionMatchesClosedFormMoment) {
  for (double omega : {0.1, 0.5, 0.9, 0.99, 0.9999}) {
    const double closed = 2 / omega * (1 - std::sqrt(1 - omega));
    EXPECT_NEAR(h_function_moment0(omega), closed, 1e-6 * closed) << "omega " << omega;
  }
  EXPECT_EQ(halfspace_diffuse_reflectance(0.0), 0.0);
  EXPECT_EQ(halfspace_diffuse_reflectance(1.0), 1.0);
}

TEST(SkinAlbedo, InversionRoundTrips) {
  float previous = -1;
  for (float r = 0.0f; r <= 1.0f; r += 0.05f) {
    const float omega = single_scattering_albedo(r);
    EXPECT_NEAR(halfspace_diffuse_reflectance(omega), r, 2e-4) << r;
    EXPECT_GT(omega, previous);  // monotonic
    previous = omega;
  }
}

// The inversion's table is written out (renderer/trace/skin_albedo_table.inc) instead of
// solved in every process; it must stay the solution of the half-space problem. Equal to
// the last digits in the build that printed it; 1e-13 allows another compiler's rounding.
TEST(SkinAlbedo, InversionTableIsTheHalfSpaceReflectance) {
  const std::span<const double> table = albedo_inversion_table();
  ASSERT_EQ(table.size(), 257u);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const double s = static_cast<double>(i) / (table.size() - 1);
    EXPECT_NEAR(table[i], halfspace_diffuse_reflectance(1 - s * s), 1e-13) << "entry " << i;
  }
}

// The walk's own exponential: within 3·10⁻⁷ of exp over the flights' range (optical
// depths 0 to 87), exact at 0.
TEST(SkinWalk, FlightExponentialMatchesExp) {
  EXPECT_EQ(exp_lanes_for_test(0.0f), 1.0f);
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const float x = -87.0f * static_cast<float>(i) / 200000.0f;
    const double exact = std::exp(static_cast<double>(x));
    worst = std::max(worst, std::fabs(exp_lanes_for_test(x) - exact) / exact);
  }
  EXPECT_LT(worst, 3e-7);
  EXPECT_GT(exp_lanes_for_test(-1000.0f), 0.0f);  // clamped, not 0 or subnormal
  EXPECT_LT(exp_lanes_for_test(-1000.0f), 2e-38f);
}

// The walk's flight depth −ln(1 − u): within 3·10⁻⁷ of it (relative) over every 24-bit
// number the walk draws, 0 at u = 0 and 24 ln 2 at the largest.
TEST(SkinWalk, FlightDepthMatchesLog1p) {
  EXPECT_EQ(flight_depth_for_test(0.0f), 0.0f);
  double worst = 0;
  for (std::uint32_t k = 1; k < (1u << 24); k += 7) {
    const float u = static_cast<float>(k) * (1.0f / 16777216.0f);
    const double exact = -std::log1p(-static_cast<double>(u));
    worst = std::max(worst, std::fabs(flight_depth_for_test(u) - exact) / exact);
  }
  EXPECT_LT(worst, 3e-7);
  EXPECT_NEAR(flight_depth_for_test(1.0f - 1.0f / 16777216.0f), 24 * std::log(2.0), 1e-5);
}

// The walk's azimuths: (sin 2πv, cos 2πv) within 3·10⁻⁷ over [0, 1), on the unit circle.
TEST(SkinWalk, AzimuthMatchesSinCos) {
  double worst = 0, worst_norm = 0;
  for (int i = 0; i < 1000000; ++i) {
    const float v = static_cast<float>(i) / 1000000.0f;
    const Vec3f sc = sincos_turn_for_test(v);
    const double phi = 2 * M_PI * static_cast<double>(v);
    worst = std::max({worst, std::fabs(sc.x - std::sin(phi)), std::fabs(sc.y - std::cos(phi))});
    worst_norm = std::max(worst_norm, std::fabs(static_cast<double>(sc.x) * sc.x + static_cast<double>(sc.y) * sc.y - 1));
  }
  EXPECT_LT(worst, 3e-7);
  EXPECT_LT(worst_norm, 1e-6);
}

// A slab 1000 mean free paths thick and 2000 wide: semi-infinite for the walk.
TEST(SkinWalk, ThickSlabReflectanceMatchesBaseColour) {
  EmbreeScene scene;
  scene_of(skin_box({-1, -1, -1}, {1, 1, 0}), scene);
  for (float albedo : {0.1f, 0.2f, 0.35f, 0.5f, 0.65f, 0.8f, 0.9f, 0.95f}) {
    // Walks enough that 4σ stays within the 2 % tolerance (checked below).
    const int n = std::min(150000, static_cast<int>(12000 + 24000 * (1 - albedo) / albedo));
    const SubsurfaceMedium medium = skin_medium(Rgbf(albedo), Rgbf(1e-3f));
    const WalkStats s = run_walks(scene, medium, n, 100 + static_cast<std::uint64_t>(albedo * 100));
    EXPECT_LT(4 * s.sigma.x, 0.02f * albedo) << "too few walks to test " << albedo;
    EXPECT_NEAR(s.mean.x, albedo, 0.02f * albedo) << "n " << n << " sigma " << s.sigma.x;
    // One channel, unguided: the weight is the product of ω. With kGuidedFraction of the
    // steps guided it can exceed that in principle (a step by at most ω / (1 − fraction));
    // these walks stay within 2 % of 1 (max 1.0205 at albedo 0.95 with 70 % guided
    // steps, ≤ 1 with 50 %): no fireflies.
    EXPECT_LE(s.max_weight, 1.025f) << "albedo " << albedo;
  }
}

// Skin-like colour and mean free paths: channels sampled by a hero channel with the
// balance heuristic still each match their base colour.
TEST(SkinWalk, ChromaticMediumMatchesEveryChannel) {
  EmbreeScene scene;
  scene_of(skin_box({-1, -1, -1}, {1, 1, 0}), scene);
  const Rgbf base{0.62f, 0.43f, 0.34f};
  const SubsurfaceMedium medium = skin_medium(base, Rgbf{1.2e-3f, 0.5e-3f, 0.25e-3f});
  const WalkStats s = run_walks(scene, medium, 80000, 7);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(4 * s.sigma[c], 0.02f * base[c]) << c;
    EXPECT_NEAR(s.mean[c], base[c], 0.02f * base[c]) << "channel " << c << " sigma " << s.sigma[c];
  }
  EXPECT_LE(s.max_weight, 3.0f + 1e-4f);  // the balance heuristic's bound
}

// Energy never exceeds 1: a non-absorbing medium returns at most all of it; a thin
// slab (2 mean free paths) reflects and transmits at most all of it; a slab cut open at
// the bottom (a cap: the body continues past the cut, walks_caps.h) returns at most all
// of it too, and loses nothing through the cut.
TEST(SkinWalk, EnergyNeverExceedsOne) {
  EmbreeScene thick;
  scene_of(skin_box({-1, -1, -1}, {1, 1, 0}), thick);
  const WalkStats white = run_walks(thick, skin_medium(Rgbf(1.0f), Rgbf(1e-3f)), 3000, 11);
  EXPECT_LE(white.mean.x, 1.0f + 4 * white.sigma.x);
  EXPECT_GT(white.mean.x, 0.97f);  // only walks longer than kMaxWalkSteps are lost

  EmbreeScene thin;
  scene_of(skin_box({-1, -1, -2e-3f}, {1, 1, 0}), thin);
  const WalkStats t = run_walks(thin, skin_medium(Rgbf(1.0f), Rgbf(1e-3f)), 20000, 12);
  EXPECT_LE(t.mean.x, 1.0f + 4 * t.sigma.x);
  EXPECT_GT(t.mean.x, 0.9f);  // reflected plus transmitted: nothing is absorbed

  EmbreeScene open;
  scene_of(skin_box({-1, -1, -2e-3f}, {1, 1, 0}, true), open);
  const WalkStats o = run_walks(open, skin_medium(Rgbf(1.0f), Rgbf(1e-3f)), 20000, 13);
  EXPECT_LE(o.mean.x, 1.0f + 4 * o.sigma.x);
  EXPECT_GT(o.mean.x, 0.9f);  // nothing is absorbed, and nothing leaves through the cut
}

// A cut is a mirror of the medium: a slab 2 mm thick cut open at the bottom reflects
// what a closed slab twice as thick returns through both faces (unfolded at the cut, a
// walk that reflects there is a walk in the mirror image; an exit through the image's
// bottom face is one through the cut slab's top). 2 m wide: the sides play no part.
TEST(SkinWalk, CutSlabReflectsAsTheSlabUnfoldedAtTheCut) {
  EmbreeScene cut, unfolded;
  scene_of(skin_box({-1, -1, -2e-3f}, {1, 1, 0}, true), cut);
  scene_of(skin_box({-1, -1, -4e-3f}, {1, 1, 0}), unfolded);
  const SubsurfaceMedium medium = skin_medium({0.62f, 0.43f, 0.34f}, Rgbf{1.2e-3f, 0.5e-3f, 0.25e-3f});
  const WalkStats o = run_walks(cut, medium, 40000, 31);
  const WalkStats c = run_walks(unfolded, medium, 40000, 32);
  std::printf("cut 2 mm R %.4f±%.4f G %.4f±%.4f B %.4f±%.4f; closed 4 mm (R+T) R %.4f±%.4f G %.4f±%.4f B %.4f±%.4f\n",
              o.mean.x, o.sigma.x, o.mean.y, o.sigma.y, o.mean.z, o.sigma.z, c.mean.x, c.sigma.x, c.mean.y, c.sigma.y,
              c.mean.z, c.sigma.z);
  for (int ch = 0; ch < 3; ++ch)
    EXPECT_NEAR(o.mean[ch], c.mean[ch], 4 * (o.sigma[ch] + c.sigma[ch])) << "channel " << ch;
}

// The colour next to a cut is the colour away from it (the cyan rim along the ICT neck,
// docs/skin.md): walks entering a side face of a 40 × 40 × 60 mm box cut open at the
// bottom, 0.5 mm above the cut and 30 mm above it, come back with the same red/blue
// ratio within 3 % and the same reflectance within 4σ. (The box's other edges are ≥ 20 mm
// away: in a 20 mm box the point 10 mm from its top reflects 0.9 % more red than one
// 19.5 mm from it, 800,000 walks each, where the nearer top edge lets more light out.)
TEST(SkinWalk, CutEdgeKeepsTheSkinsColour) {
  EmbreeScene box;
  scene_of(skin_box({-0.02f, -0.02f, -0.06f}, {0.02f, 0.02f, 0}, true), box);
  const SubsurfaceMedium medium = skin_medium({0.62f, 0.43f, 0.34f}, Rgbf{1.2e-3f, 0.5e-3f, 0.25e-3f});
  const WalkStats edge = run_walks(box, medium, 40000, 41, {0.02f, 0.001f, -0.0595f}, {1, 0, 0});
  const WalkStats far = run_walks(box, medium, 40000, 42, {0.02f, 0.001f, -0.03f}, {1, 0, 0});
  const double edge_ratio = edge.mean.x / edge.mean.z, far_ratio = far.mean.x / far.mean.z;
  std::printf("0.5 mm above the cut R %.4f G %.4f B %.4f (R/B %.4f); 30 mm above R %.4f G %.4f B %.4f (R/B %.4f)\n",
              edge.mean.x, edge.mean.y, edge.mean.z, edge_ratio, far.mean.x, far.mean.y, far.mean.z, far_ratio);
  EXPECT_NEAR(edge_ratio / far_ratio, 1.0, 0.03);
  for (int ch = 0; ch < 3; ++ch)
    EXPECT_NEAR(edge.mean[ch], far.mean[ch], 4 * (edge.sigma[ch] + far.sigma[ch])) << "channel " << ch;
}

// An opening far from where light enters changes nothing: a 20 mm box open at the
// bottom, entered at the top's centre (10 mm from the walls, 20 mm above the opening; the
// default skin's mean free paths are at most 1.2 mm), reflects what the closed box does.
// A walk that is still inside must not be taken for one that left through the opening.
TEST(SkinWalk, DistantOpeningReflectsAsTheClosedMesh) {
  EmbreeScene open, closed;
  scene_of(skin_box({-0.01f, -0.01f, -0.02f}, {0.01f, 0.01f, 0}, true), open);
  scene_of(skin_box({-0.01f, -0.01f, -0.02f}, {0.01f, 0.01f, 0}), closed);
  const SubsurfaceMedium medium = skin_medium({0.62f, 0.43f, 0.34f}, Rgbf{1.2e-3f, 0.5e-3f, 0.25e-3f});
  const WalkStats o = run_walks(open, medium, 40000, 21);
  const WalkStats c = run_walks(closed, medium, 40000, 22);
  std::printf("open R %.4f±%.4f G %.4f±%.4f B %.4f±%.4f; closed R %.4f±%.4f G %.4f±%.4f B %.4f±%.4f\n", o.mean.x,
              o.sigma.x, o.mean.y, o.sigma.y, o.mean.z, o.sigma.z, c.mean.x, c.sigma.x, c.mean.y, c.sigma.y, c.mean.z,
              c.sigma.z);
  for (int ch = 0; ch < 3; ++ch)
    EXPECT_NEAR(o.mean[ch], c.mean[ch], 4 * (o.sigma[ch] + c.sigma[ch])) << "channel " << ch;
}

// A walk that has leaked out of its mesh (through a gap no cap closes) meets nothing
// again: it must stop within a bounded number of rays, not wander until kMaxWalkSteps.
// Walks started 10 mm above a closed box, heading up and away from it, in a
// non-absorbing medium (no Russian roulette): each ends within kLeakProbeSteps + 2 rays
// and is counted as leaked.
TEST(SkinWalk, LeakedWalkStopsWithinABoundedNumberOfRays) {
  EmbreeScene box;
  scene_of(skin_box({-0.01f, -0.01f, -0.02f}, {0.01f, 0.01f, 0}), box);
  const SubsurfaceMedium medium = skin_medium(Rgbf(1.0f), Rgbf(1e-3f));
  const std::uint64_t leaked_before = leaked_walk_count();
  std::uint64_t most = 0;
  for (int i = 0; i < 100; ++i) {
    WalkExit exit;
    std::uint64_t rays = 0;
    EXPECT_FALSE(random_walk(box, 0, {0, 0, 0.01f}, {0, 0, -1}, medium, test::hashed_pair(61, i),
                             test::hashed_float(62, i), hash_values(63, i), &exit, &rays));
    most = std::max(most, rays);
  }
  std::printf("most rays of a leaked walk: %llu\n", static_cast<unsigned long long>(most));
  EXPECT_LE(most, static_cast<std::uint64_t>(kLeakProbeSteps + 2));
  EXPECT_EQ(leaked_walk_count() - leaked_before, 100u);
}

// Reflected and transmitted parts of walks entering the top face (z = 0) of a slab of
// thickness `depth` (exits through the bottom face, z = -depth, are transmitted).
struct SplitStats {
  Rgbf reflected, transmitted, sigma_t;  // means per channel; sigma_t: standard error of transmitted
};
SplitStats run_split_walks(const EmbreeScene& scene, const SubsurfaceMedium& medium, float depth, int n,
                           std::uint64_t key) {
  double r[3] = {}, t[3] = {}, t2[3] = {};
  for_each_walk(scene, medium, n, key, [&](const WalkExit& exit) {
    const bool through = exit.hit.p.z < -0.5f * depth;
    for (int c = 0; c < 3; ++c) {
      (through ? t : r)[c] += exit.weight[c];
      if (through) t2[c] += double(exit.weight[c]) * exit.weight[c];
    }
  });
  SplitStats s;
  for (int c = 0; c < 3; ++c) {
    s.reflected[c] = static_cast<float>(r[c] / n);
    s.transmitted[c] = static_cast<float>(t[c] / n);
    s.sigma_t[c] = static_cast<float>(std::sqrt(std::max(0.0, t2[c] / n - sqr(t[c] / n)) / n));
  }
  return s;
}

// Transmittance of a purely absorbing slab of optical depth tau for cosine-weighted
// entry: 2·E3(tau) = 2∫₀¹ μ e^(−tau/μ) dμ (midpoint rule, 20000 intervals).
double absorbing_slab_transmittance(double tau) {
  const int n = 20000;
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const double mu = (i + 0.5) / n;
    s += mu * std::exp(-tau / mu);
  }
  return 2 * s / n;
}

// An independent analog simulation of the same plane-parallel slab (index-matched,
// isotropic, cosine-weighted entry, one channel): fraction of light transmitted.
double analog_slab_transmittance(double omega, double sigma_t, double depth, int n, std::uint64_t key) {
  int through = 0;
  for (int i = 0; i < n; ++i) {
    std::uint64_t counter = 0;
    auto uniform = [&] { return test::hashed_float(hash_values(key, i), counter++); };
    double z = 0, mu = -std::sqrt(std::max(1e-12, double(uniform())));  // downward, cosine-weighted
    for (;;) {
      z += mu * (-std::log1p(-double(uniform())) / sigma_t);
      if (z < -depth) { ++through; break; }
      if (z > 0) break;
      if (uniform() >= omega) break;  // absorbed
      mu = 2.0 * uniform() - 1.0;     // isotropic
    }
  }
  return double(through) / n;
}

// Thin parts: a purely absorbing slab transmits exactly 2·E3(d/ℓ), a scattering one what
// an independent analog simulation of the slab transmits, for every channel of the
// default skin; and a 3 mm slab of it (an ear's auricle) lets red through several times
// more than green (the red glow of back-lit ears).
TEST(SkinWalk, ThinSlabTransmitsTheExpectedFraction) {
  for (float depth_mm : {0.5f, 1.0f, 2.0f}) {
    EmbreeScene slab;
    scene_of(skin_box({-1, -1, -depth_mm * 1e-3f}, {1, 1, 0}), slab);
    const SubsurfaceMedium black = skin_medium(Rgbf(0.0f), Rgbf(1e-3f));
    ASSERT_EQ(black.omega.x, 0.0f);
    const SplitStats s = run_split_walks(slab, black, depth_mm * 1e-3f, 40000, 21);
    const double expected = absorbing_slab_transmittance(depth_mm);
    EXPECT_NEAR(s.transmitted.x, expected, std::max(4 * s.sigma_t.x, 0.004f)) << depth_mm << " mm";
    EXPECT_EQ(s.reflected.x, 0.0f);
  }
  const Rgbf base{0.62f, 0.43f, 0.34f};
  const Rgbf mfp{1.2e-3f, 0.5e-3f, 0.25e-3f};  // the default skin
  const SubsurfaceMedium medium = skin_medium(base, mfp);
  for (float depth_mm : {1.0f, 3.0f}) {
    EmbreeScene slab;
    const float depth = depth_mm * 1e-3f;
    scene_of(skin_box({-1, -1, -depth}, {1, 1, 0}), slab);
    const SplitStats s = run_split_walks(slab, medium, depth, 60000, 31);
    for (int c = 0; c < 3; ++c) {
      const double analog = analog_slab_transmittance(medium.omega[c], medium.sigma_t[c], depth, 60000, 41 + c);
      const double sigma_analog = std::sqrt(analog * (1 - analog) / 60000);
      EXPECT_NEAR(s.transmitted[c], analog, 4 * (s.sigma_t[c] + sigma_analog) + 1e-4)
          << depth_mm << " mm, channel " << c;
      EXPECT_LE(s.reflected[c] + s.transmitted[c], 1.0f + 4 * s.sigma_t[c]);
    }
    if (depth_mm == 3.0f) {
      EXPECT_GT(s.transmitted.x, 0.08f) << "a 3 mm auricle must let red light through";
      EXPECT_GT(s.transmitted.x, 3 * s.transmitted.y) << "red over green";
    }
    std::printf("slab %.1f mm: R %.3f %.3f %.3f  T %.3f %.3f %.3f\n", depth_mm, s.reflected.x, s.reflected.y,
                s.reflected.z, s.transmitted.x, s.transmitted.y, s.transmitted.z);
  }
}

// The slab model of the thin-skin inversion: thick enough, it is the half-space (the
// doubling against the H-function, and the inversion bit for bit); thin, it predicts
// what the walk reflects.
TEST(SkinSlab, DoublingMatchesTheHalfSpaceAndTheWalk) {
  for (double omega : {0.3, 0.8, 0.95, 0.99}) {
    EXPECT_NEAR(slab_diffuse_reflectance(omega, 400.0), halfspace_diffuse_reflectance(omega), 2e-3) << omega;
    EXPECT_NEAR(slab_diffuse_reflectance(omega, 1e-4), 0.0, 1e-3) << omega;
  }
  // Without absorption a slab reflects more the thicker it is, never all of it.
  EXPECT_LT(slab_diffuse_reflectance(1.0, 1.0), slab_diffuse_reflectance(1.0, 4.0));
  EXPECT_LT(slab_diffuse_reflectance(1.0, 4.0), 1.0);
  for (float c : {0.05f, 0.34f, 0.62f, 0.9f}) {
    const SlabMedium thick = slab_inversion(c, 1e-3f, 0.2f);
    EXPECT_EQ(thick.omega, single_scattering_albedo(c));
    EXPECT_EQ(thick.mean_free_path_m, 1e-3f);
  }
  // One channel of the default skin's red (ω for 0.62) in 2 mm: doubling vs walks.
  EmbreeScene slab;
  scene_of(skin_box({-1, -1, -2e-3f}, {1, 1, 0}), slab);
  const SubsurfaceMedium medium = skin_medium(Rgbf(0.62f), Rgbf(1.2e-3f));
  const SplitStats w = run_split_walks(slab, medium, 2e-3f, 40000, 51);
  const double predicted = slab_diffuse_reflectance(medium.omega.x, 2.0 / 1.2);
  std::printf("2 mm slab, omega %.4f: walk %.4f, doubling %.4f\n", medium.omega.x, w.reflected.x, predicted);
  EXPECT_NEAR(w.reflected.x, predicted, 0.01);
}

// Thin parts keep their base colour: the default skin in slabs of an ear's thickness,
// its medium chosen for that thickness, reflects the base colour per channel (3 %).
// With the half-space medium a 1 mm slab reflected 0.37/0.40/0.34 for 0.62/0.43/0.34
// (printed below as "half-space"), the ears' pale grey.
TEST(SkinWalk, ThinSlabReflectsTheBaseColour) {
  const Rgbf base{0.62f, 0.43f, 0.34f};
  const Rgbf mfp{1.2e-3f, 0.5e-3f, 0.25e-3f};
  for (float depth_mm : {1.0f, 2.0f, 4.0f}) {
    const float depth = depth_mm * 1e-3f;
    EmbreeScene slab;
    scene_of(skin_box({-1, -1, -depth}, {1, 1, 0}), slab);
    const SplitStats thin = run_split_walks(slab, skin_medium(base, mfp, depth), depth, 60000, 61);
    const SplitStats half = run_split_walks(slab, skin_medium(base, mfp), depth, 60000, 62);
    std::printf("%.0f mm slab: R %.3f %.3f %.3f T %.3f %.3f %.3f (half-space medium: R %.3f %.3f %.3f T %.3f %.3f %.3f)\n",
                depth_mm, thin.reflected.x, thin.reflected.y, thin.reflected.z, thin.transmitted.x,
                thin.transmitted.y, thin.transmitted.z, half.reflected.x, half.reflected.y, half.reflected.z,
                half.transmitted.x, half.transmitted.y, half.transmitted.z);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(thin.reflected[c], base[c], 0.03f * base[c]) << depth_mm << " mm, channel " << c;
  }
}

std::vector<SkinSpecular> test_layers() {
  SkinSpecular a;  // defaults: skin roughness 0.45
  SkinSpecular b;
  b.alpha1 = 0.02f;
  b.alpha2 = 0.3f;
  b.lobe2_weight = 0.4f;
  b.eta = 1.33f;
  return {a, b};
}

TEST(SkinSpecularLayer, SamplingMatchesPdfChiSquare) {
  const std::uint64_t n = 400000;
  for (const SkinSpecular& layer : test_layers()) {
    Bsdf bsdf;
    bsdf.type = BsdfType::SkinSpecular;
    bsdf.skin = layer;
    for (float cos_o : {0.95f, 0.5f, 0.15f, -0.7f}) {
      const float s = std::sqrt(1 - cos_o * cos_o);
      const Vec3f wo{s * std::cos(1.1f), s * std::sin(1.1f), cos_o};
      const auto r = test::chi2_sphere_test(
          [&](std::uint64_t i, Vec3f* d) {
            BsdfSample bs;
            if (!bsdf.sample(wo, test::hashed_float(3, i), test::hashed_pair(3, i), &bs)) return false;
            *d = bs.wi;
            return true;
          },
          [&](const Vec3f& wi) { return bsdf.pdf(wo, wi); }, n);
      EXPECT_GT(r.p_value, 1e-4) << "alpha1 " << layer.alpha1 << " wo.z " << cos_o << ": " << r.describe();
      EXPECT_NEAR(r.observed_total, r.expected_total, 4 * std::sqrt(double(n)) + 0.005 * n);
    }
  }
}

// The layer's directional albedo stays below 1 and near the Fresnel reflectance (it is
// a dielectric coat: a few per cent at normal incidence); weight = eval / pdf.
TEST(SkinSpecularLayer, EnergyAndWeights) {
  for (const SkinSpecular& layer : test_layers()) {
    for (float cos_o : {1.0f, 0.5f, 0.1f}) {
      const Vec3f wo{std::sqrt(1 - cos_o * cos_o), 0, cos_o};
      double sum = 0;
      const int n = 200000;
      for (int i = 0; i < n; ++i) {
        Vec3f wi;
        float pdf, w;
        if (!layer.sample(wo, test::hashed_float(5, i), test::hashed_pair(5, i), &wi, &pdf, &w)) continue;
        sum += w;
        if (i % 1000 == 0) {
          EXPECT_NEAR(w, layer.eval(wo, wi) / layer.pdf(wo, wi), 1e-4f * w);
        }
      }
      EXPECT_LT(sum / n, 1.0);
      if (cos_o == 1.0f) {
        EXPECT_NEAR(sum / n, fresnel_dielectric(1.0f, layer.eta), 0.01);
      }
    }
  }
}

}  // namespace
}  // namespace facefarm
