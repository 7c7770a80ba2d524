// The lap record (lap_record.hpp).
#include "trackgrasp/control/lap_record.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace trackgrasp::control {

std::int64_t LapRecord::bin_of(double d_m) const {
  return static_cast<std::int64_t>(std::floor(d_m / kBinM));
}

void LapRecord::add(double tracked_m, double x_m, double y_m) {
  if (!std::isfinite(tracked_m) || !std::isfinite(x_m) || !std::isfinite(y_m)) return;
  const std::int64_t b = bin_of(tracked_m);
  if (pos_newest_ >= 0 && b <= pos_newest_) {  // still in the newest bin: one more in its mean
    sum_x_ += x_m;
    sum_y_ += y_m;
    ++sum_n_;
    return;
  }
  if (pos_newest_ < 0) {
    pos_oldest_ = b;
  } else {
    const std::size_t i = static_cast<std::size_t>(pos_newest_ % kBins);
    x_[i] = sum_x_ / sum_n_;
    y_[i] = sum_y_ / sum_n_;
    position_done(pos_newest_);
    for (std::int64_t k = pos_newest_ + 1; k < b; ++k) {  // skipped: this call's position
      x_[static_cast<std::size_t>(k % kBins)] = x_m;
      y_[static_cast<std::size_t>(k % kBins)] = y_m;
      position_done(k);
    }
  }
  pos_newest_ = b;
  if (pos_newest_ - pos_oldest_ >= kBins) pos_oldest_ = pos_newest_ - kBins + 1;
  sum_x_ = x_m;
  sum_y_ = y_m;
  sum_n_ = 1;
}

void LapRecord::position_done(std::int64_t b) {
  const std::int64_t first = b - 2 * kChordBins;
  if (first < pos_oldest_ || b - first >= kBins) return;
  const std::size_t i1 = static_cast<std::size_t>(b % kBins);
  const std::size_t i0 = static_cast<std::size_t>(first % kBins);
  const double dx = x_[i1] - x_[i0], dy = y_[i1] - y_[i0];
  if (dx == 0.0 && dy == 0.0) return;  // a standing train: no direction (the bin waits)
  add_heading(b - kChordBins, std::atan2(dy, dx));
  anchor(b);
}

void LapRecord::anchor(std::int64_t b) {
  if (lap_bins_ <= 0) {
    anchor_bins_ = 0;
    return;
  }
  const std::int64_t lo = std::max(b - lap_bins_ - kAnchorBins, std::max(pos_oldest_, oldest_));
  const std::int64_t hi = b - lap_bins_ + kAnchorBins;
  const std::size_t ib = static_cast<std::size_t>(b % kBins);
  double best = std::numeric_limits<double>::infinity();
  for (std::int64_t k = lo; k <= hi; ++k) {
    const std::size_t i = static_cast<std::size_t>(k % kBins);
    const double d2 = (x_[i] - x_[ib]) * (x_[i] - x_[ib]) + (y_[i] - y_[ib]) * (y_[i] - y_[ib]);
    if (d2 < best) {
      best = d2;
      anchor_bins_ = b - k;
    }
  }
  if (!(best < std::numeric_limits<double>::infinity())) anchor_bins_ = lap_bins_;
}

double LapRecord::turn_across(std::int64_t k) const {
  return unwrapped_[static_cast<std::size_t>((k + kWindowBins) % kBins)] -
         unwrapped_[static_cast<std::size_t>((k - kWindowBins) % kBins)];
}

bool LapRecord::turning_at(std::int64_t k) const {
  return std::abs(turn_across(k)) >= kTurningCurvature1pm * 2.0 * kWindowBins * kBinM;
}

void LapRecord::add_heading(std::int64_t b, double heading_rad) {
  if (newest_ >= 0 && b <= newest_) return;
  // Unwrap bin to bin: a train turns far less than π over a centimetre.
  double unwrapped = heading_rad;
  if (newest_ >= 0) {
    const double prev = unwrapped_[static_cast<std::size_t>(newest_ % kBins)];
    unwrapped = prev + std::remainder(heading_rad - prev, 2.0 * std::numbers::pi);
  }
  for (std::int64_t k = newest_ < 0 ? b : newest_ + 1; k <= b; ++k)
    unwrapped_[static_cast<std::size_t>(k % kBins)] = unwrapped;
  if (newest_ < 0) oldest_ = b;
  newest_ = b;
  if (newest_ - oldest_ >= kBins) oldest_ = newest_ - kBins + 1;
  // A reversal: the direction of motion flips by π within a few centimetres (no bend of the
  // train's turns a quarter turn in 5 cm). The path is then run the other way, and distances
  // before the flip say nothing about what lies ahead: start again.
  const double now = unwrapped;
  if (newest_ - kReversalBins >= oldest_ &&
      std::abs(now - unwrapped_[static_cast<std::size_t>((newest_ - kReversalBins) % kBins)]) >
          0.5 * std::numbers::pi) {
    oldest_ = newest_;
    lap_bins_ = 0;
    return;
  }
  // The lap: back from the newest bin to the first whose heading is a full turn away —
  // measured only while the heading turns, where that bin is sharply placed (a bend: a few
  // centimetres per 0.1 rad of heading noise); on a straight the noise would put it anywhere
  // along the straight a lap back, so the last bend's lap stands there.
  if (newest_ - 2 * kWindowBins < oldest_ || !turning_at(newest_ - kWindowBins)) return;
  // The bin a full turn back must lie where the heading turns too: the recent window can
  // reach back into a bend while the newest bin is already on the straight after it, where
  // the heading a lap before matches to within rounding anywhere along the straight.
  for (std::int64_t k = newest_ - 1; k >= oldest_; --k) {
    if (std::abs(now - unwrapped_[static_cast<std::size_t>(k % kBins)]) >= 2.0 * std::numbers::pi) {
      if (k - kWindowBins >= oldest_ && turning_at(k)) lap_bins_ = newest_ - k;
      return;
    }
  }
  // No bin is a full turn away: a path whose tangent turns by 0 a lap (a figure-eight: as much
  // left as right). Its lap is where the position comes back, running the same way.
  lap_by_position();
}

void LapRecord::lap_by_position() {
  // The newest heading bin's position against the older ones at least kMinLapBins back: the
  // nearest within kReturnM whose unwrapped heading is the same within kReturnHeadingRad — a
  // lap that turned by 0; a crossing of the path passes within kReturnM too, but at the
  // crossing's angle, and a path that turns ±2π a lap comes back 2π away.
  const std::int64_t b = newest_;
  if (b < pos_oldest_ || pos_newest_ - b >= kBins) return;
  const std::size_t ib = static_cast<std::size_t>(b % kBins);
  const double now = unwrapped_[ib];
  double best = kReturnM * kReturnM;
  std::int64_t found = -1;
  for (std::int64_t k = b - kMinLapBins; k >= std::max(oldest_, pos_oldest_); --k) {
    const std::size_t i = static_cast<std::size_t>(k % kBins);
    const double d2 = (x_[i] - x_[ib]) * (x_[i] - x_[ib]) + (y_[i] - y_[ib]) * (y_[i] - y_[ib]);
    const double turn = now - unwrapped_[i];  // unwrapped: a lap that turned 0
    if (d2 < best && std::abs(turn) <= kReturnHeadingRad) {
      best = d2;
      found = k;
    } else if (found >= 0 && d2 > 4.0 * kReturnM * kReturnM) {
      break;  // past the most recent return
    }
  }
  if (found >= 0) lap_bins_ = b - found;
}

double LapRecord::lap_m() const { return static_cast<double>(lap_bins_) * kBinM; }

bool LapRecord::straight(double d0_m, double d1_m, double max_curvature_1pm) const {
  if (lap_bins_ <= 0 || anchor_bins_ <= 0 || !(d0_m <= d1_m)) return false;
  const std::int64_t b0 = bin_of(d0_m) - anchor_bins_, b1 = bin_of(d1_m) - anchor_bins_;
  if (b0 - kWindowBins < oldest_ || b1 + kWindowBins > newest_) return false;
  // The heading's turn across each bin's window, against what that curvature would turn: the
  // predictions' own curvature is too noisy to read a bin at a time (±10 1/m at 10 cm/s on
  // rendered straights), their heading over 15 cm is not (±0.2 rad against a bend's 1 rad).
  const double max_turn = max_curvature_1pm * 2.0 * kWindowBins * kBinM;
  for (std::int64_t k = b0; k <= b1; ++k)
    if (!(std::abs(turn_across(k)) <= max_turn)) return false;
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
