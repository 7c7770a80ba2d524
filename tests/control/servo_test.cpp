// The joint servos (control/servo.hpp): the limits hold on the actual motion at every step,
// steps settle without overshoot, clipping and rate limiting are reported, the integration is
// deterministic and allocation-free, and the arm follows the TRACK circle of issue 5 with a
// steady-state error that the test reports.
#include "trackgrasp/control/servo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>
#include <string>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/jaw_alignment.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::control {
namespace {

using core::Ticks;

constexpr Ticks kMs = core::kTicksPerMillisecond;
constexpr Ticks kPeriod = 20 * kMs;  // the trajectory period (DESIGN §7)
// Limits are checked to rounding: a few ulps of the quantities involved.
constexpr double kRelTol = 1e-12;

// A mid-range pose, clear of every limit.
constexpr JointVector kMid = {0.0, 0.8, -2.2, 0.3, -0.6, 0.5};

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "servo");
    return e.field();
  }
  return "(no error)";
}

TEST(ServoParams, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_NO_THROW(JointServoParams{}.validate());
  auto bad = [](auto edit) {
    JointServoParams p;
    edit(p);
    return field_of([&] { p.validate(); });
  };
  EXPECT_EQ(bad([](JointServoParams& p) { p.step_ticks = 0; }), "step_ticks");
  EXPECT_EQ(bad([](JointServoParams& p) { p.step_ticks = kMs + 1; }), "step_ticks");  // < 1 kHz
  EXPECT_EQ(bad([](JointServoParams& p) { p.damping_ratio[2] = 0.7; }), "damping_ratio[2]");
  EXPECT_EQ(bad([](JointServoParams& p) { p.natural_frequency_radps[4] = 0.0; }),
            "natural_frequency_radps[4]");
  EXPECT_EQ(bad([](JointServoParams& p) { p.natural_frequency_radps[0] = 200.0; }),
            "natural_frequency_radps[0]");  // 2·ζ·ωn·h = 0.4: the 1 kHz loop cannot resolve it
  EXPECT_EQ(bad([](JointServoParams& p) { p.limits[1].max_speed_radps = 0.0; }),
            "limits[1].max_speed_radps");
  EXPECT_EQ(bad([](JointServoParams& p) { p.limits[3].max_accel_radps2 = NAN; }),
            "limits[3].max_accel_radps2");
  EXPECT_EQ(bad([](JointServoParams& p) { p.braking_fraction = 1.0; }), "braking_fraction");
  EXPECT_EQ(bad([](JointServoParams& p) { p.max_extrapolation_s = -0.1; }), "max_extrapolation_s");
  EXPECT_EQ(field_of([] { JointServo s({}, {0, 0, 0, 0, 0, 4.7}); }), "q0[5]");  // > 266°
  JointServo s({}, kMid);
  EXPECT_EQ(field_of([&] { s.set_command({0, 0, NAN, 0, 0, 0}); }), "q_cmd[2]");
  EXPECT_EQ(field_of([&] { s.advance_to(-1); }), "t");
}

// Steps every joint from kMid to the given targets together and checks every 1 ms step: speed,
// acceleration, and that the position moved along the step's constant-acceleration parabola
// (so its average speed is within the limit too). Returns the peaks, to show the limits bound.
struct StepPeaks {
  JointVector speed{}, accel{}, overshoot{};
  Ticks settled_at = -1;  // first tick from which every joint stays within kSettleTol
};
constexpr double kSettleTol = 1e-6;  // rad: well below the 0.1 mm the FK of 1e-4 rad would move

StepPeaks run_step(const JointServoParams& params, const JointVector& from, const JointVector& to,
                   Ticks duration) {
  JointServo servo(params, from);
  const CommandReport report = servo.set_command(to);
  EXPECT_FALSE(report.clipped());
  const double h = core::ticks_to_seconds(params.step_ticks);
  StepPeaks peaks;
  while (servo.now() < duration) {
    const JointVector q0 = servo.q(), v0 = servo.qd();
    servo.advance_to(servo.now() + params.step_ticks);
    bool settled = true;
    for (std::size_t i = 0; i < 6; ++i) {
      const JointLimits& l = params.limits[i];
      const double v = servo.qd()[i], a = (v - v0[i]) / h;
      EXPECT_LE(std::abs(v), l.max_speed_radps * (1 + kRelTol))
          << "joint " << i + 1 << " at tick " << servo.now();
      EXPECT_LE(std::abs(a), l.max_accel_radps2 * (1 + 1e-9))  // Δv/h loses digits to h
          << "joint " << i + 1 << " at tick " << servo.now();
      EXPECT_NEAR(servo.q()[i] - q0[i], 0.5 * h * (v0[i] + v), 1e-15)
          << "joint " << i + 1 << " at tick " << servo.now();
      peaks.speed[i] = std::max(peaks.speed[i], std::abs(v));
      peaks.accel[i] = std::max(peaks.accel[i], std::abs(a));
      // Overshoot: how far the joint went past the target, in the direction of the step.
      const double past = (servo.q()[i] - to[i]) * (to[i] > from[i] ? 1.0 : -1.0);
      peaks.overshoot[i] = std::max(peaks.overshoot[i], past);
      settled =
          settled && std::abs(servo.q()[i] - to[i]) <= kSettleTol && std::abs(v) <= kSettleTol;
    }
    if (!settled)
      peaks.settled_at = -1;
    else if (peaks.settled_at < 0)
      peaks.settled_at = servo.now();
  }
  return peaks;
}

TEST(ServoStep, LargeSetpointStepNeverExceedsSpeedOrAccelerationLimitsAtAnyStep) {
  // Large moves in both directions: every joint reaches its speed and acceleration limit.
  const JointVector to = {2.0, -0.5, 0.3, -1.8, 1.5, -3.5};
  const StepPeaks p = run_step({}, kMid, to, 4 * core::kTicksPerSecond);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_GT(p.speed[i], 0.999 * kPuma560Joints[i].max_speed_radps) << "joint " << i + 1;
    EXPECT_GT(p.accel[i], 0.999 * kPuma560Joints[i].max_accel_radps2) << "joint " << i + 1;
  }
}

TEST(ServoStep, StepsOfEverySizeSettleToTheCommandWithoutOvershoot) {
  // From inside the linear range (1 mrad) to across most of a joint's range (3 rad).
  for (double size : {1e-3, 1e-2, 0.1, 1.0, 3.0}) {
    for (double sign : {1.0, -1.0}) {
      JointVector to = kMid;
      for (std::size_t i = 0; i < 6; ++i) to[i] += sign * size * (i % 2 ? 1.0 : 0.5);
      for (std::size_t i = 0; i < 6; ++i)
        to[i] = std::clamp(to[i], kPuma560Joints[i].min_rad, kPuma560Joints[i].max_rad);
      const StepPeaks p = run_step({}, kMid, to, 5 * core::kTicksPerSecond);
      ASSERT_GE(p.settled_at, 0) << "step " << sign * size << " rad did not settle in 5 s";
      // The slowest joint moves 3 rad at 1.5 rad/s: 2 s of cruise, the ramps, and the PD's tail
      // from d_lin down to 1e-6 rad (ωn·t ≈ 13: 0.5 s).
      EXPECT_LT(p.settled_at, 7 * core::kTicksPerSecond / 2) << "step " << sign * size;
      for (std::size_t i = 0; i < 6; ++i)
        EXPECT_LT(p.overshoot[i], 1e-9) << "joint " << i + 1 << ", step " << sign * size;
    }
  }
}

TEST(ServoStep, SmallStepFollowsTheCriticallyDampedPdResponse) {
  // 1 mrad on joint 1: a_max/Kp = 6.4 mrad, so no limit binds and the response is the PD's
  // e(t) = e0·(1 + ωn·t)·e^{−ωn·t} (ζ = 1). The 1 kHz scheme differs from the continuous
  // response by O(ωn·h) = 2.5 % of the peak slope's worth; 2 % of e0 holds it.
  const double e0 = 1e-3, wn = JointServoParams{}.natural_frequency_radps[0];
  JointVector to = kMid;
  to[0] += e0;
  JointServo servo({}, kMid);
  servo.set_command(to);
  double worst = 0.0;
  for (int ms = 1; ms <= 400; ++ms) {
    servo.advance_to(ms * kMs);
    const double t = ms * 1e-3;
    const double e_pd = e0 * (1 + wn * t) * std::exp(-wn * t);
    worst = std::max(worst, std::abs((to[0] - servo.q()[0]) - e_pd));
  }
  EXPECT_LT(worst, 0.02 * e0);
  RecordProperty("max_deviation_from_pd_rad", std::to_string(worst));
}

TEST(ServoStep, TwoKilohertzStepAlsoRespectsTheLimitsAndSettles) {
  JointServoParams params;
  params.step_ticks = kMs / 2;
  const JointVector to = {1.0, 0.0, -1.0, 1.0, 0.5, 2.0};
  const StepPeaks p = run_step(params, kMid, to, 4 * core::kTicksPerSecond);
  ASSERT_GE(p.settled_at, 0);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_LT(p.overshoot[i], 1e-9) << "joint " << i + 1;
}

TEST(ServoCommand, CommandsBeyondTheLimitsAreClippedReportedAndNeverPassed) {
  JointServo servo({}, kMid);
  JointVector beyond = kMid;
  beyond[1] = kPuma560Joints[1].max_rad + 0.5;  // q2 above 225°
  beyond[5] = kPuma560Joints[5].min_rad - 1.0;  // q6 below −266°
  const CommandReport r = servo.set_command(beyond);
  EXPECT_EQ(r.position_clipped, JointMask((1u << 1) | (1u << 5)));
  EXPECT_EQ(r.velocity_clipped, 0);
  EXPECT_TRUE(servo.last_command_clipped(1));
  EXPECT_TRUE(servo.last_command_clipped(5));
  EXPECT_FALSE(servo.last_command_clipped(0));
  EXPECT_EQ(servo.clipped_commands(), 1);
  EXPECT_EQ(servo.commanded_q()[1], kPuma560Joints[1].max_rad);
  EXPECT_EQ(servo.commanded_q()[5], kPuma560Joints[5].min_rad);
  for (int ms = 1; ms <= 4000; ++ms) {
    servo.advance_to(ms * kMs);
    ASSERT_LE(servo.q()[1], kPuma560Joints[1].max_rad) << "ms " << ms;
    ASSERT_GE(servo.q()[5], kPuma560Joints[5].min_rad) << "ms " << ms;
  }
  EXPECT_NEAR(servo.q()[1], kPuma560Joints[1].max_rad, kSettleTol);
  EXPECT_NEAR(servo.q()[5], kPuma560Joints[5].min_rad, kSettleTol);

  // A command velocity beyond the speed limit is clipped and reported too.
  const CommandReport rv = servo.set_command(kMid, {0, 0, 0, 5.0, 0, 0});
  EXPECT_EQ(rv.position_clipped, 0);
  EXPECT_EQ(rv.velocity_clipped, JointMask(1u << 3));
  EXPECT_EQ(servo.commanded_qd()[3], kPuma560Joints[3].max_speed_radps);
  EXPECT_EQ(servo.clipped_commands(), 2);
  // An in-limits command clears the flags and leaves the counter.
  EXPECT_FALSE(servo.set_command(kMid).clipped());
  EXPECT_FALSE(servo.last_command_clipped(1));
  EXPECT_EQ(servo.clipped_commands(), 2);
}

TEST(ServoCommand, MovingReferenceStopsAtTheLimitAndAfterTheExtrapolationHorizon) {
  JointServo servo({}, kMid);
  // q5 from −0.6 rad at 2 rad/s towards its +100° limit (1.745 rad): r stops there.
  servo.set_command(kMid, {0, 0, 0, 0, 2.0, 0});
  servo.advance_to(150 * kMs);
  EXPECT_NEAR(servo.reference_q()[4], kMid[4] + 2.0 * 0.1, 1e-12);  // stopped at the 0.1 s horizon
  servo.set_command(kMid, {0, 0, 0, 0, 2.0, 0});                    // renewed: moves again
  for (int k = 0; k < 150; ++k) {
    servo.advance_to(servo.now() + kPeriod);
    JointVector q = servo.reference_q();
    q[4] = std::min(q[4], kPuma560Joints[4].max_rad);
    servo.set_command(q, {0, 0, 0, 0, 2.0, 0});
    ASSERT_LE(servo.q()[4], kPuma560Joints[4].max_rad);
  }
  EXPECT_NEAR(servo.q()[4], kPuma560Joints[4].max_rad, kSettleTol);
}

TEST(ServoTiming, AdvanceToTakesWholeStepsAndKeepsTheRemainder) {
  JointServo servo({}, kMid, 1000);
  servo.set_command({0.1, 0.8, -2.2, 0.3, -0.6, 0.5});
  servo.advance_to(1000 + kMs + kMs / 2);
  EXPECT_EQ(servo.now(), 1000 + kMs);
  EXPECT_EQ(servo.steps(), 1);
  servo.advance_to(1000 + 2 * kMs);
  EXPECT_EQ(servo.now(), 1000 + 2 * kMs);
  EXPECT_EQ(servo.steps(), 2);
  servo.advance_to(1000 + 2 * kMs + kMs - 1);
  EXPECT_EQ(servo.steps(), 2);
}

TEST(ServoTiming, AnyChunkingOfTimeGivesTheSameBits) {
  constexpr std::uint32_t kSeed = 2024;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<Ticks> chunk(1, 3 * kMs);
  JointServo a({}, kMid), b({}, kMid), c({}, kMid);
  for (int k = 1; k <= 100; ++k) {
    JointVector q = kMid, qd{};
    for (std::size_t i = 0; i < 6; ++i) {
      q[i] += 0.5 * u(rng);
      qd[i] = 0.5 * u(rng);
    }
    for (JointServo* s : {&a, &b, &c}) s->set_command(q, qd);
    const Ticks t = k * kPeriod;
    a.advance_to(t);                                                                // one call
    while (b.now() < t) b.advance_to(b.now() + kMs);                                // step by step
    for (Ticks s = c.now(); s < t;) c.advance_to(s = std::min(t, s + chunk(rng)));  // ragged
    ASSERT_EQ(a.now(), t);
    ASSERT_EQ(b.now(), t);
    ASSERT_EQ(c.now(), t);
    for (std::size_t i = 0; i < 6; ++i) {
      ASSERT_EQ(a.q()[i], b.q()[i]) << "seed " << kSeed << ", period " << k;
      ASSERT_EQ(a.q()[i], c.q()[i]) << "seed " << kSeed << ", period " << k;
      ASSERT_EQ(a.qd()[i], c.qd()[i]) << "seed " << kSeed << ", period " << k;
    }
  }
}

TEST(ServoTiming, IntegrationAndCommandsDoNotAllocate) {
  JointServo servo({}, kMid);
  CommandRateLimiter shaper(kMid);
  JointVector target = kMid;
  const std::int64_t before = bench::operator_new_calls();
  for (int k = 1; k <= 100; ++k) {
    target[0] = kMid[0] + 0.5 * std::sin(0.1 * k);
    const RateLimitedCommand& c = shaper.shape(target, kPeriod);
    servo.set_command(c.q, c.qd_radps);
    servo.advance_to(k * kPeriod);
  }
  EXPECT_EQ(bench::operator_new_calls() - before, 0);
  EXPECT_EQ(servo.steps(), 2000);
}

TEST(ServoRateLimit, ScaleAllKeepsTheDirectionAndReportsTheFastJoint) {
  const double dt = core::ticks_to_seconds(kPeriod);
  JointVector want = kMid;
  want[0] += 2.0 * kPuma560Joints[0].max_speed_radps * dt;  // twice q1's speed
  want[3] += 0.5 * kPuma560Joints[3].max_speed_radps * dt;  // half q4's
  const RateLimitedCommand c = limit_command_rate(kMid, want, kPeriod);
  EXPECT_EQ(c.limited, JointMask(1u << 0));
  EXPECT_NEAR(c.scale, 0.5, 1e-12);
  EXPECT_NEAR(c.qd_radps[0], kPuma560Joints[0].max_speed_radps, 1e-9);
  EXPECT_NEAR(c.q[3] - kMid[3], 0.5 * (want[3] - kMid[3]), 1e-15);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_LE(std::abs(c.qd_radps[i]), kPuma560Joints[i].max_speed_radps * (1 + kRelTol));

  const RateLimitedCommand p = limit_command_rate(kMid, want, kPeriod, RateLimitMode::kPerJoint);
  EXPECT_EQ(p.limited, JointMask(1u << 0));
  EXPECT_NEAR(p.qd_radps[0], kPuma560Joints[0].max_speed_radps, 1e-9);
  EXPECT_EQ(p.q[3], want[3]);  // unlimited joints stay on schedule
}

TEST(ServoRateLimit, ScaleArmClampRollScalesJointsOneToFiveAndClampsTheRollAlone) {
  const double dt = core::ticks_to_seconds(kPeriod);
  JointVector want = kMid;
  want[1] += 2.0 * kPuma560Joints[1].max_speed_radps * dt;  // twice q2's speed
  want[2] += 0.5 * kPuma560Joints[2].max_speed_radps * dt;  // half q3's
  want[5] += 3.0 * kPuma560Joints[5].max_speed_radps * dt;  // a jaw flip under way
  const RateLimitedCommand c =
      limit_command_rate(kMid, want, kPeriod, RateLimitMode::kScaleArmClampRoll);
  EXPECT_EQ(c.limited, JointMask((1u << 1) | (1u << 5)));
  EXPECT_NEAR(c.qd_radps[1], kPuma560Joints[1].max_speed_radps, 1e-9);
  // q3 slows with q2 (the arm stays on its joint-space segment), not with q6.
  EXPECT_NEAR(c.q[2] - kMid[2], 0.5 * (want[2] - kMid[2]), 1e-15);
  EXPECT_NEAR(c.qd_radps[5], kPuma560Joints[5].max_speed_radps, 1e-9);
  // A roll alone over its limit slows nothing else.
  JointVector roll = kMid;
  roll[0] += 0.5 * kPuma560Joints[0].max_speed_radps * dt;
  roll[5] += 3.0 * kPuma560Joints[5].max_speed_radps * dt;
  const RateLimitedCommand r =
      limit_command_rate(kMid, roll, kPeriod, RateLimitMode::kScaleArmClampRoll);
  EXPECT_EQ(r.q[0], roll[0]);
  EXPECT_EQ(r.limited, JointMask(1u << 5));
}

TEST(ServoRateLimit, LimiterCountsAndPassesFeasibleCommandsUnchanged) {
  CommandRateLimiter shaper(kMid);
  JointVector want = kMid;
  want[5] += 0.01;  // 0.5 rad/s: feasible
  const RateLimitedCommand& ok = shaper.shape(want, kPeriod);
  EXPECT_EQ(ok.limited, 0);
  EXPECT_EQ(ok.q, want);  // bit for bit
  EXPECT_EQ(shaper.limited_commands(), 0);
  // A π jump of q6 (what a flip of the jaws would ask): spread over periods at 4 rad/s.
  want[5] += std::numbers::pi;
  int periods = 0;
  while (shaper.previous()[5] != want[5] && periods < 100) {
    shaper.shape(want, kPeriod);
    ++periods;
  }
  EXPECT_EQ(periods, int(std::ceil(std::numbers::pi / (4.0 * 0.02))));
  EXPECT_EQ(shaper.limited_commands(), periods - 1);  // the last one fits
  EXPECT_EQ(field_of([&] { shaper.shape(want, 0); }), "dt_ticks");
}

// --- The TRACK circle (issue 5, Tests: "the arm follows a 30 cm/s circle in the track plane,
// and the steady-state error is reported") ------------------------------------------------

struct CircleResult {
  double max_error_m = 0.0, rms_error_m = 0.0;
  double max_jaw_error_rad = 0.0;  // |angle of y_T off the perpendicular to the heading|
  std::int64_t rate_limited = 0, clipped = 0, jaw_forced = 0;
};

// The default scene: the tool hovers 0.08 m (issue 5's safety height) above the 0.06 m train,
// gripper pointing down, jaws across the heading, over a 0.15 m circle about the track centre
// at 0.30 m/s. Every 20 ms: the transform equation and the nearest IK from the last command,
// jaw alignment for q6, the rate limiter, then the servo at 1 kHz for 20 steps. The error is the
// tool position from FK of the actual joints against the circle at the same tick, measured
// every 1 ms from `settle_s` to the end of one lap.
CircleResult run_circle(bool velocity_feedforward, double settle_s) {
  const world::WorldParams wp = world::default_world_params();
  const TransformEquation eq = TransformEquation::with_gripper(wp.X_WS, wp.gripper_length_m);
  constexpr double kRadiusM = 0.15, kSpeedMps = 0.30, kHoverM = 0.08;
  const double omega = kSpeedMps / kRadiusM;
  const core::Vec3 centre = wp.track.centre_W + core::Vec3(0.0, 0.0, wp.train.height_m + kHoverM);
  auto p_at = [&](Ticks t) {
    const double a = omega * core::ticks_to_seconds(t);
    return core::Vec3(centre + kRadiusM * core::Vec3(std::cos(a), std::sin(a), 0.0));
  };
  auto heading_at = [&](Ticks t) {
    return omega * core::ticks_to_seconds(t) + std::numbers::pi / 2;
  };
  auto X_WT_at = [&](Ticks t) {
    return core::make_pose(R_WT_down_jaws_across(heading_at(t)), p_at(t));
  };
  // Start at rest in the hovering configuration (right arm, elbow up, no flip; ik_path_test).
  const IkSolutions first = puma560_ik(eq.X_ST6_for_tool(X_WT_at(0)), kPuma560Qz);
  JointVector q0 = kPuma560Qz;
  for (int k = 0; k < first.count; ++k) {
    const IkSolution& s = first.solution[static_cast<std::size_t>(k)];
    if (s.arm == Arm::kRight && s.elbow == Elbow::kUp && s.wrist == Wrist::kNoFlip) q0 = s.q;
  }
  JointServo servo({}, q0);
  CommandRateLimiter shaper(q0);
  CircleResult out;
  double sum2 = 0.0;
  int n = 0;
  const Ticks lap = core::seconds_to_ticks(2.0 * std::numbers::pi / omega);
  const Ticks settle = core::seconds_to_ticks(settle_s);
  for (Ticks t = 0; t + kPeriod <= lap; t += kPeriod) {
    IkChoice c = ik_for_tool(eq, X_WT_at(t), shaper.previous());
    EXPECT_TRUE(ik_status_has_joints(c.status)) << "tick " << t;
    const JawAlignment j =
        jaw_q6_for_heading(heading_at(t), eq.X_WS().linear(), c.q, shaper.previous()[5]);
    EXPECT_EQ(j.status, JawAlignStatus::kOk);
    out.jaw_forced += j.limit_forced ? 1 : 0;
    c.q[5] = j.q6_rad;
    const RateLimitedCommand& cmd = shaper.shape(c.q, kPeriod);
    servo.advance_to(t);
    if (velocity_feedforward)
      servo.set_command(cmd.q, cmd.qd_radps);
    else
      servo.set_command(cmd.q);
    for (Ticks s = t + kMs; s <= t + kPeriod; s += kMs) {
      servo.advance_to(s);
      if (s < settle) continue;
      const core::Pose X_WT = eq.X_WT(puma560_fk(servo.q()));
      const double e = (X_WT.translation() - p_at(s)).norm();
      out.max_error_m = std::max(out.max_error_m, e);
      sum2 += e * e;
      ++n;
      const double h = heading_at(s);
      const double across = X_WT.linear().col(1).dot(core::Vec3(std::cos(h), std::sin(h), 0));
      out.max_jaw_error_rad = std::max(out.max_jaw_error_rad, std::asin(std::abs(across)));
    }
  }
  out.rms_error_m = std::sqrt(sum2 / std::max(n, 1));
  out.rate_limited = shaper.limited_commands();
  out.clipped = servo.clipped_commands();
  return out;
}

void report(const char* name, const CircleResult& r) {
  ::testing::Test::RecordProperty(std::string(name) + "_max_error_mm",
                                  std::to_string(1e3 * r.max_error_m));
  ::testing::Test::RecordProperty(std::string(name) + "_rms_error_mm",
                                  std::to_string(1e3 * r.rms_error_m));
  ::testing::Test::RecordProperty(std::string(name) + "_max_jaw_error_deg",
                                  std::to_string(r.max_jaw_error_rad * 180 / std::numbers::pi));
  std::cout << "[ servo circle ] " << name << ": steady-state tool error max "
            << 1e3 * r.max_error_m << " mm, rms " << 1e3 * r.rms_error_m << " mm; jaw angle max "
            << r.max_jaw_error_rad * 180 / std::numbers::pi << " deg\n";
}

// Steady state: the arm starts at rest while the circle moves at full speed; the transient has
// the servo's time constant 1/ωn = 40 ms, so after 1 s (25 of them) it is gone.
constexpr double kSettleS = 1.0;

TEST(ServoCircle, ArmFollowsThirtyCentimetrePerSecondCircleWithVelocityFeedforward) {
  const CircleResult r = run_circle(true, kSettleS);
  report("feedforward", r);
  // What the model predicts: with the command's velocity fed forward the PD's error is about
  // q̈/ωn²; the circle's joint accelerations reach 1.6 (q1) and 2.3 (q3) rad/s², so 2.5–3.6
  // mrad, 2–3 mm at the tool, over a floor of 0.36 mm from extrapolating each 20 ms command at
  // a backward-difference velocity (the reference's own error). Measured while choosing the
  // gains: 2.9 mm at ωn = 25 rad/s, 1.2 at 50, 0.7 at 100 (docs/servo_gripper.md). The bound,
  // 5 mm, is a quarter of the ±20 mm the open jaws (0.09 m) leave around the 0.05 m train: the
  // servo must not spend more than that of the grasp's margin.
  EXPECT_LT(r.max_error_m, 5e-3);
  EXPECT_LT(r.max_jaw_error_rad, 2.0 * std::numbers::pi / 180);  // the jaws across to 2°
  EXPECT_EQ(r.rate_limited, 0);  // the circle asks for no more than the limits
  EXPECT_EQ(r.clipped, 0);
  EXPECT_EQ(r.jaw_forced, 0);  // one lap fits q6's range without a half-turn
}

TEST(ServoCircle, HeldSetpointsLagTheCircleByThePdTimeConstant) {
  const CircleResult r = run_circle(false, kSettleS);
  report("setpoint", r);
  // A held setpoint makes the PD a type-1 loop: as a linear PD it would lag the ω = 2 rad/s
  // circle by the phase 2ζ(ω/ωn)/(1 − (ω/ωn)²) = 0.161 rad, plus half a period of the 20 ms
  // zero-order hold (0.02 rad): 0.15 m · 0.18 rad ≈ 27 mm. The braking curve only lowers the
  // speed asked for a given error (σ(d) ≤ k·d), so the lag is at least that: the lower bound,
  // with margin, 20 mm rms. Where a joint's speed v exceeds k·d_lin it lags by
  // v²/(2·a_b) + d_lin/2 instead of v/k — at the circle's peak joint speeds (q1 0.73, q3 0.94
  // rad/s) about twice as much — so the upper bound is 75 mm, about 2.5 times the linear lag:
  // the arm lags but still follows the circle.
  EXPECT_GT(r.rms_error_m, 20e-3);
  EXPECT_LT(r.max_error_m, 75e-3);
  EXPECT_EQ(r.rate_limited, 0);
}

}  // namespace
}  // namespace trackgrasp::control
