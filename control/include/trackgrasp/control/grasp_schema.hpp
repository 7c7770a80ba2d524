#pragma once
// The grasp schema — the paper's motor programs (DESIGN §7, issue 5 "Grasp schema";
// docs/grasp_schema.md has the state diagram and every choice made where the paper was silent).
//
// A deterministic state machine that the trajectory generator steps once per trajectory period.
// It turns the host's latest prediction of the train into the commanded tool pose and the
// gripper command; it does not run the transform equation, the IK or the servos (the caller
// does, with the frames it hands out: X_WT = X_WF · X_FT, F the motion's reference frame).
//
//     GraspSchema schema(GraspSchemaParams{}, X_WT_start);       // throws core::Error("grasp", …)
//     for (core::Ticks t = 0;; t += period_ticks) {                // one trajectory tick
//       GraspSchemaInput in{.t = t, .residual_m = host_residual};
//       if (have_setpoint) in.prediction = setpoint_at(t);        // p, v, heading, curvature
//       const GraspSchemaOutput out = schema.step(in);            // allocates only on a change
//       const IkChoice pick = ik_for_grasp(eq, out.X_WF, out.X_FT, q_now);
//       gripper.command(out.gripper);
//     }
//     for (const GraspTransition& tr : schema.log()) … // {tick, from, to, reason}
//
// States (transitions happen at the first step whose tick t reaches the condition; a step's
// output is that of the state it ends in, and a state entered in a step runs in that step):
//
//   ACQUIRE   holds X_WT_start, jaws open, until the first valid prediction      → TRACK
//             (park_until_stable: until stable, min_track_m run and, with
//             straight_curvature_1pm, the planned contact on a straight)
//   TRACK     hovers X_OH = Tz(grasp_height + safety_height)·R_down above the predicted object,
//             x_T along the predicted heading, z_T down; counts consecutive "stable" steps
//             (residual < stable_residual_m, and the measured tool within settle_tolerance_m
//             of the command when the caller supplies it); the step that makes the count
//             reach stable_steps                                                  → INTERCEPT
//             (straight_curvature_1pm: when the contact falls on a straight; a parked arm
//             whose next straight is far drives back to the park                  → ACQUIRE)
//   INTERCEPT at its first step t0: contact tick t_c = t0 + intercept_s and the prediction P0
//             of t0 frozen (open loop). X_WT(t) = X_WO_P0(t) · X_OH · D(r(t)), the Drive from
//             the hover to X_OG in the object frame as P0 extrapolates it along its circle to t,
//             r(t) = profile((t − t0)/(t_c − t0)). From the step after t0: residual >
//             abort_residual_m, or the prediction coasting more than abort_coast_s past the
//             newest setpoint (checked first, the contact step included)           → ABORT;
//             else t ≥ t_c (the commanded pose is then the grasp pose predicted for t)
//                                                                                  → GRASP
//   ABORT     a Drive back to the hover in the *latest* prediction's frame, over abort_retreat_s,
//             from the pose INTERCEPT would have commanded at the abort tick       → TRACK
//             (stable count restarted)
//   GRASP     jaws commanded closed; X_WT = X_WO_P0(t) · X_OG (still the open-loop frame, so the
//             pose is continuous at contact) for close_s                          → LIFT
//   LIFT      a Drive in W straight up by lift_height_m over lift_s from the last GRASP pose
//             (the train is in the hand and no longer a moving frame)             → DONE
//   DONE      terminal: holds the lifted pose, jaws closed.
//
// The object frame O (the train as predicted): origin at the prediction's p_W (the Train frame's
// origin: on the rail top under the train's centre), x_O along the predicted heading, z_O = z_W.
// The grasp frame G on it: X_OG = Tz(grasp_height_m) · R_down, R_down = diag(1, −1, −1) (x_T =
// x_O, z_T down, so the jaws close along ±y_T across the heading).
//
// Extrapolation (extrapolate_prediction): from the prediction's tick to t the object runs along
// the circle of its curvature κ (a straight line for κ = 0) at the signed speed u = v_xy ·
// (cos ψ, sin ψ); the heading turns by κ·u·τ; z moves with v_z.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trackgrasp/control/drive.hpp"
#include "trackgrasp/control/jaw_alignment.hpp"  // R_O_tool_down
#include "trackgrasp/control/lap_record.hpp"
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::control {

/// r(s) of a Drive for s = elapsed fraction in [0, 1]. Both start and end at rest relative to
/// the motion's frame (zero dr/ds at s = 0 and 1).
enum class DriveProfile {
  kQuintic,  ///< r = 10s³ − 15s⁴ + 6s⁵: zero velocity and acceleration at both ends (default)
  kCosine,   ///< r = (1 − cos πs)/2: zero velocity at both ends
};
/// The profile's r at fraction s (clamped into [0, 1]; a non-finite s reads as 0).
double drive_profile_r(DriveProfile profile, double s);

/// Every threshold, duration and height of the schema, with its default, in one place.
struct GraspSchemaParams {
  double safety_height_m = 0.08;     // m, (0, 0.5]: TRACK hovers this high above the grasp point
  double grasp_height_m = 0.03;      // m, [0, 0.2]: G above the rail top; half the 0.06 m train
  double stable_residual_m = 0.005;  // m, (0, 0.1]: a step is stable when residual < this
  int stable_steps = 25;             // [1, 100000]: consecutive stable steps before INTERCEPT
                                     // (25 · 20 ms = 0.5 s of stable tracking)
  double settle_tolerance_m = 0.01;  // m, (0, 0.5]: with the measured tool given, a step is
                                     // stable only within this of the command
  double abort_residual_m = 0.015;   // m, [stable_residual_m, 0.5]: INTERCEPT aborts when
                                     // residual > this
  /// s, [−1, 10]: INTERCEPT aborts, and a TRACK step is not stable, when the prediction runs
  /// more than this past the newest setpoint's instant (GraspSchemaInput::prediction_age_s).
  /// Normally that age is −0.09 s (the host predicts 0.35 s ahead, its packet arrives 0.26 s
  /// after the capture), so 0.1 s means ~11 setpoints in a row missing: a stalled reader must
  /// not leave the intercept descending on a coasting estimate.
  double abort_coast_s = 0.1;
  /// s, (0, 10]: t_c − t0, the open-loop Drive's duration. 0.6 s: the hover-to-grasp descent
  /// within the joints' acceleration limits (a shorter one overshoots below the grasp point).
  double intercept_s = 0.6;
  DriveProfile profile = DriveProfile::kQuintic;  // r(t) of every Drive (INTERCEPT, ABORT, LIFT)
  double abort_retreat_s = 0.2;                   // s, (0, 10]: ABORT's Drive back to the hover
  double close_s = 0.15;       // s, (0, 5]: the gripper's closing time, GRASP's duration
  double lift_height_m = 0.1;  // m, (0, 0.5]: LIFT raises the tool this much
  double lift_s = 0.5;         // s, (0, 10]: LIFT's duration
  /// false (the paper's schema): INTERCEPT and GRASP move in the object frame predicted at the
  /// intercept's start, with no visual correction. true (ours, past the paper): they move in
  /// the latest prediction's frame, so a prediction that improves during the move (the train
  /// entering a bend the start prediction could not know) corrects it. Default true: it grasps
  /// far more often in the model-vision sweeps (docs/grasp_schema.md).
  bool closed_loop_intercept = true;
  /// s, [0, 10]: the approach (ours). On ACQUIRE → TRACK the tool drives from the start pose to
  /// the hover over this long, in the predicted object's frame (a straight line in O, the
  /// profile's r); a step during it is not stable. 0: the tool jumps to the hover in one step
  /// (a step command can sweep the open fingers across the train).
  double approach_s = 0.5;
  /// Parked tracking (ours, for vision that sees the arm): true: ACQUIRE holds the start pose —
  /// the arm still, so it makes no motion energy of its own in the cameras' view — until the
  /// predictions have been stable (residual < stable_residual_m, not coasting) for
  /// stable_steps steps in a row and have run min_track_m; only then does TRACK drive to the
  /// hover (approach_s) and count its own stable steps. false: TRACK on the first valid
  /// prediction (the paper's). For the render mode, where a hovering arm biases the rendered
  /// point toward itself (docs/render_vision.md).
  bool park_until_stable = false;
  /// rad, (0, π/2]: jaws settled. With the measured tool pose given, a TRACK step is stable
  /// only if the measured jaws are within this of the commanded ones (about z_T, modulo the
  /// jaws' half-turn symmetry), so no INTERCEPT starts while the wrist is still turning.
  double settle_jaw_tolerance_rad = 0.17;  // 10°
  /// m, [0, 100]: intercept timing (ours). INTERCEPT waits until the predicted object has run
  /// this far (arc length of the predictions since the first): a host whose filter learns the
  /// path (tracking's `best`) predicts the heading worst on its first lap. 2.5 m: 1.6 laps of
  /// the default 1.54 m track — the lap, the second of scoring before `best` trusts its path
  /// walk, and a few refinements of the path (docs/control.md, "Heading"); a longer track
  /// needs more.
  double min_track_m = 2.5;
  /// q6 room gate (ours): with the wrist's room given, INTERCEPT starts only if q6 can follow
  /// the heading's predicted turn over intercept_s + close_s (curvature × speed × time) plus
  /// q6_room_margin_rad without reaching a limit. Otherwise the schema logs the refusal,
  /// restarts the stable count and asks for a half turn of the jaws (in TRACK, where it cannot
  /// touch the train), and from INTERCEPT to DONE it forbids limit-forced half turns. false:
  /// the 1993 behaviour, where a limit reached during the intercept turns the wrist by π.
  bool q6_room_gate = true;
  double q6_room_margin_rad = 0.3;  // rad, [0, π]: the gate's room beyond the predicted turn
  /// 1/m, [0, 100]: contact on a straight (ours). > 0 plans the contact onto a straight of the
  /// path (|curvature| ≤ this, 2 cm of margin each side), where the heading the jaws must match
  /// holds still through the closing and a heading or along-track error of the host cannot
  /// turn the jaws as a bend does. The schema records the predictions' curvature per
  /// centimetre run (LapRecord: the lap is where the heading has turned 2π) and forecasts the
  /// curvature at a distance by the one a lap before. A parked arm (park_until_stable) leaves
  /// its park only when the earliest contact — approach_s + stable_steps periods +
  /// intercept_s ahead at the latest speed — and the closing after it fall on a straight;
  /// INTERCEPT starts only when its contact and closing do (the stable count runs meanwhile).
  /// A parked arm whose TRACK missed its straight, with the next one too far to wait for over
  /// the train (the host coasts while the arm is near), drives back to its park (TRACK →
  /// ACQUIRE, over approach_s) and plans again. Before the first lap is recorded the plan
  /// cannot be made and is not asked for. 0: off (contact wherever stable tracking puts it,
  /// the paper's). docs/grasp_schema.md, "Where and when to close".
  double straight_curvature_1pm = 0.0;
  /// s, [0, 5]: with the plan, the contact falls at least this long after the straight's
  /// start, at the latest speed (and never less than 2 cm into it) — time for the wrist, which
  /// turned with the heading through the bend, to settle, and for the host's coast running a
  /// few centimetres ahead of the train. 0: 2 cm.
  double straight_entry_s = 0.0;
  /// rad, [0, π/2]: close gate (ours). With the measured tool pose given, GRASP starts at the
  /// contact time only if the measured jaws are within this of the commanded ones (about z_T,
  /// modulo π) and the tool within settle_tolerance_m of it across the heading; until then
  /// INTERCEPT holds the grasp pose on the moving train (fingers spread), and after
  /// close_wait_s more it aborts, so a wrist still turning out of a bend does not close off
  /// the heading. 0: off (close at the contact time, the paper's).
  double close_jaw_tolerance_rad = 0.0;
  double close_wait_s = 0.3;  // s, [0, 5]: the close gate's wait past the contact time
  /// Prediction consistency (ours, for a grasp without a learned path): with
  /// consistency_lag_s > 0 the schema compares the latest prediction, carried to now, with the
  /// one it held consistency_lag_s earlier, carried to now — the predictor's own forecast
  /// error at that horizon, which a junction of the path (a straight meeting a bend) makes
  /// large for as long as the predictor needs to see the new curvature. They agree when their
  /// headings are within consistency_heading_rad and their positions within consistency_m
  /// across the heading. A TRACK step is then stable only while they agree, and GRASP starts
  /// at the contact time only once they agree (INTERCEPT holds the grasp pose on the moving
  /// train meanwhile, and aborts after close_wait_s), so the jaws do not close on a heading the
  /// predictor has just been shown wrong. 0: off.
  double consistency_lag_s = 0.0;         // s, [0, 1]
  double consistency_heading_rad = 0.05;  // rad, (0, π/2]
  double consistency_m = 0.005;           // m, (0, 0.1]

  /// Throws core::Error("grasp", field, expected) for a non-finite or out-of-range value (the
  /// ranges above); a duration must also be at least one tick.
  void validate() const;
};

/// The host's prediction of the train, valid at tick t (serial_link.hpp's SetpointPacket).
struct ObjectPrediction {
  core::Ticks t = 0;
  core::Vec3 p_W = core::Vec3::Zero();  // the Train frame's origin (rail top), m
  core::Vec3 v_W = core::Vec3::Zero();  // m/s
  double heading_rad = 0.0;             // direction of motion in the table plane, atan2 in W
  double curvature_1pm = 0.0;           // signed: > 0 turning left (counter-clockwise)
};

/// The prediction carried from its tick to `t` along its circle (t may be earlier).
ObjectPrediction extrapolate_prediction(const ObjectPrediction& p, core::Ticks t);
/// The object frame O of a prediction: origin p_W, x along the heading, z = z_W.
core::Pose X_WO_of(const ObjectPrediction& p);
/// The grasp frame on the object: Tz(grasp_height_m) · R_down.
core::Pose X_OG_of(const GraspSchemaParams& params);
/// The hover frame: Tz(grasp_height_m + safety_height_m) · R_down.
core::Pose X_OH_of(const GraspSchemaParams& params);

enum class GraspState { kAcquire, kTrack, kIntercept, kGrasp, kLift, kAbort, kDone };
/// "ACQUIRE", "TRACK", … (static strings).
const char* to_string(GraspState s);

enum class GripperCommand { kOpen, kClose };

struct GraspSchemaInput {
  core::Ticks t = 0;  // the step's tick; non-decreasing from step to step
  /// The latest prediction; absent (or with a non-finite value) = none this step: the last one
  /// received is extrapolated to t instead. ACQUIRE ends with the first valid one.
  std::optional<ObjectPrediction> prediction;
  /// The host's cross-track prediction residual (m): how far the latest measurement fell from
  /// the path predicted earlier. The caller holds the last value between measurements. A
  /// non-finite value reads as +∞ (unstable; aborts an INTERCEPT).
  double residual_m = 0.0;
  /// How far the prediction runs past the newest setpoint's instant (s; the trajectory task's
  /// ObjectEstimate::extrapolated_s): > abort_coast_s aborts an INTERCEPT.
  double prediction_age_s = -1.0;
  /// Optional: the measured tool pose (FK of the actual joints). When given, a TRACK step is
  /// stable only if the tool is within settle_tolerance_m of the hover command.
  std::optional<core::Pose> X_WT_measured;
  /// Optional: how far the jaws' heading may still turn each way before q6 reaches a limit
  /// (rad, ≥ 0; the trajectory task's WristRoom). Read by the q6 room gate.
  struct JawRoom {
    double heading_ccw_rad = 0.0;
    double heading_cw_rad = 0.0;
  };
  std::optional<JawRoom> jaw_room;
};

struct GraspSchemaOutput {
  core::Ticks t = 0;
  GraspState state = GraspState::kAcquire;   // the state the step ended in
  core::Pose X_WT = core::Pose::Identity();  // the commanded tool pose
  /// X_WT = X_WF · X_FT: F is the motion's reference frame — the predicted object O in TRACK,
  /// INTERCEPT, ABORT and GRASP, the world (identity) in ACQUIRE, LIFT and DONE. For the
  /// transform equation: eq.solve_X_ST6(X_WF, X_FT).
  core::Pose X_WF = core::Pose::Identity();
  core::Pose X_FT = core::Pose::Identity();
  GripperCommand gripper = GripperCommand::kOpen;
  double r = 0.0;        // the current Drive's r (INTERCEPT, ABORT, LIFT); 0 otherwise
  int stable_count = 0;  // consecutive stable TRACK steps so far
  /// ±1 on the step the q6 room gate refused an INTERCEPT: turn the jaws by a half turn to give
  /// the heading room counter-clockwise (+1) or clockwise (−1); 0 otherwise.
  int jaw_half_turn = 0;
  /// false from INTERCEPT on (the fingers near or around the train) when q6_room_gate is set:
  /// the jaws must not make a limit-forced half turn.
  bool allow_limit_half_turn = true;
};

struct GraspTransition {
  core::Ticks tick = 0;
  GraspState from = GraspState::kAcquire;
  GraspState to = GraspState::kAcquire;
  std::string reason;
};

class GraspSchema {
 public:
  /// Throws core::Error("grasp", field, …) from params.validate(), or naming "X_WT_start" when
  /// that pose is not finite.
  GraspSchema(const GraspSchemaParams& params, const core::Pose& X_WT_start);

  /// One trajectory period. Allocates only when the state changes (the log entry). Throws
  /// core::Error("grasp", "t", …) when t is earlier than the previous step's.
  GraspSchemaOutput step(const GraspSchemaInput& in);

  GraspState state() const { return state_; }
  /// Every transition so far, in order.
  const std::vector<GraspTransition>& log() const { return log_; }
  /// The contact tick of the current (or last) INTERCEPT; nullopt before the first.
  std::optional<core::Ticks> contact_tick() const;
  const GraspSchemaParams& params() const { return params_; }

 private:
  struct StepView;  // one step's inputs as the states read them (control/src/grasp_states.hpp)
  void transition(core::Ticks t, GraspState to, std::string reason);

  // The step (grasp_schema.cpp): its bookkeeping, then the exits of the state it starts in, then
  // the motor program of the state it ends in. Per state: its exits (which may enter the next
  // state), its entry (the motion it starts and the log entry) and its motor program (r, X_WF,
  // X_FT of a step that ends in it). The edges are tabled in grasp_states.hpp.
  StepView begin_step(const GraspSchemaInput& in);
  GraspSchemaOutput motor_program(const StepView& s);
  void drive_motor(core::Ticks t, GraspSchemaOutput& out) const;  // r and X_FT of drive_
  void acquire_exits(const StepView& s);
  void acquire_motor(const StepView& s, GraspSchemaOutput& out) const;
  void enter_acquire_return(const StepView& s, std::string reason);       // TRACK → ACQUIRE
  void enter_track_with_approach(const StepView& s, std::string reason);  // ACQUIRE → TRACK
  void track_exits(const StepView& s);
  bool track_step_stable(const StepView& s) const;
  /// Prediction consistency: the latest prediction agrees with the one held consistency_lag_s
  /// earlier (true when off, or before there is one that old).
  bool predictions_agree(core::Ticks t) const;
  void remember_prediction(core::Ticks t);
  void track_motor(const StepView& s, GraspSchemaOutput& out) const;
  void enter_intercept(const StepView& s);
  void intercept_exits(const StepView& s);
  void intercept_motor(core::Ticks t, GraspSchemaOutput& out) const;
  void enter_abort(const StepView& s, const core::Pose& X_WT_from, std::string reason);
  void abort_exits(const StepView& s);
  void abort_motor(const StepView& s, GraspSchemaOutput& out) const;
  void enter_grasp(const StepView& s);
  void grasp_exits(const StepView& s);
  void grasp_motor(const StepView& s, GraspSchemaOutput& out) const;
  void enter_lift(const StepView& s);
  void lift_exits(const StepView& s);

  // The optional policies' hooks (grasp_states.hpp: ParkPolicy, StraightPlan, RoomGate,
  // CloseGate); each does nothing unless its parameter enables it.
  void record_lap(const StepView& s);              // StraightPlan: the lap record
  bool contact_on_straight(double ahead_s) const;  // StraightPlan, for a contact ahead_s ahead
  void apply_room_gate(const StepView& s);         // RoomGate, on a TRACK step
  void return_to_park_if_far(const StepView& s);   // ParkPolicy + StraightPlan, straight missed
  /// The prediction INTERCEPT and GRASP move with: frozen_ (open loop) or latest_.
  const ObjectPrediction& motion_prediction() const {
    return params_.closed_loop_intercept ? latest_ : frozen_;
  }

  GraspSchemaParams params_;
  core::Pose X_OG_, X_OH_;
  core::Ticks intercept_ticks_, retreat_ticks_, close_ticks_, lift_ticks_, close_wait_ticks_;

  GraspState state_ = GraspState::kAcquire;
  std::vector<GraspTransition> log_;
  bool stepped_ = false;
  core::Ticks last_t_ = 0;
  bool has_prediction_ = false;
  ObjectPrediction latest_;  // the last valid prediction received
  int stable_count_ = 0;
  double tracked_m_ = 0.0;  // arc length the predictions ran since the first (min_track_m)
  core::Ticks tracked_t_ = 0;
  core::Ticks period_ = 0;  // the last step-to-step interval (the trajectory period)

  // What the policies count and keep (grasp_states.hpp).
  bool refusing_ = false;   // RoomGate: refused the last TRACK step
  int jaw_half_turn_ = 0;   // RoomGate: this step's request (GraspSchemaOutput::jaw_half_turn)
  int parked_count_ = 0;    // ParkPolicy: consecutive stable ACQUIRE steps
  bool returning_ = false;  // ParkPolicy: ACQUIRE after TRACK, driving back to the park (in W)
  LapRecord lap_;           // StraightPlan: the predictions' heading per cm run
  /// Prediction consistency: the latest prediction of each of the last kHeld steps (a ring).
  static constexpr int kHeld = 64;
  std::array<ObjectPrediction, kHeld> held_{};
  std::array<core::Ticks, kHeld> held_t_{};  // the step tick each was held at
  int held_next_ = 0, held_count_ = 0;

  // The motion of the current state.
  core::Ticks motion_t0_ = 0, motion_t1_ = 0;  // its start and end ticks
  bool has_contact_ = false;
  core::Ticks contact_tick_ = 0;
  ObjectPrediction frozen_;              // INTERCEPT/GRASP: the prediction at t0 (open loop)
  std::optional<DriveMotion> drive_;     // INTERCEPT, ABORT (in O), LIFT (in W)
  std::optional<DriveMotion> approach_;  // TRACK's first approach (in O), approach_s
  core::Ticks approach_t0_ = 0, approach_t1_ = 0;
  core::Ticks approach_ticks_ = 0;
  core::Pose X_WT_hold_;  // ACQUIRE's (X_WT_start) and DONE's pose
};

}  // namespace trackgrasp::control
