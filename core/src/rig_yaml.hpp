#pragma once
// Private to core: the checked readers of camera files shared by the rig file (rig_file.cpp)
// and the ROS camera_info / OpenCV stereo-sample files (camera_info.cpp). Every function throws
// core::Error(file, key, what was expected); none allocates from a size it has not bounded.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "trackgrasp/core/camera.hpp"

namespace trackgrasp::core::rig_yaml {

/// v with 3 significant digits, for error messages.
std::string num(double v);
/// s with line breaks turned into blanks and trailing blanks removed (an error is one line).
std::string one_line(std::string s);

/// The text of a regular file of 1..max_bytes bytes; `what` names the kind ("rig file").
std::string read_small_file(const std::filesystem::path& path, const std::string& what,
                            std::uintmax_t max_bytes);
/// `text` parsed as a YAML mapping; `not_this` says what it should have been.
YAML::Node load_mapping(const std::string& text, const std::string& source,
                        const std::string& not_this);

/// root[key], or Error(file, key, "missing") when absent or null.
YAML::Node require_key(const YAML::Node& root, const std::string& file, const char* key);
/// An image side in pixels, 1..kMaxImageSide.
int read_image_side(const YAML::Node& root, const std::string& file, const char* key);

/// How a matrix is laid out: OpenCV FileStorage's `!!opencv-matrix` {rows, cols, dt, data}
/// (dt d or f required) or ROS camera_info's {rows, cols, data} (doubles, dt not looked at).
enum class MatrixStyle { kOpenCv, kRos };
/// A rows x cols matrix under `key`; `either_orientation` also accepts the transpose (vectors
/// written as a row or a column). The header is checked before the data is read.
Eigen::MatrixXd read_matrix(const YAML::Node& root, const std::string& file, const char* key,
                            int rows, int cols, bool either_orientation = false,
                            MatrixStyle style = MatrixStyle::kOpenCv);

/// fx fy cx cy of a K read from a file: [fx 0 cx; 0 fy cy; 0 0 1] (no skew), else Error.
void set_intrinsics(const Mat3& K, const std::string& file, const char* key, PinholeCamera& cam);
/// cam's K and D finite, focal lengths positive; errors name key_K or key_D.
void check_intrinsics(const PinholeCamera& cam, const std::string& file, const char* key_K,
                      const char* key_D);
/// The checks write_rig makes before it writes (rig_file.cpp): one image size of
/// 1..kMaxImageSide, intrinsics as check_intrinsics, both poses rigid. Errors name `file`.
void check_rig(const StereoRig& rig, const std::string& file);

/// An Eigen matrix as a CV_64F cv::Mat of its shape.
template <typename Derived>
cv::Mat to_cv(const Eigen::MatrixBase<Derived>& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

/// R a rotation within kRotationTolerance (‖RᵀR − I‖max and |det R − 1|).
void check_rotation(const Mat3& R, const std::string& file, const char* key);

}  // namespace trackgrasp::core::rig_yaml
