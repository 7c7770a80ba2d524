// The grasp schema: the paper's motor programs as a state machine (grasp_schema.hpp,
// docs/grasp_schema.md).
#include "trackgrasp/control/grasp_schema.hpp"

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
  char buf[192];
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
  if (!(std::abs(hover_along_m) <= 0.5))
    throw core::Error(kSource, "hover_along_m", "expected a value in [-0.5, 0.5] m");
  if (!(std::abs(hover_cross_m) <= 0.5))
    throw core::Error(kSource, "hover_cross_m", "expected a value in [-0.5, 0.5] m");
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
  check_duration(intercept_s, "intercept_s", 10.0);
  if (profile != DriveProfile::kQuintic && profile != DriveProfile::kCosine) {
    throw core::Error(kSource, "profile", "expected quintic or cosine");
  }
  check_duration(abort_retreat_s, "abort_retreat_s", 10.0);
  check_duration(close_s, "close_s", 5.0);
  check_range(lift_height_m, "lift_height_m", 0.0, true, 0.5, "m");
  check_duration(lift_s, "lift_s", 10.0);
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
  return core::make_pose(R_O_tool_down(), Vec3(params.hover_along_m, params.hover_cross_m,
                                               params.grasp_height_m + params.safety_height_m));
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
  if (state_ == GraspState::kAcquire && has_prediction_) {
    stable_count_ = 0;
    transition(t, GraspState::kTrack, "first valid prediction");
  }
  if (state_ == GraspState::kAbort && t >= motion_t1_) {
    stable_count_ = 0;
    transition(t, GraspState::kTrack, "back at the hover after the abort retreat");
  }
  if (state_ == GraspState::kTrack) {
    bool stable = residual < params_.stable_residual_m;
    if (stable && in.X_WT_measured) {
      const Vec3 p_WH = X_WO_now * X_OH_.translation();
      stable = (in.X_WT_measured->translation() - p_WH).norm() <= params_.settle_tolerance_m;
    }
    stable_count_ = stable ? stable_count_ + 1 : 0;
    if (stable_count_ >= params_.stable_steps) {
      // Sec. "motor programs": the open-loop intercept, planned once from the prediction of now.
      frozen_ = extrapolate_prediction(latest_, t);
      motion_t0_ = t;
      motion_t1_ = t + intercept_ticks_;
      has_contact_ = true;
      contact_tick_ = motion_t1_;
      // From the hover TRACK commands at this tick (X_OA = X_OH) to the grasp frame, in O.
      drive_.emplace(X_OH_, X_OG_);
      transition(
          t, GraspState::kIntercept,
          format("residual < %g m for %d consecutive steps; contact at tick %lld",
                 params_.stable_residual_m, stable_count_, static_cast<long long>(contact_tick_)));
    }
  } else if (state_ == GraspState::kIntercept) {
    if (residual > params_.abort_residual_m) {
      // Retreat from where the intercept would be now, in the latest prediction's frame.
      GraspSchemaOutput would;
      intercept_frames(t, would);
      const Pose X_OA = X_WO_now.inverse() * (would.X_WF * would.X_FT);
      drive_.emplace(X_OA, X_OH_);
      motion_t0_ = t;
      motion_t1_ = t + retreat_ticks_;
      transition(
          t, GraspState::kAbort,
          format("residual %g m > abort threshold %g m", residual, params_.abort_residual_m));
    } else if (t >= motion_t1_) {
      motion_t0_ = t;
      motion_t1_ = t + close_ticks_;
      transition(t, GraspState::kGrasp,
                 format("contact time reached (tick %lld); closing the jaws",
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
  switch (state_) {
    case GraspState::kAcquire:
    case GraspState::kDone:
      out.X_FT = X_WT_hold_;
      break;
    case GraspState::kTrack:
      out.X_WF = X_WO_now;
      out.X_FT = X_OH_;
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
