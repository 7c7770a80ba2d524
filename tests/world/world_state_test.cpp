#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

using core::kTicksPerSecond;
using core::Mat3;
using core::Ticks;

constexpr double kPi = std::numbers::pi;
constexpr double kExactTol = 1e-12;  // a few products of O(1) numbers

constexpr Ticks sec(double s) { return static_cast<Ticks>(s * kTicksPerSecond); }

Pose pose(const Eigen::AngleAxisd& rotation, const Vec3& p) {
  return core::make_pose(rotation.toRotationMatrix(), p);
}

double max_abs_diff(const Pose& a, const Pose& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(WorldState, TrainSitsOnTheTrackAtTheIntegratedArcLength) {
  WorldParams params = default_world_params();
  params.train.s0_m = 0.4;
  const Track track(params.track);
  for (const Ticks t : {Ticks{0}, sec(0.5), sec(3), sec(17.25)}) {
    const WorldState w = world_state_at(params, track, t, ArmState{});
    EXPECT_EQ(w.t, t);
    const double expected_s = track.wrap(0.4 + params.train.speed.distance_at(t));
    EXPECT_NEAR(w.train.s_m, expected_s, kExactTol);
    EXPECT_NEAR(w.train.travelled_m, 0.2 * core::ticks_to_seconds(t), kExactTol);
    EXPECT_EQ(w.train.speed_mps, 0.2);
    EXPECT_LT((w.train.X_WTrain.translation() - track.at(expected_s).p_W).norm(), kExactTol);
    EXPECT_TRUE(w.train.track_point.p_W == w.train.X_WTrain.translation());
  }
}

TEST(WorldState, TrainFrameHasXAlongIncreasingSAndZUp) {
  const WorldParams params = default_world_params();
  const Track track(params.track);
  for (Ticks t = 0; t < sec(8); t += sec(0.37)) {
    const WorldState w = world_state_at(params, track, t, ArmState{});
    const double h = w.train.track_point.heading_rad;
    const Mat3 R = w.train.X_WTrain.linear();
    EXPECT_LT((R.col(0) - Vec3(std::cos(h), std::sin(h), 0.0)).norm(), kExactTol);
    EXPECT_LT((R.col(2) - Vec3::UnitZ()).norm(), kExactTol);
    EXPECT_NEAR(R.determinant(), 1.0, kExactTol);
    // The body moves along its own +x when the speed is positive.
    const Vec3 step =
        world_state_at(params, track, t + sec(0.001), ArmState{}).train.X_WTrain.translation() -
        w.train.X_WTrain.translation();
    EXPECT_GT(step.dot(R.col(0)), 0.0) << "t_ticks " << t;
  }
}

TEST(WorldState, TrainBackingUpKeepsFacingPlusSAndMovesAlongMinusX) {
  WorldParams params = default_world_params();
  params.train.speed.knots = {{0, 0.2}, {sec(2), 0.2}, {sec(3), -0.2}};
  const Track track(params.track);
  const Ticks t = sec(4);  // backing up at 0.2 m/s
  const WorldState w = world_state_at(params, track, t, ArmState{});
  EXPECT_EQ(w.train.speed_mps, -0.2);
  const Vec3 x_W = w.train.X_WTrain.linear().col(0);
  const Vec3 step =
      world_state_at(params, track, t + sec(0.001), ArmState{}).train.X_WTrain.translation() -
      w.train.X_WTrain.translation();
  EXPECT_LT(step.dot(x_W), 0.0);
  // Same s, same pose, whichever way the train came: the body frame is a function of s only.
  const double s = w.train.s_m;
  EXPECT_LT(
      std::abs(std::remainder(w.train.track_point.heading_rad - track.at(s).heading_rad, 2 * kPi)),
      kExactTol);
  // Heading changes smoothly through the stop at 2.5 s (no half-turn).
  double previous =
      world_state_at(params, track, sec(2.4), ArmState{}).train.track_point.heading_rad;
  for (Ticks k = sec(2.41); k <= sec(2.6); k += sec(0.01)) {
    const double h = world_state_at(params, track, k, ArmState{}).train.track_point.heading_rad;
    EXPECT_LT(std::abs(std::remainder(h - previous, 2 * kPi)), 0.01) << "t_ticks " << k;
    previous = h;
  }
}

TEST(WorldState, TheTrackOverloadAndTheParamsOnlyOverloadAgree) {
  const WorldParams params = default_world_params();
  const WorldState a = world_state_at(params, Track(params.track), sec(1.7), ArmState{});
  const WorldState b = world_state_at(params, sec(1.7), ArmState{});
  EXPECT_EQ(a.train.s_m, b.train.s_m);
  EXPECT_TRUE(a.train.X_WTrain.matrix() == b.train.X_WTrain.matrix());
}

TEST(ArmStateFromLinks, LinkFramesAreTheShoulderPoseTimesTheLinkPoses) {
  // A hand-built chain (not the PUMA): each link turned and shifted differently.
  std::array<Pose, 7> X_SL;
  X_SL[0] = Pose::Identity();
  for (int i = 1; i < 7; ++i)
    X_SL[i] = X_SL[i - 1] * pose(Eigen::AngleAxisd(0.3 * i, Vec3(i, 1.0, -0.5 * i).normalized()),
                                 Vec3(0.1 * i, -0.05, 0.02 * i * i));
  const Pose X_WS = pose(Eigen::AngleAxisd(0.4, Vec3::UnitZ()), Vec3(0.1, -0.2, 0.31));
  const std::array<double, 6> q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const ArmState arm = arm_state_from_links(X_WS, X_SL, 0.15, q, 0.07);
  EXPECT_EQ(arm.q, q);
  EXPECT_EQ(arm.jaw_opening_m, 0.07);
  for (int i = 0; i < 7; ++i) EXPECT_LT(max_abs_diff(arm.X_WL[i], X_WS * X_SL[i]), kExactTol) << i;
  EXPECT_LT(max_abs_diff(arm.X_WL[0], X_WS), kExactTol);
  // Tool: 0.15 m along T6's z, same orientation.
  const Vec3 z_T6 = arm.X_WL[6].linear().col(2);
  EXPECT_LT((arm.X_WT.translation() - (arm.X_WL[6].translation() + 0.15 * z_T6)).norm(), kExactTol);
  EXPECT_LT((arm.X_WT.linear() - arm.X_WL[6].linear()).cwiseAbs().maxCoeff(), kExactTol);
}

TEST(ArmStateFromLinks, GripperPointingDownPutsTheToolBelowTheWrist) {
  std::array<Pose, 7> X_SL;
  X_SL.fill(Pose::Identity());
  X_SL[6] = pose(Eigen::AngleAxisd(kPi, Vec3::UnitX()), Vec3(0.6, 0.0, -0.15));  // z_T6 down
  const WorldParams p = default_world_params();
  const ArmState arm = arm_state_from_links(p.X_WS, X_SL, p.gripper_length_m, {}, 0.09);
  // Shoulder at 0.31, wrist 0.15 below it, jaw tips 0.15 further down: on the rail top.
  EXPECT_LT((arm.X_WT.translation() - Vec3(0.6, 0.0, 0.01)).norm(), kExactTol);
  EXPECT_THROW(arm_state_from_links(p.X_WS, X_SL, -0.1, {}, 0.09), core::Error);
}

TEST(ArmState, DefaultConstructedFramesAreIdentityNotGarbage) {
  const ArmState arm;
  for (const Pose& X : arm.X_WL) EXPECT_TRUE(X.matrix() == Pose::Identity().matrix());
  EXPECT_TRUE(arm.X_WT.matrix() == Pose::Identity().matrix());
}

}  // namespace
}  // namespace trackgrasp::world
