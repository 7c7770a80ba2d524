// Stereo calibration on chessboards RENDERED by the GL pipeline (issue 3, "on rendered
// chessboard images of a known rig, K and R, T come back close to the truth"): the default rig
// at 640x480, a 9x6 board in 15 poses seen whole by both cameras, 4x MSAA, sensor noise σ = 1
// (seeded), core::calibrate_stereo on the in-memory images. Nothing is written to disk.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "render_test_support.hpp"
#include "trackgrasp/core/stereo_calibration.hpp"
#include "trackgrasp/render/calibration_views.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/renderer.hpp"

namespace trackgrasp::render {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kViews = 15;
constexpr std::uint32_t kPoseSeed = 2024;
constexpr std::uint64_t kSensorSeed = 7;
constexpr double kSquareM = 0.06;  // the 12x9-square board (margin included) is 0.72 x 0.54 m

double rotation_angle_deg(const core::Mat3& A, const core::Mat3& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI;
}

RenderParams calibration_params(std::uint64_t seed) {
  RenderParams p;
  p.width = kWidth;
  p.height = kHeight;
  p.msaa_samples = 4;
  p.sensor.noise_sigma_grey = 1.0;
  p.sensor.gain_flicker = 0.0;
  p.sensor.seed = seed;
  return p;
}

struct RenderedViews {
  core::StereoRig truth;
  std::vector<Chessboard> boards;
  std::vector<core::Plane<std::uint8_t>> left, right;
};

RenderedViews render_views(int count) {
  RenderedViews v;
  const world::WorldParams world = world::default_world_params();
  v.truth = default_rig(world, kWidth, kHeight);
  CalibrationBoardSpec spec;
  spec.count = count;
  spec.square_m = kSquareM;
  spec.seed = kPoseSeed;
  v.boards = calibration_boards(v.truth, world.track.centre_W, spec);
  RenderedBoards r = render_boards(world, v.truth, calibration_params(kSensorSeed), v.boards);
  v.left = std::move(r.left);
  v.right = std::move(r.right);
  return v;
}

TEST(RenderedCalibration, RenderedCornersLieWithinAFewHundredthsOfAPixelOfTheProjection) {
  const RenderedViews v = render_views(6);
  ASSERT_EQ(v.boards.size(), 6u);
  const core::ChessboardSpec spec{9, 6, kSquareM};
  const auto pts_B = core::chessboard_points_B(spec);
  double worst = 0, sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < v.boards.size(); ++k)
    for (std::size_t c = 0; c < 2; ++c) {
      const auto& img = c == 0 ? v.left[k] : v.right[k];
      const auto corners = core::find_chessboard_corners(img.cview(), spec);
      ASSERT_TRUE(corners.has_value()) << "view " << k << " camera " << c;
      ASSERT_EQ(corners->size(), pts_B.size());
      for (std::size_t i = 0; i < pts_B.size(); ++i) {
        core::Vec2 uv;
        ASSERT_TRUE(v.truth.cameras[c].project(v.boards[k].X_WB * pts_B[i], uv));
        const double e = ((*corners)[i] - uv).norm();
        worst = std::max(worst, e);
        sum += e;
        ++n;
      }
    }
  std::printf("rendered corners (640x480, 4x MSAA, sigma 1): mean error %.4f px, worst %.4f px\n",
              sum / n, worst);
  // 0.040 mean / 0.103 worst when written (the bilinear texture's ramps; 4x MSAA geometry
  // squares gave 0.08 / 0.28). Whole squares off would mean a wrong corner order or a mirror.
  EXPECT_LT(sum / n, 0.06);
  EXPECT_LT(worst, 0.15);
}

TEST(RenderedCalibration, RecoversTheDefaultRigFocalLengthsWithinHalfAPercentBaselineWithinOne) {
  const RenderedViews v = render_views(kViews);
  ASSERT_EQ(static_cast<int>(v.boards.size()), kViews);
  std::vector<core::ImagePair> pairs;
  for (std::size_t k = 0; k < v.boards.size(); ++k)
    pairs.push_back({v.left[k].cview(), v.right[k].cview(), "left" + std::to_string(k),
                     "right" + std::to_string(k)});
  core::StereoCalibrationOptions opt;
  opt.board = {9, 6, kSquareM};
  opt.X_WC0 = v.truth.cameras[0].X_WC;
  const core::StereoCalibration r = core::calibrate_stereo(pairs, opt);
  EXPECT_EQ(r.pairs_used(), kViews);
  for (const core::PairOutcome& p : r.pairs) EXPECT_TRUE(p.used) << p.left << ": " << p.reason;

  double worst_f = 0, worst_c = 0;
  for (std::size_t c = 0; c < 2; ++c) {
    const core::PinholeCamera& t = v.truth.cameras[c];
    const core::PinholeCamera& e = r.rig.cameras[c];
    const double dfx = std::abs(e.fx / t.fx - 1), dfy = std::abs(e.fy / t.fy - 1);
    const double dcx = std::abs(e.cx - t.cx), dcy = std::abs(e.cy - t.cy);
    worst_f = std::max({worst_f, dfx, dfy});
    worst_c = std::max({worst_c, dcx, dcy});
    std::printf(
        "camera %zu: fx %.2f fy %.2f (truth %.2f, %+.3f%% %+.3f%%), cx %.2f cy %.2f (truth %.2f "
        "%.2f), D %.4f %.4f %.5f %.5f %.4f\n",
        c, e.fx, e.fy, t.fx, 100 * (e.fx / t.fx - 1), 100 * (e.fy / t.fy - 1), e.cx, e.cy, t.cx,
        t.cy, e.dist[0], e.dist[1], e.dist[2], e.dist[3], e.dist[4]);
    EXPECT_LT(dfx, 0.005) << "camera " << c << " fx " << e.fx << " truth " << t.fx;
    EXPECT_LT(dfy, 0.005) << "camera " << c << " fy " << e.fy << " truth " << t.fy;
    // 3 px = 0.5% of the image width: the principal point is the worst-determined intrinsic.
    EXPECT_NEAR(e.cx, t.cx, 3.0) << "camera " << c;
    EXPECT_NEAR(e.cy, t.cy, 3.0) << "camera " << c;
  }
  const double dbase = std::abs(r.rig.baseline_m() / v.truth.baseline_m() - 1);
  const double dR = rotation_angle_deg(r.rig.R(), v.truth.R());
  const double dT_dir =
      std::acos(std::clamp(r.rig.T().normalized().dot(v.truth.T().normalized()), -1.0, 1.0)) *
      180.0 / M_PI;
  std::printf(
      "rendered calibration (default rig 640x480, %d views, 4x MSAA, sigma 1): RMS %.3f/%.3f px, "
      "stereo %.3f px; worst focal error %.3f%%, worst principal point error %.2f px, baseline "
      "%.4f m (truth %.4f, %.3f%%), R %.4f deg, T direction %.4f deg\n",
      kViews, r.rms_px[0], r.rms_px[1], r.stereo_rms_px, 100 * worst_f, worst_c, r.rig.baseline_m(),
      v.truth.baseline_m(), 100 * dbase, dR, dT_dir);
  // When written: fx, fy within 0.05%, cx, cy within 0.6 px, baseline 0.004%, R 0.05°,
  // T direction 0.02°, stereo RMS 0.04 px; the bounds are the (fx, |T|) and margins.
  EXPECT_LT(r.stereo_rms_px, 0.5);
  EXPECT_LT(dbase, 0.01);
  EXPECT_LT(dR, 0.2);
  EXPECT_LT(dT_dir, 0.5);
}

}  // namespace
}  // namespace trackgrasp::render
