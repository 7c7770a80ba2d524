#pragma once
// Joint 6 keeps the parallel jaws across the train (DESIGN §7 TRACK: "jaws aligned with its
// tangent"; issue 5 "Servo and gripper"). Frame T (world/world.hpp): the jaws close along ±y_T,
// z_T is the approach (pointing down over the table), x_T is the direction a grasped train's
// heading takes. X_T6T = Tz(gripper_length_m) has no rotation, so z_T is joint 6's axis and
// turning q6 by δ turns the tool about z_T: R_WT(q6 + δ) = R_WT(q6)·Rz(δ).
//
//     // TRACK, every trajectory tick: the hover pose, then IK, then the jaws' q6.
//     const core::Mat3 R_WT = R_WT_down_jaws_across(heading_rad);
//     IkChoice c = ik_for_tool(eq, core::make_pose(R_WT, p_WT), q_cmd);
//     const JawAlignment j = jaw_q6_for_heading(heading_rad, eq.X_WS().linear(), c.q, q_cmd[5]);
//     c.q[5] = j.q6_rad;
//
// The jaws are symmetric under a half turn: q6 and q6 + π close along the same line. Of the
// angles q6* + kπ that put the jaws perpendicular to the heading, the one nearest the reference
// (the current q6) inside q6's limits (less a margin) is taken. Following a heading that turns
// steadily, q6 then turns with it continuously — q6's 532° hold one and a half laps — and only
// where the next turn would leave the limits does the choice move by π (never by 2π, which is
// what wrapping a full tool orientation would cost) to the equivalent on the other side.
#include <cstdint>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

/// R_down = diag(1, −1, −1): the tool pointing down in a frame whose x is the heading and z
/// is up (the object frame O of grasp_schema.hpp): x_T = x, z_T = −z, jaws along ±y_T.
core::Mat3 R_O_tool_down();

/// The tool pointing straight down (z_T = −z_W) with x_T along the heading ψ (world frame, rad,
/// as world::TrackPoint::heading_rad) and so the jaws closing along ±y_T = ±(sin ψ, −cos ψ, 0),
/// perpendicular to it. The columns are x_T, y_T, z_T in W.
core::Mat3 R_WT_down_jaws_across(double heading_rad);

enum class JawAlignStatus : std::uint8_t {
  kOk,
  /// The heading lies (nearly) along the approach axis z_T, so no turn about it can put the
  /// jaws across it: q6 is the reference, clamped into the limits.
  kHeadingAlongApproach,
  /// A non-finite input: q6 is the reference clamped into the limits, or 0 if it is not finite.
  kInvalidInput,
};

struct JawAlignmentOptions {
  /// Stay this far inside q6's limits (rad), e.g. to leave the servo room. 0 ≤ margin < 1.
  double limit_margin_rad = 0.0;
  /// The heading's component across z_T (unit vector) at or below which the heading counts as
  /// along the approach.
  double along_approach_tol = 1e-6;
  /// q6's limits.
  JointLimits q6_limits = kPuma560Joints[5];
};

struct JawAlignment {
  double q6_rad = 0.0;  // the jaws across the heading, nearest the reference, inside the limits
  JawAlignStatus status = JawAlignStatus::kOk;
  /// The turn from the reference, q6_rad − q6_reference_rad (|turn| ≤ π/2 unless the limits
  /// forced the other side).
  double turn_rad = 0.0;
  /// True when the equivalent nearest the reference lay outside the (margin-reduced) limits and
  /// the next one inside was taken.
  bool limit_forced = false;
};

/// From the tool orientation R_WT that the arm has at joint 6 angle q6_at_R_WT_rad: the q6
/// whose jaws close perpendicular to the heading's component across z_T, nearest
/// q6_reference_rad. Never NaN.
JawAlignment jaw_q6_from_tool(double heading_rad, const core::Mat3& R_WT, double q6_at_R_WT_rad,
                              double q6_reference_rad, const JawAlignmentOptions& options = {});

/// The same from joints: R_WT = R_WS · R_ST6(q) (forward kinematics of q1..q6; the tool adds no
/// rotation). q[5] is the q6 that R_WT is computed at; the result is nearest q6_reference_rad.
JawAlignment jaw_q6_for_heading(double heading_rad, const core::Mat3& R_WS, const JointVector& q,
                                double q6_reference_rad, const JawAlignmentOptions& options = {});

}  // namespace trackgrasp::control
