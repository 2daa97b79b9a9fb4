// q̂ of eq. 2 (misprint-corrected: motion over t_d < t < 1 - t_s): values at and around
// the knots, continuity of value and slope, monotonicity, limits, and the validator.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "anim/model/trajectory.h"

namespace facefarm::anim {
namespace {

TEST(Trajectory, HermiteBasis) {
  EXPECT_DOUBLE_EQ(hermite_p(0.0), 0.0);
  EXPECT_DOUBLE_EQ(hermite_p(1.0), 1.0);
  EXPECT_DOUBLE_EQ(hermite_p(0.5), 0.5);
  EXPECT_DOUBLE_EQ(hermite_p(0.25), 3 * 0.0625 - 2 * 0.015625);  // 0.15625
  EXPECT_DOUBLE_EQ(hermite_p_derivative(0.5), 1.5);                // 6 s (1 - s)
  EXPECT_DOUBLE_EQ(hermite_p_derivative(0.0), 0.0);
  EXPECT_DOUBLE_EQ(hermite_p_derivative(1.0), 0.0);
}

TEST(Trajectory, ValuesAtKnotsAndMidpoint) {
  const double t_d = 0.2, t_s = 0.3, u = 0.12;  // motion over (0.2, 0.7), t_c = 0.5
  EXPECT_EQ(q_hat(0.0, t_d, t_s, u), 0.0);
  EXPECT_EQ(q_hat(0.1, t_d, t_s, u), 0.0);
  EXPECT_EQ(q_hat(t_d, t_d, t_s, u), 0.0);              // q̂(t_d) = 0
  EXPECT_DOUBLE_EQ(q_hat(1 - t_s, t_d, t_s, u), u);     // q̂(1 - t_s) = u
  EXPECT_DOUBLE_EQ(q_hat(0.45, t_d, t_s, u), u / 2);    // midpoint of the movement
  EXPECT_DOUBLE_EQ(q_hat(0.325, t_d, t_s, u), u * 0.15625);  // s = 1/4
  EXPECT_DOUBLE_EQ(q_hat(0.9, t_d, t_s, u), u);
  EXPECT_DOUBLE_EQ(q_hat(1.0, t_d, t_s, u), u);
  // The paper's printed condition "t_s > t > t_d" would saturate at t = t_s = 0.3,
  // where our reading is still moving: p((0.3 - 0.2) / 0.5) = p(0.2) = 0.104.
  EXPECT_NEAR(q_hat(0.3, t_d, t_s, u), u * 0.104, 1e-15);
}

TEST(Trajectory, ContinuousValueAndSlopeAtBothKnots) {
  const double t_d = 0.15, t_s = 0.25, u = -0.2;
  const double h = 1e-7;
  for (double knot : {t_d, 1 - t_s}) {
    // Value: both one-sided limits equal the value at the knot.
    EXPECT_NEAR(q_hat(knot - h, t_d, t_s, u), q_hat(knot, t_d, t_s, u), 1e-12) << knot;
    EXPECT_NEAR(q_hat(knot + h, t_d, t_s, u), q_hat(knot, t_d, t_s, u), 1e-12) << knot;
    // First derivative by one-sided finite differences: both sides -> 0 (the constant
    // pieces have slope 0 and p'(0) = p'(1) = 0), error O(h).
    const double left = (q_hat(knot, t_d, t_s, u) - q_hat(knot - h, t_d, t_s, u)) / h;
    const double right = (q_hat(knot + h, t_d, t_s, u) - q_hat(knot, t_d, t_s, u)) / h;
    EXPECT_NEAR(left, 0.0, 1e-5) << knot;
    EXPECT_NEAR(right, 0.0, 1e-5) << knot;
    EXPECT_NEAR(left, right, 1e-5) << knot;
  }
  // Analytic derivative agrees with central differences inside the movement, and
  // peaks at the midpoint with 1.5 u / t_c.
  const double t_c = 1 - t_d - t_s;
  for (double t = t_d + 0.01; t < 1 - t_s - 0.01; t += 0.01) {
    const double fd = (q_hat(t + 1e-6, t_d, t_s, u) - q_hat(t - 1e-6, t_d, t_s, u)) / 2e-6;
    EXPECT_NEAR(q_hat_derivative(t, t_d, t_s, u), fd, 1e-6) << t;
  }
  EXPECT_DOUBLE_EQ(q_hat_derivative(t_d + t_c / 2, t_d, t_s, u), 1.5 * u / t_c);
  EXPECT_EQ(q_hat_derivative(t_d, t_d, t_s, u), 0.0);
  EXPECT_EQ(q_hat_derivative(1 - t_s, t_d, t_s, u), 0.0);
}

TEST(Trajectory, MonotoneForPositiveU) {
  for (auto [t_d, t_s] : {std::pair{0.0, 0.0}, {0.1, 0.2}, {0.4, 0.55}, {0.0, 0.9}}) {
    double prev = q_hat(0.0, t_d, t_s, 0.3);
    for (int i = 1; i <= 10000; ++i) {
      const double v = q_hat(i / 10000.0, t_d, t_s, 0.3);
      ASSERT_GE(v, prev) << "t_d " << t_d << " t_s " << t_s << " i " << i;
      prev = v;
    }
    // Strictly increasing inside the movement.
    EXPECT_GT(q_hat(t_d + 0.51 * (1 - t_d - t_s), t_d, t_s, 0.3),
              q_hat(t_d + 0.49 * (1 - t_d - t_s), t_d, t_s, 0.3));
  }
}

TEST(Trajectory, LimitsZeroAndU) {
  const double u = 0.07;
  EXPECT_EQ(q_hat(-5.0, 0.1, 0.1, u), 0.0);  // clamped below 0
  EXPECT_EQ(q_hat(5.0, 0.1, 0.1, u), u);     // clamped above 1
  for (int i = 0; i <= 1000; ++i) {
    const double v = q_hat(i / 1000.0, 0.1, 0.1, u);
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, u);
  }
  // Negative u mirrors the curve.
  EXPECT_DOUBLE_EQ(q_hat(0.37, 0.1, 0.2, -u), -q_hat(0.37, 0.1, 0.2, u));
  // No delay, no saturation: the plain Hermite ease over the whole segment.
  EXPECT_DOUBLE_EQ(q_hat(0.25, 0.0, 0.0, 1.0), 0.15625);
}

// Every rejected parameter set names the field it was given and says what is expected.
TEST(Trajectory, ValidatorRejectsBadTiming) {
  const SourceLocation at{"emotions.toml", 41, 3};
  const std::string field = "joy.lip.corner.l.z";
  const auto message = [&](TrajectoryParams p) -> std::string {
    try {
      validate_trajectory(p, at, field);
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field);
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({0.6, 0.4, 0.1}),
            "emotions.toml:41:3: joy.lip.corner.l.z: t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s "
            "> 0), got t_d = 0.6 and t_s = 0.4");
  EXPECT_EQ(message({0.7, 0.5, 0.1}).find("t_d + t_s must be < 1") != std::string::npos, true);
  EXPECT_EQ(message({-0.1, 0.2, 0.1}),
            "emotions.toml:41:3: joy.lip.corner.l.z: t_d (initial delay, normalised time) must be >= 0, got -0.1");
  EXPECT_EQ(message({0.1, -0.2, 0.1}),
            "emotions.toml:41:3: joy.lip.corner.l.z: t_s (saturation duration, normalised time) must be >= 0, "
            "got -0.2");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message({nan, 0.1, 0.1}),
            "emotions.toml:41:3: joy.lip.corner.l.z: t_d, t_s and u must be finite numbers, got t_d = nan, "
            "t_s = 0.1, u = 0.1");
  EXPECT_NE(message({0.1, inf, 0.1}).find("must be finite"), std::string::npos);
  EXPECT_NE(message({0.1, 0.1, -inf}).find("u = -inf"), std::string::npos);
  EXPECT_EQ(message({0.0, 0.0, 0.5}), "no error");
  EXPECT_EQ(message({0.5, 0.4999, 0.5}), "no error");
}

}  // namespace
}  // namespace facefarm::anim
