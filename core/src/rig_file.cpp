// Rig files: OpenCV FileStorage YAML (camera.hpp gives the keys and the tolerances).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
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
// With yaml-cpp, not cv::FileStorage: OpenCV 4.6's YAML parser never returns on some malformed
// text (fuzz/regressions/fuzz_rig/opencv_parser_hangs*.yml), lets std::length_error out of
// other text, and `node >> mat` allocates rows x cols from the header before looking at the
// data (a fuzzed "rows: ;" asked for 48 GB). The format is OpenCV's: a mapping of scalars and
// `!!opencv-matrix` mappings {rows, cols, dt, data}, after a "%YAML:1.0" line that yaml-cpp
// takes for an unknown directive and skips.

YAML::Node require_key(const YAML::Node& root, const std::string& file, const char* key) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) throw Error(file, key, "missing (a rig file needs it)");
  return n;
}

bool parse_whole(const std::string& text, long long& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

bool parse_number(std::string text, double& out) {
  if (!text.empty() && text.front() == '+') text.erase(0, 1);
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

/// An image side in pixels, 1..kMaxImageSide (a size anything downstream allocates from).
int read_image_side(const YAML::Node& root, const std::string& file, const char* key) {
  const YAML::Node n = require_key(root, file, key);
  long long v = 0;
  if (!n.IsScalar() || !parse_whole(n.Scalar(), v) || v <= 0 || v > kMaxImageSide)
    throw Error(file, key,
                "expected a whole number of pixels in 1.." + std::to_string(kMaxImageSide));
  return static_cast<int>(v);
}

/// A rows x cols matrix of doubles (or floats) under `key`; `either_orientation` also accepts
/// the transpose (vectors written as a row or a column). The header is checked before the
/// data is read, and nothing is allocated from it.
Eigen::MatrixXd read_matrix(const YAML::Node& root, const std::string& file, const char* key,
                            int rows, int cols, bool either_orientation = false) {
  const YAML::Node n = require_key(root, file, key);
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  const std::string expected = "expected a " + shape + " opencv-matrix of doubles";
  if (!n.IsMap()) throw Error(file, key, expected);
  const YAML::Node n_rows = n["rows"], n_cols = n["cols"], n_dt = n["dt"], n_data = n["data"];
  long long file_rows = 0, file_cols = 0;
  if (!n_rows.IsScalar() || !n_cols.IsScalar() || !n_dt.IsScalar() || !n_data.IsSequence() ||
      !parse_whole(n_rows.Scalar(), file_rows) || !parse_whole(n_cols.Scalar(), file_cols))
    throw Error(file, key, expected + " (rows, cols: whole numbers; dt; data: a list)");
  const bool straight = file_rows == rows && file_cols == cols;
  const bool transposed = either_orientation && file_rows == cols && file_cols == rows;
  if (!straight && !transposed)
    throw Error(
        file, key,
        expected + ", found " + std::to_string(file_rows) + "x" + std::to_string(file_cols));
  const std::string dt = n_dt.Scalar();
  if (dt != "d" && dt != "f")
    throw Error(file, key, expected + " (dt: d), found dt: " + one_line(dt.substr(0, 16)));
  const std::size_t count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (n_data.size() != count)
    throw Error(file, key, expected + ", data has " + std::to_string(n_data.size()) + " elements");
  Eigen::MatrixXd out(rows, cols);
  for (std::size_t k = 0; k < count; ++k) {
    // Row-major in the file's own shape.
    const int fr = static_cast<int>(k / static_cast<std::size_t>(file_cols));
    const int fc = static_cast<int>(k % static_cast<std::size_t>(file_cols));
    const int r = straight ? fr : fc;
    const int c = straight ? fc : fr;
    const YAML::Node e = n_data[k];
    double v = 0.0;
    if (!e.IsScalar() || !parse_number(e.Scalar(), v) || !std::isfinite(v))
      throw Error(file, key,
                  "every element must be a finite number (element " + std::to_string(r) + "," +
                      std::to_string(c) + " is not)");
    // dt: f holds floats: read as OpenCV does (the decimal text rounded to float).
    out(r, c) = dt == "f" ? static_cast<double>(static_cast<float>(v)) : v;
    if (!std::isfinite(out(r, c)))
      throw Error(file, key,
                  "every element must be finite (element " + std::to_string(r) + "," +
                      std::to_string(c) + " is not)");
  }
  return out;
}

void read_intrinsics(const YAML::Node& fs, const std::string& file, int i, PinholeCamera& cam) {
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

/// Every key of a parsed rig file (read_rig and read_rig_text share it).
StereoRig rig_from_yaml(const YAML::Node& fs, const std::string& file) {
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
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source, "",
                not_storage + ": not YAML at line " + std::to_string(e.mark.line + 1) +
                    ", column " + std::to_string(e.mark.column + 1) + " (" + e.msg + ")");
  }
  if (!root.IsMap()) throw Error(source, "", not_storage + " (not a mapping of keys)");
  try {
    return rig_from_yaml(root, source);
  } catch (const YAML::Exception& e) {  // the readers check types first; this is a backstop
    throw Error(source, "", not_storage + " (" + one_line(e.what()) + ")");
  }
}

}  // namespace trackgrasp::core
