#pragma once
// `trackgrasp arm`: the arm side of the 1993 loop without vision — the host sends, every
// vision cycle, the train's true position for capture + host horizon (optionally with noise)
// after the vision latency; the serial link carries it; the trajectory generator (reader +
// trajectory task, deterministic mode) runs the grasp schema, the transform equation and the
// IK; the commands are rate-limited and followed by the joint servos at 1 kHz; the gripper
// closes when the schema says so. It exercises every piece of control/ end to end and is the
// closed loop of `trackgrasp sim` with perfect vision.
//
// Events on integer ticks: vision cycles every 1/60 s (100000 ticks) and trajectory periods
// every 20 ms (120000 ticks), which coincide every 0.1 s. At each event tick t, in this order:
// (1) the servos are integrated up to t (whole 1 ms steps, servo.hpp's timing contract);
// (2) on a vision cycle the host sends its packet; (3) the reader polls the link; (4) on a
// trajectory period the task steps (schema → TE → IK), the command is rate-limited and handed
// to the servos and the gripper is commanded; (5) the gripper is advanced to t and the
// contact of DESIGN §8 is checked; (6) on a vision cycle a row is logged (logging reads the
// state, never changes it).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/control/control_config.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/render/render_params.hpp"
#include "trackgrasp/sim/host_calibration.hpp"
#include "trackgrasp/sim/render_vision.hpp"
#include "trackgrasp/sim/safety.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

/// What the host knows of the train.
enum class HostVision {
  kPerfect,  // the truth at capture + host horizon (+ host_noise_m): the arm alone
  kModel,    // vision model: the train's centre projected into both cameras of the default
             // rig, pixel noise, the vision latency, midpoint triangulation, a tracking filter
             // predicting capture + host horizon (issue 6's `model` mode)
  kRender,   // the full loop: the world (arm included) rendered into both cameras, each frame
             // through the emulated PIPE (sim/render_vision.hpp), then as kModel
};

/// A scheduled occlusion: from start_s for duration_s (capture time) the camera sees no
/// motion — its centroid is missing and the host coasts on its filter.
struct Dropout {
  double start_s = 0.0, duration_s = 0.0;
  int camera = -1;  // 0, 1, or −1 = both
};

/// An interval of a link burst: packets the host sends in it are lost or corrupted with these
/// probabilities (on top of control.link's) and delayed by extra_latency_s.
struct LinkBurst {
  double start_s = 0.0, duration_s = 0.0;
  double drop_probability = 0.0, corrupt_probability = 0.0, extra_latency_s = 0.0;
};

/// An interval of time (seconds).
struct TimeWindow {
  double start_s = 0.0, duration_s = 0.0;
  bool contains(core::Ticks t) const;
};

/// Injected faults (issue 7; `sim.faults` in a scenario). All off by default.
struct FaultParams {
  double outlier_probability = 0.0;     // per centroid: replaced by a uniform random pixel
  double frame_drop_probability = 0.0;  // per vision cycle: the frame is lost (no readout)
  // Spurious motion: a second object moving on a circle on the table while `distractor` is
  // active; its motion energy is mixed into both centroids with this weight (0: none).
  double distractor_weight = 0.0;
  TimeWindow distractor;
  core::Vec3 distractor_centre_W = core::Vec3(0.9, 0.0, 0.02);
  double distractor_radius_m = 0.08, distractor_speed_mps = 0.3;
  std::vector<LinkBurst> link_bursts;
  std::vector<TimeWindow> stalls;  // the trajectory generator's reader stops polling
  bool any() const;
};

struct ArmRunConfig {
  world::WorldParams world = world::default_world_params();
  control::ControlParams control = control::default_control_params();
  double duration_s = 15.0;
  int latency_cycles = 15;    // the PIPE's 0.25 s
  double host_noise_m = 0.0;  // kPerfect: σ per axis on the packets' positions
  std::uint64_t seed = 1;
  HostVision vision = HostVision::kPerfect;
  double pixel_noise_px = 0.5;  // kModel: σ per image axis of each centroid
  std::string filter = "best";  // kModel: tracking filter (tracking/filter.hpp)
  tracking::FilterParams filter_params;
  std::optional<core::StereoRig> rig;  // kModel: the cameras (none: render::default_rig)
  /// An oracle (DESIGN §10, `oracle.true_rig`): kOn, the host triangulates with the true
  /// cameras above; kOff, with the rig it calibrates itself from chessboards rendered through
  /// them (host_calibration.hpp, `sim.host_calibration`); kAuto (the default): off in the render
  /// mode, on in the model mode (see uses_true_rig).
  enum class OracleSwitch { kAuto, kOn, kOff };
  OracleSwitch oracle_true_rig = OracleSwitch::kAuto;
  /// Whether the host gets the true rig: kAuto is on only in the model mode, whose cameras are
  /// a pinhole projection with centroid noise (no images) and whose runs take ~20 ms, against
  /// the calibration's ~1.3 s once per process (docs/host.md, "Oracles").
  bool uses_true_rig() const {
    return oracle_true_rig == OracleSwitch::kOn ||
           (oracle_true_rig == OracleSwitch::kAuto && vision != HostVision::kRender);
  }
  HostCalibrationParams host_calibration;
  std::vector<Dropout> dropouts;  // kModel: scheduled occlusions
  FaultParams faults;             // injected faults
  // The host (kModel, kRender; host::HostParams, docs/host.md).
  /// Validation gate: m, [0, 10], 0: none. Once the filter has 10 measurements, one farther
  /// (XY) than this from its prediction for the capture instant is not given to it; 30 in a
  /// row restart the track (re-acquisition).
  double gate_m = 0.05;
  /// Epipolar gate: m, [0, 10], 0: none. A centroid pair whose rays pass farther apart than
  /// this does not see one point and is no measurement; works from the first measurement on.
  double ray_gap_max_m = 0.02;
  /// The packets carry the filtered height at capture and no vertical speed (the train runs
  /// on the table).
  bool hold_altitude = true;
  /// With hold_altitude: the packets' height is the track's rail top (known from the setup)
  /// instead of the filtered one; and in any case the measurements given to the filter have
  /// that height, so that the filter's path lies in the track's plane.
  bool altitude_from_track = false;
  /// With altitude_from_track: host::HostParams::height_error_along_sight ([0, 1]).
  double altitude_sight_share = 0.0;
  /// No packet before the filter has this many measurements (the arm holds its start pose
  /// meanwhile); [1, 6000].
  int warmup_measurements = 30;
  /// Arm-proximity coast: m, [0, 10], 0: none. A measurement whose frames were captured while
  /// the moving tool was within this horizontal distance of the filter's train is not given
  /// to the filter, which coasts on what it learned. Pairs with
  /// control.grasp.park_until_stable, which keeps the arm away until the track is stable.
  double arm_coast_m = 0.0;
  /// The start pose's tool point (W, m): the tool points down there, jaws across the train's
  /// start heading; none: hovering over the train's start (grasp + safety height above it).
  /// A park away from the track, out of the train's image, for park_until_stable.
  std::optional<core::Vec3> start_tool_W;
  /// kRender bias calibration (an oracle: simulator_oracle.hpp): once the host has tracked
  /// bias_calibrate_after_m of path (∫ estimated speed, m, [0, 100]), a synthetic train runs
  /// bias_calibration_m (m, [0.1, 10]) along the filter's forecast through the simulator's own
  /// renderer and a second PIPE, and the synthetic point's error is mapped per place of the
  /// table (bias_cell_m cells, m, [0.005, 0.2]); each later measurement is corrected by the map at
  /// the filter's prediction for it. Only a forecast that comes round to its start turning
  /// once is taken for a lap (else it is tried again 0.25 m later). docs/host.md.
  bool bias_synthesis = false;
  /// kRender, honest: the same bias calibration with the host's own scene instead of the
  /// renderer (host::TrainModelScene: a box of the train's size through the host's calibrated
  /// rig into a PIPE of the same program; no appearance, light or shadow). Not with
  /// bias_synthesis.
  bool bias_model = false;
  /// The model's surface detail: cells of this side (m, [0, 1]; 0: plain faces;
  /// host::TrainModelSceneParams::texture_cell_m).
  double bias_model_texture_m = 0.006;
  /// The model's coverage samples per pixel and axis ([1, 16]; 1: each pixel the grey at its
  /// centre, a hard edge; host::TrainModelSceneParams::samples_per_axis).
  int bias_model_samples = 4;
  double bias_calibrate_after_m = 2.0;
  double bias_calibration_m = 1.7;
  double bias_cell_m = 0.02;
  render::RenderParams render;  // the renderer (the render mode, --video, --view)
  RenderVisionParams render_vision = default_render_vision_params();  // kRender: PIPE, window
  std::filesystem::path video_path;  // non-empty: both camera views with overlays (.avi)
  bool view = false;                 // a live highgui window (needs a display)
  /// Non-empty: both camera views with overlays (as in video_path) as a PNG at the first vision
  /// cycle of every schema state, snapshot_NN_STATE.png in this folder (NN counts them from 00;
  /// the paper's Figs. 4 and 19: docs/paper_figures.md).
  std::filesystem::path snapshot_dir;
  /// Non-empty: the run as an MCAP recording with Foxglove's schemas (docs/interop.md, "A run as
  /// a recording"): every vision cycle's frames, scene, series and schema state, and both
  /// cameras' images with their annotations every record_images_every cycles ([1, 3600]; the
  /// default 6 is 10 Hz: a 256² mono8 image with sensor noise barely compresses, and at 60 Hz
  /// the two cameras make most of the file).
  std::filesystem::path record_path;
  int record_images_every = 6;
  // kRender: PIPE stage dumps of the measurements captured at vision cycles [first, last].
  std::filesystem::path dump_dir;
  std::int64_t dump_first_cycle = 0, dump_last_cycle = 4;
  /// The start pose's q6: true, the jaw-across equivalent with the most room in the direction
  /// the train turns the jaws (q6 near its top for a train going forwards); false, the one
  /// nearest mid-range (the first choice, which reached the limit during the first grasps).
  bool start_q6_most_room = true;
  /// Throws core::Error("arm", field, expected).
  void validate() const;
};

/// One row per vision cycle (1/60 s).
struct ArmRow {
  double t_s = 0.0;
  std::string state;
  core::Vec3 train_W;  // the true train (rail top under its centre) now
  Eigen::Quaterniond train_q_W = Eigen::Quaterniond::Identity();  // the Train frame's orientation
  core::Vec3 predicted_W;  // the trajectory generator's object estimate for its last step
  core::Vec3 commanded_tool_W, actual_tool_W;
  Eigen::Quaterniond actual_tool_q_W = Eigen::Quaterniond::Identity();  // the tool frame T's
  double residual_m = 0.0;
  // The host this cycle (kModel): the readout of the frame captured latency ago.
  double capture_t_s = -1.0;                       // −1: nothing read out yet
  std::array<double, 4> uv_px = {-1, -1, -1, -1};  // u0, v0, u1, v1; −1 where missing
  bool measured = false;                           // both centroids, triangulated
  core::Vec3 measured_W;                           // the measurement (for capture_t_s)
  core::Vec3 truth_at_capture_W;                   // the true train at capture_t_s
  bool estimate_valid = false;                     // the filter's state at capture_t_s
  core::Vec3 estimate_W, estimate_v_W;
  bool sent = false;                         // the host sent a packet this cycle
  core::Vec3 host_prediction_W;              // its position (for capture + host horizon)
  double host_prediction_t_s = -1.0;         // that instant (capture + host horizon)
  double host_prediction_heading_rad = 0.0;  // and its heading
  /// Its heading against the train's axis at that instant, modulo 180°, signed, deg.
  double host_heading_error_deg = 0.0;
  /// Its position's 3-D distance from the true train at that instant, mm.
  double host_prediction_error_mm = 0.0;
  double ray_gap_m = -1.0;  // the triangulation's ray gap this cycle (−1: none)
  /// Why the host did not use this cycle's pair: "", "ray_gap", "arm" or "gate".
  std::string_view host_dropped;
  bool bias_valid = false;  // the synthesis' bias subtracted from this cycle's measurement
  core::Vec3 bias_W = core::Vec3::Zero();
  double cross_mm = 0.0, along_mm = 0.0, vertical_mm = 0.0;  // actual tool − true grasp point
  double jaw_error_deg = 0.0;      // tool x against the train's tangent, modulo 180°
  double cmd_jaw_error_deg = 0.0;  // the commanded tool's x against it (the heading's error)
  double jaw_opening_m = 0.0;
  control::JointVector q_actual{};
  control::JointVector q_commanded{};  // the trajectory task's command (before rate limiting)
};

struct ArmTransition {
  double t_s = 0.0;
  std::string from, to, reason;
};

struct ArmSummary {
  /// Every oracle the run's host was handed (DESIGN §10): "true_rig", "perfect_vision",
  /// "ego_render", "bias_synthesis"; empty: an honest host.
  std::vector<std::string> oracles;
  /// Without the true rig: the host's own calibration and its rig's error against the truth.
  std::optional<HostCalibration> host_calibration;
  /// DESIGN §8 (sim/grasp_contact.hpp): success = at jaw closure the train lay between the
  /// jaws, aligned within 5°, tips below its top and above the table, no finger touched it
  /// before, and it then rose 0.05 m with the gripper (`lifted`). failure_reason says why not.
  bool success = false;
  std::string failure_reason;
  bool intercepted = false, closed = false, lifted = false;
  bool schema_done = false;  // the schema reached DONE (it does not know whether it holds a train)
  double time_to_intercept_s = -1.0, time_of_closure_s = -1.0;
  /// The capture time of the host's first measurement (perfect host: of its first packet),
  /// and the closure's time from it (DESIGN §11's first-sight figure); −1: none.
  double first_measurement_s = -1.0, time_to_closure_s = -1.0;
  /// An open path: the train ran into its end and stopped, and the run ended there.
  bool train_at_end = false;
  double closure_cross_mm = 0.0, closure_along_mm = 0.0, closure_vertical_mm = 0.0;
  double closure_jaw_error_deg = 0.0;
  // During TRACK once settled (the schema counting stable steps): tool vs the true grasp point,
  // every vision cycle; 3-D is measured from the hover point (grasp point + safety height).
  double track_cross_rms_mm = 0.0, track_along_rms_mm = 0.0, track_cross_max_mm = 0.0;
  double track_along_max_mm = 0.0, track_3d_rms_mm = 0.0, track_3d_max_mm = 0.0;
  double closure_3d_mm = 0.0;
  std::uint64_t packets_sent = 0, packets_dropped = 0, packets_corrupted = 0;
  std::uint64_t packets_accepted = 0, packets_rejected = 0, packets_in_flight = 0;  // at the end
  std::uint64_t packets_lost = 0;  // sent by the host, never accepted (dropped, rejected)
  std::uint64_t burst_dropped = 0, burst_corrupted = 0;      // by FaultParams::link_bursts
  std::uint64_t outliers = 0, frames_dropped = 0;            // by FaultParams
  std::uint64_t measurements_gated = 0, reacquisitions = 0;  // the host's validation gate
  std::uint64_t packets_below_table = 0;  // … whose height it raised to the table top
  std::uint64_t ray_gap_rejected = 0;     // … and its epipolar gate
  std::uint64_t arm_coasted = 0;          // … measurements not used: the arm near the train
  std::uint64_t bias_corrected = 0;       // … measurements corrected by the bias synthesis
  std::uint64_t distractor_cycles = 0;    // readouts the distractor reached (inside the window)
  std::uint64_t ik_failures = 0, servo_clipped = 0, rate_limited = 0;
  std::uint64_t ik_branch_refusals = 0;       // of ik_failures: a solution only on another branch
  std::uint64_t floor_clamps = 0;             // set points raised to the table floor
  std::uint64_t workspace_clamps = 0;         // set points moved back over the table or into reach
  std::uint64_t shaped_workspace_clamps = 0;  // shaped tool points moved back the same way
  std::uint64_t joint_scaled_steps = 0;       // shaped steps scaled back for joints 1-3 to follow
  std::uint64_t joint_braked_steps = 0;       // ... of them, not even the coast followed: braked
  // The jaws' half turns (trajectory task): at q6's limits, on the schema's request (q6 room
  // gate), and periods held at a limit because the schema forbade a half turn.
  std::uint64_t q6_limit_half_turns = 0, q6_requested_half_turns = 0, q6_limit_holds = 0;
  std::uint64_t intercepts_refused = 0;  // the q6 room gate's refusals (TRACK → TRACK)
  // The host's packets against the truth at their instant (capture + host horizon), after the
  // first 2 s: the tracking filter's quality in the loop.
  double host_prediction_rms_mm = 0.0, host_prediction_cross_rms_mm = 0.0;
  /// The same RMS over the packets sent while the schema was in TRACK (the arm hovering over
  /// the train, or parked with park_until_stable), mm; 0 when no packet was.
  double host_prediction_track_rms_mm = 0.0;
  /// The packets' heading against the train's axis at the instant they are for (mod π), deg.
  double host_heading_rms_deg = 0.0;
  SafetyCounts safety;             // invariants after every servo step (safety.hpp)
  std::int64_t dumped_cycles = 0;  // kRender with a dump_dir
  double sim_over_wall = 0.0;
};

/// Where a run's wall-clock time went (steady_clock, seconds summed over the run): `trackgrasp
/// bench sim`'s per-cycle breakdown. Not written to any of the run's files (they stay
/// deterministic).
struct LoopTimes {
  std::int64_t vision_cycles = 0;
  double setup_s = 0;     // before the first tick: start pose, host calibration, renderers
  double vision_s = 0;    // the cameras and the PIPE (model: projection and noise)
  double host_s = 0;      // the host's cycle less the cameras and the bias lap
  double bias_lap_s = 0;  // the bias calibration's lap (the host's own model or the oracle's)
  double arm_s = 0;       // the line, the trajectory generator, the servos and the gripper
  double total_s = 0;     // run_arm as a whole (the rest: world state, observers, rows, view)
  /// The render mode's cameras (RenderCentroidSource): renders, read-back, sensor, PIPE.
  std::optional<RenderVisionTimes> render;
};

struct ArmRunResult {
  std::vector<ArmRow> rows;  // one per vision cycle
  std::vector<ArmTransition> transitions;
  ArmSummary summary;
  LoopTimes times;
};

ArmRunResult run_arm(const ArmRunConfig& config);

/// Writes timeseries.csv (one row per vision cycle), transitions.csv, summary.json and the TUM
/// trajectories (tum_truth.txt: the Train frame every cycle; tum_host_prediction.txt: each packet's
/// pose, stamped at the instant it predicts; tum_tool.txt: the actual tool frame T every cycle;
/// lines `t x y z qx qy qz qw`, s and m in W, for evo) into out_dir (created), each atomically, and
/// run_marks.gp (the schema's states and the run's events, for the plots) and, with gnuplot on
/// the PATH, arc_length.png (measured vs recovered arc length per step: the paper's Fig. 13),
/// setpoints_xyz.png (x, y, z of the set points against time: Figs. 14–16, and an error panel,
/// with the states shaded and the closure marked) and track_xy.png (set points over the train's
/// path, start and grasp marked: Fig. 17), their scripts beside them. Returns the PNGs
/// written. With `provenance`, summary.json records it ("provenance": version, commit,
/// scenario_sha256, overrides).
struct RunProvenance;
std::vector<std::filesystem::path> write_arm_run(const ArmRunResult& result,
                                                 const std::filesystem::path& out_dir,
                                                 const RunProvenance* provenance = nullptr);

/// The console report of a run: transitions, host prediction and TRACK errors, closure,
/// SUCCESS or FAILURE with its reason, packets.
std::string run_report(const ArmRunResult& result, double duration_s);

}  // namespace trackgrasp::sim
