// Rig files: OpenCV FileStorage YAML (camera.hpp gives the keys and the tolerances).
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rig_yaml.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

// Key names: suffix 1 = camera 0, 2 = camera 1 (OpenCV's cameraMatrix1/2 numbering).
constexpr const char* kKeyK[2] = {"K1", "K2"};
constexpr const char* kKeyD[2] = {"D1", "D2"};
constexpr const char* kKeyX[2] = {"X_WC1", "X_WC2"};

using rig_yaml::num;
using rig_yaml::one_line;
using rig_yaml::to_cv;

// --- checks shared by read_rig and write_rig -------------------------------------------------

void check_intrinsics(const PinholeCamera& cam, const std::string& file, int i) {
  rig_yaml::check_intrinsics(cam, file, kKeyK[i], kKeyD[i]);
}

// --- writing -----------------------------------------------------------------------------------

// --- reading (with yaml-cpp: rig_yaml.cpp says why) --------------------------------------------

void read_intrinsics(const YAML::Node& fs, const std::string& file, int i, PinholeCamera& cam) {
  rig_yaml::set_intrinsics(rig_yaml::read_matrix(fs, file, kKeyK[i], 3, 3), file, kKeyK[i], cam);
  const Eigen::MatrixXd D = rig_yaml::read_matrix(fs, file, kKeyD[i], 1, 5, true);
  for (int k = 0; k < 5; ++k) cam.dist[static_cast<std::size_t>(k)] = D(0, k);
  check_intrinsics(cam, file, i);
}

}  // namespace

void write_rig(const std::filesystem::path& path, const StereoRig& rig) {
  const std::string file = path.string();
  rig_yaml::check_rig(rig, file);
  std::string text;
  try {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs.writeComment(
        "trackgrasp stereo rig. Suffix 1 = camera 0 (left), 2 = camera 1 (right). Pixel (0,0) is\n"
        "the centre of the top-left pixel; camera frame x right, y down, z forward.\n"
        "K: [fx 0 cx; 0 fy cy; 0 0 1]. D: k1 k2 p1 p2 k3 (OpenCV). R, T: p_C1 = R p_C0 + T (m).\n"
        "X_WC: pose of the camera in the world (p_W = X_WC p_C); P = K [R|t], [R|t] = X_WC^-1.");
    fs << "image_width" << rig.cameras[0].width;
    fs << "image_height" << rig.cameras[0].height;
    for (int i = 0; i < 2; ++i) {
      const PinholeCamera& cam = rig.cameras[static_cast<std::size_t>(i)];
      fs << kKeyK[i] << to_cv(cam.K());
      fs << kKeyD[i]
         << to_cv(Eigen::Matrix<double, 1, 5>(cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3],
                                              cam.dist[4]));
    }
    fs << "R" << to_cv(rig.R());
    fs << "T" << to_cv(rig.T());
    for (int i = 0; i < 2; ++i)
      fs << kKeyX[i] << to_cv(rig.cameras[static_cast<std::size_t>(i)].X_WC.matrix());
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw Error(file, "", "cannot format the rig: " + one_line(e.err));
  }
  write_file_atomically(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}

namespace {

/// Every key of a parsed rig file (read_rig and read_rig_text share it).
StereoRig rig_from_yaml(const YAML::Node& fs, const std::string& file) {
  StereoRig rig;
  const int width = rig_yaml::read_image_side(fs, file, "image_width");
  const int height = rig_yaml::read_image_side(fs, file, "image_height");
  for (int i = 0; i < 2; ++i) {
    PinholeCamera& cam = rig.cameras[static_cast<std::size_t>(i)];
    cam.width = width;
    cam.height = height;
    read_intrinsics(fs, file, i, cam);
  }
  const Mat3 R = rig_yaml::read_matrix(fs, file, "R", 3, 3);
  rig_yaml::check_rotation(R, file, "R");
  const Vec3 T = rig_yaml::read_matrix(fs, file, "T", 3, 1, true);
  for (int i = 0; i < 2; ++i) {
    const Mat4 X = rig_yaml::read_matrix(fs, file, kKeyX[i], 4, 4);
    rig.cameras[static_cast<std::size_t>(i)].X_WC = pose_from_matrix(X, file, kKeyX[i]);
  }
  // R, T are redundant with the poses: a mismatch means the file was edited by hand or
  // assembled from two calibrations, and either could be the one the user meant.
  const double dR = (rig.R() - R).cwiseAbs().maxCoeff();
  if (dR > kRigConsistencyTolerance)
    throw Error(file, "R",
                "disagrees with X_WC1/X_WC2 (max element difference " + num(dR) + ", tolerance " +
                    num(kRigConsistencyTolerance) + ")");
  const double dT = (rig.T() - T).norm();
  if (dT > kRigConsistencyTolerance)
    throw Error(file, "T",
                "disagrees with X_WC1/X_WC2 by " + num(dT) + " m (tolerance " +
                    num(kRigConsistencyTolerance) + " m)");
  return rig;
}

}  // namespace

StereoRig read_rig(const std::filesystem::path& path) {
  return read_rig_text(rig_yaml::read_small_file(path, "rig file", kMaxRigFileBytes),
                       path.string());
}

StereoRig read_rig_text(const std::string& text, const std::string& source) {
  if (text.empty()) throw Error(source, "", "empty text, expected a rig");
  if (text.size() > kMaxRigFileBytes)
    throw Error(source, "",
                "a rig file is a few kB; this one has " + std::to_string(text.size()) +
                    " bytes (limit " + std::to_string(kMaxRigFileBytes) + ")");
  const std::string not_storage = "not an OpenCV FileStorage file (expected the YAML rig format)";
  const YAML::Node root = rig_yaml::load_mapping(text, source, not_storage);
  try {
    return rig_from_yaml(root, source);
  } catch (const YAML::Exception& e) {  // the readers check types first; this is a backstop
    throw Error(source, "", not_storage + " (" + one_line(e.what()) + ")");
  }
}

}  // namespace trackgrasp::core

namespace trackgrasp::core::rig_yaml {

void check_rig(const StereoRig& rig, const std::string& file) {
  const PinholeCamera& c0 = rig.cameras[0];
  const PinholeCamera& c1 = rig.cameras[1];
  if (c0.width <= 0 || c0.height <= 0 || c0.width > kMaxImageSide || c0.height > kMaxImageSide)
    throw Error(file, "image_width",
                "the image size must be 1.." + std::to_string(kMaxImageSide) + " pixels a side");
  if (c1.width != c0.width || c1.height != c0.height)
    throw Error(file, "image_width",
                "both cameras must share one image size (as cv::stereoCalibrate assumes)");
  for (int i = 0; i < 2; ++i) {
    check_intrinsics(rig.cameras[static_cast<std::size_t>(i)], file, kKeyK[i], kKeyD[i]);
    pose_from_matrix(rig.cameras[static_cast<std::size_t>(i)].X_WC.matrix(), file, kKeyX[i]);
  }
}

}  // namespace trackgrasp::core::rig_yaml
