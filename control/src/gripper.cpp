// The parallel-jaw gripper (gripper.hpp; the motion is described there).
#include "trackgrasp/control/gripper.hpp"

#include <cmath>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {
constexpr const char* kSource = "gripper";
}  // namespace

void GripperParams::validate() const {
  if (!std::isfinite(open_width_m) || open_width_m <= 0.0 || open_width_m > 0.5)
    throw core::Error(kSource, "open_width_m",
                      "expected 0 < width ≤ 0.5 m, got " + std::to_string(open_width_m));
  if (!std::isfinite(closing_time_s) || closing_time_s <= 0.0 || closing_time_s > 10.0 ||
      core::seconds_to_ticks(closing_time_s) < 1)
    throw core::Error(
        kSource, "closing_time_s",
        "expected 0 < time ≤ 10 s (at least one tick), got " + std::to_string(closing_time_s));
}

std::string_view to_string(GripperState state) {
  switch (state) {
    case GripperState::kOpen:
      return "open";
    case GripperState::kClosing:
      return "closing";
    case GripperState::kClosed:
      return "closed";
    case GripperState::kOpening:
      return "opening";
  }
  return "?";
}

Gripper::Gripper(const GripperParams& params, core::Ticks t0) : params_(params) {
  params_.validate();
  closing_ticks_ = core::seconds_to_ticks(params_.closing_time_s);
  now_ = t0;
  t0_ = t1_ = t0;
  w0_ = w1_ = params_.open_width_m;
}

void Gripper::check_not_before(core::Ticks t, core::Ticks earliest, const char* what) const {
  if (t < earliest)
    throw core::Error(kSource, "t",
                      std::string("expected a tick ≥ ") + what + " = " + std::to_string(earliest) +
                          ", got " + std::to_string(t));
}

double Gripper::opening_m(core::Ticks t) const {
  check_not_before(t, t0_, "the start of the current move");
  if (t >= t1_) return w1_;
  // Integer tick ratio: the width at a tick does not depend on how time was stepped.
  return w0_ + (w1_ - w0_) * (static_cast<double>(t - t0_) / static_cast<double>(t1_ - t0_));
}

GripperState Gripper::state_at(core::Ticks t) const {
  check_not_before(t, t0_, "the start of the current move");
  return t >= t1_ ? done_ : moving_;
}

void Gripper::advance_to(core::Ticks t) {
  check_not_before(t, now_, "now()");
  now_ = t;
  state_ = state_at(t);
}

void Gripper::start_move(core::Ticks t, double target_m, GripperState moving, GripperState done) {
  advance_to(t);
  const double w = opening_m(t);
  // Already heading there (or there): the move in progress stands.
  if (w1_ == target_m && (state_ == moving || state_ == done)) return;
  t0_ = t;
  w0_ = w;
  w1_ = target_m;
  const double fraction = std::abs(target_m - w) / params_.open_width_m;
  t1_ = t + static_cast<core::Ticks>(std::llround(fraction * static_cast<double>(closing_ticks_)));
  moving_ = moving;
  done_ = done;
  state_ = state_at(t);
}

void Gripper::command_close(core::Ticks t, double closed_on_width_m) {
  if (!std::isfinite(closed_on_width_m) || closed_on_width_m < 0.0 ||
      closed_on_width_m >= params_.open_width_m)
    throw core::Error(
        kSource, "closed_on_width_m",
        "expected 0 ≤ width < open_width_m = " + std::to_string(params_.open_width_m) + " m, got " +
            std::to_string(closed_on_width_m));
  check_not_before(t, now_, "now()");
  // An object as wide as the opening: the jaws are on it already.
  const double w = opening_m(t);
  start_move(t, closed_on_width_m < w ? closed_on_width_m : w, GripperState::kClosing,
             GripperState::kClosed);
}

void Gripper::command_open(core::Ticks t) {
  check_not_before(t, now_, "now()");
  start_move(t, params_.open_width_m, GripperState::kOpening, GripperState::kOpen);
}

}  // namespace trackgrasp::control
