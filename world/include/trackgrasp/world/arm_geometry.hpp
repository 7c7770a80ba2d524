#pragma once
// The PUMA 560's and its gripper's shape, as data: what the renderer draws (render/src/meshes.cpp)
// and what a host may know of its own arm (DESIGN §10: the kinematic model, the link and gripper
// geometry, the encoder angles) — the render mode's arm mask builds its capsules from the same
// numbers (sim/src/render_vision.cpp), so the two cannot drift apart. Metres throughout.
// Also the fixed hover pose that `trackgrasp render` draws and the closed loop's start search
// seeds from.
#include <array>
#include <cmath>

namespace trackgrasp::world {

/// Link i's cylinder radius for i = 1..6 (index 0: the pedestal's), as drawn.
inline constexpr std::array<double, 7> kArmLinkRadiusM = {0.09,  0.07,  0.05, 0.045,
                                                          0.038, 0.032, 0.028};
/// Each joint's drum (on its axis z_{i−1}) is this much wider than the link it turns.
inline constexpr double kArmJointDrumExtraM = 0.008;
/// The pedestal puts the mounting surface this far below the shoulder (PUMA560.md). world does
/// not include control (DESIGN §2), so control::kPuma560PedestalHeightM is the same number
/// (tests/render/robot_constants_test.cpp keeps the two equal).
inline constexpr double kPedestalHeightM = 0.672;

/// The tool's reach with the jaws down, from axis 1 (m): the loop's targets stay at least
/// kToolReachMinM from it (with the tool pointing down at the hover height, joint 3 reaches its
/// folded limit 0.34 m out; the default track's nearest point is 0.43 m out) and at most 0.95 × the
/// stretched arm (a2 + √(a3² + d4²), with the shoulder offset d3 beside it: PUMA560.md's DH
/// numbers). The same numbers as sim's trajectory_params_for computes from control/ (tests/render/
/// robot_constants_test.cpp keeps them equal); a random track is drawn inside them.
inline constexpr double kToolReachMinM = 0.36;
inline const double kToolReachMaxM =
    0.95 * std::hypot(0.4318 + std::hypot(0.0203, 0.4318), 0.15005);

/// The parallel-jaw gripper in the tool frame T: two fingers whose inner faces lie at
/// ±jaw_opening/2 along y_T, from z_T = −kFingerLengthM to 0 (the tips at the tool point); the
/// palm above them (kPalmDepthM deep, ±kPalmHalfXM along x_T); a flange of radius
/// kWristRadiusM from the wrist centre T6 down to the palm.
inline constexpr double kFingerLengthM = 0.05;
inline constexpr double kFingerThicknessM = 0.008;  // along y_T
inline constexpr double kFingerWidthM = 0.02;       // along x_T
inline constexpr double kPalmDepthM = 0.012;
inline constexpr double kPalmHalfXM = 0.018;
inline constexpr double kWristRadiusM = 0.022;

/// A fixed arm pose: the gripper pointing straight down, jaw tips kHoverHeightM above the rail
/// top over the middle of the straight nearest the robot (s = straight + π·radius +
/// straight/2), jaws opening across the track (x_T along the track's heading there). Found once
/// by damped Gauss-Newton on control::puma560_fk for the DEFAULT world (every joint at least 14°
/// inside its limits; q3 = −211° is the tightest); for another world it is simply a joint
/// vector. tests/render/scene_test.cpp pins what it means.
inline constexpr std::array<double, 6> kHoverPoseQ = {0.293639056089305,  1.00721416766597,
                                                      -3.68361112235631,  0.0,
                                                      -0.465195698899457, -1.45169019590507};
inline constexpr double kHoverHeightM = 0.12;  // jaw tips above the rail top

}  // namespace trackgrasp::world
