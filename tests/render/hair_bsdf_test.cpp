// The hair fibre BSDF (renderer/trace/hair_bsdf): energy conservation without absorption
// (white furnace), importance sampling against its own pdf (chi-square), and the
// agreement of sample / pdf / eval, plus the geometry of the R lobe.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/trace/hair_bsdf.h"
#include "tests/render/chi2_util.h"

namespace facefarm {
namespace {

struct Case {
  HairParameters params;
  float h;
  Vec3f wo;
};

// Random roughnesses in [0.1, 1], offsets, tilts and outgoing directions.
std::vector<Case> random_cases(int n, std::uint64_t key, Rgbf sigma_a) {
  std::vector<Case> cases;
  for (int i = 0; i < n; ++i) {
    const Point2f a = test::hashed_pair(key, 4 * i), b = test::hashed_pair(key, 4 * i + 1),
                  c = test::hashed_pair(key, 4 * i + 2);
    Case k;
    k.params.sigma_a = sigma_a;
    k.params.beta_m = 0.1f + 0.9f * a.x;
    k.params.beta_n = 0.1f + 0.9f * a.y;
    k.params.alpha = 0.035f * (2 * b.x - 1);
    k.h = 2 * b.y - 1;
    // wo away from the poles (|sin θo| < 0.98, where hair seen end-on is rare).
    k.wo = square_to_uniform_sphere(c);
    k.wo.x *= 0.98f;
    k.wo = normalize(k.wo);
    cases.push_back(k);
  }
  return cases;
}

// ∫ eval(wo, wi) dwi over the sphere by an MIS-free mixture of the BSDF's own sampling and
// uniform directions: unbiased as long as pdf() is the density of sample() (tested below).
double directional_albedo(const HairBsdf& bsdf, const Vec3f& wo, int n, std::uint64_t key) {
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const Point2f u = test::hashed_pair(key, i);
    const float uc = test::hashed_float(key, i);
    Vec3f wi;
    if (i % 2 == 0) {
      float pdf;
      Rgbf weight;
      if (!bsdf.sample(wo, uc, u, &wi, &pdf, &weight)) continue;
    } else {
      wi = square_to_uniform_sphere(u);
    }
    const double mix = 0.5 * bsdf.pdf(wo, wi) + 0.5 * uniform_sphere_pdf();
    sum += luminance(bsdf.eval(wo, wi)) / mix;
  }
  return sum / n;
}

// White furnace: with σa = 0 every lobe's attenuation sums to 1 and Mp, Np are normalised,
// so a fibre reflects all the light it meets, whatever the roughness. 25 random
// configurations, each to 1 %.
TEST(HairBsdf, WhiteFurnaceConservesEnergyWithoutAbsorption) {
  for (const Case& c : random_cases(25, 11, Rgbf(0.0f))) {
    const HairBsdf bsdf(c.params, c.h);
    Rgbf a[4];
    bsdf.attenuations(c.wo, a);
    EXPECT_NEAR(a[0].x + a[1].x + a[2].x + a[3].x, 1.0, 1e-4);
    const double albedo = directional_albedo(bsdf, c.wo, 100000, 17);
    EXPECT_NEAR(albedo, 1.0, 0.01) << "beta_m " << c.params.beta_m << " beta_n " << c.params.beta_n << " h " << c.h
                                   << " wo.x " << c.wo.x;
  }
}

// The same integral by uniform directions alone (independent of pdf()), for rough fibres
// where uniform sampling converges.
TEST(HairBsdf, WhiteFurnaceByUniformDirections) {
  for (const Case& c0 : random_cases(8, 23, Rgbf(0.0f))) {
    Case c = c0;
    c.params.beta_m = 0.5f + 0.5f * (c.params.beta_m - 0.1f) / 0.9f;
    c.params.beta_n = 0.5f + 0.5f * (c.params.beta_n - 0.1f) / 0.9f;
    const HairBsdf bsdf(c.params, c.h);
    double sum = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
      const Vec3f wi = square_to_uniform_sphere(test::hashed_pair(29, i));
      sum += luminance(bsdf.eval(c.wo, wi)) / uniform_sphere_pdf();
    }
    EXPECT_NEAR(sum / n, 1.0, 0.01) << "beta_m " << c.params.beta_m << " beta_n " << c.params.beta_n;
  }
}

// With melanin the fibre absorbs: energy strictly below 1, darker for more eumelanin.
TEST(HairBsdf, MelaninAbsorbs) {
  double previous = 1.0;
  for (float eu : {0.3f, 1.3f, 8.0f}) {
    HairParameters p;
    p.sigma_a = melanin_absorption(eu, 0.0f);
    const HairBsdf bsdf(p, 0.3f);
    const Vec3f wo = normalize(Vec3f{0.2f, 0.1f, 1.0f});
    const double albedo = directional_albedo(bsdf, wo, 100000, 31);
    EXPECT_LT(albedo, previous - 0.02) << "eumelanin " << eu;
    previous = albedo;
  }
  EXPECT_GT(previous, 0.03);  // black hair keeps its R lobe (Fresnel ~ 4-5 %)
}

TEST(HairBsdf, SamplingMatchesPdfChiSquare) {
  const std::uint64_t n = 200000;
  int k = 0;
  for (const Case& c : random_cases(6, 37, melanin_absorption(1.3f, 0.2f))) {
    HairParameters p = c.params;
    if (k % 3 == 0) p.sigma_a = Rgbf(0.0f);
    const HairBsdf bsdf(p, c.h);
    const auto r = test::chi2_sphere_test(
        [&](std::uint64_t i, Vec3f* d) {
          float pdf;
          Rgbf w;
          return bsdf.sample(c.wo, test::hashed_float(41 + k, i), test::hashed_pair(41 + k, i), d, &pdf, &w);
        },
        [&](const Vec3f& wi) { return bsdf.pdf(c.wo, wi); }, n);
    EXPECT_GT(r.p_value, 1e-4) << "beta_m " << p.beta_m << " beta_n " << p.beta_n << " h " << c.h << ": "
                               << r.describe();
    EXPECT_NEAR(r.expected_total, static_cast<double>(n), 0.01 * n);  // ∫ pdf = 1
    ++k;
  }
}

// sample() returns pdf() of its direction and weight eval / pdf.
TEST(HairBsdf, SamplePdfEvalAgree) {
  for (const Case& c : random_cases(20, 43, melanin_absorption(2.0f, 0.5f))) {
    const HairBsdf bsdf(c.params, c.h);
    for (int i = 0; i < 200; ++i) {
      Vec3f wi;
      float pdf;
      Rgbf w;
      if (!bsdf.sample(c.wo, test::hashed_float(47, i), test::hashed_pair(47, i), &wi, &pdf, &w)) continue;
      EXPECT_NEAR(length(wi), 1.0f, 1e-4f);
      EXPECT_NEAR(pdf, bsdf.pdf(c.wo, wi), 1e-4f * pdf);
      const Rgbf f = bsdf.eval(c.wo, wi);
      for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(w[ch], f[ch] / pdf, 1e-4f * (1 + w[ch]));
      EXPECT_TRUE(std::isfinite(w.x) && w.x >= 0);
    }
  }
}

// The R lobe of a smooth, opaque fibre is the mirror reflection of wo about the surface
// normal at the hit (both in the plane across the fibre) with θi = -θo: checks the
// frame and the sign of h together.
TEST(HairBsdf, SmoothReflectionMirrorsAboutTheHitNormal) {
  const Vec3f tangent{0, 0, 1};
  for (float g : {-1.0f, -0.4f, 0.0f, 0.5f, 1.2f}) {
    const Vec3f normal{std::cos(g), std::sin(g), 0};
    const Vec3f wo = normalize(Vec3f{1, 0, 0.3f});
    if (dot(wo, normal) <= 0.05f) continue;
    float h;
    const Frame f = hair_frame(tangent, normal, wo, &h);
    HairParameters p;
    p.sigma_a = Rgbf(1e4f);  // opaque: R only
    p.beta_m = p.beta_n = 0.1f;
    p.alpha = 0;
    const HairBsdf bsdf(p, h);
    // Expected: reflect wo about the normal's plane component, θ mirrored.
    const Vec3f expected = normalize(normal * (2 * dot(wo, normal)) - wo) * 1.0f;
    Vec3f mean{};
    for (int i = 0; i < 2000; ++i) {
      Vec3f wi;
      float pdf;
      Rgbf w;
      if (bsdf.sample(f.to_local(wo), test::hashed_float(53, i), test::hashed_pair(53, i), &wi, &pdf, &w))
        mean += f.to_world(wi);
    }
    mean = normalize(mean);
    // Mirror in the plane across the fibre, with the longitudinal component negated.
    const Vec3f mirrored{expected.x, expected.y, -wo.z};
    EXPECT_GT(dot(mean, normalize(mirrored)), 0.97f) << "gamma " << g << " h " << h;
  }
}

}  // namespace
}  // namespace facefarm
