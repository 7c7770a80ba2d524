#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

using core::kTicksPerSecond;
using core::Ticks;

// Closed-form distances are a handful of products and sums of O(1) numbers.
constexpr double kExactTol = 1e-12;  // metres

constexpr Ticks sec(double s) { return static_cast<Ticks>(s * kTicksPerSecond); }

SpeedProfile profile(std::vector<SpeedKnot> knots) {
  SpeedProfile p;
  p.knots = std::move(knots);
  return p;
}

TEST(SpeedProfile, ConstantSpeedRunsDistanceProportionalToTime) {
  const SpeedProfile p;  // the default: 0.2 m/s from t = 0
  EXPECT_EQ(p.distance_at(0), 0.0);
  EXPECT_NEAR(p.distance_at(sec(1)), 0.2, kExactTol);
  EXPECT_NEAR(p.distance_at(sec(12.5)), 2.5, kExactTol);
  EXPECT_NEAR(p.distance_at(1), 0.2 / kTicksPerSecond, 1e-20);  // one tick
  EXPECT_EQ(p.speed_at(sec(3)), 0.2);
}

TEST(SpeedProfile, RampIntegratesToAQuadratic) {
  // v = 0.15 t over 2 s: s = 0.075 t².
  const SpeedProfile p = profile({{0, 0.0}, {sec(2), 0.3}});
  for (const double t : {0.25, 1.0, 1.5, 2.0})
    EXPECT_NEAR(p.distance_at(sec(t)), 0.075 * t * t, kExactTol) << t;
  EXPECT_NEAR(p.speed_at(sec(1)), 0.15, kExactTol);
  EXPECT_NEAR(p.distance_at(sec(3)), 0.3 + 0.3, kExactTol);  // held at 0.3 m/s after the ramp
}

TEST(SpeedProfile, SpeedIsHeldBeforeTheFirstAndAfterTheLastKnot) {
  const SpeedProfile p = profile({{sec(1), 0.1}, {sec(2), 0.3}});
  EXPECT_EQ(p.speed_at(0), 0.1);
  EXPECT_EQ(p.speed_at(-sec(5)), 0.1);
  EXPECT_EQ(p.speed_at(sec(10)), 0.3);
  // From t = 0 (not a knot): 1 s at 0.1, the ramp's 0.2, then 0.3 m/s.
  EXPECT_NEAR(p.distance_at(sec(1)), 0.1, kExactTol);
  EXPECT_NEAR(p.distance_at(sec(2)), 0.3, kExactTol);
  EXPECT_NEAR(p.distance_at(sec(4)), 0.9, kExactTol);
  EXPECT_NEAR(p.distance_at(-sec(1)), -0.1, kExactTol);  // integrates backwards
}

TEST(SpeedProfile, ReversalThroughZeroMakesTheDistanceDecrease) {
  // 0.2 m/s for 4 s, then a 1 s ramp to −0.2 m/s: the train stops at 4.5 s and backs up.
  const SpeedProfile p = profile({{0, 0.2}, {sec(4), 0.2}, {sec(5), -0.2}});
  EXPECT_EQ(p.speed_at(sec(4.5)), 0.0);
  EXPECT_NEAR(p.distance_at(sec(4.5)), 0.8 + 0.05, kExactTol);  // + the ramp's triangle
  EXPECT_NEAR(p.distance_at(sec(5)), 0.8, kExactTol);           // the two triangles cancel
  EXPECT_NEAR(p.distance_at(sec(7)), 0.8 - 0.4, kExactTol);
  double previous = p.distance_at(0);
  for (Ticks t = sec(0.01); t <= sec(8); t += sec(0.01)) {
    const double d = p.distance_at(t);
    if (t <= sec(4.5)) {
      EXPECT_GT(d, previous) << "t_ticks " << t;
    } else {
      EXPECT_LT(d, previous) << "t_ticks " << t;
    }
    previous = d;
  }
  // A step reversal (knots one tick apart) works too: 1 s forward, then 1 s less one tick
  // (and the one-tick ramp, whose two halves cancel) back: 0.2 m/s · 1 tick left over.
  const SpeedProfile step = profile({{0, 0.2}, {sec(1), 0.2}, {sec(1) + 1, -0.2}});
  EXPECT_NEAR(step.distance_at(sec(2)), 0.2 / kTicksPerSecond, kExactTol);
}

TEST(SpeedProfile, DistanceMatchesNumericalIntegrationOfTheSpeed) {
  // Random knots at arbitrary ticks; the trapezoid rule on a 10 µs grid is exact on the linear
  // pieces and off by at most h²·|Δslope|/4 ≈ 5e-11 m in the few steps that straddle a knot.
  constexpr std::uint32_t kSeed = 424242;
  std::mt19937 rng(kSeed);
  std::uniform_int_distribution<Ticks> gap(sec(0.05), sec(1.5));
  std::uniform_real_distribution<double> speed(-0.3, 0.3);
  std::vector<SpeedKnot> knots;
  Ticks t = gap(rng);
  for (int i = 0; i < 12; ++i, t += gap(rng)) knots.push_back({t, speed(rng)});
  const SpeedProfile p = profile(knots);
  const Ticks end = knots.back().t + sec(1);
  constexpr Ticks kStep = 60;  // 10 µs
  const double h = static_cast<double>(kStep) / kTicksPerSecond;
  double numeric = 0.0;
  double v_prev = p.speed_at(0);
  for (Ticks k = kStep; k <= end; k += kStep) {
    const double v = p.speed_at(k);
    numeric += 0.5 * h * (v_prev + v);
    v_prev = v;
    if (k % sec(0.25) == 0) {
      ASSERT_NEAR(p.distance_at(k), numeric, 1e-9) << "t_ticks " << k << ", seed " << kSeed;
    }
  }
}

TEST(SpeedProfile, SameQueryGivesTheSameBitsWhateverWasAskedBefore) {
  const SpeedProfile p = profile({{0, 0.1}, {sec(0.7), 0.25}, {sec(3.3), -0.15}, {sec(4), 0.2}});
  const SpeedProfile copy = p;
  std::vector<Ticks> times;
  for (Ticks t = 0; t < sec(6); t += 12345) times.push_back(t);
  std::vector<double> forward;
  for (const Ticks t : times) forward.push_back(p.distance_at(t));
  for (std::size_t i = times.size(); i-- > 0;) {
    const double d = copy.distance_at(times[i]);
    EXPECT_EQ(std::memcmp(&d, &forward[i], sizeof d), 0) << "t_ticks " << times[i];
  }
}

TEST(SpeedProfile, NonIncreasingKnotTimesAreAnError) {
  EXPECT_THROW(profile({{0, 0.1}, {0, 0.2}}).distance_at(10), core::Error);
  EXPECT_THROW(profile({{sec(2), 0.1}, {sec(1), 0.2}}).speed_at(10), core::Error);
}

TEST(SpeedProfile, NoKnotsMeansTheTrainStandsStill) {
  const SpeedProfile p = profile({});
  EXPECT_EQ(p.speed_at(sec(3)), 0.0);
  EXPECT_EQ(p.distance_at(sec(3)), 0.0);
}

}  // namespace
}  // namespace trackgrasp::world
