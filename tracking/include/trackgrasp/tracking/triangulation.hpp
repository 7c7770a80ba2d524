#pragma once
// Triangulation: one 3-D point from the two cameras' centroids of the same capture cycle
// (DESIGN §6, first bullet).
//
// Usage:
//
//     const core::StereoRig rig = core::read_rig("rig.yaml");
//     std::optional<core::Vec2> uv0_px = ..., uv1_px = ...;   // nothing: no measurement
//     const Triangulation t = triangulate(rig, uv0_px, uv1_px, TriangulationMethod::kMidpoint);
//     if (t.status == TriangulationStatus::kOk) use(t.p_W, t.ray_gap_m);
//
// Pixels are in the core::camera.hpp convention (u right, v down, centre of the top-left pixel
// at (0, 0)) and, unless TriangulationParams::pixels_distorted is false, carry each camera's
// distortion D, which is undone through core::PinholeCamera::ray_W.
//
// Equations. For camera i ∈ {0, 1} with pose X_WCi = [R_WCi | p_WCi]:
//   undistorted normalised coordinates   (x̂_i, ŷ_i) = D⁻¹(K_i⁻¹ (u_i, v_i, 1))
//   ray                                  r_i(s) = o_i + s d_i,  o_i = p_WCi,
//                                        d_i = R_WCi (x̂_i, ŷ_i, 1) / ‖(x̂_i, ŷ_i, 1)‖
//   angle between the rays (as lines)    θ = atan2(‖d_0 × d_1‖, |d_0 · d_1|)  ∈ [0, π/2]
// Midpoint of the common perpendicular: with w = o_0 − o_1, b = d_0·d_1, d = d_0·w, e = d_1·w,
//   s* = (b e − d) / (1 − b²),  t* = (e − b d) / (1 − b²)      (1 − b² = ‖d_0 × d_1‖²)
//   q_0 = o_0 + s* d_0,  q_1 = o_1 + t* d_1,  p_W = (q_0 + q_1) / 2.
// Linear DLT (homogeneous least squares): with Π_i = K_i⁻¹ P_i = [R_CiW | p_CiW] and its rows
// π_i1ᵀ, π_i2ᵀ, π_i3ᵀ, the 4x4 system A X̃ = 0,
//   A = [x̂_0 π_03ᵀ − π_01ᵀ; ŷ_0 π_03ᵀ − π_02ᵀ; x̂_1 π_13ᵀ − π_11ᵀ; ŷ_1 π_13ᵀ − π_12ᵀ],
//   X̃ = right singular vector of A for its smallest singular value (Eigen::JacobiSVD),
//   p_W = X̃_xyz / X̃_w.
// This is cv::triangulatePoints's system written on normalised rather than pixel coordinates
// (each row divided by f, nothing else). For conditioning, the world is first moved to the
// middle of the two camera centres and scaled by the baseline, and every row is divided by the
// norm of its first three entries (then a row's residual is a distance in metres, not
// depth-weighted); without noise this changes nothing, with noise it keeps the DLT estimate
// independent of where the world origin lies.
// Quality figures (both methods):
//   ray gap          ‖q_0 − q_1‖ (metres), the length of the common perpendicular;
//   reprojection     ‖project_i(p_W) − (u_i, v_i)‖ (pixels), with D when the input has D;
//   depth            z of p_W in camera i's frame (metres).
//
// Refusals (an explicit status; no output is ever NaN or infinite):
//   kNoMeasurement   either camera has no centroid;
//   kInvalidPixel    a centroid that is not finite, or where D cannot be inverted;
//   kRaysParallel    θ < min_ray_angle_rad (default 1°; θ exactly at the threshold is kept);
//   kBehindCamera    the point is not in front of both cameras (depth ≤ 1e-9 m, as in
//                    core::PinholeCamera::project).
// The statuses are checked in this order, so that the first one that applies is reported.
#include <array>
#include <numbers>
#include <optional>
#include <string_view>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::tracking {

/// Rays closer than this to parallel are refused (see docs/tracking.md, "Triangulation").
inline constexpr double kDefaultMinRayAngleRad = std::numbers::pi / 180.0;  // 1°

enum class TriangulationMethod {
  kMidpoint,  // midpoint of the common perpendicular of the two rays
  kDlt,       // linear DLT, homogeneous SVD
};

enum class TriangulationStatus {
  kOk,
  kNoMeasurement,
  kInvalidPixel,
  kRaysParallel,
  kBehindCamera,
};

struct TriangulationParams {
  /// Rays whose angle (as lines, in [0, π/2]) is below this are refused. Must lie in [0, π/2].
  double min_ray_angle_rad = kDefaultMinRayAngleRad;
  /// The centroids carry each camera's distortion D (true: undo it; false: they are ideal
  /// pixels already). Cameras without distortion are unaffected.
  bool pixels_distorted = true;
};

/// The result of one triangulation. Which fields hold what, by status:
///   status            always;
///   p_W               kOk: the point; kBehindCamera: the rejected point (for diagnosis);
///                     otherwise zero;
///   ray_angle_rad,    kOk, kRaysParallel, kBehindCamera (both rays exist); otherwise zero.
///   ray_gap_m         For exactly parallel rays the gap is the distance between the lines;
///   depth_m           kOk, kBehindCamera: z of p_W in each camera; otherwise zero;
///   reprojection_error_px   kOk only; otherwise zero.
struct Triangulation {
  TriangulationStatus status = TriangulationStatus::kNoMeasurement;
  core::Vec3 p_W = core::Vec3::Zero();
  double ray_gap_m = 0.0;
  double ray_angle_rad = 0.0;
  std::array<double, 2> depth_m = {0.0, 0.0};
  std::array<double, 2> reprojection_error_px = {0.0, 0.0};

  bool ok() const { return status == TriangulationStatus::kOk; }
};

/// Triangulates camera 0's centroid `uv0_px` and camera 1's `uv1_px` (rig.cameras[0], [1]) with
/// `method`. Never throws on a measurement (bad ones give a status); throws core::Error when
/// `params.min_ray_angle_rad` is not in [0, π/2]. Allocates nothing.
Triangulation triangulate(const core::StereoRig& rig, const std::optional<core::Vec2>& uv0_px,
                          const std::optional<core::Vec2>& uv1_px, TriangulationMethod method,
                          const TriangulationParams& params = {});

/// "ok", "no_measurement", "invalid_pixel", "rays_parallel", "behind_camera".
std::string_view to_string(TriangulationStatus status);
/// "midpoint", "dlt".
std::string_view to_string(TriangulationMethod method);

}  // namespace trackgrasp::tracking
