// SpeedProfile: piecewise-linear v(t) over integer ticks and its exact integral.
//
// Between knots i and i+1, v is linear, so ∫ v dt over any sub-interval is the trapezoid
// (width)·(v_start + v_end)/2. Widths are integer tick differences, converted to seconds once
// per trapezoid (exact in double below 2^53 ticks, about 47 years), so no floating-point time
// is ever accumulated (DESIGN §3).
#include <algorithm>
#include <string>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

double seconds(core::Ticks dt) { return core::ticks_to_seconds(dt); }

void check_increasing(const std::vector<SpeedKnot>& knots) {
  for (std::size_t i = 1; i < knots.size(); ++i)
    if (knots[i].t <= knots[i - 1].t)
      throw core::Error("world::SpeedProfile", "knots[" + std::to_string(i) + "].t",
                        "expected knot times that increase strictly");
}

/// v on segment [a, b] at tick t (a.t ≤ t ≤ b.t).
double lerp(const SpeedKnot& a, const SpeedKnot& b, core::Ticks t) {
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return a.v_mps + (b.v_mps - a.v_mps) * f;
}

/// F(t) = ∫_{knots[0].t}^t v dt, with v held at the end values outside the knots.
double integral_from_first_knot(const std::vector<SpeedKnot>& knots, core::Ticks t) {
  const SpeedKnot& first = knots.front();
  if (t <= first.t) return first.v_mps * seconds(t - first.t);  // ≤ 0 width: backwards
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    const SpeedKnot& a = knots[i];
    const SpeedKnot& b = knots[i + 1];
    if (t <= b.t) return sum + seconds(t - a.t) * 0.5 * (a.v_mps + lerp(a, b, t));
    sum += seconds(b.t - a.t) * 0.5 * (a.v_mps + b.v_mps);
  }
  const SpeedKnot& last = knots.back();
  return sum + last.v_mps * seconds(t - last.t);
}

}  // namespace

double SpeedProfile::speed_at(core::Ticks t) const {
  if (knots.empty()) return 0.0;
  check_increasing(knots);
  if (t <= knots.front().t) return knots.front().v_mps;
  if (t >= knots.back().t) return knots.back().v_mps;
  // First knot strictly after t; its predecessor starts t's segment.
  const auto it = std::upper_bound(knots.begin(), knots.end(), t,
                                   [](core::Ticks tt, const SpeedKnot& k) { return tt < k.t; });
  return lerp(*(it - 1), *it, t);
}

double SpeedProfile::distance_at(core::Ticks t) const {
  if (knots.empty()) return 0.0;
  check_increasing(knots);
  // Measured from t = 0, which need not be a knot.
  return integral_from_first_knot(knots, t) - integral_from_first_knot(knots, 0);
}

}  // namespace trackgrasp::world
