// The arm's solids link by link (arm_solids.hpp).
#include "arm_solids.hpp"

#include <cmath>
#include <numbers>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/world/arm_geometry.hpp"

namespace trackgrasp::sim::detail {

using core::Vec3;

std::vector<ArmSolid> arm_solids(double gripper_length_m, double open_width_m) {
  namespace g = world;
  using K = ArmSolid::Kind;
  std::vector<ArmSolid> out;
  const double r0 = g::kArmLinkRadiusM[0];
  const double pedestal = g::kPedestalHeightM - 0.05;  // drawn from −0.672 to −0.05 m
  out.push_back(
      {K::kCylinder, 0, Vec3(0, 0, -0.05 - 0.5 * pedestal), Vec3::Zero(), Vec3(r0, 0, pedestal)});
  // Link i: the joint's drum on z, the d offset along z, the a offset along x at z = d — as
  // render/src/meshes.cpp draws them.
  for (int i = 1; i <= 6; ++i) {
    const control::DhRow& row = control::kPuma560Dh[static_cast<std::size_t>(i - 1)];
    const double r = g::kArmLinkRadiusM[static_cast<std::size_t>(i)];
    const double drum = r + g::kArmJointDrumExtraM;
    out.push_back({K::kCylinder, i, Vec3::Zero(), Vec3::Zero(), Vec3(drum, 0, 2.0 * drum)});
    if (row.d_m != 0.0)
      out.push_back({K::kCylinder, i, Vec3(0, 0, 0.5 * row.d_m), Vec3::Zero(),
                     Vec3(r, 0, std::abs(row.d_m))});
    if (row.a_m != 0.0)
      out.push_back({K::kCylinder, i, Vec3(0.5 * row.a_m, 0, row.d_m),
                     Vec3(0, 0.5 * std::numbers::pi, 0), Vec3(r, 0, std::abs(row.a_m))});
  }
  // The tool: the flange from T6 down to the palm, the palm; the fingers in their own frames.
  const double palm_z0 = -g::kFingerLengthM - g::kPalmDepthM, palm_z1 = -g::kFingerLengthM;
  const double reach = 0.5 * open_width_m + g::kFingerThicknessM;
  out.push_back({K::kCylinder, kToolLink, Vec3(0, 0, 0.5 * (-gripper_length_m + palm_z0)),
                 Vec3::Zero(), Vec3(g::kWristRadiusM, 0, palm_z0 + gripper_length_m)});
  out.push_back({K::kBox, kToolLink, Vec3(0, 0, 0.5 * (palm_z0 + palm_z1)), Vec3::Zero(),
                 Vec3(2 * g::kPalmHalfXM, 2 * reach, palm_z1 - palm_z0)});
  for (const int link : {kFingerLeftLink, kFingerRightLink}) {
    const double side = link == kFingerLeftLink ? 1.0 : -1.0;
    out.push_back({K::kBox, link,
                   Vec3(0, side * 0.5 * g::kFingerThicknessM, -0.5 * g::kFingerLengthM),
                   Vec3::Zero(), Vec3(g::kFingerWidthM, g::kFingerThicknessM, g::kFingerLengthM)});
  }
  return out;
}

std::array<core::Pose, kArmLinkNames.size()> arm_link_poses_W(const core::Pose& X_WS,
                                                              const world::ArmState& arm) {
  std::array<core::Pose, kArmLinkNames.size()> X;
  X[0] = X_WS;
  for (std::size_t i = 1; i <= 6; ++i) {
    X[i] = arm.X_WL[i - 1];
    X[i].rotate(Eigen::AngleAxisd(arm.q[i - 1], Vec3::UnitZ()));
  }
  X[7] = arm.X_WL[6];
  X[kToolLink] = arm.X_WT;
  for (const int link : {kFingerLeftLink, kFingerRightLink}) {
    const double side = link == kFingerLeftLink ? 1.0 : -1.0;
    X[static_cast<std::size_t>(link)] = arm.X_WT;
    X[static_cast<std::size_t>(link)].translate(Vec3(0, side * 0.5 * arm.jaw_opening_m, 0));
  }
  return X;
}

}  // namespace trackgrasp::sim::detail
