#pragma once
// A stereo rig in the files ROS and OpenCV's samples read (issue 25, docs/interop.md): ROS
// `camera_info` YAML per camera and OpenCV's samples/cpp/stereo_calib.cpp pair
// `intrinsics.yml` / `extrinsics.yml`; and a rig read back from a camera_info pair.
//
//     const core::StereoRig rig = core::read_rig("out/rig.yml");
//     const core::StereoFiles files = core::stereo_files_beside("out/rig.yml");
//     core::write_stereo_files(files, rig);   // out/rig.left.yaml, rig.right.yaml,
//                                             // rig.intrinsics.yml, rig.extrinsics.yml
//     const core::StereoRig back =            // the same rig (to ~1e-15)
//         core::read_camera_info_rig(files.left, files.right, files.extrinsics,
//         rig.cameras[0].X_WC);
//
// The rectification (what a rectifying stereo matcher needs) is cv::stereoRectify's with
// CALIB_ZERO_DISPARITY (both rectified principal points equal, so a point at infinity has
// disparity 0) and alpha = kRectifyAlpha = 0 (the rectified images hold only valid pixels:
// what ROS's camera_calibration writes; OpenCV's stereo_calib sample shows alpha = 1), the
// rectified image size equal to the rig's. Camera 0 is "left", camera 1 "right" whatever their
// placement; for a rig whose baseline runs mostly along x, the right camera's P has
// Tx = P(0,3) = −fx'·baseline when camera 1 is to camera 0's right (ROS's convention), and
// P(1,3) = 0; a rig whose baseline runs mostly along y is rectified vertically (P(1,3) ≠ 0).
//
// camera_info (camera_calibration_parsers' YAML): image_width, image_height, camera_name
// ("trackgrasp_left" / "trackgrasp_right"), camera_matrix K, distortion_model plumb_bob,
// distortion_coefficients D = k1 k2 p1 p2 k3 (1x5), rectification_matrix R1 / R2 (the rotation
// from the camera's frame to its rectified frame), projection_matrix P1 / P2 (3x4, from the
// rectified camera-0 frame to rectified pixels); each matrix {rows, cols, data} row-major.
// intrinsics.yml: M1 D1 M2 D2; extrinsics.yml: R T R1 R2 P1 P2 Q (OpenCV FileStorage YAML, the
// sample's names; suffix 1 = camera 0; R, T: p_C1 = R p_C0 + T in metres; Q the 4x4
// disparity-to-depth map). Numbers read back as the same doubles (camera_info: the shortest
// round-trip decimal; FileStorage: 17 significant digits).
#include <cstdint>
#include <filesystem>
#include <string>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::core {

/// cv::stereoRectify's free scaling parameter: 0 = only valid pixels in the rectified images.
inline constexpr double kRectifyAlpha = 0.0;
/// Bound on a camera_info or extrinsics file before it is read (each is about 1 kB).
inline constexpr std::uintmax_t kMaxCameraFileBytes = 1 << 20;

using Mat34 = Eigen::Matrix<double, 3, 4>;

/// cv::stereoRectify's outputs (OpenCV's names; 1 = camera 0).
struct StereoRectification {
  Mat3 R1, R2;   // camera i's frame → its rectified frame (rotations)
  Mat34 P1, P2;  // rectified camera-0 frame → rectified pixels of camera 0 / 1
  Mat4 Q;        // (u, v, disparity, 1) → homogeneous point in the rectified camera-0 frame
};

/// The rectification described above. Throws Error when the rig is not one write_rig accepts
/// or OpenCV fails.
StereoRectification rectify_stereo(const StereoRig& rig, double alpha = kRectifyAlpha);

/// The four files of one rig.
struct StereoFiles {
  std::filesystem::path left, right;  // ROS camera_info of camera 0 / camera 1
  std::filesystem::path intrinsics;   // OpenCV's intrinsics.yml: M1 D1 M2 D2
  std::filesystem::path extrinsics;   // OpenCV's extrinsics.yml: R T R1 R2 P1 P2 Q
};

/// The names beside a rig file, after its stem: DIR/NAME.yml gives DIR/NAME.left.yaml,
/// DIR/NAME.right.yaml, DIR/NAME.intrinsics.yml and DIR/NAME.extrinsics.yml.
StereoFiles stereo_files_beside(const std::filesystem::path& rig_file);

/// Writes the four files, each atomically (complete or absent). Everything is computed and
/// checked before the first file is written: a rig write_rig refuses, or one OpenCV cannot
/// rectify, is an Error and leaves no file. An I/O error names the file that failed; the
/// files written before it stay (each whole).
void write_stereo_files(const StereoFiles& files, const StereoRig& rig);

/// The rig of a camera_info pair (K, D and the image size of each camera) and an OpenCV
/// extrinsics file (R, T; its other keys are not read), with camera 0 at X_WC0 in the world
/// (camera_info carries no world pose) and camera 1 at X_WC0 · [R | T]⁻¹.
/// Checks, each an Error naming the file and the field: every key present with its shape
/// (camera_matrix 3x3 without skew, distortion_coefficients 5, rectification_matrix a
/// rotation, projection_matrix 3x4 [fx' 0 cx' tx; 0 fy' cy' ty; 0 0 1 tz]); distortion_model
/// plumb_bob; both images one size; R a rotation; and the pair's rectification consistent with
/// R, T: R2ᵀ R1 = R and R2ᵀ (t2 − t1) = T within kRigConsistencyTolerance, t = K'⁻¹ P(:, 3)
/// (files from two calibrations would otherwise make a silently wrong rig). Files are read
/// with yaml-cpp (rig_file.cpp's reasons), regular files of at most kMaxCameraFileBytes.
StereoRig read_camera_info_rig(const std::filesystem::path& left,
                               const std::filesystem::path& right,
                               const std::filesystem::path& extrinsics,
                               const Pose& X_WC0 = Pose::Identity());

}  // namespace trackgrasp::core
