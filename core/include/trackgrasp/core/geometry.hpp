#pragma once
// Geometry vocabulary on Eigen, in monogram notation (CONVENTIONS, after Drake):
//   p_AB  position of frame B's origin in frame A        (Vec3)
//   R_AB  orientation of B in A                          (Mat3)
//   X_AB  pose of B in A, so p_A = X_AB * p_B            (Pose)
//   X_AC = X_AB * X_BC
// Units: metres and radians everywhere.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace trackgrasp::core {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Pose = Eigen::Isometry3d;

/// A pose from a rotation and a translation.
inline Pose make_pose(const Mat3& R_AB, const Vec3& p_AB) {
  Pose X = Pose::Identity();
  X.linear() = R_AB;
  X.translation() = p_AB;
  return X;
}

}  // namespace trackgrasp::core
