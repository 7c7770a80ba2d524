// ROS camera_info and OpenCV's stereo-sample files (camera_info.hpp).
#include "trackgrasp/core/camera_info.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rig_yaml.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/yaml_reader.hpp"

namespace trackgrasp::core {
namespace {

namespace fs = std::filesystem;
using rig_yaml::to_cv;

constexpr const char* kCameraName[2] = {"trackgrasp_left", "trackgrasp_right"};

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> from_cv(const cv::Mat& m) {
  Eigen::Matrix<double, Rows, Cols> out;
  for (int r = 0; r < Rows; ++r)
    for (int c = 0; c < Cols; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

Eigen::Matrix<double, 1, 5> dist_row(const PinholeCamera& cam) {
  return Eigen::Matrix<double, 1, 5>(cam.dist.data());
}

// The shortest decimal that reads back as v, with a '.' before any exponent: YAML 1.1 readers
// (PyYAML, which ROS's Python tools use) take "1e-05" for a string and "1.0e-05" for a float.
std::string yaml_number(double v) {
  std::string s = shortest_text(v);
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

template <typename Derived>
std::string ros_matrix(const char* key, const Eigen::MatrixBase<Derived>& m) {
  std::string s = std::string(key) + ":\n  rows: " + std::to_string(m.rows()) +
                  "\n  cols: " + std::to_string(m.cols()) + "\n  data: [";
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) s += (r == 0 && c == 0 ? "" : ", ") + yaml_number(m(r, c));
  return s + "]\n";
}

// One camera's camera_info in camera_calibration_parsers' layout (its key order).
std::string camera_info_text(const PinholeCamera& cam, int i, const Mat3& R_rect, const Mat34& P) {
  std::string s = "# trackgrasp camera " + std::to_string(i) + (i == 0 ? " (left)" : " (right)") +
                  ": ROS camera_info. Pixel (0,0) is the centre of the top-left\n"
                  "# pixel. R, P: cv::stereoRectify (CALIB_ZERO_DISPARITY, alpha 0); P maps the\n"
                  "# rectified left frame.\n";
  s += "image_width: " + std::to_string(cam.width) + "\n";
  s += "image_height: " + std::to_string(cam.height) + "\n";
  s += std::string("camera_name: ") + kCameraName[i] + "\n";
  s += ros_matrix("camera_matrix", cam.K());
  s += "distortion_model: plumb_bob\n";
  s += ros_matrix("distortion_coefficients", dist_row(cam));
  s += ros_matrix("rectification_matrix", R_rect);
  s += ros_matrix("projection_matrix", P);
  return s;
}

// OpenCV FileStorage YAML of named matrices, in memory (written atomically by the caller).
std::string storage_text(const std::vector<std::pair<const char*, cv::Mat>>& entries,
                         const std::string& comment, const std::string& file) {
  try {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs.writeComment(comment);
    for (const auto& [key, m] : entries) fs << key << m;
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw Error(file, "", "cannot format the file: " + rig_yaml::one_line(e.err));
  }
}

}  // namespace

StereoRectification rectify_stereo(const StereoRig& rig, double alpha) {
  rig_yaml::check_rig(rig, "rig");
  const PinholeCamera& c0 = rig.cameras[0];
  const PinholeCamera& c1 = rig.cameras[1];
  const cv::Size size(c0.width, c0.height);
  cv::Mat R1, R2, P1, P2, Q;
  try {
    cv::stereoRectify(to_cv(c0.K()), to_cv(dist_row(c0)), to_cv(c1.K()), to_cv(dist_row(c1)), size,
                      to_cv(rig.R()), to_cv(rig.T()), R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY,
                      alpha, size);
  } catch (const cv::Exception& e) {
    throw Error("rig", "", "cv::stereoRectify failed: " + rig_yaml::one_line(e.err));
  }
  StereoRectification out;
  out.R1 = from_cv<3, 3>(R1);
  out.R2 = from_cv<3, 3>(R2);
  out.P1 = from_cv<3, 4>(P1);
  out.P2 = from_cv<3, 4>(P2);
  out.Q = from_cv<4, 4>(Q);
  if (!out.R1.allFinite() || !out.R2.allFinite() || !out.P1.allFinite() || !out.P2.allFinite())
    throw Error("rig", "", "cv::stereoRectify returned non-finite matrices");
  return out;
}

StereoFiles stereo_files_beside(const fs::path& rig_file) {
  const fs::path dir = rig_file.parent_path();
  const std::string stem = rig_file.stem().string();
  return {dir / (stem + ".left.yaml"), dir / (stem + ".right.yaml"),
          dir / (stem + ".intrinsics.yml"), dir / (stem + ".extrinsics.yml")};
}

void write_stereo_files(const StereoFiles& files, const StereoRig& rig) {
  rig_yaml::check_rig(rig, files.left.string());
  const StereoRectification rect = rectify_stereo(rig);
  const PinholeCamera& c0 = rig.cameras[0];
  const PinholeCamera& c1 = rig.cameras[1];
  const std::string left = camera_info_text(c0, 0, rect.R1, rect.P1);
  const std::string right = camera_info_text(c1, 1, rect.R2, rect.P2);
  const std::string intrinsics =
      storage_text({{"M1", to_cv(c0.K())},
                    {"D1", to_cv(dist_row(c0))},
                    {"M2", to_cv(c1.K())},
                    {"D2", to_cv(dist_row(c1))}},
                   "trackgrasp stereo rig: intrinsics in OpenCV's stereo_calib sample layout.\n"
                   "M: [fx 0 cx; 0 fy cy; 0 0 1]; D: k1 k2 p1 p2 k3. Suffix 1 = camera 0 (left).",
                   files.intrinsics.string());
  const std::string extrinsics = storage_text(
      {{"R", to_cv(rig.R())},
       {"T", to_cv(rig.T())},
       {"R1", to_cv(rect.R1)},
       {"R2", to_cv(rect.R2)},
       {"P1", to_cv(rect.P1)},
       {"P2", to_cv(rect.P2)},
       {"Q", to_cv(rect.Q)}},
      "trackgrasp stereo rig: extrinsics in OpenCV's stereo_calib sample layout.\n"
      "R, T: p_C1 = R p_C0 + T (m). R1 R2 P1 P2 Q: cv::stereoRectify, CALIB_ZERO_DISPARITY,\n"
      "alpha 0.",
      files.extrinsics.string());
  const auto bytes = [](const std::string& s) {
    return std::vector<std::uint8_t>(s.begin(), s.end());
  };
  write_file_atomically(files.left, bytes(left));
  write_file_atomically(files.right, bytes(right));
  write_file_atomically(files.intrinsics, bytes(intrinsics));
  write_file_atomically(files.extrinsics, bytes(extrinsics));
}

namespace {

// One camera_info file: K, D and the image size into `cam`; its rectification out.
struct CameraInfo {
  PinholeCamera cam;
  Mat3 R_rect;
  Mat34 P;
};

CameraInfo read_camera_info(const fs::path& path) {
  const std::string file = path.string();
  const YAML::Node root = rig_yaml::load_mapping(
      rig_yaml::read_small_file(path, "camera_info file", kMaxCameraFileBytes), file,
      "not a ROS camera_info file (expected its YAML)");
  using rig_yaml::MatrixStyle;
  using rig_yaml::read_matrix;
  CameraInfo info;
  PinholeCamera& cam = info.cam;
  cam.width = rig_yaml::read_image_side(root, file, "image_width");
  cam.height = rig_yaml::read_image_side(root, file, "image_height");
  if (root["camera_name"] && !root["camera_name"].IsScalar())
    throw Error(file, "camera_name", "expected a name");
  const YAML::Node model = rig_yaml::require_key(root, file, "distortion_model");
  if (!model.IsScalar() || model.Scalar() != "plumb_bob")
    throw Error(file, "distortion_model",
                "expected plumb_bob (k1 k2 p1 p2 k3, the only model trackgrasp has), got " +
                    rig_yaml::one_line(model.IsScalar() ? model.Scalar().substr(0, 32)
                                                        : describe_yaml(model)));
  const Mat3 K = read_matrix(root, file, "camera_matrix", 3, 3, false, MatrixStyle::kRos);
  rig_yaml::set_intrinsics(K, file, "camera_matrix", cam);
  const Eigen::MatrixXd D =
      read_matrix(root, file, "distortion_coefficients", 1, 5, true, MatrixStyle::kRos);
  for (int k = 0; k < 5; ++k) cam.dist[static_cast<std::size_t>(k)] = D(0, k);
  rig_yaml::check_intrinsics(cam, file, "camera_matrix", "distortion_coefficients");
  info.R_rect = read_matrix(root, file, "rectification_matrix", 3, 3, false, MatrixStyle::kRos);
  rig_yaml::check_rotation(info.R_rect, file, "rectification_matrix");
  info.P = read_matrix(root, file, "projection_matrix", 3, 4, false, MatrixStyle::kRos);
  PinholeCamera rectified;  // P's left 3x3 is the rectified camera's K'
  rig_yaml::set_intrinsics(info.P.leftCols<3>(), file, "projection_matrix", rectified);
  rig_yaml::check_intrinsics(rectified, file, "projection_matrix", "projection_matrix");
  return info;
}

// R2ᵀ R1 = R and R2ᵀ (t2 − t1) = T, t = K'⁻¹ P(:, 3): the pair's rectification against R, T.
void check_rectification(const CameraInfo& l, const CameraInfo& r, const Mat3& R, const Vec3& T,
                         const std::string& right_file, const std::string& extrinsics_file) {
  using rig_yaml::num;
  const Mat3 R_pair = r.R_rect.transpose() * l.R_rect;
  const double dR = (R_pair - R).cwiseAbs().maxCoeff();
  if (dR > kRigConsistencyTolerance)
    throw Error(right_file, "rectification_matrix",
                "R2ᵀ·R1 of the pair disagrees with " + extrinsics_file + "'s R (max element " +
                    "difference " + num(dR) + ", tolerance " + num(kRigConsistencyTolerance) + ")");
  const auto t = [](const Mat34& P) -> Vec3 { return P.leftCols<3>().inverse() * P.col(3); };
  const Vec3 T_pair = r.R_rect.transpose() * (t(r.P) - t(l.P));
  const double dT = (T_pair - T).norm();
  if (dT > kRigConsistencyTolerance)
    throw Error(right_file, "projection_matrix",
                "the pair's baseline R2ᵀ·(t2 − t1) disagrees with " + extrinsics_file + "'s T by " +
                    num(dT) + " m (tolerance " + num(kRigConsistencyTolerance) + " m)");
}

}  // namespace

StereoRig read_camera_info_rig(const fs::path& left, const fs::path& right,
                               const fs::path& extrinsics, const Pose& X_WC0) {
  CameraInfo l = read_camera_info(left);
  const CameraInfo r = read_camera_info(right);
  if (r.cam.width != l.cam.width || r.cam.height != l.cam.height)
    throw Error(right.string(), "image_width",
                "both cameras must share one image size: " + std::to_string(r.cam.width) + "x" +
                    std::to_string(r.cam.height) + " here, " + std::to_string(l.cam.width) + "x" +
                    std::to_string(l.cam.height) + " in " + left.string());
  const std::string ext = extrinsics.string();
  const YAML::Node root = rig_yaml::load_mapping(
      rig_yaml::read_small_file(extrinsics, "extrinsics file", kMaxCameraFileBytes), ext,
      "not an OpenCV FileStorage file (expected extrinsics.yml: R, T, ...)");
  const Mat3 R = rig_yaml::read_matrix(root, ext, "R", 3, 3);
  rig_yaml::check_rotation(R, ext, "R");
  const Vec3 T = rig_yaml::read_matrix(root, ext, "T", 3, 1, true);
  check_rectification(l, r, R, T, right.string(), ext);
  l.cam.X_WC = pose_from_matrix(X_WC0.matrix(), "X_WC0", "");
  const StereoRig rig = make_stereo_rig(l.cam, r.cam, R, T);
  rig_yaml::check_rig(rig, left.string());
  return rig;
}

}  // namespace trackgrasp::core
