#pragma once
// The host computer of the 1993 loop (DESIGN §2, §10): triangulate → gate → filter → packet.
//
// Every vision cycle (1/60 s) the host gets the readout of both cameras' centroids of the
// frames captured `latency` cycles earlier (none while the PIPE fills, or when the frame was
// lost), with their capture tick, and the arm's encoder angles; it triangulates the pair
// (midpoint, through an epipolar gate), drops a measurement taken while its own arm moved near
// the train or one far from its filter's prediction, feeds the tracking filter and, once the
// filter is warm, sends the filter's prediction for capture + host horizon as a set point.
// It also tells the PIPE where to look: search_window(t), the filter's train for the frame
// captured at t (none while acquiring or after the train was lost).
//
//     host::Host host(params);                                 // throws core::Error
//     for (Ticks t = 0;; t += core::kTicksPerCycle) {
//       const auto window = host.search_window(t);             // → the PIPE's keep mask
//       const std::optional<CentroidReadout> r = pipe_readout(t, window);
//       if (auto p = host.cycle(t, r, q_encoders, seq)) link.send(t, encode_packet(*p)), ++seq;
//     }
//
// What it knows (HostParams, DESIGN §10): the cameras as calibrated, its own arm (base pose,
// gripper length, kinematics from control/), the train's height, the table plane and the
// track's rail-top height, and its own settings. It links core, pipe_emu, tracking and
// control — never render or world. The bias calibration's synthetic lap goes through a
// SyntheticScene that the caller provides: the host's own TrainModelScene (its known box
// through its calibrated rig: honest), or in sim/ the simulator's SyntheticLap (the renderer:
// an oracle, named as such).
//
// Timing: cycle() at every vision tick, in order; the readout's capture_tick is at most the
// current tick. Determinism: no randomness; the same inputs give the same packets.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/control/serial_link.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/host/bias_map.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::host {

/// The host's prediction of the train for the PIPE's search window: the train's centre (rail
/// top + half its height, where the centroids triangulate) and its heading in the table plane.
struct TrainPrediction {
  core::Vec3 p_W = core::Vec3::Zero();
  double heading_rad = 0.0;
};

/// One readout of both cameras: the centroids of the frames captured at capture_tick (for a
/// temporal pair, the mean capture time of the two frames differenced); nullopt per camera
/// where it found no motion.
struct CentroidReadout {
  core::Ticks capture_tick = 0;
  std::array<std::optional<core::Vec2>, 2> uv;
};

/// The bias calibration's synthetic lap (HostParams::bias_synthesis): the scene as it is now
/// with a synthetic train put at rail-top point put_W facing heading_rad, through a second
/// PIPE of the same program and latency. One call per vision cycle of its own time base t
/// (consecutive multiples of a cycle); returns that PIPE's readout (nullopt while it fills).
/// A host cannot render its scene's appearance (DESIGN §10): an implementation that does
/// (sim's SyntheticLap) is an oracle; one that draws only what the host knows
/// (TrainModelScene) is not.
class SyntheticScene {
 public:
  struct Readout {
    core::Ticks capture_tick = 0;      // I0's capture
    core::Ticks measurement_tick = 0;  // the mean capture time of the frames differenced
    std::array<std::optional<core::Vec2>, 2> uv;
  };
  virtual ~SyntheticScene() = default;
  virtual std::optional<Readout> cycle(core::Ticks t, const core::Vec3& put_W, double heading_rad,
                                       const TrainPrediction& window) = 0;
};

/// Everything the host knows and every setting of its own. Units: m, s; ranges in validate().
struct HostParams {
  // What it knows of the setup.
  core::StereoRig rig;                       // the cameras as calibrated
  core::Pose X_WS = core::Pose::Identity();  // its arm's base in W
  double gripper_length_m = 0.0;             // flange to the tool point
  double train_height_m = 0.06;              // the object: centroid = rail top + height / 2
  TablePlane table;                          // the table plane (nothing it tracks is below)
  double rail_top_z_m = 0.0;                 // the track's rail-top height (altitude_from_track)
  int latency_cycles = 15;                   // the PIPE's latency (the calibration lap's tail)
  // Its settings (scenario `sim:`; docs/sim.md).
  std::string filter = "best";
  tracking::FilterParams filter_params;
  double host_horizon_s = 0.35;      // the packets predict capture + this; (0, 5]
  double gate_m = 0.05;              // validation gate: XY distance from the prediction; 0: none
  double ray_gap_max_m = 0.02;       // epipolar gate: the triangulation's ray gap; 0: none
  double arm_coast_m = 0.0;          // arm-proximity coast: tool to train, XY; 0: none
  bool hold_altitude = true;         // packets carry the filtered height and no vertical speed
  bool altitude_from_track = false;  // … the rail-top height instead (and so do measurements)
  /// With altitude_from_track, [0, 1]: the share of a triangulated point's height error (its
  /// height against the train's known centre height) taken to lie along its line of sight
  /// (from the cameras' midpoint), where a stereo point's depth error lies: the point slides
  /// along that line by this share of the error, and the rest is taken off its height. 0: the
  /// height alone is replaced (its horizontal place kept). A point outside the train's own
  /// height (centre ± train_height_m / 2) is not slid: it is not the train's centroid alone.
  double height_error_along_sight = 0.0;
  int warmup_measurements = 30;         // no packet before the filter has this many; [1, 6000]
  bool bias_synthesis = false;          // the synthetic-lap bias calibration (needs a scene)
  double bias_calibrate_after_m = 2.0;  // path tracked (∫ estimated speed) before it
  double bias_calibration_m = 1.7;      // the synthetic train's run (a lap and more)
  double bias_cell_m = 0.02;            // the bias map's cells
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
  /// (ray_gap_max_m), "arm" (arm_coast_m), "gate" (gate_m; the cycle that re-acquires gives it
  /// to the restarted filter). Literals: logging allocates nothing.
  std::string_view dropped;
  bool sent = false;                            // a packet went out (after the warm-up)
  core::Vec3 predicted_W = core::Vec3::Zero();  // its position: capture + host horizon
  double predicted_heading_rad = 0.0;           // and heading
  double ray_gap_m = -1.0;                      // the triangulation's ray gap (−1: none)
  bool bias_valid = false;  // bias synthesis: bias_W was subtracted from the measurement
  core::Vec3 bias_W = core::Vec3::Zero();
};

/// The host's counters over a run.
struct HostCounters {
  std::uint64_t gated = 0, reacquisitions = 0;  // the validation gate; tracks restarted
  std::uint64_t ray_gap_rejected = 0;           // pairs refused by the epipolar gate
  std::uint64_t arm_coasted = 0;                // measurements dropped: the arm near the train
  std::uint64_t bias_corrected = 0;             // measurements corrected by the bias map
  std::uint64_t packets_below_table = 0;        // packets raised to the table top
};

class Host {
 public:
  /// Throws core::Error for an unknown filter or parameter, or bias_synthesis without a scene.
  /// `scene` (may be null without bias_synthesis) must outlive the host.
  explicit Host(const HostParams& params, SyntheticScene* scene = nullptr);
  ~Host();
  Host(const Host&) = delete;
  Host& operator=(const Host&) = delete;

  /// The search window the host programs for the frame captured at t: the filter's
  /// prediction once it has enough measurements and the train is not lost; none otherwise.
  std::optional<TrainPrediction> search_window(core::Ticks t) const;
  /// Vision cycle at tick t: the readout that came out of the PIPE (nullopt: none) and the
  /// arm's encoder angles now. Returns the packet to send, if any.
  std::optional<control::SetpointPacket> cycle(core::Ticks t,
                                               const std::optional<CentroidReadout>& readout,
                                               const control::JointVector& q_encoders,
                                               std::uint16_t seq);
  const HostCycleLog& last() const { return log_; }
  const HostCounters& counters() const { return n_; }
  const HostParams& params() const { return p_; }

 private:
  /// The bias calibration's synthetic lap: at most a minute of cycles (its buffers' size).
  static constexpr std::size_t kMaxCalibrationCycles = 3600;
  struct RailTopPoint {
    std::optional<core::Vec3> p_W;  // none: no triangulation, or refused by the gate
    double ray_gap_m = -1.0;        // −1: no triangulation
    bool gap_rejected = false;
  };
  /// A centroid pair's midpoint triangulation as a rail-top point, through the epipolar gate.
  RailTopPoint rail_top_point(const core::Vec2& uv0, const core::Vec2& uv1) const;
  core::Vec3 centre_over_rail(const core::Vec3& rail_top_W) const;
  core::Vec3 rail_under_centre(const core::Vec3& centre_W) const;
  /// The triangulated centre with its height error's share along its line of sight taken off
  /// (height_error_along_sight); unchanged without altitude_from_track.
  core::Vec3 slid_to_centre_height(const core::Vec3& p_W) const;
  /// The pair's rail-top point, bias-corrected (none: no pair, or the epipolar gate).
  std::optional<core::Vec3> measure(const CentroidReadout& r, const tracking::FilterOutput& prior);
  /// Arm-proximity coast: true when m was taken while the moving tool was near the train.
  bool arm_near_train(const CentroidReadout& r, std::int64_t cycle_no,
                      const tracking::FilterOutput& prior) const;
  /// The validation gate: resets m for an outlier; re-acquires after too many in a row.
  void gate(std::optional<core::Vec3>& m, const tracking::FilterOutput& prior);
  /// The bias calibration, when its path has been tracked (bias_synthesis).
  void maybe_calibrate(core::Ticks t, bool measured, const tracking::FilterOutput& est);
  /// The synthetic lap along the filter's forecast from t; fills the bias map if the forecast
  /// is a lap, else sets the next try.
  void calibrate_bias(core::Ticks t);
  /// The forecast from t for `cycles` cycles; true if it comes round to its start turning once.
  bool forecast_lap(core::Ticks t, std::size_t cycles);
  std::optional<control::SetpointPacket> packet(const CentroidReadout& r,
                                                const tracking::FilterOutput& est,
                                                std::uint16_t seq);

  HostParams p_;
  control::TransformEquation eq_;
  SyntheticScene* scene_;
  std::unique_ptr<tracking::TrackingFilter> filter_;
  std::vector<core::Vec3> tool_ring_;  // the tool per cycle (the arm coast)
  int cycles_without_readout_ = 0;     // back to the whole image after kLostCycles
  int gated_in_a_row_ = 0;
  int measurements_ = 0;
  // Bias calibration: its scene's next tick, the forecast put per cycle (reserved), the map,
  // and the path tracked (the estimated speed's integral) towards bias_calibrate_after_m.
  core::Ticks synth_tick_ = 0;
  std::vector<core::Vec3> synth_puts_;
  std::vector<double> synth_headings_;
  std::unique_ptr<BiasMap> bias_map_;
  bool calibrated_ = false;
  double tracked_m_ = 0.0;
  double next_calibration_m_ = 0.0;  // tracked_m_ at which the calibration is (re)tried
  HostCounters n_;
  HostCycleLog log_;
};

}  // namespace trackgrasp::host
