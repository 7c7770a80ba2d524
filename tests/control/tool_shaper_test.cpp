// The tool-motion shaper (control/tool_shaper.hpp): targets within the limits are followed
// exactly, jumps are followed within the speed and acceleration limits without overshoot, the
// joints' map holds the joint rates, the floor holds, bad parameters name their field, and a
// step allocates nothing. Also the trajectory task with the shaper on (the default).
#include "trackgrasp/control/tool_shaper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/control/trajectory_generator.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::control {
namespace {

using core::Vec3;
constexpr double kDt = 0.02;

TEST(ToolShaper, OffPassesTargetsThrough) {
  ToolShaperParams p;
  p.max_accel_mps2 = 0.0;
  ToolMotionShaper s(p);
  s.reset(Vec3::Zero());
  EXPECT_EQ(s.step(Vec3(1, 2, 3), kDt), Vec3(1, 2, 3));
  EXPECT_EQ(s.limited_steps(), 0u);
}

TEST(ToolShaper, FollowsAFeasibleTargetExactly) {
  // A 0.15 m circle at 0.3 m/s: 0.6 m/s² centripetal, inside 1.5 m/s². Started on the circle
  // at rest, the shaper catches up within 0.8 s (measured: 0.7 s) and then matches every target.
  ToolMotionShaper s;
  const double r = 0.15, w = 0.3 / r;
  const auto circle = [&](int k) {
    const double a = w * kDt * k;
    return Vec3(0.58 + r * std::cos(a), r * std::sin(a), 0.12);
  };
  s.reset(circle(0));
  double worst_late = 0.0, worst_early = 0.0;
  for (int k = 1; k <= 500; ++k) {
    const double e = (s.step(circle(k), kDt) - circle(k)).norm();
    (k <= 40 ? worst_early : worst_late) = std::max(k <= 40 ? worst_early : worst_late, e);
  }
  EXPECT_LT(worst_late, 1e-12);
  EXPECT_GT(worst_early, 1e-4);  // it did have to catch up: the start was at rest
}

TEST(ToolShaper, AJumpIsFollowedWithinTheLimitsWithoutOvershoot) {
  ToolShaperParams p;  // 0.5 m/s, 1.5 m/s²
  ToolMotionShaper s(p);
  s.reset(Vec3::Zero());
  const Vec3 target(0.1, -0.05, 0.02);
  const Vec3 dir = target.normalized();
  Vec3 prev_v = Vec3::Zero();
  double furthest = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 p_k = s.step(target, kDt);
    EXPECT_LE(s.velocity().norm(), p.max_speed_mps + 1e-12) << k;
    EXPECT_LE((s.velocity() - prev_v).norm() / kDt, p.max_accel_mps2 + 1e-9) << k;
    prev_v = s.velocity();
    furthest = std::max(furthest, p_k.dot(dir));
  }
  EXPECT_LE(furthest, target.norm() + 1e-9);  // never past the target along the jump
  EXPECT_LT((s.position() - target).norm(), 1e-12);
  EXPECT_GT(s.limited_steps(), 5u);
}

TEST(ToolShaper, TheJointsMapHoldsEachJointWithinItsRates) {
  // x costs joint 1 ten radians per metre; its limits 0.5 rad/s and 2 rad/s² allow 0.05 m/s
  // and 0.2 m/s² along x, far below the tool's own limits; y and z are free.
  ToolJointMap m;
  m.dq_dx = core::Mat3::Identity();
  m.dq_dx(0, 0) = 10.0;
  m.speed_max_radps = Vec3(0.5, 100, 100);
  m.accel_max_radps2 = Vec3(2.0, 100, 100);
  ToolMotionShaper s;
  s.reset(Vec3::Zero());
  Vec3 prev_v = Vec3::Zero();
  for (int k = 0; k < 400; ++k) {
    s.step(Vec3(0.05, 0.05, 0.0), kDt, &m);
    const Vec3 qd = m.dq_dx * s.velocity(), qdd = m.dq_dx * (s.velocity() - prev_v) / kDt;
    prev_v = s.velocity();
    EXPECT_LE(std::abs(qd.x()), 0.5 + 1e-9) << k;
    EXPECT_LE(std::abs(qdd.x()), 2.0 + 1e-9) << k;
  }
  EXPECT_LT((s.position() - Vec3(0.05, 0.05, 0.0)).norm(), 1e-9);
}

TEST(ToolShaper, TheFloorRaisesThePointAndDropsItsDownwardSpeed) {
  ToolMotionShaper s;
  s.reset(Vec3(0, 0, 0.2));
  for (int k = 0; k < 10; ++k) s.step(Vec3(0, 0, 0.0), kDt);
  ASSERT_LT(s.velocity().z(), 0.0);
  ToolWorkspace w;
  w.floor_z = -1.0;
  s.set_workspace(w);
  EXPECT_FALSE(s.clamp_to_workspace().floor);
  w.floor_z = 0.19;
  s.set_workspace(w);
  const ToolWorkspaceClamp c = s.clamp_to_workspace();
  EXPECT_TRUE(c.floor);
  EXPECT_FALSE(c.sides);
  EXPECT_DOUBLE_EQ(s.position().z(), 0.19);
  EXPECT_DOUBLE_EQ(s.velocity().z(), 0.0);
}

TEST(ToolShaper, OutsideTheRingThePointComesBackRadiallyAndLosesOnlyItsOutwardSpeed) {
  ToolMotionShaper s;
  s.reset(Vec3(0.5, 0.0, 0.1));
  for (int k = 0; k < 10; ++k) s.step(Vec3(0.6, 0.05, 0.1), kDt);  // moving out and sideways
  ASSERT_GT(s.velocity().x(), 0.0);
  ASSERT_GT(s.velocity().y(), 0.0);
  const double vy = s.velocity().y();
  ToolWorkspace w;
  w.r_max = 0.52;
  s.set_workspace(w);
  ASSERT_GT(s.position().head<2>().norm(), 0.52);
  const ToolWorkspaceClamp c = s.clamp_to_workspace();
  EXPECT_TRUE(c.sides);
  EXPECT_NEAR(s.position().head<2>().norm(), 0.52, 1e-12);
  const Eigen::Vector2d radial = s.position().head<2>().normalized();
  EXPECT_NEAR(radial.dot(s.velocity().head<2>()), 0.0, 1e-12);  // no outward speed left
  EXPECT_GT(s.velocity().y(), 0.0);                             // the tangential part kept
  EXPECT_LT(s.velocity().y(), vy + 1e-12);
}

// The reach ring as the trajectory task sets it. A host estimate that flies off past the reach
// at 0.5 m/s is clamped onto the ring, so the target slides along the rim; the shaped point,
// chasing it, carries its outward speed past the rim (render mode, paper filter, 30 cm/s, seed
// 52: 4 cm out, the elbow 0.1 rad from straight, no IK solution, joint 3 stopped dead and
// overshot). With the ring as a face the point brakes radially and stays within a millimetre of
// it (the joints' acceleration limit scales the braking together with the tangential chase, so
// a fraction of a millimetre is left to the last-resort clamp; measured 0.54 mm, free 1 cm+).
TEST(ToolShaper, BrakesForTheReachRingWhenTheTargetSlidesAlongItsRim) {
  constexpr double kRim = 0.833;
  TrajectoryGeneratorParams tg;
  tg.max_tool_radius_m = kRim;
  tg.min_tool_radius_m = 0.36;
  // Joints as near the stretched arm: a radial metre costs the elbow 8 rad, a tangential one
  // joint 1 1/r (rates limited to 1.2 rad/s, accelerations to 3.2 rad/s²): the point can brake
  // radially at 0.4 m/s² only.
  const auto joints_at = [](const Vec3& p) {
    ToolJointMap m;
    const Vec3 radial = Vec3(p.x(), p.y(), 0.0).normalized();
    const Vec3 tangent(-radial.y(), radial.x(), 0.0);
    m.dq_dx.row(0) = tangent.transpose() / p.head<2>().norm();
    m.dq_dx.row(1) = 3.0 * Vec3::UnitZ().transpose();
    m.dq_dx.row(2) = 8.0 * radial.transpose();
    m.speed_max_radps = Vec3::Constant(1.2);
    m.accel_max_radps2 = Vec3::Constant(3.2);
    return m;
  };
  const auto chase = [&](ToolMotionShaper& s) {
    s.reset(Vec3(0.55, 0.0, 0.12));
    double widest = 0.0, largest_clamp = 0.0;
    for (int k = 0; k < 150; ++k) {
      const double phase = -0.4 / kRim * kDt * k;                       // 0.4 m/s along the rim
      Vec3 target(1.0 * std::cos(phase), 1.0 * std::sin(phase), 0.12);  // beyond the reach
      clamp_to_workspace(tg, Eigen::Vector2d::Zero(), target);
      const ToolJointMap joints = joints_at(s.position());
      s.step(target, kDt, &joints);
      widest = std::max(widest, s.position().head<2>().norm());
      const Vec3 before = s.position();
      s.clamp_to_workspace();
      largest_clamp = std::max(largest_clamp, (s.position() - before).norm());
    }
    return std::pair{widest, largest_clamp};
  };
  ToolMotionShaper free_shaper;
  EXPECT_GT(chase(free_shaper).first, kRim + 0.01);  // the overshoot the ring prevents
  ToolMotionShaper s;
  s.set_workspace(tool_workspace(tg, Eigen::Vector2d::Zero()));
  const auto [widest, largest_clamp] = chase(s);
  EXPECT_LE(widest, kRim + 1e-3);
  EXPECT_LT(largest_clamp, 1e-3);
}

TEST(ToolShaper, BrakesForTheFloorWithinItsAcceleration) {
  // A target that descends at 0.3 m/s and then stops dead on the floor (the intercept's
  // descent onto a grasp height that a noisy altitude pulled down): without the floor the
  // shaped point carries its speed past the target; with it, it brakes in time and stops on
  // the floor, never below it, never decelerating faster than a_max.
  const double floor = 0.025;
  const auto descend = [&](ToolMotionShaper& s) {
    s.reset(Vec3(0, 0, 0.12));
    double lowest = 1.0, max_accel = 0.0;
    Vec3 prev_v = s.velocity();
    for (int k = 0; k < 100; ++k) {
      const double z = std::max(floor, 0.12 - 0.3 * kDt * k);
      s.step(Vec3(0, 0, z), kDt);
      lowest = std::min(lowest, s.position().z());
      max_accel = std::max(max_accel, (s.velocity() - prev_v).norm() / kDt);
      prev_v = s.velocity();
    }
    return std::pair{lowest, max_accel};
  };
  ToolMotionShaper free_shaper;
  EXPECT_LT(descend(free_shaper).first, floor - 0.005);  // the overshoot the floor prevents
  ToolMotionShaper s;
  ToolWorkspace w;
  w.floor_z = floor;
  s.set_workspace(w);
  const auto [lowest, max_accel] = descend(s);
  EXPECT_GE(lowest, floor - 1e-12);
  EXPECT_LE(max_accel, ToolShaperParams{}.max_accel_mps2 + 1e-9);
  EXPECT_NEAR(s.position().z(), floor, 1e-9);
  EXPECT_FALSE(s.clamp_to_workspace().floor);  // the last resort was not needed
}

TEST(ToolShaper, AStepScaledBackToItsCoastStaysInsideTheWorkspace) {
  // The trajectory task scales a step back towards its coast when the joints cannot follow
  // it (scale_last_step). Scaled to the coast step after step, the point keeps its speed: it
  // must still stop at the workspace's edge, not coast through it.
  ToolWorkspace w;
  w.x_min = 0.25;
  ToolMotionShaper s;
  s.set_workspace(w);
  s.reset(Vec3(0.40, 0.4, 0.12));
  for (int k = 1; k <= 10; ++k) s.step(Vec3(0.40 - 0.1 * kDt * k, 0.4, 0.12), kDt);
  ASSERT_LT(s.velocity().x(), -0.05);  // moving towards the edge
  double lowest_x = 1.0;
  for (int k = 11; k <= 200; ++k) {
    s.step(Vec3(0.40 - 0.1 * kDt * k, 0.4, 0.12), kDt);
    s.clamp_to_workspace(1e-3);
    s.scale_last_step(0.0);
    lowest_x = std::min(lowest_x, s.position().x());
  }
  EXPECT_GE(lowest_x, w.x_min - 1e-9);
  EXPECT_NEAR(s.velocity().x(), 0.0, 1e-9);
  EXPECT_NEAR(s.position().y(), 0.4, 1e-9);
}

TEST(ToolShaper, BadParametersNameTheirField) {
  const auto field = [](ToolShaperParams p) {
    try {
      p.validate();
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("none");
  };
  ToolShaperParams p;
  EXPECT_EQ(field(p), "none");
  p.max_speed_mps = 0.0;
  EXPECT_EQ(field(p), "tool_max_speed_mps");
  p = {};
  p.max_accel_mps2 = -1.0;
  EXPECT_EQ(field(p), "tool_max_accel_mps2");
  p = {};
  p.max_accel_mps2 = std::nan("");
  EXPECT_EQ(field(p), "tool_max_accel_mps2");
  p = {};
  p.braking_fraction = 1.5;
  EXPECT_EQ(field(p), "tool_braking_fraction");
  p = {};
  p.joint_fraction = 0.0;
  EXPECT_EQ(field(p), "tool_joint_fraction");
}

TEST(ToolShaper, AStepAllocatesNothing) {
  ToolMotionShaper s;
  s.reset(Vec3::Zero());
  ToolJointMap m;
  m.dq_dx = core::Mat3::Identity();
  m.speed_max_radps = m.accel_max_radps2 = Vec3::Constant(1.0);
  const auto before = bench::operator_new_calls();
  for (int k = 0; k < 100; ++k) s.step(Vec3(0.1 * (k % 7), 0.0, 0.05), kDt, &m);
  EXPECT_EQ(bench::operator_new_calls() - before, 0);
}

/// Always the same target: a hover 0.1 m above (0.58, y, 0.01).
class FixedPlanner final : public ToolPlanner {
 public:
  core::Pose target;
  core::Pose tool_target(core::Ticks, const ObjectEstimate&) override { return target; }
};

TEST(ToolShaper, TheTrajectoryTaskShapesATargetJumpAndSolvesTheShapedPose) {
  const world::WorldParams w = world::default_world_params();
  const TransformEquation eq = TransformEquation::with_gripper(w.X_WS, w.gripper_length_m);
  const JointVector q_start = {0.0, 0.9, -2.9, 0.0, -1.2, 0.0};
  const Vec3 start = eq.X_WT(puma560_fk(q_start)).translation();
  FixedPlanner planner;
  planner.target = eq.X_WT(puma560_fk(q_start));
  planner.target.translation() = start + Vec3(0.0, 0.15, -0.05);  // a 16 cm jump
  SetpointMailbox mailbox;
  TrajectoryGeneratorParams params;  // the shaper on, 0.5 m/s and 1.5 m/s²
  TrajectoryTask task(params, eq, mailbox, planner, q_start);
  Vec3 prev = start;
  for (int k = 0; k < 100; ++k) {
    const JointCommand& c = task.step(k * params.period_ticks());
    const Vec3 p = c.X_WT.translation();
    EXPECT_LE((p - prev).norm(), params.tool.max_speed_mps * params.period_s + 1e-9) << k;
    EXPECT_EQ(c.X_WT_planned.translation(), planner.target.translation());
    EXPECT_LT((eq.X_WT(puma560_fk(c.q)).translation() - p).norm(), 1e-9) << k;
    prev = p;
  }
  EXPECT_LT((prev - planner.target.translation()).norm(), 1e-9);  // arrived, in 2 s
  EXPECT_GT(task.tool_shaper().limited_steps(), 5u);
}

}  // namespace
}  // namespace trackgrasp::control
