#include "trackgrasp/core/camera.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

constexpr double kMinDepth = 1e-9;  // metres; "in front of the camera" (camera.hpp)

// Undistortion: Newton's method stops when a step is below this (normalised units, i.e. about
// 1e-11 px at f = 300) and accepts the result when the residual is below kUndistortAccept.
constexpr double kUndistortStep = 1e-14;
constexpr double kUndistortAccept = 1e-10;
constexpr int kUndistortMaxIterations = 50;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Mat3 PinholeCamera::K() const {
  Mat3 K;
  K << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return K;
}

Eigen::Matrix<double, 3, 4> PinholeCamera::P() const {
  const Pose X_CW = X_WC.inverse(Eigen::Isometry);
  return K() * X_CW.matrix().topRows<3>();
}

Vec3 PinholeCamera::to_camera(const Vec3& p_W) const {
  // X_WC⁻¹ p = Rᵀ (p − t), without forming the inverse.
  return X_WC.linear().transpose() * (p_W - X_WC.translation());
}

bool PinholeCamera::has_distortion() const {
  for (const double d : dist)
    if (d != 0.0) return true;
  return false;
}

Vec2 PinholeCamera::distort(const Vec2& xy) const {
  const double x = xy.x(), y = xy.y();
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

std::optional<Vec2> PinholeCamera::undistort(const Vec2& xy_distorted) const {
  if (!has_distortion()) return xy_distorted;
  if (!xy_distorted.allFinite()) return std::nullopt;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  Vec2 xy = xy_distorted;  // D is a small perturbation of the identity: start at the target
  for (int it = 0; it < kUndistortMaxIterations; ++it) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r²
    // Jacobian of distort() at (x, y).
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    J(0, 1) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    J(1, 0) = J(0, 1);
    J(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = J.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12) return std::nullopt;
    const Vec2 step = J.inverse() * (distort(xy) - xy_distorted);
    xy -= step;
    if (!xy.allFinite()) return std::nullopt;
    if (step.norm() <= kUndistortStep * (1.0 + xy.norm())) break;
  }
  if ((distort(xy) - xy_distorted).norm() > kUndistortAccept) return std::nullopt;
  // Polynomial D has other roots far out (x (1 − 0.5 x²) = 0.9 is solved by x ≈ −1.74, on the
  // other side of the axis). Only the branch that D maps monotonically from the centre is the
  // image: the radial part r (1 + k1 r² + k2 r⁴ + k3 r⁶) must increase all the way out to the
  // solution (checked at 16 radii; tangential terms are small by comparison).
  const double r2_max = xy.squaredNorm();
  for (int i = 1; i <= 16; ++i) {
    const double r2 = r2_max * i / 16.0;
    // d/dr [r g(r²)] = g + 2 r² g'(r²)
    const double slope =
        1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)) + 2.0 * r2 * (k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2));
    if (!(slope > 0.0)) return std::nullopt;
  }
  return xy;
}

std::optional<Vec2> PinholeCamera::undistort_pixel(const Vec2& uv) const {
  const auto xy = undistort(Vec2((uv.x() - cx) / fx, (uv.y() - cy) / fy));
  if (!xy) return std::nullopt;
  return Vec2(fx * xy->x() + cx, fy * xy->y() + cy);
}

bool PinholeCamera::project(const Vec3& p_W, Vec2& uv, bool with_distortion) const {
  const Vec3 p_C = to_camera(p_W);
  if (!(p_C.z() > kMinDepth)) return false;  // also false for NaN
  Vec2 xy(p_C.x() / p_C.z(), p_C.y() / p_C.z());
  if (with_distortion) xy = distort(xy);
  uv = Vec2(fx * xy.x() + cx, fy * xy.y() + cy);
  return true;
}

Vec3 PinholeCamera::ray_W(const Vec2& uv, Vec3& origin_W, bool with_distortion) const {
  Vec2 xy((uv.x() - cx) / fx, (uv.y() - cy) / fy);
  if (with_distortion) {
    const auto undistorted = undistort(xy);
    if (!undistorted)
      throw Error("ray_W", "uv",
                  "the distortion D cannot be inverted at pixel (" + num(uv.x()) + ", " +
                      num(uv.y()) + ")");
    xy = *undistorted;
  }
  origin_W = X_WC.translation();
  return (X_WC.linear() * Vec3(xy.x(), xy.y(), 1.0)).normalized();
}

Mat3 StereoRig::R() const {
  // R_C1C0 = R_C1W R_WC0.
  return cameras[1].X_WC.linear().transpose() * cameras[0].X_WC.linear();
}

Vec3 StereoRig::T() const {
  // p_C1 of camera 0's centre: X_C1W p_WC0.
  return cameras[1].to_camera(cameras[0].X_WC.translation());
}

StereoRig make_stereo_rig(const PinholeCamera& cam0, const PinholeCamera& cam1, const Mat3& R,
                          const Vec3& T) {
  StereoRig rig;
  rig.cameras = {cam0, cam1};
  // X_C1C0 = [R | T], so X_C0C1 = [Rᵀ | −Rᵀ T] and X_WC1 = X_WC0 X_C0C1.
  const Pose X_C0C1 = make_pose(R.transpose(), -R.transpose() * T);
  rig.cameras[1].X_WC = cam0.X_WC * X_C0C1;
  return rig;
}

Pose look_at(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W) {
  const Vec3 forward = target_W - eye_W;
  if (!forward.allFinite() || !up_W.allFinite() || forward.norm() < 1e-12)
    throw Error("look_at", "target_W", "must differ from eye_W (both finite)");
  const Vec3 z = forward.normalized();
  // Image up is −y_C: y_C is the part of −up_W perpendicular to the viewing direction.
  const Vec3 down = -(up_W - up_W.dot(z) * z);
  if (down.norm() < 1e-9 * std::max(1.0, up_W.norm()))
    throw Error("look_at", "up_W", "must not be parallel to the viewing direction");
  const Vec3 y = down.normalized();
  const Vec3 x = y.cross(z);
  Mat3 R_WC;
  R_WC.col(0) = x;
  R_WC.col(1) = y;
  R_WC.col(2) = z;
  return make_pose(R_WC, eye_W);
}

Pose pose_from_matrix(const Mat4& M, const std::string& source, const std::string& field) {
  if (!M.allFinite()) throw Error(source, field, "every element must be finite");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kRotationTolerance)
    throw Error(source, field, "expected a rigid 4x4 pose with last row 0 0 0 1");
  const Mat3 R = M.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (ortho > kRotationTolerance || std::abs(det - 1.0) > kRotationTolerance)
    throw Error(source, field,
                "the 3x3 block is not a rotation (‖RᵀR − I‖ = " + num(ortho) +
                    ", det = " + num(det) + ", tolerance " + num(kRotationTolerance) + ")");
  // The nearest rotation (polar decomposition), so that later products stay rigid.
  const Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return make_pose(svd.matrixU() * svd.matrixV().transpose(), M.topRightCorner<3, 1>());
}

}  // namespace trackgrasp::core
