// Stereo calibration on chessboards RENDERED by the GL pipeline (issue 3, "on rendered
// chessboard images of a known rig, K and R, T come back close to the truth"): the default rig
// at 640x480, a 9x6 board in 15 poses seen whole by both cameras, 4x MSAA, sensor noise σ = 1
// (seeded), core::calibrate_stereo on the in-memory images. Nothing is written to disk.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "render_test_support.hpp"
#include "trackgrasp/core/stereo_calibration.hpp"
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

// Whether the whole board, its margin included, lies inside the image with a few pixels to
// spare and faces the camera at less than 60°.
bool board_in_view(const core::PinholeCamera& cam, const Chessboard& b) {
  const double s = b.square_m;
  const double x0 = -2 * s, x1 = (b.inner_cols + 1) * s, y0 = -2 * s, y1 = (b.inner_rows + 1) * s;
  const std::array<core::Vec3, 4> outline = {core::Vec3(x0, y0, 0), core::Vec3(x1, y0, 0),
                                             core::Vec3(x1, y1, 0), core::Vec3(x0, y1, 0)};
  for (const core::Vec3& p_B : outline) {
    core::Vec2 uv;
    if (!cam.project(b.X_WB * p_B, uv)) return false;
    if (uv.x() < 4 || uv.y() < 4 || uv.x() > cam.width - 5 || uv.y() > cam.height - 5) return false;
  }
  const core::Vec3 centre_W =
      b.X_WB * core::Vec3((b.inner_cols - 1) * s / 2, (b.inner_rows - 1) * s / 2, 0);
  const core::Vec3 to_board = (centre_W - cam.X_WC.translation()).normalized();
  return to_board.dot(b.X_WB.linear().col(2)) > std::cos(60.0 * M_PI / 180.0);
}

// `count` board poses around the track centre (where both cameras look): offsets of ±0.18 m
// across, ±0.1 m up/down and ±0.25 m in depth, tilted up to ±0.6 rad about both in-plane axes,
// rolled anywhere on the circle; kept when both cameras see the whole board.
std::vector<Chessboard> board_poses(const core::StereoRig& rig, const core::Vec3& target_W,
                                    int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const core::Vec3 mid =
      0.5 * (rig.cameras[0].X_WC.translation() + rig.cameras[1].X_WC.translation());
  const core::Mat3 R_view = core::look_at(mid, target_W).linear();  // x right, y down, z away
  std::vector<Chessboard> boards;
  for (int tries = 0; static_cast<int>(boards.size()) < count && tries < 20000; ++tries) {
    Chessboard b;
    b.inner_cols = 9;
    b.inner_rows = 6;
    b.square_m = kSquareM;
    const core::Vec3 centre_W =
        target_W + R_view * core::Vec3(0.18 * u(rng), 0.10 * u(rng), 0.25 * u(rng));
    const core::Mat3 R0 = core::look_at(mid, centre_W).linear();
    const core::Mat3 R = R0 *
                         Eigen::AngleAxisd(0.6 * u(rng), core::Vec3::UnitX()).toRotationMatrix() *
                         Eigen::AngleAxisd(0.6 * u(rng), core::Vec3::UnitY()).toRotationMatrix() *
                         Eigen::AngleAxisd(M_PI * u(rng), core::Vec3::UnitZ()).toRotationMatrix();
    const core::Vec3 centre_B((b.inner_cols - 1) * b.square_m / 2,
                              (b.inner_rows - 1) * b.square_m / 2, 0);
    b.X_WB = core::make_pose(R, centre_W - R * centre_B);
    if (board_in_view(rig.cameras[0], b) && board_in_view(rig.cameras[1], b)) boards.push_back(b);
  }
  return boards;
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
  v.boards = board_poses(v.truth, world.track.centre_W, count, kPoseSeed);
  Renderer renderer(world, v.truth, calibration_params(kSensorSeed));
  renderer.set_layers(SceneLayers::chessboard_only());
  const world::WorldState state = testing::state_at(world, 0);
  for (std::size_t k = 0; k < v.boards.size(); ++k) {
    renderer.set_chessboard(v.boards[k]);
    v.left.emplace_back(kWidth, kHeight);
    v.right.emplace_back(kWidth, kHeight);
    renderer.render_stereo(state, static_cast<std::int64_t>(k), v.left.back().view(),
                           v.right.back().view());
  }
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
