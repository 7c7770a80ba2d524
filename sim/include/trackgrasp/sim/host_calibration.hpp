#pragma once
// The host's own stereo calibration (issue 23, DESIGN §10 rule 1): what a real hand-eye
// system does before it tracks. The simulator renders a chessboard in a dozen poses through
// the scenario's true cameras with the sensor model (the board's pixels come from the renderer
// like every frame), and the host calibrates its rig from those images alone
// (core::calibrate_stereo). The world frame W comes from one more board laid flat on the table
// at a declared place (a marked spot: its corner 0 at reference_corner_W, its rows along W x):
// camera 0's pose is that board's, found by cv::solvePnP with the calibrated intrinsics.
//
//     const HostCalibration cal = calibrate_host_rig(world, true_rig, render_params, {});
//     // cal.rig: what the host triangulates with; cal.error: the rig against the truth
//
// Deterministic: the same scenario and params give the same rig, bit for bit.
#include <array>
#include <cstdint>
#include <optional>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/render/render_params.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

struct HostCalibrationParams {
  int views = 15;  // [3, 200]: board poses in the air (fewer come back when not all fit)
  int inner_cols = 9;
  int inner_rows = 6;
  double square_m = 0.06;     // (0, 1]
  std::uint32_t seed = 2024;  // the poses' random source
  /// The reference board's square (the same corners): 0.08 m, 0.96 x 0.72 m with its margin —
  /// seen this obliquely at 256 x 256, 0.06 m squares are not found.
  double reference_square_m = 0.08;
  /// Where the reference board's corner 0 lies (W, m); none: the board centred on the track's
  /// middle (moved inside the table's edges), 1 mm above the table surface.
  std::optional<core::Vec3> reference_corner_W;
  /// Throws core::Error("sim.host_calibration", field, expected).
  void validate() const;
};

/// The calibrated rig against the truth (what no host knows; reported, never used).
struct RigError {
  std::array<double, 2> centre_mm = {0, 0};      // each camera's centre, calibrated vs true
  std::array<double, 2> rotation_deg = {0, 0};   // each camera's orientation
  std::array<double, 2> focal_percent = {0, 0};  // fx error, %
  /// Points of the track, 3 cm above the rail top every 1 cm, projected by the true cameras and
  /// triangulated (midpoint) with the calibrated rig: RMS and worst 3-D error, mm.
  double track_rms_mm = 0.0, track_max_mm = 0.0;
};

struct HostCalibration {
  core::StereoRig rig;
  int views_used = 0;
  std::array<double, 2> rms_px = {0, 0};
  double stereo_rms_px = 0.0;
  RigError error;
};

/// Renders the boards (render::calibration_boards around the track's centre, then the
/// reference board) with `params` (sensor model included) through `true_rig`, calibrates, and
/// anchors the rig to W by the reference board. Throws core::Error("sim.host_calibration", …)
/// when the calibration fails (fewer than 3 usable pairs, no reference board in camera 0).
HostCalibration calibrate_host_rig(const world::WorldParams& world, const core::StereoRig& true_rig,
                                   const render::RenderParams& params,
                                   const HostCalibrationParams& calibration);

/// calibrate_host_rig memoised for the process (thread-safe): the runs of a sweep share their
/// scenario's cameras and calibration session, so each worker process calibrates once. The key
/// is every input the result depends on (the rig, image size, GL settings, sensor, the
/// calibration's params, the track's middle and the table).
HostCalibration calibrate_host_rig_cached(const world::WorldParams& world,
                                          const core::StereoRig& true_rig,
                                          const render::RenderParams& params,
                                          const HostCalibrationParams& calibration);

}  // namespace trackgrasp::sim
