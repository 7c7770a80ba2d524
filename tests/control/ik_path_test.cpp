// The nearest-solution choice along smooth paths: the trajectory generator solves the IK every
// 20 ms from the joints it commanded last (DESIGN §7), so a branch flip there would swing the
// arm through another configuration between two ticks.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/transform_equation.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Vec3;

constexpr double kTickS = 0.020;        // the trajectory period (DESIGN §7)
constexpr double kRoundTripTol = 1e-9;  // as ik_test
constexpr double kJointTol = 1e-7;      // as ik_test: away from the singularities

// The scene of world::default_world_params(): shoulder 0.31 m above the table, 0.15 m gripper,
// track centre (0.58, 0, 0.01) with 0.15 m bends, the 0.06 m train, and TRACK hovering 0.08 m
// above the grasp point (issue 5, "Grasp schema"): the tool at 0.01 + 0.06 + 0.08 m.
const Pose kX_WS = core::make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.31));
constexpr double kGripperM = 0.15;
const Vec3 kCentreW(0.58, 0.0, 0.01 + 0.06 + 0.08);
constexpr double kRadiusM = 0.15;

// The tool over the circle at angle a: pointing down (z_T = −z_W), x_T along the direction of
// travel (world/world.hpp: the jaws close across the heading).
Pose hover_pose(double a) {
  const Vec3 p = kCentreW + kRadiusM * Vec3(std::cos(a), std::sin(a), 0.0);
  const Vec3 x(-std::sin(a), std::cos(a), 0.0);
  const Vec3 z = -Vec3::UnitZ();
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return core::make_pose(R, p);
}

TEST(Puma560IkPath, ThirtyCentimetresPerSecondCircleAtHoverHeightKeepsItsBranch) {
  const TransformEquation eq = TransformEquation::with_gripper(kX_WS, kGripperM);
  const double omega = 0.30 / kRadiusM;  // 30 cm/s, rad/s
  // One lap. The tool turns once per lap and q6 with it; from here q6's 532° hold one lap
  // (1.78 → −4.50 rad). A second lap would run into q6's limit and need the parallel jaws' π
  // symmetry, which the gripper control applies (issue 5, "Servo and gripper"), not the IK.
  const int ticks = int(std::floor(2.0 * std::numbers::pi / omega / kTickS));
  // Start in the hovering configuration: right arm, elbow up, no flip (q4 ≈ 0). Along the lap
  // the left arm is within the limits too on the far side of the circle (q1 ≈ 160°): the
  // choice must not jump there, nor to the wrist flip.
  JointVector q = kPuma560Qz;
  const IkSolutions first = puma560_ik(eq.X_ST6_for_tool(hover_pose(0.0)), q);
  int start = -1;
  for (int k = 0; k < first.count; ++k) {
    const IkSolution& s = first.solution[static_cast<std::size_t>(k)];
    if (s.arm == Arm::kRight && s.elbow == Elbow::kUp && s.wrist == Wrist::kNoFlip) start = k;
  }
  ASSERT_GE(start, 0);
  ASSERT_TRUE(first.solution[static_cast<std::size_t>(start)].within_limits());
  q = first.solution[static_cast<std::size_t>(start)].q;
  double max_step[6] = {0, 0, 0, 0, 0, 0};
  int other_branch_in_limits = 0;
  for (int n = 1; n <= ticks; ++n) {
    const Pose X_WT = hover_pose(omega * kTickS * n);
    const IkSolutions all = puma560_ik(eq.X_ST6_for_tool(X_WT), q);
    const IkChoice c = puma560_select_nearest(all, q);
    ASSERT_EQ(c.status, IkStatus::kOk) << "tick " << n;
    other_branch_in_limits += c.n_within_limits > 1 ? 1 : 0;
    const IkSolution& s = all.solution[static_cast<std::size_t>(c.index)];
    EXPECT_EQ(s.arm, Arm::kRight) << "tick " << n;
    EXPECT_EQ(s.elbow, Elbow::kUp) << "tick " << n;
    EXPECT_EQ(s.wrist, Wrist::kNoFlip) << "tick " << n;
    for (int i = 0; i < 6; ++i) max_step[i] = std::max(max_step[i], std::abs(c.q[i] - q[i]));
    EXPECT_LT((eq.X_WT(puma560_fk(c.q)).matrix() - X_WT.matrix()).cwiseAbs().maxCoeff(),
              kRoundTripTol);
    q = c.q;
  }
  EXPECT_GT(other_branch_in_limits, 0) << "the test should offer a branch to jump to";
  // No joint moves faster than its speed limit between two ticks (q6 turns once per lap at
  // 2 rad/s, q1..q3 much slower): a jump would show up here.
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(max_step[i], kPuma560Joints[i].max_speed_radps * kTickS) << "joint " << i + 1;
    RecordProperty("max_step_q" + std::to_string(i + 1) + "_rad", std::to_string(max_step[i]));
  }
}

// Smooth random joint paths in every branch, kept clear of the singularities: FK, then IK from
// the previous tick's choice, must give back the path itself at every tick.
TEST(Puma560IkPath, SmoothJointPathsInEveryBranchAreFollowedExactly) {
  constexpr std::uint32_t kSeed = 4242;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double a2 = kPuma560Dh[1].a_m, a3 = kPuma560Dh[2].a_m, d4 = kPuma560Dh[3].d_m;
  const double beta = std::atan2(d4, a3);
  int paths = 0, branches = 0;
  for (int attempt = 0; attempt < 400 && paths < 40; ++attempt) {
    JointVector centre, amp, freq, phase;
    for (std::size_t i = 0; i < 6; ++i) {
      const JointLimits& l = kPuma560Joints[i];
      amp[i] = 0.2 + 0.3 * unit(rng);
      centre[i] =
          l.min_rad + amp[i] + 0.05 + (l.max_rad - l.min_rad - 2 * amp[i] - 0.1) * unit(rng);
      freq[i] = 0.2 + 0.8 * unit(rng);  // Hz: up to about 2.5 rad/s at the largest amplitude
      phase[i] = 2.0 * std::numbers::pi * unit(rng);
    }
    auto q_at = [&](int n) {
      JointVector q;
      for (std::size_t i = 0; i < 6; ++i)
        q[i] =
            centre[i] + amp[i] * std::sin(2 * std::numbers::pi * freq[i] * kTickS * n + phase[i]);
      return q;
    };
    // Clear of the wrist (|sin q5|), elbow (|sin φ|) and shoulder (|r|) singularities.
    bool clear = true;
    for (int n = 0; n <= 250 && clear; ++n) {
      const JointVector q = q_at(n);
      const double r =
          a2 * std::cos(q[1]) + a3 * std::cos(q[1] + q[2]) - d4 * std::sin(q[1] + q[2]);
      clear = std::abs(std::sin(q[4])) > 0.05 && std::abs(std::sin(q[2] + beta)) > 0.05 &&
              std::abs(r) > 0.03;
    }
    if (!clear) continue;
    ++paths;
    JointVector q = q_at(0);
    const IkSolutions first = puma560_ik(puma560_fk(q), q);
    const IkChoice c0 = puma560_select_nearest(first, q);
    ASSERT_GE(c0.index, 0);
    const IkSolution& s0 = first.solution[static_cast<std::size_t>(c0.index)];
    branches |= 1 << (4 * int(s0.arm) + 2 * int(s0.elbow) + int(s0.wrist));
    for (int n = 1; n <= 250; ++n) {
      const JointVector want = q_at(n);
      const IkChoice c = puma560_ik_nearest(puma560_fk(want), q);
      ASSERT_EQ(c.status, IkStatus::kOk)
          << "seed " << kSeed << ", path " << paths << ", tick " << n;
      for (int i = 0; i < 6; ++i)
        ASSERT_NEAR(c.q[i], want[i], kJointTol)
            << "seed " << kSeed << ", path " << paths << ", tick " << n << ", joint " << i + 1;
      q = c.q;
    }
  }
  EXPECT_GE(paths, 20);
  EXPECT_GE(std::popcount(unsigned(branches)), 4) << "paths should start in several branches";
  RecordProperty("paths", std::to_string(paths));
}

}  // namespace
}  // namespace trackgrasp::control
