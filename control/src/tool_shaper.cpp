// The tool-motion shaper (tool_shaper.hpp).
#include "trackgrasp/control/tool_shaper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

// v scaled down to norm at most limit; true if it was.
bool clamp_norm(core::Vec3& v, double limit) {
  const double n = v.norm();
  if (n <= limit) return false;
  v *= limit / n;
  return true;
}

// u scaled down until every joint's rate |M.row(i)·u| is within limit(i); true if it was.
bool clamp_joints(core::Vec3& u, const core::Mat3& M, const core::Vec3& limit) {
  double scale = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double rate = std::abs(M.row(i).dot(u));
    if (rate > limit(i)) scale = std::min(scale, limit(i) / rate);
  }
  if (scale >= 1.0) return false;
  u *= scale;
  return true;
}

// The largest acceleration along the unit vector u that the joints allow.
double joint_accel_along(const core::Vec3& u, const ToolJointMap& j) {
  double a = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double rate = std::abs(j.dq_dx.row(i).dot(u));
    if (rate > 0.0) a = std::min(a, j.accel_max_radps2(i) / rate);
  }
  return a;
}

// σ(d): the speed that still stops within d at deceleration a, planned per period of dt —
// deadbeat (d/dt) within d_lin = 2·a·dt², the √ braking curve beyond.
double braking_speed(double d, double a, double dt) {
  const double d_lin = 2.0 * a * dt * dt;
  return d <= d_lin ? d / dt : std::sqrt(2.0 * a * (d - 0.5 * d_lin));
}

}  // namespace

void ToolShaperParams::validate() const {
  if (!(max_speed_mps > 0.0 && max_speed_mps <= 10.0))
    throw core::Error("trajectory", "tool_max_speed_mps", "a speed in (0, 10] m/s");
  if (!(max_accel_mps2 >= 0.0 && max_accel_mps2 <= 100.0))
    throw core::Error("trajectory", "tool_max_accel_mps2",
                      "an acceleration in [0, 100] m/s² (0: no shaping)");
  if (!(braking_fraction > 0.0 && braking_fraction <= 1.0))
    throw core::Error("trajectory", "tool_braking_fraction", "a fraction in (0, 1]");
  if (!(joint_fraction > 0.0 && joint_fraction <= 1.0))
    throw core::Error("trajectory", "tool_joint_fraction", "a fraction in (0, 1]");
}

ToolMotionShaper::ToolMotionShaper(const ToolShaperParams& params) : params_(params) {
  params_.validate();
}

void ToolMotionShaper::reset(const core::Vec3& p) {
  p_ = p;
  v_.setZero();
  last_target_ = p;
  has_target_ = true;
  limited_steps_ = 0;
}

const core::Vec3& ToolMotionShaper::step(const core::Vec3& target, double dt,
                                         const ToolJointMap* joints) {
  if (!params_.enabled()) {
    p_ = target;
    last_target_ = target;
    has_target_ = true;
    return p_;
  }
  if (!has_target_) reset(target);
  bool limited = false;
  core::Vec3 v_target = (target - last_target_) / dt;
  limited |= clamp_norm(v_target, params_.max_speed_mps);
  if (joints) limited |= clamp_joints(v_target, joints->dq_dx, joints->speed_max_radps);
  const core::Vec3 e = last_target_ - p_;
  const double d = e.norm();
  double a_e = params_.max_accel_mps2;  // the acceleration available along e
  if (joints && d > 0.0) a_e = std::min(a_e, joint_accel_along(e / d, *joints));
  const double a_b = params_.braking_fraction * a_e;
  const double d_lin = 2.0 * a_b * dt * dt;
  core::Vec3 v_want = v_target;
  if (d > 0.0) {
    v_want += e * (braking_speed(d, a_b, dt) / d);
    limited |= d > d_lin;
  }
  limited |= clamp_norm(v_want, params_.max_speed_mps);
  if (joints) limited |= clamp_joints(v_want, joints->dq_dx, joints->speed_max_radps);
  if (std::isfinite(floor_z_)) {  // never faster down than the floor lets the point stop
    double a_down = params_.max_accel_mps2;
    if (joints) a_down = std::min(a_down, joint_accel_along(-core::Vec3::UnitZ(), *joints));
    const double room = std::max(0.0, p_.z() - floor_z_);
    const double v_down = braking_speed(room, params_.braking_fraction * a_down, dt);
    if (v_want.z() < -v_down) {
      v_want.z() = -v_down;
      limited = true;
    }
  }
  core::Vec3 a = (v_want - v_) / dt;
  limited |= clamp_norm(a, params_.max_accel_mps2);
  if (joints) limited |= clamp_joints(a, joints->dq_dx, joints->accel_max_radps2);
  v_ += a * dt;
  p_ += v_ * dt;
  last_target_ = target;
  if (limited) ++limited_steps_;
  return p_;
}

bool ToolMotionShaper::clamp_min_z(double z) {
  if (!(p_.z() < z)) return false;
  p_.z() = z;
  v_.z() = std::max(0.0, v_.z());
  return true;
}

}  // namespace trackgrasp::control
