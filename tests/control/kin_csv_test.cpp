// The `trackgrasp kin` files (control/kin_csv.hpp): strict reading, exact writing.
#include "trackgrasp/control/kin_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

class KinCsv : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("kin_csv"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  template <typename Read>
  void expect_error(Read read, const std::string& text, const std::string& field) {
    const auto p = write("bad.csv", text);
    try {
      read(p);
      ADD_FAILURE() << "no error for:\n" << text;
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), p.string());
      EXPECT_EQ(e.field(), field) << e.what();
    }
  }
  std::filesystem::path dir_;
};

constexpr const char* kQ = "q1,q2,q3,q4,q5,q6\n";
constexpr const char* kPose = "r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz\n";

TEST_F(KinCsv, JointsAndPosesRoundTripBitForBit) {
  const auto q_file = write("q.csv", std::string(kQ) + "0.1,0.2,-0.3,0.4,0.5,0.6\n\n" +
                                         "0, 0.7853981633974483 ,3.141592653589793,0,0.5,0\r\n");
  const auto q = read_joint_csv(q_file);
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[0], (JointVector{0.1, 0.2, -0.3, 0.4, 0.5, 0.6}));
  EXPECT_EQ(q[1][1], 0.7853981633974483);
  EXPECT_EQ(run_kin_fk(q_file, dir_ / "poses.csv"), 2u);
  const auto X = read_pose_csv(dir_ / "poses.csv");
  ASSERT_EQ(X.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_TRUE(X[i].matrix() == puma560_fk(q[i]).matrix()) << "shortest round-trip digits";
  std::ifstream f(dir_ / "poses.csv");
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header + "\n", kPose);
}

TEST_F(KinCsv, IkWritesTheChoiceWithCountAndStatus) {
  const auto poses = dir_ / "poses.csv";
  write_pose_csv(poses, {puma560_fk({0.1, 0.6, -1.2, 0.3, 0.8, 0.2}), puma560_fk(kPuma560Qz),
                         core::make_pose(core::Mat3::Identity(), core::Vec3(2, 0, 0))});
  const auto seeds = write("seeds.csv", std::string(kQ) + "0.1,0.6,-1.2,0.3,0.8,0.2\n" +
                                            "0,0,0,0.25,0,0\n0,0,0,0,0,0\n");
  const auto c = run_kin_ik(poses, seeds, dir_ / "q.csv");
  ASSERT_EQ(c.size(), 3u);
  std::ifstream f(dir_ / "q.csv");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "q1,q2,q3,q4,q5,q6,n_solutions,status");
  std::getline(f, line);
  EXPECT_NE(line.find(",8,ok"), std::string::npos) << line;
  std::getline(f, line);
  EXPECT_NE(line.find(",singular_wrist"), std::string::npos) << line;
  EXPECT_EQ(line.substr(0, 10), "0,0,0,0.25") << "q4 kept at the seed's";
  std::getline(f, line);
  EXPECT_EQ(line, "0,0,0,0,0,0,0,out_of_reach_beyond_stretched_arm") << "holds at the seed";
}

TEST_F(KinCsv, BadJointFilesNameFileLineAndField) {
  expect_error(read_joint_csv, "q1,q2,q3,q4,q5\n0,0,0,0,0\n", "line 1, q6");
  expect_error(read_joint_csv, "q1,q2,q3,q4,q5,q6,q7\n", "line 1, q7");
  expect_error(read_joint_csv, "q1,q2,q4,q3,q5,q6\n", "line 1, q3");  // out of order
  expect_error(read_joint_csv, "q1,q2,q3,q4,q5,x\n", "line 1, x");
  expect_error(read_joint_csv, "", "line 1");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,0,0\n", "line 2, q6");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,0,0,0,0\n", "line 2, column 7");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,0,0,0\n0,abc,0,0,0,0\n", "line 3, q2");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,,0,0,0\n", "line 2, q3");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,nan,0,0\n", "line 2, q4");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,0,-inf,0\n", "line 2, q5");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,0,0,1e999\n", "line 2, q6");
  expect_error(read_joint_csv, std::string(kQ) + "0,0,0,0,0,1.5x\n", "line 2, q6");
  try {
    read_joint_csv(dir_ / "none.csv");
    ADD_FAILURE();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), (dir_ / "none.csv").string());
  }
}

TEST_F(KinCsv, BadPoseFilesNameFileLineAndField) {
  const std::string ok = "1,0,0,0.5,0,1,0,0,0,0,1,0.2\n";
  expect_error(read_pose_csv, std::string(kPose) + ok + "1,0,0,0.5,0,1,0,0,0,0,1\n", "line 3, pz");
  expect_error(read_pose_csv, std::string(kPose) + "1,0,0,0.5,0,1,0,0,0,0,1,inf\n", "line 2, pz");
  expect_error(read_pose_csv, std::string(kPose) + "1,0,0,0.5,0,1,0,0,0,0,2,0.2\n",
               "line 2, r11..r33");
  expect_error(read_pose_csv, std::string(kPose) + "1,0,0,0.5,0,1,0,0,0,0,-1,0.2\n",
               "line 2, r11..r33");  // a reflection
  expect_error(read_pose_csv, "r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33\n", "line 1, pz");
  // Six printed decimals are accepted and made a rotation again.
  const auto p = write("printed.csv", std::string(kPose) +
                                          "0.707107,-0.707107,0,0.5,0.707107,0.707107,0,0,0,0,"
                                          "1,0.2\n");
  const auto X = read_pose_csv(p);
  ASSERT_EQ(X.size(), 1u);
  EXPECT_LT(
      (X[0].linear().transpose() * X[0].linear() - core::Mat3::Identity()).cwiseAbs().maxCoeff(),
      1e-15);
}

TEST_F(KinCsv, SeedRowCountMustMatchAndNothingIsWrittenOnError) {
  const auto poses = dir_ / "poses.csv";
  write_pose_csv(poses, {puma560_fk(kPuma560Qn), puma560_fk(kPuma560Qz)});
  const auto seeds = write("seeds.csv", std::string(kQ) + "0,0,0,0,0,0\n");
  try {
    run_kin_ik(poses, seeds, dir_ / "q.csv");
    ADD_FAILURE();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), seeds.string());
    EXPECT_EQ(e.field(), "rows");
    EXPECT_NE(std::string(e.what()).find("expected 2 rows"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "q.csv"));
}

}  // namespace
}  // namespace trackgrasp::control
