// The lap record (control/lap_record.hpp): positions run round the default stadium (two 0.3 m
// straights, two half circles of 0.15 m: 1.542 m a lap) give the lap's length and where its
// straights are, with or without position noise of the rendered loop's size; a figure-eight
// (its heading turns by 0 a lap) gives its lap from the position.
#include "trackgrasp/control/lap_record.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "support/stadium.hpp"

namespace trackgrasp::control {
namespace {

using testing::Stadium;
constexpr double kLapM = Stadium::kLapM;  // 1.5425 m

/// Whether arc length s lies on a straight (inside by `margin`).
bool on_straight(double s, double margin) { return Stadium::on_straight(s, margin); }

/// Records the position at arc length s, moved by `noise` across and along.
void add_at(LapRecord& lap, double tracked_m, double s, core::Vec3 noise = core::Vec3::Zero()) {
  const Stadium::Point o = Stadium::at(s);
  lap.add(tracked_m, o.p.x() + noise.x(), o.p.y() + noise.y());
}

/// Runs `laps` laps in steps of `step_m` (0.2 cm: 10 cm/s at 50 steps/s), position noise
/// uniform in ±noise_m in x and y.
LapRecord run(double laps, double step_m, double noise_m, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-noise_m, noise_m);
  LapRecord lap;
  for (double s = 0.0; s < laps * kLapM; s += step_m)
    add_at(lap, s, s, noise_m > 0 ? core::Vec3(noise(rng), noise(rng), 0.0) : core::Vec3::Zero());
  return lap;
}

TEST(LapRecord, NoLapBeforeTheHeadingHasTurnedAFullTurnThenTheLapsLength) {
  EXPECT_EQ(run(0.9, 0.002, 0.0).lap_m(), 0.0);
  const LapRecord lap = run(1.8, 0.002, 0.0);
  EXPECT_NEAR(lap.lap_m(), kLapM, 0.015);  // to a bin and a half
  EXPECT_FALSE(run(0.9, 0.002, 0.0).straight(1.0, 1.1, 3.0)) << "no lap: no forecast";
}

TEST(LapRecord, ForecastsTheStraightsAndBendsOfTheNextLap) {
  for (const double noise : {0.0, 0.01}) {  // 1 cm: the rendered loop's at 10 cm/s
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

// The distance run is the integral of the predicted speed, which wanders against the path; a
// lap of it is then not the path's lap. The forecast reads the lap before where the positions
// match: here the distance run gains 8 cm on the path during the second straight of the third
// lap, after the last bend measured the lap (the render mode's predicted speed wanders by
// ±30 % within a second at 10 cm/s), and the straight's end and the bend after it are still
// forecast where they are.
TEST(LapRecord, TheForecastIsAnchoredAtThePositionNotAtTheDistanceRun) {
  const double s2_start = 2.0 * kLapM + Stadium::kStraightM + Stadium::kBendM;  // 3.856 m
  const auto drift = [&](double s) {
    return 0.08 * std::clamp((s - s2_start - 0.01) / 0.12, 0.0, 1.0);
  };
  LapRecord lap;
  const double now = s2_start + 0.15;  // mid-straight; the lap was last measured in the bend
  for (double s = 0.0; s < now; s += 0.002) add_at(lap, s + drift(s), s);
  const double tracked_now = now + drift(now);
  int checked = 0;
  for (double x = 0.0; x < 0.4; x += 0.01) {  // ahead, with the distance run and the path 1:1
    const bool forecast = lap.straight(tracked_now + x, tracked_now + x + 0.03, 3.0);
    const double end = now + x + 0.03, s2_end = s2_start + Stadium::kStraightM;
    if (end <= s2_end - 0.02) {
      EXPECT_TRUE(forecast) << "at " << now + x;
      ++checked;
    } else if (end >= s2_end + 0.02) {
      EXPECT_FALSE(forecast) << "at " << now + x;
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
}

TEST(LapRecord, WhatItNoLongerRemembersOrAReversedIntervalIsNotStraight) {
  const LapRecord lap = run(2.3, 0.002, 0.0);
  const double now = 2.3 * kLapM;
  EXPECT_FALSE(lap.straight(now + kLapM, now + kLapM + 0.03, 3.0)) << "two laps ahead";
  EXPECT_FALSE(lap.straight(now + 0.1, now + 0.05, 3.0)) << "d0 > d1";
  // Ignored: a non-finite distance or heading.
  LapRecord copy = lap;
  copy.add(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  copy.add(now + 0.001, std::numeric_limits<double>::infinity(), 0.0);
  copy.add(now + 0.002, 0.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(copy.lap_m(), lap.lap_m());
}

TEST(LapRecord, AReversalStartsTheRecordAgain) {
  LapRecord lap;
  double s = 0.0;
  for (; s < 1.8 * kLapM; s += 0.002) add_at(lap, s, s);
  ASSERT_NEAR(lap.lap_m(), kLapM, 0.015);
  // Backing up along the same path: the direction of motion is the tangent's opposite, and the
  // distance run keeps growing.
  const double s_turn = s;
  double back = 0.0;
  for (; back < 0.5; back += 0.002) add_at(lap, s_turn + back, s_turn - back);
  EXPECT_EQ(lap.lap_m(), 0.0) << "what lay ahead before the reversal is behind now";
  EXPECT_FALSE(lap.straight(s_turn + back + 0.1, s_turn + back + 0.12, 3.0));
  // A full lap backwards: a lap again (the heading turns −2π).
  for (; back < 0.5 + 1.2 * kLapM; back += 0.002) add_at(lap, s_turn + back, s_turn - back);
  EXPECT_NEAR(lap.lap_m(), kLapM, 0.015);
}

/// scenarios/figure8.yaml's path (its tangent turns by 0 a lap): straight 0.173 m, a right
/// bend of radius 0.1 m through 240°, the crossing straight 0.346 m, a left bend back, straight
/// 0.173 m; the position at arc length s (any number of laps) and whether s lies on a straight
/// (inside by `margin`).
struct FigureEight {
  static constexpr double kStraightM = 0.173205081, kBendM = 0.418879020, kKappa = 10.0;
  static constexpr double kLapM = 4 * kStraightM + 2 * kBendM;
  static Eigen::Vector2d at(double s) {
    s = std::fmod(s, kLapM);
    Eigen::Vector2d p(0.58, 0.0);
    double theta = 2.268928028;
    const double pieces[5][2] = {{kStraightM, 0.0},
                                 {kBendM, -kKappa},
                                 {2 * kStraightM, 0.0},
                                 {kBendM, kKappa},
                                 {kStraightM, 0.0}};
    for (const auto& [length, kappa] : pieces) {
      const double u = std::min(s, length);
      if (kappa == 0.0) {
        p += u * Eigen::Vector2d(std::cos(theta), std::sin(theta));
      } else {
        p += (Eigen::Vector2d(std::sin(theta + kappa * u) - std::sin(theta),
                              std::cos(theta) - std::cos(theta + kappa * u))) /
             kappa;
        theta += kappa * u;
      }
      s -= u;
      if (s <= 0.0) break;
    }
    return p;
  }
  static bool on_straight(double s, double margin) {
    s = std::fmod(s, kLapM);
    const double a = kStraightM + kBendM, b = a + 2 * kStraightM;
    return s < kStraightM - margin || (s > a + margin && s < b - margin) || s > b + kBendM + margin;
  }
};

TEST(LapRecord, AFigureEightsLapIsWhereItsPositionComesBackRunningTheSameWay) {
  // Its heading never turns a full turn: the lap is found from the position instead, not at
  // the crossing (passed at 120°), and the straights of the next lap are forecast.
  LapRecord lap;
  constexpr double kL = FigureEight::kLapM;  // 1.531 m
  double s = 0.0;
  for (; s < 0.95 * kL; s += 0.002) lap.add(s, FigureEight::at(s).x(), FigureEight::at(s).y());
  EXPECT_EQ(lap.lap_m(), 0.0) << "the crossing is not a lap";
  for (; s < 1.3 * kL; s += 0.002) lap.add(s, FigureEight::at(s).x(), FigureEight::at(s).y());
  EXPECT_NEAR(lap.lap_m(), kL, 0.015);
  int checked = 0;
  for (double d = s + 0.02; d < s + 0.8; d += 0.01) {
    const bool forecast = lap.straight(d, d + 0.03, 3.0);
    if (FigureEight::on_straight(d, 0.08) && FigureEight::on_straight(d + 0.03, 0.08)) {
      EXPECT_TRUE(forecast) << "at " << d;
      ++checked;
    } else if (!FigureEight::on_straight(d, -0.08) || !FigureEight::on_straight(d + 0.03, -0.08)) {
      EXPECT_FALSE(forecast) << "at " << d;
    }
  }
  EXPECT_GT(checked, 10);
  // The stadium (its heading turns 2π a lap) still gets its lap from the heading.
  EXPECT_NEAR(run(1.8, 0.002, 0.0).lap_m(), kLapM, 0.015);
}

}  // namespace
}  // namespace trackgrasp::control
