#pragma once
// Private to sim/: `trackgrasp sim --record FILE` — the run as an MCAP recording with Foxglove's
// well-known schemas in JSON (docs/interop.md, "A run as a recording"), fed by the scheduler
// (arm_run.cpp) once per vision cycle after the row is made, as the loop's view is:
//
//   every vision cycle   /tf (foxglove.FrameTransform, one message per frame: world → base_link
//                        → link_1 … link_6 → flange → tool → finger_left / finger_right, world →
//                        train, world → camera_0 / camera_1), /scene (foxglove.SceneUpdate: the
//                        table, the track, the train, the arm's links, the gripper, the host's
//                        prediction, the set point and the measurement), /schema/state, /series
//   every K cycles       /camera_i/image (foxglove.RawImage, mono8: what camera i of the true rig
//   (K: record_images_   saw), /camera_i/annotations (foxglove.ImageAnnotations: the centroids
//   every; i = 0, 1)     read out this cycle, the host's prediction, the set point and the true
//                        train centre projected), /camera_i/calibration
//                        (foxglove.CameraCalibration)
//   at each transition   /schema/transitions
// log_time = publish_time = the simulated time in ns (t = 0 at the run's start); the file is a
// function of the scenario and seed (no clock). Rate: one call per vision cycle; latency: none
// (it records the cycle it is handed). Reads the row, the world and the frames; writes the file.
// Allocation: the messages are written into reused buffers (JsonText, the MCAP writer's chunk).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/sim/arm_run.hpp"

namespace trackgrasp::sim::detail {

class RunRecorder {
 public:
  /// Opens config.record_path's temporary; throws core::Error("--record", path, …) when it
  /// cannot be created. `rig` is the true rig (what the frames are from).
  RunRecorder(const ArmRunConfig& config, const world::Track& track, const core::StereoRig& rig);
  ~RunRecorder();
  /// One vision cycle at tick t: `w` the world now (arm included), `row` its row, `transitions`
  /// the run's so far (those not yet recorded are), `frames` both cameras' images now.
  void cycle(core::Ticks t, const world::WorldState& w, const ArmRow& row,
             const std::vector<ArmTransition>& transitions,
             const std::array<core::ConstImageView<std::uint8_t>, 2>& frames);
  /// Records the remaining transitions and moves the file into place (fsynced).
  void finish(const std::vector<ArmTransition>& transitions);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Simulated time in ticks as MCAP's nanoseconds (rounded to the nearest; t ≥ 0).
std::uint64_t ticks_to_ns(core::Ticks t);

}  // namespace trackgrasp::sim::detail
