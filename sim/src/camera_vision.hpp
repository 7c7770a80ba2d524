#pragma once
// The cameras and the PIPE as the simulator makes them (private to sim/): the world's side of
// the vision loop. Every vision cycle (1/60 s) it gives the host the readout of the frames
// captured `latency` cycles ago:
//   kModel   the train's centre projected into both cameras plus pixel noise, through a
//            CycleDelay of latency_cycles (the PIPE's 15 cycles);
//   kRender  the rendered frames (the arm included) through the emulated PIPE
//            (RenderCentroidSource, its own latency), time-stamped at the mean capture time of
//            the two frames differenced;
// then the injected faults (FaultParams: frame drops, the distractor's motion inside the
// search window the host programmed for that frame, outliers) and the scheduled occlusions
// (ArmRunConfig::dropouts, by capture time), so both modes see the same gaps.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/delay_line.hpp"
#include "trackgrasp/host/host.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/render_vision.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim::detail {

class CameraVision {
 public:
  /// `rig`: the cameras that make the images; `host_rig`: the host's calibration of them, which
  /// the search window it programs is projected through (the render mode). Both must outlive
  /// this.
  CameraVision(const ArmRunConfig& config, const core::StereoRig& rig,
               const core::StereoRig& host_rig);
  /// Vision cycle at t with the world now and the search window the host programs for it.
  std::optional<host::CentroidReadout> cycle(core::Ticks t, const world::WorldState& now,
                                             const std::optional<TrainPrediction>& window);
  std::uint64_t outliers() const { return outliers_; }
  std::uint64_t frames_dropped() const { return frames_dropped_; }
  /// Readouts the distractor reached (inside the search window, or none).
  std::uint64_t distractor_cycles() const { return distractor_cycles_; }
  /// kRender: the source (its frames for the video); null in the model mode.
  const RenderCentroidSource* render_source() const { return source_.get(); }
  /// Wall-clock seconds spent in cycle() so far (`trackgrasp bench sim`'s breakdown).
  double seconds() const { return seconds_; }

 private:
  std::optional<host::CentroidReadout> model_centroids(core::Ticks t, const world::WorldState& now);
  std::optional<host::CentroidReadout> rendered_centroids(
      core::Ticks t, const world::WorldState& now, const std::optional<TrainPrediction>& window);
  void inject_faults(host::CentroidReadout& r);
  /// The distractor's motion mixed into both centroids when it lies inside the window.
  void mix_distractor(host::CentroidReadout& r);
  bool occluded(core::Ticks capture, int camera) const;

  const ArmRunConfig& c_;
  const core::StereoRig& rig_;
  std::unique_ptr<RenderCentroidSource> source_;             // kRender
  core::CycleDelay<host::CentroidReadout> latency_;          // kModel: the PIPE's latency
  std::vector<std::optional<TrainPrediction>> window_ring_;  // the search window per cycle
  std::mt19937_64 rng_;                                      // kModel's pixel noise
  std::mt19937_64 fault_rng_;  // its own stream: enabling a fault leaves the pixel noise alone
  std::uint64_t outliers_ = 0, frames_dropped_ = 0, distractor_cycles_ = 0;
  double seconds_ = 0.0;
};

}  // namespace trackgrasp::sim::detail
