// The trajectory generator (control/trajectory_generator.hpp): the α-β-γ extrapolation over
// gaps, the newest-setpoint mailbox, staleness, IK failure holding, no allocation per period,
// determinism, and the threaded mode (run under ThreadSanitizer by .ci/run).
#include "trackgrasp/control/trajectory_generator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <thread>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::control {
namespace {

using core::Ticks;
using core::Vec3;

/// Hovers the tool `height` above the object, pointing down, x_T along the heading.
class HoverPlanner final : public ToolPlanner {
 public:
  explicit HoverPlanner(double height) : height_(height) {}
  core::Pose tool_target(Ticks, const ObjectEstimate& o) override {
    const Vec3 x(std::cos(o.heading_rad), std::sin(o.heading_rad), 0.0);
    const Vec3 z(0.0, 0.0, -1.0);
    core::Mat3 R;
    R << x, z.cross(x), z;
    const Vec3 p = o.valid ? Vec3(o.p_W + Vec3(0, 0, height_)) : Vec3(0.58, 0.0, 0.2);
    return core::make_pose(R, p);
  }
  double height_;
};

/// The object: 0.2 m/s on a circle of radius 0.15 m about the track centre.
struct Circle {
  Vec3 centre = Vec3(0.58, 0.0, 0.01);
  double r = 0.15, v = 0.2;
  Vec3 at(Ticks t) const {
    const double a = v / r * core::ticks_to_seconds(t);
    return centre + r * Vec3(std::cos(a), std::sin(a), 0.0);
  }
  SetpointPacket packet(std::uint16_t seq, Ticks capture, double horizon_s) const {
    const Ticks t = capture + core::seconds_to_ticks(horizon_s);
    const double a = v / r * core::ticks_to_seconds(t);
    SetpointPacket p;
    p.seq = seq;
    p.capture_tick = capture;
    p.p_W = at(t);
    p.v_W = v * Vec3(-std::sin(a), std::cos(a), 0.0);
    p.heading_rad = a + std::numbers::pi / 2;
    p.curvature_1pm = 1.0 / r;
    return p;
  }
};

const JointVector kQStart = {0.0, -0.6, 2.6, 0.0, 1.1, 0.0};

/// The task's parameters with the tool shaper off: these tests are about the estimate, the IK
/// and the jaws, and want each target commanded as the planner gave it (the shaper has its own
/// tests in tool_shaper_test.cpp and TheToolShaperBoundsTheCommandedToolMotion below).
TrajectoryGeneratorParams unshaped_params() {
  TrajectoryGeneratorParams p;
  p.tool.max_accel_mps2 = 0.0;
  return p;
}

struct Rig {
  TrajectoryGeneratorParams params = unshaped_params();
  world::WorldParams w = world::default_world_params();
  TransformEquation eq = TransformEquation::with_gripper(w.X_WS, w.gripper_length_m);
  SharedLink link{SerialLinkParams{}};
  SetpointMailbox mailbox;
  HoverPlanner planner{0.08};
  SetpointReader reader{link, mailbox};
  TrajectoryTask task{params, eq, mailbox, planner, kQStart};
};

/// Deterministic mode: the host sends one packet per vision cycle (until `stop_sending`),
/// the reader polls and the task steps every period, in that order, up to `until`.
template <class OnStep>
void run(Rig& rig, const Circle& obj, Ticks until, Ticks stop_sending, OnStep on_step) {
  const Ticks period = rig.params.period_ticks();
  std::uint16_t seq = 0;
  Ticks next_packet = 0;
  for (Ticks t = 0; t <= until; t += period) {
    while (next_packet <= t && next_packet < stop_sending) {
      // Captured 0.25 s before it is sent (the vision latency).
      rig.link.send(next_packet,
                    encode_packet(obj.packet(seq++, next_packet - 15 * core::kTicksPerCycle,
                                             rig.params.host_horizon_s)));
      next_packet += core::kTicksPerCycle;
    }
    rig.reader.poll(t);
    on_step(rig.task.step(t));
  }
}

TEST(TrajectoryGenerator, TracksTheObjectAndCommandsReachableJoints) {
  Rig rig;
  const Circle obj;
  double worst = 0.0;
  run(rig, obj, 10 * core::kTicksPerSecond, 1LL << 60, [&](const JointCommand& c) {
    if (c.t < 2 * core::kTicksPerSecond) return;
    ASSERT_TRUE(c.object.valid);
    ASSERT_FALSE(c.object.stale);
    ASSERT_EQ(c.status, IkStatus::kOk);
    worst = std::max(worst, (c.object.p_W - obj.at(c.t)).norm());
    EXPECT_LT(c.object.residual_m, 0.001);  // smooth motion: the α-β-γ predicted each packet
    // The velocity is the packet's turned along the circle: the truth's, tangent at c.t.
    const double a = obj.v / obj.r * core::ticks_to_seconds(c.t);
    EXPECT_LT((c.object.v_W - obj.v * Vec3(-std::sin(a), std::cos(a), 0.0)).norm(), 1e-6);  // f32
    // The joints put the tool where the planner asked.
    EXPECT_LT((rig.eq.X_WT(puma560_fk(c.q)).translation() - c.X_WT.translation()).norm(), 1e-9);
  });
  // A packet is the host's prediction for capture + 0.35 s, i.e. ~0.1 s ahead of its arrival;
  // the α-β-γ carries it to each period's tick. On the circle the centripetal acceleration
  // turns (jerk v³/r² = 0.36 m/s³), which a type-3 loop follows with a small lag only.
  EXPECT_LT(worst, 0.002);
  EXPECT_GT(rig.task.setpoints_used(), 400u);
}

TEST(TrajectoryGenerator, OverAGapTheEstimateKeepsItsAccelerationBrieflyThenGoesStraightOn) {
  // An object accelerating along a straight line; the packets carry its true velocity. Then
  // no packet for 1 s: up to 0.1 s past the newest packet's instant the α-β-γ's
  // constant-acceleration model (exact here, so to 1e-9 m), beyond that a straight line at the
  // newest packet's velocity from where the model left off — not the model's runaway
  // acceleration, which over a 1 s reader stall took the hover 8 cm down in 0.5 s.
  Rig rig;
  const Vec3 dir = Vec3(0.05, 0.02, 0.0).normalized();
  const double v0 = 0.05, a = 0.01;
  const auto at = [&](Ticks t) {
    const double s = core::ticks_to_seconds(t);
    return Vec3(Vec3(0.5, -0.1, 0.01) + dir * (v0 * s + 0.5 * a * s * s));
  };
  const auto velocity = [&](Ticks t) { return Vec3(dir * (v0 + a * core::ticks_to_seconds(t))); };
  const Ticks period = rig.params.period_ticks();
  const Ticks knee_s = core::seconds_to_ticks(0.1);
  std::uint16_t seq = 0;
  Ticks newest = 0;
  double worst_model = 0.0, worst_straight = 0.0;
  int model_steps = 0, straight_steps = 0;
  for (Ticks t = 0; t <= 6 * core::kTicksPerSecond; t += period) {
    if (t < 5 * core::kTicksPerSecond) {  // then a gap: no packet for 1 s
      SetpointPacket p;
      p.seq = seq++;
      p.capture_tick = t - core::seconds_to_ticks(rig.params.host_horizon_s);
      p.p_W = at(t);
      p.v_W = velocity(t);
      p.heading_rad = std::atan2(dir.y(), dir.x());
      rig.mailbox.post(p);
      newest = t;
    }
    const JointCommand& c = rig.task.step(t);
    if (t <= 5 * core::kTicksPerSecond) continue;
    if (c.object.extrapolated_s <= 0.1) {
      worst_model = std::max(worst_model, (c.object.p_W - at(c.object.t)).norm());
      ++model_steps;
    } else {
      const Vec3 want = at(newest + knee_s) + velocity(newest) * (c.object.extrapolated_s - 0.1);
      worst_straight = std::max(worst_straight, (c.object.p_W - want).norm());
      ++straight_steps;
    }
  }
  EXPECT_GT(model_steps, 0);
  EXPECT_GT(straight_steps, 40);
  EXPECT_LT(worst_model, 1e-9);
  EXPECT_LT(worst_straight, 1e-9);
}

TEST(TrajectoryGenerator, ATargetBeyondTheReachIsPulledInRadially) {
  Rig rig;
  rig.params.max_tool_radius_m = 0.8;
  struct FixedPlanner final : ToolPlanner {
    core::Pose tool_target(Ticks, const ObjectEstimate&) override {
      return core::make_pose(core::Mat3::Identity(), Vec3(0.9, 0.6, 0.2));  // 1.08 m out
    }
  } planner;
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, planner, kQStart);
  const JointCommand& c = task.step(0);
  const Vec3 axis1 = rig.eq.X_WS().translation();
  const Vec3 p = c.X_WT_planned.translation();
  EXPECT_NEAR((p - axis1).head<2>().norm(), 0.8, 1e-12);
  EXPECT_NEAR(std::atan2(p.y() - axis1.y(), p.x() - axis1.x()),
              std::atan2(0.6 - axis1.y(), 0.9 - axis1.x()), 1e-12);  // radially
  EXPECT_DOUBLE_EQ(p.z(), 0.2);
  EXPECT_EQ(task.workspace_clamps(), 1u);
  // ... and one too near the base pushed out.
  rig.params.min_tool_radius_m = 0.36;
  struct NearPlanner final : ToolPlanner {
    core::Pose tool_target(Ticks, const ObjectEstimate&) override {
      return core::make_pose(core::Mat3::Identity(), Vec3(0.1, 0.1, 0.2));
    }
  } near_base;
  TrajectoryTask inner(rig.params, rig.eq, rig.mailbox, near_base, kQStart);
  EXPECT_NEAR((inner.step(0).X_WT_planned.translation() - axis1).head<2>().norm(), 0.36, 1e-12);
  rig.params.max_tool_radius_m = 0.0;
  EXPECT_THROW(rig.params.validate(), core::Error);
  rig.params.max_tool_radius_m = 0.3;  // below the minimum
  EXPECT_THROW(rig.params.validate(), core::Error);
}

TEST(TrajectoryGenerator, AHeldCommandHoldsTheShapedToolPointToo) {
  // While the IK has no solution the joints hold; the shaped point must hold with them, or it
  // drifts towards the unreachable target and every later target is a branch jump.
  TrajectoryGeneratorParams params;  // the shaper on
  const world::WorldParams w = world::default_world_params();
  const TransformEquation eq = TransformEquation::with_gripper(w.X_WS, w.gripper_length_m);
  SetpointMailbox mailbox;
  struct SwitchPlanner final : ToolPlanner {
    bool far = true;
    core::Pose home;
    core::Pose tool_target(Ticks, const ObjectEstimate&) override {
      return far ? core::make_pose(home.linear(), Vec3(3.0, 0.0, 0.3)) : home;
    }
  } planner;
  const JointVector q = {0.29, 1.0, -3.68, 0.0, -0.47, -1.45};
  planner.home = eq.X_WT(puma560_fk(q));
  TrajectoryTask task(params, eq, mailbox, planner, q);
  const Ticks period = params.period_ticks();
  int k = 0;
  // The shaped point runs out towards the far target until the arm can follow no more.
  for (; k < 1000 && task.ik_failures() < 10; ++k) task.step(k * period);
  ASSERT_EQ(task.ik_failures(), 10u);
  const JointVector held = task.last().q;
  planner.far = false;
  planner.home = eq.X_WT(puma560_fk(held));  // where the held arm is
  const JointCommand& c = task.step(k * period);
  EXPECT_LT((c.X_WT.translation() - planner.home.translation()).norm(), 1e-9);
  EXPECT_EQ(task.ik_failures(), 10u);
}

/// Joints 1–3's largest second difference over a run of commands, as a multiple of
/// joint_fraction of their acceleration limits (what the servos' rate limiter must cut).
struct JointAccelWatch {
  JointVector q1{}, q2{};
  int n = 0;
  double worst = 0.0;
  void add(const JointVector& q, const TrajectoryGeneratorParams& p) {
    if (n >= 2) {
      for (std::size_t i = 0; i < 3; ++i) {
        const double qdd = (q[i] - 2.0 * q1[i] + q2[i]) / (p.period_s * p.period_s);
        worst = std::max(
            worst, std::abs(qdd) / (p.tool.joint_fraction * kPuma560Joints[i].max_accel_radps2));
      }
    }
    q2 = q1;
    q1 = q;
    ++n;
  }
};

TEST(TrajectoryGenerator, WhereNotEvenTheCoastFollowsTheArmJointsBrakeWithinTheirLimits) {
  // A target swinging along the reach ring, beyond it and clamped onto it (a wild host
  // prediction held at the workspace's edge: render mode, first_sight, 20 cm/s, seed 49). The
  // shaped path grazes the stretched elbow, where joint 3 reverses within a period. Before the
  // braked step the coast step went out as it was, here up to 20x over the limit; the servos'
  // rate limiter cut it, the arm fell behind its command and the jaw tips went under the table.
  const world::WorldParams w = world::default_world_params();
  const TransformEquation eq = TransformEquation::with_gripper(w.X_WS, w.gripper_length_m);
  TrajectoryGeneratorParams params;  // the shaper on, and sim's workspace (arm_start.cpp)
  params.min_tool_z_m = 0.025;
  params.min_tool_x_m = 0.25;
  params.max_tool_x_m = 1.55;
  params.min_tool_y_m = -0.8;
  params.max_tool_y_m = 0.8;
  params.min_tool_radius_m = 0.36;
  params.max_tool_radius_m =
      0.95 * std::hypot(puma560_stretched_reach_m(), kPuma560ShoulderOffsetM);
  SetpointMailbox mailbox;
  struct RingSwingPlanner final : ToolPlanner {
    // Jaws down, 0.12 m up, 0.85 m from axis 1, its angle 1.26 ± 0.3 rad once a second.
    core::Pose tool_target(Ticks t, const ObjectEstimate&) override {
      const double a = 1.26 + 0.3 * std::sin(2.0 * std::numbers::pi * core::ticks_to_seconds(t));
      return core::make_pose(R_down(), Vec3(0.85 * std::cos(a), 0.85 * std::sin(a), 0.12));
    }
    static core::Mat3 R_down() { return Vec3(1.0, -1.0, -1.0).asDiagonal(); }
  } planner;
  const core::Pose X_start = core::make_pose(
      RingSwingPlanner::R_down(), Vec3(0.85 * std::cos(1.26), 0.85 * std::sin(1.26), 0.12));
  const IkChoice start = ik_for_tool(eq, X_start, kQStart);
  ASSERT_TRUE(ik_status_has_joints(start.status));
  TrajectoryTask task(params, eq, mailbox, planner, start.q);
  JointAccelWatch watch;
  double lowest_m = 1e9;
  for (int k = 0; k < 1000; ++k) {  // 20 s
    const JointCommand& c = task.step(k * params.period_ticks());
    watch.add(c.q, params);
    lowest_m = std::min(lowest_m, eq.X_WT(puma560_fk(c.q)).translation().z());
    for (std::size_t i = 0; i < 3; ++i) {
      ASSERT_GE(c.q[i], kPuma560Joints[i].min_rad);
      ASSERT_LE(c.q[i], kPuma560Joints[i].max_rad);
    }
  }
  EXPECT_GT(task.braked_steps(), 10u);  // the case is exercised
  EXPECT_LE(task.braked_steps(), task.joint_scaled_steps());
  EXPECT_LE(watch.worst, 1.0 + 1e-9);  // every command is one the joints follow
  EXPECT_GT(lowest_m, 0.1);            // the braked tool stays near its 0.12 m height
  EXPECT_EQ(task.ik_failures(), 0u);
}

TEST(TrajectoryGenerator, EstimateGoesStaleAfterTheLimitAndIkFailureHoldsTheCommand) {
  Rig rig;
  const Circle obj;
  bool saw_stale = false;
  run(rig, obj, 4 * core::kTicksPerSecond, core::kTicksPerSecond, [&](const JointCommand& c) {
    if (c.object.extrapolated_s > rig.params.max_extrapolation_s + 1e-9) {
      EXPECT_TRUE(c.object.stale);
      saw_stale = true;
    }
  });
  EXPECT_TRUE(saw_stale);

  // A target beyond the stretched arm: the command holds, the failure is counted.
  struct FarPlanner final : ToolPlanner {
    core::Pose tool_target(Ticks, const ObjectEstimate&) override {
      return core::make_pose(core::Mat3::Identity(), Vec3(3.0, 0.0, 0.3));
    }
  } far;
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, far, kQStart);
  const JointCommand& c = task.step(0);
  EXPECT_EQ(c.q, kQStart);
  EXPECT_EQ(c.status, IkStatus::kOutOfReachBeyondStretchedArm);
  EXPECT_EQ(task.ik_failures(), 1u);
}

TEST(TrajectoryGenerator, ASolutionOnAnotherBranchIsAJumpOfTheArmJoints) {
  // Where the current branch has no solution the nearest one may be the arm's other
  // configuration, seconds of joint travel away: commanded, the servos swing the arm through
  // the workspace. The task refuses a solution that moves joints 1–3 by more than 0.1 s of
  // their top speed in a period (a shaped step needs 0.016 s at most).
  const JointVector q = {0.29, 1.0, -3.68, 0.0, -0.47, -1.45};
  JointVector step = q, other_arm = q, wrist = q, nan = q;
  step[0] += 0.01;
  step[2] -= 0.01;
  other_arm[0] += 2.0;  // as far round axis 1 as a branch change takes it
  wrist[5] += 3.0;      // the wrist's joints are not the branch: the q6 half turns are legal
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(arm_joints_jump(q, step, 0.1));
  EXPECT_TRUE(arm_joints_jump(q, other_arm, 0.1));
  EXPECT_FALSE(arm_joints_jump(q, wrist, 0.1));
  EXPECT_TRUE(arm_joints_jump(q, nan, 0.1));
  for (int i = 0; i < 3; ++i) {  // the bound is per joint, in seconds of its own top speed
    JointVector just = q, beyond = q;
    just[i] += 0.099 * kPuma560Joints[i].max_speed_radps;
    beyond[i] -= 0.101 * kPuma560Joints[i].max_speed_radps;
    EXPECT_FALSE(arm_joints_jump(q, just, 0.1)) << i;
    EXPECT_TRUE(arm_joints_jump(q, beyond, 0.1)) << i;
  }
}

TEST(TrajectoryGenerator, ResidualIsTheCrossTrackMissOfTheNewestPacket) {
  Rig rig;
  const Ticks period = rig.params.period_ticks();
  std::uint16_t seq = 0;
  double last_residual = -1.0;
  for (Ticks t = 0; t <= 3 * core::kTicksPerSecond; t += period) {
    SetpointPacket p;  // straight along +x at 0.2 m/s, heading 0
    p.seq = seq++;
    p.capture_tick = t - core::seconds_to_ticks(rig.params.host_horizon_s);
    p.p_W = Vec3(0.4 + 0.2 * core::ticks_to_seconds(t), 0.0, 0.01);
    if (t == 3 * core::kTicksPerSecond) p.p_W.y() += 0.02;  // jumps 2 cm sideways
    p.v_W = Vec3(0.2, 0, 0);
    rig.mailbox.post(p);
    last_residual = rig.task.step(t).object.residual_m;
    if (t > core::kTicksPerSecond && t < 3 * core::kTicksPerSecond) {
      EXPECT_LT(last_residual, 1e-9);
    }
  }
  EXPECT_NEAR(last_residual, 0.02, 1e-9);
}

TEST(TrajectoryGenerator, AJawPoseTurnedByHalfATurnKeepsTheJointsTheJawsAreSymmetric) {
  Rig rig;
  struct TurningPlanner final : ToolPlanner {
    double turn = 0.0;
    core::Pose tool_target(Ticks, const ObjectEstimate&) override {
      const Vec3 x(std::cos(0.3 + turn), std::sin(0.3 + turn), 0.0), z(0, 0, -1);
      core::Mat3 R;
      R << x, z.cross(x), z;
      return core::make_pose(R, Vec3(0.55, 0.05, 0.15));
    }
  } planner;
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, planner, kQStart);
  const Ticks period = rig.params.period_ticks();
  JointVector before{};
  for (int k = 0; k < 5; ++k) before = task.step(k * period).q;
  planner.turn = std::numbers::pi;  // the same gripper posture: x_T reversed, jaws the same
  const JointCommand& after = task.step(5 * period);
  ASSERT_EQ(after.status, IkStatus::kOk);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(after.q[i], before[i], 1e-9) << "joint " << i + 1;
  // And back: still no wrist motion, and no branch change.
  planner.turn = 0.0;
  const JointCommand& back = task.step(6 * period);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back.q[i], before[i], 1e-9) << "joint " << i + 1;
}

/// Points the tool down at a fixed place with x_T along `heading`, hands out the planner's jaw
/// policy and keeps the wrist room the task gave it.
struct JawPolicyPlanner final : ToolPlanner {
  double heading = 0.3;
  JawPolicy policy;
  WristRoom room;
  core::Pose tool_target(Ticks, const ObjectEstimate&) override {
    const Vec3 x(std::cos(heading), std::sin(heading), 0.0), z(0, 0, -1);
    core::Mat3 R;
    R << x, z.cross(x), z;
    return core::make_pose(R, Vec3(0.55, 0.05, 0.15));
  }
  void set_wrist_room(const WristRoom& r) override { room = r; }
  JawPolicy jaw_policy() const override { return policy; }
};

// The heading turning counter-clockwise 0.05 rad a period for up to 15 rad: more than q6's 532°.
struct HalfTurnRun {
  std::uint64_t limit_half_turns = 0, limit_holds = 0;
  double largest_step_rad = 0.0, lowest_q6 = 1e9;
};
HalfTurnRun turn_past_the_limit(bool allow) {
  Rig rig;
  JawPolicyPlanner planner;
  planner.policy.allow_limit_half_turn = allow;
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, planner, kQStart);
  const Ticks period = rig.params.period_ticks();
  HalfTurnRun out;
  double q6 = task.step(0).q[5];
  for (int k = 1; k <= 300; ++k) {
    planner.heading = 0.3 + 0.05 * k;
    const JointCommand& c = task.step(k * period);
    EXPECT_EQ(c.status, IkStatus::kOk);
    out.largest_step_rad = std::max(out.largest_step_rad, std::abs(c.q[5] - q6));
    out.lowest_q6 = std::min(out.lowest_q6, c.q[5]);
    q6 = c.q[5];
    // Held, the jaws fall behind the heading; past a quarter turn behind, the nearest
    // equivalent is the one inside again. A grasp never gets there: stop at 1 rad behind.
    if (task.limit_holds() >= 20) break;
  }
  out.limit_half_turns = task.limit_half_turns();
  out.limit_holds = task.limit_holds();
  return out;
}

TEST(TrajectoryGenerator, AtQ6sLimitTheJawsTurnByHalfATurnUnlessThePlannerForbidsIt) {
  const HalfTurnRun allowed = turn_past_the_limit(true);
  EXPECT_GT(allowed.limit_half_turns, 0u);
  EXPECT_GT(allowed.largest_step_rad, 3.0);  // a π swing in one command
  EXPECT_EQ(allowed.limit_holds, 0u);
  // Forbidden (the schema from INTERCEPT on): q6 stops at its limit and never swings.
  const HalfTurnRun held = turn_past_the_limit(false);
  EXPECT_EQ(held.limit_half_turns, 0u);
  EXPECT_GT(held.limit_holds, 0u);
  EXPECT_LT(held.largest_step_rad, 0.06);  // the heading's own 0.05 rad a period
  EXPECT_GE(held.lowest_q6, kPuma560Joints[5].min_rad);
  EXPECT_NEAR(held.lowest_q6, kPuma560Joints[5].min_rad, 1e-9);
}

TEST(TrajectoryGenerator, TheWristRoomIsQ6sDistanceToItsLimitsAndARequestedHalfTurnWidensIt) {
  Rig rig;
  JawPolicyPlanner planner;
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, planner, kQStart);
  const Ticks period = rig.params.period_ticks();
  const JointLimits& lim = kPuma560Joints[5];
  for (int k = 0; k < 3; ++k) task.step(k * period);
  // The tool points down: the heading turning counter-clockwise turns q6 down.
  ASSERT_TRUE(planner.room.valid);
  const double q6 = task.last().q[5];
  EXPECT_DOUBLE_EQ(planner.room.q6_rad, q6);
  EXPECT_NEAR(planner.room.heading_ccw_rad, q6 - lim.min_rad, 1e-12);
  EXPECT_NEAR(planner.room.heading_cw_rad, lim.max_rad - q6, 1e-12);
  // A request for counter-clockwise room: as many half turns up as fit, the jaws the same.
  const double ccw_before = q6 - lim.min_rad;
  planner.policy.half_turn_for_heading = +1;
  const double q6_after = task.step(3 * period).q[5];
  planner.policy.half_turn_for_heading = 0;
  const auto k = task.requested_half_turns();
  ASSERT_GE(k, 1u);
  EXPECT_NEAR(q6_after - q6, static_cast<double>(k) * std::numbers::pi, 1e-9);
  EXPECT_LE(q6_after, lim.max_rad);
  EXPECT_GT(q6_after + std::numbers::pi, lim.max_rad);  // no further one fits
  task.step(4 * period);
  EXPECT_NEAR(planner.room.heading_ccw_rad, ccw_before + static_cast<double>(k) * std::numbers::pi,
              1e-9);
}

TEST(TrajectoryGenerator, HeadingSmoothingFollowsASteadyTurnAndDampsJitter) {
  // Exact packets on the circle: the smoothed heading is the truth (the prediction turns it by
  // curvature × speed × Δt); the same packets with ±3° alternating jitter: the smoothed
  // heading's error is several times smaller than the packets'.
  auto worst_error = [](double alpha, double jitter_rad) {
    Rig rig;
    rig.params.heading_alpha = alpha;
    TrajectoryTask task(rig.params, rig.eq, rig.mailbox, rig.planner, kQStart);
    const Circle obj;
    const Ticks period = rig.params.period_ticks();
    double worst = 0.0;
    std::uint16_t seq = 0;
    for (Ticks t = 0; t <= 6 * core::kTicksPerSecond; t += period) {
      SetpointPacket p = obj.packet(seq, t - 15 * core::kTicksPerCycle, rig.params.host_horizon_s);
      p.heading_rad += (seq % 2 ? 1.0 : -1.0) * jitter_rad;
      ++seq;
      rig.mailbox.post(p);
      const JointCommand& c = task.step(t);
      if (t < 2 * core::kTicksPerSecond) continue;
      const double a = obj.v / obj.r * core::ticks_to_seconds(c.object.t);
      worst =
          std::max(worst, std::abs(std::remainder(c.object.heading_rad - a - std::numbers::pi / 2,
                                                  2.0 * std::numbers::pi)));
    }
    return worst;
  };
  EXPECT_LT(worst_error(0.15, 0.0), 1e-6);
  EXPECT_LT(worst_error(1.0, 0.0), 1e-6);
  const double jitter = 3.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(worst_error(1.0, jitter), jitter, 1e-6);  // unsmoothed: the jitter itself
  EXPECT_LT(worst_error(0.15, jitter), 0.2 * jitter);
}

TEST(TrajectoryGenerator, TargetsBelowTheSafetyFloorAreRaisedAndCounted) {
  Rig rig;
  rig.params.min_tool_z_m = 0.005;
  HoverPlanner under(-0.1);  // 0.1 m below the object: into the table
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, under, kQStart);
  SetpointPacket p;
  p.p_W = Vec3(0.58, 0.0, 0.01);
  rig.mailbox.post(p);
  const JointCommand& c = task.step(0);
  EXPECT_DOUBLE_EQ(c.X_WT.translation().z(), 0.005);
  EXPECT_EQ(task.floor_clamps(), 1u);
  HoverPlanner above(0.08);
  TrajectoryTask fine(rig.params, rig.eq, rig.mailbox, above, kQStart);
  fine.step(0);
  EXPECT_EQ(fine.floor_clamps(), 0u);
}

// A target over the ceiling (a host whose height ran away upwards) is lowered to it and
// counted, and the shaped tool point rising towards it brakes so that it never passes it.
TEST(TrajectoryGenerator, TargetsAboveTheSafetyCeilingAreLoweredAndTheToolStopsUnderIt) {
  Rig rig;
  rig.params.max_tool_z_m = 0.35;
  HoverPlanner high(0.8);  // 0.8 m above the object
  TrajectoryTask task(rig.params, rig.eq, rig.mailbox, high, kQStart);
  SetpointPacket p;
  p.p_W = Vec3(0.58, 0.0, 0.01);
  rig.mailbox.post(p);
  double top = -1.0;
  for (int i = 0; i < 200; ++i) {  // 4 s: long enough to rise from the start pose and settle
    const JointCommand& c = task.step(i * rig.params.period_ticks());
    EXPECT_DOUBLE_EQ(c.X_WT_planned.translation().z(), 0.35);
    top = std::max(top, c.X_WT.translation().z());
  }
  EXPECT_LE(top, 0.35);
  EXPECT_GT(top, 0.34);  // it did rise to the ceiling
  EXPECT_EQ(task.workspace_clamps(), 200u);
  rig.params.max_tool_z_m = rig.params.min_tool_z_m;  // no room between floor and ceiling
  EXPECT_THROW(rig.params.validate(), core::Error);
}

TEST(TrajectoryGenerator, MailboxKeepsTheNewestAndTheReaderRejectsOldPackets) {
  SetpointMailbox box;
  SetpointPacket a, b, out;
  a.seq = 1;
  b.seq = 2;
  EXPECT_FALSE(box.take(out));
  box.post(a);
  box.post(b);
  ASSERT_TRUE(box.take(out));
  EXPECT_EQ(out.seq, 2);
  EXPECT_FALSE(box.take(out));  // handed out once

  SharedLink link{SerialLinkParams{}};
  SetpointReader reader(link, box);
  link.send(0, encode_packet(b));
  link.send(0, encode_packet(a));  // older: rejected
  reader.poll(core::kTicksPerSecond);
  EXPECT_EQ(reader.receiver().accepted(), 1u);
  EXPECT_EQ(reader.receiver().rejected_out_of_order(), 1u);
}

TEST(TrajectoryGenerator, PeriodsAllocateNothingAndRunsRepeatBitForBit) {
  auto once = [](std::int64_t* allocs) {
    Rig rig;
    const Circle obj;
    std::vector<JointVector> q;
    q.reserve(1000);
    std::int64_t during = 0;
    const Ticks period = rig.params.period_ticks();
    std::uint16_t seq = 0;
    for (Ticks t = 0; t <= 5 * core::kTicksPerSecond; t += period) {
      rig.link.send(t, encode_packet(obj.packet(seq++, t - 15 * core::kTicksPerCycle, 0.35)));
      rig.reader.poll(t);
      const auto before = bench::operator_new_calls();
      const JointCommand& c = rig.task.step(t);
      if (t > period) during += bench::operator_new_calls() - before;
      q.push_back(c.q);
    }
    *allocs = during;
    return q;
  };
  std::int64_t a1 = 0, a2 = 0;
  const auto q1 = once(&a1), q2 = once(&a2);
  EXPECT_EQ(a1, 0);
  EXPECT_EQ(q1, q2);
}

TEST(TrajectoryGenerator, ThreadedModeRunsBothTasksAgainstAClock) {
  Rig rig;
  const Circle obj;
  ThreadedTrajectoryGenerator tg(rig.reader, rig.task);
  tg.start();
  std::uint16_t seq = 0;
  // The host: one packet per 1/60 s for 0.6 s, from this thread.
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::milliseconds(600);
  while (std::chrono::steady_clock::now() < t_end) {
    const Ticks now = tg.now();
    rig.link.send(now, encode_packet(obj.packet(seq++, now - 15 * core::kTicksPerCycle, 0.35)));
    const JointCommand c = tg.latest_command();  // read while the threads run
    EXPECT_TRUE(c.q[0] == c.q[0]);
    std::this_thread::sleep_for(std::chrono::microseconds(16667));
  }
  tg.stop();
  // The task runs period k at t0 + k·period at the earliest (it sleeps until then, and catches
  // up late periods back to back), so the periods it ran are bounded by the time that passed
  // up to stop(), measured here — not by the nominal 600 ms, which a loaded machine overruns.
  const double elapsed_periods =
      static_cast<double>(tg.now()) / static_cast<double>(rig.params.period_ticks());
  EXPECT_LE(static_cast<double>(tg.periods()), std::floor(elapsed_periods) + 1.0)
      << elapsed_periods << " periods of time passed";
  EXPECT_GE(tg.periods(), 10u);  // 600 ms is 30 periods; a third of them even under TSan
  EXPECT_GT(rig.reader.receiver().accepted(), 5u);
  const JointCommand last = tg.latest_command();
  EXPECT_TRUE(last.object.valid);
  EXPECT_EQ(last.t % rig.params.period_ticks(), 0);  // ticks on the period grid
}

TEST(TrajectoryGenerator, BadParametersNameTheField) {
  auto field_of = [](TrajectoryGeneratorParams p) {
    try {
      p.validate();
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("no error");
  };
  TrajectoryGeneratorParams p;
  EXPECT_EQ(field_of(p), "no error");
  p.period_s = 0.0205;
  EXPECT_EQ(field_of(p), "period_s");
  p = {};
  p.period_s = 0.03;
  EXPECT_EQ(field_of(p), "no error");
  p.abg_theta = 1.0;
  EXPECT_EQ(field_of(p), "abg_theta");
  p = {};
  p.max_extrapolation_s = 0.0;
  EXPECT_EQ(field_of(p), "max_extrapolation_s");
  p = {};
  p.heading_alpha = 0.0;
  EXPECT_EQ(field_of(p), "heading_alpha");
  p.heading_alpha = 1.5;
  EXPECT_EQ(field_of(p), "heading_alpha");
}

}  // namespace
}  // namespace trackgrasp::control
