// The joint servos and the command rate limiter (servo.hpp; equations there).
#include "trackgrasp/control/servo.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

constexpr const char* kSource = "servo";

std::string joint_field(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

void check_finite(const JointVector& v, const char* name) {
  for (std::size_t i = 0; i < 6; ++i)
    if (!std::isfinite(v[i])) throw core::Error(kSource, joint_field(name, i), "expected finite");
}

void check_in_limits(const JointVector& q, const std::array<JointLimits, 6>& limits,
                     const char* name) {
  check_finite(q, name);
  for (std::size_t i = 0; i < 6; ++i)
    if (q[i] < limits[i].min_rad || q[i] > limits[i].max_rad)
      throw core::Error(kSource, joint_field(name, i),
                        "expected inside joint " + std::to_string(i + 1) + "'s limits [" +
                            std::to_string(limits[i].min_rad) + ", " +
                            std::to_string(limits[i].max_rad) + "] rad, got " +
                            std::to_string(q[i]));
}

}  // namespace

void JointServoParams::validate() const {
  if (step_ticks < 1 || step_ticks > core::kTicksPerMillisecond)
    throw core::Error(kSource, "step_ticks",
                      "expected 1..6000 ticks (1 kHz or finer), got " + std::to_string(step_ticks));
  const double h = core::ticks_to_seconds(step_ticks);
  for (std::size_t i = 0; i < 6; ++i) {
    const double wn = natural_frequency_radps[i], zeta = damping_ratio[i];
    if (!std::isfinite(zeta) || zeta < 1.0 || zeta > 10.0)
      throw core::Error(
          kSource, joint_field("damping_ratio", i),
          "expected 1..10 (the servo must not overshoot), got " + std::to_string(zeta));
    if (!std::isfinite(wn) || wn <= 0.0 || 2.0 * zeta * wn * h > 0.2)
      throw core::Error(kSource, joint_field("natural_frequency_radps", i),
                        "expected > 0 with 2·ζ·ωn·step ≤ 0.2 (the step must resolve the loop), "
                        "got " +
                            std::to_string(wn));
    const JointLimits& l = limits[i];
    if (!std::isfinite(l.min_rad) || !std::isfinite(l.max_rad) || !(l.min_rad < l.max_rad))
      throw core::Error(kSource, joint_field("limits", i) + ".min_rad/max_rad",
                        "expected finite with min < max");
    if (!std::isfinite(l.max_speed_radps) || l.max_speed_radps <= 0.0)
      throw core::Error(kSource, joint_field("limits", i) + ".max_speed_radps",
                        "expected finite > 0");
    if (!std::isfinite(l.max_accel_radps2) || l.max_accel_radps2 <= 0.0)
      throw core::Error(kSource, joint_field("limits", i) + ".max_accel_radps2",
                        "expected finite > 0");
  }
  if (!std::isfinite(braking_fraction) || braking_fraction <= 0.0 || braking_fraction >= 1.0)
    throw core::Error(kSource, "braking_fraction",
                      "expected 0 < β < 1, got " + std::to_string(braking_fraction));
  if (!std::isfinite(max_extrapolation_s) || max_extrapolation_s < 0.0 ||
      max_extrapolation_s > 10.0)
    throw core::Error(kSource, "max_extrapolation_s",
                      "expected 0..10 s, got " + std::to_string(max_extrapolation_s));
}

JointServo::JointServo(const JointServoParams& params, const JointVector& q0, core::Ticks t0)
    : params_(params) {
  params_.validate();
  h_s_ = core::ticks_to_seconds(params_.step_ticks);
  max_extrapolation_steps_ =
      std::llround(params_.max_extrapolation_s * static_cast<double>(core::kTicksPerSecond) /
                   static_cast<double>(params_.step_ticks));
  for (std::size_t i = 0; i < 6; ++i) {
    const double wn = params_.natural_frequency_radps[i], zeta = params_.damping_ratio[i];
    kd_[i] = 2.0 * zeta * wn;
    k_[i] = wn * wn / kd_[i];
    ab_[i] = params_.braking_fraction * params_.limits[i].max_accel_radps2;
    d_lin_[i] = ab_[i] / (k_[i] * k_[i]);
  }
  reset(q0, t0);
}

void JointServo::reset(const JointVector& q0, core::Ticks t0) {
  check_in_limits(q0, params_.limits, "q0");
  t_ = t0;
  steps_ = 0;
  q_ = q0;
  qd_ = {0, 0, 0, 0, 0, 0};
  qdd_ = {0, 0, 0, 0, 0, 0};
  q_cmd_ = q0;
  qd_cmd_ = {0, 0, 0, 0, 0, 0};
  steps_since_command_ = 0;
  clipped_commands_ = 0;
  last_report_ = {};
}

CommandReport JointServo::set_command(const JointVector& q_cmd) {
  return set_command(q_cmd, JointVector{0, 0, 0, 0, 0, 0});
}

CommandReport JointServo::set_command(const JointVector& q_cmd, const JointVector& qd_cmd) {
  check_finite(q_cmd, "q_cmd");
  check_finite(qd_cmd, "qd_cmd");
  CommandReport report;
  for (std::size_t i = 0; i < 6; ++i) {
    const JointLimits& l = params_.limits[i];
    q_cmd_[i] = std::clamp(q_cmd[i], l.min_rad, l.max_rad);
    qd_cmd_[i] = std::clamp(qd_cmd[i], -l.max_speed_radps, l.max_speed_radps);
    if (q_cmd_[i] != q_cmd[i]) report.position_clipped |= JointMask(1u << i);
    if (qd_cmd_[i] != qd_cmd[i]) report.velocity_clipped |= JointMask(1u << i);
  }
  steps_since_command_ = 0;
  clipped_commands_ += report.clipped() ? 1 : 0;
  last_report_ = report;
  return report;
}

double JointServo::reference(std::size_t i, double elapsed_s, bool* moving) const {
  const JointLimits& l = params_.limits[i];
  const double r = q_cmd_[i] + qd_cmd_[i] * elapsed_s;
  // The reference stops where it meets a limit (the servo must not push into it) and once the
  // extrapolation horizon has passed; *moving tells whether qd_cmd is still its velocity.
  if (r <= l.min_rad || r >= l.max_rad) {
    *moving = false;
    return std::clamp(r, l.min_rad, l.max_rad);
  }
  *moving = qd_cmd_[i] != 0.0 && steps_since_command_ < max_extrapolation_steps_;
  return r;
}

JointVector JointServo::reference_q() const {
  const double elapsed_s =
      static_cast<double>(std::min(steps_since_command_, max_extrapolation_steps_)) * h_s_;
  JointVector r;
  bool moving = false;
  for (std::size_t i = 0; i < 6; ++i) r[i] = reference(i, elapsed_s, &moving);
  return r;
}

// The speed (≥ 0) from which the joint can still stop `distance` ahead with deceleration
// ab: k·d within the linear range d ≤ d_lin = ab/k², √(2·ab·(d − d_lin/2)) beyond it. The two
// pieces meet with equal value and slope at d_lin, so following the curve never asks for more
// than ab (the "sqrt controller" of ArduPilot, libraries/AP_Math/control.cpp).
double JointServo::stopping_speed(std::size_t i, double distance) const {
  if (distance <= 0.0) return 0.0;
  if (distance <= d_lin_[i]) return k_[i] * distance;
  return std::sqrt(2.0 * ab_[i] * (distance - 0.5 * d_lin_[i]));
}

void JointServo::step() {
  const double h = h_s_;
  // Elapsed time as an integer step count times h: no floating time is accumulated.
  const double elapsed_s =
      static_cast<double>(std::min(steps_since_command_, max_extrapolation_steps_)) * h;
  for (std::size_t i = 0; i < 6; ++i) {
    const JointLimits& l = params_.limits[i];
    bool moving = false;
    const double r = reference(i, elapsed_s, &moving);
    const double v_ff = moving ? qd_cmd_[i] : 0.0;
    const double e = r - q_[i];
    double v_des = v_ff + std::copysign(stopping_speed(i, std::abs(e)), e);
    // The speed limit, and the braking curve towards the position limit ahead: the joint
    // approaches a limit as it would a step to it, so it never passes one.
    if (v_des > 0.0)
      v_des = std::min({v_des, l.max_speed_radps, stopping_speed(i, l.max_rad - q_[i])});
    else
      v_des = std::max({v_des, -l.max_speed_radps, -stopping_speed(i, q_[i] - l.min_rad)});
    double a = std::clamp(kd_[i] * (v_des - qd_[i]), -l.max_accel_radps2, l.max_accel_radps2);
    // Kd·h ≤ 0.2 keeps qd + a·h between qd and v_des, so this only guards rounding.
    a = std::clamp(a, (-l.max_speed_radps - qd_[i]) / h, (l.max_speed_radps - qd_[i]) / h);
    q_[i] += h * qd_[i] + 0.5 * h * h * a;
    qd_[i] += h * a;
    qdd_[i] = a;
  }
  ++steps_since_command_;
  ++steps_;
  t_ += params_.step_ticks;
}

void JointServo::advance_to(core::Ticks t) {
  if (t < t_)
    throw core::Error(
        kSource, "t",
        "expected a tick ≥ now() = " + std::to_string(t_) + ", got " + std::to_string(t));
  const std::int64_t n = (t - t_) / params_.step_ticks;
  for (std::int64_t k = 0; k < n; ++k) step();
}

RateLimitedCommand limit_command_rate(const JointVector& previous_command,
                                      const JointVector& new_command, core::Ticks dt_ticks,
                                      RateLimitMode mode,
                                      const std::array<JointLimits, 6>& limits) {
  if (dt_ticks <= 0)
    throw core::Error(kSource, "dt_ticks",
                      "expected a positive period, got " + std::to_string(dt_ticks));
  check_finite(previous_command, "previous_command");
  check_finite(new_command, "new_command");
  const double dt = core::ticks_to_seconds(dt_ticks);
  RateLimitedCommand out;
  double scale = 1.0, arm_scale = 1.0;
  JointVector step;
  for (std::size_t i = 0; i < 6; ++i) {
    step[i] = new_command[i] - previous_command[i];
    const double max_step = limits[i].max_speed_radps * dt;
    if (std::abs(step[i]) > max_step) {
      out.limited |= JointMask(1u << i);
      scale = std::min(scale, max_step / std::abs(step[i]));
      if (i < 5) arm_scale = std::min(arm_scale, max_step / std::abs(step[i]));
    }
  }
  for (std::size_t i = 0; i < 6; ++i) {
    const double max_step = limits[i].max_speed_radps * dt;
    double s = step[i];
    if (mode == RateLimitMode::kScaleAll && out.limited != 0)
      s *= scale;
    else if (mode == RateLimitMode::kPerJoint && ((out.limited >> i) & 1u))
      s = std::copysign(max_step, step[i]);
    else if (mode == RateLimitMode::kScaleArmClampRoll)
      s = i < 5 ? s * arm_scale
                : (((out.limited >> i) & 1u) ? std::copysign(max_step, step[i]) : s);
    // A joint left as asked keeps new_command's bits; the clamp keeps rounding in the product
    // from leaving a limited joint a hair over its speed.
    out.q[i] =
        s == step[i] ? new_command[i] : previous_command[i] + std::clamp(s, -max_step, max_step);
    out.qd_radps[i] = (out.q[i] - previous_command[i]) / dt;
  }
  out.scale = mode == RateLimitMode::kScaleAll ? scale : 1.0;
  return out;
}

CommandRateLimiter::CommandRateLimiter(const JointVector& initial_command, RateLimitMode mode,
                                       const std::array<JointLimits, 6>& limits)
    : previous_(initial_command), mode_(mode), limits_(limits) {
  check_finite(initial_command, "initial_command");
  last_.q = initial_command;
}

const RateLimitedCommand& CommandRateLimiter::shape(const JointVector& new_command,
                                                    core::Ticks dt_ticks) {
  last_ = limit_command_rate(previous_, new_command, dt_ticks, mode_, limits_);
  previous_ = last_.q;
  limited_commands_ += last_.limited ? 1 : 0;
  return last_;
}

void CommandRateLimiter::reset(const JointVector& command) {
  check_finite(command, "command");
  previous_ = command;
  last_ = RateLimitedCommand{};
  last_.q = command;
  limited_commands_ = 0;
}

}  // namespace trackgrasp::control
