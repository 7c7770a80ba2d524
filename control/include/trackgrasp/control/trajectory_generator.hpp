#pragma once
// The trajectory generator — a separate component, as in 1993 (DESIGN §7, issue 5): two tasks
// sharing the latest setpoint under mutual exclusion.
//
//   reader (low priority)   SetpointReader::poll(now): takes the packets the serial line has
//                           delivered, decodes and validates them (PacketReceiver) and posts
//                           the newest to the SetpointMailbox.
//   trajectory (high prio.) TrajectoryTask::step(t), every period (20 ms; 30 ms option): takes
//                           the newest setpoint, feeds a fixed-gain α-β-γ filter with it, and
//                           extrapolates the object to t + lead over late or missing packets;
//                           asks the ToolPlanner (the grasp schema, or a hover) for the tool
//                           pose; solves the transform equation and the IK (nearest the last
//                           command) and publishes the joint command.
//
// The same two task bodies run in two modes:
//   - deterministic: the simulator calls link.send / reader.poll / task.step at its ticks, in
//     a fixed order, on one thread (bit-identical runs);
//   - threaded: ThreadedTrajectoryGenerator runs each body on its own std::thread against a
//     steady clock (tested under ThreadSanitizer: `TRACKGRASP_SANITIZE=thread`, .ci/run).
//
// Time. A packet's position is the host's prediction for capture_tick + host_horizon (the
// vision latency plus the look-ahead the host already added, 0.35 s by default): the α-β-γ
// filter takes it as a measurement of the object at that instant. At a trajectory tick t the
// object is wanted at t + lead (default 0: the host's look-ahead already leads the servo lag);
// the filter extrapolates from its last packet instant to there, which is a short step when
// packets are on time and a longer one over a gap. After max_extrapolation_s without a packet
// the estimate is marked stale and the planner holds (ObjectEstimate::stale).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/serial_link.hpp"
#include "trackgrasp/control/tool_shaper.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/core/alpha_beta_gamma.hpp"
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::control {

struct TrajectoryGeneratorParams {
  double period_s = 0.020;           // 20 ms; 30 ms option (any whole number of ms in [5, 100])
  double host_horizon_s = 0.35;      // a packet's position is for capture + this
  double abg_theta = 0.5;            // fading-memory parameter of the α-β-γ extrapolator
  double max_extrapolation_s = 0.5;  // beyond this without a packet: stale
  /// Heading smoothing over packets, in (0, 1]: ψ ← ψ_pred + α·wrap(ψ_packet − ψ_pred), with
  /// ψ_pred the smoothed heading turned by the previous packet's curvature × speed × Δt (so a
  /// steady turn is followed without lag). 1: the newest packet's heading as it came (the
  /// first design). The α-β-γ smooths only positions; at 30 cm/s the host's packet-to-packet
  /// heading jitter (several degrees) went straight into q6's command and its velocity
  /// feed-forward, and q6 lagged its command by up to 1.4 rad.
  double heading_alpha = 0.15;
  /// Safety floor: a planner target below this height (W z of the tool, the jaw tips) is
  /// raised to it and counted (TrajectoryTask::floor_clamps). The arm loop sets it to the table
  /// top plus a margin; the default leaves targets alone.
  double min_tool_z_m = -1e9;
  /// Safety ceiling: a planner target above this height (W z of the tool) is lowered to it and
  /// counted as a workspace clamp; > min_tool_z_m. The arm loop sets it under the safety box's
  /// top (sim/safety.hpp); the default leaves targets alone. A hovering arm follows the host's
  /// height, and a host whose estimate ran away upwards (the arm's own motion energy in the
  /// render mode with no ego-motion mask) lifted the tool out of the box.
  double max_tool_z_m = 1e9;
  /// Workspace box for planner targets (W x and y of the tool): a target outside is moved to
  /// the nearest point inside and counted (TrajectoryTask::workspace_clamps). The arm loop sets
  /// it to the table's footprint; the default leaves targets alone. A diverged estimate (after
  /// centroid outliers, say) otherwise sent the tool a metre off the table.
  double min_tool_x_m = -1e9, max_tool_x_m = 1e9, min_tool_y_m = -1e9, max_tool_y_m = 1e9;
  /// Reach: a planner target farther than this from axis 1, horizontally (W x–y distance
  /// from the shoulder, X_WS), is pulled in radially to it and counted as a workspace clamp.
  /// The arm loop sets it to 95% of the stretched arm's horizontal reach: targets beyond it
  /// had no solution on the current branch or a near-singular elbow one, and a prediction
  /// 20 cm off (the paper filter at 30 cm/s) drove the servos there — the elbow lagged, the
  /// shoulder overshot, the jaw tips went under the table (71 servo steps, seed 2). The
  /// default leaves targets alone.
  double max_tool_radius_m = 1e9;
  /// ... and one nearer than this is pushed out radially: near the base the elbow folds to
  /// joint 3's limit (−225°) and the only solutions left are on the other branch (render
  /// mode, 20 cm/s: a target 0.34 m from axis 1). The arm loop sets 0.36 m; default 0.
  double min_tool_radius_m = 0.0;
  /// The tool point's speed and acceleration limits between the planner and the IK
  /// (tool_shaper.hpp; YAML tool_max_speed_mps, tool_max_accel_mps2 — 0: off —,
  /// tool_braking_fraction). The floor and workspace clamps act on the planner's target before
  /// it; the shaped point brakes for the same floor and workspace, and is clamped to them last.
  ToolShaperParams tool;
  /// Throws core::Error("trajectory", field, expected).
  void validate() const;
  core::Ticks period_ticks() const;
};

/// The planner targets' workspace of `params` — the box over the table (x, y) and the reach
/// ring round axis 1 (horizontal distance from axis1_W, radially) — with p moved to its nearest
/// point inside; true when p moved. The floor (min_tool_z_m) is not part of it; the ceiling
/// (max_tool_z_m) is.
bool clamp_to_workspace(const TrajectoryGeneratorParams& params, const Eigen::Vector2d& axis1_W,
                        core::Vec3& p);
/// The same workspace, floor included, as the region the tool shaper brakes for: the shaped
/// point stays where the targets may be (tool_shaper.hpp, set_workspace).
ToolWorkspace tool_workspace(const TrajectoryGeneratorParams& params,
                             const Eigen::Vector2d& axis1_W);

/// The newest setpoint, shared by the two tasks under a mutex. post() keeps only the newest
/// (the reader has already rejected older sequence numbers); take() hands it out once.
class SetpointMailbox {
 public:
  void post(const SetpointPacket& p);
  /// True and the packet when one was posted since the last take().
  bool take(SetpointPacket& out);
  std::uint64_t posted() const;

 private:
  mutable std::mutex mutex_;
  SetpointPacket latest_;
  bool fresh_ = false;
  std::uint64_t posted_ = 0;
};

/// The serial line as both ends share it: the host's send() and the reader's poll() may run
/// on different threads, so the line model sits behind a mutex here.
class SharedLink {
 public:
  explicit SharedLink(const SerialLinkParams& params) : link_(params) {}
  void send(core::Ticks t, const PacketBytes& bytes);
  template <class Sink>
  void deliver_until(core::Ticks t, Sink&& sink) {
    std::lock_guard lock(mutex_);
    link_.deliver_until(t, sink);
  }
  SerialLink& unsafe_link() { return link_; }  // counters, after the threads have stopped

 private:
  std::mutex mutex_;
  SerialLink link_;
};

/// The low-priority task's body.
class SetpointReader {
 public:
  SetpointReader(SharedLink& link, SetpointMailbox& mailbox) : link_(link), mailbox_(mailbox) {}
  /// Every packet the line delivered by `now`: decoded, validated, the accepted ones posted.
  void poll(core::Ticks now);
  const PacketReceiver& receiver() const { return receiver_; }

 private:
  SharedLink& link_;
  SetpointMailbox& mailbox_;
  PacketReceiver receiver_;
};

/// What the trajectory task believes about the object at the tick it plans for.
struct ObjectEstimate {
  bool valid = false;                   // at least one setpoint arrived
  bool stale = false;                   // the newest is older than max_extrapolation_s
  core::Ticks t = 0;                    // the instant this estimate is for (tick + lead)
  core::Vec3 p_W = core::Vec3::Zero();  // the α-β-γ over packet positions, at t
  core::Vec3 v_W = core::Vec3::Zero();  // the newest packet's velocity, turned with the heading
  double heading_rad = 0.0;  // the newest packet's, turned by curvature × distance since
  double curvature_1pm = 0.0;
  double extrapolated_s = 0.0;  // how far past the newest packet's instant
  /// Cross-track prediction residual (m): how far, across the heading in the table plane, the
  /// newest packet's position fell from where the α-β-γ had predicted it before taking it;
  /// held until the next packet. The grasp schema's measure of stable tracking.
  double residual_m = 0.0;
  std::uint16_t seq = 0;  // of the newest packet used
};

/// The wrist as the trajectory task hands it to the planner before each tool_target: how far
/// the heading the jaws follow may still turn each way before q6 (of the last command) reaches
/// a limit. Turning the tool about its approach z_T by δ turns the jaws' heading by
/// ±δ (− when z_T points down), so with the tool pointing down the heading's counter-clockwise
/// room is q6 − q6_min and its clockwise room q6_max − q6.
struct WristRoom {
  bool valid = false;            // false before the first command the room is known for
  double q6_rad = 0.0;           // the last command's q6
  double heading_ccw_rad = 0.0;  // the heading may turn this far counter-clockwise (≥ 0)
  double heading_cw_rad = 0.0;   // … and this far clockwise (≥ 0)
};

/// What the planner asks of the task's jaw choice (the π symmetry of the parallel jaws) in the
/// period it just planned.
struct JawPolicy {
  /// true: where the equivalent nearest the last q6 lies beyond q6's limits, take the next one
  /// inside (a half turn of the wrist). false: stay on the nearest equivalent clamped to the
  /// limit instead (the jaws lag the heading, but never swing half a turn through the train).
  bool allow_limit_half_turn = true;
  /// ±1: turn the jaws by a half turn now, to the equivalent that gives the heading π more room
  /// counter-clockwise (+1) or clockwise (−1); 0: none.
  int half_turn_for_heading = 0;
};

/// Where the tool should be for an object estimate (the grasp schema implements it; a hover
/// planner for tests and the arm demo).
class ToolPlanner {
 public:
  virtual ~ToolPlanner() = default;
  /// The tool pose in W at tick t. Called once per trajectory period.
  virtual core::Pose tool_target(core::Ticks t, const ObjectEstimate& object) = 0;
  /// Called before each tool_target with the wrist's room (default: ignored).
  virtual void set_wrist_room(const WristRoom& /*room*/) {}
  /// Asked after each tool_target (default: half turns at the limits, none requested).
  virtual JawPolicy jaw_policy() const { return {}; }
};

/// One trajectory period's result.
struct JointCommand {
  core::Ticks t = 0;
  JointVector q = {0, 0, 0, 0, 0, 0};
  IkStatus status = IkStatus::kOk;
  ObjectEstimate object;
  core::Pose X_WT = core::Pose::Identity();  // the pose solved: the shaped target
  /// The planner's target after the floor and workspace clamps, before the shaper.
  core::Pose X_WT_planned = core::Pose::Identity();
};

/// True if any of joints 1–3 (the arm's, which carry the branch: arm and elbow) moves from
/// `from` to `to` by more than max_s seconds of its top speed (or a value is not finite).
/// The trajectory task refuses such an IK solution: it is on another branch.
bool arm_joints_jump(const JointVector& from, const JointVector& to, double max_s);

/// The high-priority task's body.
class TrajectoryTask {
 public:
  /// `q_start`: the arm's joints when the task starts (the first IK's "nearest" reference).
  TrajectoryTask(const TrajectoryGeneratorParams& params, const TransformEquation& equation,
                 SetpointMailbox& mailbox, ToolPlanner& planner, const JointVector& q_start);
  /// One period at tick t (t increasing). Allocates nothing.
  const JointCommand& step(core::Ticks t);
  const JointCommand& last() const { return last_; }
  /// The object estimate at tick t from the setpoints taken so far (no side effect).
  ObjectEstimate estimate_at(core::Ticks t) const;
  std::uint64_t setpoints_used() const { return used_; }
  const TrajectoryGeneratorParams& params() const { return p_; }
  /// Periods whose pose had no solution, or only one on another branch (counted as well in
  /// branch_refusals()): the last command was held.
  std::uint64_t ik_failures() const { return ik_failures_; }
  std::uint64_t branch_refusals() const { return branch_refusals_; }
  std::uint64_t floor_clamps() const { return floor_clamps_; }
  std::uint64_t workspace_clamps() const { return workspace_clamps_; }
  /// Periods in which the shaped point itself left the box or the ring despite its braking and
  /// was moved back (ToolMotionShaper::clamp_to_workspace); a shaped point under the floor is
  /// counted in floor_clamps().
  std::uint64_t shaped_workspace_clamps() const { return shaped_workspace_clamps_; }
  /// Periods whose shaped step was scaled back because the joint command it solved to asked
  /// joints 1–3 for more acceleration than joint_fraction of their limit (step(), below).
  std::uint64_t joint_scaled_steps() const { return joint_scaled_steps_; }
  /// ... of them, the steps whose coast did not follow either: joints 1–3 braked instead.
  std::uint64_t braked_steps() const { return braked_steps_; }
  /// The tool-motion shaper (its limited_steps(): periods in which it changed the target).
  const ToolMotionShaper& tool_shaper() const { return shaper_; }
  /// Half turns of the jaws taken at q6's limits, and those the planner requested.
  std::uint64_t limit_half_turns() const { return limit_half_turns_; }
  std::uint64_t requested_half_turns() const { return requested_half_turns_; }
  /// Periods in which the planner forbade a limit half turn and q6 was held at the limit.
  std::uint64_t limit_holds() const { return limit_holds_; }

 private:
  TrajectoryGeneratorParams p_;
  TransformEquation eq_;
  SetpointMailbox& mailbox_;
  ToolPlanner& planner_;
  // The paper's gap filler over packet positions at their instants (the same fixed-gain
  // estimator as tracking's `abg` baseline: core/alpha_beta_gamma.hpp).
  core::AlphaBetaGamma abg_;
  bool has_packet_ = false;
  SetpointPacket newest_;
  core::Ticks newest_t_ = 0;  // capture + host horizon
  double residual_m_ = 0.0;
  double heading_rad_ = 0.0;     // the smoothed heading at newest_t_ (heading_alpha)
  double jaw_half_turns_ = 0.0;  // last command's q6 minus the IK's q6 (k·π, jaw symmetry)
  // The newest packet from the mailbox into the α-β-γ and the heading, unless its instant is
  // not newer than the last one's.
  void take_newest_packet();
  // The shaped pose's IK, with the shaped step scaled back (towards the shaper's coast point)
  // as far as needed for joints 1–3 to follow it within their acceleration limits.
  IkChoice followable_ik(const JointVector& seed);
  /// Joints 1–3 of `coast` (the coast step's IK) brought within joint_fraction of their
  /// acceleration limits of the last two commands; the shaped point restarted at rest where
  /// they take the tool.
  IkChoice braked_step(IkChoice coast);
  // The worst of |q̈_i| / (joint_fraction · max_accel_i), i = 1..3, for q after the last two
  // commands (second difference over the period): > 1, the joints could not follow q.
  double joint_accel_ratio(const JointVector& q) const;
  // joint_fraction of joint i's acceleration limit (rad/s², i = 0..2): what a command may ask.
  double followable_accel_radps2(std::size_t i) const;
  JointCommand last_;
  ToolMotionShaper shaper_;
  std::uint64_t branch_refusals_ = 0;
  std::uint64_t used_ = 0, ik_failures_ = 0, floor_clamps_ = 0, workspace_clamps_ = 0;
  std::uint64_t shaped_workspace_clamps_ = 0, joint_scaled_steps_ = 0, braked_steps_ = 0;
  // The commands of the last two periods (joints 1–3 are checked against their acceleration).
  JointVector q_prev_{}, q_prev2_{};
  std::uint64_t limit_half_turns_ = 0, requested_half_turns_ = 0, limit_holds_ = 0;
};

/// The threaded mode: the two bodies on their own threads, ticks from a steady clock that
/// starts at 0 when start() is called. The reader polls every `reader_poll_ms`; the trajectory
/// thread wakes at every period (sleep_until, so periods do not drift). Real-time priorities
/// are requested (SCHED_FIFO) and used where the process may (CAP_SYS_NICE); otherwise both
/// run at normal priority — rt_priority_granted() says which.
class ThreadedTrajectoryGenerator {
 public:
  ThreadedTrajectoryGenerator(SetpointReader& reader, TrajectoryTask& task, int reader_poll_ms = 1);
  ~ThreadedTrajectoryGenerator();
  void start();
  void stop();
  /// The clock both threads use, in ticks since start().
  core::Ticks now() const;
  /// The newest command, copied under the lock the trajectory thread publishes it with.
  JointCommand latest_command() const;
  std::uint64_t periods() const { return periods_.load(); }
  bool rt_priority_granted() const { return rt_granted_.load(); }

 private:
  SetpointReader& reader_;
  TrajectoryTask& task_;
  int poll_ms_;
  std::atomic<bool> running_{false};
  std::atomic<bool> rt_granted_{false};
  std::atomic<std::uint64_t> periods_{0};
  std::chrono::steady_clock::time_point t0_;
  mutable std::mutex command_mutex_;
  JointCommand command_;
  std::thread reader_thread_, trajectory_thread_;
};

}  // namespace trackgrasp::control
