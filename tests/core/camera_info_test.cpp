// ROS camera_info and OpenCV's stereo-sample files (core/camera_info.hpp): what yaml-cpp and
// cv::FileStorage see in them, the rig read back from them, and every way the reader refuses.
#include "trackgrasp/core/camera_info.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

namespace fs = std::filesystem;

constexpr double kRoundTripTol = 1e-12;  // the issue's bound; the files carry 17 digits
// Geometry recomputed in the test (products of a few rotations): a few ulps of 1 m / 1000 px.
constexpr double kGeometryTol = 1e-9;

using testing::sample_rig;

// What cv::stereoRectify gives for the rig, called here on its own (the files must hold it).
struct CvRectification {
  cv::Mat R1, R2, P1, P2, Q;
};
cv::Mat cv_mat(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}
cv::Mat dist_mat(const PinholeCamera& c) {
  return cv::Mat(1, 5, CV_64F, (void*)c.dist.data()).clone();
}
CvRectification cv_rectify(const StereoRig& rig) {
  CvRectification o;
  const auto& a = rig.cameras[0];
  const auto& b = rig.cameras[1];
  cv::stereoRectify(cv_mat(a.K()), dist_mat(a), cv_mat(b.K()), dist_mat(b),
                    cv::Size(a.width, a.height), cv_mat(rig.R()), cv_mat(rig.T()), o.R1, o.R2, o.P1,
                    o.P2, o.Q, cv::CALIB_ZERO_DISPARITY, 0.0, cv::Size(a.width, a.height));
  return o;
}

// A camera_info matrix {rows, cols, data} read with yaml-cpp alone; its shape is checked.
Eigen::MatrixXd ros_matrix(const YAML::Node& root, const char* key, int rows, int cols) {
  const YAML::Node n = root[key];
  EXPECT_TRUE(n.IsMap()) << key;
  EXPECT_EQ(n["rows"].as<int>(), rows) << key;
  EXPECT_EQ(n["cols"].as<int>(), cols) << key;
  const auto data = n["data"].as<std::vector<double>>();
  EXPECT_EQ(data.size(), static_cast<std::size_t>(rows * cols)) << key;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(rows, cols);
  for (std::size_t k = 0; k < data.size() && k < static_cast<std::size_t>(rows * cols); ++k)
    m(static_cast<int>(k) / cols, static_cast<int>(k) % cols) = data[k];
  return m;
}
Eigen::MatrixXd eigen(const cv::Mat& m) {
  Eigen::MatrixXd out(m.rows, m.cols);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}
double max_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1e300;
  return (a - b).cwiseAbs().maxCoeff();
}

void expect_same_rig(const StereoRig& a, const StereoRig& b, double tol) {
  for (std::size_t i = 0; i < 2; ++i) {
    const PinholeCamera& x = a.cameras[i];
    const PinholeCamera& y = b.cameras[i];
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.height, y.height);
    EXPECT_LT(max_diff(x.K(), y.K()), tol) << "camera " << i;
    for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(x.dist[k], y.dist[k], tol);
    EXPECT_LT(max_diff(x.X_WC.matrix(), y.X_WC.matrix()), tol) << "camera " << i;
  }
}

class CameraInfo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_scratch_dir("camera_info");
    files_ = stereo_files_beside(dir_ / "rig.yml");
    write_stereo_files(files_, rig_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // read_camera_info_rig must throw one line naming `file` and `key`.
  void expect_refused(const StereoFiles& f, const fs::path& file, const std::string& key) const {
    try {
      read_camera_info_rig(f.left, f.right, f.extrinsics);
      ADD_FAILURE() << "accepted a bad " << key << " in " << file;
    } catch (const Error& e) {
      EXPECT_EQ(e.source(), file.string()) << e.what();
      EXPECT_EQ(e.field(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
    }
  }
  // The pair with camera_info `which` (0 left, 1 right) edited by `edit` and saved anew.
  template <class Edit>
  StereoFiles with_edited_info(int which, Edit edit, const std::string& name) const {
    StereoFiles f = files_;
    fs::path& p = which == 0 ? f.left : f.right;
    YAML::Node n = YAML::LoadFile(p.string());
    edit(n);
    p = dir_ / name;
    YAML::Emitter out;
    out << n;
    std::ofstream(p) << out.c_str();
    return f;
  }
  StereoFiles with_extrinsics(const cv::Mat& R, const cv::Mat& T, const std::string& name) const {
    StereoFiles f = files_;
    f.extrinsics = dir_ / name;
    cv::FileStorage fs(f.extrinsics.string(), cv::FileStorage::WRITE);
    if (!R.empty()) fs << "R" << R;
    if (!T.empty()) fs << "T" << T;
    return f;
  }

  StereoRig rig_ = sample_rig();
  fs::path dir_;
  StereoFiles files_;
};

TEST_F(CameraInfo, FilesAreNamedAfterTheRigFileAndNoTemporaryIsLeft) {
  EXPECT_EQ(files_.left, dir_ / "rig.left.yaml");
  EXPECT_EQ(files_.right, dir_ / "rig.right.yaml");
  EXPECT_EQ(files_.intrinsics, dir_ / "rig.intrinsics.yml");
  EXPECT_EQ(files_.extrinsics, dir_ / "rig.extrinsics.yml");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), {}), 4);
}

TEST_F(CameraInfo, YamlCppAloneReadsTheRigsIntrinsicsAndStereoRectifysOutput) {
  const CvRectification cv = cv_rectify(rig_);
  const cv::Mat Rs[2] = {cv.R1, cv.R2}, Ps[2] = {cv.P1, cv.P2};
  const char* names[2] = {"trackgrasp_left", "trackgrasp_right"};
  std::array<Eigen::MatrixXd, 2> R, P;
  for (int i = 0; i < 2; ++i) {
    const PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
    const YAML::Node n = YAML::LoadFile((i == 0 ? files_.left : files_.right).string());
    EXPECT_EQ(n["image_width"].as<int>(), cam.width);
    EXPECT_EQ(n["image_height"].as<int>(), cam.height);
    EXPECT_EQ(n["camera_name"].as<std::string>(), names[i]);
    EXPECT_EQ(n["distortion_model"].as<std::string>(), "plumb_bob");
    EXPECT_LT(max_diff(ros_matrix(n, "camera_matrix", 3, 3), cam.K()), kRoundTripTol);
    EXPECT_LT(max_diff(ros_matrix(n, "distortion_coefficients", 1, 5),
                       Eigen::Matrix<double, 1, 5>(cam.dist.data())),
              kRoundTripTol);
    R[static_cast<std::size_t>(i)] = ros_matrix(n, "rectification_matrix", 3, 3);
    P[static_cast<std::size_t>(i)] = ros_matrix(n, "projection_matrix", 3, 4);
    EXPECT_LT(max_diff(R[static_cast<std::size_t>(i)], eigen(Rs[i])), kRoundTripTol);
    EXPECT_LT(max_diff(P[static_cast<std::size_t>(i)], eigen(Ps[i])), kRoundTripTol);
    const Mat3 Ri = R[static_cast<std::size_t>(i)];
    EXPECT_LT(max_diff(Ri.transpose() * Ri, Mat3::Identity()), kGeometryTol);
    EXPECT_NEAR(Ri.determinant(), 1.0, kGeometryTol);
  }
  // ROS's convention: P2 = [fx' 0 cx' Tx; 0 fy' cy' 0; 0 0 1 0], Tx = −fx'·baseline.
  EXPECT_NEAR(P[1](0, 3), -P[1](0, 0) * rig_.baseline_m(), kGeometryTol);
  EXPECT_EQ(P[1](1, 3), 0.0);
  EXPECT_EQ(P[0].col(3), Eigen::Vector3d::Zero());
  EXPECT_EQ(P[0].leftCols<3>(), P[1].leftCols<3>()) << "CALIB_ZERO_DISPARITY: one K'";
  // Meaning: a point seen by both cameras lands on one rectified row, and P2 of the point in
  // the rectified left frame is where the rectified right camera sees it.
  for (const Vec3& p_C0 : {Vec3(0.05, -0.02, 1.1), Vec3(-0.3, 0.2, 2.5), Vec3(0.4, 0.1, 0.8)}) {
    const Vec3 p_C1 = rig_.R() * p_C0 + rig_.T();
    const Vec3 x_rect0 = R[0] * p_C0;
    const Vec3 l = P[0] * x_rect0.homogeneous();
    const Vec3 r = P[1] * x_rect0.homogeneous();
    const Vec3 r_direct = P[1].leftCols<3>() * (R[1] * p_C1);
    EXPECT_NEAR(l.y() / l.z(), r.y() / r.z(), kGeometryTol) << "rows aligned";
    EXPECT_LT((r.hnormalized() - r_direct.hnormalized()).norm(), kGeometryTol);
  }
}

TEST_F(CameraInfo, FileStorageReadsTheStereoSamplesNamesAsTheRigAndStereoRectifyHaveThem) {
  const CvRectification cv = cv_rectify(rig_);
  cv::FileStorage in(files_.intrinsics.string(), cv::FileStorage::READ);
  ASSERT_TRUE(in.isOpened());
  cv::Mat M1, D1, M2, D2;
  in["M1"] >> M1;
  in["D1"] >> D1;
  in["M2"] >> M2;
  in["D2"] >> D2;
  EXPECT_LT(max_diff(eigen(M1), rig_.cameras[0].K()), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(M2), rig_.cameras[1].K()), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(D1), eigen(dist_mat(rig_.cameras[0]))), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(D2), eigen(dist_mat(rig_.cameras[1]))), kRoundTripTol);
  cv::FileStorage ex(files_.extrinsics.string(), cv::FileStorage::READ);
  ASSERT_TRUE(ex.isOpened());
  cv::Mat R, T, R1, R2, P1, P2, Q;
  ex["R"] >> R;
  ex["T"] >> T;
  ex["R1"] >> R1;
  ex["R2"] >> R2;
  ex["P1"] >> P1;
  ex["P2"] >> P2;
  ex["Q"] >> Q;
  EXPECT_LT(max_diff(eigen(R), rig_.R()), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(T), rig_.T()), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(R1), eigen(cv.R1)), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(R2), eigen(cv.R2)), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(P1), eigen(cv.P1)), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(P2), eigen(cv.P2)), kRoundTripTol);
  EXPECT_LT(max_diff(eigen(Q), eigen(cv.Q)), kRoundTripTol);
  // Q takes a rectified pixel and its disparity back to the point in the rectified left frame.
  const Vec3 p_C0(0.1, -0.05, 1.7);
  const Vec3 x = eigen(R1) * p_C0;
  const Vec3 l = (eigen(P1) * x.homogeneous()).hnormalized().homogeneous();
  const Vec3 r = (eigen(P2) * x.homogeneous()).hnormalized().homogeneous();
  const Eigen::Vector4d X = eigen(Q) * Eigen::Vector4d(l.x(), l.y(), l.x() - r.x(), 1.0);
  EXPECT_LT((X.hnormalized() - x).norm(), kGeometryTol);
}

TEST_F(CameraInfo, ACameraInfoPairWithTheExtrinsicsReadsBackAsTheSameRig) {
  const StereoRig back =
      read_camera_info_rig(files_.left, files_.right, files_.extrinsics, rig_.cameras[0].X_WC);
  expect_same_rig(rig_, back, kRoundTripTol);
  // Without a pose camera 0 is the world frame, as `trackgrasp calibrate` makes it.
  const StereoRig at_origin = read_camera_info_rig(files_.left, files_.right, files_.extrinsics);
  EXPECT_TRUE(at_origin.cameras[0].X_WC.isApprox(Pose::Identity(), 1e-15));
  EXPECT_LT(max_diff(at_origin.R(), rig_.R()), kRoundTripTol);
  EXPECT_LT((at_origin.T() - rig_.T()).norm(), kRoundTripTol);
}

TEST_F(CameraInfo, AnInvalidRigIsRefusedBeforeAnyFileIsWritten) {
  StereoRig bad = rig_;
  bad.cameras[1].fx = -1.0;
  const StereoFiles f = stereo_files_beside(dir_ / "sub" / "bad.yml");
  fs::create_directories(dir_ / "sub");
  EXPECT_THROW(write_stereo_files(f, bad), Error);
  EXPECT_TRUE(fs::is_empty(dir_ / "sub"));
}

TEST_F(CameraInfo, EveryMissingCameraInfoKeyIsAnErrorNamingFileAndKey) {
  for (const char* key : {"image_width", "image_height", "camera_matrix", "distortion_model",
                          "distortion_coefficients", "rectification_matrix", "projection_matrix"})
    for (int which = 0; which < 2; ++which) {
      SCOPED_TRACE(key);
      const StereoFiles f = with_edited_info(
          which, [&](YAML::Node& n) { n.remove(key); }, "edited.yaml");
      expect_refused(f, which == 0 ? f.left : f.right, key);
    }
}

TEST_F(CameraInfo, MalformedCameraInfoFieldsAreErrorsNamingFileAndField) {
  const auto edit = [&](auto fn, const std::string& key) {
    SCOPED_TRACE(key);
    const StereoFiles f = with_edited_info(1, fn, "edited.yaml");
    expect_refused(f, f.right, key);
  };
  edit([](YAML::Node& n) { n["camera_matrix"]["rows"] = 2; }, "camera_matrix");
  edit([](YAML::Node& n) { n["camera_matrix"]["data"][1] = 0.5; }, "camera_matrix");  // skew
  edit([](YAML::Node& n) { n["camera_matrix"]["data"][0] = -500.0; }, "camera_matrix");
  edit([](YAML::Node& n) { n["distortion_model"] = "rational_polynomial"; }, "distortion_model");
  edit([](YAML::Node& n) { n["distortion_coefficients"]["cols"] = 4; }, "distortion_coefficients");
  edit([](YAML::Node& n) { n["distortion_coefficients"]["data"][2] = "x"; },
       "distortion_coefficients");
  edit([](YAML::Node& n) { n["rectification_matrix"]["data"][0] = 2.0; }, "rectification_matrix");
  edit([](YAML::Node& n) { n["projection_matrix"]["cols"] = 3; }, "projection_matrix");
  edit([](YAML::Node& n) { n["projection_matrix"]["data"][4] = 1.0; }, "projection_matrix");
  edit([](YAML::Node& n) { n["image_width"] = 0; }, "image_width");
  edit([](YAML::Node& n) { n["image_width"] = 641; }, "image_width");  // not the left's size
  edit([](YAML::Node& n) { n["camera_name"] = YAML::Load("[a, b]"); }, "camera_name");
}

TEST_F(CameraInfo, ExtrinsicsMissingWrongOrFromAnotherRigAreErrorsNamingTheFile) {
  const cv::Mat R = cv_mat(rig_.R()), T = cv_mat(rig_.T());
  StereoFiles f = with_extrinsics(R, cv::Mat(), "no_t.yml");
  expect_refused(f, f.extrinsics, "T");
  f = with_extrinsics(cv::Mat(), T, "no_r.yml");
  expect_refused(f, f.extrinsics, "R");
  f = with_extrinsics(2.0 * R, T, "scaled_r.yml");
  expect_refused(f, f.extrinsics, "R");
  f = with_extrinsics(R, cv::Mat(cv::Mat::zeros(2, 1, CV_64F)), "short_t.yml");
  expect_refused(f, f.extrinsics, "T");
  // A consistent pair of files, but not this camera_info pair's: caught by the rectification.
  f = with_extrinsics(R, cv_mat(rig_.T() * 1.01), "other_t.yml");
  expect_refused(f, f.right, "projection_matrix");
  const Mat3 turned = Eigen::AngleAxisd(0.01, Vec3::UnitZ()).toRotationMatrix() * rig_.R();
  f = with_extrinsics(cv_mat(turned), T, "other_r.yml");
  expect_refused(f, f.right, "rectification_matrix");
}

TEST_F(CameraInfo, MissingOrNonYamlFilesAreErrorsNamingThem) {
  StereoFiles f = files_;
  f.right = dir_ / "absent.yaml";
  expect_refused(f, f.right, "");
  f = files_;
  f.left = dir_ / "garbage.yaml";
  std::ofstream(f.left) << "{ this: is: not yaml";
  expect_refused(f, f.left, "");
  f = files_;
  f.extrinsics = dir_;
  expect_refused(f, dir_, "");
}

}  // namespace
}  // namespace trackgrasp::core
