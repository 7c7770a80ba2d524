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
// to the servos, the gripper is commanded and advanced, a row is logged.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "trackgrasp/control/control_config.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

/// What the host knows of the train.
enum class HostVision {
  kPerfect,  // the truth at capture + host horizon (+ host_noise_m): the arm alone
  kModel,    // vision model: the train's centre projected into both cameras of the default
             // rig, pixel noise, the vision latency, midpoint triangulation, a tracking filter
             // predicting capture + host horizon (issue 6's `model` mode)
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
  /// The start pose's q6: true, the jaw-across equivalent with the most room in the direction
  /// the train turns the jaws (q6 near its top for a train going forwards); false, the one
  /// nearest mid-range (the first choice, which reached the limit during the first grasps).
  bool start_q6_most_room = true;
  /// Throws core::Error("arm", field, expected).
  void validate() const;
};

struct ArmRow {
  double t_s = 0.0;
  std::string state;
  core::Vec3 train_W, predicted_W, commanded_tool_W, actual_tool_W;
  double residual_m = 0.0;
  bool measured = false;  // kModel: a triangulated measurement arrived this period's cycle
  core::Vec3 measured_W;  // kModel: the newest (latency-delayed) measurement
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
  /// DESIGN §8 (sim/grasp_contact.hpp): success = at jaw closure the train lay between the
  /// jaws, aligned within 5°, tips below its top and above the table, no finger touched it
  /// before, and it then rose 0.05 m with the gripper (`lifted`). failure_reason says why not.
  bool success = false;
  std::string failure_reason;
  bool intercepted = false, closed = false, lifted = false;
  bool schema_done = false;  // the schema reached DONE (it does not know whether it holds a train)
  double time_to_intercept_s = -1.0, time_of_closure_s = -1.0;
  double closure_cross_mm = 0.0, closure_along_mm = 0.0, closure_vertical_mm = 0.0;
  double closure_jaw_error_deg = 0.0;
  // During TRACK once settled (the schema counting stable steps): tool vs the true grasp point.
  double track_cross_rms_mm = 0.0, track_along_rms_mm = 0.0, track_cross_max_mm = 0.0;
  std::uint64_t packets_sent = 0, packets_dropped = 0, packets_corrupted = 0;
  std::uint64_t packets_accepted = 0, packets_rejected = 0, packets_in_flight = 0;  // at the end
  std::uint64_t ik_failures = 0, servo_clipped = 0, rate_limited = 0;
  std::uint64_t floor_clamps = 0;  // set points raised to the table floor
  // The jaws' half turns (trajectory task): at q6's limits, on the schema's request (q6 room
  // gate), and periods held at a limit because the schema forbade a half turn.
  std::uint64_t q6_limit_half_turns = 0, q6_requested_half_turns = 0, q6_limit_holds = 0;
  std::uint64_t intercepts_refused = 0;  // the q6 room gate's refusals (TRACK → TRACK)
  // The host's packets against the truth at their instant (capture + host horizon), after the
  // first 2 s: the tracking filter's quality in the loop.
  double host_prediction_rms_mm = 0.0, host_prediction_cross_rms_mm = 0.0;
  double sim_over_wall = 0.0;
};

struct ArmRunResult {
  std::vector<ArmRow> rows;  // one per trajectory period
  std::vector<ArmTransition> transitions;
  ArmSummary summary;
};

ArmRunResult run_arm(const ArmRunConfig& config);

/// Writes arm_timeseries.csv, transitions.csv and summary.json into out_dir (created), each
/// atomically, and with gnuplot on the PATH arm_setpoints_xyz.png (x, y, z of the set points
/// against time: the paper's Figs. 15–17) and arm_xy.png (set points over the train's path:
/// Fig. 18), their scripts beside them. Returns the PNGs written.
std::vector<std::filesystem::path> write_arm_run(const ArmRunResult& result,
                                                 const std::filesystem::path& out_dir);

}  // namespace trackgrasp::sim
