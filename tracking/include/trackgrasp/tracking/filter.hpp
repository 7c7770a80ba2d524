#pragma once
// One interface for every tracking filter (DESIGN §6, issue "tracking"): the paper's
// arc-length/bending filter, the baselines (α-β-γ, CV, CA, CTRV, IMM) and our own.
//
//     auto f = make_filter("abg", {{"theta", 0.9}});      // throws core::Error on a bad name/param
//     for (const auto& m : measurements) {
//       f->update(m.t, m.p_W);                             // std::nullopt = no measurement
//       const FilterOutput out = f->predict(m.t + horizon);
//     }
//
// Contract, for every filter:
//  - update(t, p) with t non-decreasing (equal t allowed: a second measurement of the same
//    instant); p = nullopt means "no measurement" — the filter coasts on its model;
//  - predict(t_future) has no side effect and may be called any number of times;
//  - before the first measurement predict() returns the origin with zero velocity and
//    `initialised == false`; after it, it never returns NaN or inf (cold start, gaps and
//    reversals of direction included);
//  - time is integer ticks (core/ticks.hpp); filters convert differences to seconds inside.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::tracking {

struct FilterOutput {
  bool initialised = false;
  core::Vec3 p_W = core::Vec3::Zero();  // predicted position, m
  core::Vec3 v_W = core::Vec3::Zero();  // predicted velocity, m/s
  double heading_rad = 0.0;             // direction of motion in the XY plane, atan2(vy, vx)
  double curvature_1pm = 0.0;           // signed: > 0 turning left (counter-clockwise)
  /// The predictor's own 1-σ uncertainty of p_W across the path (m), where it has one (`local`,
  /// and `best` through its inner `local`); −1: the filter gives none.
  double sigma_cross_m = -1.0;
};

class TrackingFilter {
 public:
  virtual ~TrackingFilter() = default;
  virtual std::string_view name() const = 0;
  virtual void update(core::Ticks t, const std::optional<core::Vec3>& p_W) = 0;
  virtual FilterOutput predict(core::Ticks t_future) const = 0;
  virtual void reset() = 0;
  /// The track was lost (the host's validation gate rejected its measurements for a while):
  /// start the state over from the next measurements, but keep what was learned about the
  /// world that does not depend on where the object is now — `best` keeps its learned path
  /// (the same oval lap after lap) and finds the object on it again. Default: reset().
  virtual void reacquire() { reset(); }
  /// The host now corrects its measurements differently (a bias calibration, sim/): what was
  /// learned from the old ones should give way to the new ones quickly — `best` keeps its path
  /// but weighs each node as freshly learned. Default: nothing (the state follows anyway).
  virtual void measurements_recalibrated() {}
};

/// Named numeric parameters, e.g. {"theta": 0.9}. Unknown names are errors.
using FilterParams = std::map<std::string, double>;

/// The filter called `name` (one of filter_names()). Throws core::Error("--filter", name, ...)
/// for an unknown name and core::Error("--param", key, ...) for an unknown or bad parameter.
std::unique_ptr<TrackingFilter> make_filter(std::string_view name, const FilterParams& params = {});
/// The names make_filter accepts, in a fixed order.
std::vector<std::string> filter_names();

}  // namespace trackgrasp::tracking
