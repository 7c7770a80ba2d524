// The closed loop on any path (issue 22, DESIGN §11): an open path ends the run when the train
// stops at its end; a track out of the arm's reach is an error naming the first arc length;
// the time from the host's first measurement to the closure is recorded.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

TEST(Paths, AnOpenPathEndsTheRunWhenTheTrainStopsAtItsEnd) {
  const SimScenario s = load_sim_scenario(testing::repo_scenario("conveyor.yaml").string());
  ArmRunConfig c = s.run;
  c.duration_s = 30.0;  // longer than the path: the end, not the duration, stops the run
  const ArmRunResult r = run_arm(c);
  EXPECT_TRUE(r.summary.train_at_end);
  const double length = world::Track(c.world.track).length_m();
  // The train runs the path at 20 cm/s from s = 0: the last row is at its end.
  ASSERT_FALSE(r.rows.empty());
  EXPECT_NEAR(r.rows.back().t_s, length / 0.2, 0.05);
  if (!r.summary.success) {
    EXPECT_FALSE(r.summary.failure_reason.empty());
  }
  EXPECT_EQ(r.summary.safety.violations(), 0u);
}

TEST(Paths, ATrackOutOfReachIsAnErrorNamingTheFirstArcLength) {
  ArmRunConfig c;
  c.world.track.centre_W.x() = 0.9;  // the stadium pushed 0.32 m away from the robot
  try {
    run_arm(c);
    FAIL() << "accepted";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "world.track");
    EXPECT_EQ(e.field().rfind("s = ", 0), 0u) << e.field();
    EXPECT_NE(e.expected().find("from axis 1"), std::string::npos) << e.expected();
  }
}

TEST(Paths, EveryRandomSeedDrawsATrackThatPassesTheLoopsReachCheck) {
  // The random layout's draw stays in the tool's reach over the table (world's
  // tool_reach_region); the loop checks the same workspace at 1 cm before a run. Seeds 2, 4, 5
  // and 6 drew tracks that came within 0.36 m of axis 1 before the region was part of the draw
  // (tests/world/path_test.cpp checks more seeds against the region itself).
  for (const int seed : {1, 2, 4, 5, 6}) {
    SCOPED_TRACE(seed);
    SimScenario s = load_sim_scenario(
        testing::repo_scenario("random.yaml").string(),
        {"world.track.random.seed=" + std::to_string(seed), "sim.duration_s=0.05"});
    EXPECT_NO_THROW(run_arm(s.run));
  }
}

TEST(Paths, EveryShippedLayoutIsInReachAndTheTimeToClosureIsRecorded) {
  for (const char* name : {"eased", "figure8", "kidney", "random"}) {
    const SimScenario s =
        load_sim_scenario(testing::repo_scenario(std::string(name) + ".yaml").string());
    const ArmRunResult r = run_arm(s.run);
    EXPECT_TRUE(r.summary.success) << name << ": " << r.summary.failure_reason;
    EXPECT_FALSE(r.summary.train_at_end) << name;
    ASSERT_GE(r.summary.first_measurement_s, 0.0) << name;
    EXPECT_NEAR(r.summary.time_to_closure_s,
                r.summary.time_of_closure_s - r.summary.first_measurement_s, 1e-12)
        << name;
  }
}

TEST(Paths, OnAFigureEightTheFirstSightSetPlansItsContactOntoAStraightOfTheRecordedLap) {
  // The figure-eight's tangent turns by 0 a lap; its lap record is found from the position
  // (control/lap_record.hpp), so once a lap is recorded the contact falls on a straight. Seed
  // 1001 at 20 cm/s (a tuning seed): without the plan the jaws close on a bend's exit, where
  // the host's heading lags, and a finger hits the train.
  std::vector<std::string> set =
      parameter_set_overrides(testing::repo_scenario("params/first_sight.yaml").string());
  set.emplace_back("speed=0.2");
  set.emplace_back("seed=1001");
  const std::string figure8 = testing::repo_scenario("figure8.yaml").string();
  const ArmRunResult planned = run_arm(load_sim_scenario(figure8, set).run);
  EXPECT_TRUE(planned.summary.success) << planned.summary.failure_reason;
  EXPECT_LT(std::abs(planned.summary.closure_cross_mm), 5.0);
  const std::vector<std::string> no_plan = {"control.grasp.straight_curvature_1pm=0"};
  set.insert(set.end(), no_plan.begin(), no_plan.end());
  const ArmRunResult anywhere = run_arm(load_sim_scenario(figure8, set).run);
  EXPECT_FALSE(anywhere.summary.success) << "the plan is what makes this seed's grasp";
}

}  // namespace
}  // namespace trackgrasp::sim
