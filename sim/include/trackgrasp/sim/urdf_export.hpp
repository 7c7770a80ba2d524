#pragma once
// The PUMA 560 with its gripper as URDF (issue 25): what ROS, KDL, MoveIt or a URDF viewer
// opens. `trackgrasp export urdf --scenario S --out puma560.urdf` writes it.
//
// Frames and joints (the project's, control/puma560.hpp's standard DH with no joint offsets):
//   world ──fixed X_WS──▶ base_link (S, the shoulder) ──joint_1──▶ link_1 ── … ──joint_6──▶
//   link_6 ──fixed──▶ flange (T6, the wrist centre) ──fixed Tz(gripper_length_m)──▶ tool (T)
// link_i is DH frame i−1 turned by q_i about its z: joint_1's origin is the identity and
// joint_i's (i ≥ 2) is DH row i−1's Tz(d)·Tx(a)·Rx(α) (xyz = (a, 0, d), rpy = (α, 0, 0)); the
// flange joint carries row 6's. So the chain world → tool at q is X_WS · puma560_fk(q) ·
// Tz(gripper_length_m), and base_link → flange is puma560_fk(q) (`trackgrasp kin fk`), which
// tests/sim/urdf_export_test.cpp checks with urdfdom and KDL to 1e-9.
// Limits: position and speed from kPuma560Joints; effort is not known (no sourced figure):
// written as 0, which URDF allows and KDL ignores. Geometry, visual and collision alike: the
// cylinders and drums the renderer draws (world/arm_geometry.hpp), the pedestal, and the
// gripper's flange, palm and two fingers, each finger on a prismatic joint along ±y_T
// (finger_left_joint / finger_right_joint, 0 .. open_width_m / 2: the inner face's distance
// from the tool's centre).
#include <string>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::sim {

/// The URDF document (UTF-8 XML). Each number is the shortest decimal that reads back as the
/// same double, so the file reproduces the model bit for bit.
std::string puma560_urdf(const core::Pose& X_WS, double gripper_length_m, double open_width_m);

}  // namespace trackgrasp::sim
