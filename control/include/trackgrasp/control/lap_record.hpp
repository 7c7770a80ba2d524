#pragma once
// The lap record (ours, past the paper): where the predictions put the train, per centimetre
// of distance run, so that the grasp schema can plan its contact onto a straight.
//
// The train runs round one closed path again and again (DESIGN §8). The trajectory generator
// does not know the path, but it sees the host's predictions as the train runs. Recorded
// against the distance run, one lap of them tells where the straights are, and the lap's
// length is where the unwrapped heading has turned by a full 2π (a closed path run one way
// round turns its tangent by ±2π per lap; a figure-eight, which turns by 0, by where its
// position comes back running the same way). How the heading turned one lap before a future
// distance is the forecast of how it turns there.
//
// The heading is read from the recorded positions — the chord over ±kChordBins centimetres —
// not from the predictions' own heading: on the first lap at 10 cm/s in the render mode the
// host's heading is its inner ctrv's, ±1 rad within 5 cm, and a record of it forecast bends on
// straights; its positions are good to a centimetre, 6° over the 8 cm chord.
//
//     LapRecord lap;
//     lap.add(tracked_m, p.x(), p.y());                         // every trajectory step
//     if (lap.straight(d0, d1, 3.0)) …                          // [d0, d1] on a straight?
//
// Fixed memory (kBins centimetre bins, 40.96 m of distance), no allocation; a reversal (the
// heading flips by π) starts the record again.
#include <array>
#include <cstdint>

namespace trackgrasp::control {

class LapRecord {
 public:
  static constexpr double kBinM = 0.01;  // one bin per centimetre run
  static constexpr int kBins = 4096;     // the distance remembered: 40.96 m
  /// The lap is measured only where the heading turned at least this much (1/m, a radius of
  /// 0.5 m) over the last 14 cm: there the bin a full turn back is sharply placed.
  static constexpr double kTurningCurvature1pm = 2.0;
  /// straight() reads the heading's turn over ±kWindowBins around each bin (±7 cm).
  static constexpr int kWindowBins = 7;
  /// A heading turn of more than π/2 within this many bins (5 cm) is a reversal: the record
  /// starts again (lap_m() 0 until a full turn more).
  static constexpr int kReversalBins = 5;
  /// A bin's heading is the direction of the chord between the positions ±this many bins
  /// away (±4 cm), so it is known kChordBins bins behind the newest position.
  static constexpr int kChordBins = 4;
  /// The forecast reads the lap before at the bin whose position is nearest the newest one,
  /// searched within ±this many bins (±20 cm) of a lap_m() back: the distance run is the
  /// integral of the predicted speed, which wanders (±30 % within a second at 10 cm/s in the
  /// render mode), so a lap of it drifts by centimetres against the path; the position does not.
  static constexpr int kAnchorBins = 20;
  /// A path whose tangent turns by 0 a lap (a figure-eight) never has a bin a full turn back:
  /// its lap is where the newest position comes back within kReturnM of one at least
  /// kMinLapBins back, running the same way (unwrapped heading within kReturnHeadingRad).
  static constexpr double kReturnM = 0.015;
  static constexpr double kReturnHeadingRad = 0.5;
  static constexpr int kMinLapBins = 50;

  /// One prediction at `tracked_m` (non-decreasing from call to call) at (x_m, y_m) in the
  /// table plane. A bin's position is the mean of the predictions that fell into it; bins
  /// skipped since the last call take this call's position; a non-finite argument is ignored.
  void add(double tracked_m, double x_m, double y_m);

  /// The distance of the last full turn of the heading (m): from the newest bin back to the
  /// newest bin whose unwrapped heading differs from the newest by at least 2π, measured at
  /// the last bin written while the heading turned (kTurningCurvature1pm); where no bin is a
  /// full turn away, back to where the position came back (kReturnM); 0 until there is one
  /// (the first lap, and after a reversal).
  double lap_m() const;

  /// Whether every bin of [d0_m, d1_m] (distances run, d0 ≤ d1, future ones allowed) one lap
  /// earlier lay on a straight: the heading turned by at most max_curvature_1pm × 14 cm over
  /// the 14 cm around it. "One lap earlier" is anchored at the newest position (kAnchorBins).
  /// False while there is no lap or when a bin needed is not remembered.
  bool straight(double d0_m, double d1_m, double max_curvature_1pm) const;

  /// The least x ≥ 0 (to a bin) for which [d_m + x, d_m + x + length_m] is straight(), within
  /// one lap ahead; +∞ when none is (or there is no lap).
  double distance_to_straight(double d_m, double length_m, double max_curvature_1pm) const;

 private:
  std::int64_t bin_of(double d_m) const;
  /// Position bin `b` is complete: its chord heading kChordBins back can be written, and the
  /// anchor moves to it.
  void position_done(std::int64_t b);
  void anchor(std::int64_t b);
  /// Heading bin `b` (the next after newest_) is written: reversal and lap.
  void add_heading(std::int64_t b, double heading_rad);
  /// The unwrapped heading's turn across ±kWindowBins of heading bin k (both ends remembered:
  /// the caller checks).
  double turn_across(std::int64_t k) const;
  /// The lap of a path that turns by 0 a lap, from the newest heading bin's position.
  void lap_by_position();
  /// Whether the heading turns at bin k at least as a kTurningCurvature1pm bend would.
  bool turning_at(std::int64_t k) const;

  // Positions: the newest bin's running sum, and the complete bins.
  std::array<double, kBins> x_{}, y_{};
  std::int64_t pos_newest_ = -1;  // the bin being summed; −1: none yet
  std::int64_t pos_oldest_ = 0;   // the oldest position bin of the current record
  double sum_x_ = 0.0, sum_y_ = 0.0;
  int sum_n_ = 0;
  // Headings, per bin, unwrapped from the record's first heading on.
  std::array<double, kBins> unwrapped_{};
  std::int64_t newest_ = -1;      // the newest heading bin written; −1: none
  std::int64_t oldest_ = 0;       // the oldest heading bin still remembered
  std::int64_t lap_bins_ = 0;     // lap_m() in bins, found when a bin is written
  std::int64_t anchor_bins_ = 0;  // the newest position bin less its nearest a lap before
};

}  // namespace trackgrasp::control
