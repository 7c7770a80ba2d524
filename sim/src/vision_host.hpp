#pragma once
// The host computer of the 1993 loop (private to sim/): every vision cycle it gets the two
// image centroids of the frame captured `latency` cycles ago — from the vision model
// (HostVision::kModel: the train's centre projected into both cameras plus pixel noise) or,
// later, from rendered frames through the PIPE — triangulates them, feeds the tracking filter
// and sends the filter's prediction for capture + host horizon over the serial link.
// Scheduled occlusions (ArmRunConfig::dropouts) blank a camera's centroid by capture time,
// so the model and the rendered mode see the same gaps.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string_view>
#include <vector>

#include "bias_map.hpp"
#include "trackgrasp/control/serial_link.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/render_vision.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim::detail {

/// One readout of both cameras: the centroids of the frame captured at capture_tick.
struct CentroidPair {
  core::Ticks capture_tick = 0;
  std::array<std::optional<core::Vec2>, 2> uv;
};

/// What the host did in its latest cycle (the loop logs it).
struct HostCycleLog {
  bool readout = false;  // a readout arrived (false while the pipe fills)
  core::Ticks capture_tick = 0;
  std::array<std::optional<core::Vec2>, 2> uv;
  std::optional<core::Vec3> measurement_W;  // triangulated, rail top below the centroid
  bool estimate_valid = false;              // the filter's state at the capture instant
  core::Vec3 estimate_p_W = core::Vec3::Zero(), estimate_v_W = core::Vec3::Zero();
  /// Why a triangulated pair was not given to the filter: "" (used, or no pair), "ray_gap"
  /// (ray_gap_max_m), "arm" (arm_coast_m), "gate" (gate_m; the cycle
  /// that re-acquires gives it to the restarted filter). Literals: logging allocates nothing.
  std::string_view dropped;
  bool sent = false;                            // a packet went out (after the warm-up)
  core::Vec3 predicted_W = core::Vec3::Zero();  // its position: capture + host horizon
  double predicted_heading_rad = 0.0;           // and heading
  double ray_gap_m = -1.0;                      // the triangulation's ray gap (−1: none)
  bool bias_valid = false;  // bias synthesis: bias_W was subtracted from the measurement
  core::Vec3 bias_W = core::Vec3::Zero();
};

class VisionHost {
 public:
  VisionHost(const ArmRunConfig& config, const world::OvalTrack& track);
  /// Vision cycle at tick t with the world as it is now (the arm included).
  std::optional<control::SetpointPacket> cycle(core::Ticks t, const world::WorldState& now,
                                               std::uint16_t seq);
  const HostCycleLog& last() const { return log_; }
  std::uint64_t outliers() const { return outliers_; }
  std::uint64_t frames_dropped() const { return frames_dropped_; }
  std::uint64_t gated() const { return gated_; }
  std::uint64_t reacquisitions() const { return reacquisitions_; }
  /// Measurements not used because the tool was near the train (arm_coast_m).
  std::uint64_t arm_coasted() const { return arm_coasted_; }
  std::uint64_t bias_corrected() const { return bias_corrected_; }
  /// Centroid pairs refused by the epipolar gate (ray_gap_max_m).
  std::uint64_t ray_gap_rejected() const { return ray_gap_rejected_; }
  /// Packets whose height was raised to the table top (an estimate under the table).
  std::uint64_t packets_below_table() const { return below_table_; }
  /// Readouts the distractor reached (inside the search window, or none).
  std::uint64_t distractor_cycles() const { return distractor_cycles_; }
  const core::StereoRig& rig() const { return rig_; }
  /// kRender: the source (its frames for the video); null in the model mode.
  const RenderCentroidSource* render_source() const { return source_.get(); }

 private:
  std::optional<CentroidPair> model_centroids(core::Ticks t, const world::WorldState& now);
  std::optional<CentroidPair> rendered_centroids(core::Ticks t, const world::WorldState& now,
                                                 const std::optional<TrainPrediction>& window);
  /// The search window the host programs for the frame captured at t: the filter's prediction
  /// once it is trusted and the train not lost; none (the whole image) otherwise.
  std::optional<TrainPrediction> search_window(core::Ticks t) const;
  bool occluded(core::Ticks capture, int camera) const;
  /// A centroid pair's midpoint triangulation as a rail-top point, through the epipolar gate
  /// (ray_gap_max_m); the real readout and the bias synthesis' use the same.
  struct RailTopPoint {
    std::optional<core::Vec3> p_W;  // none: no triangulation, or refused by the gate
    double ray_gap_m = -1.0;        // −1: no triangulation
    bool gap_rejected = false;
  };
  RailTopPoint rail_top_point(const core::Vec2& uv0, const core::Vec2& uv1) const;
  /// The bias calibration (ArmRunConfig::bias_synthesis): runs the synthetic train along the
  /// filter's forecast from tick t for bias_calibration_m through the host's own scene and
  /// PIPE, in the world as it is now (the arm still), and fills bias_map_ — if that forecast
  /// is a lap (it comes round to its start); if not, it sets the next try.
  void calibrate_bias(core::Ticks t, const world::WorldState& now);
  /// The train's centre, where its centroids triangulate, over a rail-top point, and back.
  core::Vec3 centre_over_rail(const core::Vec3& rail_top_W) const;
  core::Vec3 rail_under_centre(const core::Vec3& centre_W) const;
  /// FaultParams: frame drops, outliers, the distractor's motion mixed in (capture time) where
  /// it lies inside the search window of its frame (or there is none).
  void inject_faults(CentroidPair& pair);

  const ArmRunConfig& c_;
  core::StereoRig rig_;
  std::unique_ptr<tracking::TrackingFilter> filter_;
  std::unique_ptr<RenderCentroidSource> source_;  // kRender
  int cycles_without_readout_ = 0;                // kRender: back to the whole image after
                                                  // kLostCycles without both centroids
  std::vector<CentroidPair> delay_;               // kModel: ring of latency + 1 captures
  std::vector<core::Vec3> tool_ring_;             // the tool per cycle (the arm coast)
  std::vector<std::optional<TrainPrediction>> window_ring_;  // the search window per cycle
  std::int64_t cycles_ = 0;
  // Bias calibration (ArmRunConfig::bias_synthesis): the source of the synthetic scene and
  // its next tick (its own time base, one call per cycle), the rail-top point the synthetic
  // train was put at per cycle of the calibration lap (reserved), the map, and the path the
  // host has tracked (the estimated speed's integral) towards bias_calibrate_after_m.
  std::unique_ptr<RenderCentroidSource> synth_;
  core::Ticks synth_tick_ = 0;
  std::vector<core::Vec3> synth_puts_;
  std::vector<double> synth_headings_;
  std::unique_ptr<BiasMap> bias_map_;
  bool calibrated_ = false;
  double tracked_m_ = 0.0;
  double next_calibration_m_ = 0.0;  // tracked_m_ at which the calibration is (re)tried
  std::uint64_t bias_corrected_ = 0;
  std::uint64_t arm_coasted_ = 0, ray_gap_rejected_ = 0, distractor_cycles_ = 0,
                below_table_ = 0;
  std::uint64_t count_ = 0;
  std::mt19937_64 rng_;
  std::mt19937_64 fault_rng_;  // its own stream: enabling a fault leaves the pixel noise alone
  std::uint64_t outliers_ = 0, frames_dropped_ = 0, gated_ = 0, reacquisitions_ = 0;
  int gated_in_a_row_ = 0;
  int measurements_ = 0;
  HostCycleLog log_;
};

}  // namespace trackgrasp::sim::detail
