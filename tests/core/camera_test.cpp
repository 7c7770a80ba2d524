// The pinhole model against OpenCV (cv::projectPoints, cv::undistortPoints) and its own algebra.
#include "trackgrasp/core/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

constexpr std::uint32_t kSeed = 20240611;
// Pixels. OpenCV goes through a Rodrigues vector and back (relative error ~1e-15 on R), and
// pixels are ~1e3: agreement to 1e-8 px is agreement to rounding.
constexpr double kPixelTol = 1e-8;
// Radians / normalised units, for the inverse maps (converged to ~1e-14 by design).
constexpr double kRayTol = 1e-10;

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

// A camera with random intrinsics, pose and (moderate, monotonic over |x|,|y| < 0.6) distortion.
PinholeCamera random_camera(std::mt19937& rng, bool distorted) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PinholeCamera c;
  testing::randomize_intrinsics(rng, c, distorted, 200, 800);
  c.X_WC = make_pose(random_rotation(rng), Vec3(4 * u(rng) - 2, 4 * u(rng) - 2, 4 * u(rng) - 2));
  return c;
}

// A world point in front of `c` with normalised coordinates in [−0.6, 0.6]².
Vec3 random_point_in_view(std::mt19937& rng, const PinholeCamera& c) {
  std::uniform_real_distribution<double> xy(-0.6, 0.6), z(0.3, 5.0);
  const double depth = z(rng);
  const Vec3 p_C(xy(rng) * depth, xy(rng) * depth, depth);
  return c.X_WC * p_C;
}

// What cv::projectPoints makes of the same camera.
std::vector<cv::Point2d> opencv_project(const PinholeCamera& c, const std::vector<Vec3>& p_W,
                                        bool with_distortion) {
  const Pose X_CW = c.X_WC.inverse(Eigen::Isometry);
  cv::Mat R(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F), K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    tvec.at<double>(r) = X_CW.translation()(r);
    for (int k = 0; k < 3; ++k) {
      R.at<double>(r, k) = X_CW.linear()(r, k);
      K.at<double>(r, k) = c.K()(r, k);
    }
  }
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point3d> obj;
  for (const Vec3& p : p_W) obj.emplace_back(p.x(), p.y(), p.z());
  cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  if (with_distortion)
    for (int k = 0; k < 5; ++k) D.at<double>(k) = c.dist[static_cast<std::size_t>(k)];
  std::vector<cv::Point2d> uv;
  cv::projectPoints(obj, rvec, tvec, K, D, uv);
  return uv;
}

TEST(PinholeCamera, ProjectEqualsOpenCvProjectPointsWithAndWithoutDistortion) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 50; ++trial) {
    const PinholeCamera cam = random_camera(rng, true);
    std::vector<Vec3> pts;
    for (int i = 0; i < 40; ++i) pts.push_back(random_point_in_view(rng, cam));
    for (const bool distort : {false, true}) {
      const auto ref = opencv_project(cam, pts, distort);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        Vec2 uv;
        ASSERT_TRUE(cam.project(pts[i], uv, distort));
        EXPECT_NEAR(uv.x(), ref[i].x, kPixelTol) << "trial " << trial << " point " << i;
        EXPECT_NEAR(uv.y(), ref[i].y, kPixelTol) << "trial " << trial << " point " << i;
      }
    }
  }
}

TEST(PinholeCamera, ProjectionMatrixIsKTimesInversePoseAndAgreesWithProject) {
  std::mt19937 rng(kSeed + 1);
  for (int trial = 0; trial < 20; ++trial) {
    const PinholeCamera cam = random_camera(rng, false);
    const Eigen::Matrix<double, 3, 4> P = cam.P();
    const Pose X_CW = cam.X_WC.inverse();
    Eigen::Matrix<double, 3, 4> Rt;
    Rt << X_CW.linear(), X_CW.translation();
    EXPECT_LT((P - cam.K() * Rt).cwiseAbs().maxCoeff(), 1e-9 * P.cwiseAbs().maxCoeff());
    for (int i = 0; i < 20; ++i) {
      const Vec3 p = random_point_in_view(rng, cam);
      const Vec3 h = P * p.homogeneous();
      Vec2 uv;
      ASSERT_TRUE(cam.project(p, uv));
      EXPECT_NEAR(h.x() / h.z(), uv.x(), kPixelTol);
      EXPECT_NEAR(h.y() / h.z(), uv.y(), kPixelTol);
    }
  }
}

TEST(PinholeCamera, PixelCentreConventionPutsTheOpticalAxisAtCxCy) {
  PinholeCamera cam;  // 256x256, cx = cy = 127.5: the axis passes between the four centre pixels
  Vec2 uv;
  ASSERT_TRUE(cam.project(Vec3(0, 0, 2), uv));
  EXPECT_DOUBLE_EQ(uv.x(), 127.5);
  EXPECT_DOUBLE_EQ(uv.y(), 127.5);
  // +x_C is image right, +y_C image down.
  ASSERT_TRUE(cam.project(Vec3(0.1, 0.2, 1), uv));
  EXPECT_DOUBLE_EQ(uv.x(), 127.5 + 30.0);
  EXPECT_DOUBLE_EQ(uv.y(), 127.5 + 60.0);
}

TEST(PinholeCamera, PointsBehindOrOnTheCameraPlaneDoNotProjectAndLeaveUvUntouched) {
  PinholeCamera cam;
  cam.X_WC = make_pose(Mat3::Identity(), Vec3(1, 2, 3));
  Vec2 uv(-7, -7);
  EXPECT_FALSE(cam.project(Vec3(1, 2, 3), uv));        // the centre itself
  EXPECT_FALSE(cam.project(Vec3(1.5, 2, 2.0), uv));    // behind
  EXPECT_FALSE(cam.project(Vec3(5, 2, 3), uv, true));  // in the z_C = 0 plane
  EXPECT_FALSE(cam.project(Vec3(NAN, 2, 4), uv));      // not a point
  EXPECT_EQ(uv, Vec2(-7, -7));
}

TEST(PinholeCamera, RayThroughTheProjectionPassesThroughThePoint) {
  SCOPED_TRACE("seed " + std::to_string(kSeed + 2));
  std::mt19937 rng(kSeed + 2);
  for (int trial = 0; trial < 50; ++trial) {
    const PinholeCamera cam = random_camera(rng, true);
    for (int i = 0; i < 20; ++i) {
      const Vec3 p = random_point_in_view(rng, cam);
      for (const bool distort : {false, true}) {
        Vec2 uv;
        ASSERT_TRUE(cam.project(p, uv, distort));
        Vec3 o;
        const Vec3 d = cam.ray_W(uv, o, distort);
        EXPECT_NEAR(d.norm(), 1.0, 1e-14);
        EXPECT_LT((o - cam.X_WC.translation()).norm(), 1e-15);
        const Vec3 to_p = (p - o).normalized();
        EXPECT_LT((d - to_p).norm(), kRayTol) << "trial " << trial << " distort " << distort;
      }
    }
  }
}

TEST(PinholeCamera, UndistortAgreesWithOpenCvUndistortPointsIteratedToConvergence) {
  SCOPED_TRACE("seed " + std::to_string(kSeed + 3));
  std::mt19937 rng(kSeed + 3);
  std::uniform_real_distribution<double> px(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const PinholeCamera cam = random_camera(rng, true);
    std::vector<cv::Point2d> src;
    for (int i = 0; i < 30; ++i) {
      Vec2 uv;
      ASSERT_TRUE(cam.project(random_point_in_view(rng, cam), uv, true));
      src.emplace_back(uv.x(), uv.y());
    }
    cv::Mat K(3, 3, CV_64F), D(1, 5, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) K.at<double>(r, k) = cam.K()(r, k);
    for (int k = 0; k < 5; ++k) D.at<double>(k) = cam.dist[static_cast<std::size_t>(k)];
    std::vector<cv::Point2d> ref;
    // OpenCV's default stops after 5 fixed-point iterations; ask for 200 so both converge.
    cv::undistortPoints(src, ref, K, D, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT, 200, 0));
    for (std::size_t i = 0; i < src.size(); ++i) {
      const auto xy =
          cam.undistort(Vec2((src[i].x - cam.cx) / cam.fx, (src[i].y - cam.cy) / cam.fy));
      ASSERT_TRUE(xy.has_value());
      EXPECT_NEAR(xy->x(), ref[i].x, kRayTol) << "trial " << trial << " point " << i;
      EXPECT_NEAR(xy->y(), ref[i].y, kRayTol) << "trial " << trial << " point " << i;
    }
  }
}

TEST(PinholeCamera, UndistortPixelMapsTheDistortedImageOfAPointToItsIdealImage) {
  std::mt19937 rng(kSeed + 4);
  const PinholeCamera cam = random_camera(rng, true);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p = random_point_in_view(rng, cam);
    Vec2 ideal, distorted;
    ASSERT_TRUE(cam.project(p, ideal, false));
    ASSERT_TRUE(cam.project(p, distorted, true));
    const auto back = cam.undistort_pixel(distorted);
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((*back - ideal).norm(), 1e-7);
  }
}

TEST(PinholeCamera, RayThroughAPixelWhereDistortionFoldsOverIsAnError) {
  PinholeCamera cam;
  cam.dist = {-0.5, 0, 0, 0, 0};  // x (1 − 0.5 x²) peaks at x = 0.816, x_d = 0.544
  Vec3 o;
  const Vec2 beyond(cam.cx + cam.fx * 0.9, cam.cy);  // x_d = 0.9: no undistorted x maps there
  EXPECT_FALSE(cam.undistort(Vec2(0.9, 0)).has_value());
  EXPECT_THROW(cam.ray_W(beyond, o, true), Error);
  EXPECT_NO_THROW(cam.ray_W(beyond, o, false));
}

TEST(LookAt, ZPointsAtTheTargetAndImageUpIsAsCloseToUpAsPossible) {
  std::mt19937 rng(kSeed + 5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 eye(u(rng), u(rng), u(rng)), target(u(rng), u(rng), u(rng));
    const Vec3 up = Vec3(u(rng), u(rng), 4.0).normalized();
    const Pose X = look_at(eye, target, up);
    const Mat3 R = X.linear();
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_LT((X.translation() - eye).norm(), 1e-15);
    EXPECT_LT((R.col(2) - (target - eye).normalized()).norm(), 1e-12);
    EXPECT_NEAR(R.col(0).dot(up), 0.0, 1e-12);  // no roll: the image's x axis is level
    EXPECT_LT(R.col(1).dot(up), 0.0);           // y_C (image down) points away from up
    // The target projects to the principal point; a point above it projects higher (smaller v).
    PinholeCamera cam;
    cam.X_WC = X;
    Vec2 uv, uv_up;
    ASSERT_TRUE(cam.project(target, uv));
    EXPECT_LT((uv - Vec2(cam.cx, cam.cy)).norm(), 1e-9);
    if (cam.project(target + 0.01 * up, uv_up)) {
      EXPECT_LT(uv_up.y(), uv.y());
    }
  }
}

TEST(LookAt, LookingAlongPlusXWithZUpPutsMinusYToTheImageRight) {
  const Pose X = look_at(Vec3(0, 0, 0), Vec3(1, 0, 0));
  EXPECT_LT((X.linear().col(0) - Vec3(0, -1, 0)).norm(), 1e-15);
  EXPECT_LT((X.linear().col(1) - Vec3(0, 0, -1)).norm(), 1e-15);
}

TEST(LookAt, DegenerateInputsAreErrors) {
  EXPECT_THROW(look_at(Vec3(1, 2, 3), Vec3(1, 2, 3)), Error);
  EXPECT_THROW(look_at(Vec3(0, 0, 0), Vec3(0, 0, 5)), Error);  // straight down the up axis
  EXPECT_THROW(look_at(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 0)), Error);
}

StereoRig random_rig(std::mt19937& rng) {
  StereoRig rig;
  rig.cameras = {random_camera(rng, true), random_camera(rng, true)};
  rig.cameras[1].width = rig.cameras[0].width;
  rig.cameras[1].height = rig.cameras[0].height;
  return rig;
}

TEST(StereoRig, RAndTMapCameraZeroCoordinatesToCameraOne) {
  std::mt19937 rng(kSeed + 6);
  for (int trial = 0; trial < 50; ++trial) {
    const StereoRig rig = random_rig(rng);
    const Mat3 R = rig.R();
    const Vec3 T = rig.T();
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    for (int i = 0; i < 10; ++i) {
      const Vec3 p_W(std::uniform_real_distribution<double>(-3, 3)(rng), 0.5, -1.0);
      const Vec3 p_C0 = rig.cameras[0].to_camera(p_W);
      const Vec3 p_C1 = rig.cameras[1].to_camera(p_W);
      EXPECT_LT((R * p_C0 + T - p_C1).norm(), 1e-12);
    }
    // T is camera 0's centre seen from camera 1, so |T| is the distance between the centres.
    EXPECT_NEAR(rig.baseline_m(),
                (rig.cameras[0].X_WC.translation() - rig.cameras[1].X_WC.translation()).norm(),
                1e-12);
  }
}

TEST(StereoRig, RAndTMatchOpenCvComposeRtOfThePerCameraExtrinsics) {
  // cv::stereoCalibrate's R, T satisfy [R1|t1] = [R|T] ∘ [R0|t0] for every board view;
  // cv::composeRT composes exactly that.
  std::mt19937 rng(kSeed + 7);
  const StereoRig rig = random_rig(rng);
  const auto extrinsics = [](const PinholeCamera& c, cv::Mat& rvec, cv::Mat& tvec) {
    const Pose X_CW = c.X_WC.inverse();
    cv::Mat R(3, 3, CV_64F);
    tvec.create(3, 1, CV_64F);
    for (int r = 0; r < 3; ++r) {
      tvec.at<double>(r) = X_CW.translation()(r);
      for (int k = 0; k < 3; ++k) R.at<double>(r, k) = X_CW.linear()(r, k);
    }
    cv::Rodrigues(R, rvec);
  };
  cv::Mat r0, t0, r1, t1;
  extrinsics(rig.cameras[0], r0, t0);
  extrinsics(rig.cameras[1], r1, t1);
  // [R1|t1] = [R|T][R0|t0]  ⇔  [R|T] = [R1|t1][R0|t0]⁻¹; compose the inverse of 0 with 1.
  cv::Mat R0;
  cv::Rodrigues(r0, R0);
  cv::Mat r0_inv, t0_inv;
  cv::Rodrigues(R0.t(), r0_inv);
  t0_inv = -R0.t() * t0;
  cv::Mat rvec, tvec, Rcv;
  cv::composeRT(r0_inv, t0_inv, r1, t1, rvec, tvec);
  cv::Rodrigues(rvec, Rcv);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(tvec.at<double>(r), rig.T()(r), 1e-9);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(Rcv.at<double>(r, k), rig.R()(r, k), 1e-9);
  }
}

TEST(StereoRig, MakeStereoRigPlacesCameraOneFromRAndT) {
  std::mt19937 rng(kSeed + 8);
  for (int trial = 0; trial < 20; ++trial) {
    const StereoRig rig = random_rig(rng);
    PinholeCamera moved = rig.cameras[1];
    moved.X_WC = Pose::Identity();  // make_stereo_rig must overwrite it
    const StereoRig again = make_stereo_rig(rig.cameras[0], moved, rig.R(), rig.T());
    EXPECT_LT((again.cameras[1].X_WC.matrix() - rig.cameras[1].X_WC.matrix()).cwiseAbs().maxCoeff(),
              1e-12);
    EXPECT_LT((again.R() - rig.R()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((again.T() - rig.T()).norm(), 1e-12);
    EXPECT_EQ(again.cameras[1].fx, rig.cameras[1].fx);
  }
}

TEST(PoseFromMatrix, AcceptsARigidMatrixAndRejectsEverythingElseNamingTheField) {
  std::mt19937 rng(kSeed + 9);
  Mat4 M = make_pose(random_rotation(rng), Vec3(1, 2, 3)).matrix();
  EXPECT_LT((pose_from_matrix(M, "f", "X").matrix() - M).cwiseAbs().maxCoeff(), 1e-15);
  const auto rejects = [](const Mat4& bad) {
    try {
      pose_from_matrix(bad, "pose.yml", "X_WC1");
    } catch (const Error& e) {
      EXPECT_EQ(e.source(), "pose.yml");
      EXPECT_EQ(e.field(), "X_WC1");
      return true;
    }
    return false;
  };
  Mat4 scaled = M;
  scaled.topLeftCorner<3, 3>() *= 1.01;
  EXPECT_TRUE(rejects(scaled));
  Mat4 mirrored = M;
  mirrored.col(0) *= -1;  // orthonormal, det −1
  EXPECT_TRUE(rejects(mirrored));
  Mat4 projective = M;
  projective(3, 0) = 0.1;
  EXPECT_TRUE(rejects(projective));
  Mat4 nan = M;
  nan(0, 3) = NAN;
  EXPECT_TRUE(rejects(nan));
}

}  // namespace
}  // namespace trackgrasp::core
