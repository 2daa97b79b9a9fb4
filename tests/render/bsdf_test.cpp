// BSDF tests: chi-square of each BSDF's sampling against its pdf, energy conservation
// (directional albedo ≤ 1), reciprocity, and sample weight = eval / pdf.
#include <gtest/gtest.h>

#include "chi2_util.h"
#include "renderer/trace/bsdfs.h"

namespace facefarm {
namespace {

struct NamedBsdf {
  std::string name;
  Bsdf bsdf;
};

std::vector<NamedBsdf> test_bsdfs() {
  std::vector<NamedBsdf> v;
  Bsdf lambert;
  lambert.type = BsdfType::Diffuse;
  lambert.albedo = Rgbf(0.7f);
  v.push_back({"lambert", lambert});
  for (float alpha : {0.1f, 0.5f}) {
    Bsdf c;
    c.type = BsdfType::Conductor;
    c.ggx.alpha = alpha;
    v.push_back({"conductor a=" + std::to_string(alpha), c});
    Bsdf d;
    d.type = BsdfType::Dielectric;
    d.ggx.alpha = alpha;
    d.eta = 1.5f;
    v.push_back({"dielectric a=" + std::to_string(alpha), d});
  }
  return v;
}

Vec3f direction_at(float cos_theta, float phi) {
  const float s = safe_sqrt(1 - cos_theta * cos_theta);
  return {s * std::cos(phi), s * std::sin(phi), cos_theta};
}

// Incident directions: near-normal, oblique, grazing; from inside too for the dielectric.
std::vector<Vec3f> outgoing_directions(const Bsdf& b) {
  std::vector<Vec3f> wos = {direction_at(0.95f, 0.3f), direction_at(0.5f, 1.7f), direction_at(0.15f, 4.0f)};
  if (b.type == BsdfType::Dielectric) {
    wos.push_back(direction_at(-0.9f, 2.2f));
    wos.push_back(direction_at(-0.6f, 5.0f));  // beyond the critical angle for part of the lobe
  }
  return wos;
}

TEST(Bsdf, SamplingMatchesPdfChiSquare) {
  const std::uint64_t n = 400000;
  for (const auto& [name, bsdf] : test_bsdfs()) {
    for (const Vec3f& wo : outgoing_directions(bsdf)) {
      const auto r = test::chi2_sphere_test(
          [&](std::uint64_t i, Vec3f* d) {
            BsdfSample s;
            if (!bsdf.sample(wo, test::hashed_float(7, i), test::hashed_pair(7, i), &s)) return false;
            *d = s.wi;
            return true;
          },
          [&](const Vec3f& wi) { return bsdf.pdf(wo, wi); }, n);
      EXPECT_GT(r.p_value, 1e-4) << name << " wo.z=" << wo.z << ": " << r.describe();
      // What sample() cannot produce, pdf() must not claim: totals agree within 4σ
      // (binomial) plus the integration error of the midpoint rule (0.5 %).
      EXPECT_NEAR(r.observed_total, r.expected_total, 4 * std::sqrt(double(n)) + 0.005 * n)
          << name << " wo.z=" << wo.z;
    }
  }
}

// ∫ f·|cos| dwi ≤ 1 (no energy gain), estimated as the mean sample weight with its σ.
// For transmission the weight is multiplied back by η² (the radiance scaling is not a
// loss of energy). Lambert of albedo a gives exactly a; a smooth-ish dielectric
// (α = 0.05) at normal incidence keeps ≥ 97 % (single-scattering GGX loses little).
TEST(Bsdf, EnergyConservation) {
  const std::uint64_t n = 200000;
  for (const auto& [name, bsdf] : test_bsdfs()) {
    for (const Vec3f& wo : outgoing_directions(bsdf)) {
      double sum = 0, sum2 = 0;
      for (std::uint64_t i = 0; i < n; ++i) {
        BsdfSample s;
        if (!bsdf.sample(wo, test::hashed_float(11, i), test::hashed_pair(11, i), &s)) continue;
        const double w = luminance(s.weight) * (s.transmission ? s.eta * s.eta : 1.0f);
        sum += w;
        sum2 += w * w;
      }
      const double mean = sum / n, sigma = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
      EXPECT_LE(mean, 1.0 + 4 * sigma) << name << " wo.z=" << wo.z;
      if (bsdf.type == BsdfType::Diffuse) {
        EXPECT_NEAR(mean, 0.7, 1e-5) << name;
      }
    }
  }
  Bsdf glass;
  glass.type = BsdfType::Dielectric;
  glass.ggx.alpha = 0.05f;
  double sum = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    BsdfSample s;
    if (glass.sample({0, 0, 1}, test::hashed_float(13, i), test::hashed_pair(13, i), &s))
      sum += luminance(s.weight) * (s.transmission ? s.eta * s.eta : 1.0f);
  }
  EXPECT_GT(sum / n, 0.97);
  EXPECT_LT(sum / n, 1.0 + 1e-3);
}

// Reciprocity: f(wo, wi) = f(wi, wo) for the reflectors; for refraction with radiance
// scaling f(wo, wi)/η_o² = f(wi, wo)/η_i² (Veach's generalised reciprocity), η of the
// side each direction lies on. Tolerance: 0.1 % relative, plus 1e-5 absolute for the
// tiny values (f ≤ 1e-4 against lobe peaks of 1–30) where the float half-vector of
// refraction, wi·η + wo, loses digits to cancellation.
TEST(Bsdf, Reciprocity) {
  for (const auto& [name, bsdf] : test_bsdfs()) {
    int checked = 0;
    for (std::uint64_t i = 0; i < 2000; ++i) {
      const Vec3f wo = square_to_uniform_sphere(test::hashed_pair(17, i));
      const Vec3f wi = square_to_uniform_sphere(test::hashed_pair(19, i));
      auto side_eta = [&](const Vec3f& w) { return bsdf.type == BsdfType::Dielectric && w.z < 0 ? bsdf.eta : 1.0f; };
      const double f_oi = luminance(bsdf.eval(wo, wi)) / std::fabs(wi.z) / sqr(side_eta(wo));
      const double f_io = luminance(bsdf.eval(wi, wo)) / std::fabs(wo.z) / sqr(side_eta(wi));
      if (!(f_oi > 1e-6 || f_io > 1e-6)) continue;
      ++checked;
      EXPECT_NEAR(f_oi, f_io, 1e-3 * std::max(f_oi, f_io) + 1e-5) << name << " i=" << i;
    }
    EXPECT_GT(checked, 100) << name;
  }
}

// The sampled weight is eval/pdf of the sampled direction, and pdf > 0 there.
TEST(Bsdf, SampleWeightIsEvalOverPdf) {
  for (const auto& [name, bsdf] : test_bsdfs()) {
    for (const Vec3f& wo : outgoing_directions(bsdf)) {
      for (std::uint64_t i = 0; i < 500; ++i) {
        BsdfSample s;
        if (!bsdf.sample(wo, test::hashed_float(23, i), test::hashed_pair(23, i), &s)) continue;
        const float pdf = bsdf.pdf(wo, s.wi);
        ASSERT_GT(pdf, 0) << name;
        EXPECT_NEAR(s.pdf, pdf, 1e-3f * pdf) << name;
        const Rgbf expect = bsdf.eval(wo, s.wi) / pdf;
        EXPECT_NEAR(s.weight.y, expect.y, 1e-3f * std::max(1.0f, expect.y)) << name;
      }
    }
  }
}

// Fresnel: normal incidence on glass (1.5) reflects ((1.5−1)/(1.5+1))² = 0.04; beyond
// the critical angle (sin θ > 1/1.5 from inside) everything reflects; a conductor with
// k = 0 is a dielectric.
TEST(Bsdf, FresnelClosedForms) {
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(fresnel_dielectric(-1.0f, 1.5f), 0.04f, 1e-6f);
  EXPECT_EQ(fresnel_dielectric(-0.5f, 1.5f), 1.0f);
  for (float c : {0.2f, 0.6f, 1.0f}) EXPECT_NEAR(fresnel_conductor(c, 1.5f, 0.0f), fresnel_dielectric(c, 1.5f), 1e-5f);
}

}  // namespace
}  // namespace facefarm
