// Triangulation against cv::triangulatePoints on random rigs, its behaviour under pixel noise,
// and every refusal.
#include "trackgrasp/tracking/triangulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

using core::PinholeCamera;
using core::Pose;
using core::StereoRig;
using core::Vec2;
using core::Vec3;

constexpr std::uint32_t kSeed = 20240917;
// Metres. Without noise both methods and OpenCV solve the same exact problem; what is left is
// rounding (~1e-16 relative) amplified by the geometry's conditioning (rays ≥ 10° apart, points
// ≤ 4 m away) and by undistortion converged to ~1e-15. The README's figure: 1e-12 m holds for
// every point of these rigs; 1e-13 does not (two points of 1000 come out just above it).
constexpr double kExactTolM = 1e-12;
// Noise-free ray gap: the rays meet, up to the same rounding.
constexpr double kExactGapTolM = 1e-12;
constexpr int kRigs = 40;
constexpr int kPointsPerRig = 25;

constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }

std::string seed_note(std::uint32_t seed) { return "seed " + std::to_string(seed); }

// A camera looking from `eye_W` at `target_W`, with random K, a random roll about its optical
// axis and, when asked, a random moderate distortion (monotonic over |x|, |y| < 0.6, as in
// tests/core/camera_test.cpp).
PinholeCamera random_camera(std::mt19937& rng, const Vec3& eye_W, const Vec3& target_W,
                            bool distorted) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PinholeCamera c;
  testing::randomize_intrinsics(rng, c, distorted, 300, 900);
  const double roll = 2 * std::numbers::pi * u(rng);
  c.X_WC = core::look_at(eye_W, target_W) * Pose(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()));
  return c;
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// Two cameras 0.8–3 m from a common region (centre within ±1 m of the origin), their viewing
// directions at least 10° apart and never along world z (look_at's up).
StereoRig random_rig(std::mt19937& rng, bool distorted, Vec3& centre_W) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  centre_W = Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
  for (;;) {
    Vec3 dir[2];
    for (auto& d : dir) {
      do d = random_unit(rng);
      while (std::abs(d.z()) > 0.9);
    }
    const double angle = std::acos(std::clamp(dir[0].dot(dir[1]), -1.0, 1.0));
    if (angle < deg(10) || angle > deg(170)) continue;
    StereoRig rig;
    for (int i = 0; i < 2; ++i) {
      const Vec3 eye = centre_W + (0.8 + 2.2 * u(rng)) * dir[i];
      const Vec3 aim = centre_W + 0.05 * random_unit(rng);
      rig.cameras[static_cast<std::size_t>(i)] = random_camera(rng, eye, aim, distorted);
    }
    return rig;
  }
}

// Whether `c` sees p_W inside its image, at least 0.1 m in front, where its D is monotonic.
bool in_view(const PinholeCamera& c, const Vec3& p_W) {
  const Vec3 p_C = c.to_camera(p_W);
  if (p_C.z() < 0.1) return false;
  const double x = p_C.x() / p_C.z(), y = p_C.y() / p_C.z();
  if (std::abs(x) > 0.55 || std::abs(y) > 0.55) return false;  // where the random D is monotonic
  Vec2 uv;
  if (!c.project(p_W, uv, true)) return false;
  return uv.x() >= -0.5 && uv.x() <= c.width - 0.5 && uv.y() >= -0.5 && uv.y() <= c.height - 0.5;
}

// Points within 0.3 m of the rig's common region that both cameras see in their images.
std::vector<Vec3> random_points(std::mt19937& rng, const StereoRig& rig, const Vec3& centre_W,
                                int n) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Vec3> pts;
  for (int tries = 0; static_cast<int>(pts.size()) < n && tries < 100 * n; ++tries) {
    const Vec3 p = centre_W + Vec3(u(rng), u(rng), u(rng));
    if (in_view(rig.cameras[0], p) && in_view(rig.cameras[1], p)) pts.push_back(p);
  }
  return pts;
}

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int k = 0; k < out.cols; ++k) out.at<double>(r, k) = m(r, k);
  return out;
}

// OpenCV's answer: cv::undistortPoints (back to pixels, P = K) when the camera has D, then
// cv::triangulatePoints with P = K [R | t] of each camera.
std::vector<Vec3> opencv_triangulate(const StereoRig& rig, const std::vector<Vec2>& uv0,
                                     const std::vector<Vec2>& uv1) {
  cv::Mat pts[2];
  const std::vector<Vec2>* uv[2] = {&uv0, &uv1};
  cv::Mat P[2];
  for (int i = 0; i < 2; ++i) {
    const PinholeCamera& c = rig.cameras[static_cast<std::size_t>(i)];
    P[i] = to_cv(c.P());
    std::vector<cv::Point2d> src, dst;
    for (const Vec2& p : *uv[i]) src.emplace_back(p.x(), p.y());
    if (c.has_distortion()) {
      cv::Mat D(1, 5, CV_64F);
      for (int k = 0; k < 5; ++k) D.at<double>(k) = c.dist[static_cast<std::size_t>(k)];
      const cv::Mat K = to_cv(c.K());
      // OpenCV's default stops after 5 fixed-point iterations; 1000 converge to rounding.
      cv::undistortPoints(src, dst, K, D, cv::noArray(), K,
                          cv::TermCriteria(cv::TermCriteria::COUNT, 1000, 0));
    } else {
      dst = src;
    }
    pts[i] = cv::Mat(2, static_cast<int>(dst.size()), CV_64F);
    for (int k = 0; k < pts[i].cols; ++k) {
      pts[i].at<double>(0, k) = dst[static_cast<std::size_t>(k)].x;
      pts[i].at<double>(1, k) = dst[static_cast<std::size_t>(k)].y;
    }
  }
  cv::Mat X4;
  cv::triangulatePoints(P[0], P[1], pts[0], pts[1], X4);
  X4.convertTo(X4, CV_64F);
  std::vector<Vec3> out;
  for (int k = 0; k < X4.cols; ++k) {
    const double w = X4.at<double>(3, k);
    out.emplace_back(X4.at<double>(0, k) / w, X4.at<double>(1, k) / w, X4.at<double>(2, k) / w);
  }
  return out;
}

bool all_finite(const Triangulation& t) {
  return t.p_W.allFinite() && std::isfinite(t.ray_gap_m) && std::isfinite(t.ray_angle_rad) &&
         std::isfinite(t.depth_m[0]) && std::isfinite(t.depth_m[1]) &&
         std::isfinite(t.reprojection_error_px[0]) && std::isfinite(t.reprojection_error_px[1]);
}

constexpr TriangulationMethod kMethods[] = {TriangulationMethod::kMidpoint,
                                            TriangulationMethod::kDlt};

void check_against_opencv(bool distorted, std::uint32_t seed) {
  SCOPED_TRACE(seed_note(seed));
  std::mt19937 rng(seed);
  double max_vs_cv_m[2] = {0, 0}, max_vs_truth_m[2] = {0, 0}, max_gap_m = 0, max_reproj_px = 0;
  double max_cv_vs_truth_m = 0;
  int n_points = 0;
  for (int r = 0; r < kRigs; ++r) {
    Vec3 centre;
    const StereoRig rig = random_rig(rng, distorted, centre);
    const std::vector<Vec3> pts = random_points(rng, rig, centre, kPointsPerRig);
    ASSERT_GE(pts.size(), 5u) << "rig " << r << " sees too few points";
    std::vector<Vec2> uv[2];
    for (const Vec3& p : pts)
      for (int i = 0; i < 2; ++i) {
        Vec2 q;
        ASSERT_TRUE(rig.cameras[static_cast<std::size_t>(i)].project(p, q, distorted));
        uv[i].push_back(q);
      }
    const std::vector<Vec3> ref = opencv_triangulate(rig, uv[0], uv[1]);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      max_cv_vs_truth_m = std::max(max_cv_vs_truth_m, (ref[k] - pts[k]).norm());
      for (int m = 0; m < 2; ++m) {
        const Triangulation t = triangulate(rig, uv[0][k], uv[1][k], kMethods[m]);
        ASSERT_EQ(t.status, TriangulationStatus::kOk)
            << "rig " << r << " point " << k << " " << to_string(kMethods[m]);
        EXPECT_LE((t.p_W - ref[k]).norm(), kExactTolM)
            << "rig " << r << " point " << k << " " << to_string(kMethods[m]);
        EXPECT_LE((t.p_W - pts[k]).norm(), kExactTolM)
            << "rig " << r << " point " << k << " " << to_string(kMethods[m]);
        EXPECT_LE(t.ray_gap_m, kExactGapTolM) << "rig " << r << " point " << k;
        max_vs_cv_m[m] = std::max(max_vs_cv_m[m], (t.p_W - ref[k]).norm());
        max_vs_truth_m[m] = std::max(max_vs_truth_m[m], (t.p_W - pts[k]).norm());
        max_gap_m = std::max(max_gap_m, t.ray_gap_m);
        max_reproj_px =
            std::max({max_reproj_px, t.reprojection_error_px[0], t.reprojection_error_px[1]});
      }
      ++n_points;
    }
  }
  // The figures docs/tracking.md quotes.
  std::cout << "[ measured ] " << (distorted ? "with" : "without") << " distortion, " << n_points
            << " points on " << kRigs << " rigs: max |midpoint - cv| = " << max_vs_cv_m[0]
            << " m, max |dlt - cv| = " << max_vs_cv_m[1] << " m; vs truth: midpoint "
            << max_vs_truth_m[0] << " m, dlt " << max_vs_truth_m[1] << " m, cv "
            << max_cv_vs_truth_m << " m; max gap " << max_gap_m << " m, max reprojection "
            << max_reproj_px << " px\n";
}

TEST(Triangulation, BothMethodsAgreeWithOpenCvTriangulatePointsWithoutDistortion) {
  check_against_opencv(false, kSeed);
}

TEST(Triangulation, BothMethodsAgreeWithOpenCvUndistortAndTriangulateWithDistortion) {
  check_against_opencv(true, kSeed + 1);
}

TEST(Triangulation, WithPixelNoiseMidpointAndDltAgreeAndTheRayGapGrowsWithNoise) {
  const std::uint32_t seed = kSeed + 2;
  SCOPED_TRACE(seed_note(seed));
  std::mt19937 rng(seed);
  // Both methods minimise (nearly) the same thing — a point's distance to the two rays, DLT
  // measured along two planes through each ray instead of perpendicular to it — so they differ
  // by a fraction of the gap between the rays. Measured over this seed (σ = 0.1–3 px): ratio
  // p50 ≈ 0.004, p99 ≤ 0.08, max 0.17 (docs/tracking.md); 0.5 leaves room for other rigs while
  // a wrong DLT (or midpoint) would be off by a multiple of the gap.
  constexpr double kMaxDisagreementPerGap = 0.5;
  const double sigmas_px[] = {0.1, 0.3, 1.0, 3.0};
  double previous_mean_gap_m = 0.0;
  for (const double sigma : sigmas_px) {
    std::normal_distribution<double> noise(0.0, sigma);
    double sum_gap = 0, worst_ratio = 0, sum_err[2] = {0, 0};
    int n = 0;
    std::vector<double> ratios;
    for (int r = 0; r < kRigs; ++r) {
      Vec3 centre;
      const StereoRig rig = random_rig(rng, r % 2 == 1, centre);
      for (const Vec3& p : random_points(rng, rig, centre, kPointsPerRig)) {
        Vec2 uv[2];
        for (int i = 0; i < 2; ++i) {
          ASSERT_TRUE(rig.cameras[static_cast<std::size_t>(i)].project(p, uv[i], true));
          uv[i] += Vec2(noise(rng), noise(rng));
        }
        const Triangulation mid = triangulate(rig, uv[0], uv[1], TriangulationMethod::kMidpoint);
        const Triangulation lin = triangulate(rig, uv[0], uv[1], TriangulationMethod::kDlt);
        ASSERT_EQ(mid.status, TriangulationStatus::kOk) << "sigma " << sigma << " rig " << r;
        ASSERT_EQ(lin.status, TriangulationStatus::kOk) << "sigma " << sigma << " rig " << r;
        EXPECT_DOUBLE_EQ(mid.ray_gap_m, lin.ray_gap_m);  // a property of the rays, not the method
        const double ratio = (mid.p_W - lin.p_W).norm() / mid.ray_gap_m;
        EXPECT_LE(ratio, kMaxDisagreementPerGap) << "sigma " << sigma << " rig " << r;
        ratios.push_back(ratio);
        worst_ratio = std::max(worst_ratio, ratio);
        sum_gap += mid.ray_gap_m;
        sum_err[0] += (mid.p_W - p).norm();
        sum_err[1] += (lin.p_W - p).norm();
        ++n;
      }
    }
    ASSERT_GT(n, 0);
    std::sort(ratios.begin(), ratios.end());
    const double mean_gap = sum_gap / n;
    std::cout << "[ measured ] sigma " << sigma << " px, " << n
              << " points: mean gap = " << mean_gap * 1e3
              << " mm, |midpoint - dlt| / gap p50 = " << ratios[ratios.size() / 2]
              << " p99 = " << ratios[ratios.size() * 99 / 100] << " max = " << worst_ratio
              << "; mean error vs truth midpoint " << sum_err[0] / n * 1e3 << " mm, dlt "
              << sum_err[1] / n * 1e3 << " mm\n";
    EXPECT_GT(mean_gap, previous_mean_gap_m) << "sigma " << sigma;
    previous_mean_gap_m = mean_gap;
  }
}

TEST(Triangulation, MovingTheWorldOriginMovesBothEstimatesByTheSameOffset) {
  // With noise the DLT's homogeneous least squares would depend on where the world origin lies
  // were it not conditioned (header); pin that it does not, for a rig 1 km from the origin.
  const std::uint32_t seed = kSeed + 4;
  SCOPED_TRACE(seed_note(seed));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Vec3 offset_W(1000.0, -500.0, 200.0);
  // Metres: the same rays in both frames up to rounding of coordinates of 1e3 m (~1e-13 m),
  // amplified by the conditioning of the nearly-intersecting rays.
  constexpr double kShiftTolM = 1e-9;
  for (int r = 0; r < 10; ++r) {
    Vec3 centre;
    const StereoRig rig = random_rig(rng, true, centre);
    StereoRig moved = rig;
    for (auto& c : moved.cameras) c.X_WC.translation() += offset_W;
    for (const Vec3& p : random_points(rng, rig, centre, 10)) {
      Vec2 uv[2];
      for (int i = 0; i < 2; ++i) {
        ASSERT_TRUE(rig.cameras[static_cast<std::size_t>(i)].project(p, uv[i], true));
        uv[i] += Vec2(noise(rng), noise(rng));
      }
      for (const TriangulationMethod m : kMethods) {
        const Triangulation a = triangulate(rig, uv[0], uv[1], m);
        const Triangulation b = triangulate(moved, uv[0], uv[1], m);
        ASSERT_TRUE(a.ok() && b.ok()) << to_string(m);
        EXPECT_LE((b.p_W - offset_W - a.p_W).norm(), kShiftTolM) << to_string(m) << " rig " << r;
        EXPECT_NEAR(a.ray_gap_m, b.ray_gap_m, kShiftTolM);
      }
    }
  }
}

TEST(Triangulation, IdealPixelsAreUsedAsTheyAreWhenTheCallerSaysTheyCarryNoDistortion) {
  const std::uint32_t seed = kSeed + 3;
  SCOPED_TRACE(seed_note(seed));
  std::mt19937 rng(seed);
  Vec3 centre;
  const StereoRig rig = random_rig(rng, true, centre);
  TriangulationParams params;
  params.pixels_distorted = false;
  for (const Vec3& p : random_points(rng, rig, centre, 20)) {
    Vec2 uv[2];
    for (int i = 0; i < 2; ++i)
      ASSERT_TRUE(rig.cameras[static_cast<std::size_t>(i)].project(p, uv[i], false));
    for (const TriangulationMethod m : kMethods) {
      const Triangulation t = triangulate(rig, uv[0], uv[1], m, params);
      ASSERT_EQ(t.status, TriangulationStatus::kOk);
      EXPECT_LE((t.p_W - p).norm(), kExactTolM) << to_string(m);
      EXPECT_LE(t.reprojection_error_px[0], 1e-6);
      EXPECT_LE(t.reprojection_error_px[1], 1e-6);
    }
  }
}

// Two identical cameras side by side, both looking along world +z (X_WC's rotation = identity):
// camera 0 at the origin, camera 1 at (baseline, 0, 0); no distortion.
StereoRig side_by_side_rig(double baseline_m) {
  StereoRig rig;
  for (auto& c : rig.cameras) {
    c.width = 256;
    c.height = 256;
    c.fx = c.fy = 300.0;
    c.cx = c.cy = 127.5;
    c.X_WC = Pose::Identity();
  }
  rig.cameras[1].X_WC.translation() = Vec3(baseline_m, 0, 0);
  return rig;
}

// The pixel of camera `c` whose ray has direction (sin a, 0, cos a) in its frame.
Vec2 pixel_at_angle(const PinholeCamera& c, double a_rad) {
  return Vec2(c.cx + c.fx * std::tan(a_rad), c.cy);
}

TEST(Triangulation, EitherCameraWithoutACentroidGivesNoMeasurementAndZeroOutputs) {
  const StereoRig rig = side_by_side_rig(0.5);
  const Vec2 uv(100.0, 120.0);
  for (const TriangulationMethod m : kMethods) {
    for (const auto& [a, b] :
         {std::pair<std::optional<Vec2>, std::optional<Vec2>>{std::nullopt, uv},
          {uv, std::nullopt},
          {std::nullopt, std::nullopt}}) {
      const Triangulation t = triangulate(rig, a, b, m);
      EXPECT_EQ(t.status, TriangulationStatus::kNoMeasurement) << to_string(m);
      EXPECT_FALSE(t.ok());
      EXPECT_TRUE(all_finite(t));
      EXPECT_EQ(t.p_W, Vec3::Zero());
      EXPECT_EQ(t.ray_gap_m, 0.0);
    }
  }
}

TEST(Triangulation, NonFiniteCentroidGivesInvalidPixelNotNaN) {
  const StereoRig rig = side_by_side_rig(0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const TriangulationMethod m : kMethods) {
    for (const Vec2& bad : {Vec2(nan, 10.0), Vec2(10.0, inf)}) {
      const Triangulation t0 = triangulate(rig, bad, Vec2(100, 100), m);
      const Triangulation t1 = triangulate(rig, Vec2(100, 100), bad, m);
      EXPECT_EQ(t0.status, TriangulationStatus::kInvalidPixel);
      EXPECT_EQ(t1.status, TriangulationStatus::kInvalidPixel);
      EXPECT_TRUE(all_finite(t0));
      EXPECT_TRUE(all_finite(t1));
    }
  }
}

TEST(Triangulation, PixelWhereDistortionCannotBeInvertedGivesInvalidPixel) {
  StereoRig rig = side_by_side_rig(0.5);
  rig.cameras[0].dist = {-0.5, 0, 0, 0, 0};  // r (1 − 0.5 r²) peaks at r ≈ 0.82, x_d ≈ 0.54
  const Vec2 far_out(rig.cameras[0].cx + 0.9 * rig.cameras[0].fx, rig.cameras[0].cy);
  for (const TriangulationMethod m : kMethods) {
    const Triangulation t = triangulate(rig, far_out, Vec2(100, 100), m);
    EXPECT_EQ(t.status, TriangulationStatus::kInvalidPixel);
    EXPECT_TRUE(all_finite(t));
  }
}

TEST(Triangulation, ExactlyParallelRaysAreRefusedWithTheGapBetweenTheLines) {
  const StereoRig rig = side_by_side_rig(0.5);
  const Vec2 uv(127.5, 127.5);  // both rays along world z, 0.5 m apart
  for (const TriangulationMethod m : kMethods) {
    const Triangulation t = triangulate(rig, uv, uv, m);
    EXPECT_EQ(t.status, TriangulationStatus::kRaysParallel) << to_string(m);
    EXPECT_TRUE(all_finite(t));
    EXPECT_EQ(t.p_W, Vec3::Zero());
    EXPECT_EQ(t.ray_angle_rad, 0.0);
    EXPECT_NEAR(t.ray_gap_m, 0.5, 1e-12);
  }
}

TEST(Triangulation, AntiParallelRaysCountAsParallel) {
  // Two cameras facing each other along world x; the rays through their principal points are
  // the same line, pointing opposite ways.
  StereoRig rig = side_by_side_rig(1.0);
  rig.cameras[0].X_WC = core::look_at(Vec3(0, 0, 0), Vec3(1, 0, 0));
  rig.cameras[1].X_WC = core::look_at(Vec3(1, 0, 0), Vec3(0, 0, 0));
  const Vec2 uv(127.5, 127.5);
  for (const TriangulationMethod m : kMethods) {
    const Triangulation t = triangulate(rig, uv, uv, m);
    EXPECT_EQ(t.status, TriangulationStatus::kRaysParallel) << to_string(m);
    EXPECT_TRUE(all_finite(t));
    EXPECT_NEAR(t.ray_angle_rad, 0.0, 1e-12);
  }
}

TEST(Triangulation, RaysJustInsideOneDegreeAreRefusedAndJustOutsideAccepted) {
  const StereoRig rig = side_by_side_rig(0.5);
  // Camera 0 looks straight ahead; camera 1's ray turns towards it by the angle a, so the rays
  // meet in front of both at depth 0.5 / tan(a) (≈ 28.6 m at 1°).
  const Vec2 uv0(127.5, 127.5);
  for (const TriangulationMethod m : kMethods) {
    for (const double rel : {1e-6, 1e-3}) {
      const Triangulation below =
          triangulate(rig, uv0, pixel_at_angle(rig.cameras[1], -deg(1) * (1 - rel)), m);
      const Triangulation above =
          triangulate(rig, uv0, pixel_at_angle(rig.cameras[1], -deg(1) * (1 + rel)), m);
      EXPECT_EQ(below.status, TriangulationStatus::kRaysParallel) << to_string(m) << rel;
      EXPECT_EQ(above.status, TriangulationStatus::kOk) << to_string(m) << rel;
      EXPECT_TRUE(all_finite(below));
      EXPECT_TRUE(all_finite(above));
      EXPECT_NEAR(above.p_W.z(), 0.5 / std::tan(deg(1) * (1 + rel)), 1e-6) << to_string(m);
    }
  }
}

TEST(Triangulation, AnAngleExactlyAtTheThresholdIsAcceptedAndOneUlpBelowIsRefused) {
  const StereoRig rig = side_by_side_rig(0.5);
  const Vec2 uv0(127.5, 127.5), uv1 = pixel_at_angle(rig.cameras[1], -deg(1));
  TriangulationParams probe;
  probe.min_ray_angle_rad = 0.0;
  const double angle = triangulate(rig, uv0, uv1, TriangulationMethod::kMidpoint, probe)
                           .ray_angle_rad;  // the angle as the function computes it
  EXPECT_NEAR(angle, deg(1), 1e-14);
  for (const TriangulationMethod m : kMethods) {
    TriangulationParams at;
    at.min_ray_angle_rad = angle;
    EXPECT_EQ(triangulate(rig, uv0, uv1, m, at).status, TriangulationStatus::kOk);
    TriangulationParams above;
    above.min_ray_angle_rad = std::nextafter(angle, 1.0);
    const Triangulation refused = triangulate(rig, uv0, uv1, m, above);
    EXPECT_EQ(refused.status, TriangulationStatus::kRaysParallel);
    EXPECT_TRUE(all_finite(refused));
  }
}

TEST(Triangulation, ThresholdOutsideZeroToRightAngleIsAnError) {
  const StereoRig rig = side_by_side_rig(0.5);
  for (const double bad : {-0.1, 2.0, std::numeric_limits<double>::quiet_NaN()}) {
    TriangulationParams p;
    p.min_ray_angle_rad = bad;
    EXPECT_THROW(triangulate(rig, Vec2(1, 1), Vec2(2, 2), TriangulationMethod::kMidpoint, p),
                 core::Error);
  }
}

TEST(Triangulation, RaysThatMeetBehindBothCamerasAreRefused) {
  const StereoRig rig = side_by_side_rig(0.5);
  // Camera 0 looks 10° to the left (−x), camera 1 10° to the right: the lines meet behind both.
  const Vec2 uv0 = pixel_at_angle(rig.cameras[0], -deg(10));
  const Vec2 uv1 = pixel_at_angle(rig.cameras[1], deg(10));
  for (const TriangulationMethod m : kMethods) {
    const Triangulation t = triangulate(rig, uv0, uv1, m);
    EXPECT_EQ(t.status, TriangulationStatus::kBehindCamera) << to_string(m);
    EXPECT_TRUE(all_finite(t));
    EXPECT_LT(t.depth_m[0], 0.0);
    EXPECT_LT(t.depth_m[1], 0.0);
    EXPECT_NEAR(t.p_W.z(), -0.25 / std::tan(deg(10)), 1e-9) << to_string(m);
  }
}

TEST(Triangulation, PointInFrontOfOneCameraButBehindTheOtherIsRefused) {
  // Camera 1 sits 1 m ahead of camera 0, both looking along +z. p = (0.3, 0, 0.5) is in front of
  // camera 0 and 0.5 m behind camera 1; camera 1's pixel is the one on the line through p, the
  // line continued forwards (the mirror point 2 c1 − p).
  StereoRig rig = side_by_side_rig(0.0);
  rig.cameras[1].X_WC.translation() = Vec3(0.5, 0, 1.0);
  const Vec3 p(0.3, 0, 0.5);
  Vec2 uv0, uv1;
  ASSERT_TRUE(rig.cameras[0].project(p, uv0));
  ASSERT_TRUE(rig.cameras[1].project(2 * rig.cameras[1].X_WC.translation() - p, uv1));
  for (const TriangulationMethod m : kMethods) {
    const Triangulation t = triangulate(rig, uv0, uv1, m);
    EXPECT_EQ(t.status, TriangulationStatus::kBehindCamera) << to_string(m);
    EXPECT_TRUE(all_finite(t));
    EXPECT_GT(t.depth_m[0], 0.0);
    EXPECT_LT(t.depth_m[1], 0.0);
    EXPECT_LE((t.p_W - p).norm(), 1e-12) << to_string(m);
    EXPECT_EQ(t.reprojection_error_px[0], 0.0);
  }
}

TEST(Triangulation, StatusesAndMethodsHaveStableNames) {
  EXPECT_EQ(to_string(TriangulationStatus::kOk), "ok");
  EXPECT_EQ(to_string(TriangulationStatus::kNoMeasurement), "no_measurement");
  EXPECT_EQ(to_string(TriangulationStatus::kInvalidPixel), "invalid_pixel");
  EXPECT_EQ(to_string(TriangulationStatus::kRaysParallel), "rays_parallel");
  EXPECT_EQ(to_string(TriangulationStatus::kBehindCamera), "behind_camera");
  EXPECT_EQ(to_string(TriangulationMethod::kMidpoint), "midpoint");
  EXPECT_EQ(to_string(TriangulationMethod::kDlt), "dlt");
}

}  // namespace
}  // namespace trackgrasp::tracking
