// `trackgrasp calibrate` end to end: the built binary, run as a user would.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/camera.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;
namespace fs = std::filesystem;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A binary PGM (cv::imread reads it) of one grey level: an image with no board in it.
void write_blank_pgm(const fs::path& p, int w, int h) {
  std::ofstream f(p, std::ios::binary);
  f << "P5\n" << w << " " << h << "\n255\n";
  for (int i = 0; i < w * h; ++i) f.put(static_cast<char>(128));
}

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_scratch_dir("calibrate_cli");
    fs::create_directories(in_ = dir_ / "in");
    fs::create_directories(out_ = dir_ / "out");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string rig() const { return (out_ / "rig.yml").string(); }
  std::string in(const std::string& pattern) const { return (in_ / pattern).string(); }

  // A failed command must say why in one line naming `culprit`, exit non-zero and write
  // nothing into the output folder.
  void expect_clean_failure(std::vector<std::string> args, const std::string& culprit) {
    args.insert(args.begin(), {TRACKGRASP_CLI, "calibrate"});
    if (std::find(args.begin(), args.end(), "--out") == args.end())
      args.insert(args.end(), {"--out", rig()});
    const auto r = run_command(args);
    SCOPED_TRACE(r.err);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(lines(r.err), 1) << "expected a one-line reason";
    EXPECT_NE(r.err.find(culprit), std::string::npos) << "the error should name " << culprit;
    EXPECT_TRUE(fs::is_empty(out_)) << "a failed run left output behind";
  }
  // Two pairs of blank images: readable, same size, no board.
  void make_blank_pairs(int n) {
    for (int k = 0; k < n; ++k) {
      write_blank_pgm(in_ / ("left" + std::to_string(k) + ".pgm"), 64, 48);
      write_blank_pgm(in_ / ("right" + std::to_string(k) + ".pgm"), 64, 48);
    }
  }
  fs::path dir_, in_, out_;
};

TEST_F(CalibrateCli, RealPairsGiveAReadableRigAndAPairWithoutABoardIsSkippedWithAWarning) {
  TRACKGRASP_REQUIRE_DATA_FILE(left01, "left01.jpg");
  for (const auto& e : fs::directory_iterator(*left01_dir)) {
    const std::string name = e.path().filename().string();
    if ((name.rfind("left", 0) == 0 || name.rfind("right", 0) == 0) &&
        e.path().extension() == ".jpg")
      fs::copy_file(e.path(), in_ / name);
  }
  write_blank_pgm(in_ / "left15.pgm", 640, 480);
  write_blank_pgm(in_ / "right15.pgm", 640, 480);
  // Camera 0 a quarter turn about z and 1 m up in the world.
  const std::string world = "0,-1,0,0, 1,0,0,0, 0,0,1,1, 0,0,0,1";
  const auto r =
      run_command({TRACKGRASP_CLI, "calibrate", "--left", in("left*"), "--right", in("right*"),
                   "--board", "9x6", "--square", "0.025", "--out", rig(), "--world", world});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pairs used 13, rejected 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stereo: RMS"), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left15.pgm"), std::string::npos) << r.err;

  const core::StereoRig rig = core::read_rig(this->rig());
  EXPECT_EQ(rig.cameras[0].width, 640);
  EXPECT_LT(rig.baseline_m(), 0.2);
  core::Mat4 expected;
  expected << 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1;
  EXPECT_LT((rig.cameras[0].X_WC.matrix() - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(std::distance(fs::directory_iterator(out_), {}), 5);  // no temporary left
  EXPECT_NE(r.out.find("rig.left.yaml"), std::string::npos) << r.out;

  // Beside the rig: ROS camera_info per camera, parsed here with yaml-cpp alone, K and D the
  // rig's to 1e-12; and OpenCV's stereo_calib pair, read with cv::FileStorage.
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& cam = rig.cameras[i];
    const YAML::Node n =
        YAML::LoadFile((out_ / (i == 0 ? "rig.left.yaml" : "rig.right.yaml")).string());
    EXPECT_EQ(n["image_width"].as<int>(), 640);
    EXPECT_EQ(n["image_height"].as<int>(), 480);
    EXPECT_EQ(n["distortion_model"].as<std::string>(), "plumb_bob");
    const auto K = n["camera_matrix"]["data"].as<std::vector<double>>();
    const auto D = n["distortion_coefficients"]["data"].as<std::vector<double>>();
    ASSERT_EQ(K.size(), 9u);
    ASSERT_EQ(D.size(), 5u);
    for (int k = 0; k < 9; ++k)
      EXPECT_NEAR(K[static_cast<std::size_t>(k)], cam.K()(k / 3, k % 3), 1e-12);
    for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(D[k], cam.dist[k], 1e-12);
    const auto P = n["projection_matrix"]["data"].as<std::vector<double>>();
    ASSERT_EQ(P.size(), 12u);
    if (i == 1) {
      EXPECT_NEAR(P[3], -P[0] * rig.baseline_m(), 1e-9) << "ROS: Tx = -fx' baseline";
    }
  }
  cv::FileStorage ex((out_ / "rig.extrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat T;
  ex["T"] >> T;
  ASSERT_EQ(T.total(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(T.at<double>(k), rig.T()(k), 1e-12);
  cv::FileStorage in((out_ / "rig.intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat M2;
  in["M2"] >> M2;
  ASSERT_EQ(M2.rows, 3);
  EXPECT_NEAR(M2.at<double>(0, 0), rig.cameras[1].fx, 1e-12);
}

TEST_F(CalibrateCli, HelpShowsAnExample) {
  const auto r = run_command({TRACKGRASP_CLI, "calibrate", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("trackgrasp calibrate --left"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rig.left.yaml"), std::string::npos) << "the files beside the rig";
}

TEST_F(CalibrateCli, GlobMatchingNothingIsAnErrorNamingThePattern) {
  make_blank_pairs(3);
  expect_clean_failure({"--left", in("nothing_*.png"), "--right", in("right*")}, "nothing_*.png");
  expect_clean_failure({"--left", in("left*"), "--right", in("nope_*.jpg")}, "nope_*.jpg");
}

TEST_F(CalibrateCli, DifferentNumbersOfLeftAndRightImagesIsAnError) {
  make_blank_pairs(3);
  expect_clean_failure({"--left", in("left*"), "--right", in("right[01].pgm")}, "--left/--right");
}

TEST_F(CalibrateCli, UnreadableImageIsAnErrorNamingIt) {
  make_blank_pairs(3);
  std::ofstream(in_ / "left1.pgm", std::ios::trunc) << "this is not an image";
  expect_clean_failure({"--left", in("left*"), "--right", in("right*")}, "left1.pgm");
}

TEST_F(CalibrateCli, TooFewPairsWithABoardIsAnErrorNamingTheImages) {
  make_blank_pairs(3);
  expect_clean_failure({"--left", in("left*"), "--right", in("right*")}, "left0.pgm");
}

TEST_F(CalibrateCli, MalformedBoardOrSquareIsAnErrorNamingTheFlag) {
  make_blank_pairs(3);
  const std::vector<std::string> io = {"--left", in("left*"), "--right", in("right*")};
  for (const std::string board : {"9by6", "9x", "2x6", "0x0", "9x6x2"}) {
    SCOPED_TRACE(board);
    auto a = io;
    a.insert(a.end(), {"--board", board});
    expect_clean_failure(a, "--board");
  }
  for (const std::string square : {"abc", "0", "-0.025", "nan", "0.025m", ""}) {
    SCOPED_TRACE(square);
    auto a = io;
    a.insert(a.end(), {"--square", square});
    expect_clean_failure(a, "--square");
  }
}

TEST_F(CalibrateCli, MalformedWorldPoseIsAnErrorNamingTheFlag) {
  make_blank_pairs(3);
  const std::vector<std::string> io = {"--left", in("left*"), "--right", in("right*")};
  for (const std::string world :
       {"1,0,0", "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,x", "2,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1",
        "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1,5"}) {
    SCOPED_TRACE(world);
    auto a = io;
    a.insert(a.end(), {"--world", world});
    expect_clean_failure(a, "--world");
  }
}

TEST_F(CalibrateCli, MissingRequiredFlagsOrAnOutputFolderThatDoesNotExistAreErrors) {
  make_blank_pairs(3);
  expect_clean_failure({"--right", in("right*")}, "--left");
  expect_clean_failure({"--left", in("left*")}, "--right");
  expect_clean_failure({"--left", in("left*"), "--right", in("right*"), "--out",
                        (out_ / "missing" / "rig.yml").string()},
                       "missing");
  const auto r =
      run_command({TRACKGRASP_CLI, "calibrate", "--left", in("left*"), "--right", in("right*")});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace trackgrasp
