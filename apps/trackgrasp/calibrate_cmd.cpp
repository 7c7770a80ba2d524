// `trackgrasp calibrate`: stereo calibration from chessboard image pairs into a rig file.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/camera_info.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/glob.hpp"
#include "trackgrasp/core/stereo_calibration.hpp"

namespace trackgrasp::apps {
namespace {

struct CalibrateFlags {
  std::string left, right;
  std::string board = "9x6";
  std::string square = "0.025";
  std::string out;
  std::string world;
  bool refine_intrinsics = false;
};

bool parse_double(std::string text, double& out) {
  while (!text.empty() && text.front() == ' ') text.erase(text.begin());
  while (!text.empty() && text.back() == ' ') text.pop_back();
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size() &&
         std::isfinite(out);
}

core::ChessboardSpec parse_board(const CalibrateFlags& f) {
  core::ChessboardSpec b;
  Size s;
  try {
    s = parse_size(f.board, "--board");
  } catch (const core::Error&) {
    throw core::Error("--board", f.board, "expected inner corners COLSxROWS, e.g. 9x6");
  }
  if (s.width < 3 || s.height < 3)
    throw core::Error("--board", f.board, "expected at least 3x3 inner corners, e.g. 9x6");
  b.cols = s.width;
  b.rows = s.height;
  if (!parse_double(f.square, b.square_m) || b.square_m <= 0.0)
    throw core::Error("--square", f.square,
                      "expected a positive square side in metres, e.g. 0.025");
  return b;
}

// --world: X_WC0 as 16 comma-separated numbers, row by row.
core::Pose parse_world(const std::string& text) {
  std::vector<double> v;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    double x = 0;
    if (!parse_double(text.substr(start, comma - start), x))
      throw core::Error("--world", text.substr(start, comma - start),
                        "expected 16 comma-separated numbers (X_WC0 row by row)");
    v.push_back(x);
    start = comma + 1;
  }
  if (v.size() != 16)
    throw core::Error(
        "--world", "",
        "expected 16 comma-separated numbers (X_WC0 row by row), got " + std::to_string(v.size()));
  core::Mat4 M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  return core::pose_from_matrix(M, "--world", "");
}

void run(const CalibrateFlags& f) {
  if (f.left.empty())
    throw core::Error("--left", "", "required: a glob of left images, e.g. 'left*.jpg'");
  if (f.right.empty())
    throw core::Error("--right", "", "required: a glob of right images, e.g. 'right*.jpg'");
  if (f.out.empty())
    throw core::Error("--out", "", "required: the rig file to write, e.g. rig.yml");
  const std::filesystem::path out(f.out);
  if (std::filesystem::is_directory(out))
    throw core::Error("--out", f.out, "is a folder, expected the rig file's name");
  if (!out.parent_path().empty() && !std::filesystem::is_directory(out.parent_path()))
    throw core::Error("--out", f.out,
                      "the folder " + out.parent_path().string() + " does not exist");
  core::StereoCalibrationOptions opt;
  opt.board = parse_board(f);
  opt.refine_intrinsics = f.refine_intrinsics;
  if (!f.world.empty()) opt.X_WC0 = parse_world(f.world);

  const auto left = core::expand_glob(f.left);
  const auto right = core::expand_glob(f.right);
  if (left.empty()) throw core::Error("--left", f.left, "the glob matches no file");
  if (right.empty()) throw core::Error("--right", f.right, "the glob matches no file");
  if (left.size() != right.size())
    throw core::Error("--left/--right", "",
                      "'" + f.left + "' matches " + std::to_string(left.size()) + " files but '" +
                          f.right + "' matches " + std::to_string(right.size()) +
                          " (pairs are formed in sorted order)");

  const core::StereoCalibration r = core::calibrate_stereo_files(left, right, opt);
  core::write_rig(f.out, r.rig);
  const core::StereoFiles files = core::stereo_files_beside(f.out);
  core::write_stereo_files(files, r.rig);

  for (std::size_t k = 0; k < r.pairs.size(); ++k)
    if (!r.pairs[k].used)
      std::fprintf(stderr, "trackgrasp: warning: pair %zu (%s, %s) skipped: %s\n", k + 1,
                   r.pairs[k].left.c_str(), r.pairs[k].right.c_str(), r.pairs[k].reason.c_str());
  const auto& c0 = r.rig.cameras[0];
  std::printf("calibrate: %zu pairs of %dx%d images, %dx%d board, %g m squares\n", r.pairs.size(),
              c0.width, c0.height, opt.board.cols, opt.board.rows, opt.board.square_m);
  std::printf("  pairs used %d, rejected %d\n", r.pairs_used(),
              static_cast<int>(r.pairs.size()) - r.pairs_used());
  for (int c = 0; c < 2; ++c) {
    const auto& cam = r.rig.cameras[static_cast<std::size_t>(c)];
    std::printf("  camera %d (%s): RMS %.3f px  fx %.2f fy %.2f cx %.2f cy %.2f  k1 %.4f k2 %.4f\n",
                c, c == 0 ? "left" : "right", r.rms_px[static_cast<std::size_t>(c)], cam.fx, cam.fy,
                cam.cx, cam.cy, cam.dist[0], cam.dist[1]);
  }
  const core::Vec3 T = r.rig.T();
  std::printf("  stereo: RMS %.3f px  baseline %.4f m  T (%.4f, %.4f, %.4f) m  (%s)\n",
              r.stereo_rms_px, T.norm(), T.x(), T.y(), T.z(),
              f.refine_intrinsics ? "intrinsics refined jointly" : "intrinsics fixed");
  std::printf("  wrote %s (%s)\n", f.out.c_str(),
              f.world.empty() ? "camera 0 is the world frame" : "camera 0 at --world");
  std::printf("  wrote %s, %s (ROS camera_info), %s, %s (OpenCV stereo_calib)\n",
              files.left.string().c_str(), files.right.string().c_str(),
              files.intrinsics.string().c_str(), files.extrinsics.string().c_str());
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto f = std::make_shared<CalibrateFlags>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Stereo calibration from chessboard image pairs: corners (findChessboardCorners +\n"
      "cornerSubPix), calibrateCamera per camera, stereoCalibrate with the intrinsics fixed.\n"
      "Prints the RMS reprojection errors and writes the rig file (K1 D1 K2 D2 R T X_WC1 X_WC2)\n"
      "and beside it, named after it (rig.yml: rig.left.yaml, ...): ROS camera_info per camera\n"
      "(NAME.left.yaml, NAME.right.yaml, rectified with cv::stereoRectify, CALIB_ZERO_DISPARITY,\n"
      "alpha 0) and OpenCV's stereo_calib pair (NAME.intrinsics.yml: M1 D1 M2 D2;\n"
      "NAME.extrinsics.yml: R T R1 R2 P1 P2 Q).\n"
      "Pairs are formed from the two globs in sorted order; a pair where either image does not\n"
      "show the whole board is skipped with a warning (at least 3 pairs must remain).");
  cmd->footer(
      "Examples:\n"
      "  trackgrasp calibrate --left 'data/left*.jpg' --right 'data/right*.jpg' --board 9x6 \\\n"
      "      --square 0.025 --out rig.yml\n"
      "  trackgrasp calibrate --left 'L/*.png' --right 'R/*.png' --out rig.yml \\\n"
      "      --world 1,0,0,0.1,0,1,0,0,0,0,1,0,0,0,0,1");
  cmd->add_option("--left", f->left, "Glob of camera 0 images (quote it), e.g. 'left*.jpg'");
  cmd->add_option("--right", f->right,
                  "Glob of camera 1 images, paired with --left in sorted order");
  cmd->add_option("--board", f->board, "Inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square", f->square, "Side of one square in metres")->capture_default_str();
  cmd->add_option(
      "--out", f->out,
      "Rig file to write (OpenCV FileStorage YAML, written atomically); the camera_info\n"
      "and intrinsics/extrinsics files go beside it");
  cmd->add_option("--world", f->world,
                  "Camera 0's pose X_WC0 in the world as 16 comma-separated numbers, row by row\n"
                  "(a rigid 4x4; default: camera 0 is the world frame)");
  cmd->add_flag("--refine-intrinsics", f->refine_intrinsics,
                "After the fixed-intrinsics stereo step, refine all intrinsics and R, T jointly");
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps
