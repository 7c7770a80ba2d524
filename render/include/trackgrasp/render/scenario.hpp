#pragma once
// The `render:` and `cameras:` sections of a scenario YAML file (schema: scenarios/default.yaml).
//
//     render:
//       width_px: 256            # image size of the default rig (a rig file carries its own)
//       height_px: 256
//       gl: osmesa               # osmesa | egl
//       msaa_samples: 0          # 0 (aliased) .. 16
//       distort: false           # apply each camera's D to the rendered frames
//       near_m: 0.05             # clip planes
//       far_m: 20.0
//       noise_sigma_grey: 2.0    # Gaussian pixel noise σ, grey levels
//       gain_flicker: 0.01       # σ of the per-frame relative gain
//       seed: 1                  # the sensor's generator (frames are keyed by seed, camera, cycle)
//       arm_q_rad: [q1, .., q6]  # the arm's fixed pose for `trackgrasp render` (default: hover)
//       jaw_opening_m: 0.09
//     cameras:                   # absent: default_rig(world, width_px, height_px)
//       rig_file: rig.yml        # a core rig file (relative paths: from the scenario's folder), or
//       camera_info: [rig.left.yaml, rig.right.yaml]   # ROS camera_info of camera 0, 1 with
//       extrinsics: rig.extrinsics.yml  # OpenCV's (R, T) and optionally X_WC0: [16 numbers, row
//                                #   by row] (default identity; core/camera_info.hpp), or
//       camera0: {K: [fx, fy, cx, cy], D: [k1, k2, p1, p2, k3], eye_W: [x, y, z],
//                 target_W: [x, y, z], up_W: [0, 0, 1]}
//       camera1: {...}           # inline cameras take render.width_px/height_px; D, up_W optional
//
// Every key is optional; unknown keys, wrong types, non-finite or out-of-range values are
// errors: core::Error(file, "render.noise_sigma_grey", what was expected). A missing or
// unreadable file is core::Error(file, "", ...).
#include <filesystem>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::core {
class YamlReader;
}

namespace trackgrasp::render {

/// The `render:` section (defaults: RenderParams{}).
RenderParams load_render_params(const std::filesystem::path& scenario_file);
/// The same from a reader (a document in memory: core::YamlReader's second constructor).
RenderParams load_render_params(const core::YamlReader& reader);

/// The rig from the `cameras:` section, or default_rig(world, params.width, params.height) when
/// the section is absent. Exactly one of rig_file, camera_info (+ extrinsics, X_WC0) and
/// camera0/camera1. A rig file's or camera_info file's errors name that file.
core::StereoRig load_rig(const std::filesystem::path& scenario_file,
                         const world::WorldParams& world, const RenderParams& params);
core::StereoRig load_rig(const core::YamlReader& reader, const world::WorldParams& world,
                         const RenderParams& params);

}  // namespace trackgrasp::render
