#pragma once
// Least-squares fit of the paper's q̂ (eq. 2) to measured bone offsets. q̂ is linear
// in u, so for fixed (t_d, t_s) the best u is closed-form, u = Σ g y / Σ g² with
// g = q̂(t; t_d, t_s, 1); (t_d, t_s) are found on a grid (step 0.01) and refined by a
// shrinking pattern search. Per bone coordinate, or one (t_d, t_s) per Fig. 5 group
// (each coordinate keeping its own u), as the paper proposes to simplify the model.
#include <array>
#include <string>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/model/bones.h"
#include "anim/model/trajectory.h"

namespace facefarm::fit {

// Samples of one coordinate: normalised segment time t in [0, 1], offset y (face units).
struct CoordinateSamples {
  std::vector<double> t, y;
};

struct CoordinateFit {
  anim::TrajectoryParams p;  // t_d, t_s normalised; u face units
  double rmse = 0;           // face units
  double r2 = 0;             // 1 - SSE / Σ(y - ȳ)²
  double sse = 0, sst = 0;
  int samples = 0;
  // false: the coordinate barely moves (|u| below min_amplitude, or R² < 0.5), so its
  // t_d, t_s are not identifiable; the table gives it the emotion's default timing.
  bool moving = false;
};

struct FitOptions {
  double min_amplitude = 0.003;  // face units (0.2 mm on a 63 mm IPD)
  // Smallest movement time t_c = 1 - t_d - t_s: a face does not jump; on noisy tracks a
  // shorter t_c fits the noise with a step (seen on face-api tracks, docs/fitting.md).
  double min_movement = 0.1;
};

// Best (t_d, t_s, u) for one coordinate.
CoordinateFit fit_coordinate(const CoordinateSamples& s, const FitOptions& o = {});
// One (t_d, t_s) shared by several coordinates (each its own u): minimises the summed SSE.
std::vector<CoordinateFit> fit_shared_timing(const std::vector<CoordinateSamples>& coords, const FitOptions& o = {});

enum class FitScope { bone, group };

struct FitResult {
  FitScope scope = FitScope::bone;
  // [bone][coordinate] of the fit in `scope`, and always the per-bone fit for comparison.
  std::array<std::array<CoordinateFit, 3>, anim::kBoneCount> coord{};
  std::array<std::array<CoordinateFit, 3>, anim::kBoneCount> per_bone{};
  double rmse = 0, r2 = 0;                  // overall, of `coord`
  double rmse_per_bone = 0, r2_per_bone = 0;  // overall, of `per_bone`
  double default_t_d = 0, default_t_s = 0;  // medians over moving coordinates
};

// Samples of every bone coordinate in [t0, t1] of `time_s` (seconds), t normalised.
std::array<std::array<CoordinateSamples, 3>, anim::kBoneCount> segment_samples(
    const std::vector<double>& time_s, const std::vector<std::array<Vec3, anim::kBoneCount>>& offsets,
    double t0, double t1);

FitResult fit_emotion(const std::array<std::array<CoordinateSamples, 3>, anim::kBoneCount>& samples,
                      FitScope scope, const FitOptions& o = {});

}  // namespace facefarm::fit
