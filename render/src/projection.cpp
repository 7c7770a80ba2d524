// The GL clip matrix from K (projection.hpp).
#include "trackgrasp/render/projection.hpp"

#include <cmath>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::render {

core::Mat4 clip_from_camera(const core::PinholeCamera& cam, double near_m, double far_m) {
  if (!(std::isfinite(near_m) && std::isfinite(far_m) && near_m > 0.0 && far_m > near_m))
    throw core::Error("render", "near_m/far_m", "expected 0 < near_m < far_m");
  const double W = cam.width, H = cam.height;
  const double n = near_m, f = far_m;
  core::Mat4 M = core::Mat4::Zero();
  // x_ndc = 2 (u + ½) / W − 1 with u = fx x/z + cx, multiplied through by w_clip = z.
  M(0, 0) = 2.0 * cam.fx / W;
  M(0, 2) = 2.0 * (cam.cx + 0.5) / W - 1.0;
  M(1, 1) = 2.0 * cam.fy / H;
  M(1, 2) = 2.0 * (cam.cy + 0.5) / H - 1.0;
  M(2, 2) = (f + n) / (f - n);
  M(2, 3) = -2.0 * f * n / (f - n);
  M(3, 2) = 1.0;
  return M;
}

core::Mat4 clip_from_world(const core::PinholeCamera& cam, double near_m, double far_m) {
  return clip_from_camera(cam, near_m, far_m) * cam.X_WC.inverse(Eigen::Isometry).matrix();
}

core::Vec2 pixel_from_clip(const core::Mat4& M, const core::Vec3& p_W, int width, int height) {
  const Eigen::Vector4d c = M * p_W.homogeneous();
  const double x_ndc = c.x() / c.w(), y_ndc = c.y() / c.w();
  const double x_win = (x_ndc + 1.0) * 0.5 * width, y_win = (y_ndc + 1.0) * 0.5 * height;
  return {x_win - 0.5, y_win - 0.5};
}

}  // namespace trackgrasp::render
