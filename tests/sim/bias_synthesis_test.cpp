// The render mode's bias synthesis (ArmRunConfig::bias_synthesis, docs/render_vision.md): the
// host renders its own model of the scene with the train where it predicts it and subtracts
// the error of that synthetic point from the real measurement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "support/test_support.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

struct MeasuredError {
  int n = 0;
  std::uint64_t rows_corrected = 0;
  double vertical_mean_mm = 0.0, xy_rms_mm = 0.0;
};

// The measurements against the truth at their capture, from `from_s` on (the arm parked).
MeasuredError measured_error(const ArmRunResult& r, double from_s) {
  MeasuredError e;
  double vz = 0.0, xy2 = 0.0;
  for (const ArmRow& row : r.rows) {
    e.rows_corrected += row.bias_valid;
    if (!row.measured || row.capture_t_s < from_s) continue;
    const core::Vec3 d = row.measured_W - row.truth_at_capture_W;
    vz += 1e3 * d.z();
    xy2 += 1e6 * d.head<2>().squaredNorm();
    ++e.n;
  }
  if (e.n > 0) {
    e.vertical_mean_mm = vz / e.n;
    e.xy_rms_mm = std::sqrt(xy2 / e.n);
  }
  return e;
}

// Parked beside the track (scenarios/render.yaml), the rendered points lie 13–19 mm below the
// train's centre; the synthetic train shows the same, and subtracting it takes that away. The
// XY error must not grow (measured over 14 s, seeds 1–5: 14.7–14.8 → 12.5–13.6 mm RMS).
TEST(BiasSynthesis, TheSyntheticTrainsErrorIsSubtractedAndTakesTheVerticalBiasAway) {
  const auto run = [](bool on) {
    ArmRunConfig c =
        load_sim_scenario(testing::repo_scenario("render.yaml").string(), {"duration=5"}).run;
    c.bias_synthesis = on;
    return run_arm(c);
  };
  const ArmRunResult off = run(false), on = run(true);
  const MeasuredError e_off = measured_error(off, 1.5), e_on = measured_error(on, 1.5);
  ASSERT_GT(e_off.n, 150);
  ASSERT_GT(e_on.n, 150);
  EXPECT_EQ(off.summary.bias_corrected, 0u);
  EXPECT_EQ(e_off.rows_corrected, 0u);
  // Nearly every measurement once the window is on (the synthetic readout needs its frames).
  EXPECT_GT(on.summary.bias_corrected, static_cast<std::uint64_t>(0.9 * e_on.n));
  EXPECT_EQ(e_on.rows_corrected, on.summary.bias_corrected);
  EXPECT_LT(e_off.vertical_mean_mm, -8.0) << "the rendered point's known vertical bias";
  EXPECT_LT(std::abs(e_on.vertical_mean_mm), 0.4 * std::abs(e_off.vertical_mean_mm));
  EXPECT_LT(e_on.xy_rms_mm, 1.1 * e_off.xy_rms_mm);
  // The scene model is a second source with its own sensor noise: deterministic all the same.
  const MeasuredError again = measured_error(run(true), 1.5);
  EXPECT_EQ(again.n, e_on.n);
  EXPECT_EQ(again.xy_rms_mm, e_on.xy_rms_mm);
}

}  // namespace
}  // namespace trackgrasp::sim
