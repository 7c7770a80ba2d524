// Rig files: OpenCV FileStorage YAML (camera.hpp gives the keys and the tolerances).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

// Key names: suffix 1 = camera 0, 2 = camera 1 (OpenCV's cameraMatrix1/2 numbering).
constexpr const char* kKeyK[2] = {"K1", "K2"};
constexpr const char* kKeyD[2] = {"D1", "D2"};
constexpr const char* kKeyX[2] = {"X_WC1", "X_WC2"};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// --- checks shared by read_rig and write_rig -------------------------------------------------

void check_intrinsics(const PinholeCamera& cam, const std::string& file, int i) {
  if (!(std::isfinite(cam.fx) && cam.fx > 0.0))
    throw Error(file, kKeyK[i], "focal length fx must be positive and finite, got " + num(cam.fx));
  if (!(std::isfinite(cam.fy) && cam.fy > 0.0))
    throw Error(file, kKeyK[i], "focal length fy must be positive and finite, got " + num(cam.fy));
  if (!std::isfinite(cam.cx) || !std::isfinite(cam.cy))
    throw Error(file, kKeyK[i], "the principal point must be finite");
  for (const double d : cam.dist)
    if (!std::isfinite(d)) throw Error(file, kKeyD[i], "every coefficient must be finite");
}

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
    check_intrinsics(rig.cameras[static_cast<std::size_t>(i)], file, i);
    pose_from_matrix(rig.cameras[static_cast<std::size_t>(i)].X_WC.matrix(), file, kKeyX[i]);
  }
}

// --- writing -----------------------------------------------------------------------------------

template <typename Derived>
cv::Mat to_cv(const Eigen::MatrixBase<Derived>& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

// --- reading -----------------------------------------------------------------------------------

cv::FileNode require_key(const cv::FileStorage& fs, const std::string& file, const char* key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) throw Error(file, key, "missing (a rig file needs it)");
  return n;
}

/// An image side in pixels, 1..kMaxImageSide (a size anything downstream allocates from).
int read_image_side(const cv::FileStorage& fs, const std::string& file, const char* key) {
  const cv::FileNode n = require_key(fs, file, key);
  if (!n.isInt() || static_cast<int>(n) <= 0 || static_cast<int>(n) > kMaxImageSide)
    throw Error(file, key,
                "expected a whole number of pixels in 1.." + std::to_string(kMaxImageSide));
  return static_cast<int>(n);
}

/// A rows x cols matrix of doubles (or floats) under `key`; `either_orientation` also accepts
/// the transpose (vectors written as a row or a column).
Eigen::MatrixXd read_matrix(const cv::FileStorage& fs, const std::string& file, const char* key,
                            int rows, int cols, bool either_orientation = false) {
  const cv::FileNode n = require_key(fs, file, key);
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  const std::string expected = "expected a " + shape + " opencv-matrix of doubles";
  if (!n.isMap() || n["data"].empty()) throw Error(file, key, expected);
  // The header is checked before OpenCV allocates rows x cols x channels from it: `n >> m`
  // trusts rows, cols and dt, and a fuzzed "rows: ;" once asked it for 48 GB
  // (fuzz/regressions/fuzz_rig/).
  const cv::FileNode n_rows = n["rows"], n_cols = n["cols"], n_dt = n["dt"], n_data = n["data"];
  if (!n_rows.isInt() || !n_cols.isInt() || !n_dt.isString() || !n_data.isSeq())
    throw Error(file, key, expected + " (rows, cols: whole numbers; dt; data: a list)");
  const int file_rows = static_cast<int>(n_rows);
  const int file_cols = static_cast<int>(n_cols);
  const bool straight_header = file_rows == rows && file_cols == cols;
  const bool transposed_header = either_orientation && file_rows == cols && file_cols == rows;
  if (!straight_header && !transposed_header)
    throw Error(
        file, key,
        expected + ", found " + std::to_string(file_rows) + "x" + std::to_string(file_cols));
  const std::string dt = static_cast<std::string>(n_dt);
  if (dt != "d" && dt != "f")
    throw Error(file, key, expected + " (dt: d), found dt: " + one_line(dt.substr(0, 16)));
  if (n_data.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols))
    throw Error(file, key, expected + ", data has " + std::to_string(n_data.size()) + " elements");
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception& e) {
    throw Error(file, key, expected + " (" + one_line(e.err) + ")");
  } catch (const std::exception& e) {
    throw Error(file, key, expected + " (" + one_line(e.what()) + ")");
  }
  if (m.empty() || m.channels() != 1 || m.dims != 2) throw Error(file, key, expected);
  if (m.depth() != CV_64F && m.depth() != CV_32F)
    throw Error(file, key,
                expected + " (dt: d), found dt: " + std::string(1, "ucwsifdh"[m.depth() & 7]));
  const bool straight = m.rows == rows && m.cols == cols;
  const bool transposed = either_orientation && m.rows == cols && m.cols == rows;
  if (!straight && !transposed)
    throw Error(file, key,
                expected + ", found " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
  cv::Mat d;
  m.convertTo(d, CV_64F);
  if (transposed) d = d.t();
  Eigen::MatrixXd out(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      out(r, c) = d.at<double>(r, c);
      if (!std::isfinite(out(r, c)))
        throw Error(file, key,
                    "every element must be finite (element " + std::to_string(r) + "," +
                        std::to_string(c) + " is not)");
    }
  return out;
}

void read_intrinsics(const cv::FileStorage& fs, const std::string& file, int i,
                     PinholeCamera& cam) {
  const Eigen::MatrixXd K = read_matrix(fs, file, kKeyK[i], 3, 3);
  // The model has no skew and K's last row is (0 0 1): anything else would be silently wrong.
  const double scale = std::max({1.0, std::abs(K(0, 0)), std::abs(K(1, 1))});
  if (std::abs(K(0, 1)) > 1e-9 * scale || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 ||
      K(2, 2) != 1.0)
    throw Error(file, kKeyK[i], "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  cam.fx = K(0, 0);
  cam.fy = K(1, 1);
  cam.cx = K(0, 2);
  cam.cy = K(1, 2);
  const Eigen::MatrixXd D = read_matrix(fs, file, kKeyD[i], 1, 5, true);
  for (int k = 0; k < 5; ++k) cam.dist[static_cast<std::size_t>(k)] = D(0, k);
  check_intrinsics(cam, file, i);
}

}  // namespace

void write_rig(const std::filesystem::path& path, const StereoRig& rig) {
  const std::string file = path.string();
  check_rig(rig, file);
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

/// Every key of an opened rig file (read_rig and read_rig_text share it).
StereoRig rig_from_storage(const cv::FileStorage& fs, const std::string& file) {
  const std::string not_storage = "not an OpenCV FileStorage file (expected the YAML rig format)";
  if (!fs.root().isMap()) throw Error(file, "", not_storage);

  StereoRig rig;
  const int width = read_image_side(fs, file, "image_width");
  const int height = read_image_side(fs, file, "image_height");
  for (int i = 0; i < 2; ++i) {
    PinholeCamera& cam = rig.cameras[static_cast<std::size_t>(i)];
    cam.width = width;
    cam.height = height;
    read_intrinsics(fs, file, i, cam);
  }
  const Mat3 R = read_matrix(fs, file, "R", 3, 3);
  const double ortho = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (ortho > kRotationTolerance || std::abs(R.determinant() - 1.0) > kRotationTolerance)
    throw Error(file, "R",
                "expected a rotation (orthonormal, det +1, tolerance " + num(kRotationTolerance) +
                    "); ‖RᵀR − I‖ = " + num(ortho) + ", det = " + num(R.determinant()));
  const Vec3 T = read_matrix(fs, file, "T", 3, 1, true);
  for (int i = 0; i < 2; ++i) {
    const Mat4 X = read_matrix(fs, file, kKeyX[i], 4, 4);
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
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(file, "", "no such rig file");
  if (std::filesystem::is_directory(path, ec))
    throw Error(file, "", "is a folder, expected a rig file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(file, "", "not a regular file, expected a rig file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(file, "", "cannot read its size: " + ec.message());
  if (size == 0) throw Error(file, "", "empty file, expected a rig");
  if (size > kMaxRigFileBytes)
    throw Error(file, "",
                "a rig file is a few kB; this one has " + std::to_string(size) + " bytes (limit " +
                    std::to_string(kMaxRigFileBytes) + ")");
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size)))
    throw Error(file, "", "cannot read the file");
  return read_rig_text(text, file);
}

StereoRig read_rig_text(const std::string& text, const std::string& source) {
  if (text.empty()) throw Error(source, "", "empty text, expected a rig");
  if (text.size() > kMaxRigFileBytes)
    throw Error(source, "",
                "a rig file is a few kB; this one has " + std::to_string(text.size()) +
                    " bytes (limit " + std::to_string(kMaxRigFileBytes) + ")");
  const std::string not_storage = "not an OpenCV FileStorage file (expected the YAML rig format)";
  // OpenCV 4.6's YAML parser loops forever on some malformed text (fuzz/regressions/fuzz_rig/
  // opencv_parser_hangs.yml) and lets std::length_error out of other text: only text that
  // yaml-cpp reads as a YAML mapping reaches it. Every rig OpenCV writes is such a mapping.
  try {
    if (!YAML::Load(text).IsMap()) throw Error(source, "", not_storage + " (not a YAML mapping)");
  } catch (const YAML::Exception& e) {
    throw Error(source, "",
                not_storage + ": not YAML at line " + std::to_string(e.mark.line + 1) +
                    ", column " + std::to_string(e.mark.column + 1) + " (" + e.msg + ")");
  }
  cv::FileStorage fs;
  try {
    if (!fs.open(text,
                 cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML))
      throw Error(source, "", not_storage);
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    throw Error(source, "", not_storage + ": " + one_line(e.err));
  } catch (const std::exception& e) {  // not only cv::Exception, see above
    throw Error(source, "", not_storage + ": " + one_line(e.what()));
  }
  return rig_from_storage(fs, source);
}

}  // namespace trackgrasp::core
