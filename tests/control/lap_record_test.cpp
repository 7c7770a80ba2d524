// The lap record (control/lap_record.hpp): a heading run round the default stadium (two 0.3 m
// straights, two half circles of 0.15 m: 1.542 m a lap) gives the lap's length and where its
// straights are, with or without heading noise of the rendered loop's size.
#include "trackgrasp/control/lap_record.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace trackgrasp::control {
namespace {

constexpr double kStraightM = 0.3;
constexpr double kRadiusM = 0.15;
constexpr double kLapM = 2.0 * kStraightM + 2.0 * std::numbers::pi * kRadiusM;  // 1.5425 m

/// The stadium's tangent heading at arc length s (s = 0: the first straight's start, heading
/// 0, counter-clockwise).
double stadium_heading(double s) {
  double u = std::fmod(s, kLapM);
  const double bend = std::numbers::pi * kRadiusM;
  if (u < kStraightM) return 0.0;
  u -= kStraightM;
  if (u < bend) return u / kRadiusM;
  u -= bend;
  if (u < kStraightM) return std::numbers::pi;
  u -= kStraightM;
  return std::numbers::pi + u / kRadiusM;
}
/// Whether arc length s lies on a straight (inside by `margin`).
bool on_straight(double s, double margin) {
  const double u = std::fmod(s, kLapM);
  const double s2 = kStraightM + std::numbers::pi * kRadiusM;
  return (u >= margin && u <= kStraightM - margin) ||
         (u >= s2 + margin && u <= s2 + kStraightM - margin);
}

/// Runs `laps` laps in steps of `step_m` (0.2 cm: 10 cm/s at 50 steps/s), heading noise
/// uniform in ±noise_rad.
LapRecord run(double laps, double step_m, double noise_rad, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-noise_rad, noise_rad);
  LapRecord lap;
  for (double s = 0.0; s < laps * kLapM; s += step_m)
    lap.add(s, std::remainder(stadium_heading(s) + (noise_rad > 0 ? noise(rng) : 0.0),
                              2.0 * std::numbers::pi));
  return lap;
}

TEST(LapRecord, NoLapBeforeTheHeadingHasTurnedAFullTurnThenTheLapsLength) {
  EXPECT_EQ(run(0.9, 0.002, 0.0).lap_m(), 0.0);
  const LapRecord lap = run(1.8, 0.002, 0.0);
  EXPECT_NEAR(lap.lap_m(), kLapM, 0.015);  // to a bin and a half
  EXPECT_FALSE(run(0.9, 0.002, 0.0).straight(1.0, 1.1, 3.0)) << "no lap: no forecast";
}

TEST(LapRecord, ForecastsTheStraightsAndBendsOfTheNextLap) {
  for (const double noise : {0.0, 0.15}) {  // 0.15 rad: the rendered loop's at 10 cm/s
    SCOPED_TRACE(noise);
    const LapRecord lap = run(2.3, 0.002, noise);
    const double now = 2.3 * kLapM;  // 3.55 m: in the first bend of the third lap
    int checked = 0;
    // Every 3 cm window from 2 cm to 60 cm ahead: a window well inside a straight is straight,
    // one that reaches into a bend (beyond the ±7 cm reading window's blur) is not.
    for (double d = now + 0.02; d < now + 0.6; d += 0.01) {
      const bool forecast = lap.straight(d, d + 0.03, 3.0);
      if (on_straight(d, 0.08) && on_straight(d + 0.03, 0.08)) {
        EXPECT_TRUE(forecast) << "at " << d;
        ++checked;
      } else if (!on_straight(d, 0.0) && !on_straight(d + 0.03, 0.0)) {
        EXPECT_FALSE(forecast) << "at " << d;
        ++checked;
      }
    }
    EXPECT_GT(checked, 30);
  }
}

TEST(LapRecord, WhatItNoLongerRemembersOrAReversedIntervalIsNotStraight) {
  const LapRecord lap = run(2.3, 0.002, 0.0);
  const double now = 2.3 * kLapM;
  EXPECT_FALSE(lap.straight(now + kLapM, now + kLapM + 0.03, 3.0)) << "two laps ahead";
  EXPECT_FALSE(lap.straight(now + 0.1, now + 0.05, 3.0)) << "d0 > d1";
  // Ignored: a non-finite distance or heading.
  LapRecord copy = lap;
  copy.add(std::numeric_limits<double>::quiet_NaN(), 0.0);
  copy.add(now + 0.001, std::numeric_limits<double>::infinity());
  EXPECT_EQ(copy.lap_m(), lap.lap_m());
}

TEST(LapRecord, AReversalStartsTheRecordAgain) {
  LapRecord lap;
  double s = 0.0;
  for (; s < 1.8 * kLapM; s += 0.002) lap.add(s, stadium_heading(s));
  ASSERT_NEAR(lap.lap_m(), kLapM, 0.015);
  // Backing up along the same path: the direction of motion is the tangent's opposite, and the
  // distance run keeps growing.
  const double s_turn = s;
  double back = 0.0;
  for (; back < 0.5; back += 0.002)
    lap.add(s_turn + back, std::remainder(stadium_heading(s_turn - back) + std::numbers::pi,
                                          2.0 * std::numbers::pi));
  EXPECT_EQ(lap.lap_m(), 0.0) << "what lay ahead before the reversal is behind now";
  EXPECT_FALSE(lap.straight(s_turn + back + 0.1, s_turn + back + 0.12, 3.0));
  // A full lap backwards: a lap again (the heading turns −2π).
  for (; back < 0.5 + 1.2 * kLapM; back += 0.002)
    lap.add(s_turn + back, std::remainder(stadium_heading(s_turn - back) + std::numbers::pi,
                                          2.0 * std::numbers::pi));
  EXPECT_NEAR(lap.lap_m(), kLapM, 0.015);
}

}  // namespace
}  // namespace trackgrasp::control
