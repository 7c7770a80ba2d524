// render draws the PUMA without including control (DESIGN §2), so it repeats one number of
// the robot's; this test is what keeps the two from drifting apart.
#include <gtest/gtest.h>

#include <cmath>

#include "meshes.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/world/arm_geometry.hpp"

namespace trackgrasp::render {
namespace {

TEST(RobotConstants, RenderersPedestalHeightIsControlsPuma560Pedestal) {
  EXPECT_EQ(detail::kPedestalHeightM, control::kPuma560PedestalHeightM);
}

TEST(RobotConstants, WorldsToolReachIsTheLoopsWorkspaceFromControlsKinematics) {
  // sim's trajectory_params_for: 0.95 × hypot(the stretched arm, the shoulder offset), and the
  // inner radius 0.36 m that sim takes from world (sim/src/arm_start.cpp).
  EXPECT_EQ(world::kToolReachMaxM, 0.95 * std::hypot(control::puma560_stretched_reach_m(),
                                                     control::kPuma560ShoulderOffsetM));
  EXPECT_EQ(world::kToolReachMinM, 0.36);
}

}  // namespace
}  // namespace trackgrasp::render
