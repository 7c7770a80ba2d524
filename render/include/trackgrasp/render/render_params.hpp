#pragma once
// How the cameras' images are made, as data (DESIGN §5): the GL backend, the image size, the
// sensor's effects. No GL here: a module that only configures rendering (sim's scenario and
// loop configuration) includes this header, not renderer.hpp.
#include <array>
#include <cstdint>

#include "trackgrasp/world/arm_geometry.hpp"

namespace trackgrasp::render {

enum class GlBackend { kOsmesa, kEgl };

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
