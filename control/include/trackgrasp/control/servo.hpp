#pragma once
// The arm's joint servos (DESIGN §7, issue 5 "Servo and gripper"): each of the six joints follows
// its commanded angle through a PD servo whose actual motion obeys the joint speed and
// acceleration limits of puma560.hpp, so the real arm lags the command.
//
//     JointServo servo(JointServoParams{}, q_start, t_now);   // at rest at q_start
//     CommandRateLimiter shaper(q_start);                     // no command asks for more speed
//     every trajectory tick (20 ms):
//         const RateLimitedCommand& c = shaper.shape(ik_choice.q, period_ticks);
//         servo.advance_to(t);                 // integrate up to the tick, in whole 1 ms steps
//         servo.set_command(c.q, c.qd_radps);  // clipped into the joint limits and reported
//     servo.q(), servo.qd(): the actual joints; servo.commanded_q(): what was asked.
//
// Equations, per joint, one step of h = step_ticks (1 ms by default, never longer) from tick n:
//
//     r[n]  = clamp(q_c + v_c·min(n − n_c, N_x)·h, q_min, q_max)   the reference: the command
//             extrapolated at its velocity v_c (0 for a plain setpoint) since it was given at
//             step n_c, for at most N_x steps; v_f = v_c while r moves, else 0
//     e     = r[n] − q[n]
//     v_d   = v_f + sign(e)·σ(|e|), clamped to ±v_max and to ±σ(distance to the limit ahead)
//     a[n]  = clamp(Kd·(v_d − qd[n]), ±a_max)
//     q[n+1]  = q[n] + h·qd[n] + h²/2·a[n]     (exact for the constant acceleration of the step)
//     qd[n+1] = qd[n] + h·a[n]
//
//     σ(d)  = k·d                          for d ≤ d_lin = a_b/k²      k = Kp/Kd, a_b = β·a_max
//           = √(2·a_b·(d − d_lin/2))       beyond it
//
// with Kp = ωn², Kd = 2ζωn. Within d_lin of the reference (20 mrad on joints 1–3, 51 mrad on
// 4–6 with the defaults) this is exactly the PD law a = Kp·(r − q) + Kd·(v_f − qd), written as
// a position loop of gain k feeding a velocity loop of gain Kd so that the speed limit is a
// clamp on v_d and cannot wind up. σ is the speed from which the joint can still stop in the
// distance d with the deceleration a_b (the two pieces meet with equal value and slope at d_lin,
// so following σ never asks for more than a_b: the "sqrt controller" of ArduPilot's
// libraries/AP_Math/control.cpp). Without it a large step reaches v_max, the linear law asks for
// the deceleration too late, the acceleration clamp cannot deliver it, and the joint overshoots;
// with it a step of any size settles without overshoot (tested from 1 mrad to 3 rad), and a
// joint approaches a position limit as it would a step to it, so it never passes one. Because
// Kd·h < 1 the velocity never passes v_d, so |qd| ≤ v_max and |a| ≤ a_max hold at every step,
// and the motion between steps is the constant-acceleration parabola: these are limits on the
// actual motion, not on the command.
//
// Timing contract: the state lives on the step grid t0 + k·h. advance_to(t) takes the
// floor((t − now)/h) whole steps, so it never passes t and a later call takes the remainder;
// any way of cutting [t0, t] into advance_to calls gives the same bits (no floating time is
// accumulated: the elapsed time of the reference is an integer step count times h). A command
// takes effect from now(): the first step it shapes is the one starting at now().
// Nothing allocates after construction.
#include <array>
#include <cstdint>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::control {

/// Bit i set: joint i+1. Joints are numbered 1..6 in messages, 0..5 in arrays.
using JointMask = std::uint8_t;

struct JointServoParams {
  /// The integration step, ticks. At most 1 ms (issue 5: 1 kHz or finer); 1 ms = 6000 ticks.
  core::Ticks step_ticks = core::kTicksPerMillisecond;
  /// ωn per joint, rad/s. 25 rad/s (4 Hz): ωn·h = 0.025 at 1 kHz, so the sampled loop behaves as
  /// the continuous one; 1/ωn = 40 ms is two trajectory periods, so the servo smooths the 20 ms
  /// command steps instead of reproducing them; and the servo is the linear PD within d_lin =
  /// β·a_max·(2ζ/ωn)² = 20 mrad on joints 1–3 (51 mrad on 4–6) of its reference, beyond which
  /// the limits shape the motion. Not a PUMA figure (none is sourced): an assumption, like the
  /// speed limits.
  JointVector natural_frequency_radps = {25.0, 25.0, 25.0, 25.0, 25.0, 25.0};
  /// ζ per joint. 1 (critically damped): the fastest response without overshoot. Must be ≥ 1:
  /// the servo is meant never to overshoot its reference.
  JointVector damping_ratio = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  /// Position, speed and acceleration limits (puma560.hpp, PUMA560.md's assumptions).
  std::array<JointLimits, 6> limits = kPuma560Joints;
  /// β: the fraction of a_max that the braking curve σ plans with, in (0, 1). The rest is
  /// margin for the velocity loop's lag (1/Kd = 20 ms) behind the curve.
  double braking_fraction = 0.8;
  /// N_x·h: how long a command's velocity is extrapolated before the reference stops (s,
  /// rounded to whole steps). Covers late trajectory ticks; if the commands stop altogether the
  /// arm comes to rest instead of running on.
  double max_extrapolation_s = 0.1;

  /// Throws core::Error("servo", field, expected) naming the first bad field: step_ticks in
  /// [1, 6000]; ωn > 0 with 2·ζ·ωn·h ≤ 0.2 (the step must resolve the loop); 1 ≤ ζ ≤ 10;
  /// finite limits with min < max, speed > 0, acceleration > 0; 0 < β < 1;
  /// 0 ≤ max_extrapolation_s ≤ 10.
  void validate() const;
};

/// What became of one command: the joints whose angle lay beyond the joint limits and was
/// clipped onto them, and those whose commanded velocity exceeded the speed limit.
struct CommandReport {
  JointMask position_clipped = 0;
  JointMask velocity_clipped = 0;
  bool clipped() const { return position_clipped != 0 || velocity_clipped != 0; }
};

class JointServo {
 public:
  /// At rest at q0 at tick t0, commanded to stay there. Throws core::Error("servo", ...) for
  /// bad params (validate()) or a q0 that is not finite or lies outside the joint limits.
  explicit JointServo(const JointServoParams& params = {}, const JointVector& q0 = kPuma560Qz,
                      core::Ticks t0 = 0);

  /// Back to rest at q0, tick t0, with the counters cleared. Same checks as the constructor.
  void reset(const JointVector& q0, core::Ticks t0);

  /// A setpoint: the reference holds q_cmd (after clipping into the limits) from now().
  CommandReport set_command(const JointVector& q_cmd);
  /// A setpoint moving at qd_cmd (rad/s; clipped to ±v_max) from now(): the PD then tracks a
  /// moving reference without the lag Kd·v/Kp of a held one. Throws core::Error("servo",
  /// "q_cmd" / "qd_cmd", ...) for a non-finite entry (the state is then unchanged).
  CommandReport set_command(const JointVector& q_cmd, const JointVector& qd_cmd);

  /// Integrates whole steps from now() up to t (see the timing contract above). Throws
  /// core::Error("servo", "t", ...) when t < now().
  void advance_to(core::Ticks t);

  core::Ticks now() const { return t_; }
  core::Ticks step_ticks() const { return params_.step_ticks; }
  /// Steps taken since construction or reset.
  std::int64_t steps() const { return steps_; }

  /// The actual joints, rad; their velocities, rad/s; the acceleration of the last step, rad/s².
  const JointVector& q() const { return q_; }
  const JointVector& qd() const { return qd_; }
  const JointVector& qdd() const { return qdd_; }
  /// The last command after clipping (angles and velocities), and the reference r at now().
  const JointVector& commanded_q() const { return q_cmd_; }
  const JointVector& commanded_qd() const { return qd_cmd_; }
  JointVector reference_q() const;

  /// Commands with at least one joint clipped (angle or velocity) since construction or reset.
  std::int64_t clipped_commands() const { return clipped_commands_; }
  /// The report of the last command (all clear before the first).
  const CommandReport& last_command_report() const { return last_report_; }
  /// Whether joint i (0..5) of the last command was clipped onto a position limit.
  bool last_command_clipped(int joint) const {
    return (last_report_.position_clipped >> joint) & 1u;
  }

  const JointServoParams& params() const { return params_; }

 private:
  void step();
  double reference(std::size_t i, double elapsed_s, bool* moving) const;
  double stopping_speed(std::size_t i, double distance) const;

  JointServoParams params_;
  // Per joint, precomputed from params_.
  JointVector k_{}, kd_{};      // the position loop's Kp/Kd and the velocity loop's Kd, 1/s
  JointVector ab_{}, d_lin_{};  // β·a_max (rad/s²) and the linear range ab/k² (rad)
  double h_s_ = 0.0;
  std::int64_t max_extrapolation_steps_ = 0;

  core::Ticks t_ = 0;
  std::int64_t steps_ = 0;
  JointVector q_{}, qd_{}, qdd_{};
  JointVector q_cmd_{}, qd_cmd_{};
  std::int64_t steps_since_command_ = 0;
  std::int64_t clipped_commands_ = 0;
  CommandReport last_report_;
};

/// A command shaped so that it asks for no more than the speed limits: the move from
/// previous_command would take each joint i at |Δq_i|/dt.
struct RateLimitedCommand {
  JointVector q{};         // the shaped command, rad
  JointVector qd_radps{};  // (q − previous_command)/dt: the velocity to command with it
  JointMask limited = 0;   // joints whose requested speed exceeded their limit
  /// kScaleAll: the fraction of the requested move that was kept (1 when nothing was limited).
  double scale = 1.0;
};

enum class RateLimitMode : std::uint8_t {
  /// The whole move is scaled by one factor so that the fastest joint runs at its limit: the
  /// command stays on the joint-space segment towards new_command (the other joints slow too).
  kScaleAll,
  /// Each joint is clamped on its own: joints within their limits stay on schedule, the
  /// direction of the move changes.
  kPerJoint,
  /// Joints 1–5 scaled by one factor (they place the tool point: the move stays on the
  /// joint-space segment, the tool near its Cartesian path), joint 6 clamped on its own (its
  /// roll about the approach axis does not move the tool point, and a half turn of the jaws
  /// must not slow the arm).
  kScaleArmClampRoll,
};

/// Shapes new_command so that reaching it from previous_command in dt_ticks needs at most each
/// joint's max_speed_radps. Throws core::Error("servo", "dt_ticks", ...) unless dt_ticks > 0,
/// and ("servo", "new_command", ...) for a non-finite entry.
RateLimitedCommand limit_command_rate(const JointVector& previous_command,
                                      const JointVector& new_command, core::Ticks dt_ticks,
                                      RateLimitMode mode = RateLimitMode::kScaleAll,
                                      const std::array<JointLimits, 6>& limits = kPuma560Joints);

/// limit_command_rate with the previous command kept, and the limiting counted.
class CommandRateLimiter {
 public:
  explicit CommandRateLimiter(const JointVector& initial_command,
                              RateLimitMode mode = RateLimitMode::kScaleAll,
                              const std::array<JointLimits, 6>& limits = kPuma560Joints);
  /// Shapes new_command against the last shaped command, which it then replaces.
  const RateLimitedCommand& shape(const JointVector& new_command, core::Ticks dt_ticks);
  void reset(const JointVector& command);

  const JointVector& previous() const { return previous_; }
  const RateLimitedCommand& last() const { return last_; }
  /// Commands with at least one joint limited since construction or reset.
  std::int64_t limited_commands() const { return limited_commands_; }
  JointMask last_limited() const { return last_.limited; }

 private:
  JointVector previous_;
  RateLimitMode mode_;
  std::array<JointLimits, 6> limits_;
  RateLimitedCommand last_;
  std::int64_t limited_commands_ = 0;
};

}  // namespace trackgrasp::control
