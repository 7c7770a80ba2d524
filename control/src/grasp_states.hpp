#pragma once
// The grasp schema's parts (private to control/src; the contract is grasp_schema.hpp, the
// structure docs/grasp_schema.md "Structure"): the transitions table, one step's view of its
// inputs, and the four optional policies that plug into the states.
//
// A policy is a view of the parameters (constructed where it is used, holding no state of its
// own: the counters it reads and writes are the schema's) and is inert unless its parameter
// enables it: then it answers as if it were not there (ready, planned, allowed).
#include <cstdio>
#include <string>

#include "trackgrasp/control/grasp_schema.hpp"
#include "trackgrasp/control/lap_record.hpp"
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::control {

/// One edge of the schema: step() checks them in this order, so a state entered in a step runs
/// (and is checked) in that step, except that INTERCEPT's exits wait for the step after t0.
struct GraspEdge {
  GraspState from, to;
  const char* when;  // the condition, in the words of grasp_schema.hpp
};
inline constexpr GraspEdge kGraspEdges[] = {
    {GraspState::kAcquire, GraspState::kTrack,
     "first valid prediction (park: stable, min_track_m run, contact on a straight)"},
    {GraspState::kAbort, GraspState::kTrack, "t ≥ the retreat's end (abort_retreat_s)"},
    {GraspState::kTrack, GraspState::kTrack, "q6 room gate: refused, half turn of the jaws"},
    {GraspState::kTrack, GraspState::kAcquire, "park + straight plan: next straight too far"},
    {GraspState::kTrack, GraspState::kIntercept,
     "stable_steps stable steps, min_track_m run (straight plan: contact on a straight)"},
    {GraspState::kIntercept, GraspState::kAbort,
     "residual > abort_residual_m, coasting, or the close gate waited out (close_wait_s)"},
    {GraspState::kIntercept, GraspState::kGrasp, "t ≥ t_c (close gate: jaws and tool on it)"},
    {GraspState::kGrasp, GraspState::kLift, "t ≥ the closing's end (close_s)"},
    {GraspState::kLift, GraspState::kDone, "t ≥ the lift's end (lift_s)"},
};
/// Whether from → to is an edge of kGraspEdges.
constexpr bool is_grasp_edge(GraspState from, GraspState to) {
  for (const GraspEdge& e : kGraspEdges) {
    if (e.from == from && e.to == to) return true;
  }
  return false;
}

/// One step's inputs as the states read them.
struct GraspSchema::StepView {
  core::Ticks t = 0;
  const GraspSchemaInput& in;
  double residual_m = 0.0;  // in.residual_m, a non-finite one read as +∞
  bool coasting = false;    // in.prediction_age_s > abort_coast_s
  core::Pose X_WO_now;      // the latest prediction carried to t (identity before the first)
};

/// Parked tracking (park_until_stable): ACQUIRE holds the start pose until the predictions are
/// stable, have run min_track_m and (with the straight plan) the earliest contact falls on a
/// straight; a TRACK that missed its straight may drive back to the park.
struct ParkPolicy {
  const GraspSchemaParams& p;
  bool on() const { return p.park_until_stable; }
  /// ACQUIRE's count of consecutive stable predictions after a step with this residual.
  int count(int parked, double residual_m, bool coasting) const {
    return residual_m < p.stable_residual_m && !coasting ? parked + 1 : 0;
  }
  /// The log's reason for leaving the park.
  std::string reason(int parked, double tracked_m) const;
  /// Stable long enough and run far enough (the straight plan not asked yet).
  bool settled(int parked, double tracked_m) const {
    return parked >= p.stable_steps && tracked_m >= p.min_track_m;
  }
  /// How far ahead (s) the earliest contact from the park is: the approach, a full stable
  /// count, the intercept.
  double earliest_contact_s(core::Ticks period) const {
    return p.approach_s + p.stable_steps * core::ticks_to_seconds(period) + p.intercept_s;
  }
  /// What a return to the park and a new approach take (s) — the second approach_s is the
  /// drive back.
  double return_cycle_s(core::Ticks period) const {
    return 2.0 * p.approach_s + p.stable_steps * core::ticks_to_seconds(period) + p.intercept_s;
  }
};

/// Contact on a straight (straight_curvature_1pm > 0): the contact and the closing after it are
/// planned onto a straight of the lap record's path.
struct StraightPlan {
  const GraspSchemaParams& p;
  const LapRecord& lap;
  bool on() const { return p.straight_curvature_1pm > 0.0; }
  /// The distances run that a contact `ahead_s` from now and its closing cover, at speed v from
  /// tracked_m, with the straight's margin each side: [d0_m, d0_m + length_m].
  struct Span {
    double d0_m = 0.0, length_m = 0.0;
  };
  Span span(double tracked_m, double v_mps, double ahead_s) const;
  /// Whether that contact and closing fall on a straight; true when the plan is off or cannot
  /// be made yet (no lap recorded).
  bool contact_on_straight(double tracked_m, double v_mps, double ahead_s) const;
  /// The distance from that contact to the next span of the path where it would (m).
  double distance_to_next(double tracked_m, double v_mps, double ahead_s) const;
};

/// The q6 room gate (q6_room_gate, with the wrist's room given): INTERCEPT may start only if q6
/// can follow the heading's predicted turn over intercept_s + close_s plus the margin.
struct RoomGate {
  const GraspSchemaParams& p;
  bool on(const GraspSchemaInput& in) const { return p.q6_room_gate && in.jaw_room.has_value(); }
  struct Verdict {
    bool refused = false;
    int half_turn = 0;  // ±1 when refused: the jaws' half turn that gives the room
    double have = 0.0;  // the room the turn's direction has (rad)
    double turn = 0.0;  // the heading's predicted turn (rad, signed)
  };
  /// For the prediction carried to now and the wrist's room.
  Verdict check(const ObjectPrediction& now, const GraspSchemaInput::JawRoom& room) const;
  /// The log's reason for a refusal.
  std::string reason(const Verdict& v) const;
  /// Whether a limit-forced half turn of the jaws is allowed in state s.
  bool allow_limit_half_turn(GraspState s) const;
};

/// The close gate (close_jaw_tolerance_rad > 0, with the measured tool given): GRASP starts only
/// when the measured jaws and tool are on the commanded grasp pose.
struct CloseGate {
  const GraspSchemaParams& p;
  bool on(const GraspSchemaInput& in) const {
    return p.close_jaw_tolerance_rad > 0.0 && in.X_WT_measured.has_value();
  }
  struct Verdict {
    bool ready = true;
    double jaw_off_rad = 0.0, tool_off_m = 0.0;
  };
  /// The measured tool against the commanded one; X_WO_now gives the heading's cross axis.
  Verdict check(const core::Pose& X_WT_measured, const core::Pose& X_WT_cmd,
                const core::Pose& X_WO_now) const;
  /// The log's reason for an abort after close_wait_s.
  std::string reason(const Verdict& v) const;
};

/// A string for the log: allocation happens here, i.e. only on a transition.
template <typename... Args>
std::string log_format(const char* fmt, Args... args) {
  char buf[320];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return std::string(buf);
}

/// The measured jaws against a reference frame's: the angle about z from the reference's x axis
/// to the measured tool's x_T in the table plane, modulo the jaws' half-turn symmetry (π).
double jaw_error_rad(const core::Pose& X_WT_measured, const core::Pose& X_W_reference);

}  // namespace trackgrasp::control
