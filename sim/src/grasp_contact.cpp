// The grasp contact model (grasp_contact.hpp).
#include "trackgrasp/sim/grasp_contact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace trackgrasp::sim {

using core::Vec3;

bool fingers_touch_train(const core::Pose& X_WT, double opening_m, const core::Pose& X_WTrain,
                         const world::TrainParams& train, const FingerGeometry& f) {
  const core::Pose X_TrainT = X_WTrain.inverse() * X_WT;
  for (const double side : {-1.0, 1.0}) {
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (const double x : {-0.5 * f.width_m, 0.5 * f.width_m})
      for (const double y : {0.5 * opening_m, 0.5 * opening_m + f.thickness_m})
        for (const double z : {-f.length_m, 0.0}) {
          const Vec3 p = X_TrainT * Vec3(x, side * y, z);
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
    const bool overlap = lo.x() < 0.5 * train.length_m && hi.x() > -0.5 * train.length_m &&
                         lo.y() < 0.5 * train.width_m && hi.y() > -0.5 * train.width_m &&
                         lo.z() < train.height_m && hi.z() > 0.0;
    if (overlap) return true;
  }
  return false;
}

double jaw_error_deg(const core::Pose& X_WT, const core::Pose& X_WTrain) {
  const Vec3 xt = X_WT.linear().col(0), xo = X_WTrain.linear().col(0);
  const double c = std::abs(xt.head<2>().normalized().dot(xo.head<2>().normalized()));
  return std::acos(std::min(1.0, c)) * 180.0 / std::numbers::pi;
}

ClosureCheck check_closure(const core::Pose& X_WT, const core::Pose& X_WTrain,
                           const world::TrainParams& train, double open_width_m, double table_z_m,
                           double max_jaw_error_deg) {
  const Vec3 d = X_WTrain.inverse() * X_WT.translation();  // the tips in the train frame
  const double clearance = 0.5 * (open_width_m - train.width_m);
  char buf[160];
  if (std::abs(d.y()) > clearance) {
    std::snprintf(buf, sizeof buf, "train not between the jaws: %.1f mm across (clearance %.1f)",
                  1e3 * d.y(), 1e3 * clearance);
    return {false, buf};
  }
  if (std::abs(d.x()) > 0.5 * train.length_m) {
    std::snprintf(buf, sizeof buf, "jaws beyond the train's end: %.1f mm along", 1e3 * d.x());
    return {false, buf};
  }
  const double jaw = jaw_error_deg(X_WT, X_WTrain);
  if (jaw > max_jaw_error_deg) {
    std::snprintf(buf, sizeof buf, "jaws %.1f deg off the train's axis (> %.1f)", jaw,
                  max_jaw_error_deg);
    return {false, buf};
  }
  if (d.z() >= train.height_m) {
    std::snprintf(buf, sizeof buf, "finger tips %.1f mm above the train's top",
                  1e3 * (d.z() - train.height_m));
    return {false, buf};
  }
  if (X_WT.translation().z() < table_z_m) {
    std::snprintf(buf, sizeof buf, "finger tips %.1f mm into the table",
                  1e3 * (table_z_m - X_WT.translation().z()));
    return {false, buf};
  }
  return {true, ""};
}

}  // namespace trackgrasp::sim
