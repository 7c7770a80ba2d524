#pragma once
// The tool-motion shaper: the trajectory generator's last word on where the tool point goes
// (issue 6 / 7). The planner's targets arrive every period and may jump — a prediction that
// curves on 5 cm at a bend-to-straight junction, an outlier the host let through, an intercept
// Drive steeper than the arm can follow. Sent to the joints as they are, such a target asks the
// joints for an acceleration beyond their limits: each joint servo then lags under its own
// limit, catches up at full speed and overshoots when the target stops, and since the six
// joints lag and overshoot independently the tool leaves the Cartesian path — measured, the jaw
// tips dived 7.7 cm below a hover that stayed 12 cm up (30 cm/s, seed 1, at 5.9 s) and knocked
// the train off. The shaper moves the tool point towards the target with a bounded speed and a
// bounded acceleration (vector norms in W), so the joint commands stay within what the servos
// can follow and the tool stays near the straight line between successive targets.
//
// One step of dt (the trajectory period) from the state (p, v), towards the target T_k:
//
//     v_t   = (T_k − T_{k−1}) / dt, norm-clamped to v_max     the target's own velocity
//     e     = T_{k−1} − p                                    the error left by the last step
//     v_d   = v_t + ê·σ(|e|),  norm-clamped to v_max
//     σ(d)  = d/dt                        for d ≤ d_lin = 2·a_b·dt²      (deadbeat: exact catch-up)
//           = √(2·a_b·(d − d_lin/2))      beyond it                     (the braking curve)
//     a     = (v_d − v)/dt, norm-clamped to a_max;   v ← v + a·dt;   p ← p + v·dt
//
// and, given the joints' map (ToolJointMap), v_t, v_d and a also scaled down until joints 1–3
// stay within joint_fraction of their speed and acceleration limits, a_b planned with the
// acceleration the joints allow along e.
//
// with a_b = β·a_max (β = 0.8, as in the joint servo). A target that itself moves within the
// limits is followed exactly, one step behind nothing (p_k = T_k once converged: v_t·dt carries
// p from T_{k−1} to T_k); a jump is followed along a braking curve, without overshoot along the
// jump. The first step starts from rest at the given position. Disabled (a_max = 0) the shaper
// passes targets through unchanged. Nothing allocates.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

struct ToolShaperParams {
  /// Tool-point speed limit, m/s. 0.5: the PUMA 560's maximum tool speed (PUMA560.md, the one
  /// sourced figure).
  double max_speed_mps = 0.5;
  /// Tool-point acceleration limit, m/s²; 0 turns the shaper off. 1.5: above the train's own
  /// (0.6 m/s² in the 0.15 m bends at 30 cm/s) and the closed-loop intercept's quintic descent
  /// (5.77·0.08 m / 0.6² s² = 1.3 m/s²), so those pass unchanged, and below what joints 2–3
  /// (4 rad/s², 0.43 m links: about 1.7 m/s² at the tool) can give. An assumption, measured in
  /// docs/control.md.
  double max_accel_mps2 = 1.5;
  /// β: the fraction of the acceleration limit the braking curve plans with, in (0, 1].
  double braking_fraction = 0.8;
  /// The fraction of joints 1–3's speed and acceleration limits the shaped motion may ask of
  /// them (ToolJointMap), in (0, 1]: the rest is the servos' margin.
  double joint_fraction = 0.8;
  /// Throws core::Error("trajectory", field, expected).
  void validate() const;
  bool enabled() const { return max_accel_mps2 > 0.0; }
};

/// How the tool point's motion maps onto the joints that place it, at the current pose:
/// q̇(1..3) = dq_dx · ẋ (the inverse of the wrist-centre Jacobian of joints 1–3; with the
/// orientation held, the tool point moves as the wrist centre does), and the rate limits the
/// shaped motion must leave those joints (a fraction of theirs, so that the servos keep a
/// margin to correct their own error). With it, a motion vector u (a velocity or an
/// acceleration) is scaled down until |dq_dx.row(i)·u| ≤ limit_i for every joint: near the
/// stretched arm, where a radial centimetre costs the elbow 5.6 times more than at mid-reach,
/// the tool slows radially instead of asking the elbow for what it has not got.
struct ToolJointMap {
  core::Mat3 dq_dx = core::Mat3::Zero();
  core::Vec3 speed_max_radps = core::Vec3::Zero();
  core::Vec3 accel_max_radps2 = core::Vec3::Zero();
};

/// Where the shaped tool point may go (W, metres): above the floor z ≥ floor_z, inside the box
/// x ∈ [x_min, x_max], y ∈ [y_min, y_max], and inside the ring r_min ≤ |p_xy − axis_xy| ≤ r_max
/// round the robot's axis 1 (the reach: away from the stretched elbow outside, from joint 3's
/// folded limit inside). The trajectory task gives it the planner targets' own workspace
/// (TrajectoryGeneratorParams), so the shaped point never leaves where targets may be.
/// Infinite bounds (the default) are no face.
struct ToolWorkspace {
  double floor_z = -std::numeric_limits<double>::infinity();
  double ceiling_z = std::numeric_limits<double>::infinity();  // > floor_z
  double x_min = -std::numeric_limits<double>::infinity();
  double x_max = std::numeric_limits<double>::infinity();
  double y_min = -std::numeric_limits<double>::infinity();
  double y_max = std::numeric_limits<double>::infinity();
  Eigen::Vector2d axis_xy = Eigen::Vector2d::Zero();
  double r_min = 0.0;
  double r_max = std::numeric_limits<double>::infinity();
};

/// What ToolMotionShaper::clamp_to_workspace() moved: the point was under the floor, and/or
/// over the ceiling or outside the box or the ring (`sides`).
struct ToolWorkspaceClamp {
  bool floor = false;
  bool sides = false;
};

/// p moved to the nearest point of w: onto the floor or under the ceiling, into the box,
/// radially into the ring, in that order; the ceiling and a side face (box, ring) only once p
/// is more than side_tolerance_m (≥ 0) outside it (the ceiling counts as a side).
/// `normals[0..crossed)` are the outward normals of the faces p was moved back through.
struct WorkspaceMove {
  ToolWorkspaceClamp clamp;
  std::array<core::Vec3, 4> normals;
  int crossed = 0;
};
WorkspaceMove move_into_workspace(const ToolWorkspace& w, core::Vec3& p,
                                  double side_tolerance_m = 0.0);

class ToolMotionShaper {
 public:
  explicit ToolMotionShaper(const ToolShaperParams& params = {});
  /// At rest at p (the next step's error is measured from here).
  void reset(const core::Vec3& p);
  /// One period of dt seconds towards target (finite); returns the shaped tool point. With
  /// joints, the speed and acceleration are also held within the joints' (ToolJointMap).
  const core::Vec3& step(const core::Vec3& target, double dt, const ToolJointMap* joints = nullptr);

  /// The region the shaped point brakes for (ToolWorkspace): from now on the speed towards
  /// each face is at most what the braking curve to it allows (σ above, with the room left to
  /// the face for |e| and the acceleration the joints allow along its normal), so the point
  /// stops at a face within the limits. Why the floor: clamping alone stopped a 0.3 m/s descent
  /// within one period (a target that dropped with a noisy altitude estimate, 1 px model noise,
  /// seed 7): joints 2–3 could not follow, and the jaw tips went 2.7 cm below the command,
  /// through the table. Why the reach: the targets are clamped to the reach ring, but the
  /// shaped point carried its speed past it (0.39 m/s along the ring: 4 cm out, the elbow
  /// 0.1 rad from straight), the IK then had no solution, the held command stopped joint 3
  /// dead, it overshot past the stretched elbow and the jaw tips went 3 mm under the table
  /// (render mode, paper filter, 30 cm/s, seed 52). Default: no faces.
  void set_workspace(const ToolWorkspace& w) { workspace_ = w; }
  /// The last resort under the braking: a shaped point under the floor, or farther than
  /// side_tolerance_m (≥ 0) outside the box or the ring, is moved to the nearest point inside
  /// and its velocity out through each face it crossed dropped. The tolerance leaves alone the
  /// fraction of a millimetre the braking may leave (the joints' acceleration limit scales it
  /// together with the rest of the motion): stopping the outward speed dead is a jerk the
  /// servos then follow, and it is meant for points the braking could not hold.
  ToolWorkspaceClamp clamp_to_workspace(double side_tolerance_m = 0.0);

  /// Where the last step would have put the point with no acceleration (its start plus its
  /// velocity there times dt), moved into the workspace (move_into_workspace, no tolerance),
  /// and that step redone with its acceleration scaled by s ∈ [0, 1]:
  /// p = coast + s·(p − coast), v = (p − start)/dt. The trajectory task scales a step back
  /// when the joints could not follow it (their commanded acceleration, through the IK, past
  /// their limit), which the Jacobian map alone does not bound where it curves. Why the coast
  /// is kept inside: a point scaled back to its coast step after step keeps its speed, braking
  /// or not, and coasted through the table's edge (0.1 m/s for 9 s; render mode, 20 cm/s,
  /// seed 10: the tool 0.2 m outside the safety box).
  core::Vec3 coast_point() const;
  void scale_last_step(double s);

  const core::Vec3& position() const { return p_; }
  const core::Vec3& velocity() const { return v_; }
  /// Steps in which the speed or the acceleration limit changed the motion (the target was not
  /// followed exactly).
  std::uint64_t limited_steps() const { return limited_steps_; }
  const ToolShaperParams& params() const { return params_; }

 private:
  ToolShaperParams params_;
  core::Vec3 p_ = core::Vec3::Zero(), v_ = core::Vec3::Zero();
  core::Vec3 last_target_ = core::Vec3::Zero();
  core::Vec3 p_start_ = core::Vec3::Zero(), v_start_ = core::Vec3::Zero();  // the last step's
  double dt_ = 0.0;
  bool has_target_ = false;
  ToolWorkspace workspace_;
  std::uint64_t limited_steps_ = 0;
};

}  // namespace trackgrasp::control
