#pragma once
// Helpers shared by the render tests: a world state with the arm at a given joint vector,
// one-camera renders into planes, and an intensity-weighted sub-pixel centroid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <optional>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::render::testing {

inline world::ArmState arm_at(const world::WorldParams& w, const std::array<double, 6>& q,
                              double jaw_m = 0.09) {
  return world::arm_state_from_links(w.X_WS, control::puma560_link_poses(q), w.gripper_length_m, q,
                                     jaw_m);
}

inline world::WorldState state_at(const world::WorldParams& w, core::Cycles cycle,
                                  const std::array<double, 6>& q = world::kHoverPoseQ) {
  return world::world_state_at(w, core::cycles_to_ticks(cycle), arm_at(w, q));
}

/// Sensor effects off: the frames are the GL image as it is.
inline RenderParams clean_params(GlBackend gl = GlBackend::kOsmesa, int msaa = 4) {
  RenderParams p;
  p.gl = gl;
  p.msaa_samples = msaa;
  p.sensor.noise_sigma_grey = 0.0;
  p.sensor.gain_flicker = 0.0;
  return p;
}

inline core::Plane<std::uint8_t> render_camera(Renderer& r, const world::WorldState& s, int cam,
                                               std::int64_t frame = 0) {
  const core::PinholeCamera& c = r.rig().cameras[static_cast<std::size_t>(cam)];
  core::Plane<std::uint8_t> img(c.width, c.height);
  r.render(s, cam, frame, img.view());
  return img;
}

/// Σ I·(x, y) / Σ I over the pixels within `radius` (Chebyshev) of `around`, pixel centres at
/// integer coordinates (OpenCV's convention); nothing when the window holds no light.
inline std::optional<core::Vec2> centroid(core::ConstImageView<std::uint8_t> img,
                                          const core::Vec2& around, int radius) {
  const int cx = static_cast<int>(std::lround(around.x()));
  const int cy = static_cast<int>(std::lround(around.y()));
  double sum = 0, sx = 0, sy = 0;
  for (int y = std::max(0, cy - radius); y <= std::min(img.height - 1, cy + radius); ++y)
    for (int x = std::max(0, cx - radius); x <= std::min(img.width - 1, cx + radius); ++x) {
      const double v = img.row(y)[x];
      sum += v;
      sx += v * x;
      sy += v * y;
    }
  if (sum <= 0) return std::nullopt;
  return core::Vec2(sx / sum, sy / sum);
}

/// Mean grey level over a (2·radius+1)² window around a pixel (clipped to the image).
inline double mean_around(core::ConstImageView<std::uint8_t> img, const core::Vec2& uv,
                          int radius) {
  const int cx = static_cast<int>(std::lround(uv.x())), cy = static_cast<int>(std::lround(uv.y()));
  double sum = 0;
  int n = 0;
  for (int y = std::max(0, cy - radius); y <= std::min(img.height - 1, cy + radius); ++y)
    for (int x = std::max(0, cx - radius); x <= std::min(img.width - 1, cx + radius); ++x) {
      sum += img.row(y)[x];
      ++n;
    }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace trackgrasp::render::testing
