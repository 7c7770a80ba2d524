#pragma once
// Stereo calibration from chessboard image pairs: what `trackgrasp calibrate` does (DESIGN §5).
//
//     core::StereoCalibrationOptions opt;
//     opt.board = {9, 6, 0.025};                        // inner corners, square side in metres
//     const auto result = core::calibrate_stereo_files(core::expand_glob("left*.jpg"),
//                                                      core::expand_glob("right*.jpg"), opt);
//     core::write_rig("rig.yml", result.rig);          // result.rms_px, result.stereo_rms_px
//
// The algorithm (the behaviour of OpenCV's samples/cpp/stereo_calib.cpp, except that each
// camera's intrinsics are calibrated on their own first and then held fixed):
//  1. Corners, per image: cv::findChessboardCorners (adaptive threshold, normalised image),
//     retried on the image upsampled x2 when the board is not found; cv::cornerSubPix with a
//     half-window of 0.4 x the smallest corner spacing, clamped to 2..11 px (the sample's 11
//     on 640x480 views; smaller boards would otherwise pull in neighbouring corners).
//  2. Corner order is pinned to the board: the grid runs like the image axes (x along a row,
//     y down the rows, clockwise on screen, so the board frame's z points away from the camera)
//     and the first square (corners 0, 1, cols, cols+1) is the dark one. When cols + rows is
//     odd (9x6 is) this labels every corner uniquely, so the two cameras of a pair agree
//     whatever their roll; when it is even a 180° ambiguity remains. OpenCV 4.6 already
//     returns this order (no view in the tests needed a change), but the order is not in
//     findChessboardCorners' documented contract and a disagreement between the two cameras
//     would silently corrupt R, T, so it is checked and corrected here.
//  3. A pair is used when both images show the whole board; the others are reported, skipped.
//  4. cv::calibrateCamera per camera on the used pairs: K and D = k1 k2 p1 p2 k3.
//  5. cv::stereoCalibrate with CALIB_FIX_INTRINSIC: R, T of camera 1 relative to camera 0
//     (p_C1 = R p_C0 + T). Fixing the intrinsics keeps the stereo step a 6-parameter problem
//     that cannot trade focal length against baseline; `refine_intrinsics` adds a joint
//     refinement of everything (CALIB_USE_INTRINSIC_GUESS) afterwards.
//  6. The rig: camera 0 at X_WC0 (identity unless given: camera 0 is the world frame),
//     camera 1 at X_WC0 [R | T]⁻¹ (make_stereo_rig).
//
// Board frame B (chessboard_points_B): origin at corner 0, x along a row of `cols` corners,
// y down the `rows` rows, z = x × y into the board; corner (row i, column j) is at
// (j·square, i·square, 0) and is element i·cols + j of a corner list.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/image.hpp"

namespace trackgrasp::core {

struct ChessboardSpec {
  int cols = 9;             // inner corners per row (OpenCV's patternSize.width)
  int rows = 6;             // inner corners per column (patternSize.height)
  double square_m = 0.025;  // side of one square
};

struct StereoCalibrationOptions {
  ChessboardSpec board;
  Pose X_WC0 = Pose::Identity();   // camera 0's pose in the world
  int min_pairs = 3;               // fewer usable pairs is an Error
  bool refine_intrinsics = false;  // step 5's joint refinement
};

/// One input pair and what became of it.
struct PairOutcome {
  std::string left, right;  // the names given (file paths for calibrate_stereo_files)
  bool used = false;
  std::string reason;                     // why not, when !used ("no 9x6 board in right05.jpg")
  std::array<double, 2> rms_px = {0, 0};  // the pair's stereo reprojection RMS per camera
};

struct StereoCalibration {
  StereoRig rig;
  std::array<double, 2> rms_px = {0, 0};  // cv::calibrateCamera's RMS per camera (pixels)
  double stereo_rms_px = 0;               // cv::stereoCalibrate's RMS (pixels)
  std::vector<PairOutcome> pairs;         // every input pair, in input order
  int pairs_used() const;
};

/// A grey image pair and the names errors and reports use for them.
struct ImagePair {
  ConstImageView<std::uint8_t> left, right;
  std::string left_name, right_name;
};

/// The board's inner corners in its own frame B (see above), in corner-list order.
std::vector<Vec3> chessboard_points_B(const ChessboardSpec& board);

/// Steps 1–2 on one grey image: the inner corners (pixels, pixel-centre convention) in the
/// normalised order, or nothing when the whole board is not found. Throws Error for a malformed
/// board spec (cols or rows < 3, square not positive).
std::optional<std::vector<Vec2>> find_chessboard_corners(ConstImageView<std::uint8_t> grey,
                                                         const ChessboardSpec& board);

/// Steps 3–6. Throws Error when the pairs are empty, the images are not all one size, a board
/// spec is malformed (cols or rows < 3, square not positive), fewer than options.min_pairs
/// pairs show the board in both images (the message names the rejected images), or OpenCV's
/// calibration fails.
StereoCalibration calibrate_stereo(const std::vector<ImagePair>& pairs,
                                   const StereoCalibrationOptions& options);

/// Reads the images (any format cv::imread reads, converted to grey) and pairs them in order:
/// left[i] with right[i]. Throws Error naming the file for an unreadable image and naming both
/// lists' sizes when they differ; then as calibrate_stereo.
StereoCalibration calibrate_stereo_files(const std::vector<std::filesystem::path>& left,
                                         const std::vector<std::filesystem::path>& right,
                                         const StereoCalibrationOptions& options);

}  // namespace trackgrasp::core
