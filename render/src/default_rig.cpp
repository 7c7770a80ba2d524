// The default stereo rig (default_rig.hpp).
#include "trackgrasp/render/default_rig.hpp"

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::render {

core::StereoRig default_rig(const world::WorldParams& world, int width, int height) {
  if (width < 8 || height < 8 || width > 4096 || height > 4096)
    throw core::Error("render", "width_px/height_px", "expected 8..4096 pixels a side");
  const core::Vec3 c = world.track.centre_W;
  core::StereoRig rig;
  for (int i = 0; i < 2; ++i) {
    core::PinholeCamera& cam = rig.cameras[static_cast<std::size_t>(i)];
    cam.width = width;
    cam.height = height;
    // The same field of view at every size: fx scales with the width.
    cam.fx = cam.fy = kDefaultFocalPx * width / 256.0;
    cam.cx = 0.5 * (width - 1);  // the image centre in the pixel-centre convention
    cam.cy = 0.5 * (height - 1);
    const double side = i == 0 ? -0.5 : 0.5;
    const core::Vec3 eye =
        c + core::Vec3(kDefaultRigForwardM, side * kDefaultRigBaselineM, kDefaultRigHeightM);
    cam.X_WC = core::look_at(eye, c);
  }
  return rig;
}

}  // namespace trackgrasp::render
