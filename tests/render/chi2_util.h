#pragma once
// Chi-square goodness-of-fit of a direction sampler against its claimed density (the
// test pbrt and Mitsuba apply to every BSDF and light): directions are binned on the
// sphere in equal-solid-angle cells (uniform in cos θ and φ), expected counts come from
// integrating pdf() over each cell, cells expecting < 5 are pooled, and the statistic's
// p-value (Wilson-Hilferty approximation of the χ² tail) must not be below 1e-4.
#include <cmath>
#include <cstdint>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/rng.h"
#include "renderer/core/sampling.h"

namespace facefarm::test {

struct Chi2Result {
  double statistic = 0, p_value = 1;
  int dof = 0;
  double expected_total = 0;  // N · ∫ pdf (≤ N; less where sample() can fail)
  double observed_total = 0;
  double pooled_observed = 0, pooled_expected = 0;
  std::string describe() const {
    return "chi2 " + std::to_string(statistic) + " dof " + std::to_string(dof) + " p " + std::to_string(p_value) +
           " observed " + std::to_string(observed_total) + " expected " + std::to_string(expected_total) +
           " pooled " + std::to_string(pooled_observed) + "/" + std::to_string(pooled_expected);
  }
};

// Independent uniform pairs (not low-discrepancy: χ² assumes independent samples).
inline Point2f hashed_pair(std::uint64_t key, std::uint64_t i) {
  const std::uint64_t h = hash_values(key, i);
  return {u32_to_unit_float(static_cast<std::uint32_t>(h)), u32_to_unit_float(static_cast<std::uint32_t>(h >> 32))};
}
inline float hashed_float(std::uint64_t key, std::uint64_t i) { return hashed_pair(key ^ 0x5bd1e995u, i).x; }

// sample(i, &dir) draws the i-th direction (false = no sample); pdf(dir) its density.
inline Chi2Result chi2_sphere_test(const std::function<bool(std::uint64_t, Vec3f*)>& sample,
                                   const std::function<double(const Vec3f&)>& pdf, std::uint64_t n,
                                   int n_cos = 32, int n_phi = 64, int sub = 4) {
  const int bins = n_cos * n_phi;
  std::vector<double> observed(bins, 0.0), expected(bins, 0.0);
  auto bin_of = [&](const Vec3f& d) {
    const int ic = std::clamp(static_cast<int>((d.z + 1.0f) * 0.5f * n_cos), 0, n_cos - 1);
    float phi = std::atan2(d.y, d.x);
    if (phi < 0) phi += 2 * kPi;
    const int ip = std::clamp(static_cast<int>(phi / (2 * kPi) * n_phi), 0, n_phi - 1);
    return ic * n_phi + ip;
  };
  Chi2Result r;
  for (std::uint64_t i = 0; i < n; ++i) {
    Vec3f d;
    if (sample(i, &d)) {
      observed[bin_of(d)] += 1;
      r.observed_total += 1;
    }
  }
  // Each cell's probability: adaptive midpoint rule in (cos θ, φ) — a sub × sub grid,
  // split 2 × 2 where the density is not constant over it (silhouettes of lights, texel
  // edges of maps, lobe peaks), down to 4 levels. Cos θ and φ are uniform in solid angle.
  auto pdf_at = [&](double z, double phi) {
    const double rr = std::sqrt(std::max(0.0, 1 - z * z));
    return pdf(Vec3f{static_cast<float>(rr * std::cos(phi)), static_cast<float>(rr * std::sin(phi)),
                     static_cast<float>(z)});
  };
  std::function<double(double, double, double, double, int)> integrate =
      [&](double z0, double z1, double p0, double p1, int depth) -> double {
    double sum = 0, lo = INFINITY, hi = -INFINITY;
    for (int a = 0; a < sub; ++a)
      for (int b = 0; b < sub; ++b) {
        const double v = pdf_at(z0 + (z1 - z0) * (a + 0.5) / sub, p0 + (p1 - p0) * (b + 0.5) / sub);
        sum += v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    const double area = (z1 - z0) * (p1 - p0);
    // Refine only at discontinuities (a zero next to a non-zero value, or a jump by more
    // than 1.5×); smooth variation is integrated well by the midpoint rule.
    if (depth == 0 || !(hi > 1.5 * lo || (lo == 0 && hi > 0))) return sum / (sub * sub) * area;
    const double zm = 0.5 * (z0 + z1), pm = 0.5 * (p0 + p1);
    return integrate(z0, zm, p0, pm, depth - 1) + integrate(zm, z1, p0, pm, depth - 1) +
           integrate(z0, zm, pm, p1, depth - 1) + integrate(zm, z1, pm, p1, depth - 1);
  };
  auto cell_bounds = [&](int ic, int ip, double* z0, double* z1, double* p0, double* p1) {
    *z0 = -1 + 2.0 * ic / n_cos, *z1 = -1 + 2.0 * (ic + 1) / n_cos;
    *p0 = 2 * M_PI * ip / n_phi, *p1 = 2 * M_PI * (ip + 1) / n_phi;
  };
  for (int ic = 0; ic < n_cos; ++ic)
    for (int ip = 0; ip < n_phi; ++ip) {
      double z0, z1, p0, p1;
      cell_bounds(ic, ip, &z0, &z1, &p0, &p1);
      expected[ic * n_phi + ip] = integrate(z0, z1, p0, p1, 4) * static_cast<double>(n);
    }
  // A cell whose grid missed a sliver of support (all zeros) next to a covered cell is
  // integrated again on a dense 64 × 64 grid.
  const std::vector<double> coarse = expected;
  for (int ic = 0; ic < n_cos; ++ic)
    for (int ip = 0; ip < n_phi; ++ip) {
      if (coarse[ic * n_phi + ip] > 0) continue;
      bool neighbour = false;
      for (int dc = -1; dc <= 1; ++dc)
        for (int dp = -1; dp <= 1; ++dp) {
          const int jc = ic + dc, jp = (ip + dp + n_phi) % n_phi;
          if (jc >= 0 && jc < n_cos && coarse[jc * n_phi + jp] > 0) neighbour = true;
        }
      if (!neighbour) continue;
      double z0, z1, p0, p1, sum = 0;
      cell_bounds(ic, ip, &z0, &z1, &p0, &p1);
      for (int a = 0; a < 64; ++a)
        for (int b = 0; b < 64; ++b) sum += pdf_at(z0 + (z1 - z0) * (a + 0.5) / 64, p0 + (p1 - p0) * (b + 0.5) / 64);
      expected[ic * n_phi + ip] = sum / 4096 * (z1 - z0) * (p1 - p0) * static_cast<double>(n);
    }
  r.expected_total = std::accumulate(expected.begin(), expected.end(), 0.0);
  // Pool the cells expecting fewer than 5 samples into one.
  double pooled_o = 0, pooled_e = 0;
  for (int i = 0; i < bins; ++i) {
    if (expected[i] < 5) {
      pooled_o += observed[i];
      pooled_e += expected[i];
      continue;
    }
    r.statistic += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++r.dof;
  }
  r.pooled_observed = pooled_o;
  r.pooled_expected = pooled_e;
  if (pooled_e >= 5) {
    r.statistic += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
    ++r.dof;
  } else if (pooled_o > 10 + 5 * pooled_e) {
    // Many samples where the density claims (almost) none: a clear mismatch.
    r.statistic += 1e9;
  }
  r.dof = std::max(1, r.dof - 1);
  const double k = r.dof;
  const double z = (std::cbrt(r.statistic / k) - (1 - 2 / (9 * k))) / std::sqrt(2 / (9 * k));
  r.p_value = 0.5 * std::erfc(z / std::sqrt(2.0));
  return r;
}

}  // namespace facefarm::test
