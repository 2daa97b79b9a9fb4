// Sampler tests: Owen-scrambled Sobol keeps the (0, m, 2)-net property of the first 2^m
// points in every pixel and dimension pair; values are pure functions of their inputs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <vector>

#include "renderer/trace/sampler.h"

namespace facefarm {
namespace {

// The first two Sobol dimensions, unscrambled, at known indices.
TEST(Sampler, SobolFirstPoints) {
  const float k = 1.0f / 4294967296.0f;
  EXPECT_EQ(sobol_dim0(0), 0u);
  EXPECT_EQ(sobol_dim1(0), 0u);
  EXPECT_FLOAT_EQ(sobol_dim0(1) * k, 0.5f);
  EXPECT_FLOAT_EQ(sobol_dim1(1) * k, 0.5f);
  EXPECT_FLOAT_EQ(sobol_dim0(2) * k, 0.25f);
  EXPECT_FLOAT_EQ(sobol_dim1(2) * k, 0.75f);
  EXPECT_FLOAT_EQ(sobol_dim0(3) * k, 0.75f);
  EXPECT_FLOAT_EQ(sobol_dim1(3) * k, 0.25f);
}

// Sobol dimension 1 against its definition: the XOR of the direction numbers
// v_k = v_{k-1} ^ (v_{k-1} >> 1), v_0 = 1/2 (32-bit fractions), of the index's set bits,
// over every 16-bit index and spread-out 32-bit ones.
TEST(Sampler, SobolDimension1MatchesItsDirectionNumbers) {
  auto definition = [](std::uint32_t index) {
    std::uint32_t result = 0, v = 0x80000000u;
    for (; index; index >>= 1, v ^= v >> 1)
      if (index & 1) result ^= v;
    return result;
  };
  for (std::uint32_t i = 0; i < 65536; ++i) ASSERT_EQ(sobol_dim1(i), definition(i)) << i;
  std::uint32_t x = 12345;
  for (int i = 0; i < 100000; ++i) {
    x = x * 1664525u + 1013904223u;
    ASSERT_EQ(sobol_dim1(x), definition(x)) << x;
  }
}

// For spp = 2^m, the spp points of one pixel's 2D dimension form a (0, m, 2)-net: every
// elementary box of area 1/spp (2^a × 2^(m−a) grid, a = 0..m) holds exactly one point.
// 1D dimensions are stratified in spp equal intervals.
TEST(Sampler, ScrambledPointsAreNetsInEveryPixelAndDimension) {
  for (int m : {2, 4, 6}) {
    const int spp = 1 << m;
    for (int pixel = 0; pixel < 5; ++pixel) {
      for (int dim = 0; dim < 12; dim += 3) {
        std::vector<Point2f> pts;
        std::vector<float> ones;
        for (int s = 0; s < spp; ++s) {
          PixelSampler sampler(42, 7, pixel * 13, pixel, s);
          sampler.set_dimension(dim);
          pts.push_back(sampler.get_2d());
          ones.push_back(sampler.get_1d());
        }
        for (int a = 0; a <= m; ++a) {
          const int nx = 1 << a, ny = 1 << (m - a);
          std::set<int> cells;
          for (const Point2f& p : pts) {
            ASSERT_GE(p.x, 0.0f);
            ASSERT_LT(p.x, 1.0f);
            ASSERT_GE(p.y, 0.0f);
            ASSERT_LT(p.y, 1.0f);
            cells.insert(static_cast<int>(p.x * nx) * ny + static_cast<int>(p.y * ny));
          }
          EXPECT_EQ(static_cast<int>(cells.size()), spp) << "m=" << m << " a=" << a << " dim=" << dim;
        }
        std::set<int> strata;
        for (float v : ones) strata.insert(static_cast<int>(v * spp));
        EXPECT_EQ(static_cast<int>(strata.size()), spp);
      }
    }
  }
}

// Pure function of (seed, frame, pixel, sample, dimension): repeated construction gives
// the same numbers; changing any one input changes them.
TEST(Sampler, PureFunctionOfItsInputs) {
  auto first = [](std::uint64_t seed, int frame, int x, int y, int s) {
    PixelSampler p(seed, frame, x, y, s);
    p.set_dimension(4);
    const Point2f a = p.get_2d();
    return std::pair<float, float>{a.x, a.y};
  };
  const auto base = first(1, 2, 3, 4, 5);
  EXPECT_EQ(base, first(1, 2, 3, 4, 5));
  EXPECT_NE(base, first(2, 2, 3, 4, 5));
  EXPECT_NE(base, first(1, 3, 3, 4, 5));
  EXPECT_NE(base, first(1, 2, 4, 4, 5));
  EXPECT_NE(base, first(1, 2, 3, 5, 5));
  EXPECT_NE(base, first(1, 2, 3, 4, 6));
}

// A penumbra-like 2D integrand coupling two padded dimension pairs (the filter's x and a
// light sample's x): a slanted shadow edge f = [u_b < 0.2 + 0.4 u_a], exact mean 0.4.
// Padded dimensions are stratified separately and paired by the index shuffle, so the
// coupled part converges at least at the Monte Carlo rate: squared error over pixels
// must fall at least like 1/spp.
double coupled_step_mse(int spp, int light_dimension, int pixels) {
  double se = 0;
  for (int p = 0; p < pixels; ++p) {
    int lit = 0;
    for (int s = 0; s < spp; ++s) {
      PixelSampler sampler(7, 3, p % 37, p / 37, s);
      const float a = sampler.get_2d().x;
      sampler.set_dimension(light_dimension);
      const float b = sampler.get_2d().x;
      lit += b < 0.2f + 0.4f * a;
    }
    const double e = static_cast<double>(lit) / spp - 0.4;
    se += e * e;
  }
  return se / pixels;
}

TEST(Sampler, CoupledDimensionsConvergeAtLeastLikeOneOverSpp) {
  for (int light_dimension : {2, 6, 11}) {
    const double mse64 = coupled_step_mse(64, light_dimension, 400);
    const double mse4096 = coupled_step_mse(4096, light_dimension, 400);
    // spp grows 64×; allow the estimate's noise (±10 % at 400 pixels).
    EXPECT_GT(mse64 / mse4096, 64.0 / 1.3)
        << "light dimension " << light_dimension << ": mse64=" << mse64 << " mse4096=" << mse4096;
  }
}

// Every pair of dimensions is uncorrelated within a pixel: which half of [0, 1) a sample
// falls in must agree between two dimensions in about half of a pixel's samples, and
// never in all or none of them (probability 2^-63 per pair at 64 spp for independent
// dimensions); the per-pixel correlation coefficient has the spread of independence.
TEST(Sampler, EveryDimensionPairIsUncorrelatedOverPixels) {
  constexpr int kSpp = 64, kPixels = 300, kDims = 16;
  int degenerate = 0, pairs = 0;
  double r_sum = 0, r2_sum = 0;
  for (int p = 0; p < kPixels; ++p) {
    std::vector<std::array<float, kDims>> v(kSpp);
    for (int s = 0; s < kSpp; ++s) {
      PixelSampler sampler(11, 0, p, 2 * p + 1, s);
      for (int d = 0; d < kDims; d += 2) {
        const Point2f q = sampler.get_2d();
        v[s][d] = q.x;
        v[s][d + 1] = q.y;
      }
    }
    for (int d1 = 0; d1 < kDims; ++d1) {
      for (int d2 = d1 + 1; d2 < kDims; ++d2) {
        if (d1 % 2 == 0 && d2 == d1 + 1) continue;  // one Sobol pair: a (0, m, 2)-net, tested above
        int agree = 0;
        double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
        for (int s = 0; s < kSpp; ++s) {
          const double a = v[s][d1], b = v[s][d2];
          agree += (a < 0.5) == (b < 0.5);
          sa += a; sb += b; sab += a * b; saa += a * a; sbb += b * b;
        }
        degenerate += agree == 0 || agree == kSpp;
        const double cov = sab / kSpp - sa * sb / (kSpp * kSpp);
        const double r = cov / std::sqrt((saa / kSpp - sa * sa / (kSpp * kSpp)) * (sbb / kSpp - sb * sb / (kSpp * kSpp)));
        r_sum += r;
        r2_sum += r * r;
        ++pairs;
      }
    }
  }
  EXPECT_EQ(degenerate, 0) << "of " << pairs << " pixel-dimension pairs";
  // Correlation over pixels averages out: |mean r| within 4 standard errors of 0.
  EXPECT_LT(std::abs(r_sum / pairs), 4 * std::sqrt(r2_sum / pairs / pairs));
  // Spread of r: E[r²] = 1/(n − 1) for a uniformly random pairing of two stratified
  // dimensions; a nested uniform (Owen) pairing keeps the finest strata matched and has
  // E[r²] ≈ 1.55/(n − 1) (measured with an ideal per-node scramble, 4000 pixels). The old
  // permutation had 2.2/(n − 1).
  EXPECT_LT(r2_sum / pairs, 1.7 / (kSpp - 1));
}

// Prefix stratification (adaptive sampling stops a pixel early): the first 2^k samples of
// a 1024-spp pixel form a (0, k, 2)-net in every dimension pair, and estimate a 2D step
// function as well as a 2^k-spp run does (the old sampler, whose permutation spanned the
// pixel's spp: RMSE 0.033 for the first 128 of 1024 against 0.010 for a 128-spp run).
TEST(Sampler, EveryPowerOfTwoPrefixIsANet) {
  constexpr int kMax = 1024;
  for (int pixel = 0; pixel < 4; ++pixel) {
    for (int dim = 0; dim < 12; dim += 4) {
      std::vector<Point2f> pts;
      for (int s = 0; s < kMax; ++s) {
        PixelSampler sampler(5, 1, pixel, 3 * pixel, s);
        sampler.set_dimension(dim);
        pts.push_back(sampler.get_2d());
      }
      for (int m = 1; m <= 10; ++m) {
        const int n = 1 << m;
        for (int a = 0; a <= m; ++a) {
          std::set<int> cells;
          for (int s = 0; s < n; ++s)
            cells.insert(static_cast<int>(pts[s].x * (1 << a)) * (1 << (m - a)) + static_cast<int>(pts[s].y * (1 << (m - a))));
          ASSERT_EQ(static_cast<int>(cells.size()), n) << "prefix " << n << " a=" << a << " dim=" << dim;
        }
      }
    }
  }
}

TEST(Sampler, PrefixEstimatesAsWellAsAShortRun) {
  // f = [x + y < 0.9] on one 2D dimension, exact mean 0.405. A (0, 7, 2)-net of 128
  // points has RMSE ≈ 0.010 here (measured with the 128-spp domain of the old sampler);
  // uniform random points sqrt(0.405 · 0.595 / 128) = 0.043. The sampler has no spp
  // domain any more: the first 128 samples are the same whatever the pixel's spp.
  double se = 0;
  for (int p = 0; p < 400; ++p) {
    int in = 0;
    for (int s = 0; s < 128; ++s) {
      PixelSampler sampler(9, 0, p, 0, s);
      sampler.set_dimension(4);
      const Point2f q = sampler.get_2d();
      in += q.x + q.y < 0.9f;
    }
    const double e = static_cast<double>(in) / 128 - 0.405;
    se += e * e;
  }
  EXPECT_LT(std::sqrt(se / 400), 0.013);
}

}  // namespace
}  // namespace facefarm
