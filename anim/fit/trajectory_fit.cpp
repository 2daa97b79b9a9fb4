#include "anim/fit/trajectory_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace facefarm::fit {

namespace {

// Σ g², Σ g y, Σ y² of one coordinate at one timing; SSE with the best u follows.
struct Moments {
  double gg = 0, gy = 0, yy = 0;
  double best_u() const { return gg > 0 ? gy / gg : 0; }
  double sse() const { return gg > 0 ? std::max(0.0, yy - gy * gy / gg) : yy; }
};

Moments moments(const CoordinateSamples& s, double t_d, double t_s) {
  Moments m;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const double g = anim::q_hat(s.t[i], t_d, t_s, 1.0);
    m.gg += g * g;
    m.gy += g * s.y[i];
    m.yy += s.y[i] * s.y[i];
  }
  return m;
}

double total_sse(const std::vector<CoordinateSamples>& coords, double t_d, double t_s) {
  double sse = 0;
  for (const auto& c : coords) sse += moments(c, t_d, t_s).sse();
  return sse;
}

bool feasible(double t_d, double t_s, const FitOptions& o) {
  return t_d >= 0 && t_s >= 0 && t_d + t_s <= 1 - o.min_movement;
}

// Grid search then a shrinking pattern search over (t_d, t_s) of the summed SSE.
std::pair<double, double> best_timing(const std::vector<CoordinateSamples>& coords, const FitOptions& o) {
  constexpr double kGrid = 0.01;
  double bd = 0, bs = 0, best = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::floor((1 - o.min_movement) / kGrid + 1e-9));
  for (int i = 0; i <= steps; ++i)
    for (int j = 0; i + j <= steps; ++j) {
      const double e = total_sse(coords, i * kGrid, j * kGrid);
      if (e < best) {
        best = e;
        bd = i * kGrid;
        bs = j * kGrid;
      }
    }
  // The diagonal moves keep t_c fixed: they slide the movement without reshaping it.
  constexpr int kDirs[6][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, -1}, {-1, 1}};
  for (double h = kGrid / 2; h > 1e-6; h /= 2) {
    for (bool improved = true; improved;) {
      improved = false;
      for (const auto& d : kDirs) {
        const double td = bd + d[0] * h, ts = bs + d[1] * h;
        if (!feasible(td, ts, o)) continue;
        const double e = total_sse(coords, td, ts);
        if (e < best - 1e-18) {
          best = e;
          bd = td;
          bs = ts;
          improved = true;
        }
      }
    }
  }
  return {bd, bs};
}

CoordinateFit finish(const CoordinateSamples& s, double t_d, double t_s, const FitOptions& o) {
  CoordinateFit f;
  const Moments m = moments(s, t_d, t_s);
  f.p = {t_d, t_s, m.best_u()};
  f.samples = static_cast<int>(s.t.size());
  f.sse = m.sse();
  double mean = 0;
  for (double y : s.y) mean += y;
  mean /= std::max<std::size_t>(1, s.y.size());
  for (double y : s.y) f.sst += (y - mean) * (y - mean);
  f.rmse = std::sqrt(f.sse / std::max(1, f.samples));
  f.r2 = f.sst > 0 ? 1 - f.sse / f.sst : (f.sse == 0 ? 1 : 0);
  f.moving = std::abs(f.p.u) >= o.min_amplitude && f.r2 >= 0.5;
  return f;
}

struct Totals {
  double sse = 0, sst = 0;
  int n = 0;
  void add(const CoordinateFit& f) {
    sse += f.sse;
    sst += f.sst;
    n += f.samples;
  }
  double rmse() const { return std::sqrt(sse / std::max(1, n)); }
  double r2() const { return sst > 0 ? 1 - sse / sst : 1; }
};

double median_of(std::vector<double> v, double fallback) {
  if (v.empty()) return fallback;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

CoordinateFit fit_coordinate(const CoordinateSamples& s, const FitOptions& o) {
  if (s.t.size() != s.y.size() || s.t.empty()) throw std::invalid_argument("fit_coordinate: no samples");
  const auto [t_d, t_s] = best_timing({s}, o);
  return finish(s, t_d, t_s, o);
}

std::vector<CoordinateFit> fit_shared_timing(const std::vector<CoordinateSamples>& coords, const FitOptions& o) {
  const auto [t_d, t_s] = best_timing(coords, o);
  std::vector<CoordinateFit> out;
  for (const auto& c : coords) out.push_back(finish(c, t_d, t_s, o));
  return out;
}

std::array<std::array<CoordinateSamples, 3>, anim::kBoneCount> segment_samples(
    const std::vector<double>& time_s, const std::vector<std::array<Vec3, anim::kBoneCount>>& offsets,
    double t0, double t1) {
  std::array<std::array<CoordinateSamples, 3>, anim::kBoneCount> out{};
  for (std::size_t f = 0; f < time_s.size(); ++f) {
    if (time_s[f] < t0 || time_s[f] > t1) continue;
    const double t = (time_s[f] - t0) / (t1 - t0);
    for (int b = 0; b < anim::kBoneCount; ++b)
      for (int k = 0; k < 3; ++k) {
        out[b][k].t.push_back(t);
        out[b][k].y.push_back(offsets[f][b][k]);
      }
  }
  return out;
}

FitResult fit_emotion(const std::array<std::array<CoordinateSamples, 3>, anim::kBoneCount>& samples,
                      FitScope scope, const FitOptions& o) {
  FitResult r;
  r.scope = scope;
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) r.per_bone[b][k] = fit_coordinate(samples[b][k], o);
  r.coord = r.per_bone;
  if (scope == FitScope::group) {
    for (int g = 0; g < anim::kGroupCount; ++g) {
      const std::vector<int> bones = anim::group_bones(g);
      std::vector<CoordinateSamples> coords;
      for (int b : bones)
        for (int k = 0; k < 3; ++k) coords.push_back(samples[b][k]);
      const std::vector<CoordinateFit> fits = fit_shared_timing(coords, o);
      for (std::size_t i = 0; i < bones.size(); ++i)
        for (int k = 0; k < 3; ++k) r.coord[bones[i]][k] = fits[i * 3 + k];
    }
  }
  Totals fit, bone;
  std::vector<double> t_d, t_s;
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      fit.add(r.coord[b][k]);
      bone.add(r.per_bone[b][k]);
      if (r.coord[b][k].moving) {
        t_d.push_back(r.coord[b][k].p.t_d);
        t_s.push_back(r.coord[b][k].p.t_s);
      }
    }
  r.rmse = fit.rmse();
  r.r2 = fit.r2();
  r.rmse_per_bone = bone.rmse();
  r.r2_per_bone = bone.r2();
  r.default_t_d = median_of(t_d, 0.1);
  r.default_t_s = median_of(t_s, 0.15);
  return r;
}

}  // namespace facefarm::fit
