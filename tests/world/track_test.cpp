#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

constexpr double kPi = std::numbers::pi;
// Positions are sums and products of a few O(1 m) terms: 1e-12 m is a few hundred ulps.
constexpr double kExactTol = 1e-12;
// Across a join we step ε = 1e-9 m either side; a continuous curve moves at most 2ε.
constexpr double kJoinStep = 1e-9;
constexpr double kJoinTol = 2.0 * kJoinStep + kExactTol;

double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

std::vector<TrackParams> shapes() {
  std::vector<TrackParams> v;
  v.push_back(TrackParams{});  // the default
  TrackParams circle;          // no straights: a circle
  circle.straight_m = 0.0;
  circle.radius_m = 0.2;
  v.push_back(circle);
  TrackParams odd;  // long, turned, off-centre
  odd.straight_m = 1.25;
  odd.radius_m = 0.07;
  odd.centre_W = Vec3(-0.3, 0.4, 0.2);
  odd.yaw_rad = -2.5;
  odd.long_axis_yaw0_rad = 0.3;
  v.push_back(odd);
  return v;
}

TEST(Track, LengthIsTwoStraightsPlusTwoHalfCircles) {
  for (const TrackParams& p : shapes())
    EXPECT_NEAR(Track(p).length_m(), 2.0 * p.straight_m + 2.0 * kPi * p.radius_m, kExactTol);
  EXPECT_NEAR(Track(TrackParams{}).length_m(), 0.6 + 0.3 * kPi, kExactTol);
}

TEST(Track, PositionAndHeadingAreContinuousAtTheFourJoins) {
  for (const TrackParams& p : shapes()) {
    const Track track(p);
    const double L = p.straight_m, bend = kPi * p.radius_m;
    for (const double join : {0.0, L, L + bend, 2.0 * L + bend}) {
      SCOPED_TRACE("join at s = " + std::to_string(join));
      const TrackPoint before = track.at(join - kJoinStep);
      const TrackPoint at = track.at(join);
      const TrackPoint after = track.at(join + kJoinStep);
      EXPECT_LT((before.p_W - at.p_W).norm(), kJoinTol);
      EXPECT_LT((after.p_W - at.p_W).norm(), kJoinTol);
      // The heading turns at most ε·κ over the step.
      const double heading_tol = kJoinStep / p.radius_m + kExactTol;
      EXPECT_LT(std::abs(angle_diff(before.heading_rad, at.heading_rad)), heading_tol);
      EXPECT_LT(std::abs(angle_diff(after.heading_rad, at.heading_rad)), heading_tol);
    }
  }
}

TEST(Track, CurvatureIsZeroOnTheStraightsAndInverseRadiusOnTheBends) {
  const TrackParams p;
  const Track track(p);
  const double L = p.straight_m, bend = kPi * p.radius_m;
  for (const double f : {0.01, 0.5, 0.99}) {
    EXPECT_EQ(track.at(f * L).curvature_1pm, 0.0);
    EXPECT_EQ(track.at(L + bend + f * L).curvature_1pm, 0.0);
    EXPECT_DOUBLE_EQ(track.at(L + f * bend).curvature_1pm, 1.0 / p.radius_m);
    EXPECT_DOUBLE_EQ(track.at(2.0 * L + bend + f * bend).curvature_1pm, 1.0 / p.radius_m);
  }
}

TEST(Track, ArcLengthIsTheDistanceTravelledAlongTheCurve) {
  // Points 1 mm apart in s are 1 mm apart in space (on a bend the chord is shorter by
  // ds³/(24 r²) < 2e-9 m for r ≥ 0.07 m).
  constexpr double kDs = 1e-3;
  for (const TrackParams& p : shapes()) {
    const Track track(p);
    const double chord_tol = std::pow(kDs, 3) / (24.0 * p.radius_m * p.radius_m) + kExactTol;
    for (double s = 0.0; s < track.length_m(); s += kDs)
      EXPECT_NEAR((track.at(s + kDs).p_W - track.at(s).p_W).norm(), kDs, chord_tol) << "s " << s;
  }
}

TEST(Track, HeadingIsTheTangentAndCurvatureIsItsRateOfTurn) {
  constexpr double kH = 1e-5;  // central differences: O(h²κ³) ≈ 3e-7 error at κ = 1/0.07
  constexpr double kDiffTol = 1e-6;
  for (const TrackParams& p : shapes()) {
    const Track track(p);
    for (double s = 0.003; s < track.length_m(); s += 0.01) {
      const Vec3 d = track.at(s + kH).p_W - track.at(s - kH).p_W;
      const TrackPoint tp = track.at(s);
      EXPECT_LT(std::abs(angle_diff(std::atan2(d.y(), d.x()), tp.heading_rad)), kDiffTol) << s;
      EXPECT_NEAR(d.z(), 0.0, kExactTol);
      // Away from the joins (where κ jumps), dψ/ds = κ.
      const double turn = angle_diff(track.at(s + kH).heading_rad, track.at(s - kH).heading_rad);
      const TrackPoint a = track.at(s - kH), b = track.at(s + kH);
      if (a.curvature_1pm == b.curvature_1pm) {
        EXPECT_NEAR(turn / (2.0 * kH), tp.curvature_1pm, 1e-4) << s;
      }
    }
  }
}

TEST(Track, ArcLengthGrowsCounterClockwiseSeenFromAbove) {
  for (const TrackParams& p : shapes()) {
    const Track track(p);
    for (double s = 0.0; s < track.length_m(); s += 0.05) {
      const TrackPoint tp = track.at(s);
      const Vec3 r = tp.p_W - p.centre_W;
      const Vec3 t(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0.0);
      EXPECT_GT(r.cross(t).z(), 0.0) << "s " << s;  // angular momentum about +z
    }
  }
}

TEST(Track, ArcLengthWrapsModuloTheLengthInBothDirections) {
  const Track track(TrackParams{});
  for (const double s : {0.0, 0.1, 0.7, 1.3}) {
    for (const int k : {-3, -1, 1, 5}) {
      const double shifted = s + k * track.length_m();
      EXPECT_LT((track.at(shifted).p_W - track.at(s).p_W).norm(), 1e-11) << s << " " << k;
      EXPECT_GE(track.wrap(shifted), 0.0);
      EXPECT_LT(track.wrap(shifted), track.length_m());
    }
  }
  EXPECT_LT(track.wrap(-1e-18), track.length_m());  // rounds up to the length: must wrap to 0
}

TEST(Track, DefaultTrackLiesWherePuma560MdPutsIt) {
  // Long axis ⟂ the line from axis 1 (W x) turned by the paper's 10°, centre 0.58 m out,
  // rail top 0.30 m below the shoulder; s = 0 starts the far straight.
  const WorldParams w = default_world_params();
  const TrackParams& p = w.track;
  const Track track(p);
  EXPECT_NEAR(p.centre_W.head<2>().norm(), 0.58, kExactTol);
  EXPECT_NEAR(w.X_WS.translation().z() - p.centre_W.z(), 0.30, kExactTol);
  const double yaw = kPi / 2 + 10.0 * kPi / 180.0;
  const Vec3 long_axis(std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3 across(-std::sin(yaw), std::cos(yaw), 0.0);  // +y_K
  // Bend apexes at ±(L/2 + r) along the long axis: 0.6 m overall.
  const double L = p.straight_m, r = p.radius_m, bend = kPi * r;
  EXPECT_LT((track.at(L + bend / 2).p_W - (p.centre_W + 0.3 * long_axis)).norm(), kExactTol);
  EXPECT_LT((track.at(2 * L + 1.5 * bend).p_W - (p.centre_W - 0.3 * long_axis)).norm(), kExactTol);
  // Mid-straights at ±r across it: 0.3 m overall; the first one is on the far side (x larger).
  EXPECT_LT((track.at(L / 2).p_W - (p.centre_W - r * across)).norm(), kExactTol);
  EXPECT_LT((track.at(L + bend + L / 2).p_W - (p.centre_W + r * across)).norm(), kExactTol);
  EXPECT_GT(track.at(L / 2).p_W.x(), p.centre_W.x());
  for (double s = 0.0; s < track.length_m(); s += 0.01)
    EXPECT_EQ(track.at(s).p_W.z(), p.centre_W.z());  // flat, at rail-top height
}

TEST(Track, BadShapeOrNonFiniteArcLengthIsAnErrorNotNaN) {
  TrackParams p;
  p.radius_m = 0.0;
  EXPECT_THROW(Track{p}, core::Error);
  p = TrackParams{};
  p.straight_m = -0.1;
  EXPECT_THROW(Track{p}, core::Error);
  p = TrackParams{};
  p.yaw_rad = std::nan("");
  EXPECT_THROW(Track{p}, core::Error);
  const Track track(TrackParams{});
  EXPECT_THROW(track.at(std::nan("")), core::Error);
  EXPECT_THROW(track.at(INFINITY), core::Error);
}

}  // namespace
}  // namespace trackgrasp::world
