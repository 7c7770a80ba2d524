#pragma once
// Private to sim/: the PUMA 560's and its gripper's solids link by link, in the links' own frames
// — what the URDF export writes as each link's geometry (urdf_export.cpp) and what the MCAP
// recording draws in its 3-D scene (run_recording.cpp), from the numbers the renderer draws
// (world/arm_geometry.hpp) and the one DH table (control/puma560.hpp).
//
// The links, as the URDF names them (docs/interop.md): base_link (S, the shoulder) · link_1 …
// link_6 (link_i is DH frame i−1 turned by q_i) · flange (T6, the wrist centre) · tool (T, between
// the jaw tips) · finger_left, finger_right (on prismatic joints along ±y_T: at ±opening/2).
#include <array>
#include <string_view>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim::detail {

inline constexpr std::array<std::string_view, 11> kArmLinkNames = {
    "base_link", "link_1", "link_2", "link_3",      "link_4",      "link_5",
    "link_6",    "flange", "tool",   "finger_left", "finger_right"};
inline constexpr int kToolLink = 8, kFingerLeftLink = 9, kFingerRightLink = 10;

/// A cylinder about its local z axis or an axis-aligned box, placed in link `link`'s frame.
struct ArmSolid {
  enum class Kind { kCylinder, kBox };
  Kind kind = Kind::kCylinder;
  int link = 0;                         // index into kArmLinkNames
  core::Vec3 at = core::Vec3::Zero();   // the solid's centre in the link frame, m
  core::Vec3 rpy = core::Vec3::Zero();  // its orientation, URDF's roll-pitch-yaw, rad
  /// kCylinder: (radius, 0, length); kBox: the edge lengths along x, y, z. Metres.
  core::Vec3 size = core::Vec3::Zero();
};

/// Every solid, grouped by link in kArmLinkNames' order (flange: none). The palm spans the
/// fingers at `open_width_m` (control.gripper.open_width_m), as the URDF's does.
std::vector<ArmSolid> arm_solids(double gripper_length_m, double open_width_m);

/// Each link's frame in W for the arm as the world holds it (world::ArmState), in
/// kArmLinkNames' order. `X_WS` is the shoulder's pose (world.X_WS).
std::array<core::Pose, kArmLinkNames.size()> arm_link_poses_W(const core::Pose& X_WS,
                                                              const world::ArmState& arm);

}  // namespace trackgrasp::sim::detail
