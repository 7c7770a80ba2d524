#pragma once
// The closed loop as blocks (private to sim/; the scheduler is run_arm in arm_run.cpp).
//
//   host ──packet──▶ line ──bytes──▶ trajectory ──q, q̇──▶ plant (servos, gripper)
//     ▲   1/60 s     (bursts:         20 ms, ZOH            1 kHz steps, safety after each
//     │              DelayLine)       of its command        │
//     └──────────── world now (train, the arm at its q) ◀───┘
//   observers (read only): contact, transitions, metrics, rows, view
//
// Timing: vision cycles every 1/60 s (100000 ticks) and trajectory periods every 20 ms (120000
// ticks) on one integer clock; they coincide every 0.1 s. At an event tick t, in this order:
// (1) the plant's servos are integrated up to t, (2) on a vision cycle the host makes its
// packet and the line takes it, (3) the line releases what is due and the trajectory block's
// reader polls the link (unless a stall holds it), (4) on a trajectory period the trajectory
// block steps and commands the plant, (5) the gripper is advanced to t and the observers read
// the state (contact and transitions every event, rows and metrics every vision cycle).
#include <cstdint>
#include <memory>
#include <optional>
#include <random>

#include "arm_start.hpp"
#include "camera_vision.hpp"
#include "simulator_oracle.hpp"
#include "trackgrasp/control/gripper.hpp"
#include "trackgrasp/control/schema_planner.hpp"
#include "trackgrasp/control/servo.hpp"
#include "trackgrasp/control/trajectory_generator.hpp"
#include "trackgrasp/core/delay_line.hpp"
#include "trackgrasp/host/host.hpp"
#include "trackgrasp/host/train_model_scene.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/safety.hpp"

namespace trackgrasp::sim::detail {

/// The host and the cameras: every vision cycle (1/60 s) at most one packet. kPerfect: the
/// true train at capture + host horizon (+ host_noise_m), capture = t − latency_cycles, from
/// t ≥ latency on. kModel / kRender: the simulator's cameras and PIPE (camera_vision.hpp) give
/// the readout for the search window the host (host/host.hpp) programs, and the host gets it
/// with the arm's encoder angles; what the host is handed beyond DESIGN §10 comes from
/// simulator_oracle.hpp.
/// A bias calibration scene (the host's own model or the oracle's lap) with the wall-clock
/// seconds spent in its cycle() (`trackgrasp bench sim`'s `bias_lap`).
class TimedScene : public host::SyntheticScene {
 public:
  explicit TimedScene(host::SyntheticScene& scene) : scene_(scene) {}
  std::optional<Readout> cycle(core::Ticks t, const core::Vec3& put_W, double heading_rad,
                               const host::TrainPrediction& window) override;
  double seconds() const { return seconds_; }

 private:
  host::SyntheticScene& scene_;
  double seconds_ = 0.0;
};

class HostBlock {
 public:
  HostBlock(const ArmRunConfig& config, const world::Track& track);
  std::optional<control::SetpointPacket> cycle(core::Ticks t, const world::WorldState& now,
                                               const control::JointVector& q_encoders,
                                               std::uint16_t seq);
  /// The vision host and its cameras (null for kPerfect).
  const host::Host* host() const { return host_.get(); }
  const CameraVision* cameras() const { return cameras_.get(); }
  /// Wall-clock seconds the bias calibration's lap took so far (either scene; 0 without one).
  double bias_lap_seconds() const { return timed_scene_ ? timed_scene_->seconds() : 0.0; }
  const core::StereoRig& rig() const { return rig_; }
  /// The capture tick of the host's first measurement (perfect host: its first packet's).
  std::optional<core::Ticks> first_measurement() const { return first_measurement_; }
  /// The host's own calibration (no true_rig oracle), else none.
  const std::optional<HostCalibration>& calibration() const { return calibration_; }

 private:
  control::SetpointPacket perfect_packet(core::Ticks now, std::uint16_t seq);
  const ArmRunConfig& c_;
  const world::Track& track_;
  std::mt19937_64 rng_;       // kPerfect's noise
  core::StereoRig true_rig_;  // the cameras that make the images (CameraVision holds it)
  core::StereoRig rig_;       // the host's: true_rig_ (the oracle) or its own calibration
  std::unique_ptr<CameraVision> cameras_;
  std::unique_ptr<SyntheticLap> synthetic_lap_;        // bias_synthesis (an oracle)
  std::unique_ptr<host::TrainModelScene> bias_model_;  // bias_model (the host's own scene)
  std::unique_ptr<TimedScene> timed_scene_;            // either of the two, timed
  std::unique_ptr<host::Host> host_;
  std::optional<core::Ticks> first_measurement_;
  std::optional<HostCalibration> calibration_;
};

/// The host's parameters from the scenario: its settings and what it knows of the setup
/// (DESIGN §10: the rig as given, its arm's base and gripper, the train's height, the table
/// plane and the track's rail-top height).
host::HostParams host_params(const ArmRunConfig& config, const core::StereoRig& rig);
/// The host's own bias-calibration scene (bias_model): its rig, the train's declared size and
/// the cameras' PIPE program (DESIGN §10), nothing of the scene's appearance.
host::TrainModelSceneParams train_model_params(const ArmRunConfig& config,
                                               const core::StereoRig& rig);

/// The serial line between host and trajectory generator with FaultParams::link_bursts: a
/// packet sent in a burst is lost or corrupted with the burst's probabilities and held back by
/// its extra latency (a DelayLine) before the link (its own latency and losses) takes it.
class LineBlock {
 public:
  LineBlock(const ArmRunConfig& config, control::SharedLink& link);
  void send(core::Ticks t, const control::SetpointPacket& packet);
  /// Puts every held packet whose delay is over on the link.
  void release_due(core::Ticks t);
  std::uint64_t burst_dropped() const { return dropped_; }
  std::uint64_t burst_corrupted() const { return corrupted_; }
  std::size_t held() const { return held_.size(); }

 private:
  const ArmRunConfig& c_;
  control::SharedLink& link_;
  std::mt19937_64 fault_rng_;  // its own stream: enabling a burst leaves the others alone
  core::DelayLine<control::PacketBytes> held_;
  std::uint64_t dropped_ = 0, corrupted_ = 0;
};

/// The arm: the joint servos (1 kHz steps, servo.hpp) with the safety monitor checking every
/// step's state, and the gripper.
class PlantBlock {
 public:
  PlantBlock(const ArmRunConfig& config, const control::TransformEquation& eq,
             const StartPose& start);
  /// Integrates the servos up to t (whole steps), each step checked.
  void advance_to(core::Ticks t);
  core::Pose tool_pose() const;  // X_WT of the servos' q
  control::JointServo servo;
  control::Gripper gripper;
  SafetyMonitor safety;

 private:
  const control::TransformEquation& eq_;
};

/// The trajectory generator, deterministic: the reader polls the link at every event (a
/// FaultParams stall stops it); every trajectory period the task steps (schema → TE → IK), its
/// command is held until the next period (a zero-order hold), rate-limited and handed to the
/// servos, and the gripper is commanded as the schema says.
class TrajectoryBlock {
 public:
  TrajectoryBlock(const ArmRunConfig& config, const control::TransformEquation& eq,
                  const StartPose& start, control::SharedLink& link);
  void poll(core::Ticks t);
  core::Ticks next_period() const { return command_.next_sample_tick(); }
  /// The period at t (t == next_period()): steps and commands the plant.
  void step(core::Ticks t, const core::Pose& X_WT_measured, PlantBlock& plant);
  /// The task's command of its latest period (the start pose before the first).
  const control::JointCommand& command() const { return command_.value(); }
  const control::GraspSchemaPlanner& planner() const { return planner_; }
  const control::TrajectoryTask& task() const { return task_; }
  const control::SetpointReader& reader() const { return reader_; }
  const control::CommandRateLimiter& limiter() const { return limiter_; }

 private:
  const ArmRunConfig& c_;
  control::SetpointMailbox mailbox_;
  control::SetpointReader reader_;
  control::GraspSchemaPlanner planner_;
  control::TrajectoryTask task_;
  control::CommandRateLimiter limiter_;
  core::ZeroOrderHold<control::JointCommand> command_;
};

/// The actual tool against the true grasp point in the train's frame (mm).
struct ToolError {
  double along_mm = 0.0, cross_mm = 0.0, vertical_mm = 0.0, norm_mm = 0.0;
};
ToolError tool_error(const core::Pose& X_WT, const core::Pose& X_WTrain, double grasp_height_m);

/// Contact (DESIGN §8), at every event: a finger touching the train while the jaws are open
/// knocks it off, the tips must never go below the table; the closure's check and geometry;
/// the lift. Writes the summary's contact fields.
class ContactObserver {
 public:
  ContactObserver(const ArmRunConfig& config, ArmSummary& summary);
  void observe(core::Ticks t, const core::Pose& X_WT, const core::Pose& X_WTrain,
               const control::Gripper& gripper, const ToolError& e);
  bool held() const { return held_; }

 private:
  const ArmRunConfig& c_;
  ArmSummary& sum_;
  bool was_closed_ = false;
  bool held_ = false;  // the jaws closed on the train (check_closure passed)
  double closure_z_ = 0.0;
};

/// The schema's transitions as they happen (every event): the run's list, the intercept's time
/// and whether DONE was reached.
class TransitionObserver {
 public:
  void observe(const control::GraspSchema& schema, ArmRunResult& out);

 private:
  std::size_t logged_ = 0;
};

/// The loop's error figures (every vision cycle): the host's packets against the truth at the
/// instant they are for (after the first 2 s), and the tool during settled TRACK.
class MetricsObserver {
 public:
  explicit MetricsObserver(const ArmRunConfig& config, const world::Track& track);
  /// A packet against the true train at the instant it predicts (capture + host horizon).
  struct PacketError {
    double heading_rad = 0.0;  // its heading against the train's axis, mod π, signed
    double position_m = 0.0;   // |its position − the train's|, 3-D
  };
  /// A packet sent: its error (and, after the first 2 s, into the summary's RMS figures; into
  /// the TRACK one too while the latest row was in TRACK).
  PacketError on_packet(const control::SetpointPacket& packet);
  void on_row(control::GraspState state, int stable_count, const ToolError& e, ArmSummary& sum);
  void finish(ArmSummary& sum) const;

 private:
  const ArmRunConfig& c_;
  const world::Track& track_;
  double hp2_ = 0, hc2_ = 0, hh2_ = 0, tc2_ = 0, ta2_ = 0, t32_ = 0;
  double hpt2_ = 0;  // the packets' squared errors while the schema was in TRACK
  std::size_t n_hp_ = 0, n_track_ = 0, n_hpt_ = 0;
  bool in_track_ = false;  // the latest row's state was TRACK
};

/// The state of one vision cycle that a row records.
struct RowInputs {
  core::Ticks t = 0;
  const control::GraspSchemaOutput* schema = nullptr;
  const control::JointCommand* command = nullptr;
  const PlantBlock* plant = nullptr;
  const HostBlock* host = nullptr;
  core::Pose X_WT_actual, X_WTrain;
  ToolError error;
  std::optional<MetricsObserver::PacketError> packet_error;  // this cycle's packet's
};
ArmRow make_row(const ArmRunConfig& config, const world::Track& track, const RowInputs& in);

/// The true Train frame at `tick` (the scenario's motion; the arm plays no part).
core::Pose train_at(const ArmRunConfig& config, const world::Track& track, core::Ticks tick);

/// The summary's counters from the blocks at the end of a run.
void collect_counters(const HostBlock& host, const LineBlock& line, control::SharedLink& link,
                      const TrajectoryBlock& trajectory, const PlantBlock& plant, ArmSummary& sum);

}  // namespace trackgrasp::sim::detail
