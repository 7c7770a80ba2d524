#pragma once
// The default stereo rig and the default arm pose of the rendered scene (DESIGN §5, issue 3):
// two cameras on the far side of the table from the robot, about 1.6 m from the track centre,
// 1.0 m apart, both looking at the track centre; 256 x 256 (or the given size), fx = fy = 300 px
// at 256 px (scaled with the width), principal point at the image centre, no distortion.
// Both see the whole track with a margin and, at the top of the image, the arm above it.
//
//     const core::StereoRig rig = default_rig(world::default_world_params());
//     // rig.cameras[0] is the left camera (at −y seen from the cameras), rig.cameras[1] the right.
#include <array>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::render {

/// Camera centres relative to the track centre, metres in W: (+1.17, ∓0.5, +0.94) → 1.58 m.
inline constexpr double kDefaultRigForwardM = 1.17;
inline constexpr double kDefaultRigBaselineM = 1.0;
inline constexpr double kDefaultRigHeightM = 0.94;
inline constexpr double kDefaultFocalPx = 300.0;  // at a 256 px wide image

core::StereoRig default_rig(const world::WorldParams& world, int width = 256, int height = 256);

}  // namespace trackgrasp::render
