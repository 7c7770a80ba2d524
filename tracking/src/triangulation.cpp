#include "trackgrasp/tracking/triangulation.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Vec2;
using core::Vec3;

// The depth below which core::PinholeCamera::project calls a point "not in front".
constexpr double kMinDepthM = 1e-9;

struct Ray {
  Vec3 o_W;  // origin: the camera centre
  Vec3 d_W;  // unit direction
};

// Back-projects uv through `cam`; false where the pixel is not finite or D cannot be inverted.
bool back_project(const core::PinholeCamera& cam, const Vec2& uv_px, bool distorted, Ray& ray) {
  if (!uv_px.allFinite()) return false;
  try {
    ray.d_W = cam.ray_W(uv_px, ray.o_W, distorted && cam.has_distortion());
  } catch (const core::Error&) {
    return false;  // D not invertible at this pixel
  }
  return ray.d_W.allFinite();
}

// The undistorted normalised coordinates (x̂, ŷ) of a ray: its direction in the camera frame,
// scaled to z = 1. ray_W built d_C ∝ (x̂, ŷ, 1), so this only undoes the rotation.
Vec2 normalised_coordinates(const core::PinholeCamera& cam, const Ray& ray) {
  const Vec3 d_C = cam.X_WC.linear().transpose() * ray.d_W;
  return Vec2(d_C.x() / d_C.z(), d_C.y() / d_C.z());
}

// Closest points q0 on ray 0 and q1 on ray 1 (the common perpendicular's feet); for exactly
// parallel rays (no unique perpendicular) q0 = o0 and q1 its foot on line 1.
void common_perpendicular(const Ray& r0, const Ray& r1, Vec3& q0, Vec3& q1) {
  const Vec3 w = r0.o_W - r1.o_W;
  const double b = r0.d_W.dot(r1.d_W);
  const double d = r0.d_W.dot(w);
  const double e = r1.d_W.dot(w);
  // 1 − b² computed as ‖d0 × d1‖², which does not cancel for nearly parallel rays.
  const double denom = r0.d_W.cross(r1.d_W).squaredNorm();
  if (denom > 0.0) {
    const double s = (b * e - d) / denom;
    const double t = (e - b * d) / denom;
    q0 = r0.o_W + s * r0.d_W;
    q1 = r1.o_W + t * r1.d_W;
  } else {
    q0 = r0.o_W;
    q1 = r1.o_W + e * r1.d_W;
  }
}

// Linear DLT on normalised coordinates (header: equations). False when the solution lies at
// infinity (X̃_w = 0), which only nearly parallel rays produce.
bool dlt(const core::StereoRig& rig, const std::array<Ray, 2>& rays, Vec3& p_W) {
  // Condition: X = c + ℓ X', with c the middle of the camera centres and ℓ the baseline.
  const Vec3 c_W = 0.5 * (rays[0].o_W + rays[1].o_W);
  double scale_m = (rays[0].o_W - rays[1].o_W).norm();
  if (!(scale_m > 1e-6)) scale_m = 1.0;  // coincident centres: no scale to take
  Eigen::Matrix4d A;
  for (int i = 0; i < 2; ++i) {
    const core::PinholeCamera& cam = rig.cameras[static_cast<std::size_t>(i)];
    const Vec2 xy = normalised_coordinates(cam, rays[static_cast<std::size_t>(i)]);
    const core::Pose X_CW = cam.X_WC.inverse(Eigen::Isometry);
    // Π' = Π T⁻¹ = [ℓ R_CW | R_CW c + p_CW] in the conditioned world coordinates.
    Eigen::Matrix<double, 3, 4> Pi;
    Pi.leftCols<3>() = scale_m * X_CW.linear();
    Pi.col(3) = X_CW * c_W;
    A.row(2 * i) = xy.x() * Pi.row(2) - Pi.row(0);
    A.row(2 * i + 1) = xy.y() * Pi.row(2) - Pi.row(1);
  }
  for (int r = 0; r < 4; ++r) {
    const double n = A.row(r).head<3>().norm();
    if (n > 0.0) A.row(r) /= n;
  }
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (!(std::abs(X.w()) > 1e-12 * X.head<3>().norm())) return false;
  p_W = c_W + scale_m * (X.head<3>() / X.w());
  return p_W.allFinite();
}

}  // namespace

Triangulation triangulate(const core::StereoRig& rig, const std::optional<Vec2>& uv0_px,
                          const std::optional<Vec2>& uv1_px, TriangulationMethod method,
                          const TriangulationParams& params) {
  if (!(params.min_ray_angle_rad >= 0.0 && params.min_ray_angle_rad <= std::numbers::pi / 2))
    throw core::Error("TriangulationParams", "min_ray_angle_rad",
                      "an angle in [0, pi/2] rad, got " + std::to_string(params.min_ray_angle_rad));
  Triangulation out;
  if (!uv0_px || !uv1_px) {
    out.status = TriangulationStatus::kNoMeasurement;
    return out;
  }
  const std::array<Vec2, 2> uv = {*uv0_px, *uv1_px};
  std::array<Ray, 2> rays;
  for (std::size_t i = 0; i < 2; ++i) {
    if (!back_project(rig.cameras[i], uv[i], params.pixels_distorted, rays[i])) {
      out.status = TriangulationStatus::kInvalidPixel;
      return out;
    }
  }

  // Angle between the rays as lines, in [0, π/2]: anti-parallel rays are parallel too.
  out.ray_angle_rad =
      std::atan2(rays[0].d_W.cross(rays[1].d_W).norm(), std::abs(rays[0].d_W.dot(rays[1].d_W)));
  Vec3 q0, q1;
  common_perpendicular(rays[0], rays[1], q0, q1);
  out.ray_gap_m = (q0 - q1).norm();
  if (out.ray_angle_rad < params.min_ray_angle_rad) {
    out.status = TriangulationStatus::kRaysParallel;
    return out;
  }

  Vec3 p_W;
  if (method == TriangulationMethod::kMidpoint) {
    p_W = 0.5 * (q0 + q1);
  } else if (!dlt(rig, rays, p_W)) {
    // Only reachable with min_ray_angle_rad near 0: the rays meet at infinity.
    out.status = TriangulationStatus::kRaysParallel;
    return out;
  }

  for (std::size_t i = 0; i < 2; ++i) out.depth_m[i] = rig.cameras[i].to_camera(p_W).z();
  out.p_W = p_W;
  if (!(out.depth_m[0] > kMinDepthM && out.depth_m[1] > kMinDepthM)) {
    out.status = TriangulationStatus::kBehindCamera;
    return out;
  }

  for (std::size_t i = 0; i < 2; ++i) {
    const core::PinholeCamera& cam = rig.cameras[i];
    Vec2 uv_hat;
    if (!cam.project(p_W, uv_hat, params.pixels_distorted && cam.has_distortion())) {
      out.status = TriangulationStatus::kBehindCamera;  // not reached: depth checked above
      out.reprojection_error_px = {0.0, 0.0};
      return out;
    }
    out.reprojection_error_px[i] = (uv_hat - uv[i]).norm();
  }
  out.status = TriangulationStatus::kOk;
  return out;
}

std::string_view to_string(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kOk:
      return "ok";
    case TriangulationStatus::kNoMeasurement:
      return "no_measurement";
    case TriangulationStatus::kInvalidPixel:
      return "invalid_pixel";
    case TriangulationStatus::kRaysParallel:
      return "rays_parallel";
    case TriangulationStatus::kBehindCamera:
      return "behind_camera";
  }
  return "unknown";
}

std::string_view to_string(TriangulationMethod method) {
  switch (method) {
    case TriangulationMethod::kMidpoint:
      return "midpoint";
    case TriangulationMethod::kDlt:
      return "dlt";
  }
  return "unknown";
}

}  // namespace trackgrasp::tracking
