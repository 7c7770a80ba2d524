#pragma once
// The grasp schema as the trajectory task's ToolPlanner: each period the task's object
// estimate becomes the schema's prediction (none while no setpoint arrived or it went stale)
// and its cross-track residual the schema's stability measure.
//
//     GraspSchemaPlanner planner(GraspSchemaParams{}, X_WT_start);
//     TrajectoryTask task(tg_params, eq, mailbox, planner, q_start);
//     planner.set_measured_tool(X_WT_actual);     // optional, before each step
// The task hands it the wrist's room (q6 to its limits) before each step, for the schema's q6
// room gate, and asks it after each step whether the jaws may or should turn by π.
//     task.step(t);  planner.last().gripper ...   // open / close for the gripper
#include <optional>

#include "trackgrasp/control/grasp_schema.hpp"
#include "trackgrasp/control/trajectory_generator.hpp"

namespace trackgrasp::control {

class GraspSchemaPlanner final : public ToolPlanner {
 public:
  GraspSchemaPlanner(const GraspSchemaParams& params, const core::Pose& X_WT_start)
      : schema_(params, X_WT_start) {}

  core::Pose tool_target(core::Ticks t, const ObjectEstimate& object) override {
    GraspSchemaInput in;
    in.t = t;
    if (object.valid && !object.stale) {
      // Stamped with the step's tick although it is the object `lead` later: the schema then
      // aims that far ahead of the train, which is what makes up for the arm's lag (the
      // paper's look-ahead). With lead 0 it aims at the train as it is now.
      in.prediction =
          ObjectPrediction{t, object.p_W, object.v_W, object.heading_rad, object.curvature_1pm};
    }
    in.residual_m = object.residual_m;
    in.prediction_age_s = object.valid ? object.extrapolated_s : 0.0;
    in.X_WT_measured = measured_;
    if (room_.valid)
      in.jaw_room = GraspSchemaInput::JawRoom{room_.heading_ccw_rad, room_.heading_cw_rad};
    last_ = schema_.step(in);
    return last_.X_WT;
  }

  void set_wrist_room(const WristRoom& room) override { room_ = room; }
  /// The schema's say on the jaws' half turns: none forced from INTERCEPT on, one on request.
  JawPolicy jaw_policy() const override {
    return JawPolicy{last_.allow_limit_half_turn, last_.jaw_half_turn};
  }

  /// The measured tool pose (FK of the actual joints) for the next step's settle check.
  void set_measured_tool(const core::Pose& X_WT) { measured_ = X_WT; }

  const GraspSchemaOutput& last() const { return last_; }
  const GraspSchema& schema() const { return schema_; }

 private:
  GraspSchema schema_;
  std::optional<core::Pose> measured_;
  WristRoom room_;
  GraspSchemaOutput last_;
};

}  // namespace trackgrasp::control
