// The closed loop as `trackgrasp sim` runs it (scenario → run_arm → files): determinism of the
// written files, one row per vision cycle, dropouts, one seed varying every random source.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/test_support.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

namespace fs = std::filesystem;

TEST(SimLoop, TheSameScenarioAndSeedWriteIdenticalFiles) {
  const fs::path dir = testing::make_scratch_dir("sim_loop_det");
  const SimScenario s = load_sim_scenario("default", {"duration=9"});
  write_arm_run(run_arm(s.run), dir / "a");
  write_arm_run(run_arm(s.run), dir / "b");
  for (const char* f : {"summary.json", "timeseries.csv", "transitions.csv"}) {
    const std::string a = testing::read_file_bytes(dir / "a" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, testing::read_file_bytes(dir / "b" / f)) << f;
  }
  // Another seed changes the noise, hence the files.
  const SimScenario s2 = load_sim_scenario("default", {"duration=9", "seed=2"});
  write_arm_run(run_arm(s2.run), dir / "c");
  EXPECT_NE(testing::read_file_bytes(dir / "a" / "timeseries.csv"),
            testing::read_file_bytes(dir / "c" / "timeseries.csv"));
  fs::remove_all(dir);
}

TEST(SimLoop, OneRowPerVisionCycleWithTheLatencyAndTheGraspOnTheDefault) {
  const SimScenario s = load_sim_scenario("default", {"duration=16"});
  const ArmRunResult r = run_arm(s.run);
  ASSERT_EQ(r.rows.size(), 16u * 60u + 1u);
  EXPECT_LT(r.rows[14].capture_t_s, 0.0);  // the pipe is filling
  ASSERT_GE(r.rows[15].capture_t_s, 0.0);
  EXPECT_NEAR(r.rows[15].t_s - r.rows[15].capture_t_s, 0.25, 1e-9);
  int measured = 0;
  for (const ArmRow& row : r.rows) measured += row.measured;
  EXPECT_EQ(measured, static_cast<int>(r.rows.size()) - 15);
  EXPECT_TRUE(r.summary.success) << r.summary.failure_reason;
  EXPECT_LT(std::abs(r.summary.closure_cross_mm), 10.0);  // the paper's subcentimetre
  EXPECT_GT(r.summary.time_to_intercept_s, 0.0);
}

TEST(SimLoop, ADropoutRemovesTheMeasurementsItCoversAndTheLoopCoasts) {
  const SimScenario s =
      load_sim_scenario("default", {"duration=6",
                                    "sim.dropouts=[{start_s: 2, duration_s: 0.5}, "
                                    "{start_s: 4, duration_s: 0.5, camera: 0}]"});
  const ArmRunResult r = run_arm(s.run);
  int gap = 0, one_camera = 0;
  for (const ArmRow& row : r.rows) {
    if (row.capture_t_s >= 2.0 && row.capture_t_s < 2.5 - 1e-9) {
      EXPECT_FALSE(row.measured) << row.capture_t_s;
      EXPECT_LT(row.uv_px[0], 0.0);
      ++gap;
    }
    if (row.capture_t_s >= 4.0 && row.capture_t_s < 4.5 - 1e-9) {
      EXPECT_FALSE(row.measured);
      EXPECT_LT(row.uv_px[0], 0.0);  // camera 0 blind
      EXPECT_GE(row.uv_px[2], 0.0);  // camera 1 still sees
      ++one_camera;
    }
  }
  EXPECT_EQ(gap, 30);
  EXPECT_EQ(one_camera, 30);
  // Through the gap the host keeps sending its filter's predictions.
  int sent_in_gap = 0;
  for (const ArmRow& row : r.rows)
    if (row.capture_t_s >= 2.1 && row.capture_t_s < 2.4) sent_in_gap += row.sent;
  EXPECT_GT(sent_in_gap, 10);
}

TEST(SimLoop, TheRunSeedVariesTheLinkToo) {
  const auto dropped = [](const char* seed) {
    const SimScenario s =
        load_sim_scenario("default", {"duration=4", "control.link.drop_probability=0.3", seed});
    return run_arm(s.run).summary.packets_dropped;
  };
  const auto a = dropped("seed=1"), b = dropped("seed=2");
  EXPECT_GT(a, 0u);
  EXPECT_NE(a, b);
  EXPECT_EQ(a, dropped("seed=1"));
}

}  // namespace
}  // namespace trackgrasp::sim
