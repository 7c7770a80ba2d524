// The host's own stereo calibration from rendered chessboards (host_calibration.hpp).
#include "trackgrasp/sim/host_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <string>
#include <utility>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/stereo_calibration.hpp"
#include "trackgrasp/render/calibration_views.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::sim {
namespace {

constexpr const char* kSource = "sim.host_calibration";

core::Vec3 track_middle_W(const world::Track& track) {
  core::Vec3 sum = core::Vec3::Zero();
  int n = 0;
  for (double s = 0.0; s < track.length_m(); s += 0.01, ++n) sum += track.at(s).p_W;
  return sum / std::max(n, 1);
}

// The reference board flat on the table, its pattern up: x_B = x_W, y_B = −y_W, z_B = −z_W.
render::Chessboard reference_board(const world::WorldParams& world, const core::Vec3& middle_W,
                                   const HostCalibrationParams& p) {
  render::Chessboard b;
  b.inner_cols = p.inner_cols;
  b.inner_rows = p.inner_rows;
  b.square_m = p.reference_square_m;
  const core::Mat3 R = core::Vec3(1.0, -1.0, -1.0).asDiagonal();
  const core::Vec3 half((p.inner_cols - 1) * b.square_m / 2, -(p.inner_rows - 1) * b.square_m / 2,
                        0.0);
  // Centred on the track's middle, moved inside the table's edges where it would overhang.
  const double ex = 0.5 * (p.inner_cols + 3) * b.square_m,
               ey = 0.5 * (p.inner_rows + 3) * b.square_m;
  const core::Vec3& tc = world.table.centre_W;
  core::Vec3 centre = middle_W;
  centre.x() = std::clamp(
      centre.x(), tc.x() - 0.5 * world.table.size_x_m + ex,
      std::max(tc.x() - 0.5 * world.table.size_x_m + ex, tc.x() + 0.5 * world.table.size_x_m - ex));
  centre.y() = std::clamp(
      centre.y(), tc.y() - 0.5 * world.table.size_y_m + ey,
      std::max(tc.y() - 0.5 * world.table.size_y_m + ey, tc.y() + 0.5 * world.table.size_y_m - ey));
  core::Vec3 corner = centre - half;
  corner.z() = tc.z() + 0.001;  // on the table surface
  b.X_WB = core::make_pose(R, p.reference_corner_W.value_or(corner));
  return b;
}

// X_CB of the board seen in `grey` by the calibrated camera (cv::solvePnP, iterative).
core::Pose board_pose_in_camera(const core::PinholeCamera& cam,
                                core::ConstImageView<std::uint8_t> grey,
                                const core::ChessboardSpec& spec) {
  const auto corners = core::find_chessboard_corners(grey, spec);
  if (!corners)
    throw core::Error(kSource, "reference_corner_W",
                      "camera 0 does not see the whole reference board on the table");
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const core::Vec3& p : core::chessboard_points_B(spec)) obj.emplace_back(p.x(), p.y(), p.z());
  for (const core::Vec2& uv : *corners) img.emplace_back(uv.x(), uv.y());
  const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::Mat D(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) D.at<double>(i) = cam.dist[static_cast<std::size_t>(i)];
  cv::Mat rvec, tvec, R;
  cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  cv::Rodrigues(rvec, R);
  core::Mat3 Rc;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rc(r, c) = R.at<double>(r, c);
  return core::make_pose(Rc,
                         core::Vec3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

RigError rig_error(const core::StereoRig& cal, const core::StereoRig& truth,
                   const world::Track& track) {
  RigError e;
  for (std::size_t c = 0; c < 2; ++c) {
    const core::Pose& a = cal.cameras[c].X_WC;
    const core::Pose& b = truth.cameras[c].X_WC;
    e.centre_mm[c] = 1e3 * (a.translation() - b.translation()).norm();
    e.rotation_deg[c] =
        Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / std::numbers::pi;
    e.focal_percent[c] = 100.0 * (cal.cameras[c].fx / truth.cameras[c].fx - 1.0);
  }
  double sum = 0.0;
  int n = 0;
  for (double s = 0.0; s < track.length_m(); s += 0.01) {
    const core::Vec3 p_W = track.at(s).p_W + core::Vec3(0.0, 0.0, 0.03);
    core::Vec2 uv0, uv1;
    if (!truth.cameras[0].project(p_W, uv0, true) || !truth.cameras[1].project(p_W, uv1, true))
      continue;
    const tracking::Triangulation t =
        tracking::triangulate(cal, uv0, uv1, tracking::TriangulationMethod::kMidpoint);
    if (!t.ok()) continue;
    const double d = 1e3 * (t.p_W - p_W).norm();
    sum += d * d;
    e.track_max_mm = std::max(e.track_max_mm, d);
    ++n;
  }
  e.track_rms_mm = n > 0 ? std::sqrt(sum / n) : 0.0;
  return e;
}

void append(std::string& key, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%a,", v);
  key += buf;
}

std::string cache_key(const world::WorldParams& world, const core::StereoRig& rig,
                      const render::RenderParams& rp, const HostCalibrationParams& p) {
  std::string key;
  for (const core::PinholeCamera& c : rig.cameras) {
    for (const double v : {double(c.width), double(c.height), c.fx, c.fy, c.cx, c.cy})
      append(key, v);
    for (const double v : c.dist) append(key, v);
    for (int i = 0; i < 16; ++i) append(key, c.X_WC.matrix()(i / 4, i % 4));
  }
  for (const double v :
       {double(rp.gl), double(rp.distort), double(rp.msaa_samples), rp.near_m, rp.far_m,
        rp.sensor.noise_sigma_grey, rp.sensor.gain_flicker, double(rp.sensor.seed), double(p.views),
        double(p.inner_cols), double(p.inner_rows), p.square_m, p.reference_square_m,
        double(p.seed), world.table.size_x_m, world.table.size_y_m})
    append(key, v);
  for (const core::Vec3& v : {world.table.centre_W, track_middle_W(world::Track(world.track)),
                              p.reference_corner_W.value_or(core::Vec3::Constant(-1e300))})
    for (int i = 0; i < 3; ++i) append(key, v[i]);
  return key;
}

}  // namespace

HostCalibration calibrate_host_rig_cached(const world::WorldParams& world,
                                          const core::StereoRig& true_rig,
                                          const render::RenderParams& params,
                                          const HostCalibrationParams& calibration) {
  static std::mutex mutex;
  static std::map<std::string, HostCalibration> cache;
  const std::string key = cache_key(world, true_rig, params, calibration);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) return it->second;
  }
  HostCalibration c = calibrate_host_rig(world, true_rig, params, calibration);
  const std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, std::move(c)).first->second;
}

void HostCalibrationParams::validate() const {
  if (views < 3 || views > 200)
    throw core::Error(kSource, "views", "expected an integer in 3..200");
  if (inner_cols < 2 || inner_rows < 2 || inner_cols > 40 || inner_rows > 40)
    throw core::Error(kSource, "board", "expected 2..40 inner corners a side");
  if (!(square_m > 0.0 && square_m <= 1.0))
    throw core::Error(kSource, "square_m", "expected a side in (0, 1] m");
  if (!(reference_square_m > 0.0 && reference_square_m <= 1.0))
    throw core::Error(kSource, "reference_square_m", "expected a side in (0, 1] m");
  if (reference_corner_W && !reference_corner_W->allFinite())
    throw core::Error(kSource, "reference_corner_W", "expected a finite point");
}

HostCalibration calibrate_host_rig(const world::WorldParams& world, const core::StereoRig& true_rig,
                                   const render::RenderParams& params,
                                   const HostCalibrationParams& p) {
  p.validate();
  const world::Track track(world.track);
  const core::Vec3 middle_W = track_middle_W(track);
  render::CalibrationBoardSpec spec;
  spec.count = p.views;
  spec.inner_cols = p.inner_cols;
  spec.inner_rows = p.inner_rows;
  spec.square_m = p.square_m;
  spec.seed = p.seed;
  std::vector<render::Chessboard> boards = render::calibration_boards(true_rig, middle_W, spec);
  boards.push_back(reference_board(world, middle_W, p));
  const render::RenderedBoards views = render::render_boards(world, true_rig, params, boards);

  std::vector<core::ImagePair> pairs;  // the boards in the air (the reference is smaller)
  for (std::size_t k = 0; k + 1 < boards.size(); ++k)
    pairs.push_back({views.left[k].cview(), views.right[k].cview(), "board " + std::to_string(k),
                     "board " + std::to_string(k)});
  core::StereoCalibrationOptions opt;
  opt.board = {p.inner_cols, p.inner_rows, p.square_m};
  core::StereoCalibration cal;
  try {
    cal = core::calibrate_stereo(pairs, opt);  // camera 0 at the origin for now
  } catch (const core::Error& e) {
    throw core::Error(kSource, "views", std::string("the rendered boards: ") + e.what());
  }
  // Anchor to W: camera 0's pose from the reference board on the table, camera 1 with it.
  const core::Pose X_C0B = board_pose_in_camera(cal.rig.cameras[0], views.left.back().cview(),
                                                {p.inner_cols, p.inner_rows, p.reference_square_m});
  const core::Pose X_WC0 = boards.back().X_WB * X_C0B.inverse();
  const core::Pose X_C0C1 = cal.rig.cameras[0].X_WC.inverse() * cal.rig.cameras[1].X_WC;
  HostCalibration out;
  out.rig = cal.rig;
  out.rig.cameras[0].X_WC = X_WC0;
  out.rig.cameras[1].X_WC = X_WC0 * X_C0C1;
  out.views_used = cal.pairs_used();
  out.rms_px = cal.rms_px;
  out.stereo_rms_px = cal.stereo_rms_px;
  out.error = rig_error(out.rig, true_rig, track);
  return out;
}

}  // namespace trackgrasp::sim
