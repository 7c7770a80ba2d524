// The grasp schema: the paper's motor programs as a state machine (grasp_schema.hpp,
// docs/grasp_schema.md).
#include "trackgrasp/control/grasp_schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Ticks;
using core::Vec3;

constexpr const char* kSource = "grasp";

// The measured jaws against a reference frame's: the angle about z from the reference's x axis
// to the measured tool's x_T in the table plane, modulo the jaws' half-turn symmetry (π).
double jaw_error_rad(const Pose& X_WT_measured, const Pose& X_W_reference) {
  const Vec3 x_m = X_WT_measured.linear().col(0);
  const Vec3 x_c = X_W_reference.linear().col(0);
  return std::remainder(std::atan2(x_m.y(), x_m.x()) - std::atan2(x_c.y(), x_c.x()),
                        std::numbers::pi);
}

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

// A string for the log: allocation happens here, i.e. only on a transition.
template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char buf[320];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return std::string(buf);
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
  log_.push_back(GraspTransition{t, state_, to, std::move(reason)});
  state_ = to;
}

GraspSchema::ContactSpan GraspSchema::contact_span(double ahead_s) const {
  constexpr double kMarginM = 0.02;  // the train's centre this far inside the straight
  const double v = latest_.v_W.head<2>().norm();
  const double before = std::max(kMarginM, v * params_.straight_entry_s);
  return {tracked_m_ + v * ahead_s - before, v * params_.close_s + before + kMarginM};
}

bool GraspSchema::contact_on_straight(double ahead_s) const {
  if (params_.straight_curvature_1pm <= 0.0 || lap_.lap_m() <= 0.0) return true;
  const ContactSpan c = contact_span(ahead_s);
  return lap_.straight(c.d0_m, c.d0_m + c.length_m, params_.straight_curvature_1pm);
}

void GraspSchema::intercept_frames(Ticks t, GraspSchemaOutput& out) const {
  // Open loop (the paper's): the frame is the intercept's start prediction carried to t,
  // never a newer one; closed loop: the latest prediction.
  out.r = drive_profile_r(params_.profile, fraction(t, motion_t0_, motion_t1_));
  out.X_WF = X_WO_of(extrapolate_prediction(motion_prediction(), t));
  out.X_FT = drive_->X_FT(out.r);
}

GraspSchemaOutput GraspSchema::step(const GraspSchemaInput& in) {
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
  const double residual =
      std::isfinite(in.residual_m) ? in.residual_m : std::numeric_limits<double>::infinity();
  // The object as the latest prediction has it now (only meaningful once has_prediction_).
  const Pose X_WO_now =
      has_prediction_ ? X_WO_of(extrapolate_prediction(latest_, t)) : Pose::Identity();

  // Transitions, in an order that lets a state entered in this step run in this step. Every
  // motion lasts at least one tick, so a state entered here cannot also end here.
  bool leave_acquire = has_prediction_;
  if (state_ == GraspState::kAcquire && has_prediction_ && params_.park_until_stable) {
    const bool coasting = in.prediction_age_s > params_.abort_coast_s;
    parked_count_ = residual < params_.stable_residual_m && !coasting ? parked_count_ + 1 : 0;
    leave_acquire = parked_count_ >= params_.stable_steps && tracked_m_ >= params_.min_track_m &&
                    !(returning_ && t < motion_t1_) &&
                    contact_on_straight(params_.approach_s +
                                        params_.stable_steps * core::ticks_to_seconds(period_) +
                                        params_.intercept_s);
  }
  if (state_ == GraspState::kAcquire && leave_acquire) {
    stable_count_ = 0;
    returning_ = false;
    if (approach_ticks_ > 0) {
      // From the held start pose to the hover, in O. Of the hover and its half turn (the same
      // jaws) the one nearer the start's x_T, so the drive does not twist the wrist by π.
      const Pose X_OA = X_WO_now.inverse() * X_WT_hold_;
      Pose X_OB = X_OH_;
      if (X_OA.linear().col(0).x() < 0.0)
        X_OB.linear() = X_OB.linear() * Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitZ()).matrix();
      approach_.emplace(X_OA, X_OB);
      approach_t0_ = t;
      approach_t1_ = t + approach_ticks_;
    }
    transition(
        t, GraspState::kTrack,
        params_.park_until_stable
            ? format("parked until stable: residual < %g m for %d consecutive steps, "
                     "%.3g m tracked (min %g m)",
                     params_.stable_residual_m, parked_count_, tracked_m_, params_.min_track_m)
            : std::string("first valid prediction"));
  }
  if (state_ == GraspState::kAbort && t >= motion_t1_) {
    stable_count_ = 0;
    transition(t, GraspState::kTrack, "back at the hover after the abort retreat");
  }
  if (has_prediction_ && params_.straight_curvature_1pm > 0.0) {
    const ObjectPrediction now = extrapolate_prediction(latest_, t);
    lap_.add(tracked_m_, now.p_W.x(), now.p_W.y());
  }
  if (state_ == GraspState::kTrack) {
    const bool approaching = approach_ && t < approach_t1_;
    const bool coasting = in.prediction_age_s > params_.abort_coast_s;
    bool stable = residual < params_.stable_residual_m && !approaching && !coasting;
    if (stable && in.X_WT_measured) {
      const Vec3 p_WH = X_WO_now * X_OH_.translation();
      stable = (in.X_WT_measured->translation() - p_WH).norm() <= params_.settle_tolerance_m;
      // The jaws settled too.
      stable = stable && std::abs(jaw_error_rad(*in.X_WT_measured, X_WO_now)) <=
                             params_.settle_jaw_tolerance_rad;
    }
    stable_count_ = stable ? stable_count_ + 1 : 0;
    if (params_.q6_room_gate && in.jaw_room) {
      // q6 must be able to follow the heading through the intercept and the closing without a
      // limit: the predicted turn is curvature × signed speed × (intercept_s + close_s). Checked
      // on every TRACK step, so that the half turn is made while hovering, as soon as the room
      // runs short, and not at a limit in the middle of a grasp.
      const ObjectPrediction now = extrapolate_prediction(latest_, t);
      const double u =
          now.v_W.x() * std::cos(now.heading_rad) + now.v_W.y() * std::sin(now.heading_rad);
      const double turn = now.curvature_1pm * u * (params_.intercept_s + params_.close_s);
      const double need = std::abs(turn) + params_.q6_room_margin_rad;
      const double have = turn > 0.0 ? in.jaw_room->heading_ccw_rad
                          : turn < 0.0
                              ? in.jaw_room->heading_cw_rad
                              : std::min(in.jaw_room->heading_ccw_rad, in.jaw_room->heading_cw_rad);
      if (have < need) {
        const bool ccw = turn > 0.0 || (turn == 0.0 && in.jaw_room->heading_ccw_rad <=
                                                           in.jaw_room->heading_cw_rad);
        jaw_half_turn_ = ccw ? 1 : -1;
        // Logged once per run of refused steps (the task turns the jaws on the first).
        if (!refusing_)
          transition(t, GraspState::kTrack,
                     format("no intercept: q6 has %.3g rad of room %s, the heading turns "
                            "%.3g rad in the %g s intercept and closing (+ margin %g); half turn "
                            "of the jaws requested, stable count restarted",
                            have, ccw ? "counter-clockwise" : "clockwise", std::abs(turn),
                            params_.intercept_s + params_.close_s, params_.q6_room_margin_rad));
        stable_count_ = 0;
        refusing_ = true;
      } else {
        refusing_ = false;
      }
    }
    const bool ready = stable_count_ >= params_.stable_steps && tracked_m_ >= params_.min_track_m;
    const bool planned = !ready || contact_on_straight(params_.intercept_s);
    if (!planned && params_.park_until_stable) {
      // The straight is missed. Wait over the train for the next one only if it comes sooner
      // than a return to the park and a new approach would take; else go back.
      const double v = latest_.v_W.head<2>().norm();
      const double cycle_s = 2.0 * params_.approach_s +
                             params_.stable_steps * core::ticks_to_seconds(period_) +
                             params_.intercept_s;
      const ContactSpan c = contact_span(params_.intercept_s);
      const double next_m =
          lap_.distance_to_straight(c.d0_m, c.length_m, params_.straight_curvature_1pm);
      if (next_m > v * cycle_s) {
        drive_.emplace(X_WO_now * X_OH_, X_WT_hold_);
        motion_t0_ = t;
        motion_t1_ = t + std::max<Ticks>(approach_ticks_, 1);
        returning_ = true;
        parked_count_ = 0;
        transition(t, GraspState::kAcquire,
                   format("back to the park: the next straight for the contact is %.3g m "
                          "ahead, a return and a new approach take %.3g m",
                          next_m, v * cycle_s));
      }
    }
    if (state_ == GraspState::kTrack && ready && planned) {
      // Sec. "motor programs": the open-loop intercept, planned once from the prediction of now.
      frozen_ = extrapolate_prediction(latest_, t);
      motion_t0_ = t;
      motion_t1_ = t + intercept_ticks_;
      has_contact_ = true;
      contact_tick_ = motion_t1_;
      // From the hover TRACK commands at this tick (X_OA = X_OH) to the grasp frame, in O.
      drive_.emplace(X_OH_, X_OG_);
      if (params_.min_track_m > 0.0) {
        transition(t, GraspState::kIntercept,
                   format("residual < %g m for %d consecutive steps, %.3g m tracked (min %g m); "
                          "contact at tick %lld",
                          params_.stable_residual_m, stable_count_, tracked_m_, params_.min_track_m,
                          static_cast<long long>(contact_tick_)));
      } else {
        transition(t, GraspState::kIntercept,
                   format("residual < %g m for %d consecutive steps; contact at tick %lld",
                          params_.stable_residual_m, stable_count_,
                          static_cast<long long>(contact_tick_)));
      }
    }
  } else if (state_ == GraspState::kIntercept) {
    const bool coasting = in.prediction_age_s > params_.abort_coast_s;
    // The close gate: at the contact time, are the measured jaws and tool where the grasp
    // pose is? (Always ready when the gate is off or the tool is not measured.)
    GraspSchemaOutput would;  // the pose the intercept commands now
    intercept_frames(t, would);
    const Pose X_WT_cmd = would.X_WF * would.X_FT;
    bool ready = true;
    double jaw_off = 0.0, tool_off = 0.0;
    if (t >= motion_t1_ && params_.close_jaw_tolerance_rad > 0.0 && in.X_WT_measured) {
      jaw_off = std::abs(jaw_error_rad(*in.X_WT_measured, X_WT_cmd));
      // Across the heading only: along it the tool trails a moving command by the servos'
      // lag (25 mm at 30 cm/s), which the fingers' length forgives; across it is the jaws'
      // clearance.
      tool_off = std::abs(
          X_WO_now.linear().col(1).dot(in.X_WT_measured->translation() - X_WT_cmd.translation()));
      ready = jaw_off <= params_.close_jaw_tolerance_rad && tool_off <= params_.settle_tolerance_m;
    }
    const bool waited_out = !ready && t >= motion_t1_ + close_wait_ticks_;
    if (residual > params_.abort_residual_m || coasting || waited_out) {
      // Retreat from where the intercept would be now, in the latest prediction's frame.
      const Pose X_OA = X_WO_now.inverse() * X_WT_cmd;
      drive_.emplace(X_OA, X_OH_);
      motion_t0_ = t;
      motion_t1_ = t + retreat_ticks_;
      transition(
          t, GraspState::kAbort,
          coasting ? format("prediction %.3g s past the newest setpoint > %g s: not "
                            "trusted",
                            in.prediction_age_s, params_.abort_coast_s)
          : waited_out
              ? format("jaws %.3g rad and tool %.3g m across off the grasp pose %g s "
                       "after the contact time (> %g rad or %g m): not closed",
                       jaw_off, tool_off, params_.close_wait_s, params_.close_jaw_tolerance_rad,
                       params_.settle_tolerance_m)
              : format("residual %g m > abort threshold %g m", residual, params_.abort_residual_m));
    } else if (t >= motion_t1_ && ready) {
      const Ticks late = t - contact_tick_;
      motion_t0_ = t;
      motion_t1_ = t + close_ticks_;
      transition(t, GraspState::kGrasp,
                 late > 0
                     ? format("contact time reached (tick %lld), jaws and tool on the grasp "
                              "pose %.3g s after it; closing the jaws",
                              static_cast<long long>(contact_tick_), core::ticks_to_seconds(late))
                     : format("contact time reached (tick %lld); closing the jaws",
                              static_cast<long long>(contact_tick_)));
    }
  }
  if (state_ == GraspState::kGrasp && t >= motion_t1_) {
    const Pose X_WA = X_WO_of(extrapolate_prediction(motion_prediction(), t)) * X_OG_;
    Pose X_WB = X_WA;
    X_WB.translation().z() += params_.lift_height_m;
    drive_.emplace(X_WA, X_WB);
    X_WT_hold_ = X_WB;
    motion_t0_ = t;
    motion_t1_ = t + lift_ticks_;
    transition(t, GraspState::kLift, format("jaws closed after %g s", params_.close_s));
  }
  if (state_ == GraspState::kLift && t >= motion_t1_) {
    transition(t, GraspState::kDone, format("lifted %g m", params_.lift_height_m));
  }

  // The output of the state the step ended in.
  GraspSchemaOutput out;
  out.t = t;
  out.state = state_;
  out.jaw_half_turn = jaw_half_turn_;
  jaw_half_turn_ = 0;  // a one-step request
  out.allow_limit_half_turn =
      !params_.q6_room_gate || !(state_ == GraspState::kIntercept || state_ == GraspState::kGrasp ||
                                 state_ == GraspState::kLift || state_ == GraspState::kDone);
  switch (state_) {
    case GraspState::kAcquire:
      out.X_FT = X_WT_hold_;
      if (returning_) {  // the drive back from the hover, in W
        out.r = drive_profile_r(params_.profile, fraction(t, motion_t0_, motion_t1_));
        out.X_FT = drive_->X_FT(out.r);
      }
      break;
    case GraspState::kDone:
      out.X_FT = X_WT_hold_;
      break;
    case GraspState::kTrack:
      out.X_WF = X_WO_now;
      out.X_FT = X_OH_;
      if (approach_ && t < approach_t1_) {
        out.r = drive_profile_r(params_.profile, fraction(t, approach_t0_, approach_t1_));
        out.X_FT = approach_->X_FT(out.r);
      }
      out.stable_count = stable_count_;
      break;
    case GraspState::kIntercept:
      intercept_frames(t, out);
      break;
    case GraspState::kAbort:
      out.r = drive_profile_r(params_.profile, fraction(t, motion_t0_, motion_t1_));
      out.X_WF = X_WO_now;
      out.X_FT = drive_->X_FT(out.r);
      break;
    case GraspState::kGrasp:
      out.X_WF = X_WO_of(extrapolate_prediction(motion_prediction(), t));
      out.X_FT = X_OG_;
      break;
    case GraspState::kLift:
      out.r = drive_profile_r(params_.profile, fraction(t, motion_t0_, motion_t1_));
      out.X_FT = drive_->X_FT(out.r);
      break;
  }
  out.X_WT = out.X_WF * out.X_FT;
  out.gripper =
      (state_ == GraspState::kGrasp || state_ == GraspState::kLift || state_ == GraspState::kDone)
          ? GripperCommand::kClose
          : GripperCommand::kOpen;
  return out;
}

}  // namespace trackgrasp::control
