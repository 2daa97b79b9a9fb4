#include "anim/model/trajectory.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace facefarm::anim {

double hermite_p(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

double hermite_p_derivative(double s) {
  if (s <= 0.0 || s >= 1.0) return 0.0;
  return 6.0 * s * (1.0 - s);
}

double q_hat(double t, double t_d, double t_s, double u) {
  t = std::clamp(t, 0.0, 1.0);
  // The three cases of eq. 2; the knots belong to the constant pieces, where the
  // Hermite ease already equals them (p(0) = 0, p(1) = 1), so q̂ is continuous.
  if (t <= t_d) return 0.0;
  if (t >= 1.0 - t_s) return u;
  return u * hermite_p((t - t_d) / movement_time(t_d, t_s));
}

double q_hat_derivative(double t, double t_d, double t_s, double u) {
  if (t <= t_d || t >= 1.0 - t_s || t < 0.0 || t > 1.0) return 0.0;
  const double t_c = movement_time(t_d, t_s);
  return u * hermite_p_derivative((t - t_d) / t_c) / t_c;
}

void validate_trajectory(const TrajectoryParams& p, const SourceLocation& where,
                         const std::string& field) {
  if (!std::isfinite(p.t_d) || !std::isfinite(p.t_s) || !std::isfinite(p.u))
    throw InputError(where, field,
                     fmt::format("t_d, t_s and u must be finite numbers, got t_d = {}, t_s = {}, u = {}",
                                 p.t_d, p.t_s, p.u));
  if (p.t_d < 0)
    throw InputError(where, field,
                     fmt::format("t_d (initial delay, normalised time) must be >= 0, got {}", p.t_d));
  if (p.t_s < 0)
    throw InputError(where, field,
                     fmt::format("t_s (saturation duration, normalised time) must be >= 0, got {}", p.t_s));
  if (p.t_d + p.t_s >= 1.0)
    throw InputError(where, field,
                     fmt::format("t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > 0), "
                                 "got t_d = {} and t_s = {}", p.t_d, p.t_s));
}

}  // namespace facefarm::anim
