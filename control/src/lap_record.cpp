// The lap record (lap_record.hpp).
#include "trackgrasp/control/lap_record.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace trackgrasp::control {

std::int64_t LapRecord::bin_of(double d_m) const {
  return static_cast<std::int64_t>(std::floor(d_m / kBinM));
}

void LapRecord::add(double tracked_m, double heading_rad) {
  if (!std::isfinite(tracked_m) || !std::isfinite(heading_rad)) return;
  // Unwrap step to step: a train turns far less than π between two trajectory steps.
  if (newest_ >= 0)
    unwrapped_now_ += std::remainder(heading_rad - heading_prev_, 2.0 * std::numbers::pi);
  heading_prev_ = heading_rad;
  const std::int64_t b = bin_of(tracked_m);
  if (b <= newest_) return;  // still in the newest bin: its first value stands
  for (std::int64_t k = newest_ < 0 ? b : newest_ + 1; k <= b; ++k) {
    const std::size_t i = static_cast<std::size_t>(k % kBins);
    unwrapped_[i] = unwrapped_now_;
  }
  if (newest_ < 0) oldest_ = b;
  newest_ = b;
  if (newest_ - oldest_ >= kBins) oldest_ = newest_ - kBins + 1;
  // A reversal: the direction of motion flips by π within a few centimetres (no bend of the
  // train's turns a quarter turn in 5 cm). The path is then run the other way, and distances
  // before the flip say nothing about what lies ahead: start again.
  if (newest_ - kReversalBins >= oldest_ &&
      std::abs(unwrapped_now_ -
               unwrapped_[static_cast<std::size_t>((newest_ - kReversalBins) % kBins)]) >
          0.5 * std::numbers::pi) {
    oldest_ = newest_;
    lap_bins_ = 0;
    return;
  }
  // The lap: back from the newest bin to the first whose heading is a full turn away —
  // measured only while the heading turns, where that bin is sharply placed (a bend: a few
  // centimetres per 0.1 rad of heading noise); on a straight the noise would put it anywhere
  // along the straight a lap back, so the last bend's lap stands there.
  const double now = unwrapped_[static_cast<std::size_t>(newest_ % kBins)];
  if (newest_ - 2 * kWindowBins < oldest_) return;
  const double recent_turn =
      now - unwrapped_[static_cast<std::size_t>((newest_ - 2 * kWindowBins) % kBins)];
  if (!(std::abs(recent_turn) >= kTurningCurvature1pm * 2.0 * kWindowBins * kBinM)) return;
  for (std::int64_t k = newest_ - 1; k >= oldest_; --k) {
    if (std::abs(now - unwrapped_[static_cast<std::size_t>(k % kBins)]) >= 2.0 * std::numbers::pi) {
      lap_bins_ = newest_ - k;
      return;
    }
  }
}

double LapRecord::lap_m() const { return static_cast<double>(lap_bins_) * kBinM; }

bool LapRecord::straight(double d0_m, double d1_m, double max_curvature_1pm) const {
  if (lap_bins_ <= 0 || !(d0_m <= d1_m)) return false;
  const std::int64_t b0 = bin_of(d0_m) - lap_bins_, b1 = bin_of(d1_m) - lap_bins_;
  if (b0 - kWindowBins < oldest_ || b1 + kWindowBins > newest_) return false;
  // The heading's turn across each bin's window, against what that curvature would turn: the
  // predictions' own curvature is too noisy to read a bin at a time (±10 1/m at 10 cm/s on
  // rendered straights), their heading over 15 cm is not (±0.2 rad against a bend's 1 rad).
  const double max_turn = max_curvature_1pm * 2.0 * kWindowBins * kBinM;
  for (std::int64_t k = b0; k <= b1; ++k) {
    const double turn = unwrapped_[static_cast<std::size_t>((k + kWindowBins) % kBins)] -
                        unwrapped_[static_cast<std::size_t>((k - kWindowBins) % kBins)];
    if (!(std::abs(turn) <= max_turn)) return false;
  }
  return true;
}

double LapRecord::distance_to_straight(double d_m, double length_m,
                                       double max_curvature_1pm) const {
  for (std::int64_t k = 0; k <= lap_bins_; ++k) {
    const double x = static_cast<double>(k) * kBinM;
    if (straight(d_m + x, d_m + x + length_m, max_curvature_1pm)) return x;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace trackgrasp::control
