// The tool-motion shaper (tool_shaper.hpp).
#include "trackgrasp/control/tool_shaper.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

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

// One face of the workspace at p: its outward unit normal, the room left to it (≥ 0), and for
// a plane face the coordinate its normal runs along (−1: a ring face, radial).
struct Face {
  core::Vec3 normal;
  double room;
  int axis;
};

// The faces of w that bound p (infinite bounds are none), at most 8: floor, ceiling, four box
// sides, the ring's outer and inner circles. A ring face needs a radial direction: none exactly
// on the axis.
int faces_at(const ToolWorkspace& w, const core::Vec3& p, std::array<Face, 8>& out) {
  int n = 0;
  const auto add = [&](const core::Vec3& normal, double room, int axis) {
    if (std::isfinite(room))
      out[static_cast<std::size_t>(n++)] = {normal, std::max(0.0, room), axis};
  };
  add(-core::Vec3::UnitZ(), p.z() - w.floor_z, 2);
  add(core::Vec3::UnitZ(), w.ceiling_z - p.z(), 2);
  add(-core::Vec3::UnitX(), p.x() - w.x_min, 0);
  add(core::Vec3::UnitX(), w.x_max - p.x(), 0);
  add(-core::Vec3::UnitY(), p.y() - w.y_min, 1);
  add(core::Vec3::UnitY(), w.y_max - p.y(), 1);
  const Eigen::Vector2d radial = p.head<2>() - w.axis_xy;
  const double r = radial.norm();
  if (r > 0.0) {
    const core::Vec3 out_dir(radial.x() / r, radial.y() / r, 0.0);
    add(out_dir, w.r_max - r, -1);
    if (w.r_min > 0.0) add(-out_dir, r - w.r_min, -1);
  }
  return n;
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
  p_start_ = p;
  v_start_.setZero();
  dt_ = 0.0;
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
  p_start_ = p_;
  v_start_ = v_;
  dt_ = dt;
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
  std::array<Face, 8> faces;
  const int n_faces = faces_at(workspace_, p_, faces);
  for (int i = 0; i < n_faces; ++i) {  // never faster towards a face than lets the point stop
    const Face& f = faces[static_cast<std::size_t>(i)];
    double a_face = params_.max_accel_mps2;
    if (joints) a_face = std::min(a_face, joint_accel_along(f.normal, *joints));
    const double v_max = braking_speed(f.room, params_.braking_fraction * a_face, dt);
    const double towards = v_want.dot(f.normal);
    if (towards > v_max) {
      if (f.axis >= 0)  // a plane face: its coordinate set exactly
        v_want[f.axis] = f.normal[f.axis] * v_max;
      else
        v_want -= (towards - v_max) * f.normal;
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

core::Vec3 ToolMotionShaper::coast_point() const {
  core::Vec3 coast = p_start_ + v_start_ * dt_;
  move_into_workspace(workspace_, coast);
  return coast;
}

void ToolMotionShaper::scale_last_step(double s) {
  if (!(dt_ > 0.0)) return;  // no step yet
  const core::Vec3 coast = coast_point();
  p_ = coast + std::clamp(s, 0.0, 1.0) * (p_ - coast);
  v_ = (p_ - p_start_) / dt_;
}

WorkspaceMove move_into_workspace(const ToolWorkspace& w, core::Vec3& p, double side_tolerance_m) {
  WorkspaceMove m;
  const auto crossed = [&m](const core::Vec3& normal) {
    m.normals[static_cast<std::size_t>(m.crossed++)] = normal;
  };
  if (p.z() < w.floor_z) {
    p.z() = w.floor_z;
    crossed(-core::Vec3::UnitZ());
    m.clamp.floor = true;
  } else if (p.z() > w.ceiling_z + side_tolerance_m) {
    p.z() = w.ceiling_z;
    crossed(core::Vec3::UnitZ());
    m.clamp.sides = true;
  }
  for (const auto& [lo, hi, axis] : {std::tuple{w.x_min, w.x_max, 0}, {w.y_min, w.y_max, 1}}) {
    const core::Vec3 e = core::Vec3::Unit(axis);
    if (p[axis] < lo - side_tolerance_m) {
      p[axis] = lo;
      crossed(-e);
      m.clamp.sides = true;
    } else if (p[axis] > hi + side_tolerance_m) {
      p[axis] = hi;
      crossed(e);
      m.clamp.sides = true;
    }
  }
  const Eigen::Vector2d radial = p.head<2>() - w.axis_xy;
  const double r = radial.norm();
  if (r > 0.0 && (r > w.r_max + side_tolerance_m || r < w.r_min - side_tolerance_m)) {
    const double r_in = std::clamp(r, w.r_min, w.r_max);
    p.head<2>() = w.axis_xy + radial * (r_in / r);
    const core::Vec3 out_dir(radial.x() / r, radial.y() / r, 0.0);
    crossed(r > w.r_max ? out_dir : core::Vec3(-out_dir));
    m.clamp.sides = true;
  }
  return m;
}

ToolWorkspaceClamp ToolMotionShaper::clamp_to_workspace(double side_tolerance_m) {
  const WorkspaceMove m = move_into_workspace(workspace_, p_, side_tolerance_m);
  for (int i = 0; i < m.crossed; ++i) {  // no speed left out through a face crossed
    const core::Vec3& n = m.normals[static_cast<std::size_t>(i)];
    const double out = v_.dot(n);
    if (out > 0.0) v_ -= out * n;
  }
  return m.clamp;
}

}  // namespace trackgrasp::control
