// RCCL's Drive transform D(r) (drive.hpp; Paul 1981, ch. 5).
#include "trackgrasp/control/drive.hpp"

#include <algorithm>
#include <cmath>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

double clamp_r(double r) {
  if (!(r > 0.0)) return 0.0;  // also NaN
  return std::min(r, 1.0);
}

}  // namespace

DriveMotion::DriveMotion(const core::Pose& X_FA, const core::Pose& X_FB) : X_FA_(X_FA) {
  if (!X_FA.matrix().allFinite()) throw core::Error("drive", "A", "expected a finite pose");
  if (!X_FB.matrix().allFinite()) throw core::Error("drive", "B", "expected a finite pose");
  const core::Mat3& R_FA = X_FA.linear();
  const core::Mat3 R_AB = R_FA.transpose() * X_FB.linear();
  p_A_AB_ = R_FA.transpose() * (X_FB.translation() - X_FA.translation());
  // a_B in A is R_AB's third column: (n_A·a_B, o_A·a_B, a_A·a_B).
  const double na = R_AB(0, 2), oa = R_AB(1, 2), aa = R_AB(2, 2);
  psi_ = std::atan2(oa, na);
  theta_ = std::atan2(std::hypot(na, oa), aa);
  // Ra(1) takes z onto a_B, so Ra(1)ᵀ·R_AB keeps z: it is Rz(φ).
  const core::Mat3 N = Eigen::AngleAxisd(theta_, k_A()).toRotationMatrix().transpose() * R_AB;
  phi_ = std::atan2(N(1, 0), N(0, 0));
}

core::Vec3 DriveMotion::k_A() const { return {-std::sin(psi_), std::cos(psi_), 0.0}; }

core::Pose DriveMotion::D(double r) const {
  r = clamp_r(r);
  const core::Mat3 R =
      (Eigen::AngleAxisd(r * theta_, k_A()) * Eigen::AngleAxisd(r * phi_, core::Vec3::UnitZ()))
          .toRotationMatrix();
  return core::make_pose(R, r * p_A_AB_);
}

core::Pose DriveMotion::X_FT(double r) const { return X_FA_ * D(r); }

core::Pose DriveMotion::X_WT_in_moving_frame(const core::Pose& X_WF, double r) const {
  return X_WF * X_FT(r);
}

}  // namespace trackgrasp::control
