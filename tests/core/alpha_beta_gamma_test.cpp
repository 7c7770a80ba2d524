// The α-β-γ estimator (core/alpha_beta_gamma.hpp): its start, its type-3 loop (no bias on a
// constant acceleration), a same-instant measurement, and the restart after a long gap.
#include "trackgrasp/core/alpha_beta_gamma.hpp"

#include <gtest/gtest.h>

namespace trackgrasp::core {
namespace {

constexpr Ticks kCycle = kTicksPerCycle;  // 1/60 s

TEST(AlphaBetaGamma, StartsFromThePointThenTheTwoPointVelocity) {
  AlphaBetaGamma f(0.9);
  EXPECT_FALSE(f.initialised());
  f.update(0, Vec3(1, 2, 3));
  ASSERT_TRUE(f.initialised());
  EXPECT_EQ(f.position_at(10 * kCycle), Vec3(1, 2, 3));  // v = a = 0 after one point
  f.update(kCycle, Vec3(1.1, 2, 3));
  EXPECT_NEAR(f.velocity_at(kCycle).x(), 0.1 * 60.0, 1e-9);
  EXPECT_NEAR(f.position_at(2 * kCycle).x(), 1.2, 1e-12);
}

TEST(AlphaBetaGamma, FollowsAConstantAccelerationWithoutBias) {
  // p(t) = 0.5·a·t²: a type-3 loop settles on it exactly (its error decays as θⁿ).
  AlphaBetaGamma f(0.8);
  const Vec3 a(0.3, -0.2, 0.1);
  Ticks t = 0;
  for (int k = 0; k < 600; ++k, t += kCycle) {
    const double ts = ticks_to_seconds(t);
    f.update(t, 0.5 * a * ts * ts);
  }
  const double t1 = ticks_to_seconds(t + 21 * kCycle);  // 0.35 s past the last update
  EXPECT_LT((f.position_at(t + 21 * kCycle) - 0.5 * a * t1 * t1).norm(), 1e-9);
  EXPECT_LT((f.acceleration() - a).norm(), 1e-9);
}

TEST(AlphaBetaGamma, ASecondMeasurementOfTheSameInstantCorrectsThePositionOnly) {
  AlphaBetaGamma f(0.5);
  for (int k = 0; k < 5; ++k) f.update(k * kCycle, Vec3(0.01 * k, 0, 0));
  const Vec3 v = f.velocity_at(4 * kCycle);
  const Vec3 p = f.position_at(4 * kCycle);
  f.update(4 * kCycle, p + Vec3(0.008, 0, 0));
  EXPECT_EQ(f.velocity_at(4 * kCycle), v);
  EXPECT_NEAR(f.position_at(4 * kCycle).x(), p.x() + (1.0 - 0.125) * 0.008, 1e-15);  // α = 1 − θ³
}

TEST(AlphaBetaGamma, AGapLongerThanItsMaximumRestartsIt) {
  AlphaBetaGamma f(0.9, 1.0);
  f.update(0, Vec3(0, 0, 0));
  f.update(kCycle, Vec3(0.01, 0, 0));
  f.update(seconds_to_ticks(1.5), Vec3(5, 5, 5));  // 1.48 s after the last: a new start
  EXPECT_EQ(f.position_at(seconds_to_ticks(3.0)), Vec3(5, 5, 5));
  EXPECT_EQ(f.last_update_tick(), seconds_to_ticks(1.5));
  f.reset();
  EXPECT_FALSE(f.initialised());
}

}  // namespace
}  // namespace trackgrasp::core
