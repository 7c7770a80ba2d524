// The render mode's bias calibration (ArmRunConfig::bias_synthesis, docs/render_vision.md):
// once it has tracked bias_calibrate_after_m of path the host runs a synthetic train along its
// own forecast through its model of the scene, maps the synthetic point's error per place, and
// subtracts the map's value from each real measurement from then on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "support/parameter_sets.hpp"
#include "support/test_support.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

struct MeasuredError {
  int n = 0;
  int corrected = 0;                 // of those, rows whose measurement the map corrected
  std::uint64_t rows_corrected = 0;  // the whole run
  double first_corrected_s = -1.0;   // the capture time of the first corrected row
  double vertical_mean_mm = 0.0, xy_rms_mm = 0.0;
};

// The measurements against the truth at their capture, from `from_s` on (the arm parked).
MeasuredError measured_error(const ArmRunResult& r, double from_s) {
  MeasuredError e;
  double vz = 0.0, xy2 = 0.0;
  for (const ArmRow& row : r.rows) {
    e.rows_corrected += row.bias_valid;
    if (row.bias_valid && e.first_corrected_s < 0.0) e.first_corrected_s = row.capture_t_s;
    if (!row.measured || row.capture_t_s < from_s) continue;
    const core::Vec3 d = row.measured_W - row.truth_at_capture_W;
    vz += 1e3 * d.z();
    xy2 += 1e6 * d.head<2>().squaredNorm();
    e.corrected += row.bias_valid;
    ++e.n;
  }
  if (e.n > 0) {
    e.vertical_mean_mm = vz / e.n;
    e.xy_rms_mm = std::sqrt(xy2 / e.n);
  }
  return e;
}

// The render scenario as it ran with the oracles (scenarios/params/render_oracles.yaml: the
// rendered ego mask, the synthetic lap; the honest bias model off), then `sets`.
std::vector<std::string> with_oracles(const std::vector<std::string>& sets) {
  return testing::with_parameter_set("render_oracles.yaml", sets);
}

// Parked beside the track (scenarios/render.yaml at 30 cm/s: 2 m tracked at ~7 s), the rendered
// points lie 11 mm below the train's centre and 12 mm off it in the table plane (RMS); the
// map takes the vertical bias away and a third of the XY error (measured, seed 1, 10–20 s:
// XY 12.3 → 8.5 mm RMS, vertical mean −11.4 → −0.2 mm).
TEST(BiasSynthesis, TheCalibrationLapTakesTheRenderedPointsRepeatingErrorAway) {
  const auto run = [](bool on) {
    ArmRunConfig c = load_sim_scenario(testing::repo_scenario("render.yaml").string(),
                                       with_oracles({"duration=11", "speed=0.3"}))
                         .run;
    c.bias_synthesis = on;
    return run_arm(c);
  };
  const ArmRunResult off = run(false), on = run(true);
  constexpr double kFromS = 8.0;  // after the calibration
  const MeasuredError e_off = measured_error(off, kFromS), e_on = measured_error(on, kFromS);
  ASSERT_GT(e_off.n, 150);
  ASSERT_GT(e_on.n, 150);
  EXPECT_EQ(off.summary.bias_corrected, 0u);
  EXPECT_EQ(e_off.rows_corrected, 0u);
  EXPECT_EQ(e_on.rows_corrected, on.summary.bias_corrected);
  // Nothing is corrected before the host has tracked 2 m (0.3 s warm-up + 6.7 s), nearly
  // every measurement after the calibration (the map covers the path the train runs).
  EXPECT_GT(e_on.first_corrected_s, 6.5);
  EXPECT_LT(e_on.first_corrected_s, kFromS);
  EXPECT_GT(e_on.corrected, static_cast<int>(0.95 * e_on.n));
  EXPECT_LT(e_off.vertical_mean_mm, -8.0) << "the rendered point's known vertical bias";
  EXPECT_LT(std::abs(e_on.vertical_mean_mm), 0.3 * std::abs(e_off.vertical_mean_mm));
  EXPECT_LT(e_on.xy_rms_mm, 0.85 * e_off.xy_rms_mm);
  // The scene model is a second source with its own sensor noise: deterministic all the same.
  const MeasuredError again = measured_error(run(true), kFromS);
  EXPECT_EQ(again.n, e_on.n);
  EXPECT_EQ(again.xy_rms_mm, e_on.xy_rms_mm);
}

// The honest host's own calibration scene (sim.bias_model: host::TrainModelScene, a box of the
// train's size through its calibrated rig; no oracle): the same lap, the same map, and from
// then on the measurements nearer the truth with no oracle in the summary (measured, seed 1,
// 8–11 s: XY 10.8 → 7.5 mm RMS, vertical mean −15.6 → −7.2 mm).
TEST(BiasSynthesis, TheHostsOwnTrainModelTakesTheErrorDownWithNoOracle) {
  const auto run = [](bool model) {
    ArmRunConfig c =
        load_sim_scenario(testing::repo_scenario("render.yaml").string(),
                          with_oracles({"duration=11", "speed=0.3", "oracle.ego_render=false",
                                        "oracle.bias_synthesis=false"}))
            .run;
    c.bias_model = model;
    return run_arm(c);
  };
  const ArmRunResult off = run(false), on = run(true);
  constexpr double kFromS = 8.0;
  const MeasuredError e_off = measured_error(off, kFromS), e_on = measured_error(on, kFromS);
  ASSERT_GT(e_off.n, 150);
  ASSERT_GT(e_on.n, 150);
  EXPECT_TRUE(on.summary.oracles.empty());
  EXPECT_EQ(e_off.rows_corrected, 0u);
  EXPECT_GT(e_on.corrected, static_cast<int>(0.95 * e_on.n));
  EXPECT_GT(e_on.first_corrected_s, 6.5);
  EXPECT_LT(e_on.xy_rms_mm, e_off.xy_rms_mm);  // gcc Release 10.8 → 7.5, clang ASan 9.3 → 8.3
  EXPECT_LT(std::abs(e_on.vertical_mean_mm), 0.6 * std::abs(e_off.vertical_mean_mm));
}

// A slow train (10 cm/s: 0.7 px per temporal pair) through the honest set
// (scenarios/params/honest_host.yaml): the model's pixels point-sampled, as the cameras'
// frames are (their edges are hard), and half of each point's height error taken off along
// its line of sight. Against the model with 4 x 4 coverage samples, whose sub-pixel edges stay
// under the PIPE's threshold at that speed and flicker, the corrected points lie nearer the truth
// (measured, seed 1, 24–28 s: XY 26.8 → 17.3 mm RMS).
TEST(BiasSynthesis, ForASlowTrainTheHonestSetCorrectsBetterThanCoverageSamples) {
  const auto run = [](int samples, const char* share) {
    ArmRunConfig c =
        load_sim_scenario(testing::repo_scenario("render.yaml").string(),
                          {"duration=28", "speed=0.1", "oracle.ego_render=false",
                           "oracle.bias_synthesis=false", "sim.bias_model=true",
                           "sim.altitude=track", std::string("sim.altitude_sight_share=") + share,
                           "sim.bias_model_samples=" + std::to_string(samples)})
            .run;
    return run_arm(c);
  };
  constexpr double kFromS = 24.0;
  const MeasuredError coverage = measured_error(run(4, "0"), kFromS);
  const MeasuredError honest = measured_error(run(1, "0.5"), kFromS);
  ASSERT_GT(coverage.corrected, 100);
  ASSERT_GT(honest.corrected, 100);
  EXPECT_LT(honest.xy_rms_mm, 0.8 * coverage.xy_rms_mm);
}

}  // namespace
}  // namespace trackgrasp::sim
