#pragma once
// The PUMA 560's numbers and forward kinematics (DESIGN §7, ../shared/PUMA560.md — the single
// place in the code for them; sources cited at each table).
//
//     const JointVector q = kPuma560Qn;
//     const auto X_SL = puma560_link_poses(q);   // X_SL[0] = identity (S), X_SL[6] = X_ST6
//     const core::Pose X_ST6 = puma560_fk(q);     // == X_SL[6]
//     // In the world: world::arm_state_from_links(X_WS, X_SL, gripper_length_m, q, jaw_m).
//
// Standard (distal) DH: link frame i in frame i−1 is
//     A_i(θ_i) = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),   θ_i = q_i (no joint offsets),
//     X_SL[0] = I,   X_SL[i] = X_SL[i−1] · A_i,   i = 1..6.
// The base frame S sits at the shoulder, on axis 1, z up. Since a4 = a5 = a6 = d5 = d6 = 0 the
// T6 origin is the wrist centre, so p_ST6 depends on q1..q3 only.
#include <array>
#include <cmath>
#include <numbers>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

using JointVector = std::array<double, 6>;

struct DhRow {
  double d_m;
  double a_m;
  double alpha_rad;
};

/// Standard DH table. Source: Corke, Robotics Toolbox `mdl_puma560.m`, citing Corke &
/// Armstrong-Hélouvry, "A search for consensus among model parameters reported for the PUMA 560
/// robot", ICRA 1994 (via ../shared/PUMA560.md).
inline constexpr std::array<DhRow, 6> kPuma560Dh = {{
    {0.0, 0.0, std::numbers::pi / 2},          // 1
    {0.0, 0.4318, 0.0},                        // 2
    {0.15005, 0.0203, -std::numbers::pi / 2},  // 3
    {0.4318, 0.0, std::numbers::pi / 2},       // 4
    {0.0, 0.0, -std::numbers::pi / 2},         // 5
    {0.0, 0.0, 0.0},                           // 6
}};

/// What each joint may do. Position limits: the same model file, citing Wang & Chen, IEEE T-RA
/// 7(4), 1991 (other sets circulate, e.g. q2 ±110°, q3 ±135°, but they do not fit this DH zero
/// convention). Speed and acceleration limits are ASSUMPTIONS: no authoritative per-joint figure
/// was found (PUMA560.md, "Speeds"); joints 1–3 at 1.5 rad/s and 4 rad/s², joints 4–6 at 4 rad/s
/// and 10 rad/s², in keeping with the paper's "approximately human arm movement rates".
struct JointLimits {
  double min_rad;
  double max_rad;
  double max_speed_radps;   // assumption, see above
  double max_accel_radps2;  // assumption, see above
};

namespace detail {
constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }
}  // namespace detail

inline constexpr std::array<JointLimits, 6> kPuma560Joints = {{
    {detail::deg(-160.0), detail::deg(160.0), 1.5, 4.0},
    {detail::deg(-45.0), detail::deg(225.0), 1.5, 4.0},
    {detail::deg(-225.0), detail::deg(45.0), 1.5, 4.0},
    {detail::deg(-110.0), detail::deg(170.0), 4.0, 10.0},
    {detail::deg(-100.0), detail::deg(100.0), 4.0, 10.0},
    {detail::deg(-266.0), detail::deg(266.0), 4.0, 10.0},
}};

/// Maximum tool (Cartesian) speed, m/s: a datasheet figure quoted in the ARTE toolbox
/// (PUMA560.md, "Speeds") — the only sourced speed.
inline constexpr double kPuma560MaxToolSpeedMps = 0.5;

/// The pedestal puts the mounting surface this far below the shoulder (PUMA560.md).
inline constexpr double kPuma560PedestalHeightM = 0.672;

/// Reach, derived from the DH table (PUMA560.md, "Inverse kinematics"): the wrist centre must lie
/// outside the cylinder of radius d3 about axis 1 (shoulder singularity on it), and within the
/// stretched arm a2 + √(a3² + d4²) of the shoulder, measured in the arm plane.
inline constexpr double kPuma560ShoulderOffsetM = kPuma560Dh[2].d_m;  // d3 = 0.15005
/// a2 + √(a3² + d4²) = 0.86408 m.
inline double puma560_stretched_reach_m() {
  return kPuma560Dh[1].a_m + std::hypot(kPuma560Dh[2].a_m, kPuma560Dh[3].d_m);
}

/// Nominal poses of the toolbox (PUMA560.md's table of their forward kinematics).
inline constexpr JointVector kPuma560Qz = {0, 0, 0, 0, 0, 0};  // zero angles, arm horizontal
inline constexpr JointVector kPuma560Qr = {0, std::numbers::pi / 2, -std::numbers::pi / 2, 0, 0,
                                           0};  // ready: arm straight up
inline constexpr JointVector kPuma560Qs = {0, 0, -std::numbers::pi / 2,
                                           0, 0, 0};  // stretched horizontally
inline constexpr JointVector kPuma560Qn = {0, std::numbers::pi / 4, std::numbers::pi,
                                           0, std::numbers::pi / 4, 0};  // nominal, dextrous
// qn's q3 = π lies outside q3's limits as written; q3 = −π is the same pose and inside them.

/// A_i for one DH row at joint angle θ (see the equations above).
core::Pose dh_transform(const DhRow& row, double theta_rad);

/// Forward kinematics: every link frame 0..6 in the shoulder frame S.
std::array<core::Pose, 7> puma560_link_poses(const JointVector& q);
/// X_ST6 (the wrist centre, since a4 = a5 = a6 = d5 = d6 = 0).
core::Pose puma560_fk(const JointVector& q);

}  // namespace trackgrasp::control
