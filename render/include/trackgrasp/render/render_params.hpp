#pragma once
// How the cameras' images are made, as data (DESIGN §5): the GL backend, the image size, the
// sensor's effects. No GL here: a module that only configures rendering (sim's scenario and
// loop configuration) includes this header, not renderer.hpp.
#include <algorithm>
#include <array>
#include <cstdint>

#include "trackgrasp/world/arm_geometry.hpp"

namespace trackgrasp::render {

enum class GlBackend { kOsmesa, kEgl };

/// A rectangle of a camera's image: columns [x0, x1), rows [y0, y1), in pixels (row 0 the top).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  std::int64_t area() const {
    return empty() ? 0 : static_cast<std::int64_t>(x1 - x0) * static_cast<std::int64_t>(y1 - y0);
  }
  /// Whether every pixel of `r` lies in this one (an empty r always does).
  bool contains(const PixelRect& r) const {
    return r.empty() || (x0 <= r.x0 && y0 <= r.y0 && r.x1 <= x1 && r.y1 <= y1);
  }
  /// This rectangle grown by `px` on every side, then clipped to a width x height image
  /// (an empty one stays empty).
  PixelRect grown(int px, int width, int height) const {
    if (empty()) return {};
    return {std::max(0, x0 - px), std::max(0, y0 - px), std::min(width, x1 + px),
            std::min(height, y1 + px)};
  }
  /// The smallest rectangle holding both (an empty one adds nothing).
  PixelRect united(const PixelRect& r) const {
    if (r.empty()) return *this;
    if (empty()) return r;
    return {std::min(x0, r.x0), std::min(y0, r.y0), std::max(x1, r.x1), std::max(y1, r.y1)};
  }
  static PixelRect whole(int width, int height) { return {0, 0, width, height}; }
  friend bool operator==(const PixelRect&, const PixelRect&) = default;
};

/// The camera's sensor effects (sensor.hpp).
struct SensorParams {
  double noise_sigma_grey = 2.0;  // σ of the Gaussian pixel noise, grey levels
  double gain_flicker = 0.01;     // σ of the per-frame relative gain (0.01 = 1 %)
  std::uint64_t seed = 1;
};

/// How the cameras' images are made. Scenario keys in render/scenario.hpp.
struct RenderParams {
  int width = 256;  // image size for the default rig (a rig from a file carries its own)
  int height = 256;
  GlBackend gl = GlBackend::kOsmesa;
  bool distort = false;  // apply each camera's D (resample the undistorted rendering)
  // Multisampling: 0 = aliased edges (the default: it meets the 1.5 ms budget for both
  // cameras at 256²); 4 = anti-aliased edges at about 2.5x the GL time.
  int msaa_samples = 0;
  double near_m = 0.05;  // clip planes (metres along the optical axis)
  double far_m = 20.0;
  SensorParams sensor;
  /// The arm's pose for `trackgrasp render` (a fixed pose; sim drives the arm instead): joint
  /// angles and jaw opening. Default: world::kHoverPoseQ — tool pointing down 0.12 m above the
  /// middle of the straight nearest the robot, jaws across the track (default_rig.hpp).
  std::array<double, 6> arm_q_rad = world::kHoverPoseQ;
  double jaw_opening_m = 0.09;
};

}  // namespace trackgrasp::render
