// The README's headline figures, each as a check that fails when the claim breaks (issue 20).
// Labelled slow (ctest -L slow); CI runs them with every other test.
//   - model mode: ≥ 95 % grasped at 10, 20 and 30 cm/s over seeds 1–20, no safety violation
//     (the README's figure is 100 % over seeds 1–100; these are the first 20 of them);
//   - render mode (scenarios/render.yaml as committed: no oracle; seed 1): a grasp at each speed
//     with the closure under 5 mm across the train, no safety violation; with the oracles
//     (scenarios/params/render_oracles.yaml), under 10 mm and both listed;
//   - filter-eval: `best`'s RMS at 30 cm/s, 0.35 s, σ 2 / 5 / 10 mm, as the README states it;
//   - the render-mode safety regressions: the paper filter at 30 cm/s, seed 52; the hovering
//     arm with no ego mask, seed 1001.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "support/parameter_sets.hpp"
#include "support/test_support.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/filter_eval.hpp"
#include "trackgrasp/sim/scenario.hpp"
#include "trackgrasp/sim/sweep.hpp"

namespace trackgrasp::sim {
namespace {

constexpr int kModelSeeds = 20;
constexpr double kModelMinSuccess = 0.95;      // the floor; the README claims 100 %
constexpr double kClosureCrossLimitMm = 10.0;  // README: every oracle closure under 10 mm

TEST(Headline, ModelModeGraspsAtLeast95PercentAtEachSpeedWithNoSafetyViolation) {
  SweepPlan plan;
  plan.axes.push_back(parse_sweep_axis("speed=0.1,0.2,0.3"));
  plan.seeds = kModelSeeds;
  const SweepOutcome o = run_sweep(plan, 0, nullptr, nullptr);
  ASSERT_EQ(o.records.size(), 3u * kModelSeeds);
  for (const char* speed : {"0.1", "0.2", "0.3"}) {
    int runs = 0, grasped = 0;
    std::string misses;
    for (const SweepRecord& r : o.records) {
      if (r.values.at(0) != speed) continue;
      ++runs;
      grasped += r.success;
      if (!r.success) misses += " seed " + std::to_string(r.seed) + ": " + r.failure_reason + ";";
      EXPECT_EQ(r.safety_violations, 0u) << "speed " << speed << " seed " << r.seed;
      EXPECT_TRUE(r.error.empty()) << r.error;
    }
    ASSERT_EQ(runs, kModelSeeds);
    EXPECT_GE(grasped, static_cast<int>(std::ceil(kModelMinSuccess * runs)))
        << "speed " << speed << ": " << grasped << " of " << runs << misses;
  }
}

// README, the render mode: scenarios/render.yaml as committed — the honest host, no oracle —
// 100 seeds: 99 / 100 / 99 %, median |closure cross| 1.9 / 1.9 / 2.0 mm. Seed 1 of each speed:
// grasped and lifted, with no oracle in the summary and the closure within the 5 mm.
void expect_render_grasp(const std::string& speed) {
  const ArmRunConfig c =
      load_sim_scenario(testing::repo_scenario("render.yaml").string(), {"speed=" + speed}).run;
  const ArmRunResult r = run_arm(c);
  EXPECT_TRUE(r.summary.oracles.empty()) << "speed " << speed;
  EXPECT_TRUE(r.summary.success) << "speed " << speed << ": " << r.summary.failure_reason;
  EXPECT_TRUE(r.summary.lifted) << "speed " << speed;
  EXPECT_LT(std::abs(r.summary.closure_cross_mm), 5.0) << "speed " << speed;
  EXPECT_EQ(r.summary.safety.violations(), 0u)
      << "speed " << speed << ": " << r.summary.safety.first;
}

TEST(Headline, TheHonestRenderScenarioGraspsAt10CmPerSecondWithinFiveMillimetres) {
  expect_render_grasp("0.1");
}
TEST(Headline, TheHonestRenderScenarioGraspsAt20CmPerSecondWithinFiveMillimetres) {
  expect_render_grasp("0.2");
}
TEST(Headline, TheHonestRenderScenarioGraspsAt30CmPerSecondWithinFiveMillimetres) {
  expect_render_grasp("0.3");
}

// README, side by side: `--params scenarios/params/render_oracles.yaml` (the ego mask and the
// synthetic lap through the simulator's renderer) over render.yaml, 100 seeds: 93 / 100 / 100 %,
// every closure under 10 mm. Seed 1 of each speed: grasped within 10 mm, both oracles listed.
void expect_oracle_grasp(const std::string& speed) {
  const ArmRunConfig c =
      load_sim_scenario(testing::repo_scenario("render.yaml").string(),
                        testing::with_parameter_set("render_oracles.yaml", {"speed=" + speed}))
          .run;
  const ArmRunResult r = run_arm(c);
  EXPECT_EQ(r.summary.oracles, (std::vector<std::string>{"ego_render", "bias_synthesis"}))
      << "speed " << speed;
  EXPECT_TRUE(r.summary.success) << "speed " << speed << ": " << r.summary.failure_reason;
  EXPECT_LT(std::abs(r.summary.closure_cross_mm), kClosureCrossLimitMm) << "speed " << speed;
  EXPECT_EQ(r.summary.safety.violations(), 0u) << "speed " << speed;
}

TEST(Headline, WithTheOraclesTheRenderScenarioGraspsAt10CmPerSecondWithinTenMillimetres) {
  expect_oracle_grasp("0.1");
}
TEST(Headline, WithTheOraclesTheRenderScenarioGraspsAt20CmPerSecondWithinTenMillimetres) {
  expect_oracle_grasp("0.2");
}
TEST(Headline, WithTheOraclesTheRenderScenarioGraspsAt30CmPerSecondWithinTenMillimetres) {
  expect_oracle_grasp("0.3");
}

// README, `trackgrasp filter-eval`: best 4.7 / 6.2 / 9.7 mm RMS at 30 cm/s, 0.35 s, for
// σ = 2 / 5 / 10 mm (the default grid's seeds 1–3, 60 s; best at its defaults). The bound is
// the figure plus 0.1 mm: its last digit, rounded.
TEST(Headline, FilterEvalBestMeetsItsStatedRmsAtEachSigma) {
  FilterEvalConfig c;
  c.filters = {"best"};
  c.speeds_mps = {0.3};
  c.cases = {EvalCaseKind::kSteady};
  c.horizons_s = {0.35};
  c.tune = false;
  const FilterEvalResult r = run_filter_eval(c);
  const struct {
    double sigma_m, stated_mm;
  } kStated[] = {{0.002, 4.7}, {0.005, 6.2}, {0.010, 9.7}};
  for (const auto& k : kStated) {
    const auto row = std::find_if(r.rows.begin(), r.rows.end(), [&](const FilterEvalRow& x) {
      return x.filter == "best" && x.sigma_m == k.sigma_m;
    });
    ASSERT_NE(row, r.rows.end()) << "σ " << k.sigma_m;
    EXPECT_LE(row->e.rms_mm, k.stated_mm + 0.1) << "σ " << 1000 * k.sigma_m << " mm";
  }
}

// The safety violation of issue 20: the paper filter's host packets 0.5 m off drove the tool
// target along the reach ring; the shaped point ran past it (no IK solution, joint 3 stopped
// dead, overshot the stretched elbow) and the jaw tips went 3 mm under the table for 0.119 s.
TEST(Headline, PaperFilterInRenderModeAt30CmPerSecondSeed52KeepsTheJawTipsAboveTheTable) {
  const ArmRunConfig c =  // the scenario it was found in: render.yaml with the oracles
      load_sim_scenario(testing::repo_scenario("render.yaml").string(),
                        testing::with_parameter_set("render_oracles.yaml",
                                                    {"sim.filter=paper", "speed=0.3", "seed=52"}))
          .run;
  const ArmSummary s = run_arm(c).summary;
  EXPECT_EQ(s.safety.tool_below_table, 0u) << s.safety.first;
  EXPECT_EQ(s.safety.violations(), 0u) << s.safety.first;
}

// The hovering arm with no ego-motion mask (the default scenario in the render mode, seed 1001
// at 20 cm/s): the arm's own motion energy ran the host's height up to 1 m, the hover followed
// it, and the tool left the safety box over its top for 5 427 servo steps (the joints at q2's
// limit, the IK's best effort 0.12 m over its target). The ceiling on the targets keeps it in.
TEST(Headline, TheHoveringArmInTheRenderModeStaysUnderTheSafetyBoxsTop) {
  const ArmRunConfig c =
      load_sim_scenario("default", {"mode=render", "speed=0.2", "seed=1001"}).run;
  const ArmRunResult r = run_arm(c);
  EXPECT_EQ(r.summary.safety.outside_workspace, 0u) << r.summary.safety.first;
  EXPECT_EQ(r.summary.safety.violations(), 0u) << r.summary.safety.first;
  // The highest shaped command: at the ceiling, 0.5 m over the table (the shaped point is
  // clamped back once it is a few millimetres past a face).
  double top = 0.0;
  for (const ArmRow& row : r.rows) top = std::max(top, row.commanded_tool_W.z());
  EXPECT_NEAR(top, c.world.table.centre_W.z() + 0.5, 0.01) << "the case no longer reaches it";
}

}  // namespace
}  // namespace trackgrasp::sim
