// `trackgrasp arm` (sim/arm_run.hpp): the whole arm side — link, trajectory generator, grasp
// schema, IK, servos, gripper — on the default world and on a start in the bend.
#include "trackgrasp/sim/arm_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "support/test_support.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {
namespace {

/// The paper's schema: open-loop INTERCEPT and GRASP, INTERCEPT as soon as tracking is stable,
/// and the first hover commanded at once.
ArmRunConfig paper_schema() {
  ArmRunConfig c;
  c.control.grasp.closed_loop_intercept = false;
  c.control.grasp.min_track_m = 0.0;
  c.control.grasp.approach_s = 0.0;
  return c;
}

TEST(ArmRun, DefaultWorldRunsEveryMotorProgramInOrderAndLifts) {
  const ArmRunResult r = run_arm(paper_schema());
  const std::vector<std::string> want = {"ACQUIRE", "TRACK", "INTERCEPT", "GRASP", "LIFT", "DONE"};
  ASSERT_EQ(r.transitions.size(), want.size() - 1);
  for (std::size_t i = 0; i + 1 < want.size(); ++i) {
    EXPECT_EQ(r.transitions[i].from, want[i]);
    EXPECT_EQ(r.transitions[i].to, want[i + 1]);
  }
  const ArmSummary& s = r.summary;
  EXPECT_TRUE(s.intercepted && s.closed && s.schema_done);
  // The intercept spans the straight-to-bend junction: the open-loop move (the paper's) aims
  // at where the train would be had it gone straight on, so it lands across the train (21 mm
  // measured) and a finger touches it as the train turns into the bend (before the tool
  // shaper the same move landed 7 mm across with the jaws 18° off): a failed grasp either way.
  EXPECT_FALSE(s.success);
  EXPECT_TRUE(s.failure_reason.find("deg off the train's axis") != std::string::npos ||
              s.failure_reason.find("a finger hit the train") != std::string::npos)
      << s.failure_reason;
  EXPECT_GT(std::abs(s.closure_cross_mm), 5.0);
  EXPECT_LT(std::abs(s.closure_cross_mm), 30.0);
  EXPECT_LT(std::abs(s.closure_vertical_mm), 5.0);
  EXPECT_LT(s.track_cross_rms_mm, 2.0);
  EXPECT_EQ(s.ik_failures, 0u);
  EXPECT_EQ(s.packets_accepted + s.packets_in_flight, s.packets_sent);  // nothing lost
  // Lifted: the tool ends 0.1 m above where the jaws closed.
  EXPECT_NEAR(r.rows.back().actual_tool_W.z(), 0.04 + 0.1, 0.005);
}

TEST(ArmRun, TheDefaultsGraspOnTheDefaultWorld) {
  const ArmSummary s = run_arm(ArmRunConfig{}).summary;
  EXPECT_TRUE(s.success) << s.failure_reason;
  EXPECT_LT(std::abs(s.closure_cross_mm), 5.0);
  EXPECT_LT(s.closure_jaw_error_deg, 5.0);
  // min_track_m: the train ran 2.5 m (12.5 s at 0.2 m/s) before the intercept.
  EXPECT_GT(s.time_to_intercept_s, 12.0);
}

TEST(ArmRun, InTheBendTheGraspIsWithinAMillimetreAndADegree) {
  ArmRunConfig c = paper_schema();
  c.world.train.s0_m = c.world.track.straight_m;  // the start of the first half circle
  const ArmSummary s = run_arm(c).summary;
  ASSERT_TRUE(s.success) << s.failure_reason;
  EXPECT_TRUE(s.lifted);
  EXPECT_LT(std::abs(s.closure_cross_mm), 2.0);
  EXPECT_LT(std::abs(s.closure_along_mm), 2.0);
  EXPECT_LT(std::abs(s.closure_vertical_mm), 2.0);
  EXPECT_LT(s.closure_jaw_error_deg, 1.0);
}

TEST(ArmRun, TheClosedLoopInterceptGraspsWhereTheOpenLoopOneMisses) {
  ArmRunConfig c = paper_schema();
  c.control.grasp.closed_loop_intercept = true;
  const ArmSummary s = run_arm(c).summary;
  EXPECT_TRUE(s.success) << s.failure_reason;
  EXPECT_LT(std::abs(s.closure_cross_mm), 2.0);
  EXPECT_LT(s.closure_jaw_error_deg, 5.0);
}

TEST(ArmRun, LossyLinkIsCountedAndTheGraspStillHappens) {
  ArmRunConfig c;
  c.world.train.s0_m = c.world.track.straight_m;
  c.control.link.drop_probability = 0.2;
  c.control.link.corrupt_probability = 0.05;
  c.control.link.jitter_s = 0.004;
  c.host_noise_m = 0.001;
  c.duration_s = 20.0;  // min_track_m: 2.5 m at 0.2 m/s before the intercept
  const ArmSummary s = run_arm(c).summary;
  EXPECT_NEAR(static_cast<double>(s.packets_dropped) / s.packets_sent, 0.2, 0.06);
  EXPECT_GT(s.packets_corrupted, 0u);
  EXPECT_GE(s.packets_rejected, s.packets_corrupted);  // corrupt ones, and late ones
  EXPECT_EQ(s.packets_accepted + s.packets_rejected + s.packets_in_flight,
            s.packets_sent - s.packets_dropped);
  EXPECT_TRUE(s.success) << s.failure_reason;
  EXPECT_LT(std::abs(s.closure_cross_mm), 10.0);
}

TEST(ArmRun, SameConfigSameBitsAndFilesAreWritten) {
  ArmRunConfig c;
  c.duration_s = 4.0;
  c.host_noise_m = 0.002;
  const ArmRunResult a = run_arm(c), b = run_arm(c);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(a.rows[i].actual_tool_W, b.rows[i].actual_tool_W);
    EXPECT_EQ(a.rows[i].q_actual, b.rows[i].q_actual);
  }
  const auto dir = testing::make_scratch_dir("arm_run") / "out";
  write_arm_run(a, dir);
  std::ifstream ts(dir / "timeseries.csv");
  std::string line;
  int lines = 0;
  while (std::getline(ts, line)) ++lines;
  EXPECT_EQ(lines, static_cast<int>(a.rows.size()) + 1);
  const auto j = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(j["lifted"].get<bool>(), a.summary.lifted);
  EXPECT_EQ(j["packets"]["sent"].get<std::uint64_t>(), a.summary.packets_sent);
  std::filesystem::remove_all(dir.parent_path());
}

TEST(ArmRun, BadConfigurationsNameTheField) {
  auto field_of = [](ArmRunConfig c) {
    try {
      run_arm(c);
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("no error");
  };
  ArmRunConfig c;
  c.duration_s = 0.0;
  EXPECT_EQ(field_of(c), "duration_s");
  c = {};
  c.host_noise_m = -1.0;
  EXPECT_EQ(field_of(c), "host_noise_m");
  c = {};
  c.control.gripper.closing_time_s = 0.3;  // the schema's close_s must match
  EXPECT_EQ(field_of(c), "close_s");
}

}  // namespace
}  // namespace trackgrasp::sim

namespace trackgrasp::sim {
namespace {

TEST(ArmRunModelVision, MeasurementsAreTheTrainTriangulatedAfterTheLatencyAndRunsRepeat) {
  ArmRunConfig c;
  c.vision = HostVision::kModel;
  c.duration_s = 6.0;
  c.pixel_noise_px = 0.0;
  const ArmRunResult a = run_arm(c);
  // Without pixel noise the measurement is the train's rail-top point of 15 cycles ago (the
  // newest vision cycle at or before the row), to the triangulation's rounding.
  const world::Track track(c.world.track);
  int checked = 0;
  for (const ArmRow& row : a.rows) {
    if (!row.measured) continue;
    const auto t = core::seconds_to_ticks(row.t_s);
    const auto vision_tick = t - t % core::kTicksPerCycle;
    const auto capture = vision_tick - 15 * core::kTicksPerCycle;
    const auto w = world::world_state_at(c.world, track, capture, world::ArmState{});
    EXPECT_LT((row.measured_W - w.train.X_WTrain.translation()).norm(), 1e-6) << row.t_s;
    ++checked;
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(a.summary.packets_sent, 5u * 60u - 20u);  // one per vision cycle after the latency
  c.pixel_noise_px = 0.5;
  const ArmRunResult b1 = run_arm(c), b2 = run_arm(c);
  ASSERT_EQ(b1.rows.size(), b2.rows.size());
  for (std::size_t i = 0; i < b1.rows.size(); ++i)
    EXPECT_EQ(b1.rows[i].actual_tool_W, b2.rows[i].actual_tool_W);
}

// Rates over seeds rather than pinned seeds: which seed fails moves with every change of a
// noise stream, the rate does not (seeds 1–20 at 20 cm/s, 0.5 px, best; measured 2026-12-15:
// closed loop 16/20, open loop 7/20 — sweeps of 100 seeds in docs/grasp_schema.md).
ArmRunConfig model_run(std::uint64_t seed) {
  ArmRunConfig c;
  c.vision = HostVision::kModel;
  c.duration_s = 30.0;
  c.seed = seed;
  return c;
}

TEST(ArmRunModelVision, TheClosedLoopInterceptGraspsMoreSeedsThanTheOpenLoop) {
  int closed = 0, open = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    ArmRunConfig c = model_run(seed);
    const ArmSummary s = run_arm(c).summary;
    closed += s.success;
    EXPECT_LT(s.host_prediction_rms_mm, 15.0) << seed;
    c.control.grasp.closed_loop_intercept = false;
    open += run_arm(c).summary.success;
  }
  EXPECT_GE(closed, 13);
  EXPECT_GT(closed, open);
}

// The q6 room gate, the start with q6's room in the turning direction and no limit half turn
// from INTERCEPT on: over 20 seeds the commanded q6 never swings during a grasp.
TEST(ArmRunModelVision, TheJawsNeverSwingHalfATurnDuringAGrasp) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const ArmRunResult r = run_arm(model_run(seed));
    EXPECT_EQ(r.summary.q6_limit_holds, 0u);
    double q6 = 0.0, largest = 0.0;
    bool have = false;
    for (const ArmRow& row : r.rows) {
      const bool grasping = row.state == "INTERCEPT" || row.state == "GRASP";
      if (grasping && have) largest = std::max(largest, std::abs(row.q_commanded[5] - q6));
      q6 = row.q_commanded[5];
      have = true;
    }
    EXPECT_LT(largest, 0.2);  // rad per vision cycle: following the heading, never a π swing
  }
}

// With the 1993 wrist handling (gate off, start nearest mid-range) q6 reaches its limit in
// some grasps and the forced half turn spoils them: fewer grasps over the same seeds.
TEST(ArmRunModelVision, WithoutTheQ6RoomGateLimitHalfTurnsSpoilGrasps) {
  int with_gate = 0, without = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    ArmRunConfig c = model_run(seed);
    with_gate += run_arm(c).summary.success;
    c.control.grasp.q6_room_gate = false;
    c.control.grasp.min_track_m = 0.0;
    c.start_q6_most_room = false;
    without += run_arm(c).summary.success;
  }
  EXPECT_GT(with_gate, without);
}

// The start pose's q6 (sim.start_q6): mid_range, for a path that may turn either way, starts
// within a quarter turn of q6's middle; most_room (the default, for a train that turns the
// jaws counter-clockwise) at the highest jaw-across equivalent that keeps 0.1 rad off the top.
TEST(ArmRunModelVision, TheStartQ6IsMidRangeOrHasTheMostRoomForACounterClockwiseTrack) {
  ArmRunConfig c = model_run(1);
  c.duration_s = 0.1;
  const double most_room = run_arm(c).rows.front().q_actual[5];
  c.start_q6_most_room = false;
  const double mid = run_arm(c).rows.front().q_actual[5];
  const double q6_max = control::kPuma560Joints[5].max_rad;
  EXPECT_LE(std::abs(mid), 0.5 * std::numbers::pi + 1e-9);
  EXPECT_GE(most_room, mid);
  EXPECT_LE(most_room, q6_max - 0.1);
  EXPECT_GT(most_room + std::numbers::pi, q6_max - 0.1);
  // Both are jaws across the same train: they differ by whole half turns.
  const double k = (most_room - mid) / std::numbers::pi;
  EXPECT_NEAR(k, std::round(k), 1e-6);
}

// Parked tracking (scenarios/render.yaml's strategy, here with the vision model): the arm
// waits, still, beside the table until the predictions are stable; the host drops the
// measurements only while the moving tool is near the train, and still grasps.
TEST(ArmRunModelVision, ParkedTrackingWaitsStillAndTheHostCoastsOnlyWhileTheArmMovesNearTheTrain) {
  ArmRunConfig c = model_run(1);
  c.start_tool_W = core::Vec3(0.25, -0.45, 0.3);
  c.control.grasp.park_until_stable = true;
  c.control.grasp.approach_s = 1.0;
  c.arm_coast_m = 0.3;
  const ArmRunResult r = run_arm(c);
  EXPECT_TRUE(r.summary.success) << r.summary.failure_reason;
  ASSERT_FALSE(r.transitions.empty());
  EXPECT_EQ(r.transitions[0].to, "TRACK");
  EXPECT_NE(r.transitions[0].reason.find("parked until stable"), std::string::npos);
  const core::Vec3 park = r.rows.front().actual_tool_W;
  EXPECT_LT((park - *c.start_tool_W).norm(), 1e-3);
  int parked_rows = 0, parked_measured = 0, intercept_rows = 0, intercept_measured = 0;
  std::uint64_t rows_dropped_for_the_arm = 0;
  for (const ArmRow& row : r.rows) {
    rows_dropped_for_the_arm += row.host_dropped == "arm";
    if (row.state == "INTERCEPT" && row.capture_t_s >= 0.0 && !row.measured) {
      EXPECT_EQ(row.host_dropped, "arm") << "intercepting, " << row.t_s;
    }
    if (row.state == "ACQUIRE") {
      ++parked_rows;
      parked_measured += row.measured;
      EXPECT_LT((row.actual_tool_W - park).norm(), 1e-3) << "parked, " << row.t_s;
    } else if (row.state == "INTERCEPT") {
      ++intercept_rows;
      intercept_measured += row.measured;
    }
  }
  // Parked: the train passes 0.3 m from the still tool and every cycle is measured (after
  // the latency); intercepting: none is.
  EXPECT_GT(parked_rows, 60 * 10);
  EXPECT_GT(parked_measured, parked_rows - 20);
  EXPECT_GT(intercept_rows, 20);
  EXPECT_EQ(intercept_measured, 0);
  EXPECT_GT(r.summary.arm_coasted, 60u);  // the approach, the hover and the intercept
  // Each drop is logged in its cycle's row (timeseries.csv's host_dropped).
  EXPECT_EQ(rows_dropped_for_the_arm, r.summary.arm_coasted);
  // The default (no coast) drops none: 10 s take the arm over the train.
  ArmRunConfig plain = model_run(1);
  plain.duration_s = 10.0;
  const ArmRunResult p = run_arm(plain);
  EXPECT_EQ(p.summary.arm_coasted, 0u);
  for (const ArmRow& row : p.rows) EXPECT_NE(row.host_dropped, "arm") << row.t_s;
  // A start off the table's footprint would be clamped (the arm would move): an error.
  c.start_tool_W = core::Vec3(0.2, -0.45, 0.3);
  try {
    run_arm(c);
    ADD_FAILURE() << "a start outside the workspace was accepted";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("start_tool_W"), std::string::npos) << e.what();
  }
}

TEST(ArmRunModelVision, AnUnknownFilterIsAnError) {
  ArmRunConfig c;
  c.vision = HostVision::kModel;
  c.filter = "kalmann";
  EXPECT_THROW(run_arm(c), core::Error);
}

}  // namespace
}  // namespace trackgrasp::sim
