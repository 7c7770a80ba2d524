// RCCL's Drive transform (drive.hpp): D(0) = I, A·D(1) = B, a straight segment, the approach
// turning about one fixed axis — and the same line held in a moving object's frame.
#include "trackgrasp/control/drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "trackgrasp/control/transform_equation.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Vec3;

// Products of a few unit rotations and sub-metre vectors: rounding is a few 1e-16.
constexpr double kTol = 1e-12;
constexpr std::uint32_t kSeed = 1981;  // Paul's book

Pose random_pose(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return core::make_pose(q.normalized().toRotationMatrix(), Vec3(u(rng), u(rng), u(rng)));
}

double max_abs(const Pose& A, const Pose& B) {
  return (A.matrix() - B.matrix()).topRows<3>().cwiseAbs().maxCoeff();
}

void expect_drive_properties(const Pose& X_FA, const Pose& X_FB, const std::string& what) {
  SCOPED_TRACE(what);
  const DriveMotion d(X_FA, X_FB);
  EXPECT_LT(max_abs(d.D(0.0), Pose::Identity()), 1e-15) << "D(0) = I";
  EXPECT_LT(max_abs(X_FA * d.D(1.0), X_FB), kTol) << "A·D(1) = B";
  EXPECT_LT(max_abs(d.X_FT(1.0), X_FB), kTol);
  const Vec3 p_A = X_FA.translation(), p_B = X_FB.translation();
  const Vec3 a_A = X_FA.linear().col(2);
  const Vec3 k_F = X_FA.linear() * d.k_A();  // the fixed axis, in F
  EXPECT_LT(std::abs(k_F.dot(a_A)), kTol) << "k ⟂ a_A";
  EXPECT_LT(std::abs(k_F.dot(X_FB.linear().col(2))), kTol) << "k ⟂ a_B";
  for (int i = 0; i <= 20; ++i) {
    const double r = i / 20.0;
    const Pose X_FT = d.X_FT(r);
    // The tool origin on the segment, at the fraction r of it.
    EXPECT_LT((X_FT.translation() - (p_A + r * (p_B - p_A))).norm(), kTol) << "r " << r;
    // The approach vector turned about the fixed k by r·θ: a constant rate.
    const Vec3 a_r = X_FT.linear().col(2);
    EXPECT_LT((a_r - Eigen::AngleAxisd(r * d.theta_rad(), k_F) * a_A).norm(), kTol) << "r " << r;
    EXPECT_LT(std::abs(a_r.dot(k_F)), kTol) << "a(r) stays ⟂ k";
    // What remains is the twist r·φ about the approach itself.
    const Mat3 twist =
        (Eigen::AngleAxisd(r * d.theta_rad(), d.k_A()).toRotationMatrix()).transpose() *
        d.D(r).linear();
    EXPECT_LT((twist - Eigen::AngleAxisd(r * d.phi_rad(), Vec3::UnitZ()).toRotationMatrix())
                  .cwiseAbs()
                  .maxCoeff(),
              kTol)
        << "r " << r;
  }
}

TEST(Drive, RandomPosePairsHaveEveryPropertyOfPaulsDrive) {
  std::mt19937 rng(kSeed);
  for (int n = 0; n < 500; ++n)
    expect_drive_properties(random_pose(rng), random_pose(rng),
                            "seed " + std::to_string(kSeed) + ", pair " + std::to_string(n));
}

TEST(Drive, ParallelAndOppositeApproachesWhereTheAxisIsUndefined) {
  // θ = 0 (a_B = a_A: ψ is atan2(0, 0)) and θ = π (a_B = −a_A): A·D(1) = B must still hold.
  const Pose A = core::make_pose(
      Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()).toRotationMatrix(), Vec3(0.3, 0.2, 0.1));
  const Pose twist_only =
      A * core::make_pose(Eigen::AngleAxisd(1.3, Vec3::UnitZ()).toRotationMatrix(),
                          Vec3(0.1, -0.2, 0.05));
  expect_drive_properties(A, twist_only, "θ = 0");
  EXPECT_NEAR(DriveMotion(A, twist_only).theta_rad(), 0.0, 1e-12);
  EXPECT_NEAR(DriveMotion(A, twist_only).phi_rad(), 1.3, 1e-12);
  const Pose upside_down =
      A * core::make_pose(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix(),
                          Vec3(0.0, 0.0, 0.2));
  expect_drive_properties(A, upside_down, "θ = π");
  EXPECT_NEAR(DriveMotion(A, upside_down).theta_rad(), std::numbers::pi, 1e-12);
  expect_drive_properties(A, A, "A = B");
  EXPECT_LT(max_abs(DriveMotion(A, A).D(0.5), Pose::Identity()), 1e-15);
}

TEST(Drive, PaulsAnglesMatchTheClosedForm) {
  // ψ and θ as PUMA560.md writes them, from A's n, o, a and B's approach.
  std::mt19937 rng(kSeed + 1);
  for (int n = 0; n < 50; ++n) {
    const Pose A = random_pose(rng), B = random_pose(rng);
    const Vec3 nA = A.linear().col(0), oA = A.linear().col(1), aA = A.linear().col(2);
    const Vec3 aB = B.linear().col(2), dp = B.translation() - A.translation();
    const DriveMotion d(A, B);
    EXPECT_NEAR(d.psi_rad(), std::atan2(oA.dot(aB), nA.dot(aB)), 1e-12);
    EXPECT_NEAR(d.theta_rad(), std::atan2(std::hypot(nA.dot(aB), oA.dot(aB)), aA.dot(aB)), 1e-12);
    EXPECT_LT((d.p_A_AB() - Vec3(nA.dot(dp), oA.dot(dp), aA.dot(dp))).norm(), 1e-12);
  }
}

TEST(Drive, RIsClampedIntoZeroToOneAndNanReadsAsZero) {
  std::mt19937 rng(kSeed + 2);
  const DriveMotion d(random_pose(rng), random_pose(rng));
  EXPECT_LT(max_abs(d.D(-0.5), Pose::Identity()), 1e-15);
  EXPECT_LT(max_abs(d.D(std::numeric_limits<double>::quiet_NaN()), Pose::Identity()), 1e-15);
  EXPECT_LT(max_abs(d.D(7.0), d.D(1.0)), 1e-15);
  EXPECT_TRUE(d.D(std::numeric_limits<double>::infinity()).matrix().allFinite());
}

TEST(Drive, InTheMovingObjectsFrameTheLineIsFollowedRelativeToTheObject) {
  // INTERCEPT (issue 5): the tool starts where it hovers, A = X_OT at r = 0, and drives to the
  // grasp pose G, both in the train's frame O, while the train runs on (here a turning, rising
  // motion). Seen from O the tool stays on the segment A → G; at r = 1 it is at X_WO(t)·X_OG.
  Mat3 R_down;
  R_down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Pose X_OA = core::make_pose(R_down, Vec3(0.02, 0.01, 0.14));  // hovering, 8 cm up
  const Pose X_OG = core::make_pose(
      R_down * Eigen::AngleAxisd(0.2, Vec3::UnitZ()).toRotationMatrix(), Vec3(0.0, 0.0, 0.06));
  const DriveMotion drive(X_OA, X_OG);
  const TransformEquation eq = TransformEquation::with_gripper(
      core::make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.31)), 0.15);
  constexpr int kTicks = 25;  // 0.5 s at 20 ms
  for (int n = 0; n <= kTicks; ++n) {
    const double t = 0.02 * n, r = double(n) / kTicks;
    const Pose X_WO = core::make_pose(Eigen::AngleAxisd(1.3 * t, Vec3::UnitZ()).toRotationMatrix(),
                                      Vec3(0.58 + 0.2 * t, 0.1 * t, 0.01 + 0.01 * t));
    const Pose X_WT = drive.X_WT_in_moving_frame(X_WO, r);
    const Pose X_OT = X_WO.inverse(Eigen::Isometry) * X_WT;
    const Vec3 on_line = X_OA.translation() + r * (X_OG.translation() - X_OA.translation());
    EXPECT_LT((X_OT.translation() - on_line).norm(), kTol) << "tick " << n;
    // The position equation with X_OG(r) = X_OA·D(r) as its grasp transform.
    const Pose X_ST6 = eq.solve_X_ST6(X_WO, drive.X_FT(r));
    EXPECT_LT(eq.residual(X_ST6, X_WO, drive.X_FT(r)), kTol);
    EXPECT_LT(max_abs(eq.X_WT(X_ST6), X_WT), kTol);
    if (n == kTicks) {
      EXPECT_LT(max_abs(X_WT, X_WO * X_OG), kTol) << "at the grasp pose on the moved train";
    }
  }
}

}  // namespace
}  // namespace trackgrasp::control
