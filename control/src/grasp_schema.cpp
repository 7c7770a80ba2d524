// The grasp schema: the paper's motor programs as a state machine (grasp_schema.hpp,
// docs/grasp_schema.md).
#include "trackgrasp/control/grasp_schema.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "grasp_states.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Ticks;
using core::Vec3;

constexpr const char* kSource = "grasp";

// lo_open: the range is (lo, hi], else [lo, hi].
void check_range(double v, const char* field, double lo, bool lo_open, double hi,
                 const char* unit) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "expected a finite value in %c%g, %g] %s", lo_open ? '(' : '[',
                  lo, hi, unit);
    throw core::Error(kSource, field, buf);
  }
}

void check_duration(double s, const char* field, double hi) {
  check_range(s, field, 0.0, true, hi, "s");
  if (core::seconds_to_ticks(s) < 1) {
    throw core::Error(kSource, field, "expected at least one tick (1/6,000,000 s)");
  }
}

bool finite(const ObjectPrediction& p) {
  return p.p_W.allFinite() && p.v_W.allFinite() && std::isfinite(p.heading_rad) &&
         std::isfinite(p.curvature_1pm);
}

double fraction(Ticks t, Ticks t0, Ticks t1) {
  return static_cast<double>(t - t0) / static_cast<double>(t1 - t0);  // t1 > t0 always
}

}  // namespace

double drive_profile_r(DriveProfile profile, double s) {
  if (!(s > 0.0)) return 0.0;  // also NaN
  if (s >= 1.0) return 1.0;
  switch (profile) {
    case DriveProfile::kCosine:
      return 0.5 * (1.0 - std::cos(std::numbers::pi * s));
    case DriveProfile::kQuintic:
      break;
  }
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

void GraspSchemaParams::validate() const {
  check_range(safety_height_m, "safety_height_m", 0.0, true, 0.5, "m");
  check_range(grasp_height_m, "grasp_height_m", 0.0, false, 0.2, "m");
  check_range(stable_residual_m, "stable_residual_m", 0.0, true, 0.1, "m");
  if (stable_steps < 1 || stable_steps > 100000) {
    throw core::Error(kSource, "stable_steps", "expected an integer in [1, 100000]");
  }
  check_range(settle_tolerance_m, "settle_tolerance_m", 0.0, true, 0.5, "m");
  if (!std::isfinite(abort_residual_m) || abort_residual_m < stable_residual_m ||
      abort_residual_m > 0.5) {
    throw core::Error(kSource, "abort_residual_m",
                      "expected a finite value in [stable_residual_m, 0.5] m");
  }
  if (!(abort_coast_s >= -1.0 && abort_coast_s <= 10.0))
    throw core::Error(kSource, "abort_coast_s", "expected a time in [-1, 10] s");
  check_duration(intercept_s, "intercept_s", 10.0);
  if (profile != DriveProfile::kQuintic && profile != DriveProfile::kCosine) {
    throw core::Error(kSource, "profile", "expected quintic or cosine");
  }
  check_duration(abort_retreat_s, "abort_retreat_s", 10.0);
  check_duration(close_s, "close_s", 5.0);
  check_range(lift_height_m, "lift_height_m", 0.0, true, 0.5, "m");
  check_duration(lift_s, "lift_s", 10.0);
  check_range(settle_jaw_tolerance_rad, "settle_jaw_tolerance_rad", 0.0, true,
              0.5 * std::numbers::pi, "rad");
  check_range(approach_s, "approach_s", 0.0, false, 10.0, "s");
  check_range(min_track_m, "min_track_m", 0.0, false, 100.0, "m");
  check_range(q6_room_margin_rad, "q6_room_margin_rad", 0.0, false, std::numbers::pi, "rad");
  check_range(straight_curvature_1pm, "straight_curvature_1pm", 0.0, false, 100.0, "1/m");
  check_range(straight_entry_s, "straight_entry_s", 0.0, false, 5.0, "s");
  check_range(close_jaw_tolerance_rad, "close_jaw_tolerance_rad", 0.0, false,
              0.5 * std::numbers::pi, "rad");
  check_range(close_wait_s, "close_wait_s", 0.0, false, 5.0, "s");
  check_range(consistency_lag_s, "consistency_lag_s", 0.0, false, 1.0, "s");
  check_range(consistency_heading_rad, "consistency_heading_rad", 0.0, true, 0.5 * std::numbers::pi,
              "rad");
  check_range(consistency_m, "consistency_m", 0.0, true, 0.1, "m");
}

ObjectPrediction extrapolate_prediction(const ObjectPrediction& p, Ticks t) {
  if (t == p.t) return p;
  const double tau = core::ticks_to_seconds(t - p.t);
  const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
  const double u = p.v_W.x() * c + p.v_W.y() * s;  // signed speed along the heading
  const double d = u * tau;                        // arc length run
  const double delta = p.curvature_1pm * d;        // the heading's turn
  // ∫₀ᵈ (cos(ψ + κσ), sin(ψ + κσ)) dσ = d·(c·S − s·C, s·S + c·C) with S = sin δ/δ and
  // C = (1 − cos δ)/δ = 2 sin²(δ/2)/δ: both well conditioned for any δ ≠ 0; the line for δ = 0.
  double S = 1.0, C = 0.0;
  if (delta != 0.0) {
    const double h = std::sin(0.5 * delta);
    S = std::sin(delta) / delta;
    C = 2.0 * h * h / delta;
  }
  ObjectPrediction out = p;
  out.t = t;
  out.p_W.x() += d * (c * S - s * C);
  out.p_W.y() += d * (s * S + c * C);
  out.p_W.z() += p.v_W.z() * tau;
  const double cd = std::cos(delta), sd = std::sin(delta);
  out.v_W.x() = cd * p.v_W.x() - sd * p.v_W.y();
  out.v_W.y() = sd * p.v_W.x() + cd * p.v_W.y();
  out.heading_rad = std::remainder(p.heading_rad + delta, 2.0 * std::numbers::pi);
  return out;
}

Pose X_WO_of(const ObjectPrediction& p) {
  const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
  Mat3 R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return core::make_pose(R, p.p_W);
}

Pose X_OG_of(const GraspSchemaParams& params) {
  return core::make_pose(R_O_tool_down(), Vec3(0.0, 0.0, params.grasp_height_m));
}

Pose X_OH_of(const GraspSchemaParams& params) {
  return core::make_pose(R_O_tool_down(),
                         Vec3(0.0, 0.0, params.grasp_height_m + params.safety_height_m));
}

const char* to_string(GraspState s) {
  switch (s) {
    case GraspState::kAcquire:
      return "ACQUIRE";
    case GraspState::kTrack:
      return "TRACK";
    case GraspState::kIntercept:
      return "INTERCEPT";
    case GraspState::kGrasp:
      return "GRASP";
    case GraspState::kLift:
      return "LIFT";
    case GraspState::kAbort:
      return "ABORT";
    case GraspState::kDone:
      return "DONE";
  }
  return "?";
}

GraspSchema::GraspSchema(const GraspSchemaParams& params, const Pose& X_WT_start)
    : params_(params) {
  params_.validate();
  if (!X_WT_start.matrix().allFinite()) {
    throw core::Error(kSource, "X_WT_start", "expected a finite pose");
  }
  X_OG_ = X_OG_of(params_);
  X_OH_ = X_OH_of(params_);
  intercept_ticks_ = core::seconds_to_ticks(params_.intercept_s);
  retreat_ticks_ = core::seconds_to_ticks(params_.abort_retreat_s);
  close_ticks_ = core::seconds_to_ticks(params_.close_s);
  lift_ticks_ = core::seconds_to_ticks(params_.lift_s);
  close_wait_ticks_ = core::seconds_to_ticks(params_.close_wait_s);
  approach_ticks_ = core::seconds_to_ticks(params_.approach_s);
  X_WT_hold_ = X_WT_start;
  log_.reserve(16);  // a full run has 7 transitions; more only after aborts
}

std::optional<Ticks> GraspSchema::contact_tick() const {
  if (!has_contact_) return std::nullopt;
  return contact_tick_;
}

void GraspSchema::transition(Ticks t, GraspState to, std::string reason) {
  assert(is_grasp_edge(state_, to));
  log_.push_back(GraspTransition{t, state_, to, std::move(reason)});
  state_ = to;
}

// ---- The step: the exits of the state it starts in, in kGraspEdges' order, then the motor
// program of the state it ends in. Every motion lasts at least one tick, so a state entered
// here cannot also end here.

GraspSchemaOutput GraspSchema::step(const GraspSchemaInput& in) {
  const StepView s = begin_step(in);
  if (state_ == GraspState::kAcquire) acquire_exits(s);  // → TRACK
  if (state_ == GraspState::kAbort) abort_exits(s);      // → TRACK
  record_lap(s);  // the straight plan's record: after ACQUIRE's plan, before TRACK's
  if (state_ == GraspState::kTrack) {
    track_exits(s);  // → TRACK (q6 room gate), ACQUIRE (park), INTERCEPT
  } else if (state_ == GraspState::kIntercept) {
    intercept_exits(s);  // → ABORT, GRASP; from the step after the one that enters it
  }
  if (state_ == GraspState::kGrasp) grasp_exits(s);  // → LIFT
  if (state_ == GraspState::kLift) lift_exits(s);    // → DONE
  return motor_program(s);
}

GraspSchema::StepView GraspSchema::begin_step(const GraspSchemaInput& in) {
  const Ticks t = in.t;
  if (stepped_ && t < last_t_) {
    throw core::Error(kSource, "t", "expected a tick not earlier than the previous step's");
  }
  stepped_ = true;
  last_t_ = t;
  if (has_prediction_) {  // the distance run since the last step, at the latest speed
    tracked_m_ += latest_.v_W.head<2>().norm() * core::ticks_to_seconds(t - tracked_t_);
  }
  if (t > tracked_t_) period_ = t - tracked_t_;
  tracked_t_ = t;
  if (in.prediction && finite(*in.prediction)) {
    latest_ = *in.prediction;
    has_prediction_ = true;
  }
  remember_prediction(t);
  const double residual =
      std::isfinite(in.residual_m) ? in.residual_m : std::numeric_limits<double>::infinity();
  // The object as the latest prediction has it now (only meaningful once has_prediction_).
  const Pose X_WO_now =
      has_prediction_ ? X_WO_of(extrapolate_prediction(latest_, t)) : Pose::Identity();
  return StepView{t, in, residual, in.prediction_age_s > params_.abort_coast_s, X_WO_now};
}

GraspSchemaOutput GraspSchema::motor_program(const StepView& s) {
  GraspSchemaOutput out;
  out.t = s.t;
  out.state = state_;
  out.jaw_half_turn = jaw_half_turn_;
  jaw_half_turn_ = 0;  // a one-step request
  out.allow_limit_half_turn = RoomGate{params_}.allow_limit_half_turn(state_);
  switch (state_) {
    case GraspState::kAcquire:
      acquire_motor(s, out);
      break;
    case GraspState::kTrack:
      track_motor(s, out);
      break;
    case GraspState::kIntercept:
      intercept_motor(s.t, out);
      break;
    case GraspState::kAbort:
      abort_motor(s, out);
      break;
    case GraspState::kGrasp:
      grasp_motor(s, out);
      break;
    case GraspState::kLift:
      drive_motor(s.t, out);  // in W
      break;
    case GraspState::kDone:
      out.X_FT = X_WT_hold_;  // the lifted pose
      break;
  }
  out.X_WT = out.X_WF * out.X_FT;
  out.gripper =
      (state_ == GraspState::kGrasp || state_ == GraspState::kLift || state_ == GraspState::kDone)
          ? GripperCommand::kClose
          : GripperCommand::kOpen;
  return out;
}

void GraspSchema::drive_motor(Ticks t, GraspSchemaOutput& out) const {
  out.r = drive_profile_r(params_.profile, fraction(t, motion_t0_, motion_t1_));
  out.X_FT = drive_->X_FT(out.r);
}

// ---- ACQUIRE: holds X_WT_start, jaws open (or drives back to it from a missed straight).

void GraspSchema::acquire_exits(const StepView& s) {
  if (!has_prediction_) return;
  const ParkPolicy park{params_};
  if (!park.on()) {
    enter_track_with_approach(s, "first valid prediction");
    return;
  }
  parked_count_ = park.count(parked_count_, s.residual_m, s.coasting);
  const bool back = !(returning_ && s.t < motion_t1_);  // the drive back to the park is over
  if (park.settled(parked_count_, tracked_m_) && back &&
      contact_on_straight(park.earliest_contact_s(period_))) {
    enter_track_with_approach(s, park.reason(parked_count_, tracked_m_));
  }
}

void GraspSchema::acquire_motor(const StepView& s, GraspSchemaOutput& out) const {
  out.X_FT = X_WT_hold_;
  if (returning_) drive_motor(s.t, out);  // the drive back from the hover, in W
}

void GraspSchema::enter_acquire_return(const StepView& s, std::string reason) {
  drive_.emplace(s.X_WO_now * X_OH_, X_WT_hold_);
  motion_t0_ = s.t;
  motion_t1_ = s.t + std::max<Ticks>(approach_ticks_, 1);
  returning_ = true;
  parked_count_ = 0;
  transition(s.t, GraspState::kAcquire, std::move(reason));
}

// ---- TRACK: hovers above the predicted object, counts stable steps.

void GraspSchema::enter_track_with_approach(const StepView& s, std::string reason) {
  stable_count_ = 0;
  returning_ = false;
  if (approach_ticks_ > 0) {
    // From the held start pose to the hover, in O. Of the hover and its half turn (the same
    // jaws) the one nearer the start's x_T, so the drive does not twist the wrist by π.
    const Pose X_OA = s.X_WO_now.inverse() * X_WT_hold_;
    Pose X_OB = X_OH_;
    if (X_OA.linear().col(0).x() < 0.0)
      X_OB.linear() = X_OB.linear() * Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitZ()).matrix();
    approach_.emplace(X_OA, X_OB);
    approach_t0_ = s.t;
    approach_t1_ = s.t + approach_ticks_;
  }
  transition(s.t, GraspState::kTrack, std::move(reason));
}

void GraspSchema::track_exits(const StepView& s) {
  stable_count_ = track_step_stable(s) ? stable_count_ + 1 : 0;
  apply_room_gate(s);
  const bool ready = stable_count_ >= params_.stable_steps && tracked_m_ >= params_.min_track_m;
  const bool planned = !ready || contact_on_straight(params_.intercept_s);
  if (!planned && ParkPolicy{params_}.on()) return_to_park_if_far(s);
  if (state_ == GraspState::kTrack && ready && planned) enter_intercept(s);
}

bool GraspSchema::track_step_stable(const StepView& s) const {
  const bool approaching = approach_ && s.t < approach_t1_;
  bool stable = s.residual_m < params_.stable_residual_m && !approaching && !s.coasting &&
                predictions_agree(s.t);
  if (stable && s.in.X_WT_measured) {
    const Pose& X_WT_measured = *s.in.X_WT_measured;
    const Vec3 p_WH = s.X_WO_now * X_OH_.translation();
    stable = (X_WT_measured.translation() - p_WH).norm() <= params_.settle_tolerance_m;
    // The jaws settled too.
    stable = stable &&
             std::abs(jaw_error_rad(X_WT_measured, s.X_WO_now)) <= params_.settle_jaw_tolerance_rad;
  }
  return stable;
}

void GraspSchema::track_motor(const StepView& s, GraspSchemaOutput& out) const {
  out.X_WF = s.X_WO_now;
  out.X_FT = X_OH_;
  if (approach_ && s.t < approach_t1_) {
    out.r = drive_profile_r(params_.profile, fraction(s.t, approach_t0_, approach_t1_));
    out.X_FT = approach_->X_FT(out.r);
  }
  out.stable_count = stable_count_;
}

// ---- Prediction consistency: the latest prediction against the one held a lag earlier.

void GraspSchema::remember_prediction(Ticks t) {
  if (!has_prediction_ || params_.consistency_lag_s <= 0.0) return;
  held_[held_next_] = latest_;
  held_t_[held_next_] = t;
  held_next_ = (held_next_ + 1) % kHeld;
  held_count_ = std::min(held_count_ + 1, kHeld);
}

bool GraspSchema::predictions_agree(Ticks t) const {
  if (params_.consistency_lag_s <= 0.0) return true;
  const Ticks t_old = t - core::seconds_to_ticks(params_.consistency_lag_s);
  for (int k = 1; k <= held_count_; ++k) {  // newest first: the newest held at or before t_old
    const int i = (held_next_ - k + kHeld) % kHeld;
    if (held_t_[i] > t_old) continue;
    const ObjectPrediction a = extrapolate_prediction(latest_, t);
    const ObjectPrediction b = extrapolate_prediction(held_[i], t);
    const double turn = std::remainder(a.heading_rad - b.heading_rad, 2.0 * std::numbers::pi);
    const Vec3 across(-std::sin(a.heading_rad), std::cos(a.heading_rad), 0.0);
    const double off = std::abs(across.dot(a.p_W - b.p_W));
    return std::abs(turn) <= params_.consistency_heading_rad && off <= params_.consistency_m;
  }
  return false;  // none held that long ago yet
}

// ---- The policies' hooks (grasp_states.hpp).

void GraspSchema::record_lap(const StepView& s) {
  if (!has_prediction_ || !StraightPlan{params_, lap_}.on()) return;
  const ObjectPrediction now = extrapolate_prediction(latest_, s.t);
  lap_.add(tracked_m_, now.p_W.x(), now.p_W.y());
}

bool GraspSchema::contact_on_straight(double ahead_s) const {
  return StraightPlan{params_, lap_}.contact_on_straight(tracked_m_, latest_.v_W.head<2>().norm(),
                                                         ahead_s);
}

void GraspSchema::apply_room_gate(const StepView& s) {
  const RoomGate gate{params_};
  if (!gate.on(s.in)) return;
  const RoomGate::Verdict v = gate.check(extrapolate_prediction(latest_, s.t), *s.in.jaw_room);
  if (v.refused) {
    jaw_half_turn_ = v.half_turn;
    // Logged once per run of refused steps (the task turns the jaws on the first).
    if (!refusing_) transition(s.t, GraspState::kTrack, gate.reason(v));
    stable_count_ = 0;
  }
  refusing_ = v.refused;
}

void GraspSchema::return_to_park_if_far(const StepView& s) {
  // The straight is missed. Wait over the train for the next one only if it comes sooner than
  // a return to the park and a new approach would take; else go back.
  const double v = latest_.v_W.head<2>().norm();
  const double cycle_s = ParkPolicy{params_}.return_cycle_s(period_);
  const double next_m =
      StraightPlan{params_, lap_}.distance_to_next(tracked_m_, v, params_.intercept_s);
  if (!(next_m > v * cycle_s)) return;
  enter_acquire_return(s, log_format("back to the park: the next straight for the contact is "
                                     "%.3g m ahead, a return and a new approach take %.3g m",
                                     next_m, v * cycle_s));
}

// ---- INTERCEPT: the open-loop Drive from the hover to the grasp frame, in O.

void GraspSchema::enter_intercept(const StepView& s) {
  // Sec. "motor programs": the open-loop intercept, planned once from the prediction of now.
  frozen_ = extrapolate_prediction(latest_, s.t);
  motion_t0_ = s.t;
  motion_t1_ = s.t + intercept_ticks_;
  has_contact_ = true;
  contact_tick_ = motion_t1_;
  // From the hover TRACK commands at this tick (X_OA = X_OH) to the grasp frame, in O.
  drive_.emplace(X_OH_, X_OG_);
  const auto contact = static_cast<long long>(contact_tick_);
  transition(s.t, GraspState::kIntercept,
             params_.min_track_m > 0.0
                 ? log_format("residual < %g m for %d consecutive steps, %.3g m tracked (min %g "
                              "m); contact at tick %lld",
                              params_.stable_residual_m, stable_count_, tracked_m_,
                              params_.min_track_m, contact)
                 : log_format("residual < %g m for %d consecutive steps; contact at tick %lld",
                              params_.stable_residual_m, stable_count_, contact));
}

void GraspSchema::intercept_exits(const StepView& s) {
  GraspSchemaOutput would;  // the pose the intercept commands now
  intercept_motor(s.t, would);
  const Pose X_WT_cmd = would.X_WF * would.X_FT;
  // The close gate: at the contact time, are the measured jaws and tool where the grasp pose
  // is? (Ready when the gate is off or the tool is not measured.)
  const CloseGate gate{params_};
  CloseGate::Verdict close;
  if (s.t >= motion_t1_ && gate.on(s.in))
    close = gate.check(*s.in.X_WT_measured, X_WT_cmd, s.X_WO_now);
  // Prediction consistency: the jaws wait, too, while the latest prediction disagrees with
  // the one held consistency_lag_s earlier.
  const bool agree = s.t < motion_t1_ || predictions_agree(s.t);
  const bool ready = close.ready && agree;
  const bool waited_out = !ready && s.t >= motion_t1_ + close_wait_ticks_;
  if (s.residual_m > params_.abort_residual_m || s.coasting || waited_out) {
    enter_abort(s, X_WT_cmd,
                s.coasting ? log_format("prediction %.3g s past the newest setpoint > %g s: not "
                                        "trusted",
                                        s.in.prediction_age_s, params_.abort_coast_s)
                : waited_out && !close.ready ? gate.reason(close)
                : waited_out ? log_format("the predictions still disagree over %g s %g s after the "
                                          "contact time (> %g rad or %g m across): not closed",
                                          params_.consistency_lag_s, params_.close_wait_s,
                                          params_.consistency_heading_rad, params_.consistency_m)
                             : log_format("residual %g m > abort threshold %g m", s.residual_m,
                                          params_.abort_residual_m));
  } else if (s.t >= motion_t1_ && ready) {
    enter_grasp(s);
  }
}

void GraspSchema::intercept_motor(Ticks t, GraspSchemaOutput& out) const {
  // Open loop (the paper's): the frame is the intercept's start prediction carried to t,
  // never a newer one; closed loop: the latest prediction.
  out.X_WF = X_WO_of(extrapolate_prediction(motion_prediction(), t));
  drive_motor(t, out);
}

// ---- ABORT: a Drive back to the hover, in the latest prediction's frame.

void GraspSchema::enter_abort(const StepView& s, const Pose& X_WT_from, std::string reason) {
  // Retreat from where the intercept would be now, in the latest prediction's frame.
  drive_.emplace(s.X_WO_now.inverse() * X_WT_from, X_OH_);
  motion_t0_ = s.t;
  motion_t1_ = s.t + retreat_ticks_;
  transition(s.t, GraspState::kAbort, std::move(reason));
}

void GraspSchema::abort_exits(const StepView& s) {
  if (s.t < motion_t1_) return;
  stable_count_ = 0;
  transition(s.t, GraspState::kTrack, "back at the hover after the abort retreat");
}

void GraspSchema::abort_motor(const StepView& s, GraspSchemaOutput& out) const {
  out.X_WF = s.X_WO_now;
  drive_motor(s.t, out);
}

// ---- GRASP: jaws closing, the grasp pose held on the object INTERCEPT moved with.

void GraspSchema::enter_grasp(const StepView& s) {
  const Ticks late = s.t - contact_tick_;
  motion_t0_ = s.t;
  motion_t1_ = s.t + close_ticks_;
  const auto contact = static_cast<long long>(contact_tick_);
  transition(s.t, GraspState::kGrasp,
             late > 0 ? log_format("contact time reached (tick %lld), jaws and tool on the grasp "
                                   "pose %.3g s after it; closing the jaws",
                                   contact, core::ticks_to_seconds(late))
                      : log_format("contact time reached (tick %lld); closing the jaws", contact));
}

void GraspSchema::grasp_exits(const StepView& s) {
  if (s.t >= motion_t1_) enter_lift(s);
}

void GraspSchema::grasp_motor(const StepView& s, GraspSchemaOutput& out) const {
  out.X_WF = X_WO_of(extrapolate_prediction(motion_prediction(), s.t));
  out.X_FT = X_OG_;
}

// ---- LIFT: a Drive in W straight up from the last GRASP pose; then DONE holds its end.

void GraspSchema::enter_lift(const StepView& s) {
  const Pose X_WA = X_WO_of(extrapolate_prediction(motion_prediction(), s.t)) * X_OG_;
  Pose X_WB = X_WA;
  X_WB.translation().z() += params_.lift_height_m;
  drive_.emplace(X_WA, X_WB);
  X_WT_hold_ = X_WB;
  motion_t0_ = s.t;
  motion_t1_ = s.t + lift_ticks_;
  transition(s.t, GraspState::kLift, log_format("jaws closed after %g s", params_.close_s));
}

void GraspSchema::lift_exits(const StepView& s) {
  if (s.t >= motion_t1_) {
    transition(s.t, GraspState::kDone, log_format("lifted %g m", params_.lift_height_m));
  }
}

}  // namespace trackgrasp::control
