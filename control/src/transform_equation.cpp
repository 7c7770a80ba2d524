// The Fig. 12 position equation solved for X_ST6 (transform_equation.hpp).
#include "trackgrasp/control/transform_equation.hpp"

#include <cmath>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

// A configured pose must be a rigid transform: rounding in a YAML round trip leaves ~1e-15.
constexpr double kOrthonormalTol = 1e-9;

void check_rigid(const core::Pose& X, const char* name) {
  if (!X.matrix().allFinite())
    throw core::Error("transform equation", name, "expected a finite pose");
  const core::Mat3& R = X.linear();
  if ((R.transpose() * R - core::Mat3::Identity()).cwiseAbs().maxCoeff() > kOrthonormalTol ||
      R.determinant() < 0.0)
    throw core::Error("transform equation", name, "expected an orthonormal right-handed rotation");
}

}  // namespace

TransformEquation::TransformEquation(const core::Pose& X_WS, const core::Pose& X_T6T) {
  check_rigid(X_WS, "X_WS");
  check_rigid(X_T6T, "X_T6T");
  X_WS_ = X_WS;
  X_SW_ = X_WS.inverse(Eigen::Isometry);
  X_T6T_ = X_T6T;
  X_TT6_ = X_T6T.inverse(Eigen::Isometry);
}

TransformEquation TransformEquation::with_gripper(const core::Pose& X_WS, double gripper_length_m) {
  if (!std::isfinite(gripper_length_m) || gripper_length_m < 0.0 || gripper_length_m > 1.0)
    throw core::Error("transform equation", "gripper_length_m",
                      "expected 0..1 m, got " + std::to_string(gripper_length_m));
  core::Pose X_T6T = core::Pose::Identity();
  X_T6T.translation() = core::Vec3(0.0, 0.0, gripper_length_m);
  return TransformEquation(X_WS, X_T6T);
}

core::Pose TransformEquation::solve_X_ST6(const core::Pose& X_WO, const core::Pose& X_OG) const {
  return X_SW_ * X_WO * X_OG * X_TT6_;
}

core::Pose TransformEquation::X_ST6_for_tool(const core::Pose& X_WT) const {
  return X_SW_ * X_WT * X_TT6_;
}

core::Pose TransformEquation::X_WT(const core::Pose& X_ST6) const { return X_WS_ * X_ST6 * X_T6T_; }

double TransformEquation::residual(const core::Pose& X_ST6, const core::Pose& X_WO,
                                   const core::Pose& X_OG) const {
  const core::Mat4 lhs = (X_WS_ * X_ST6 * X_T6T_).matrix();
  const core::Mat4 rhs = (X_WO * X_OG).matrix();
  return (lhs - rhs).topRows<3>().cwiseAbs().maxCoeff();
}

IkChoice ik_for_tool(const TransformEquation& eq, const core::Pose& X_WT,
                     const JointVector& q_current, const IkOptions& options) {
  return puma560_ik_nearest(eq.X_ST6_for_tool(X_WT), q_current, options);
}

IkChoice ik_for_grasp(const TransformEquation& eq, const core::Pose& X_WO, const core::Pose& X_OG,
                      const JointVector& q_current, const IkOptions& options) {
  return puma560_ik_nearest(eq.solve_X_ST6(X_WO, X_OG), q_current, options);
}

}  // namespace trackgrasp::control
