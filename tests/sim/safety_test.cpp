// Safety invariants (sim/safety.hpp): each one trips on its own, and the default closed loop
// checks every servo step without a violation.
#include "trackgrasp/sim/safety.hpp"

#include <gtest/gtest.h>

#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

control::JointVector hover() {
  control::JointVector q{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), q.begin());
  return q;
}

TEST(Safety, EachInvariantTripsOnItsOwn) {
  const world::WorldParams w = world::default_world_params();
  const auto eq = control::TransformEquation::with_gripper(w.X_WS, w.gripper_length_m);
  const control::JointVector zero{};
  SafetyMonitor m(w, eq);
  m.check(0, hover(), zero, zero);
  EXPECT_EQ(m.counts().violations(), 0u);
  control::JointVector q = hover();
  q[1] = control::kPuma560Joints[1].max_rad + 0.01;
  m.check(1, q, zero, zero);
  EXPECT_EQ(m.counts().joint_limit, 1u);
  EXPECT_NE(m.counts().first.find("joint 2 beyond its limit"), std::string::npos);
  control::JointVector qd{};
  qd[0] = 1.01 * control::kPuma560Joints[0].max_speed_radps;
  m.check(2, hover(), qd, zero);
  EXPECT_EQ(m.counts().speed_limit, 1u);
  control::JointVector qdd{};
  qdd[5] = -1.01 * control::kPuma560Joints[5].max_accel_radps2;
  m.check(3, hover(), zero, qdd);
  EXPECT_EQ(m.counts().accel_limit, 1u);
  // Exactly at the limits is allowed (the servo clamps to them).
  qd[0] = control::kPuma560Joints[0].max_speed_radps;
  m.check(4, hover(), qd, zero);
  EXPECT_EQ(m.counts().speed_limit, 1u);
  EXPECT_EQ(m.counts().steps_checked, 5u);
  EXPECT_EQ(m.counts().tool_below_table, 0u);
  // The same pose over a table raised 0.5 m: the tips are under its surface.
  world::WorldParams high = w;
  high.table.centre_W.z() += 0.5;
  SafetyMonitor h(high, eq);
  h.check(0, hover(), zero, zero);
  EXPECT_EQ(h.counts().tool_below_table, 1u);
  // A table moved 2 m away: the tool is outside the workspace box.
  world::WorldParams far = w;
  far.table.centre_W.x() += 2.0;
  SafetyMonitor f(far, eq);
  f.check(0, hover(), zero, zero);
  EXPECT_EQ(f.counts().outside_workspace, 1u);
}

TEST(Safety, TheDefaultLoopChecksEveryServoStepAndViolatesNothing) {
  const SimScenario s = load_sim_scenario("default", {"duration=10"});
  const ArmSummary r = run_arm(s.run).summary;
  EXPECT_EQ(r.safety.steps_checked, 10000u);  // 1 kHz
  EXPECT_EQ(r.safety.violations(), 0u) << r.safety.first;
}

TEST(Safety, ARunawayEstimateKeepsTheToolInReachAndAboveTheTable) {
  // The paper filter's predictions run 10–20 cm off: before the reach clamp and the table-top
  // floor on the packets' height, these runs took the jaw tips under the table (20 cm/s seed
  // 41: an estimate 5.5 cm below the table top; 30 cm/s seed 2: targets beyond the reach, the
  // elbow near-stretched, 71 servo steps under the table).
  for (const auto& [speed, seed] : {std::pair{"0.2", "41"}, std::pair{"0.3", "2"}}) {
    const SimScenario s = load_sim_scenario(
        "default",
        {"sim.filter=paper", std::string("speed=") + speed, std::string("seed=") + seed});
    const ArmSummary r = run_arm(s.run).summary;
    EXPECT_EQ(r.safety.violations(), 0u)
        << speed << " m/s, seed " << seed << ": " << r.safety.first;
    EXPECT_GT(r.packets_below_table + r.workspace_clamps, 0u) << "the clamps had nothing to do";
  }
}

}  // namespace
}  // namespace trackgrasp::sim
