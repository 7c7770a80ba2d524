#pragma once
// Private to tracking/: the table of filter factories behind make_filter() and the small
// helpers every filter shares (parameter reading, seconds from ticks, outputs from a velocity).
//
// Adding a filter: write `make_<name>_filter(const FilterParams&)` in its own .cpp, declare it
// here and add one line to the table in filter_factory.cpp. A factory reads its parameters
// through ParamReader and calls finish(), so that an unknown key is an error naming it.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking {

// --- factories (one per filter; the paper filter's line is added by its owner) ---
std::unique_ptr<TrackingFilter> make_abg_filter(const FilterParams& params);
std::unique_ptr<TrackingFilter> make_cv_filter(const FilterParams& params);
std::unique_ptr<TrackingFilter> make_ca_filter(const FilterParams& params);
std::unique_ptr<TrackingFilter> make_ctrv_filter(const FilterParams& params);
std::unique_ptr<TrackingFilter> make_imm_filter(const FilterParams& params);
std::unique_ptr<TrackingFilter> make_local_filter(const FilterParams& params);
std::unique_ptr<TrackingFilter> make_best_filter(const FilterParams& params);

namespace detail {

/// Reads a filter's named parameters with defaults and ranges. Throws
/// core::Error("--param", key, ...) for a value out of range (or not finite) and, from
/// finish(), for a key the filter never asked for. Defined in filter_factory.cpp.
class ParamReader {
 public:
  ParamReader(std::string_view filter, const FilterParams& params);
  /// The value of `key`, or `fallback` when absent; must lie in [lo, hi] (open at an end
  /// whose `*_open` flag is set).
  double get(const std::string& key, double fallback, double lo, double hi, bool lo_open = false,
             bool hi_open = false);
  /// Throws for the first key of the params that get() was never called with.
  void finish() const;

 private:
  std::string filter_;
  const FilterParams& params_;
  std::vector<std::string> known_;
};

/// Seconds between two tick counts (may be negative: predicting behind the last update).
inline double seconds_between(core::Ticks from, core::Ticks to) {
  return core::ticks_to_seconds(to - from);
}

/// Below this speed (m/s) heading and curvature carry no information; curvature reports 0.
inline constexpr double kMinSpeedMps = 1e-3;

/// A gap without measurements longer than this (s) loses the track: the next measurement
/// starts the filter again from scratch (its state would otherwise be a guess spread over
/// metres, and its covariance would lose precision to values ~q·T⁵).
inline constexpr double kMaxCoastS = 2.0;

/// Fills heading (atan2(vy, vx)) and curvature from velocity and acceleration,
/// κ = (vx ay − vy ax) / |v_xy|³ (0 below kMinSpeedMps).
inline void set_heading_and_curvature(FilterOutput& out, const core::Vec3& a_W) {
  const double vx = out.v_W.x();
  const double vy = out.v_W.y();
  out.heading_rad = std::atan2(vy, vx);
  const double speed = std::hypot(vx, vy);
  out.curvature_1pm =
      speed < kMinSpeedMps ? 0.0 : (vx * a_W.y() - vy * a_W.x()) / (speed * speed * speed);
}

/// Throws core::Error(filter, "t" / "p_W", ...) for time going backwards or a measurement that
/// is not finite (the contract's preconditions; the CLI reports them with the line number).
void check_update(std::string_view filter, core::Ticks t_last, bool has_last, core::Ticks t,
                  const std::optional<core::Vec3>& p_W);

}  // namespace detail
}  // namespace trackgrasp::tracking
