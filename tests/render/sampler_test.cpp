// Sampler tests: Owen-scrambled Sobol keeps the (0, m, 2)-net property of the first 2^m
// points in every pixel and dimension pair; values are pure functions of their inputs.
#include <gtest/gtest.h>

#include <set>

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
          PixelSampler sampler(42, 7, pixel * 13, pixel, s, spp);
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
    PixelSampler p(seed, frame, x, y, s, 16);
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

// permutation_element is a permutation of [0, n) for any n, not only powers of two.
TEST(Sampler, PermutationIsBijective) {
  for (std::uint32_t n : {1u, 2u, 3u, 7u, 16u, 100u, 1000u}) {
    for (std::uint32_t seed : {0u, 1u, 0xdeadbeefu}) {
      std::set<std::uint32_t> seen;
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t v = permutation_element(i, n, seed);
        ASSERT_LT(v, n);
        seen.insert(v);
      }
      EXPECT_EQ(seen.size(), n);
    }
  }
}

}  // namespace
}  // namespace facefarm
