// Injected faults (ArmRunConfig::faults, `sim.faults`): each one does what it says and is
// counted; faults have their own random stream, so enabling one leaves the pixel noise alone.
#include <gtest/gtest.h>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

ArmRunResult run_with(const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"duration=6"};
  all.insert(all.end(), sets.begin(), sets.end());
  return run_arm(load_sim_scenario("default", all).run);
}

TEST(Faults, FrameDropsAndOutliersAreCountedAtTheirRate) {
  const ArmRunResult d = run_with({"sim.faults.frame_drop_probability=0.25"});
  const double cycles = 6 * 60 + 1 - 15;  // readouts
  EXPECT_NEAR(double(d.summary.frames_dropped) / cycles, 0.25, 0.06);
  int missing = 0;
  for (const ArmRow& r : d.rows) missing += r.capture_t_s >= 0 && r.uv_px[0] < 0;
  EXPECT_EQ(std::uint64_t(missing), d.summary.frames_dropped);
  const ArmRunResult o = run_with({"sim.faults.outlier_probability=0.1"});
  EXPECT_NEAR(double(o.summary.outliers) / (2 * cycles), 0.1, 0.04);
}

TEST(Faults, TheirOwnRandomStreamLeavesTheCleanCyclesAlone) {
  const ArmRunResult clean = run_with({});
  const ArmRunResult dropped = run_with({"sim.faults.frame_drop_probability=0.2"});
  // Up to the first dropped frame the measurements are bit-identical.
  std::size_t i = 15;  // the first readout
  for (; i < clean.rows.size() && dropped.rows[i].uv_px[0] >= 0; ++i)
    ASSERT_EQ(clean.rows[i].uv_px, dropped.rows[i].uv_px) << i;
  EXPECT_GT(i, 15u);
  EXPECT_LT(i, clean.rows.size());
}

TEST(Faults, ADistractorPullsTheCentroidsOnlyWhileActive) {
  // No search window (vision.window_radius_m 0): the whole image counts, so every active
  // cycle is pulled.
  const ArmRunResult clean = run_with({"vision.window_radius_m=0"});
  const ArmRunResult d =
      run_with({"vision.window_radius_m=0",
                "sim.faults.distractor={weight: 0.3, start_s: 2, duration_s: 1}"});
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    const double tc = d.rows[i].capture_t_s;
    if (tc < 0) continue;
    const bool active = tc >= 2.0 && tc < 3.0 - 1e-9;
    if (tc < 2.0) {
      EXPECT_EQ(d.rows[i].uv_px, clean.rows[i].uv_px);
    }
    if (active) {
      EXPECT_GT(std::abs(d.rows[i].uv_px[0] - clean.rows[i].uv_px[0]), 1.0) << tc;
    }
  }
  EXPECT_EQ(d.summary.distractor_cycles, 60u);
}

TEST(Faults, ADistractorCountsOnlyInsideTheSearchWindow) {
  // With the default window (a capsule round the prediction, from the 10th measurement on),
  // switched on after the acquisition: a distractor far off the track never reaches the
  // centroids (the run is the clean one bit for bit), one circling on the near straight does
  // whenever the train passes it. (Active from t = 0, the far one spoils the acquisition —
  // no window yet — and keeps the host from ever settling: 196 of 346 readouts.)
  const auto with = [](const char* centre) {
    return run_with({std::string("sim.faults.distractor={weight: 0.3, start_s: 1, duration_s: "
                                 "60, radius_m: 0.05, centre_W: ") +
                     centre + "}"});
  };
  const ArmRunResult clean = run_with({});
  const ArmRunResult far = with("[1.3, 0.7, 0.02]");
  const ArmRunResult near = with("[0.43, 0.0, 0.02]");
  EXPECT_EQ(far.summary.distractor_cycles, 0u);
  for (std::size_t i = 0; i < clean.rows.size(); ++i)
    ASSERT_EQ(far.rows[i].uv_px, clean.rows[i].uv_px) << i;
  EXPECT_GT(near.summary.distractor_cycles, 30u);
  EXPECT_LT(near.summary.distractor_cycles, 6u * 60u - 60u - 100u);  // not all of the 5 s
}

TEST(Faults, LinkBurstsDropAndCorruptAndStallsHoldThePackets) {
  const ArmRunResult b =
      run_with({"sim.faults.link_bursts=[{start_s: 1, duration_s: 2, drop_probability: 0.5, "
                "corrupt_probability: 0.5}]"});
  EXPECT_GT(b.summary.burst_dropped, 30u);
  EXPECT_GT(b.summary.burst_corrupted, 15u);
  EXPECT_GE(b.summary.packets_rejected, b.summary.burst_corrupted * 9 / 10);  // the CRC
  EXPECT_GE(b.summary.packets_lost, b.summary.burst_dropped);
  const ArmRunResult s = run_with({"sim.faults.stalls=[{start_s: 2, duration_s: 1}]"});
  EXPECT_EQ(s.summary.packets_lost, 0u);  // a stall delays, loses nothing
  // Delayed packets arrive after the undelayed ones sent when the burst ends: those are stale
  // and the receiver rejects them as out of order — at most 0.2 s of packets, none dropped.
  const ArmRunResult delay =
      run_with({"sim.faults.link_bursts=[{start_s: 1, duration_s: 1, extra_latency_s: 0.2}]"});
  EXPECT_EQ(delay.summary.burst_dropped, 0u);
  EXPECT_GT(delay.summary.packets_lost, 0u);
  EXPECT_LE(delay.summary.packets_lost, 13u);
  EXPECT_EQ(delay.summary.packets_lost, delay.summary.packets_rejected);
}

TEST(Faults, BadFaultValuesNameTheKey) {
  const auto error_of = [](const std::string& set) {
    try {
      load_sim_scenario("default", {set});
    } catch (const core::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("sim.faults.outlier_probability=1.5").find("sim.faults.outlier_probability"),
            std::string::npos);
  EXPECT_NE(error_of("sim.faults.stalls=[{start_s: 1}]").find("sim.faults.stalls[0]"),
            std::string::npos);
  EXPECT_NE(error_of("sim.faults.distracter={}").find("distractor"), std::string::npos);
  EXPECT_NE(error_of("sim.faults.link_bursts=[{start_s: 1, duration_s: 1, drop: 1}]")
                .find("drop_probability"),
            std::string::npos);
}

TEST(Faults, AStallDuringTheInterceptAbortsItAndTheRetryGraspsWithoutAViolation) {
  // The trajectory generator's input stalls for 1 s from 0.1 s into the intercept (found by a
  // clean run of the same seed): the estimate coasts, the schema aborts as soon as it runs
  // abort_coast_s past the newest setpoint, climbs back to the hover, and grasps once setpoints
  // flow again. Over seeds 1–6 every run aborted "not trusted" and no safety invariant broke;
  // most grasped on the retry.
  int grasped = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    const std::string s = "seed=" + std::to_string(seed);
    const double t_i = run_arm(load_sim_scenario("default", {s}).run).summary.time_to_intercept_s;
    ASSERT_GT(t_i, 0.0) << seed;
    const ArmRunResult r = run_arm(
        load_sim_scenario("default", {s, "sim.faults.stalls=[{start_s: " +
                                             std::to_string(t_i + 0.1) + ", duration_s: 1.0}]"})
            .run);
    bool aborted_untrusted = false;
    for (const ArmTransition& tr : r.transitions)
      aborted_untrusted |= tr.to == "ABORT" && tr.reason.find("not trusted") != std::string::npos;
    EXPECT_TRUE(aborted_untrusted) << seed;
    EXPECT_EQ(r.summary.safety.violations(), 0u) << seed << ": " << r.summary.safety.first;
    grasped += r.summary.success;
  }
  EXPECT_GE(grasped, 4);
}

}  // namespace
}  // namespace trackgrasp::sim
