// The URDF export (sim/urdf_export.hpp) read back by independent tools: urdfdom parses it, KDL
// builds its chains (kdl_parser), and KDL's forward kinematics agree with the project's
// control::puma560_fk (`trackgrasp kin fk`) and the tool frame to 1e-9 at 1000 random joint
// vectors inside the limits (issue 25).
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>
#include <sstream>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/sim/scenario.hpp"
#include "trackgrasp/sim/urdf_export.hpp"

namespace trackgrasp::sim {
namespace {

constexpr double kTol = 1e-9;

core::Pose pose_of(const KDL::Frame& f) {
  core::Pose X = core::Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = f.M(r, c);
    X.translation()[r] = f.p[r];
  }
  return X;
}

double pose_gap(const core::Pose& a, const core::Pose& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

// A shoulder off the origin and turned about all three axes, so the base joint's rpy is used.
core::Pose test_X_WS() {
  const core::Mat3 R =
      (Eigen::AngleAxisd(0.3, core::Vec3::UnitZ()) * Eigen::AngleAxisd(-0.2, core::Vec3::UnitY()) *
       Eigen::AngleAxisd(0.1, core::Vec3::UnitX()))
          .toRotationMatrix();
  return core::make_pose(R, core::Vec3(0.05, -0.02, 0.31));
}

TEST(UrdfExport, UrdfdomReadsTheJointsTheirLimitsAndTheGeometry) {
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(puma560_urdf(test_X_WS(), 0.15, 0.09));
  ASSERT_TRUE(m) << "urdfdom could not parse the export";
  EXPECT_EQ(m->getName(), "puma560");
  for (int i = 1; i <= 6; ++i) {
    const urdf::JointConstSharedPtr j = m->getJoint("joint_" + std::to_string(i));
    ASSERT_TRUE(j) << "joint_" << i;
    EXPECT_EQ(j->type, urdf::Joint::REVOLUTE);
    const control::JointLimits& lim = control::kPuma560Joints[static_cast<std::size_t>(i - 1)];
    ASSERT_TRUE(j->limits);
    EXPECT_DOUBLE_EQ(j->limits->lower, lim.min_rad);
    EXPECT_DOUBLE_EQ(j->limits->upper, lim.max_rad);
    EXPECT_DOUBLE_EQ(j->limits->velocity, lim.max_speed_radps);
    const urdf::LinkConstSharedPtr link = m->getLink("link_" + std::to_string(i));
    ASSERT_TRUE(link);
    EXPECT_FALSE(link->visual_array.empty()) << "link_" << i;
    EXPECT_EQ(link->visual_array.size(), link->collision_array.size()) << "link_" << i;
  }
  for (const char* f : {"finger_left_joint", "finger_right_joint"}) {
    const urdf::JointConstSharedPtr j = m->getJoint(f);
    ASSERT_TRUE(j) << f;
    EXPECT_EQ(j->type, urdf::Joint::PRISMATIC);
    EXPECT_DOUBLE_EQ(j->limits->upper, 0.045);
  }
  EXPECT_TRUE(m->getLink("tool"));
  EXPECT_TRUE(m->getLink("flange"));
}

TEST(UrdfExport, KdlForwardKinematicsAgreeWithPuma560FkAndTheToolFrame) {
  const core::Pose X_WS = test_X_WS();
  constexpr double kGripperM = 0.15;
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(puma560_urdf(X_WS, kGripperM, 0.09));
  ASSERT_TRUE(m);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromUrdfModel(*m, tree));
  KDL::Chain arm, whole;
  ASSERT_TRUE(tree.getChain("base_link", "flange", arm));
  ASSERT_TRUE(tree.getChain("world", "tool", whole));
  ASSERT_EQ(arm.getNrOfJoints(), 6u);
  ASSERT_EQ(whole.getNrOfJoints(), 6u);
  KDL::ChainFkSolverPos_recursive fk_arm(arm), fk_whole(whole);
  std::mt19937_64 rng(25);
  double worst_arm = 0.0, worst_tool = 0.0;
  for (int n = 0; n < 1000; ++n) {
    control::JointVector q;
    KDL::JntArray jq(6);
    for (int i = 0; i < 6; ++i) {
      const control::JointLimits& lim = control::kPuma560Joints[static_cast<std::size_t>(i)];
      q[static_cast<std::size_t>(i)] =
          std::uniform_real_distribution<double>(lim.min_rad, lim.max_rad)(rng);
      jq(static_cast<unsigned>(i)) = q[static_cast<std::size_t>(i)];
    }
    KDL::Frame f_arm, f_tool;
    ASSERT_GE(fk_arm.JntToCart(jq, f_arm), 0);
    ASSERT_GE(fk_whole.JntToCart(jq, f_tool), 0);
    const core::Pose X_ST6 = control::puma560_fk(q);
    const core::Pose X_WT =
        X_WS * X_ST6 * core::make_pose(core::Mat3::Identity(), core::Vec3(0, 0, kGripperM));
    worst_arm = std::max(worst_arm, pose_gap(pose_of(f_arm), X_ST6));
    worst_tool = std::max(worst_tool, pose_gap(pose_of(f_tool), X_WT));
  }
  std::printf(
      "KDL vs puma560_fk over 1000 joint vectors: X_ST6 %.2e, X_WT %.2e (m / rotation "
      "element)\n",
      worst_arm, worst_tool);
  EXPECT_LT(worst_arm, kTol);
  EXPECT_LT(worst_tool, kTol);
}

TEST(UrdfExport, TheCliWritesTheScenariosRobotAndRefusesABadScenarioWithoutAFile) {
  const auto dir = testing::make_scratch_dir("export_urdf");
  const auto out = dir / "puma560.urdf";
  const auto r = testing::run_command({TRACKGRASP_CLI, "export", "urdf", "--set",
                                       "world.gripper_length_m=0.2", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  const SimScenario s = load_sim_scenario("default", {"world.gripper_length_m=0.2"});
  EXPECT_EQ(text.str(), puma560_urdf(s.run.world.X_WS, 0.2, s.run.control.gripper.open_width_m));
  EXPECT_TRUE(urdf::parseURDF(text.str()));
  const auto bad = dir / "bad.urdf";
  const auto e = testing::run_command({TRACKGRASP_CLI, "export", "urdf", "--set",
                                       "world.gripper_length_m=-1", "--out", bad.string()});
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("world.gripper_length_m"), std::string::npos) << e.err;
  EXPECT_FALSE(std::filesystem::exists(bad));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::sim
