// The grasp schema's optional policies (grasp_states.hpp): parking, the straight plan, the q6
// room gate and the close gate.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "grasp_states.hpp"

namespace trackgrasp::control {

double jaw_error_rad(const core::Pose& X_WT_measured, const core::Pose& X_W_reference) {
  const core::Vec3 x_m = X_WT_measured.linear().col(0);
  const core::Vec3 x_c = X_W_reference.linear().col(0);
  return std::remainder(std::atan2(x_m.y(), x_m.x()) - std::atan2(x_c.y(), x_c.x()),
                        std::numbers::pi);
}

std::string ParkPolicy::reason(int parked, double tracked_m) const {
  return log_format(
      "parked until stable: residual < %g m for %d consecutive steps, %.3g m tracked (min %g m)",
      p.stable_residual_m, parked, tracked_m, p.min_track_m);
}

StraightPlan::Span StraightPlan::span(double tracked_m, double v_mps, double ahead_s) const {
  constexpr double kMarginM = 0.02;  // the train's centre this far inside the straight
  const double before = std::max(kMarginM, v_mps * p.straight_entry_s);
  return {tracked_m + v_mps * ahead_s - before, v_mps * p.close_s + before + kMarginM};
}

bool StraightPlan::contact_on_straight(double tracked_m, double v_mps, double ahead_s) const {
  if (!on() || lap.lap_m() <= 0.0) return true;
  const Span c = span(tracked_m, v_mps, ahead_s);
  return lap.straight(c.d0_m, c.d0_m + c.length_m, p.straight_curvature_1pm);
}

double StraightPlan::distance_to_next(double tracked_m, double v_mps, double ahead_s) const {
  const Span c = span(tracked_m, v_mps, ahead_s);
  return lap.distance_to_straight(c.d0_m, c.length_m, p.straight_curvature_1pm);
}

RoomGate::Verdict RoomGate::check(const ObjectPrediction& now,
                                  const GraspSchemaInput::JawRoom& room) const {
  // q6 must be able to follow the heading through the intercept and the closing without a
  // limit: the predicted turn is curvature × signed speed × (intercept_s + close_s). Checked on
  // every TRACK step, so that the half turn is made while hovering, as soon as the room runs
  // short, and not at a limit in the middle of a grasp.
  Verdict v;
  const double u =
      now.v_W.x() * std::cos(now.heading_rad) + now.v_W.y() * std::sin(now.heading_rad);
  v.turn = now.curvature_1pm * u * (p.intercept_s + p.close_s);
  const double need = std::abs(v.turn) + p.q6_room_margin_rad;
  v.have = v.turn > 0.0   ? room.heading_ccw_rad
           : v.turn < 0.0 ? room.heading_cw_rad
                          : std::min(room.heading_ccw_rad, room.heading_cw_rad);
  if (v.have < need) {
    const bool ccw = v.turn > 0.0 || (v.turn == 0.0 && room.heading_ccw_rad <= room.heading_cw_rad);
    v.refused = true;
    v.half_turn = ccw ? 1 : -1;
  }
  return v;
}

std::string RoomGate::reason(const Verdict& v) const {
  return log_format(
      "no intercept: q6 has %.3g rad of room %s, the heading turns %.3g rad in the %g s "
      "intercept and closing (+ margin %g); half turn of the jaws requested, stable count "
      "restarted",
      v.have, v.half_turn > 0 ? "counter-clockwise" : "clockwise", std::abs(v.turn),
      p.intercept_s + p.close_s, p.q6_room_margin_rad);
}

bool RoomGate::allow_limit_half_turn(GraspState s) const {
  // From INTERCEPT on the fingers are near or around the train.
  return !p.q6_room_gate || !(s == GraspState::kIntercept || s == GraspState::kGrasp ||
                              s == GraspState::kLift || s == GraspState::kDone);
}

CloseGate::Verdict CloseGate::check(const core::Pose& X_WT_measured, const core::Pose& X_WT_cmd,
                                    const core::Pose& X_WO_now) const {
  Verdict v;
  v.jaw_off_rad = std::abs(jaw_error_rad(X_WT_measured, X_WT_cmd));
  // Across the heading only: along it the tool trails a moving command by the servos' lag
  // (25 mm at 30 cm/s), which the fingers' length forgives; across it is the jaws' clearance.
  v.tool_off_m =
      std::abs(X_WO_now.linear().col(1).dot(X_WT_measured.translation() - X_WT_cmd.translation()));
  v.ready = v.jaw_off_rad <= p.close_jaw_tolerance_rad && v.tool_off_m <= p.settle_tolerance_m;
  return v;
}

std::string CloseGate::reason(const Verdict& v) const {
  return log_format(
      "jaws %.3g rad and tool %.3g m across off the grasp pose %g s after the contact time "
      "(> %g rad or %g m): not closed",
      v.jaw_off_rad, v.tool_off_m, p.close_wait_s, p.close_jaw_tolerance_rad, p.settle_tolerance_m);
}

}  // namespace trackgrasp::control
