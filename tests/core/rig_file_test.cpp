// Rig files: the round trip, what other OpenCV code sees in them, and every way read_rig refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <set>

#include "support/test_support.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

constexpr double kRoundTripTol = 1e-12;  // the brief's bound; YAML doubles carry 17 digits

using testing::sample_rig;

class RigFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("rig_file"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path path(const std::string& name) const { return dir_ / name; }

  // The sample rig's file, key by key, as a plain map a test can edit before writing it with
  // cv::FileStorage (so the bad files are ones another tool could have produced).
  std::map<std::string, cv::Mat> good_entries() const {
    const StereoRig rig = sample_rig();
    const auto m = [](const auto& e) {
      cv::Mat out(static_cast<int>(e.rows()), static_cast<int>(e.cols()), CV_64F);
      for (int r = 0; r < out.rows; ++r)
        for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = e(r, c);
      return out;
    };
    std::map<std::string, cv::Mat> e;
    for (int i = 0; i < 2; ++i) {
      const PinholeCamera& c = rig.cameras[static_cast<std::size_t>(i)];
      const std::string n = std::to_string(i + 1);
      e["K" + n] = m(c.K());
      e["D" + n] = m(Eigen::Matrix<double, 1, 5>(c.dist.data()));
      e["X_WC" + n] = m(c.X_WC.matrix());
    }
    e["R"] = m(rig.R());
    e["T"] = m(rig.T());
    return e;
  }

  std::filesystem::path write_entries(const std::map<std::string, cv::Mat>& mats,
                                      const std::set<std::string>& omit = {},
                                      const std::string& width = "640") const {
    const auto p = path("edited.yml");
    cv::FileStorage fs(p.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!omit.count("image_width")) {
      if (width == "text")
        fs << "image_width"
           << "wide";
      else
        fs << "image_width" << std::stoi(width);
    }
    if (!omit.count("image_height")) fs << "image_height" << 480;
    for (const auto& [k, v] : mats)
      if (!omit.count(k)) fs << k << v;
    fs.release();
    return p;
  }

  // read_rig(file) must throw an Error naming the file and `key`.
  void expect_refused(const std::filesystem::path& file, const std::string& key) const {
    try {
      read_rig(file);
      ADD_FAILURE() << "read_rig accepted a file with a bad " << key;
    } catch (const Error& e) {
      EXPECT_EQ(e.source(), file.string()) << e.what();
      EXPECT_EQ(e.field(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos);
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
    }
  }

  void expect_refused_with(const std::string& key, const cv::Mat& value) const {
    auto e = good_entries();
    e[key] = value;
    expect_refused(write_entries(e), key);
  }

  std::filesystem::path dir_;
};

TEST_F(RigFile, WriteThenReadGivesTheSameRig) {
  const StereoRig rig = sample_rig();
  write_rig(path("rig.yml"), rig);
  const StereoRig back = read_rig(path("rig.yml"));
  for (std::size_t i = 0; i < 2; ++i) {
    const PinholeCamera& a = rig.cameras[i];
    const PinholeCamera& b = back.cameras[i];
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_NEAR(a.fx, b.fx, kRoundTripTol);
    EXPECT_NEAR(a.fy, b.fy, kRoundTripTol);
    EXPECT_NEAR(a.cx, b.cx, kRoundTripTol);
    EXPECT_NEAR(a.cy, b.cy, kRoundTripTol);
    for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(a.dist[k], b.dist[k], kRoundTripTol);
    EXPECT_LT((a.X_WC.matrix() - b.X_WC.matrix()).cwiseAbs().maxCoeff(), kRoundTripTol);
  }
  EXPECT_LT((rig.R() - back.R()).cwiseAbs().maxCoeff(), kRoundTripTol);
  EXPECT_LT((rig.T() - back.T()).norm(), kRoundTripTol);
  // Atomic: nothing but the rig is left in the folder.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);
}

TEST_F(RigFile, PlainOpenCvCodeReadsTheKeysItKnows) {
  write_rig(path("rig.yml"), sample_rig());
  cv::FileStorage fs(path("rig.yml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 480);
  const std::map<std::string, cv::Size> shapes = {
      {"K1", {3, 3}}, {"D1", {5, 1}}, {"K2", {3, 3}},    {"D2", {5, 1}},
      {"R", {3, 3}},  {"T", {1, 3}},  {"X_WC1", {4, 4}}, {"X_WC2", {4, 4}}};
  for (const auto& [key, size] : shapes) {
    cv::Mat m;
    fs[key] >> m;
    EXPECT_EQ(m.type(), CV_64F) << key;
    EXPECT_EQ(m.size(), size) << key;  // cv::Size is (cols, rows)
  }
  cv::Mat K1;
  fs["K1"] >> K1;
  EXPECT_NEAR(K1.at<double>(0, 0), sample_rig().cameras[0].fx, kRoundTripTol);
}

TEST_F(RigFile, FloatMatricesAndTransposedVectorsAreAccepted) {
  auto e = good_entries();
  for (auto& [k, v] : e) v.convertTo(v, CV_32F);
  e["T"] = e["T"].t();
  e["D2"] = e["D2"].t();
  // Floats carry ~7 digits: the rotations stay within kRotationTolerance, R/T within
  // kRigConsistencyTolerance (camera.hpp).
  const StereoRig rig = read_rig(write_entries(e));
  EXPECT_NEAR(rig.cameras[1].fx, 538.4, 1e-4);
}

TEST_F(RigFile, WriteRefusesAnInvalidRigAndLeavesNoFile) {
  StereoRig rig = sample_rig();
  rig.cameras[1].fy = 0.0;
  EXPECT_THROW(write_rig(path("rig.yml"), rig), Error);
  rig = sample_rig();
  rig.cameras[1].width = 320;
  EXPECT_THROW(write_rig(path("rig.yml"), rig), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir_));
}

TEST_F(RigFile, WriteIntoAMissingFolderIsAnErrorNamingTheFile) {
  const auto target = path("no_such_dir") / "rig.yml";
  try {
    write_rig(target, sample_rig());
    ADD_FAILURE() << "wrote into a missing folder";
  } catch (const Error& e) {
    EXPECT_EQ(e.source(), target.string());
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir_));
}

TEST_F(RigFile, MissingFileIsAnErrorNamingIt) { expect_refused(path("absent.yml"), ""); }

TEST_F(RigFile, FileThatIsNotFileStorageIsAnErrorNamingIt) {
  const auto bin = path("photo.yml");
  {
    std::ofstream f(bin, std::ios::binary);
    f << "\x89PNG\r\n\x1a\n";
    for (int i = 0; i < 500; ++i) f.put(static_cast<char>((i * 7919) & 0xFF));
  }
  expect_refused(bin, "");
  const auto text = path("notes.yml");
  std::ofstream(text) << "this: [is, not\n  a: {rig\n";
  expect_refused(text, "");
  const auto list = path("list.yml");
  std::ofstream(list) << "%YAML:1.0\n---\n- 1\n- 2\n";
  expect_refused(list, "");
}

TEST_F(RigFile, EveryMissingKeyIsAnErrorNamingTheKey) {
  for (const std::string key :
       {"image_width", "image_height", "K1", "D1", "K2", "D2", "R", "T", "X_WC1", "X_WC2"}) {
    SCOPED_TRACE(key);
    expect_refused(write_entries(good_entries(), {key}), key);
  }
}

TEST_F(RigFile, ImageSizeThatIsNotAPositiveWholeNumberIsAnError) {
  expect_refused(write_entries(good_entries(), {}, "0"), "image_width");
  expect_refused(write_entries(good_entries(), {}, "text"), "image_width");
}

TEST_F(RigFile, ImageSidesBeyondTheBoundAreErrorsOnReadingAndWriting) {
  expect_refused(write_entries(good_entries(), {}, std::to_string(kMaxImageSide + 1)),
                 "image_width");
  StereoRig rig = sample_rig();
  rig.cameras[0].width = rig.cameras[1].width = kMaxImageSide + 1;
  EXPECT_THROW(write_rig(path("rig.yml"), rig), Error);
  EXPECT_FALSE(std::filesystem::exists(path("rig.yml")));
}

// Found by fuzz/fuzz_rig (inputs in fuzz/regressions/fuzz_rig/, replayed below): OpenCV's `node >>
// mat` allocates rows x cols from the header before looking at the data, so "rows: ;" (read as a
// huge number) asked for 48 GB and aborted the process. The header is now checked first; every
// shape, dt and count below is refused.
TEST_F(RigFile, MatrixHeadersAreCheckedBeforeOpenCvAllocatesFromThem) {
  write_rig(path("good.yml"), sample_rig());
  const std::string good = testing::read_file_bytes(path("good.yml"));
  const std::string header = "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n";
  const auto at = good.find(header);
  ASSERT_NE(at, std::string::npos) << good;
  for (const std::string bad :
       {"R: !!opencv-matrix\n   rows: ;\n   cols: 3\n   dt: d\n",
        "R: !!opencv-matrix\n   rows: 2000000000\n   cols: 2000000000\n   dt: d\n",
        "R: !!opencv-matrix\n   rows: 3\n   cols: 3.5\n   dt: d\n",
        "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: u\n",
        "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: [d]\n",
        "R: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n"}) {
    SCOPED_TRACE(bad);
    std::string text = good;
    text.replace(at, header.size(), bad);
    try {
      read_rig_text(text, "edited.yml");
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.field(), "R") << e.what();
    }
  }
}

// fuzz/regressions/fuzz_rig/: besides the two matrix headers above, texts on which OpenCV 4.6's
// YAML parser loops forever (opencv_parser_hangs*.yml, one of them well-formed YAML) or throws
// std::length_error instead of cv::Exception. read_rig now parses rig files with yaml-cpp.
TEST_F(RigFile, EveryFuzzRegressionInputIsRefusedWithAnError) {
  const auto inputs = testing::fuzz_regression_inputs("fuzz_rig");
  EXPECT_FALSE(inputs.empty()) << "fuzz/regressions/fuzz_rig/ holds the inputs found so far";
  for (const auto& file : inputs) {
    SCOPED_TRACE(file.string());
    EXPECT_THROW(read_rig_text(testing::read_file_bytes(file), file.string()), Error);
    try {
      read_rig(file);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.source(), file.string());
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
    }
  }
}

TEST_F(RigFile, TextReaderAgreesWithTheFileReader) {
  write_rig(path("rig.yml"), sample_rig());
  const StereoRig a = read_rig(path("rig.yml"));
  const StereoRig b = read_rig_text(testing::read_file_bytes(path("rig.yml")), "rig.yml");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.cameras[i].width, b.cameras[i].width);
    EXPECT_EQ(a.cameras[i].fx, b.cameras[i].fx);
    EXPECT_EQ(a.cameras[i].dist, b.cameras[i].dist);
    EXPECT_TRUE(a.cameras[i].X_WC.matrix() == b.cameras[i].X_WC.matrix());
  }
  EXPECT_THROW(read_rig_text("", "empty.yml"), Error);
  EXPECT_THROW(read_rig_text(std::string(kMaxRigFileBytes + 1, ' '), "big.yml"), Error);
}

TEST_F(RigFile, WrongMatrixShapesAreErrorsNamingTheKey) {
  expect_refused_with("K1", cv::Mat::eye(3, 4, CV_64F));
  expect_refused_with("D1", cv::Mat::zeros(1, 4, CV_64F));
  expect_refused_with("D2", cv::Mat::zeros(1, 8, CV_64F));
  expect_refused_with("R", cv::Mat::eye(4, 4, CV_64F));
  expect_refused_with("T", cv::Mat::zeros(4, 1, CV_64F));
  expect_refused_with("X_WC2", cv::Mat::eye(3, 4, CV_64F));
}

TEST_F(RigFile, WrongElementTypeOrANonMatrixIsAnError) {
  cv::Mat k;
  good_entries()["K2"].convertTo(k, CV_32S);
  expect_refused_with("K2", k);
  expect_refused_with("T", cv::Mat(1, 3, CV_64FC3, cv::Scalar(0, 0, 0)));  // 3 channels
  auto e = good_entries();
  e.erase("R");
  const auto p = write_entries(e);
  std::ofstream(p, std::ios::app) << "R: 3.\n";  // a number where a matrix belongs
  expect_refused(p, "R");
}

TEST_F(RigFile, NonFiniteElementsAreErrors) {
  for (const std::string key : {"K1", "D2", "R", "T", "X_WC1"}) {
    SCOPED_TRACE(key);
    cv::Mat m = good_entries()[key].clone();
    m.at<double>(0, 0) = key == "D2" ? NAN : INFINITY;
    expect_refused_with(key, m);
  }
}

TEST_F(RigFile, NonPositiveFocalLengthOrSkewIsAnError) {
  cv::Mat K = good_entries()["K1"].clone();
  K.at<double>(0, 0) = 0.0;
  expect_refused_with("K1", K);
  K = good_entries()["K2"].clone();
  K.at<double>(1, 1) = -500.0;
  expect_refused_with("K2", K);
  K = good_entries()["K1"].clone();
  K.at<double>(0, 1) = 0.5;  // skew: the model has none
  expect_refused_with("K1", K);
  K = good_entries()["K1"].clone();
  K.at<double>(2, 2) = 2.0;
  expect_refused_with("K1", K);
}

TEST_F(RigFile, NonOrthonormalRotationsAreErrors) {
  cv::Mat R = good_entries()["R"] * 1.001;
  expect_refused_with("R", R);
  cv::Mat mirror = good_entries()["R"].clone();
  mirror.col(0) *= -1.0;  // orthonormal but det −1
  expect_refused_with("R", mirror);
  cv::Mat X = good_entries()["X_WC2"].clone();
  X(cv::Rect(0, 0, 3, 3)) *= 1.001;
  expect_refused_with("X_WC2", X);
  X = good_entries()["X_WC1"].clone();
  X.at<double>(3, 1) = 0.5;
  expect_refused_with("X_WC1", X);
}

TEST_F(RigFile, RAndTThatDisagreeWithThePosesAreErrorsBeyondTheStatedTolerance) {
  // A valid rotation, 0.01 rad away from the poses' R.
  const Mat3 turn = Eigen::AngleAxisd(0.01, Vec3(0, 0, 1)).toRotationMatrix();
  const Mat3 R = turn * sample_rig().R();
  cv::Mat Rcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rcv.at<double>(r, c) = R(r, c);
  expect_refused_with("R", Rcv);
  cv::Mat T = good_entries()["T"].clone();
  T.at<double>(0) += 1e-3;  // 1 mm
  expect_refused_with("T", T);
  // Within the tolerance (half of it) the file is accepted.
  T = good_entries()["T"].clone();
  T.at<double>(1) += 0.5 * kRigConsistencyTolerance;
  auto e = good_entries();
  e["T"] = T;
  EXPECT_NO_THROW(read_rig(write_entries(e)));
}

}  // namespace
}  // namespace trackgrasp::core
