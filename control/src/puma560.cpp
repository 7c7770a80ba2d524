// PUMA 560 forward kinematics from the standard DH table (puma560.hpp).
#include "trackgrasp/control/puma560.hpp"

#include <cmath>

namespace trackgrasp::control {

core::Pose dh_transform(const DhRow& row, double theta_rad) {
  // Rz(θ)·Tz(d)·Tx(a)·Rx(α) multiplied out (Paul 1981; Spong et al. eq. 3.10).
  const double ct = std::cos(theta_rad), st = std::sin(theta_rad);
  const double ca = std::cos(row.alpha_rad), sa = std::sin(row.alpha_rad);
  core::Mat3 R;
  R << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,   //
      0.0, sa, ca;
  return core::make_pose(R, core::Vec3(row.a_m * ct, row.a_m * st, row.d_m));
}

std::array<core::Pose, 7> puma560_link_poses(const JointVector& q) {
  std::array<core::Pose, 7> X_SL;
  X_SL[0] = core::Pose::Identity();
  for (std::size_t i = 0; i < 6; ++i) X_SL[i + 1] = X_SL[i] * dh_transform(kPuma560Dh[i], q[i]);
  return X_SL;
}

core::Pose puma560_fk(const JointVector& q) { return puma560_link_poses(q)[6]; }

}  // namespace trackgrasp::control
