// The checked readers rig_yaml.hpp declares.
//
// With yaml-cpp, not cv::FileStorage: OpenCV 4.6's YAML parser never returns on some malformed
// text (fuzz/regressions/fuzz_rig/opencv_parser_hangs*.yml), lets std::length_error out of
// other text, and `node >> mat` allocates rows x cols from the header before looking at the
// data (a fuzzed "rows: ;" asked for 48 GB). OpenCV's format is a mapping of scalars and
// `!!opencv-matrix` mappings {rows, cols, dt, data}, after a "%YAML:1.0" line that yaml-cpp
// takes for an unknown directive and skips; ROS camera_info's is the same without dt.
#include "rig_yaml.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <system_error>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core::rig_yaml {
namespace {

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

}  // namespace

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

std::string read_small_file(const std::filesystem::path& path, const std::string& what,
                            std::uintmax_t max_bytes) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(file, "", "no such " + what);
  if (std::filesystem::is_directory(path, ec))
    throw Error(file, "", "is a folder, expected a " + what);
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(file, "", "not a regular file, expected a " + what);
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(file, "", "cannot read its size: " + ec.message());
  if (size == 0) throw Error(file, "", "empty file, expected a " + what);
  if (size > max_bytes)
    throw Error(file, "",
                "a " + what + " is a few kB; this one has " + std::to_string(size) +
                    " bytes (limit " + std::to_string(max_bytes) + ")");
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size)))
    throw Error(file, "", "cannot read the file");
  return text;
}

YAML::Node load_mapping(const std::string& text, const std::string& source,
                        const std::string& not_this) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source, "",
                not_this + ": not YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                    std::to_string(e.mark.column + 1) + " (" + e.msg + ")");
  }
  if (!root.IsMap()) throw Error(source, "", not_this + " (not a mapping of keys)");
  return root;
}

YAML::Node require_key(const YAML::Node& root, const std::string& file, const char* key) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) throw Error(file, key, "missing (the file needs it)");
  return n;
}

int read_image_side(const YAML::Node& root, const std::string& file, const char* key) {
  const YAML::Node n = require_key(root, file, key);
  long long v = 0;
  if (!n.IsScalar() || !parse_whole(n.Scalar(), v) || v <= 0 || v > kMaxImageSide)
    throw Error(file, key,
                "expected a whole number of pixels in 1.." + std::to_string(kMaxImageSide));
  return static_cast<int>(v);
}

Eigen::MatrixXd read_matrix(const YAML::Node& root, const std::string& file, const char* key,
                            int rows, int cols, bool either_orientation, MatrixStyle style) {
  const YAML::Node n = require_key(root, file, key);
  const bool opencv = style == MatrixStyle::kOpenCv;
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  const std::string expected =
      "expected a " + shape + (opencv ? " opencv-matrix of doubles" : " matrix {rows, cols, data}");
  if (!n.IsMap()) throw Error(file, key, expected);
  const YAML::Node n_rows = n["rows"], n_cols = n["cols"], n_data = n["data"];
  const YAML::Node n_dt = opencv ? n["dt"] : YAML::Node(YAML::NodeType::Scalar);
  long long file_rows = 0, file_cols = 0;
  if (!n_rows.IsScalar() || !n_cols.IsScalar() || !n_dt.IsScalar() || !n_data.IsSequence() ||
      !parse_whole(n_rows.Scalar(), file_rows) || !parse_whole(n_cols.Scalar(), file_cols))
    throw Error(
        file, key,
        expected + " (rows, cols: whole numbers; " + (opencv ? "dt; " : "") + "data: a list)");
  const bool straight = file_rows == rows && file_cols == cols;
  const bool transposed = either_orientation && file_rows == cols && file_cols == rows;
  if (!straight && !transposed)
    throw Error(
        file, key,
        expected + ", found " + std::to_string(file_rows) + "x" + std::to_string(file_cols));
  const std::string dt = opencv ? n_dt.Scalar() : "d";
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

void set_intrinsics(const Mat3& K, const std::string& file, const char* key, PinholeCamera& cam) {
  // The model has no skew and K's last row is (0 0 1): anything else would be silently wrong.
  const double scale = std::max({1.0, std::abs(K(0, 0)), std::abs(K(1, 1))});
  if (std::abs(K(0, 1)) > 1e-9 * scale || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 ||
      K(2, 2) != 1.0)
    throw Error(file, key, "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  cam.fx = K(0, 0);
  cam.fy = K(1, 1);
  cam.cx = K(0, 2);
  cam.cy = K(1, 2);
}

void check_intrinsics(const PinholeCamera& cam, const std::string& file, const char* key_K,
                      const char* key_D) {
  if (!(std::isfinite(cam.fx) && cam.fx > 0.0))
    throw Error(file, key_K, "focal length fx must be positive and finite, got " + num(cam.fx));
  if (!(std::isfinite(cam.fy) && cam.fy > 0.0))
    throw Error(file, key_K, "focal length fy must be positive and finite, got " + num(cam.fy));
  if (!std::isfinite(cam.cx) || !std::isfinite(cam.cy))
    throw Error(file, key_K, "the principal point must be finite");
  for (const double d : cam.dist)
    if (!std::isfinite(d)) throw Error(file, key_D, "every coefficient must be finite");
}

void check_rotation(const Mat3& R, const std::string& file, const char* key) {
  const double ortho = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (ortho > kRotationTolerance || std::abs(R.determinant() - 1.0) > kRotationTolerance)
    throw Error(file, key,
                "expected a rotation (orthonormal, det +1, tolerance " + num(kRotationTolerance) +
                    "); ‖RᵀR − I‖ = " + num(ortho) + ", det = " + num(R.determinant()));
}

}  // namespace trackgrasp::core::rig_yaml
