#pragma once
// The paper's motion trajectory (Kocoń & Emirsajłow 2011, eq. 1-2): one bone coordinate
// moves from 0 to u along a cubic Hermite ease, after an initial delay t_d and ending
// t_s before the end of the segment. Times are normalised segment time t in [0, 1].
//
// Reading of the paper (DESIGN.md §3): eq. 2 prints the middle case as "t_s > t > t_d"
// and the last as "1 > t >= t_s", i.e. as if t_s were the *instant* saturation starts.
// That is a misprint: the same equation normalises s by (1 - t_s - t_d), the text says
// t_d + t_c + t_s = 1, and it says a larger t_s makes a side "saturate faster". All three
// hold only if t_s is the *duration* of the saturated tail, so the movement runs over
// t_d < t < 1 - t_s (movement time t_c = 1 - t_d - t_s). We implement that reading.
#include <string>

#include "anim/core/input_error.h"

namespace facefarm::anim {

// One coordinate's trajectory parameters: t_d, t_s normalised segment time; u in face
// units (1 = inter-pupillary distance).
struct TrajectoryParams {
  double t_d = 0;
  double t_s = 0;
  double u = 0;
};

// p(s) = 3 s^2 - 2 s^3 on s in [0, 1] (clamped outside): p(0)=0, p(1)=1, p'(0)=p'(1)=0.
double hermite_p(double s);
// dp/ds = 6 s (1 - s), 0 outside (0, 1).
double hermite_p_derivative(double s);

// q̂(t; t_d, t_s, u) of eq. 2 with the misprint corrected:
//   0 for t <= t_d;  u p((t - t_d)/t_c) for t_d < t < 1 - t_s;  u for t >= 1 - t_s.
// t is clamped to [0, 1]. Preconditions: valid timing (see validate_trajectory).
double q_hat(double t, double t_d, double t_s, double u);
inline double q_hat(double t, const TrajectoryParams& p) { return q_hat(t, p.t_d, p.t_s, p.u); }
// dq̂/dt (per unit normalised time): u p'(s) / t_c inside the movement, 0 elsewhere.
double q_hat_derivative(double t, double t_d, double t_s, double u);

// Movement time t_c = 1 - t_d - t_s.
inline double movement_time(double t_d, double t_s) { return 1.0 - t_d - t_s; }
// Normalised time at which the coordinate reaches u (start of saturation): 1 - t_s.
inline double saturation_start(double t_s) { return 1.0 - t_s; }

// Throws InputError at `where` with field `field` (e.g. "joy.lip.corner.l.z") unless
// t_d, t_s, u are finite, t_d >= 0, t_s >= 0 and t_d + t_s < 1.
void validate_trajectory(const TrajectoryParams& p, const SourceLocation& where,
                         const std::string& field);

}  // namespace facefarm::anim
