// Stereo calibration from chessboards (the algorithm is in stereo_calibration.hpp).
#include "trackgrasp/core/stereo_calibration.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

constexpr const char* kSource = "stereo calibration";

cv::Mat as_mat(ConstImageView<std::uint8_t> v) {
  // OpenCV only reads through this header; the const_cast never leads to a write.
  return cv::Mat(v.height, v.width, CV_8UC1, const_cast<std::uint8_t*>(v.data),
                 static_cast<std::size_t>(v.stride_bytes));
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::string board_text(const ChessboardSpec& b) {
  return std::to_string(b.cols) + "x" + std::to_string(b.rows);
}

void check_board(const ChessboardSpec& b) {
  if (b.cols < 3 || b.rows < 3)
    throw Error(kSource, "board", board_text(b) + ": expected at least 3x3 inner corners");
  if (!(std::isfinite(b.square_m) && b.square_m > 0.0))
    throw Error(kSource, "square", "expected a positive square side in metres");
}

// Mean grey level in a 3x3 neighbourhood of p (clamped to the image).
double grey_at(const cv::Mat& img, const cv::Point2f& p) {
  const int x0 = std::clamp(static_cast<int>(std::lround(p.x)), 1, img.cols - 2);
  const int y0 = std::clamp(static_cast<int>(std::lround(p.y)), 1, img.rows - 2);
  double sum = 0;
  for (int y = y0 - 1; y <= y0 + 1; ++y)
    for (int x = x0 - 1; x <= x0 + 1; ++x) sum += img.at<std::uint8_t>(y, x);
  return sum / 9.0;
}

// Step 2 of the header: a unique labelling of the grid (for cols + rows odd).
void normalise_order(const cv::Mat& img, int cols, int rows, std::vector<cv::Point2f>& c) {
  const auto at = [&](int i, int j) -> cv::Point2f& {
    return c[static_cast<std::size_t>(i * cols + j)];
  };
  // Handedness: the row direction turned towards the column direction must be clockwise on
  // screen (positive cross product with v down), as the image's own u and v axes are.
  const cv::Point2f ex = at(0, cols - 1) - at(0, 0);
  const cv::Point2f ey = at(rows - 1, 0) - at(0, 0);
  if (ex.x * ey.y - ex.y * ey.x < 0) {
    for (int i = 0; i < rows; ++i)
      std::reverse(c.begin() + i * cols, c.begin() + (i + 1) * cols);  // mirror every row
  }
  // Colour: the square between corners (0,0),(0,1),(1,0),(1,1) is the dark one. Its
  // neighbour along the row is the opposite colour whatever the lighting.
  const cv::Point2f first = (at(0, 0) + at(0, 1) + at(1, 0) + at(1, 1)) * 0.25f;
  const cv::Point2f next = (at(0, 1) + at(0, 2) + at(1, 1) + at(1, 2)) * 0.25f;
  if (grey_at(img, first) > grey_at(img, next)) std::reverse(c.begin(), c.end());  // 180°
}

std::vector<cv::Point3f> board_points_cv(const ChessboardSpec& b) {
  std::vector<cv::Point3f> out;
  for (const Vec3& p : chessboard_points_B(b))
    out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z()));
  return out;
}

std::optional<std::vector<cv::Point2f>> find_corners_cv(const cv::Mat& img,
                                                        const ChessboardSpec& b) {
  const cv::Size pattern(b.cols, b.rows);
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  std::vector<cv::Point2f> corners;
  bool found = cv::findChessboardCorners(img, pattern, corners, flags);
  if (!found) {
    // As the OpenCV sample does: small or distant boards are often found at twice the size.
    cv::Mat big;
    cv::resize(img, big, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
    found = cv::findChessboardCorners(big, pattern, corners, flags);
    // Pixel centres: cv::resize maps big pixel centre X to (X + 0.5) / 2 − 0.5 in img.
    if (found)
      for (auto& p : corners) p = p * 0.5f - cv::Point2f(0.25f, 0.25f);
  }
  if (!found || corners.size() != static_cast<std::size_t>(b.cols * b.rows)) return std::nullopt;

  float spacing = std::numeric_limits<float>::max();
  for (int i = 0; i < b.rows; ++i)
    for (int j = 0; j < b.cols; ++j) {
      const cv::Point2f& p = corners[static_cast<std::size_t>(i * b.cols + j)];
      if (j + 1 < b.cols)
        spacing = std::min(
            spacing, static_cast<float>(
                         cv::norm(p - corners[static_cast<std::size_t>(i * b.cols + j + 1)])));
      if (i + 1 < b.rows)
        spacing = std::min(
            spacing, static_cast<float>(
                         cv::norm(p - corners[static_cast<std::size_t>((i + 1) * b.cols + j)])));
    }
  const int half = std::clamp(static_cast<int>(0.4f * spacing), 2, 11);
  cv::cornerSubPix(img, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-3));
  normalise_order(img, b.cols, b.rows, corners);
  return corners;
}

Mat3 to_eigen3(const cv::Mat& m) {
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

PinholeCamera camera_from(const cv::Mat& K, const cv::Mat& D, const cv::Size& size) {
  PinholeCamera cam;
  cam.width = size.width;
  cam.height = size.height;
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  const cv::Mat d = D.reshape(1, 1);
  for (int k = 0; k < 5; ++k)
    cam.dist[static_cast<std::size_t>(k)] = k < d.cols ? d.at<double>(0, k) : 0.0;
  return cam;
}

}  // namespace

int StereoCalibration::pairs_used() const {
  return static_cast<int>(
      std::count_if(pairs.begin(), pairs.end(), [](const PairOutcome& p) { return p.used; }));
}

std::vector<Vec3> chessboard_points_B(const ChessboardSpec& board) {
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(board.cols * board.rows));
  for (int i = 0; i < board.rows; ++i)
    for (int j = 0; j < board.cols; ++j)
      out.emplace_back(j * board.square_m, i * board.square_m, 0.0);
  return out;
}

std::optional<std::vector<Vec2>> find_chessboard_corners(ConstImageView<std::uint8_t> grey,
                                                         const ChessboardSpec& board) {
  check_board(board);
  if (grey.empty()) return std::nullopt;
  const auto corners = find_corners_cv(as_mat(grey), board);
  if (!corners) return std::nullopt;
  std::vector<Vec2> out;
  out.reserve(corners->size());
  for (const auto& p : *corners) out.emplace_back(p.x, p.y);
  return out;
}

StereoCalibration calibrate_stereo(const std::vector<ImagePair>& pairs,
                                   const StereoCalibrationOptions& options) {
  const ChessboardSpec& b = options.board;
  check_board(b);
  if (pairs.empty()) throw Error(kSource, "pairs", "no image pairs given");
  const cv::Size size(pairs.front().left.width, pairs.front().left.height);
  const auto check_view = [&](ConstImageView<std::uint8_t> view, const std::string& name) {
    if (view.empty()) throw Error(name, "", "empty image");
    if (view.width != size.width || view.height != size.height)
      throw Error(name, "",
                  "is " + std::to_string(view.width) + "x" + std::to_string(view.height) + " but " +
                      pairs.front().left_name + " is " + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + " (one image size for both cameras)");
  };
  for (const ImagePair& p : pairs) {
    check_view(p.left, p.left_name);
    check_view(p.right, p.right_name);
  }

  StereoCalibration result;
  std::vector<std::vector<cv::Point2f>> image_points[2];
  std::vector<std::size_t> used_index;
  std::string rejected;  // the first few, for the error message
  int rejected_count = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const ImagePair& p = pairs[k];
    PairOutcome outcome{p.left_name, p.right_name, false, "", {0, 0}};
    const auto left = find_corners_cv(as_mat(p.left), b);
    const auto right = left ? find_corners_cv(as_mat(p.right), b) : std::nullopt;
    if (left && right) {
      outcome.used = true;
      image_points[0].push_back(*left);
      image_points[1].push_back(*right);
      used_index.push_back(k);
    } else {
      const std::string& culprit = left ? p.right_name : p.left_name;
      outcome.reason = "no " + board_text(b) + " board found in " + culprit;
      if (rejected_count < 3) rejected += (rejected.empty() ? "" : ", ") + culprit;
      ++rejected_count;
    }
    result.pairs.push_back(std::move(outcome));
  }
  const int used = static_cast<int>(used_index.size());
  if (used < std::max(options.min_pairs, 1))
    throw Error(kSource, "pairs",
                "only " + std::to_string(used) + " of " + std::to_string(pairs.size()) +
                    " pairs show the whole " + board_text(b) + " board in both images (need " +
                    std::to_string(options.min_pairs) + "); no board in " + rejected +
                    (rejected_count > 3 ? ", ..." : ""));

  const std::vector<std::vector<cv::Point3f>> object_points(static_cast<std::size_t>(used),
                                                            board_points_cv(b));
  cv::Mat K[2], D[2];
  try {
    for (int c = 0; c < 2; ++c) {
      std::vector<cv::Mat> rvecs, tvecs;
      // Step 4: OpenCV's default model (k1 k2 p1 p2 k3), iterated to convergence.
      result.rms_px[static_cast<std::size_t>(c)] = cv::calibrateCamera(
          object_points, image_points[c], size, K[c], D[c], rvecs, tvecs, 0,
          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, DBL_EPSILON));
    }
    cv::Mat R, T, E, F, per_view;
    const cv::TermCriteria stereo_criteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100,
                                           1e-10);
    result.stereo_rms_px =
        cv::stereoCalibrate(object_points, image_points[0], image_points[1], K[0], D[0], K[1], D[1],
                            size, R, T, E, F, per_view, cv::CALIB_FIX_INTRINSIC, stereo_criteria);
    if (options.refine_intrinsics)
      result.stereo_rms_px = cv::stereoCalibrate(
          object_points, image_points[0], image_points[1], K[0], D[0], K[1], D[1], size, R, T, E, F,
          per_view, cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_USE_EXTRINSIC_GUESS, stereo_criteria);
    for (int k = 0; k < used; ++k)
      for (int c = 0; c < 2; ++c)
        result.pairs[used_index[static_cast<std::size_t>(k)]].rms_px[static_cast<std::size_t>(c)] =
            per_view.at<double>(k, c);

    PinholeCamera cam0 = camera_from(K[0], D[0], size);
    const PinholeCamera cam1 = camera_from(K[1], D[1], size);
    cam0.X_WC = options.X_WC0;
    const Vec3 t(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    result.rig = make_stereo_rig(cam0, cam1, to_eigen3(R), t);
  } catch (const cv::Exception& e) {
    throw Error(kSource, "OpenCV", one_line(e.err));
  }
  for (const PinholeCamera& cam : result.rig.cameras)
    if (!(cam.fx > 0 && cam.fy > 0 && std::isfinite(cam.fx) && std::isfinite(cam.fy)))
      throw Error(kSource, "K", "calibration diverged (non-positive focal length)");
  return result;
}

StereoCalibration calibrate_stereo_files(const std::vector<std::filesystem::path>& left,
                                         const std::vector<std::filesystem::path>& right,
                                         const StereoCalibrationOptions& options) {
  if (left.size() != right.size())
    throw Error(kSource, "pairs",
                std::to_string(left.size()) + " left images but " + std::to_string(right.size()) +
                    " right images (they are paired in order)");
  check_board(options.board);
  std::vector<Plane<std::uint8_t>> planes;
  planes.reserve(2 * left.size());
  const auto load = [&](const std::filesystem::path& file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
      throw Error(file.string(), "", "no such image file");
    cv::Mat img;
    try {
      img = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      img.release();
    }
    if (img.empty()) throw Error(file.string(), "", "cannot read as an image");
    Plane<std::uint8_t> p(img.cols, img.rows);
    for (int y = 0; y < img.rows; ++y) std::copy_n(img.ptr<std::uint8_t>(y), img.cols, p.row(y));
    planes.push_back(std::move(p));
  };
  for (std::size_t k = 0; k < left.size(); ++k) {
    load(left[k]);
    load(right[k]);
  }
  std::vector<ImagePair> pairs;
  for (std::size_t k = 0; k < left.size(); ++k)
    pairs.push_back(
        {planes[2 * k].cview(), planes[2 * k + 1].cview(), left[k].string(), right[k].string()});
  return calibrate_stereo(pairs, options);
}

}  // namespace trackgrasp::core
