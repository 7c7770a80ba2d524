#pragma once
// The default scenario's track shape for tests that need a closed path without the world
// module: two 0.3 m straights joined by two half circles of 0.15 m (1.5425 m a lap), run
// counter-clockwise from the start of the first straight (arc length 0, heading 0, along +x
// from (0, −R)). Shared by the lap record's and the grasp schema's tests.
#include <cmath>
#include <numbers>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::testing {

struct Stadium {
  static constexpr double kStraightM = 0.3;
  static constexpr double kRadiusM = 0.15;
  static constexpr double kBendM = std::numbers::pi * kRadiusM;
  static constexpr double kLapM = 2.0 * kStraightM + 2.0 * kBendM;

  /// A point of the path: where, which way, how it bends, and in which of its four parts
  /// (0 / 2 the straights, 1 / 3 the bends) how far in.
  struct Point {
    core::Vec3 p = core::Vec3::Zero();  // in the stadium's frame, z = 0
    double heading_rad = 0.0;           // unwrapped within a lap: [0, 2π)
    double curvature_1pm = 0.0;
    int part = 0;
    double into_m = 0.0;
  };

  static Point at(double s) {
    Point o;
    double into = std::fmod(s, kLapM);
    if (into < 0.0) into += kLapM;
    const double lengths[4] = {kStraightM, kBendM, kStraightM, kBendM};
    int i = 0;
    for (; i < 3 && into >= lengths[i]; ++i) into -= lengths[i];
    o.part = i;
    o.into_m = into;
    const double turn = into / kRadiusM;
    switch (i) {
      case 0:
        o.p = core::Vec3(into, -kRadiusM, 0.0);
        break;
      case 1:
        o.heading_rad = turn;
        o.curvature_1pm = 1.0 / kRadiusM;
        o.p = core::Vec3(kStraightM + kRadiusM * std::sin(turn), -kRadiusM * std::cos(turn), 0.0);
        break;
      case 2:
        o.heading_rad = std::numbers::pi;
        o.p = core::Vec3(kStraightM - into, kRadiusM, 0.0);
        break;
      default:
        o.heading_rad = std::numbers::pi + turn;
        o.curvature_1pm = 1.0 / kRadiusM;
        o.p = core::Vec3(-kRadiusM * std::sin(turn), kRadiusM * std::cos(turn), 0.0);
        break;
    }
    return o;
  }

  /// Whether arc length s lies on a straight, at least `margin_m` inside it.
  static bool on_straight(double s, double margin_m) {
    const Point o = at(s);
    return (o.part == 0 || o.part == 2) && o.into_m >= margin_m &&
           o.into_m <= kStraightM - margin_m;
  }
};

}  // namespace trackgrasp::testing
