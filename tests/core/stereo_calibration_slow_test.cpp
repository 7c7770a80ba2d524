// Stereo calibration on OpenCV's 13 real chessboard pairs and on synthetic views of a known rig.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/glob.hpp"
#include "trackgrasp/core/stereo_calibration.hpp"

namespace trackgrasp::core {
namespace {

double rotation_angle_deg(const Mat3& A, const Mat3& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI;
}

// ---------------------------------------------------------------------------------------------
// The real pairs (TRACKGRASP_TEST_DATA): left01..left14.jpg, right01..right14.jpg, no 10.

TEST(StereoCalibrationReal, AllThirteenPairsAreUsedAndTheStereoRmsIsBelowOnePixel) {
  TRACKGRASP_REQUIRE_DATA_FILE(left01, "left01.jpg");
  const auto left = expand_glob((left01_dir.value() / "left*.jpg").string());
  const auto right = expand_glob((left01_dir.value() / "right*.jpg").string());
  ASSERT_EQ(left.size(), 13u);
  ASSERT_EQ(right.size(), 13u);
  StereoCalibrationOptions opt;
  opt.board = {9, 6, 0.025};
  const StereoCalibration r = calibrate_stereo_files(left, right, opt);
  EXPECT_EQ(r.pairs_used(), 13);
  // The issue's bound; OpenCV's stereo_calib sample gets well under 1 px on these pairs.
  EXPECT_LT(r.stereo_rms_px, 1.0);
  EXPECT_LT(r.rms_px[0], 1.0);
  EXPECT_LT(r.rms_px[1], 1.0);
  std::printf("real pairs: RMS left %.3f px, right %.3f px, stereo %.3f px, |T| %.4f m\n",
              r.rms_px[0], r.rms_px[1], r.stereo_rms_px, r.rig.baseline_m());
  for (const PairOutcome& p : r.pairs) {
    EXPECT_TRUE(p.used) << p.left << ": " << p.reason;
    EXPECT_LT(std::max(p.rms_px[0], p.rms_px[1]), 1.0) << p.left;
  }
  // Plausibility of the geometry: a side-by-side rig, camera 1 to the right of camera 0
  // (camera 0's centre is at −x in camera 1's frame), nearly parallel, similar lenses.
  const Vec3 T = r.rig.T();
  EXPECT_LT(T.x(), 0.0);
  EXPECT_GT(std::abs(T.x()), 10 * std::max(std::abs(T.y()), std::abs(T.z())));
  EXPECT_LT(rotation_angle_deg(r.rig.R(), Mat3::Identity()), 2.0);
  // 3.33 squares when this test was written (fixed intrinsics); 3% keeps it a regression check.
  EXPECT_NEAR(r.rig.baseline_m() / opt.board.square_m, 3.33, 0.1);
  EXPECT_NEAR(r.rig.cameras[0].fx / r.rig.cameras[1].fx, 1.0, 0.05);
  // Camera 0 is the world frame by default.
  EXPECT_TRUE(r.rig.cameras[0].X_WC.isApprox(Pose::Identity()));
}

// Blank images are a board-less view of the right size.
Plane<std::uint8_t> blank(int w, int h, std::uint8_t value) {
  Plane<std::uint8_t> p(w, h);
  for (int y = 0; y < h; ++y) std::fill_n(p.row(y), w, value);
  return p;
}

Plane<std::uint8_t> load_grey(const std::filesystem::path& f) {
  const cv::Mat m = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
  Plane<std::uint8_t> p(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), m.cols, p.row(y));
  return p;
}

TEST(StereoCalibrationReal, APairWithoutABoardIsSkippedAndNamed) {
  TRACKGRASP_REQUIRE_DATA_FILE(left01, "left01.jpg");
  std::vector<Plane<std::uint8_t>> planes;
  const auto left = expand_glob((left01_dir.value() / "left0*.jpg").string());  // 01..09
  const auto right = expand_glob((left01_dir.value() / "right0*.jpg").string());
  ASSERT_EQ(left.size(), 9u);
  for (std::size_t k = 0; k < left.size(); ++k) {
    planes.push_back(load_grey(left[k]));
    planes.push_back(k == 4 ? blank(640, 480, 128) : load_grey(right[k]));
  }
  std::vector<ImagePair> pairs;
  for (std::size_t k = 0; k < left.size(); ++k)
    pairs.push_back({planes[2 * k].cview(), planes[2 * k + 1].cview(), left[k].string(),
                     k == 4 ? "blank.png" : right[k].string()});
  const StereoCalibration r = calibrate_stereo(pairs, {});
  EXPECT_EQ(r.pairs_used(), 8);
  EXPECT_FALSE(r.pairs[4].used);
  EXPECT_NE(r.pairs[4].reason.find("blank.png"), std::string::npos) << r.pairs[4].reason;
  EXPECT_LT(r.stereo_rms_px, 1.0);
}

TEST(StereoCalibration, FewerThanThreeUsablePairsIsAnErrorNamingTheImages) {
  std::vector<Plane<std::uint8_t>> planes;
  for (int k = 0; k < 8; ++k)
    planes.push_back(blank(320, 240, static_cast<std::uint8_t>(40 + 20 * k)));
  std::vector<ImagePair> pairs;
  for (int k = 0; k < 4; ++k)
    pairs.push_back({planes[2 * k].cview(), planes[2 * k + 1].cview(),
                     "L" + std::to_string(k) + ".png", "R" + std::to_string(k) + ".png"});
  try {
    calibrate_stereo(pairs, {});
    ADD_FAILURE() << "calibrated from blank images";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("0 of 4"), std::string::npos) << what;
    EXPECT_NE(what.find("L0.png"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(StereoCalibration, MismatchedListsUnreadableImagesAndBadBoardsAreErrors) {
  const auto dir = testing::make_scratch_dir("stereo_calibration");
  const auto junk = dir / "junk.png";
  std::ofstream(junk) << "not an image";
  EXPECT_THROW(calibrate_stereo_files({junk, junk}, {junk}, {}), Error);
  try {
    calibrate_stereo_files({junk}, {junk}, {});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.source(), junk.string());
  }
  try {
    calibrate_stereo_files({dir / "absent.png"}, {junk}, {});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.source(), (dir / "absent.png").string());
  }
  StereoCalibrationOptions bad;
  bad.board = {2, 6, 0.025};
  EXPECT_THROW(calibrate_stereo_files({junk}, {junk}, bad), Error);
  bad.board = {9, 6, -1.0};
  EXPECT_THROW(calibrate_stereo_files({junk}, {junk}, bad), Error);
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Synthetic views of a known rig. The board is drawn with exact area coverage: every pixel
// (i, j), covering [i − ½, i + ½] x [j − ½, j + ½] (camera.hpp's pixel-centre convention), gets
// the fraction of its area inside each projected square, so edges are sub-pixel exact and the
// only errors left are cornerSubPix's and the added noise.

using Polygon = std::vector<Vec2>;

double area(const Polygon& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return std::abs(a) * 0.5;
}

// Sutherland–Hodgman against one axis-aligned half-plane: keep sign·(coord − limit) ≥ 0.
Polygon clip(const Polygon& in, int axis, double limit, double sign) {
  Polygon out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Vec2& a = in[i];
    const Vec2& b = in[(i + 1) % in.size()];
    const double da = sign * (a(axis) - limit), db = sign * (b(axis) - limit);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

// Adds `weight` x (coverage of each pixel by the convex polygon) into `acc`.
void rasterise(const Polygon& poly, double weight, int w, int h, std::vector<double>& acc) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Vec2& p : poly) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  const int i0 = std::max(0, static_cast<int>(std::floor(x0 + 0.5)));
  const int i1 = std::min(w - 1, static_cast<int>(std::floor(x1 + 0.5)));
  const int j0 = std::max(0, static_cast<int>(std::floor(y0 + 0.5)));
  const int j1 = std::min(h - 1, static_cast<int>(std::floor(y1 + 0.5)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      Polygon p = clip(poly, 0, i - 0.5, 1.0);
      if (!p.empty()) p = clip(p, 0, i + 0.5, -1.0);
      if (!p.empty()) p = clip(p, 1, j - 0.5, 1.0);
      if (!p.empty()) p = clip(p, 1, j + 0.5, -1.0);
      if (p.size() >= 3) acc[static_cast<std::size_t>(j * w + i)] += weight * area(p);
    }
}

// The board of stereo_calibration.hpp: squares (a, b), a ∈ [−1, cols−1], b ∈ [−1, rows−1],
// spanning [a s, (a+1) s] x [b s, (b+1) s] in B; dark when a + b is even (so the square between
// corners 0, 1, cols, cols+1 is dark), on a white sheet with a one-square margin, over a grey
// background. Returns false when any part of the sheet is outside the image or behind.
bool render_board(const PinholeCamera& cam, const Pose& X_WB, const ChessboardSpec& b,
                  std::mt19937& rng, Plane<std::uint8_t>& out) {
  constexpr double kBackground = 90, kWhite = 215, kDark = 35, kNoiseSigma = 1.0;
  const double s = b.square_m;
  const auto quad = [&](double xa, double ya, double xb, double yb, Polygon& q) {
    q.clear();
    for (const Vec2& c : {Vec2(xa, ya), Vec2(xb, ya), Vec2(xb, yb), Vec2(xa, yb)}) {
      Vec2 uv;
      if (!cam.project(X_WB * Vec3(c.x(), c.y(), 0.0), uv)) return false;
      q.push_back(uv);
    }
    return true;
  };
  Polygon sheet, sq;
  if (!quad(-2 * s, -2 * s, (b.cols + 1) * s, (b.rows + 1) * s, sheet)) return false;
  for (const Vec2& p : sheet)
    if (p.x() < 4 || p.y() < 4 || p.x() > cam.width - 5 || p.y() > cam.height - 5) return false;
  std::vector<double> acc(static_cast<std::size_t>(cam.width * cam.height), kBackground);
  rasterise(sheet, kWhite - kBackground, cam.width, cam.height, acc);
  for (int a = -1; a < b.cols; ++a)
    for (int c = -1; c < b.rows; ++c)
      if ((a + c) % 2 == 0) {
        if (!quad(a * s, c * s, (a + 1) * s, (c + 1) * s, sq)) return false;
        rasterise(sq, kDark - kWhite, cam.width, cam.height, acc);
      }
  std::normal_distribution<double> noise(0.0, kNoiseSigma);
  out.reset(cam.width, cam.height);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      out.row(y)[x] = static_cast<std::uint8_t>(std::clamp(
          std::lround(acc[static_cast<std::size_t>(y * cam.width + x)] + noise(rng)), 0L, 255L));
  return true;
}

// The known rig: 640x480, different intrinsics per camera, a 0.3 m baseline, both cameras
// converging on the board volume ~1 m away; camera 0 is NOT at the world origin, so that the
// world pose given to the calibration is exercised too.
StereoRig synthetic_rig() {
  PinholeCamera c0, c1;
  c0.width = c1.width = 640;
  c0.height = c1.height = 480;
  c0.fx = 620.0;
  c0.fy = 615.0;
  c0.cx = 322.4;
  c0.cy = 236.9;
  c1.fx = 600.0;
  c1.fy = 603.0;
  c1.cx = 315.2;
  c1.cy = 243.1;
  c0.X_WC = look_at(Vec3(-0.15, -0.9, 0.35), Vec3(0, 0, 0));
  c1.X_WC = look_at(Vec3(0.15, -0.9, 0.35), Vec3(0.01, 0, 0.02));
  StereoRig rig;
  rig.cameras = {c0, c1};
  return rig;
}

struct SyntheticViews {
  std::vector<Plane<std::uint8_t>> planes;  // left, right, left, right, ...
  std::vector<Pose> X_WB;
};

// `count` board poses around the origin, facing the cameras within ±35° of tilt, with rolls
// spread over the whole circle (so OpenCV's corner order would differ between views).
SyntheticViews make_views(const StereoRig& rig, const ChessboardSpec& b, int count,
                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SyntheticViews v;
  const Vec3 mid = 0.5 * (rig.cameras[0].X_WC.translation() + rig.cameras[1].X_WC.translation());
  const Vec3 centre_B((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
  int tries = 0;
  while (static_cast<int>(v.X_WB.size()) < count && ++tries < 10000) {
    const Vec3 centre_W(0.08 * u(rng), 0.06 * u(rng), 0.06 * u(rng));
    // Start "like a camera" looking from the rig at the centre (x right, y down, z away), then
    // tilt about x and y and roll about z.
    const Mat3 R0 = look_at(mid, centre_W).linear();
    const double roll = M_PI * u(rng);
    const Mat3 R = R0 * Eigen::AngleAxisd(0.6 * u(rng), Vec3::UnitX()).toRotationMatrix() *
                   Eigen::AngleAxisd(0.6 * u(rng), Vec3::UnitY()).toRotationMatrix() *
                   Eigen::AngleAxisd(roll, Vec3::UnitZ()).toRotationMatrix();
    const Pose X_WB = make_pose(R, centre_W - R * centre_B);
    bool ok = true;
    Plane<std::uint8_t> img[2];
    for (int c = 0; c < 2 && ok; ++c) {
      const Vec3 to_cam =
          (rig.cameras[static_cast<std::size_t>(c)].X_WC.translation() - centre_W).normalized();
      ok = -to_cam.dot(R.col(2)) > std::cos(60.0 * M_PI / 180.0);  // the front, not too oblique
      if (ok) ok = render_board(rig.cameras[static_cast<std::size_t>(c)], X_WB, b, rng, img[c]);
    }
    if (!ok) continue;
    v.planes.push_back(std::move(img[0]));
    v.planes.push_back(std::move(img[1]));
    v.X_WB.push_back(X_WB);
  }
  return v;
}

constexpr std::uint32_t kViewSeed = 1993;

TEST(StereoCalibrationSynthetic, CornersComeBackInBoardOrderWithinATenthOfAPixel) {
  SCOPED_TRACE("seed " + std::to_string(kViewSeed));
  const StereoRig rig = synthetic_rig();
  const ChessboardSpec b{9, 6, 0.035};
  const SyntheticViews v = make_views(rig, b, 12, kViewSeed);
  ASSERT_EQ(v.X_WB.size(), 12u);
  const auto pts_B = chessboard_points_B(b);
  double worst = 0;
  for (std::size_t k = 0; k < v.X_WB.size(); ++k)
    for (std::size_t c = 0; c < 2; ++c) {
      const auto corners = find_chessboard_corners(v.planes[2 * k + c].cview(), b);
      ASSERT_TRUE(corners.has_value()) << "view " << k << " camera " << c;
      ASSERT_EQ(corners->size(), pts_B.size());
      for (std::size_t i = 0; i < pts_B.size(); ++i) {
        Vec2 uv;
        ASSERT_TRUE(rig.cameras[c].project(v.X_WB[k] * pts_B[i], uv));
        worst = std::max(worst, ((*corners)[i] - uv).norm());
      }
    }
  std::printf("synthetic corners: worst error %.4f px\n", worst);
  // A tenth of a pixel: cornerSubPix on area-sampled edges with σ = 1 grey-level noise; a
  // wrong corner order would be off by whole squares (tens of pixels).
  EXPECT_LT(worst, 0.1);
}

// The README's figures (focal within 0.1 %, baseline within 0.05 %) are these bounds; measured
// on this seed: 0.043 % and 0.012 %, so the bounds leave ~2.3x and ~4x for OpenCV's corner
// refinement on another machine.
constexpr double kFocalTol = 0.001;
constexpr double kBaselineTol = 0.0005;

TEST(StereoCalibrationSynthetic,
     RecoversTheKnownRigFocalLengthsWithinATenthOfAPercentBaselineWithinATwentieth) {
  SCOPED_TRACE("seed " + std::to_string(kViewSeed + 1));
  const StereoRig truth = synthetic_rig();
  const ChessboardSpec b{9, 6, 0.035};
  const SyntheticViews v = make_views(truth, b, 15, kViewSeed + 1);
  ASSERT_EQ(v.X_WB.size(), 15u);
  std::vector<ImagePair> pairs;
  for (std::size_t k = 0; k < v.X_WB.size(); ++k)
    pairs.push_back({v.planes[2 * k].cview(), v.planes[2 * k + 1].cview(),
                     "left" + std::to_string(k), "right" + std::to_string(k)});
  StereoCalibrationOptions opt;
  opt.board = b;
  opt.X_WC0 = truth.cameras[0].X_WC;
  const StereoCalibration r = calibrate_stereo(pairs, opt);
  EXPECT_EQ(r.pairs_used(), 15);
  EXPECT_LT(r.stereo_rms_px, 0.1);  // exact drawing: only cornerSubPix error and noise remain

  double worst_f = 0;
  for (std::size_t c = 0; c < 2; ++c) {
    const PinholeCamera& t = truth.cameras[c];
    const PinholeCamera& e = r.rig.cameras[c];
    const double dfx = std::abs(e.fx / t.fx - 1), dfy = std::abs(e.fy / t.fy - 1);
    worst_f = std::max({worst_f, dfx, dfy});
    EXPECT_LT(dfx, kFocalTol) << "camera " << c << " fx " << e.fx << " truth " << t.fx;
    EXPECT_LT(dfy, kFocalTol) << "camera " << c << " fy " << e.fy << " truth " << t.fy;
    EXPECT_NEAR(e.cx, t.cx, 2.0) << "camera " << c;
    EXPECT_NEAR(e.cy, t.cy, 2.0) << "camera " << c;
  }
  const double dbase = std::abs(r.rig.baseline_m() / truth.baseline_m() - 1);
  const double dR = rotation_angle_deg(r.rig.R(), truth.R());
  const double dT_dir =
      std::acos(std::clamp(r.rig.T().normalized().dot(truth.T().normalized()), -1.0, 1.0)) * 180.0 /
      M_PI;
  const double dX1 =
      (r.rig.cameras[1].X_WC.translation() - truth.cameras[1].X_WC.translation()).norm();
  std::printf(
      "synthetic rig: RMS %.3f/%.3f px stereo %.3f px; worst focal error %.3f%%, baseline %.3f%%, "
      "R %.4f deg, T direction %.4f deg, camera 1 position %.2f mm\n",
      r.rms_px[0], r.rms_px[1], r.stereo_rms_px, 100 * worst_f, 100 * dbase, dR, dT_dir,
      1000 * dX1);
  EXPECT_LT(dbase, kBaselineTol);
  EXPECT_LT(dR, 0.2);
  EXPECT_LT(dT_dir, 0.5);
  // The world pose passed in is kept for camera 0 and composed for camera 1.
  EXPECT_TRUE(r.rig.cameras[0].X_WC.isApprox(truth.cameras[0].X_WC, 1e-12));
  EXPECT_LT(dX1, 0.003);  // 1% of the 0.3 m baseline
  EXPECT_LT(rotation_angle_deg(r.rig.cameras[1].X_WC.linear(), truth.cameras[1].X_WC.linear()),
            0.2);
}

}  // namespace
}  // namespace trackgrasp::core
