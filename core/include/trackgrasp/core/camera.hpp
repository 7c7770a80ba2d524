#pragma once
// The pinhole camera model every module shares (DESIGN §5), and the stereo rig file.
//
// Conventions (OpenCV's, so that cv::calibrateCamera / cv::projectPoints agree):
//  - camera frame C: x right, y down, z forward along the optical axis;
//  - pixel coordinates (u, v): u to the right, v DOWN, and the CENTRE of the top-left pixel is
//    (0, 0) — pixel (i, j) covers u ∈ [i − 0.5, i + 0.5]. (GL puts pixel i's centre at window
//    coordinate i + 0.5 and counts rows from the bottom, so a GL projection equal to P has
//    x_win = u + 0.5 and, for an image read back with glReadPixels and flipped so that row 0
//    is the top, y_win = H − (v + 0.5).)
//  - X_WC is the camera's pose in the world; the projection is P = K [R | t] with
//    [R | t] = X_CW = X_WC⁻¹, so (u, v, 1) ∝ P (p_W, 1);
//  - distortion D = (k1, k2, p1, p2, k3), OpenCV's model, applied in normalised coordinates
//    (x, y) = (x_C / z_C, y_C / z_C), r² = x² + y²:
//        x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
//        y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y
//        u = fx x_d + cx,  v = fy y_d + cy            (no skew)
//    project(…, true) equals cv::projectPoints (to rounding); ray_W(…, true) inverts it to
//    convergence (cv::undistortPoints stops after 5 iterations by default, this does not).
//
//     PinholeCamera cam = ...;
//     core::Vec2 uv;
//     if (cam.project(p_W, uv)) { ... }            // false when behind the camera
//     core::Vec3 o_W;
//     core::Vec3 d_W = cam.ray_W(uv, o_W);         // p_W lies on o_W + s d_W, s > 0
//
// Rig file (OpenCV FileStorage YAML, what cv::stereoCalibrate users know):
//     image_width, image_height, K1, D1, K2, D2, R, T, X_WC1, X_WC2
// Suffix 1 is camera 0 (left), suffix 2 camera 1 (right), as in OpenCV's cameraMatrix1/2.
// K1/K2 3x3, D1/D2 1x5, R 3x3 and T 3x1 = camera 1 relative to camera 0 (p_C1 = R p_C0 + T),
// X_WC1/X_WC2 4x4 = each camera's pose in the world. Both cameras share one image size (as
// cv::stereoCalibrate assumes). Matrices are doubles ("dt: d"; "f" is accepted on reading).
// read_rig checks every key and that R, T agree with the two poses; errors name the file and
// the key. Tolerances on reading (a file written by another tool may carry ~7 digits):
//   kRotationTolerance      ‖RᵀR − I‖max and |det R − 1| of every rotation (R, X_WC1, X_WC2)
//   kRigConsistencyTolerance R against the poses (max abs element difference) and T against
//                           the poses (metres); on success the poses are kept as written, with
//                           their rotations re-orthonormalised.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::core {

inline constexpr double kRotationTolerance = 1e-6;
inline constexpr double kRigConsistencyTolerance = 1e-6;
/// Bounds checked before anything is allocated from a rig file: an image side (the PIPE's
/// `wide` profile goes up to 8192², the renderer allocates width x height per camera) and the
/// file itself (a rig is about 2 kB).
inline constexpr int kMaxImageSide = 8192;
inline constexpr std::uintmax_t kMaxRigFileBytes = 1 << 20;

struct PinholeCamera {
  int width = 256;
  int height = 256;
  double fx = 300.0;
  double fy = 300.0;
  double cx = 127.5;  // the image centre in the pixel-centre convention
  double cy = 127.5;
  std::array<double, 5> dist = {0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  Pose X_WC = Pose::Identity();

  Mat3 K() const;
  /// P = K [R | t] with [R | t] = X_WC⁻¹ (3x4).
  Eigen::Matrix<double, 3, 4> P() const;
  /// A world point in the camera frame: p_C = X_WC⁻¹ p_W.
  Vec3 to_camera(const Vec3& p_W) const;
  /// Pixel of a world point; false (uv untouched) when the point is not in front of the camera
  /// (z_C ≤ 1e-9). `with_distortion` applies D. Points outside the image are projected too.
  bool project(const Vec3& p_W, Vec2& uv, bool with_distortion = false) const;
  /// Unit direction in the world of the ray through pixel uv (D is undone when
  /// `with_distortion`), and the ray's origin (the camera centre) in `origin_W`.
  /// Throws Error when `with_distortion` and D cannot be inverted at uv (far outside the
  /// region where the polynomial is monotonic).
  Vec3 ray_W(const Vec2& uv, Vec3& origin_W, bool with_distortion = false) const;
  bool has_distortion() const;

  /// D applied to normalised coordinates (x_C/z_C, y_C/z_C): the map in the header comment.
  Vec2 distort(const Vec2& xy) const;
  /// The inverse of distort() (Newton's method to machine precision), or nothing when it does
  /// not converge.
  std::optional<Vec2> undistort(const Vec2& xy_distorted) const;
  /// The pixel an ideal (undistorted) camera with the same K sees where this camera, with D,
  /// sees uv; nothing where D cannot be inverted. Sampling an undistorted rendering at
  /// undistort_pixel(uv) for every output pixel uv yields the distorted image.
  std::optional<Vec2> undistort_pixel(const Vec2& uv) const;
};

struct StereoRig {
  std::array<PinholeCamera, 2> cameras;
  /// Camera 1 relative to camera 0, as cv::stereoCalibrate returns them: p_C1 = R p_C0 + T.
  Mat3 R() const;
  Vec3 T() const;
  /// |T|, the distance between the two camera centres (metres).
  double baseline_m() const { return T().norm(); }
};

/// The rig whose camera 1 sits at p_C1 = R p_C0 + T from camera 0: cam1.X_WC is replaced by
/// cam0.X_WC · [R | T]⁻¹, everything else is kept. R must be a rotation.
StereoRig make_stereo_rig(const PinholeCamera& cam0, const PinholeCamera& cam1, const Mat3& R,
                          const Vec3& T);

/// Camera pose looking from `eye_W` at `target_W`, with image "up" (−y_C) as close to `up_W` as
/// it gets: z_C points at the target, x_C = y_C × z_C points to the image's right.
/// Throws Error when eye and target coincide or the viewing direction is parallel to up_W.
Pose look_at(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W = Vec3(0, 0, 1));

/// A 4x4 matrix as a rigid pose: every element finite, the 3x3 block a rotation within
/// kRotationTolerance (re-orthonormalised), the last row 0 0 0 1. Throws Error(source, field).
Pose pose_from_matrix(const Mat4& M, const std::string& source, const std::string& field);

/// Writes the rig atomically (the file is complete or absent). Throws Error naming the file on
/// failure, and before writing anything when the rig is not one read_rig would accept.
void write_rig(const std::filesystem::path& path, const StereoRig& rig);
/// Reads a rig written by write_rig or `trackgrasp calibrate`. Throws Error(file, key, ...).
/// The file must be a regular file of at most kMaxRigFileBytes. It is parsed with yaml-cpp, not
/// cv::FileStorage: OpenCV 4.6's parser hangs on some malformed text (docs/reliability.md).
StereoRig read_rig(const std::filesystem::path& path);
/// The same from the text of a rig file already in memory; errors name `source`.
StereoRig read_rig_text(const std::string& text, const std::string& source);

}  // namespace trackgrasp::core
