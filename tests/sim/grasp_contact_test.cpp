// The grasp contact model (sim/grasp_contact.hpp).
#include "trackgrasp/sim/grasp_contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trackgrasp/control/jaw_alignment.hpp"

namespace trackgrasp::sim {
namespace {

using core::Vec3;

const world::TrainParams kTrain;  // 0.18 x 0.05 x 0.06 m
const core::Pose kTrainPose = core::make_pose(core::Mat3::Identity(), Vec3(0.5, 0.0, 0.01));

/// The tool pointing down with x_T along the train, tips at (along, across, height above rail).
core::Pose tool(double along, double across, double height, double turn_deg = 0.0) {
  return core::make_pose(control::R_WT_down_jaws_across(turn_deg * std::numbers::pi / 180.0),
                         Vec3(0.5 + along, across, 0.01 + height));
}

TEST(GraspContact, OpenJawsAroundTheTrainDoNotTouchItAndAnOffsetFingerDoes) {
  EXPECT_FALSE(fingers_touch_train(tool(0, 0, 0.03), 0.09, kTrainPose, kTrain));
  EXPECT_FALSE(fingers_touch_train(tool(0, 0.019, 0.03), 0.09, kTrainPose, kTrain));
  // 21 mm across: the inner face at 45 − 21 = 24 mm from the axis, inside the 25 mm half width.
  EXPECT_TRUE(fingers_touch_train(tool(0, 0.021, 0.03), 0.09, kTrainPose, kTrain));
  // High above the train's top (tips 0.08 m up): no contact whatever the offset.
  EXPECT_FALSE(fingers_touch_train(tool(0, 0.03, 0.08), 0.09, kTrainPose, kTrain));
  // Beyond the train's end: none either.
  EXPECT_FALSE(fingers_touch_train(tool(0.2, 0.03, 0.03), 0.09, kTrainPose, kTrain));
  // Jaws turned 90°: the fingers stand on the train's axis.
  EXPECT_TRUE(fingers_touch_train(tool(0, 0, 0.03, 90.0), 0.09, kTrainPose, kTrain));
}

TEST(GraspContact, ClosureChecksEachConditionOfDesign8) {
  EXPECT_TRUE(check_closure(tool(0, 0.005, 0.03), kTrainPose, kTrain, 0.09, 0.0).ok);
  const auto across = check_closure(tool(0, 0.025, 0.03), kTrainPose, kTrain, 0.09, 0.0);
  EXPECT_FALSE(across.ok);
  EXPECT_NE(across.reason.find("between the jaws"), std::string::npos);
  EXPECT_FALSE(check_closure(tool(0.1, 0, 0.03), kTrainPose, kTrain, 0.09, 0.0).ok);
  const auto turned = check_closure(tool(0, 0, 0.03, 8.0), kTrainPose, kTrain, 0.09, 0.0);
  EXPECT_FALSE(turned.ok);
  EXPECT_NE(turned.reason.find("deg off"), std::string::npos);
  EXPECT_TRUE(
      check_closure(tool(0, 0, 0.03, 180.0), kTrainPose, kTrain, 0.09, 0.0).ok);    // symmetric
  EXPECT_FALSE(check_closure(tool(0, 0, 0.07), kTrainPose, kTrain, 0.09, 0.0).ok);  // above top
  const auto table = check_closure(tool(0, 0, -0.02), kTrainPose, kTrain, 0.09, 0.0);
  EXPECT_FALSE(table.ok);
  EXPECT_NE(table.reason.find("table"), std::string::npos);
  EXPECT_NEAR(jaw_error_deg(tool(0, 0, 0, 177.0), kTrainPose), 3.0, 1e-9);
}

}  // namespace
}  // namespace trackgrasp::sim
