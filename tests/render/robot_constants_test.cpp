// render draws the PUMA without including control (DESIGN §2), so it repeats one number of
// the robot's; this test is what keeps the two from drifting apart.
#include <gtest/gtest.h>

#include "meshes.hpp"
#include "trackgrasp/control/puma560.hpp"

namespace trackgrasp::render {
namespace {

TEST(RobotConstants, RenderersPedestalHeightIsControlsPuma560Pedestal) {
  EXPECT_EQ(detail::kPedestalHeightM, control::kPuma560PedestalHeightM);
}

}  // namespace
}  // namespace trackgrasp::render
