// The Fig. 12 position equation X_WS · X_ST6 · X_T6T = X_WO · X_OG (transform_equation.hpp).
#include "trackgrasp/control/transform_equation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Vec3;

// Three 4x4 products and two rigid inverses of unit-sized rotations and sub-metre
// translations: a few ulps of 1, far below 1e-12.
constexpr double kResidualTol = 1e-12;
constexpr std::uint32_t kSeed = 515;

Pose random_pose(std::mt19937& rng, double extent_m) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-extent_m, extent_m);
  const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return core::make_pose(q.normalized().toRotationMatrix(), Vec3(u(rng), u(rng), u(rng)));
}

TEST(TransformEquation, SolvedX_ST6SatisfiesThePositionEquationToRounding) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> len(0.0, 0.3);
  double worst = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const TransformEquation eq = TransformEquation::with_gripper(random_pose(rng, 1.0), len(rng));
    const Pose X_WO = random_pose(rng, 1.0), X_OG = random_pose(rng, 0.2);
    const Pose X_ST6 = eq.solve_X_ST6(X_WO, X_OG);
    const double res = eq.residual(X_ST6, X_WO, X_OG);
    worst = std::max(worst, res);
    ASSERT_LT(res, kResidualTol) << "seed " << kSeed << ", sample " << n;
    // The tool form and the forward form agree with it.
    EXPECT_LT((eq.X_ST6_for_tool(X_WO * X_OG).matrix() - X_ST6.matrix()).cwiseAbs().maxCoeff(),
              kResidualTol);
    EXPECT_LT((eq.X_WT(X_ST6).matrix() - (X_WO * X_OG).matrix()).cwiseAbs().maxCoeff(),
              kResidualTol);
  }
  std::ostringstream w;
  w << worst;
  RecordProperty("worst_residual", w.str());
}

TEST(TransformEquation, GripperIsATranslationAlongT6sApproachAxis) {
  // X_WS = I, X_OG = I: T6 is the gripper length behind the object along its z axis.
  const TransformEquation eq = TransformEquation::with_gripper(Pose::Identity(), 0.15);
  const Pose X_WO = core::make_pose(
      Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix(), Vec3(0.5, 0.1, -0.1));
  const Pose X_ST6 = eq.solve_X_ST6(X_WO, Pose::Identity());
  // The object's z points down, so T6 sits 0.15 m above it.
  EXPECT_LT((X_ST6.translation() - Vec3(0.5, 0.1, 0.05)).norm(), 1e-15);
  EXPECT_TRUE(X_ST6.linear().isApprox(X_WO.linear(), 1e-15));
  EXPECT_DOUBLE_EQ(eq.X_T6T().translation().z(), 0.15);
}

TEST(TransformEquation, OneTickGivesJointsWhoseToolPoseIsTheGraspPose) {
  // The default scene: shoulder 0.31 m above the table, the tool pointing down 0.14 m above a
  // train on the track (world/world.hpp).
  const TransformEquation eq = TransformEquation::with_gripper(
      core::make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.31)), 0.15);
  const Pose X_WO = core::make_pose(Eigen::AngleAxisd(1.2, Vec3::UnitZ()).toRotationMatrix(),
                                    Vec3(0.6, -0.1, 0.01));
  Mat3 R_OG;
  R_OG << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // tool z down, x along the train's heading
  const Pose X_OG = core::make_pose(R_OG, Vec3(0.0, 0.0, 0.14));
  const IkChoice c = ik_for_grasp(eq, X_WO, X_OG, kPuma560Qz);
  ASSERT_EQ(c.status, IkStatus::kOk);
  EXPECT_LT(eq.residual(puma560_fk(c.q), X_WO, X_OG), 1e-9);  // the IK's round trip
  const IkChoice t = ik_for_tool(eq, X_WO * X_OG, kPuma560Qz);
  EXPECT_EQ(t.q, c.q);
}

TEST(TransformEquation, BadConfigurationIsAnErrorNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expect_error = [](auto make, const std::string& field) {
    try {
      make();
      ADD_FAILURE() << "no error for " << field;
    } catch (const core::Error& e) {
      EXPECT_EQ(e.field(), field);
    }
  };
  expect_error([] { TransformEquation::with_gripper(Pose::Identity(), -0.1); }, "gripper_length_m");
  expect_error([&] { TransformEquation::with_gripper(Pose::Identity(), nan); }, "gripper_length_m");
  Pose sheared = Pose::Identity();
  sheared.linear()(0, 1) = 0.1;
  expect_error([&] { TransformEquation(sheared, Pose::Identity()); }, "X_WS");
  Pose bad = Pose::Identity();
  bad.translation().x() = nan;
  expect_error([&] { TransformEquation(Pose::Identity(), bad); }, "X_T6T");
}

}  // namespace
}  // namespace trackgrasp::control
