#pragma once
// `best`'s tuned constants (private to tracking/): the values of the filter that were chosen by
// closed-loop grasp counts over seeds rather than derived, in one named set, each with the
// evaluation that chose it. They are not scenario keys: changing one is a new set, evaluated
// again. The rest of best_filter.cpp's constants are structural (spacings, windows, counts
// derived from the 60 Hz rate) and stay where they are used.
//
// Evaluations (tuning seeds; the acceptance figures of README and tests/sim/headline_slow_test.cpp
// are over seeds 1–100, which overlap these tuning seeds — the held-out check on seeds 101–130
// is in docs/tracking.md, "Tuned constants"):
//   E1  the render mode's closed loop at 20 cm/s, seeds 1–6, grasps counted
//       (`trackgrasp sweep --scenario scenarios/render.yaml --vary speed=0.2 --seeds 6`, with the
//       constant changed in the source; 2026-12-17, docs/journal/2026-12-24-best-filter.md);
//   E2  offline coasts of 2 s cut into parked render runs at 10 / 20 / 30 cm/s, the coast's
//       error compared (the same journal);
//   E3  the render mode's closed loop with the contact planned onto straights, 30 seeds at
//       20 and 30 cm/s (`--vary speed=0.2,0.3 --seeds 30`;
//       docs/journal/2026-12-24-render-vision.md).

#include <numbers>

namespace trackgrasp::tracking::detail {

struct BestTuning {
  /// A node's starting weight in the path's refinement and the along-track map: the first
  /// lap's innovations (10–15 mm of render noise each) move it slowly. Dimensionless (a count
  /// of measurements), [1, kMaxNodeWeight]. E1: 1 and 10 both 3/6 grasped; 10 also kept the
  /// 1 px oval test's 0.35 s error at 4.3–4.9 mm (1: 4.6–6.3 mm).
  double along_start_weight;
  /// The clock filter's process noise at a near-constant speed, m²/s³, > 0. E1: 1e-7 3/6,
  /// 1e-8 4/6 grasped.
  double clock_q;
  /// The coast's phase: the weight of a new clock innovation in its running mean, (0, 1]
  /// (0.05: ~0.3 s at 60 Hz). E2: 1/60 and 0.05 the same at 20 and 30 cm/s, 0.05 the least
  /// error at 10 cm/s.
  double coast_phase_average;
  /// On a straight, the path's tangent is read over ± this (m; elsewhere ± 0.07 m). E3: ±0.15 m
  /// within 4° grasped 23 / 29 of 30 at 20 / 30 cm/s against 20 / 27 with ±0.07 m everywhere.
  double straight_tangent_half_m;
  /// A stretch is a straight when the long chord's two halves are within this (rad). E3.
  double straight_chord_rad;
};

/// The set in use (chosen 2026-12-17 to 2026-12-20 by E1–E3).
inline constexpr BestTuning kBestTuning{
    .along_start_weight = 10.0,
    .clock_q = 1e-8,
    .coast_phase_average = 0.05,
    .straight_tangent_half_m = 0.15,
    .straight_chord_rad = 4.0 * std::numbers::pi / 180.0,
};

}  // namespace trackgrasp::tracking::detail
